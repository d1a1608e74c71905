"""UDP for the league protocols: SSL-Vision and referee receivers, publishers, and the sockets under them.

League defaults: SSL-Vision multicasts on ``224.5.23.2:10006``, the game controller's referee on
``224.5.23.1:10003``; grSim takes commands on port 20011; a simulator speaking the SSL simulation protocol
takes simulator control on 10300 and robot control on 10301 (blue) and 10302 (yellow).

**Loopback by default.** Receivers join their multicast group on the loopback interface (``127.0.0.1``) and,
unless told otherwise, accept datagrams only from loopback addresses; publishers send on the loopback
interface with a multicast TTL of 0. Nothing leaves the machine unless an ``interface`` (an address of a
network interface, or ``0.0.0.0`` for the system's default) is configured. Passing ``group=None`` gives a
plain unicast socket bound to ``interface:port`` instead (for networks without multicast).

**Robustness.** Sockets are non-blocking; a datagram larger than ``max_datagram_bytes``, from a source not in
``allowed_sources``, that does not decode, or with a value out of range (:class:`~sslenv.protocols.league.
VisionLimits`) is counted in :attr:`ReceiverStats.dropped` by reason and never raises to the caller.
Datagrams are stamped with ``clock()`` on receipt. With ``timestamps="receipt"`` (default) a frame's times are
moved onto the receiver's clock (``t_sent`` = receipt, ``t_capture`` = receipt minus the sender's processing
time), so the sender's clock need not be synchronised; ``timestamps="sender"`` keeps the times as sent (when
the sender shares the receiver's clock, e.g. an embedded simulator stepped in the same process).

Needs the protobuf runtime (``pip install 'ssl-soccer[hardware]'``).
"""

from __future__ import annotations

import ipaddress
import math
import select
import socket
import struct
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace

from sslenv.field import FieldGeometry
from sslenv.protocols import league
from sslenv.types import BallDetection, DetectionFrame, RefereeState, RobotDetection

__all__ = [
    "VISION_GROUP",
    "VISION_PORT",
    "REFEREE_GROUP",
    "REFEREE_PORT",
    "GRSIM_COMMAND_PORT",
    "SIM_CONTROL_PORT",
    "SIM_BLUE_PORT",
    "SIM_YELLOW_PORT",
    "LOOPBACK",
    "MAX_DATAGRAM_BYTES",
    "ReceiverStats",
    "UdpReceiver",
    "UdpSender",
    "VisionReceiver",
    "RefereeReceiver",
    "VisionPublisher",
    "RefereePublisher",
    "wait_any",
]

VISION_GROUP = "224.5.23.2"
VISION_PORT = 10006
REFEREE_GROUP = "224.5.23.1"
REFEREE_PORT = 10003
GRSIM_COMMAND_PORT = 20011
SIM_CONTROL_PORT = 10300
SIM_BLUE_PORT = 10301
SIM_YELLOW_PORT = 10302
LOOPBACK = "127.0.0.1"
MAX_DATAGRAM_BYTES = 16384
"""Default bound on a datagram (bytes): a detection frame of 22 robots is about 1 KB, a geometry packet 1–3 KB."""

_IP_MULTICAST_ALL = getattr(socket, "IP_MULTICAST_ALL", 49)  # Linux: only groups this socket joined
_LOOPBACK_NET = ipaddress.ip_network("127.0.0.0/8")
Clock = Callable[[], float]


def _is_multicast(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_multicast
    except ValueError:
        return False


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def _networks(sources: Iterable[str] | None, interface: str) -> tuple[ipaddress.IPv4Network, ...] | None:
    if sources is None:
        return (_LOOPBACK_NET,) if _is_loopback(interface) else None
    return tuple(ipaddress.ip_network(s, strict=False) for s in sources)  # type: ignore[misc]


@dataclass
class ReceiverStats:
    """What a receiver did with its datagrams.

    Attributes:
        received: Datagrams read from the socket (or fed).
        accepted: Datagrams decoded and taken.
        dropped: Datagrams dropped, by reason: ``oversized``, ``source``, ``parse``, ``missing``, ``range``,
            ``stale`` (not newer than what was taken already), ``error`` (anything else).
    """

    received: int = 0
    accepted: int = 0
    dropped: Counter[str] = field(default_factory=Counter)

    @property
    def dropped_total(self) -> int:
        """All dropped datagrams."""
        return sum(self.dropped.values())

    def drop(self, reason: str) -> None:
        """Count one dropped datagram."""
        self.dropped[reason] += 1


class UdpReceiver:
    """A non-blocking UDP socket: a member of a multicast group, or bound for unicast.

    Args:
        port: Port to bind (0: any free port, unicast only; see :attr:`port`).
        group: Multicast group to join, or None for unicast.
        interface: Address of the interface to join the group on / to bind to; loopback by default.
        allowed_sources: Accepted sender addresses or networks (``"10.0.0.0/8"``); default: loopback only when
            ``interface`` is loopback, anyone otherwise.
        max_datagram_bytes: Larger datagrams are dropped as ``oversized``.
        rcvbuf_bytes: Socket receive buffer to ask for (None: the system's default).
        clock: Time source for receipt stamps (s).
    """

    def __init__(
        self,
        port: int,
        group: str | None = None,
        interface: str = LOOPBACK,
        *,
        allowed_sources: Iterable[str] | None = None,
        max_datagram_bytes: int = MAX_DATAGRAM_BYTES,
        rcvbuf_bytes: int | None = 1 << 20,
        clock: Clock = time.monotonic,
    ) -> None:
        if not 0 < max_datagram_bytes <= 65507:
            raise ValueError(f"max_datagram_bytes must be in 1..65507, got {max_datagram_bytes}")
        if group is not None and not _is_multicast(group):
            raise ValueError(f"{group!r} is not a multicast group address (use group=None for unicast)")
        self.group = group
        self.interface = interface
        self.max_datagram_bytes = max_datagram_bytes
        self.clock = clock
        self.stats = ReceiverStats()
        self._allowed = _networks(allowed_sources, interface)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            if rcvbuf_bytes:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf_bytes)
            if group is not None:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                if hasattr(socket, "SO_REUSEPORT"):
                    try:
                        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
                    except OSError:
                        pass
                try:
                    sock.bind((group, port))  # only this group's datagrams (Linux, macOS)
                except OSError:
                    sock.bind(("", port))  # Windows binds the port only
                mreq = struct.pack("4s4s", socket.inet_aton(group), socket.inet_aton(interface))
                sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
                if sys.platform.startswith("linux"):
                    try:
                        sock.setsockopt(socket.IPPROTO_IP, _IP_MULTICAST_ALL, 0)
                    except OSError:
                        pass
            else:
                sock.bind((interface, port))
            sock.setblocking(False)
        except OSError:
            sock.close()
            raise
        self.sock = sock
        self.port = sock.getsockname()[1]

    def _allowed_source(self, host: str) -> bool:
        if self._allowed is None:
            return True
        try:
            addr = ipaddress.ip_address(host)
        except ValueError:
            return False
        return any(addr in net for net in self._allowed)

    def receive(self, max_datagrams: int = 1024) -> list[tuple[bytes, tuple[str, int], float]]:
        """Every datagram waiting (up to ``max_datagrams``): (data, sender address, receipt time s).

        Oversized datagrams and disallowed senders are counted as dropped and left out. Never blocks, never
        raises for network errors (they end the read).
        """
        out = []
        limit = self.max_datagram_bytes
        for _ in range(max_datagrams):
            try:
                data, addr = self.sock.recvfrom(limit + 1)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.stats.drop("error")
                break
            t = self.clock()
            self.stats.received += 1
            if len(data) > limit:
                self.stats.drop("oversized")
                continue
            if not self._allowed_source(addr[0]):
                self.stats.drop("source")
                continue
            out.append((data, addr, t))
        return out

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for a datagram; True when one is waiting."""
        return wait_any([self], timeout)

    def reply(self, data: bytes, address: tuple[str, int]) -> bool:
        """Send ``data`` back to ``address`` from this socket (for request/response ports); False on error."""
        try:
            self.sock.sendto(data, address)
            return True
        except OSError:
            return False

    def fileno(self) -> int:
        """The socket's file descriptor (for ``select``)."""
        return self.sock.fileno()

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()

    def __enter__(self) -> UdpReceiver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def wait_any(receivers: Sequence[object], timeout: float) -> bool:
    """Wait up to ``timeout`` s until any of these (objects with ``fileno()``) has a datagram waiting."""
    live = [r for r in receivers if r is not None]
    if not live:
        return False
    try:
        ready, _, _ = select.select(live, [], [], max(timeout, 0.0))
    except (OSError, ValueError):
        return False
    return bool(ready)


class UdpSender:
    """A UDP socket sending to one address; multicast goes out on ``interface`` (loopback by default).

    Replies sent back to it (the simulation protocol answers every command) are read with :meth:`receive`.

    Args:
        host: Destination address (multicast group or unicast host).
        port: Destination port.
        interface: Interface address for multicast (and the local address to bind for unicast to a loopback
            host).
        ttl: Multicast TTL (default 0 on loopback: the datagram stays on this machine; 1 otherwise).
        max_reply_bytes: Largest reply read.
    """

    def __init__(
        self, host: str, port: int, interface: str = LOOPBACK, ttl: int | None = None, max_reply_bytes: int = 4096
    ) -> None:
        self.address = (host, int(port))
        self.max_reply_bytes = max_reply_bytes
        self.sent = 0
        self.errors = 0
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            if _is_multicast(host):
                ttl = (0 if _is_loopback(interface) else 1) if ttl is None else ttl
                sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton(interface))
                sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
                sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, ttl)
            elif _is_loopback(host):
                sock.bind((LOOPBACK, 0))
            sock.setblocking(False)
        except OSError:
            sock.close()
            raise
        self.sock = sock

    def send(self, data: bytes) -> bool:
        """Send one datagram; False (and counted in :attr:`errors`) when the system refuses it."""
        try:
            self.sock.sendto(data, self.address)
        except OSError:
            self.errors += 1
            return False
        self.sent += 1
        return True

    def receive(self, max_datagrams: int = 64) -> list[bytes]:
        """Replies waiting on this socket (never blocks)."""
        out = []
        for _ in range(max_datagrams):
            try:
                data, _ = self.sock.recvfrom(self.max_reply_bytes)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. ICMP port unreachable reported on the next call
                continue
            out.append(data)
        return out

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()

    def __enter__(self) -> UdpSender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_STALE_GAP = 1000  # frame numbers further back than this are a restarted sender, not a late packet
_RESTART_S = 1.0  # a sender clock that jumped back this far restarted


def _retime(frame: DetectionFrame, t_receipt: float) -> DetectionFrame:
    processing = min(max(frame.t_sent - frame.t_capture, 0.0), 1.0)
    return replace(frame, t_capture=t_receipt - processing, t_sent=t_receipt)


class _PacketReceiver:
    """The socket side shared by :class:`VisionReceiver` and :class:`RefereeReceiver` (``port=None``: no socket,
    packets come through ``feed``)."""

    socket: UdpReceiver | None
    stats: ReceiverStats

    def _open(
        self,
        port: int | None,
        group: str | None,
        interface: str,
        allowed_sources: Iterable[str] | None,
        max_datagram_bytes: int,
        clock: Clock,
        timestamps: str,
    ) -> None:
        if timestamps not in ("receipt", "sender"):
            raise ValueError(f"timestamps must be 'receipt' or 'sender', got {timestamps!r}")
        self.clock = clock
        self.timestamps = timestamps
        self.max_datagram_bytes = max_datagram_bytes
        self.socket = (
            UdpReceiver(
                port,
                group,
                interface,
                allowed_sources=allowed_sources,
                max_datagram_bytes=max_datagram_bytes,
                clock=clock,
            )  # fmt: skip
            if port is not None
            else None
        )
        self.stats = self.socket.stats if self.socket is not None else ReceiverStats()

    @property
    def port(self) -> int | None:
        """The bound port, if there is a socket."""
        return self.socket.port if self.socket is not None else None

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for a datagram."""
        return self.socket.wait(timeout) if self.socket is not None else False

    def fileno(self) -> int:
        """The socket's descriptor."""
        if self.socket is None:
            raise ValueError("this receiver has no socket")
        return self.socket.fileno()

    def close(self) -> None:
        """Close the socket."""
        if self.socket is not None:
            self.socket.close()

    def __enter__(self):  # returns the receiver itself (a VisionReceiver or RefereeReceiver)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class VisionReceiver(_PacketReceiver):
    """SSL-Vision packets in: detection frames (per camera) and the field geometry.

    Each camera's frames are taken in frame-number order: a frame not newer than the last one of its camera
    is dropped as ``stale`` (unless the sender restarted: frame number far back, or its clock jumped back).

    Args:
        port: Port (league: 10006); None for no socket (decode with :meth:`feed` only).
        group: Multicast group (league: ``224.5.23.2``), or None for unicast on ``interface:port``.
        interface: See :class:`UdpReceiver`.
        allowed_sources: See :class:`UdpReceiver`.
        max_datagram_bytes: See :class:`UdpReceiver`.
        clock: Receipt clock (s).
        timestamps: ``"receipt"`` or ``"sender"`` (see the module docstring).
        limits: Accepted ranges.
        field_template: Rules for a received geometry that the league does not send (name, walls, team size).
    """

    def __init__(
        self,
        port: int | None = VISION_PORT,
        group: str | None = VISION_GROUP,
        interface: str = LOOPBACK,
        *,
        allowed_sources: Iterable[str] | None = None,
        max_datagram_bytes: int = MAX_DATAGRAM_BYTES,
        clock: Clock = time.monotonic,
        timestamps: str = "receipt",
        limits: league.VisionLimits | None = None,
        field_template: FieldGeometry | None = None,
    ) -> None:
        self.limits = limits or league.VisionLimits()
        self.field_template = field_template
        self._open(port, group, interface, allowed_sources, max_datagram_bytes, clock, timestamps)
        self.reset()

    def reset(self) -> None:
        """Forget every camera's frames and the geometry (e.g. after the sender restarted)."""
        self.latest: dict[int, DetectionFrame] = {}
        self._last: dict[int, tuple[int, float]] = {}
        self.geometry: FieldGeometry | None = None
        self.ball_radius: float | None = None
        self.max_robot_radius: float | None = None
        self.geometry_time: float | None = None

    def feed(
        self, data: bytes, source: tuple[str, int] = (LOOPBACK, 0), t_receipt: float | None = None
    ) -> DetectionFrame | None:
        """Take one datagram (counted in :attr:`stats`); the detection frame it brought, if accepted.

        Never raises: anything wrong with the datagram is counted as dropped.
        """
        if self.socket is None:
            self.stats.received += 1
            if len(data) > self.max_datagram_bytes:
                self.stats.drop("oversized")
                return None
        t = self.clock() if t_receipt is None else t_receipt
        try:
            packet = league.decode_vision(data, self.limits, self.field_template)
        except league.ProtocolError as exc:
            self.stats.drop(exc.reason)
            return None
        except Exception:  # noqa: BLE001 - a receiver never raises for what it was sent
            self.stats.drop("error")
            return None
        frame = packet.detection
        if frame is not None:
            cam = frame.camera_id
            last = self._last.get(cam)
            if last is not None:
                number, t_cap = last
                ahead = (frame.frame_number - number) % (1 << 32)
                behind = (number - frame.frame_number) % (1 << 32)
                restarted = behind > _STALE_GAP or frame.t_capture < t_cap - _RESTART_S
                if not 0 < ahead < (1 << 31) and not restarted:
                    self.stats.drop("stale")
                    return None
            self._last[cam] = (frame.frame_number, frame.t_capture)
            if self.timestamps == "receipt":
                frame = _retime(frame, t)
            self.latest[cam] = frame
        if packet.geometry is not None:
            self.geometry = packet.geometry
            self.ball_radius = packet.ball_radius
            self.max_robot_radius = packet.max_robot_radius
            self.geometry_time = t
        self.stats.accepted += 1
        return frame

    def poll(self) -> list[DetectionFrame]:
        """Read every waiting datagram; the detection frames accepted, in arrival order (never blocks)."""
        if self.socket is None:
            return []
        frames = []
        for data, addr, t in self.socket.receive():
            frame = self.feed(data, addr, t)
            if frame is not None:
                frames.append(frame)
        return frames

    def merged(self, now: float | None = None, max_age_s: float = 0.1) -> DetectionFrame | None:
        """One frame of every camera's latest frame captured within ``max_age_s`` of the newest (or of
        ``now``): each robot from the newest camera frame that saw it (the most confident at a tie), every
        ball candidate; the newest frame's number, times and camera. None before any frame."""
        if not self.latest:
            return None
        frames = sorted(self.latest.values(), key=lambda f: f.t_capture)
        newest = frames[-1]
        ref = newest.t_capture if now is None else now
        fresh = [f for f in frames if ref - f.t_capture <= max_age_s]
        if not fresh:
            return None
        robots: dict[tuple[int, int], tuple[float, float, RobotDetection]] = {}
        balls: list[BallDetection] = []
        for f in fresh:
            balls.extend(f.balls)
            for colour, dets in ((0, f.robots_blue), (1, f.robots_yellow)):
                for r in dets:
                    key = (colour, r.robot_id)
                    have = robots.get(key)
                    if have is None or (f.t_capture, r.confidence) > (have[0], have[1]):
                        robots[key] = (f.t_capture, r.confidence, r)
        blue = tuple(v[2] for k, v in sorted(robots.items()) if k[0] == 0)
        yellow = tuple(v[2] for k, v in sorted(robots.items()) if k[0] == 1)
        return DetectionFrame(
            newest.frame_number, newest.t_capture, newest.t_sent, newest.camera_id, tuple(balls), blue, yellow
        )


class RefereeReceiver(_PacketReceiver):
    """Game-controller referee packets in: the latest :class:`~sslenv.types.RefereeState`.

    A packet older than the last one taken (by its ``packet_timestamp``, within 10 s: further back is a
    restarted sender) is dropped as ``stale``. ``ball_in_play`` is not on the wire: it stays False here and a
    backend derives it from the ball.

    Args:
        port: Port (league: 10003); None for no socket (decode with :meth:`feed` only).
        group: Multicast group (league: ``224.5.23.1``), or None for unicast.
        interface: See :class:`UdpReceiver`.
        allowed_sources: See :class:`UdpReceiver`.
        max_datagram_bytes: See :class:`UdpReceiver`.
        clock: Receipt clock (s).
        timestamps: ``"receipt"`` or ``"sender"``.
        limits: Accepted ranges.
        source_identifier: Take only packets with this ``source_identifier`` (others are dropped as
            ``source``); None takes any.
    """

    def __init__(
        self,
        port: int | None = REFEREE_PORT,
        group: str | None = REFEREE_GROUP,
        interface: str = LOOPBACK,
        *,
        allowed_sources: Iterable[str] | None = None,
        max_datagram_bytes: int = MAX_DATAGRAM_BYTES,
        clock: Clock = time.monotonic,
        timestamps: str = "receipt",
        limits: league.RefereeLimits | None = None,
        source_identifier: str | None = None,
    ) -> None:
        self.limits = limits or league.RefereeLimits()
        self.source_identifier = source_identifier
        self._open(port, group, interface, allowed_sources, max_datagram_bytes, clock, timestamps)
        self.reset()

    def reset(self) -> None:
        """Forget the last packet."""
        self.packet: league.RefereePacket | None = None
        self.received_time: float | None = None
        self._last_sent = -math.inf

    @property
    def state(self) -> RefereeState:
        """The latest referee state (the default HALT state before any packet)."""
        return self.packet.state if self.packet is not None else RefereeState()

    def feed(
        self, data: bytes, source: tuple[str, int] = (LOOPBACK, 0), t_receipt: float | None = None
    ) -> league.RefereePacket | None:
        """Take one datagram (counted in :attr:`stats`); the packet, if accepted. Never raises."""
        if self.socket is None:
            self.stats.received += 1
            if len(data) > self.max_datagram_bytes:
                self.stats.drop("oversized")
                return None
        t = self.clock() if t_receipt is None else t_receipt
        try:
            packet = league.decode_referee(data, self.limits)
        except league.ProtocolError as exc:
            self.stats.drop(exc.reason)
            return None
        except Exception:  # noqa: BLE001 - a receiver never raises for what it was sent
            self.stats.drop("error")
            return None
        if self.source_identifier is not None and packet.source_identifier != self.source_identifier:
            self.stats.drop("source")
            return None
        if packet.packet_time < self._last_sent and self._last_sent - packet.packet_time < 10.0:
            self.stats.drop("stale")
            return None
        self._last_sent = packet.packet_time
        if self.timestamps == "receipt":
            delay = packet.packet_time - packet.state.command_time
            packet = replace(packet, state=replace(packet.state, command_time=t - delay), packet_time=t)
        self.packet = packet
        self.received_time = t
        self.stats.accepted += 1
        return packet

    def poll(self) -> list[league.RefereePacket]:
        """Read every waiting datagram; the packets accepted, in arrival order (never blocks)."""
        if self.socket is None:
            return []
        out = []
        for data, addr, t in self.socket.receive():
            packet = self.feed(data, addr, t)
            if packet is not None:
                out.append(packet)
        return out


class VisionPublisher:
    """Sends SSL-Vision packets (loopback multicast by default).

    Args:
        host: Destination (league: the group ``224.5.23.2``; or a unicast address).
        port: Destination port (league: 10006).
        interface: Interface for multicast (loopback by default).
        ttl: Multicast TTL (default 0 on loopback).
        time_offset: Added to every frame time before sending (s), e.g. to send UNIX-like times.
    """

    def __init__(
        self,
        host: str = VISION_GROUP,
        port: int = VISION_PORT,
        interface: str = LOOPBACK,
        ttl: int | None = None,
        time_offset: float = 0.0,
    ) -> None:
        self.sender = UdpSender(host, port, interface, ttl)
        self.time_offset = time_offset

    def publish(
        self, frame: DetectionFrame | None = None, geometry: FieldGeometry | None = None, **geometry_kwargs: float
    ) -> bool:
        """Send one wrapper packet with a detection frame and/or the geometry; False if the send failed."""
        if frame is not None and self.time_offset:
            frame = replace(frame, t_capture=frame.t_capture + self.time_offset, t_sent=frame.t_sent + self.time_offset)
        return self.sender.send(league.encode_vision(frame, geometry, **geometry_kwargs))

    def close(self) -> None:
        """Close the socket."""
        self.sender.close()


class RefereePublisher:
    """Sends referee packets (loopback multicast by default), like a game controller.

    Args:
        host: Destination (league: the group ``224.5.23.1``).
        port: Destination port (league: 10003).
        interface: Interface for multicast (loopback by default).
        ttl: Multicast TTL (default 0 on loopback).
        time_offset: Added to the times before they become microseconds (s).
        source_identifier: Sent as ``source_identifier``.
    """

    def __init__(
        self,
        host: str = REFEREE_GROUP,
        port: int = REFEREE_PORT,
        interface: str = LOOPBACK,
        ttl: int | None = None,
        time_offset: float = 0.0,
        source_identifier: str = "ssl-soccer",
    ) -> None:
        self.sender = UdpSender(host, port, interface, ttl)
        self.time_offset = time_offset
        self.source_identifier = source_identifier

    def publish(self, state: RefereeState, packet_time: float, **kwargs: object) -> bool:
        """Send one referee packet of ``state`` at ``packet_time`` (s); False if the send failed."""
        data = league.encode_referee(
            state,
            packet_time,
            time_offset=self.time_offset,
            source_identifier=self.source_identifier,
            **kwargs,  # type: ignore[arg-type]
        )
        return self.sender.send(data)

    def close(self) -> None:
        """Close the socket."""
        self.sender.close()
