"""The embedded simulator as a backend, and as a league-protocol simulator other software can play in.

- :class:`SimBackend` — the pymunk :class:`~sslenv.match.Match` behind the :class:`~sslenv.backends.base.Backend`
  interface, stepped in lockstep (one :meth:`SimBackend.advance` = one control period). Seeded like the
  environment: the same seed gives the same match as ``SSLSoccerEnv.reset(seed=...)``.
- :class:`MatchPublisher` — publishes a match's delivered vision frames as SSL-Vision packets (and its
  geometry), and its referee state as game-controller packets; loopback multicast by default.
- :class:`SimulationProtocolServer` — the embedded simulator with the league's simulator ports: it accepts
  SSL simulation-protocol ``RobotControl`` on the blue (10301) and yellow (10302) ports, ``SimulatorCommand``
  teleports on the control port (10300), optionally grSim packets, and publishes vision and referee through a
  :class:`MatchPublisher`. Step it yourself (:meth:`SimulationProtocolServer.step`, lockstep) or let it run in
  real time (:meth:`SimulationProtocolServer.run`).

The publisher and the server need the protobuf runtime (``pip install 'ssl-soccer[hardware]'``), imported when
they are built; :class:`SimBackend` needs nothing beyond the simulator.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from sslenv.backends.base import Backend, BackendObservation, check_rows
from sslenv.config import PhysicsConfig, RealismConfig, RefereeConfig, get_realism
from sslenv.field import FieldGeometry, get_field
from sslenv.match import Match
from sslenv.robots import RobotSpec, team_specs
from sslenv.types import DetectionFrame, RefereeCommand, Team

if TYPE_CHECKING:
    from sslenv.backends.net import RefereePublisher, UdpReceiver, VisionPublisher

__all__ = ["SimBackend", "MatchPublisher", "SimulationProtocolServer"]

RobotKey = Any  # (Team, robot id) or a world robot index


class SimBackend(Backend):
    """The embedded simulator (see the module docstring).

    Args:
        field: Field preset name or geometry.
        realism: Realism preset name or config.
        blue_robots: ``"omni"``, ``"diff"``, ``"mixed"`` or a list of :class:`~sslenv.robots.RobotSpec`.
        yellow_robots: Likewise.
        n_robots: Robots per team (default: the field's).
        half_duration_s: Length of a half (s); default the referee config's.
        physics: Physics parameters.
        referee: Referee parameters.
        seed: Seed of the first match (as the environment's ``reset(seed=...)``).
    """

    def __init__(
        self,
        field: str | FieldGeometry = "cmdragons2002",
        realism: str | RealismConfig = "cmdragons2002",
        blue_robots: str | Sequence[RobotSpec] = "omni",
        yellow_robots: str | Sequence[RobotSpec] = "omni",
        n_robots: int | None = None,
        half_duration_s: float | None = None,
        physics: PhysicsConfig | None = None,
        referee: RefereeConfig | None = None,
        seed: int | None = None,
    ) -> None:
        self.field = get_field(field)
        self.realism = get_realism(realism)
        n = self.field.robots_per_team if n_robots is None else n_robots
        self.physics_config = physics or PhysicsConfig()
        referee_config = referee or RefereeConfig()
        if half_duration_s is not None:
            referee_config = replace(referee_config, half_duration_s=half_duration_s)
        self.referee_config = referee_config
        self.blue_specs = team_specs(blue_robots, n)
        self.yellow_specs = team_specs(yellow_robots, n)
        self.match = Match(
            self.field, self.blue_specs, self.yellow_specs, self.realism, self.physics_config, referee_config
        )
        self.control_dt = self.physics_config.dt
        self.kick_max_speed = self.match.world.kick_max_speed
        self.ball_decel = self.physics_config.ball_rolling_decel
        self.half_duration_s = referee_config.half_duration_s
        self._root_seed = np.random.SeedSequence(seed)
        self._commands = np.zeros((self.match.n_robots, 5))
        self._events: list[str] = []
        self.last_events: list[str] = []
        self._started = False

    # ----------------------------------------------------------------------------------------- helpers
    def index(self, key: RobotKey) -> int:
        """World robot index (blue first) of ``(team, id)`` or of an index.

        Raises:
            ValueError: for a robot this match does not have.
        """
        if isinstance(key, (int, np.integer)):
            index = int(key)
        else:
            team, rid = key
            team = Team.parse(team)
            n = self.n_blue if team is Team.BLUE else self.n_yellow
            if not 0 <= int(rid) < n:
                raise ValueError(f"{team.value} robot {rid} does not exist (ids 0..{n - 1})")
            index = int(rid) + (0 if team is Team.BLUE else self.n_blue)
        if not 0 <= index < self.match.n_robots:
            raise ValueError(f"robot index {index} out of range 0..{self.match.n_robots - 1}")
        return index

    def _rows_of(self, team: Team) -> slice:
        return slice(0, self.n_blue) if team is Team.BLUE else slice(self.n_blue, self.match.n_robots)

    @property
    def time(self) -> float:
        """Simulation time (s)."""
        return self.match.time

    # ----------------------------------------------------------------------------------------- Backend
    def reset(
        self,
        seed: int | None = None,
        *,
        kickoff: Team | str = Team.BLUE,
        robots: Mapping[RobotKey, tuple[float, float, float]] | None = None,
        ball: tuple[float, ...] | None = None,
        command: RefereeCommand | str | None = None,
        blue_on_positive_half: bool = False,
    ) -> None:
        """A new match, seeded as ``SSLSoccerEnv.reset(seed=...)`` (a new episode of the same seed otherwise).

        Args:
            seed: Re-seed.
            kickoff: Team taking the first kickoff.
            robots: Poses (x, y, θ; league frame, m, rad) by ``(team, id)`` or world index.
            ball: Ball (x, y) or (x, y, vx, vy).
            command: Start with this referee command instead of the kickoff.
            blue_on_positive_half: Blue defends +x in the first half.
        """
        if seed is not None:
            self._root_seed = np.random.SeedSequence(seed)
        episode_seed = self._root_seed.spawn(1)[0]
        match_seed, _ = episode_seed.spawn(2)
        if isinstance(command, str):
            command = RefereeCommand[command.upper()]
        poses = {self.index(k): tuple(float(v) for v in pose) for k, pose in (robots or {}).items()}
        self.match.reset(
            match_seed,
            Team.parse(kickoff),
            robots=poses,  # type: ignore[arg-type]
            ball=None if ball is None else tuple(float(v) for v in ball),
            command=command,
            blue_on_positive_half=blue_on_positive_half,
        )
        self._commands.fill(0.0)
        self._events = []
        self._started = True

    def _check_started(self) -> None:
        if not self._started:
            raise RuntimeError("call reset() first")

    def frames(self) -> BackendObservation:
        """The frames delivered at the last step, the referee state and the simulation time."""
        self._check_started()
        m = self.match
        vision = tuple(m.frames)
        frames = tuple(f.to_detection_frame(m.n_blue) for f in vision)
        events, self._events = tuple(self._events), []
        return BackendObservation(m.time, frames, vision, m.referee.state, m.referee.time_left, events)

    def send(self, team: Team | str, rows: np.ndarray | Sequence[Sequence[float]]) -> None:
        """Commands for the next step (a team that sends nothing stands still)."""
        team = Team.parse(team)
        self._commands[self._rows_of(team)] = check_rows(rows, self.team_size(team))

    def advance(self) -> None:
        """One simulation step with the commands sent since the last one."""
        self._check_started()
        self.last_events = self.match.step(self._commands)
        self._events.extend(self.last_events)
        self._commands.fill(0.0)

    @property
    def match_over(self) -> bool:
        """True once the second half has ended."""
        return self.match.match_over

    # ----------------------------------------------------------------------------------------- extras
    def teleport(
        self,
        robots: Mapping[RobotKey, tuple[float, float, float]] | None = None,
        ball: tuple[float, ...] | None = None,
    ) -> list[str]:
        """Place robots and/or the ball now (league frame; a NaN orientation keeps the robot's).

        Returns:
            Error codes for what could not be placed (outside the field, unknown robot).
        """
        self._check_started()
        m = self.match
        w = m.world
        errors = []
        for key, (x, y, th) in (robots or {}).items():
            try:
                i = self.index(key)
                if not math.isfinite(th):
                    th = float(w.robots[i, 2])
                m._check_robot_pose(i, (x, y, th))
            except ValueError:
                errors.append("TELEPORT_ROBOT_REJECTED")
                continue
            w.place_robot(i, x, y, th)
        if ball is not None:
            b = tuple(float(v) for v in ball)
            try:
                m._check_ball(b)
            except ValueError:
                errors.append("TELEPORT_BALL_REJECTED")
            else:
                w.place_ball(*b)
                m.referee.note_ball_placed(w)
        return errors

    def orientations(self, team: Team | str) -> np.ndarray:
        """True orientations of ``team``'s robots (rad), id order."""
        return self.match.world.robots[self._rows_of(Team.parse(team)), 2].copy()

    def dribbler_contacts(self, team: Team | str) -> dict[int, bool]:
        """Robot id → holds the ball on its dribbler."""
        team = Team.parse(team)
        holder = self.match.world.holder
        first = 0 if team is Team.BLUE else self.n_blue
        return {k: holder == first + k for k in range(self.team_size(team))}


# ============================================================================================== publisher
def _split_by_camera(frame: DetectionFrame, field: FieldGeometry, overlap: float) -> list[DetectionFrame]:
    """One frame per camera strip (along x), each with the detections in its strip ± ``overlap``."""
    n = field.cameras
    if n <= 1:
        return [frame]
    strip = field.length / n
    out = []
    for cam in range(n):
        lo = -field.half_length + cam * strip - overlap
        hi = lo + strip + 2 * overlap
        if cam == 0:
            lo = -math.inf
        if cam == n - 1:
            hi = math.inf
        out.append(
            DetectionFrame(
                frame.frame_number,
                frame.t_capture,
                frame.t_sent,
                cam,
                tuple(b for b in frame.balls if lo <= b.x < hi),
                tuple(r for r in frame.robots_blue if lo <= r.x < hi),
                tuple(r for r in frame.robots_yellow if lo <= r.x < hi),
            )
        )
    return out


class MatchPublisher:
    """Publishes a running match as SSL-Vision and referee packets (loopback multicast by default).

    Call :meth:`publish` after each step: every frame delivered at that step goes out as one detection packet
    (or one per camera strip with ``split_cameras``), the geometry every ``geometry_every_s``, the referee
    state every ``referee_every_s`` (0: every call).

    Args:
        match: The match.
        vision: (host, port) of the vision stream (league: ``224.5.23.2:10006``).
        referee: (host, port) of the referee stream (default: the league's ``224.5.23.1:10003``), or False for
            none.
        interface: Interface for multicast (loopback by default).
        time_offset: Added to the simulation time in every packet (s); e.g. ``time.time()`` at the start to
            send UNIX-like times.
        geometry_every_s: Simulated seconds between geometry packets.
        referee_every_s: Simulated seconds between referee packets (0: every call).
        split_cameras: One packet per camera strip, like SSL-Vision with several cameras.
        camera_overlap: Overlap of neighbouring camera strips (m).
        ball_radius: Ball radius in the geometry (m).
        max_robot_radius: Robot radius in the geometry (m).
    """

    def __init__(
        self,
        match: Match,
        vision: tuple[str, int] | None = None,
        referee: tuple[str, int] | None | bool = None,
        interface: str | None = None,
        *,
        time_offset: float = 0.0,
        geometry_every_s: float = 1.0,
        referee_every_s: float = 0.0,
        split_cameras: bool = False,
        camera_overlap: float = 0.2,
        ball_radius: float | None = None,
        max_robot_radius: float | None = None,
    ) -> None:
        from sslenv.backends import net

        self.match = match
        interface = net.LOOPBACK if interface is None else interface
        vhost, vport = vision if vision is not None else (net.VISION_GROUP, net.VISION_PORT)
        self.vision: VisionPublisher = net.VisionPublisher(vhost, vport, interface, time_offset=time_offset)
        self.referee: RefereePublisher | None = None
        if referee is not False:
            rhost, rport = referee if isinstance(referee, tuple) else (net.REFEREE_GROUP, net.REFEREE_PORT)
            self.referee = net.RefereePublisher(rhost, rport, interface, time_offset=time_offset)
        self.time_offset = time_offset
        self.geometry_every_s = geometry_every_s
        self.referee_every_s = referee_every_s
        self.split_cameras = split_cameras
        self.camera_overlap = camera_overlap
        self.ball_radius = match.physics_config.ball_radius if ball_radius is None else ball_radius
        self.max_robot_radius = max(s.radius for s in match.specs) if max_robot_radius is None else max_robot_radius
        self.packets = 0
        self.reset()

    def reset(self) -> None:
        """Send the geometry and the referee state with the next :meth:`publish`."""
        self._next_geometry = -math.inf
        self._next_referee = -math.inf

    def publish(self) -> int:
        """Send what the last step delivered; the number of packets sent."""
        m = self.match
        now = m.time
        sent = 0
        if now >= self._next_geometry:
            self._next_geometry = now + self.geometry_every_s
            sent += self.vision.publish(
                None, m.field, ball_radius_m=self.ball_radius, max_robot_radius_m=self.max_robot_radius
            )
        for vf in m.frames:
            frame = vf.to_detection_frame(m.n_blue)
            parts = _split_by_camera(frame, m.field, self.camera_overlap) if self.split_cameras else [frame]
            for part in parts:
                sent += self.vision.publish(part)
        if self.referee is not None and now >= self._next_referee - 1e-9:
            self._next_referee = now + self.referee_every_s
            sent += self.referee.publish(m.referee.state, now)
        self.packets += sent
        return sent

    def close(self) -> None:
        """Close the sockets."""
        self.vision.close()
        if self.referee is not None:
            self.referee.close()


# ============================================================================================== server
class SimulationProtocolServer:
    """The embedded simulator behind the league's simulator ports (see the module docstring).

    Robot-control datagrams are answered with a ``RobotControlResponse`` (errors, dribbler contact), control
    datagrams with a ``SimulatorResponse``. A robot keeps its last command until a new one comes or
    ``command_timeout_s`` of simulated time passed without one (then it stops). ``MoveGlobalVelocity`` is turned
    into the robot frame with the robot's true orientation; wheel velocities are not supported (reported as an
    error); a chip kicks flat with the horizontal part of its speed.

    Args:
        sim: The simulator (a :class:`SimBackend`, reset by :meth:`reset`).
        host: Address the command ports bind to (loopback by default).
        control_port: Simulator control (league: 10300; 0 = any free port).
        blue_port: Blue robot control (league: 10301; 0 = any free port).
        yellow_port: Yellow robot control (league: 10302; 0 = any free port).
        grsim_port: Also accept ``grSim_Packet`` commands and replacements here (grSim: 20011); None = off.
        vision: (host, port) of the published vision (league ``224.5.23.2:10006``).
        referee: (host, port) of the published referee (league ``224.5.23.1:10003``), or False for none.
        interface: Interface for multicast publishing (loopback by default).
        allowed_sources: Accepted command senders (default: loopback only when ``host`` is loopback).
        command_timeout_s: Simulated seconds a command is held without a new one.
        dribbler_max_rpm: The rpm a dribble of 1 corresponds to.
        lockstep_wait_s: In :meth:`step`, when commands came before but none is waiting, wait up to this long for
            one (lockstep with a client in the same loop; 0 = never wait).
        publish_kwargs: More :class:`MatchPublisher` keywords (``time_offset``, ``split_cameras``, ...).
    """

    def __init__(
        self,
        sim: SimBackend,
        *,
        host: str | None = None,
        control_port: int | None = None,
        blue_port: int | None = None,
        yellow_port: int | None = None,
        grsim_port: int | None = None,
        vision: tuple[str, int] | None = None,
        referee: tuple[str, int] | None | bool = None,
        interface: str | None = None,
        allowed_sources: Sequence[str] | None = None,
        command_timeout_s: float = 0.5,
        dribbler_max_rpm: float | None = None,
        lockstep_wait_s: float = 0.0,
        **publish_kwargs: Any,
    ) -> None:
        from sslenv.backends import net
        from sslenv.protocols import league

        self._net = net
        self._league = league
        self.sim = sim
        host = net.LOOPBACK if host is None else host
        kw = {"allowed_sources": allowed_sources}
        self.control: UdpReceiver = net.UdpReceiver(
            net.SIM_CONTROL_PORT if control_port is None else control_port, None, host, **kw
        )
        self.ports: dict[Team, UdpReceiver] = {
            Team.BLUE: net.UdpReceiver(net.SIM_BLUE_PORT if blue_port is None else blue_port, None, host, **kw),
            Team.YELLOW: net.UdpReceiver(net.SIM_YELLOW_PORT if yellow_port is None else yellow_port, None, host, **kw),
        }
        self.grsim: UdpReceiver | None = (
            net.UdpReceiver(grsim_port, None, host, **kw) if grsim_port is not None else None
        )
        self.publisher = MatchPublisher(sim.match, vision, referee, interface, **publish_kwargs)  # type: ignore[arg-type]
        self.command_timeout_s = command_timeout_s
        self.lockstep_wait_s = lockstep_wait_s
        self.dribbler_max_rpm = league.DRIBBLER_MAX_RPM if dribbler_max_rpm is None else dribbler_max_rpm
        self.errors: list[str] = []
        self.received = {Team.BLUE: 0, Team.YELLOW: 0}
        self._held = {t: np.zeros((sim.team_size(t), 5)) for t in Team}
        self._held_time = {t: np.full(sim.team_size(t), -math.inf) for t in Team}

    @property
    def time(self) -> float:
        """Simulation time (s), the clock of the published packets (before their ``time_offset``)."""
        return self.sim.time

    @property
    def control_port(self) -> int:
        """The bound simulator-control port."""
        return self.control.port

    def port(self, team: Team | str) -> int:
        """The bound robot-control port of ``team``."""
        return self.ports[Team.parse(team)].port

    def reset(self, seed: int | None = None, **options: Any) -> None:
        """A new match (``SimBackend.reset`` keywords) and publish its first state."""
        self.sim.reset(seed, **options)
        for t in Team:
            self._held[t].fill(0.0)
            self._held_time[t].fill(-math.inf)
        self.publisher.reset()
        self.publisher.publish()

    # ----------------------------------------------------------------------------------------- receiving
    def _note(self, errors: Sequence[str]) -> None:
        if errors:
            self.errors.extend(errors)
            del self.errors[:-100]

    def _robot_control(self, team: Team, data: bytes) -> list[str]:
        league = self._league
        try:
            commands = league.decode_robot_control(data)
        except league.ProtocolError as exc:
            self.ports[team].stats.drop(exc.reason)
            return [f"DECODE_{exc.reason.upper()}"]
        self.ports[team].stats.accepted += 1
        rows, errors = league.robot_control_rows(
            commands,
            self.sim.orientations(team),
            dribbler_max_rpm=self.dribbler_max_rpm,
            previous=self._held[team],
        )
        now = self.sim.time
        for rid, row in rows.items():
            self._held[team][rid] = row
            self._held_time[team][rid] = now
        self.received[team] += 1
        return errors

    def _simulator_command(self, data: bytes) -> list[str]:
        league = self._league
        try:
            teleport = league.decode_simulator_command(data)
        except league.ProtocolError as exc:
            self.control.stats.drop(exc.reason)
            return [f"DECODE_{exc.reason.upper()}"]
        self.control.stats.accepted += 1
        errors = [f"UNSUPPORTED_{u.upper()}" for u in teleport.unsupported]
        errors += self.sim.teleport(teleport.robots, teleport.ball)
        if teleport.robots:
            for (team, rid), _ in teleport.robots.items():
                if 0 <= rid < len(self._held[team]):
                    self._held[team][rid] = 0.0
        return errors

    def _grsim(self, data: bytes) -> None:
        league = self._league
        assert self.grsim is not None
        try:
            packet = league.decode_grsim_packet(data)
        except league.ProtocolError as exc:
            self.grsim.stats.drop(exc.reason)
            self._note([f"GRSIM_DECODE_{exc.reason.upper()}"])
            return
        self.grsim.stats.accepted += 1
        if packet.team is not None:
            now = self.sim.time
            held = self._held[packet.team]
            for rid, row in packet.commands.items():
                if rid < len(held):
                    held[rid] = row
                    self._held_time[packet.team][rid] = now
            self.received[packet.team] += 1
        if packet.teleport is not None:
            self._note(self.sim.teleport(packet.teleport.robots, packet.teleport.ball))

    def receive(self) -> None:
        """Take every command and teleport waiting on the ports (never raises for a datagram; blocks only with
        ``lockstep_wait_s``)."""
        league = self._league
        if self.lockstep_wait_s > 0 and any(self.received.values()) and not self.wait(0.0):
            self.wait(self.lockstep_wait_s)  # a client that sends every step: its command is on the way
        for data, addr, _ in self.control.receive():
            errors = self._simulator_command(data)
            self._note(errors)
            self.control.reply(league.encode_simulator_response(errors), addr)
        for team, sock in self.ports.items():
            for data, addr, _ in sock.receive():
                errors = self._robot_control(team, data)
                self._note(errors)
                sock.reply(league.encode_robot_control_response(errors, self.sim.dribbler_contacts(team)), addr)
        if self.grsim is not None:
            for data, _, _ in self.grsim.receive():
                self._grsim(data)

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for a datagram on any command port."""
        return self._net.wait_any([self.control, *self.ports.values(), self.grsim], timeout)

    # ----------------------------------------------------------------------------------------- stepping
    def step(self) -> list[str]:
        """Take the waiting commands, step the simulation once and publish what it delivered.

        Returns:
            The referee events of the step.
        """
        self.receive()
        now = self.sim.time
        for team in Team:
            stale = now - self._held_time[team] > self.command_timeout_s + 1e-9
            rows = self._held[team]
            if stale.any():
                rows[stale] = 0.0
            self.sim.send(team, rows)
        self.sim.advance()
        self.publisher.publish()
        return list(self.sim.last_events)

    def run(self, duration_s: float | None = None, speed: float = 1.0) -> None:
        """Step in real time (``speed`` × real time) for ``duration_s`` simulated seconds, or until the match
        is over (or forever, for ``duration_s=None`` and a match that never ends)."""
        dt = self.sim.control_dt
        start_sim = self.sim.time
        next_tick = time.monotonic()
        while not self.sim.match_over and (duration_s is None or self.sim.time - start_sim < duration_s - 1e-9):
            self.step()
            next_tick += dt / speed
            delay = next_tick - time.monotonic()
            if delay > 0:
                self.wait(delay)
                while (delay := next_tick - time.monotonic()) > 0:
                    time.sleep(min(delay, 0.002))
            else:
                next_tick = time.monotonic()

    def close(self) -> None:
        """Close every socket."""
        self.control.close()
        for sock in self.ports.values():
            sock.close()
        if self.grsim is not None:
            self.grsim.close()
        self.publisher.close()

    def __enter__(self) -> SimulationProtocolServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
