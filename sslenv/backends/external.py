"""Backends over the league's network protocols: an external simulator, and the real robots.

- :class:`ExternalSimBackend` — vision (SSL-Vision packets) and optionally the referee over UDP; robot
  commands as SSL simulation-protocol ``RobotControl`` (``protocol="simproto"``: blue port 10301, yellow 10302)
  or grSim packets (``protocol="grsim"``: port 20011); resets by teleport (``SimulatorCommand`` on port 10300
  or grSim replacements). Works with grSim, the ER-Force simulator, or the embedded simulator's
  :class:`~sslenv.backends.sim.SimulationProtocolServer`.
- :class:`RealWorldBackend` — SSL-Vision and game-controller referee multicast in, commands out through a
  radio link (anything with ``send(rows, robot_ids=...)``, e.g. :class:`sslenv.backends.radio.RadioLink`, built
  from a serial port name when given one).

Both run on a clock (``time.monotonic`` by default) and :meth:`~sslenv.backends.base.Backend.advance` waits
for the next control tick; give ``pacer`` a callable to drive time another way (e.g. stepping an in-process
simulator in lockstep). Everything binds and sends to loopback unless an ``interface`` / ``host`` is given.
Needs the protobuf runtime (``pip install 'ssl-soccer[hardware]'``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from sslenv.backends import net
from sslenv.backends.base import Backend, BackendObservation, RefereeTracker, VisionAssembler, check_rows
from sslenv.field import FieldGeometry, get_field
from sslenv.protocols import league
from sslenv.robots import RobotSpec, team_specs
from sslenv.types import RefereeCommand, RefereeState, Stage, Team

__all__ = ["NetworkBackend", "ExternalSimBackend", "RealWorldBackend", "RealTimePacer"]

Clock = Callable[[], float]


class RealTimePacer:
    """Waits until the next tick of a fixed period on a clock (sleeps; catches up without bursts if late).

    Args:
        period_s: Tick period (s).
        clock: Monotonic clock (s).
        sleep: Sleep function.
    """

    def __init__(self, period_s: float, clock: Clock = time.monotonic, sleep: Callable[[float], None] = time.sleep):
        self.period_s = period_s
        self.clock = clock
        self.sleep = sleep
        self.next_tick: float | None = None
        self.late = 0

    def __call__(self) -> None:
        now = self.clock()
        if self.next_tick is None:
            self.next_tick = now
        self.next_tick += self.period_s
        delay = self.next_tick - now
        if delay > 0:
            self.sleep(delay)
        else:
            self.late += 1
            self.next_tick = now


class NetworkBackend(Backend):
    """What the network backends share: vision and referee receivers, frame assembly, the referee tracker.

    Args:
        field: The field (preset name or geometry). A geometry packet received later is kept in
            :attr:`received_geometry`; the backend's field does not change under a running team.
        blue_robots: Blue robot specs (``"omni"``, ``"diff"``, ``"mixed"`` or a list).
        yellow_robots: Yellow robot specs.
        n_robots: Robots per team (default: the field's).
        robot_ids: Per team, the league robot id of each team index (default: index = id).
        vision_port: SSL-Vision port (league: 10006).
        vision_group: SSL-Vision multicast group (league ``224.5.23.2``), None for unicast.
        referee_port: Referee port (league: 10003), None for no referee (the state stays as ``referee_default``).
        referee_group: Referee multicast group (league ``224.5.23.1``), None for unicast.
        interface: Interface to receive on (loopback by default).
        allowed_sources: Accepted senders (default: loopback only on the loopback interface).
        max_datagram_bytes: Bound on a datagram.
        clock: The backend's clock (s).
        timestamps: ``"receipt"`` (frame times moved onto ``clock``) or ``"sender"``.
        control_dt: Control period (s).
        kick_max_speed: Kick speed of the rules (m/s; default the field's).
        half_duration_s: Length of a half (s).
        pacer: Called by :meth:`advance` (default: a :class:`RealTimePacer` on ``clock``).
        wait_s: :meth:`frames` waits up to this long for a first datagram when none is waiting (s).
        sync_referee: Lockstep with a simulator that sends a referee packet after each step's vision packets
            (the embedded :class:`~sslenv.backends.sim.SimulationProtocolServer` does, on the shared clock):
            :meth:`frames` waits (up to ``wait_s``) until the referee packet of the current time has arrived, so
            a late loopback delivery cannot make a step miss its frames.
        referee_default: The referee state before any referee packet (default: FORCE_START in the first half,
            for playing without a game controller).
    """

    def __init__(
        self,
        *,
        field: str | FieldGeometry = "cmdragons2002",
        blue_robots: str | Sequence[RobotSpec] = "omni",
        yellow_robots: str | Sequence[RobotSpec] = "omni",
        n_robots: int | None = None,
        robot_ids: Mapping[Team, Sequence[int]] | None = None,
        vision_port: int | None = net.VISION_PORT,
        vision_group: str | None = net.VISION_GROUP,
        referee_port: int | None = net.REFEREE_PORT,
        referee_group: str | None = net.REFEREE_GROUP,
        interface: str = net.LOOPBACK,
        allowed_sources: Sequence[str] | None = None,
        max_datagram_bytes: int = net.MAX_DATAGRAM_BYTES,
        clock: Clock = time.monotonic,
        timestamps: str = "receipt",
        control_dt: float = 1.0 / 60.0,
        kick_max_speed: float | None = None,
        half_duration_s: float = 300.0,
        pacer: Callable[[], Any] | None = None,
        wait_s: float = 0.0,
        sync_referee: bool = False,
        referee_default: RefereeState | None = None,
    ) -> None:
        self.field = get_field(field)
        n = self.field.robots_per_team if n_robots is None else n_robots
        self.blue_specs = team_specs(blue_robots, n)
        self.yellow_specs = team_specs(yellow_robots, n)
        self.control_dt = control_dt
        self.kick_max_speed = self.field.kick_max_speed if kick_max_speed is None else kick_max_speed
        self.half_duration_s = half_duration_s
        self.clock = clock
        self.wait_s = wait_s
        self.sync_referee = sync_referee
        self.robot_ids = {t: tuple(int(i) for i in ids) for t, ids in (robot_ids or {}).items()}
        common = {
            "interface": interface,
            "allowed_sources": allowed_sources,
            "max_datagram_bytes": max_datagram_bytes,
            "clock": clock,
            "timestamps": timestamps,
        }
        self.vision = net.VisionReceiver(vision_port, vision_group, field_template=self.field, **common)  # type: ignore[arg-type]
        self.referee = (
            net.RefereeReceiver(referee_port, referee_group, **common)  # type: ignore[arg-type]
            if referee_port is not None
            else None
        )
        self.referee_default = referee_default or RefereeState(
            command=RefereeCommand.FORCE_START,
            stage=Stage.NORMAL_FIRST_HALF,
            stage_time_left=half_duration_s,
            ball_in_play=True,
        )
        self.assembler = VisionAssembler(len(self.blue_specs), len(self.yellow_specs), self.robot_ids)
        self.tracker = RefereeTracker()
        self.pacer = pacer if pacer is not None else RealTimePacer(control_dt, clock)
        self._state = self.referee_default
        self._ball: tuple[float, float] | None = None
        self._last_frame_time = -math.inf

    @property
    def received_geometry(self) -> FieldGeometry | None:
        """The field of the last geometry packet, if any."""
        return self.vision.geometry

    def reset(self, seed: int | None = None) -> None:
        """Forget everything received (seed unused: the world is not ours to seed)."""
        self.vision.reset()
        if self.referee is not None:
            self.referee.reset()
        self.assembler.reset()
        self.tracker.reset()
        self._state = self.referee_default
        self._ball = None
        self._last_frame_time = -math.inf
        if isinstance(self.pacer, RealTimePacer):
            self.pacer.next_tick = None

    def _sockets(self) -> list[Any]:
        return [s for s in (self.vision.socket, self.referee.socket if self.referee else None) if s is not None]

    def frames(self) -> BackendObservation:
        """Read every waiting datagram (after waiting up to ``wait_s`` for one when none is waiting)."""
        if self.wait_s > 0 and not self.sync_referee:
            net.wait_any(self._sockets(), self.wait_s)
        received = self.vision.poll()
        if self.referee is not None:
            self.referee.poll()
            if self.sync_referee:
                received += self._sync(self.clock())
        frames = tuple(self.assembler.rename(f) for f in received)
        vision = tuple(self.assembler.assemble(frames))
        for vf in vision:
            if vf.balls.shape[0]:
                self._ball = (float(vf.balls[0, 0]), float(vf.balls[0, 1]))
                self._last_frame_time = vf.t_capture
        now = self.clock()
        state = self.referee_default
        if self.referee is not None and self.referee.packet is not None:
            state = self.referee.state
        events: list[str] = []
        if self.referee is not None and self.referee.packet is not None:
            state, events = self.tracker.update(state, self._ball, now)
            left = state.stage_time_left
            running = state.stage in (Stage.NORMAL_FIRST_HALF, Stage.NORMAL_SECOND_HALF, Stage.NORMAL_HALF_TIME)
            if self.referee.received_time is not None and running and state.command is not RefereeCommand.HALT:
                # the packet's time left, counted down to now
                left -= max(now - self.referee.received_time, 0.0)
                if abs(left - state.stage_time_left) > 1e-9:
                    state = replace(state, stage_time_left=left)
        else:
            left = state.stage_time_left
        self._state = state
        self._drain()
        return BackendObservation(now, frames, vision, state, left, tuple(events))

    def _sync(self, now: float) -> list:
        """Wait (up to ``wait_s``) for the referee packet sent at ``now``; the vision frames read meanwhile."""
        assert self.referee is not None
        frames = []
        deadline = time.monotonic() + self.wait_s
        while self.referee.packet is None or self.referee.packet.packet_time < now - 2e-6:  # us on the wire
            left = deadline - time.monotonic()
            if left <= 0 or not net.wait_any(self._sockets(), left):
                break
            frames += self.vision.poll()
            self.referee.poll()
        return frames

    def _drain(self) -> None:
        """Read replies to commands (subclasses)."""

    def advance(self) -> None:
        """Wait for the next control tick (or call the pacer)."""
        self.pacer()

    def close(self) -> None:
        """Close the sockets."""
        self.vision.close()
        if self.referee is not None:
            self.referee.close()

    def _rows(
        self, team: Team | str, rows: np.ndarray | Sequence[Sequence[float]]
    ) -> tuple[Team, np.ndarray, list[int]]:
        team = Team.parse(team)
        arr = check_rows(rows, self.team_size(team))
        ids = list(self.robot_ids.get(team, range(len(arr))))
        return team, arr, ids


class ExternalSimBackend(NetworkBackend):
    """An external simulator over UDP (see the module docstring; :class:`NetworkBackend` for the receiving
    arguments).

    Args:
        protocol: ``"simproto"`` (SSL simulation protocol) or ``"grsim"``.
        host: The simulator's address (loopback by default).
        control_port: Simulation-protocol control port (10300), for teleports.
        blue_port: Blue robot-control port (10301).
        yellow_port: Yellow robot-control port (10302).
        grsim_port: grSim's command port (20011).
        global_velocity: Send ``MoveGlobalVelocity`` (field frame, turned with the last seen orientation)
            instead of ``MoveLocalVelocity``.
        dribbler_max_rpm: The rpm a dribble of 1 is sent as.
        **kwargs: :class:`NetworkBackend` arguments.
    """

    def __init__(
        self,
        protocol: str = "simproto",
        *,
        host: str = net.LOOPBACK,
        control_port: int = net.SIM_CONTROL_PORT,
        blue_port: int = net.SIM_BLUE_PORT,
        yellow_port: int = net.SIM_YELLOW_PORT,
        grsim_port: int = net.GRSIM_COMMAND_PORT,
        global_velocity: bool = False,
        dribbler_max_rpm: float = league.DRIBBLER_MAX_RPM,
        **kwargs: Any,
    ) -> None:
        if protocol not in ("simproto", "grsim"):
            raise ValueError(f"protocol must be 'simproto' or 'grsim', got {protocol!r}")
        super().__init__(**kwargs)
        self.protocol = protocol
        self.global_velocity = global_velocity
        self.dribbler_max_rpm = dribbler_max_rpm
        if protocol == "simproto":
            self.senders = {
                Team.BLUE: net.UdpSender(host, blue_port),
                Team.YELLOW: net.UdpSender(host, yellow_port),
            }
            self.control = net.UdpSender(host, control_port)
        else:
            grsim = net.UdpSender(host, grsim_port)
            self.senders = {Team.BLUE: grsim, Team.YELLOW: grsim}
            self.control = grsim
        self.responses = 0
        self.sim_errors: list[str] = []

    def reset(
        self,
        seed: int | None = None,
        *,
        robots: Mapping[tuple[Team, int], tuple[float, float, float]] | None = None,
        ball: tuple[float, float, float, float] | None = None,
    ) -> None:
        """Forget what was received; place robots and ball by teleport when given (league frame)."""
        super().reset(seed)
        if robots or ball is not None:
            self.teleport(robots or {}, ball)

    def teleport(
        self,
        robots: Mapping[tuple[Team, int], tuple[float, float, float]],
        ball: tuple[float, float, float, float] | None = None,
    ) -> bool:
        """Teleport robots ((team, team index) → x, y, θ) and/or the ball (x, y, vx, vy); True if sent."""
        mapped = {}
        for (team, k), pose in robots.items():
            team = Team.parse(team)
            ids = self.robot_ids.get(team)
            mapped[(team, ids[k] if ids else int(k))] = tuple(float(v) for v in pose)
        teleport = league.Teleport(mapped, None if ball is None else tuple(float(v) for v in ball))  # type: ignore[arg-type]
        if self.protocol == "simproto":
            return self.control.send(league.encode_simulator_command(teleport))
        return self.control.send(league.encode_grsim_replacement(teleport))

    def send(self, team: Team | str, rows: np.ndarray | Sequence[Sequence[float]]) -> None:
        """Send ``team``'s commands (one datagram)."""
        team, arr, ids = self._rows(team, rows)
        if self.protocol == "grsim":
            data = league.encode_grsim_commands(team, arr, ids, self.clock())
        else:
            orientations = None
            if self.global_velocity:
                offset = 0 if team is Team.BLUE else self.n_blue
                th = self.assembler._orientation[offset : offset + len(arr)]
                orientations = [float(v) for v in th]
            data = league.encode_robot_control(
                arr, ids, dribbler_max_rpm=self.dribbler_max_rpm, orientations=orientations
            )
        self.senders[team].send(data)

    def _drain(self) -> None:
        if self.protocol != "simproto":
            return
        for sender in (*self.senders.values(), self.control):
            for data in sender.receive():
                self.responses += 1
                try:
                    errors, _ = league.decode_robot_control_response(data)
                except league.ProtocolError:
                    continue
                if errors:
                    self.sim_errors.extend(errors)
                    del self.sim_errors[:-100]

    def close(self) -> None:
        """Close every socket."""
        super().close()
        for sender in {id(s): s for s in (*self.senders.values(), self.control)}.values():
            sender.close()


class RealWorldBackend(NetworkBackend):
    """The real robots: SSL-Vision and referee multicast in, a radio link out (see the module docstring;
    :class:`NetworkBackend` for the receiving arguments).

    Args:
        radio: The radio link: an object with ``send(rows, robot_ids=...)`` (and optionally
            ``follow_referee(state)``, ``close()``), e.g. :class:`sslenv.backends.radio.RadioLink`; or None.
        serial: A serial port (``"/dev/ttyUSB0"``, ``"loop://"``) to open a ``RadioLink`` on when ``radio`` is
            None (imported only then; needs pyserial); its watchdog thread is started (all-stop when commands go
            stale).
        team: The team the radio commands.
        **kwargs: :class:`NetworkBackend` arguments.

    Raises:
        ValueError: with neither ``radio`` nor ``serial``.
    """

    def __init__(
        self, radio: Any = None, *, serial: str | None = None, team: Team | str = Team.BLUE, **kwargs: Any
    ) -> None:
        super().__init__(**kwargs)
        self.team = Team.parse(team)
        if radio is None:
            if serial is None:
                raise ValueError("RealWorldBackend needs a radio link object or a serial port")
            from sslenv.backends.radio import RadioLink

            radio = RadioLink(serial, team=self.team)
            radio.start_watchdog()  # robots stop even when this process hangs between commands
        self.radio = radio

    def frames(self) -> BackendObservation:
        """As :meth:`NetworkBackend.frames`; the radio is told the referee state (HALT stops the robots)."""
        obs = super().frames()
        follow = getattr(self.radio, "follow_referee", None)
        if follow is not None:
            follow(obs.referee)
        return obs

    def send(self, team: Team | str, rows: np.ndarray | Sequence[Sequence[float]]) -> None:
        """Send the team's commands over the radio.

        Raises:
            ValueError: for the other team (it is not ours to command).
        """
        team, arr, ids = self._rows(team, rows)
        if team is not self.team:
            raise ValueError(f"this backend commands the {self.team.value} robots, not {team.value}")
        self.radio.send(arr, robot_ids=ids)

    def advance(self) -> None:
        """Feed the radio's watchdog check (``tick()``, when the link has one), then wait for the next tick."""
        tick = getattr(self.radio, "tick", None)
        if tick is not None:
            tick()
        super().advance()

    def close(self) -> None:
        """Close the sockets and the radio link (which stops the robots)."""
        super().close()
        closer = getattr(self.radio, "close", None)
        if closer is not None:
            closer()
