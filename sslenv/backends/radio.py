"""Host driver of the radio base station: :class:`RadioLink`, on pyserial.

The off-field PC writes :class:`~sslenv.protocols.radio.CommandBatch` frames to the base station's serial port
and reads :class:`~sslenv.protocols.radio.Feedback` frames back (protocol: ``docs/radio_protocol.md``).

Safety, in the order it acts:

- **HALT** — :meth:`RadioLink.set_halt` (or :meth:`RadioLink.follow_referee` with the referee's state): from
  the call on, every batch has the HALT_ALL flag and only halted, all-zero records; the call itself sends
  one such batch at once.
- **Host watchdog** — when :meth:`RadioLink.send` has not been called for more than ``watchdog_s`` (default
  0.1 s), :meth:`RadioLink.tick` sends an all-stop (HALT_ALL | WATCHDOG) batch, and repeats it every
  ``watchdog_s`` while the commands stay stale. ``tick`` is called by the optional background thread
  (:meth:`RadioLink.start_watchdog`, every 10 ms by default: robots stop within ``watchdog_s`` + 10 ms + the
  frame time) or by the caller's loop with its own clock (deterministic tests).
- **Robot timeout** — robots stop by themselves without a valid command for 0.2 s
  (:mod:`sslenv.backends.robot_decoder`), which covers a dead host or base station.

A serial device that fails (``SerialException``/``OSError`` on open, write or read) is logged, reported by
:attr:`RadioLink.link_up` and :meth:`RadioLink.status`, and reopened with exponential backoff on later calls;
no method raises because of the device. Only invalid commands raise
(:class:`~sslenv.protocols.radio.RadioProtocolError`), and such a call does not feed the watchdog.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

try:
    import serial
except ImportError as e:  # pragma: no cover - the hardware extra is missing
    raise ImportError("sslenv.backends.radio needs pyserial: pip install 'ssl-soccer[hardware]'") from e

from sslenv.protocols.radio import (
    MAX_RECORDS,
    CommandBatch,
    Feedback,
    FrameReader,
    FrameStats,
    Message,
    Ping,
    Pong,
    RadioCommand,
    RadioProtocolError,
    RobotFeedback,
    cobs_encode,
    encode_packet,
    seq_next,
)
from sslenv.types import RefereeCommand, RefereeState, Team

__all__ = ["RadioLink", "LinkStats", "LinkStatus", "DEFAULT_BAUDRATE", "DEFAULT_WATCHDOG_S", "COMMAND_ROW"]

logger = logging.getLogger(__name__)

DEFAULT_BAUDRATE = 115200
"""Serial speed (baud): a 6-robot batch (65 bytes) takes 5.6 ms at 8N1."""
DEFAULT_WATCHDOG_S = 0.1
"""All-stop when :meth:`RadioLink.send` has not been called for longer than this (s)."""
COMMAND_ROW = ("vx", "vy", "omega", "kick_speed", "dribble")
"""Columns of a command row, as :data:`sslenv.match.COMMAND_COLUMNS`: robot-frame m/s, m/s, rad/s, kick m/s,
dribbler 0–1."""

SerialFactory = Callable[..., Any]


@dataclass
class LinkStats:
    """Counters of a :class:`RadioLink`.

    Attributes:
        frames_sent: Frames written completely.
        bytes_sent: Bytes written (delimiters included).
        send_failures: Frames not sent (link down, write error, write timeout, partial write).
        write_timeouts: Writes that timed out (the device did not take the bytes in ``write_timeout_s``).
        frames_received: Messages decoded from the device.
        bytes_received: Bytes read from the device.
        disconnects: Times the device failed and was closed.
        reconnects: Times the device was reopened after a failure (or after a failed first open).
        open_failures: Failed open attempts.
        watchdog_stops: All-stop batches sent by the watchdog.
        halt_batches: Batches sent with HALT_ALL because of :meth:`RadioLink.set_halt`.
    """

    frames_sent: int = 0
    bytes_sent: int = 0
    send_failures: int = 0
    write_timeouts: int = 0
    frames_received: int = 0
    bytes_received: int = 0
    disconnects: int = 0
    reconnects: int = 0
    open_failures: int = 0
    watchdog_stops: int = 0
    halt_batches: int = 0


@dataclass(frozen=True)
class LinkStatus:
    """A snapshot of a :class:`RadioLink`'s state.

    Attributes:
        url: Serial URL.
        link_up: The device is open.
        last_error: The last device error (``"SerialException: ..."``), None when there was none.
        halted: HALT is in force.
        watchdog_tripped: Commands are stale and the watchdog is stopping the robots.
        since_command_s: Time since the last :meth:`RadioLink.send` (s).
        next_reconnect_s: Time until the next reopen attempt when the link is down (s), else None.
        stats: Copy of the counters.
        dropped: Frames received but dropped (corrupt or oversized).
        rtt_s: Last ping round-trip time (s), None before the first pong.
    """

    url: str
    link_up: bool
    last_error: str | None
    halted: bool
    watchdog_tripped: bool
    since_command_s: float
    next_reconnect_s: float | None
    stats: LinkStats
    dropped: int
    rtt_s: float | None


class RadioLink:
    """Host side of the radio base station serial link.

    Args:
        url: pyserial URL or device (``"/dev/ttyUSB0"``, ``"/dev/pts/3"``, ``"loop://"``, ``"socket://h:p"``).
        team: Team colour written into records built from command rows and RobotCommands.
        baudrate: Serial speed (baud).
        write_timeout_s: Longest a write may block (s); a timeout drops that frame, it does not close the port.
        watchdog_s: All-stop when :meth:`send` has not been called for longer than this (s).
        backoff_initial_s: Delay before the first reopen attempt after a failure (s); doubles per failure.
        backoff_max_s: Longest delay between reopen attempts (s).
        clock: Monotonic clock (s) used when a method is called without ``now``.
        serial_factory: Opens the port: ``serial_factory(url, baudrate=..., timeout=0, write_timeout=...)``;
            ``serial.serial_for_url`` by default (tests pass fakes).
        max_frame: Largest encoded frame the feedback reader accepts (bytes).
        read_chunk: Bytes asked for per read in :meth:`poll`.

    Raises:
        ValueError: a bad parameter or a URL pyserial cannot parse (a configuration error). A device that
            cannot be opened does not raise: the link starts down and retries.
    """

    def __init__(
        self,
        url: str,
        *,
        team: Team | str = Team.BLUE,
        baudrate: int = DEFAULT_BAUDRATE,
        write_timeout_s: float = 0.05,
        watchdog_s: float = DEFAULT_WATCHDOG_S,
        backoff_initial_s: float = 0.05,
        backoff_max_s: float = 2.0,
        clock: Callable[[], float] = time.monotonic,
        serial_factory: SerialFactory | None = None,
        max_frame: int | None = None,
        read_chunk: int = 4096,
    ) -> None:
        if not watchdog_s > 0:
            raise ValueError(f"watchdog_s={watchdog_s!r} must be positive")
        if not 0 < backoff_initial_s <= backoff_max_s:
            raise ValueError(f"need 0 < backoff_initial_s ({backoff_initial_s}) <= backoff_max_s ({backoff_max_s})")
        self.url = url
        self.team = Team.parse(team)
        self.baudrate = int(baudrate)
        self.write_timeout_s = float(write_timeout_s)
        self.watchdog_s = float(watchdog_s)
        self.backoff_initial_s = float(backoff_initial_s)
        self.backoff_max_s = float(backoff_max_s)
        self.clock = clock
        self._factory: SerialFactory = serial_factory or serial.serial_for_url
        self._reader = FrameReader() if max_frame is None else FrameReader(max_frame)
        self._read_chunk = int(read_chunk)
        self.stats = LinkStats()
        self.feedback: dict[tuple[Team, int], RobotFeedback] = {}
        """Latest feedback per (team, robot id)."""
        self.feedback_time: dict[tuple[Team, int], float] = {}
        """When each entry of :attr:`feedback` arrived (clock time, s)."""
        self.rtt_s: float | None = None
        self.last_error: str | None = None
        self._lock = threading.RLock()
        self._port: Any = None
        self._ever_open = False
        self._next_attempt = 0.0
        self._backoff = self.backoff_initial_s
        self._resync = True
        self._seq = 0
        self._halt = False
        self._known: set[tuple[Team, int]] = set()
        self._pings: dict[int, float] = {}
        self._thread: threading.Thread | None = None
        self._stop_thread = threading.Event()
        now = self.clock()
        self._last_command = now
        self._last_stop: float | None = None
        self._watchdog_tripped = False
        self._open(now, first=True)

    # ------------------------------------------------------------------------------------------------ device

    def _now(self, now: float | None) -> float:
        return self.clock() if now is None else float(now)

    def _open(self, now: float, *, first: bool = False) -> bool:
        try:
            port = self._factory(self.url, baudrate=self.baudrate, timeout=0, write_timeout=self.write_timeout_s)
        except (serial.SerialException, OSError) as e:
            self.stats.open_failures += 1
            self.last_error = f"{type(e).__name__}: {e}"
            self._next_attempt = now + self._backoff
            level = logging.WARNING if first or self.stats.open_failures == 1 else logging.DEBUG
            logger.log(level, "radio: cannot open %s (%s); retrying in %.2f s", self.url, e, self._backoff)
            self._backoff = min(2.0 * self._backoff, self.backoff_max_s)
            return False
        self._port = port
        self._backoff = self.backoff_initial_s
        self._resync = True
        self._reader.reset()
        if self._ever_open or not first:
            self.stats.reconnects += 1
            logger.warning("radio: %s open again (reconnect %d)", self.url, self.stats.reconnects)
        self._ever_open = True
        return True

    def _ensure_open(self, now: float) -> bool:
        if self._port is not None:
            return True
        if now < self._next_attempt:
            return False
        return self._open(now)

    def _lost(self, error: BaseException, now: float) -> None:
        self.stats.disconnects += 1
        self.last_error = f"{type(error).__name__}: {error}"
        logger.warning("radio: %s failed (%s); link down, reopening with backoff", self.url, error)
        port, self._port = self._port, None
        try:
            port.close()
        except Exception:  # noqa: BLE001 - a dead device may fail to close in any way
            pass
        self._backoff = self.backoff_initial_s
        self._next_attempt = now + self._backoff
        self._backoff = min(2.0 * self._backoff, self.backoff_max_s)

    def _write(self, packet: bytes, now: float) -> bool:
        if not self._ensure_open(now):
            self.stats.send_failures += 1
            return False
        data = cobs_encode(packet) + b"\x00"
        if self._resync:  # a partial frame may be on the wire: close it with a delimiter first
            data = b"\x00" + data
        try:
            written = self._port.write(data)
        except serial.SerialTimeoutException as e:
            self.stats.write_timeouts += 1
            self.stats.send_failures += 1
            self._resync = True
            self.last_error = f"{type(e).__name__}: {e}"
            logger.debug("radio: write timeout on %s", self.url)
            return False
        except (serial.SerialException, OSError) as e:
            self.stats.send_failures += 1
            self._resync = True
            self._lost(e, now)
            return False
        if written is not None and written < len(data):
            self.stats.send_failures += 1
            self._resync = True
            return False
        self._resync = False
        self.stats.frames_sent += 1
        self.stats.bytes_sent += len(data)
        return True

    @property
    def link_up(self) -> bool:
        """True while the serial device is open."""
        return self._port is not None

    @property
    def port(self) -> Any:
        """The open pyserial port, None while the link is down."""
        return self._port

    @property
    def reader_stats(self) -> FrameStats:
        """Counters of the feedback frame reader."""
        return self._reader.stats

    @property
    def dropped(self) -> int:
        """Received frames dropped (corrupt or oversized)."""
        return self._reader.stats.dropped

    @property
    def halted(self) -> bool:
        """True while HALT is in force."""
        return self._halt

    @property
    def watchdog_tripped(self) -> bool:
        """True while commands are stale and the watchdog is stopping the robots."""
        return self._watchdog_tripped

    def status(self, now: float | None = None) -> LinkStatus:
        """A snapshot of the link state and counters."""
        with self._lock:
            now = self._now(now)
            return LinkStatus(
                url=self.url,
                link_up=self.link_up,
                last_error=self.last_error,
                halted=self._halt,
                watchdog_tripped=self._watchdog_tripped,
                since_command_s=now - self._last_command,
                next_reconnect_s=None if self.link_up else max(0.0, self._next_attempt - now),
                stats=replace(self.stats),
                dropped=self.dropped,
                rtt_s=self.rtt_s,
            )

    # --------------------------------------------------------------------------------------------- commands

    def _records(self, commands: Any, robot_ids: Sequence[int] | None, chip: Iterable[int]) -> list[RadioCommand]:
        chip_ids = {int(i) for i in chip}
        if isinstance(commands, Mapping):
            robot_ids = list(commands.keys())
            commands = list(commands.values())
        try:
            rows = list(commands)
        except TypeError:
            raise RadioProtocolError(f"commands must be a sequence of rows or commands, got {commands!r}") from None
        if robot_ids is not None and len(robot_ids) != len(rows):
            raise RadioProtocolError(f"{len(rows)} commands but {len(robot_ids)} robot ids")
        records: list[RadioCommand] = []
        for i, row in enumerate(rows):
            if isinstance(row, RadioCommand):
                records.append(row)
                continue
            rid = i if robot_ids is None else robot_ids[i]
            if hasattr(row, "robot_id") and hasattr(row, "vx"):  # sslenv.types.RobotCommand
                rid = row.robot_id if robot_ids is None else rid
                record = RadioCommand.from_robot_command(row, self.team, chip=_plain_int(rid) in chip_ids)
                records.append(replace(record, robot_id=rid))
                continue
            try:
                values = list(row)
            except TypeError:
                raise RadioProtocolError(f"command {i} is neither a row {COMMAND_ROW} nor a command: {row!r}") from None
            if len(values) != len(COMMAND_ROW):
                raise RadioProtocolError(
                    f"command row {i} has {len(values)} values; expected {len(COMMAND_ROW)} {COMMAND_ROW}"
                )
            vx, vy, omega, kick, dribble = values
            records.append(
                RadioCommand(
                    robot_id=rid,
                    team=self.team,
                    vx=vx,
                    vy=vy,
                    omega=omega,
                    kick_speed=kick,
                    chip=_plain_int(rid) in chip_ids,
                    dribble=dribble,
                )
            )
        return records

    def _stop_records(self) -> tuple[RadioCommand, ...]:
        """Halted records for the robots commanded so far (at most MAX_RECORDS; HALT_ALL covers the rest)."""
        known = sorted(self._known, key=lambda k: (k[0].value, k[1]))[:MAX_RECORDS]
        return tuple(RadioCommand.stop(rid, team) for team, rid in known)

    def _send_batch(self, commands: Sequence[RadioCommand], now: float, *, halt_all: bool, watchdog: bool) -> bool:
        packet = encode_packet(
            CommandBatch(seq=self._seq, commands=tuple(commands), halt_all=halt_all, watchdog=watchdog)
        )
        self._seq = seq_next(self._seq)
        return self._write(packet, now)

    def send(
        self,
        commands: Any,
        robot_ids: Sequence[int] | None = None,
        *,
        chip: Iterable[int] = (),
        now: float | None = None,
    ) -> bool:
        """Send one command batch; feeds the watchdog.

        Args:
            commands: One of: rows of :data:`COMMAND_ROW` (an ``(N, 5)`` array as the env and
                :class:`sslenv.match.Match` use: vx, vy m/s and omega rad/s in the robot frame, kick speed
                m/s, dribbler 0–1); :class:`sslenv.types.RobotCommand` objects; :class:`RadioCommand`
                records (sent as they are); or a mapping robot id → row or RobotCommand.
            robot_ids: Robot id of each row (default 0, 1, ...); for RobotCommands it overrides their ids.
            chip: Robot ids whose kick is a chip.
            now: Time of the call (s); the clock when None.

        Returns:
            True when the frame was written; False when the link is down or the write failed (the watchdog
            is fed either way: the AI is alive).

        Raises:
            RadioProtocolError: a value is out of its wire range, not finite, or two records are for the same
                robot; nothing is sent and the watchdog is not fed.
        """
        records = self._records(commands, robot_ids, chip)
        with self._lock:
            now = self._now(now)
            packet = encode_packet(CommandBatch(seq=self._seq, commands=tuple(records)))  # validates
            self._known |= {(Team.parse(c.team), int(c.robot_id)) for c in records}
            self._last_command = now
            self._watchdog_tripped = False
            self._last_stop = None
            if self._halt:
                self.stats.halt_batches += 1
                return self._send_batch(self._stop_records(), now, halt_all=True, watchdog=False)
            self._seq = seq_next(self._seq)
            return self._write(packet, now)

    def set_halt(self, halt: bool = True, now: float | None = None) -> bool:
        """Turn HALT on or off. Turning it on sends a halt batch at once.

        While HALT is on, every batch sent (by :meth:`send` or the watchdog) has the HALT_ALL flag and only
        halted, all-zero records for every robot commanded so far.

        Returns:
            True when a halt batch was written by this call.
        """
        with self._lock:
            now = self._now(now)
            was, self._halt = self._halt, bool(halt)
            if not self._halt:
                if was:
                    logger.info("radio: HALT lifted")
                return False
            if not was:
                logger.info("radio: HALT")
            self.stats.halt_batches += 1
            return self._send_batch(self._stop_records(), now, halt_all=True, watchdog=False)

    def follow_referee(self, referee: RefereeState | RefereeCommand | int, now: float | None = None) -> bool:
        """HALT on while the referee command is HALT, off otherwise (see :meth:`set_halt`)."""
        command = referee.command if isinstance(referee, RefereeState) else RefereeCommand(int(referee))
        halt = command is RefereeCommand.HALT
        if halt == self._halt:
            return False
        return self.set_halt(halt, now=now)

    def tick(self, now: float | None = None) -> bool:
        """Watchdog step: all-stop when commands are stale; reopen a failed device when its backoff is over.

        Sends an all-stop (HALT_ALL | WATCHDOG, halted records for every robot commanded so far) when
        :meth:`send` was last called more than ``watchdog_s`` ago, and again every ``watchdog_s`` while that
        lasts. Commands count from the link's creation, so a host that never sends stops the robots too.

        Returns:
            True when an all-stop was written by this call.
        """
        with self._lock:
            now = self._now(now)
            self._ensure_open(now)
            if now - self._last_command <= self.watchdog_s:
                return False
            if not self._watchdog_tripped:
                self._watchdog_tripped = True
                logger.warning("radio: no command for %.3f s; stopping all robots", now - self._last_command)
            if self._last_stop is not None and now - self._last_stop < self.watchdog_s:
                return False
            if not self.link_up:  # nothing can be written; the first tick after a reopen sends the stop
                return False
            if not self._send_batch(self._stop_records(), now, halt_all=True, watchdog=True):
                return False
            self._last_stop = now
            self.stats.watchdog_stops += 1
            return True

    def ping(self, now: float | None = None) -> bool:
        """Send a :class:`~sslenv.protocols.radio.Ping`; its pong sets :attr:`rtt_s` in :meth:`poll`."""
        with self._lock:
            now = self._now(now)
            seq = self._seq
            token = int(now * 1e6) & 0xFFFFFFFF
            self._seq = seq_next(seq)
            self._pings[seq] = now
            if len(self._pings) > 64:
                self._pings.pop(next(iter(self._pings)))
            return self._write(encode_packet(Ping(seq=seq, token=token)), now)

    # ------------------------------------------------------------------------------------------------ receive

    def poll(self, now: float | None = None) -> list[Message]:
        """Read whatever the device has (non-blocking) and return the messages decoded, oldest first.

        Feedback records update :attr:`feedback`; a pong to one of our pings sets :attr:`rtt_s`. Corrupt
        and oversized frames are counted (:attr:`dropped`), never raised.
        """
        with self._lock:
            now = self._now(now)
            if not self._ensure_open(now):
                return []
            messages: list[Message] = []
            for _ in range(64):  # bounded: a babbling device cannot keep the caller here
                try:
                    data = self._port.read(self._read_chunk)
                except (serial.SerialException, OSError) as e:
                    self._lost(e, now)
                    break
                if not data:
                    break
                self.stats.bytes_received += len(data)
                messages.extend(self._reader.feed(data))
                if len(data) < self._read_chunk:
                    break
            for m in messages:
                if isinstance(m, Feedback):
                    for r in m.robots:
                        self.feedback[(r.team, r.robot_id)] = r
                        self.feedback_time[(r.team, r.robot_id)] = now
                elif isinstance(m, Pong) and m.ping_seq in self._pings:
                    self.rtt_s = now - self._pings.pop(m.ping_seq)
            self.stats.frames_received += len(messages)
            return messages

    # ---------------------------------------------------------------------------------------------- lifecycle

    def start_watchdog(self, period_s: float = 0.01) -> None:
        """Call :meth:`tick` every ``period_s`` seconds from a daemon thread (until :meth:`close`)."""
        if self._thread is not None and self._thread.is_alive():
            return
        self._stop_thread.clear()

        def run() -> None:
            while not self._stop_thread.wait(period_s):
                try:
                    self.tick()
                except Exception:  # noqa: BLE001 - the watchdog thread must not die
                    logger.exception("radio: watchdog tick failed")

        self._thread = threading.Thread(target=run, name=f"radio-watchdog {self.url}", daemon=True)
        self._thread.start()

    def stop_watchdog(self) -> None:
        """Stop the background thread of :meth:`start_watchdog` (if any)."""
        self._stop_thread.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None

    def close(self, *, stop_robots: bool = True) -> None:
        """Stop the watchdog thread, send a final all-stop (unless ``stop_robots`` is False) and close."""
        self.stop_watchdog()
        with self._lock:
            if stop_robots and self._port is not None:
                self._send_batch(self._stop_records(), self._now(None), halt_all=True, watchdog=False)
            if self._port is not None:
                try:
                    self._port.close()
                except Exception:  # noqa: BLE001
                    pass
                self._port = None
            self._next_attempt = float("inf")

    def __enter__(self) -> RadioLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _plain_int(value: Any) -> Any:
    try:
        return int(value)
    except (TypeError, ValueError):
        return value
