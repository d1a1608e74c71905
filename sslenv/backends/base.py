"""The backend interface: what a team runner needs from the world, whatever is behind it (SPEC §17).

A backend gives, once per control period, the detection frames delivered since the last call, the referee
state and the time (:meth:`Backend.frames` → :class:`BackendObservation`), takes command rows per team
(:meth:`Backend.send`), and moves on by one control period (:meth:`Backend.advance`: a simulation step, or
waiting for the next control tick on a real clock). Implementations: :class:`~sslenv.backends.sim.SimBackend`
(the embedded simulator), :class:`~sslenv.backends.external.ExternalSimBackend` (an external simulator over
the league's UDP protocols) and :class:`~sslenv.backends.external.RealWorldBackend` (SSL-Vision and referee
multicast in, radio out).

Command rows have the columns of :data:`sslenv.match.COMMAND_COLUMNS`: vx, vy (robot frame, m/s), ω (rad/s),
kick speed (m/s, 0 = no kick), dribble (0–1), one row per robot in id order.

Also here, for the network backends (pure NumPy, no protobuf):

- :class:`VisionAssembler` turns received :class:`~sslenv.types.DetectionFrame`\\ s into the array frames
  (:class:`~sslenv.vision.VisionFrame`) the observation builder takes: frames of several cameras captured
  at one instant are merged, league robot ids are mapped onto team indices, and orientations are unwrapped
  (continuous, as the embedded simulator's are).
- :class:`RefereeTracker` completes a received referee state with what the league does not send: whether
  the ball is in play (it moved 0.05 m since a kickoff or free kick was called, or 10 s passed) and goal
  events from score changes.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec
from sslenv.types import DetectionFrame, RefereeCommand, RefereeState, Team
from sslenv.vision import VisionFrame

__all__ = ["Backend", "BackendObservation", "VisionAssembler", "RefereeTracker", "check_rows"]


@dataclass(frozen=True)
class BackendObservation:
    """What a backend delivered for one control period.

    Attributes:
        time: The backend's clock now (s); frame times are on the same clock.
        frames: Detection frames delivered since the last call, oldest first (league frame; one per camera
            packet).
        vision: The same as array frames for the observation builder (cameras of one capture merged).
        referee: The referee state now.
        time_left: Seconds left in the current stage.
        events: Referee events since the last call (``"goal_blue"``, ``"goal_yellow"``, ...).
    """

    time: float
    frames: tuple[DetectionFrame, ...]
    vision: tuple[VisionFrame, ...]
    referee: RefereeState
    time_left: float
    events: tuple[str, ...] = ()


def check_rows(rows: np.ndarray | Sequence[Sequence[float]], n: int) -> np.ndarray:
    """``rows`` as a float array of shape (n, 5), finite.

    Raises:
        ValueError: for another shape or non-finite values.
    """
    arr = np.asarray(rows, dtype=np.float64)
    if arr.shape != (n, 5):
        raise ValueError(f"command rows have shape ({n}, 5) (vx, vy, omega, kick_speed, dribble), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("command rows must be finite")
    return arr


class Backend(ABC):
    """One interface to the world (see the module docstring).

    Attributes:
        field: The field.
        blue_specs: Blue robots' specs, id order.
        yellow_specs: Yellow robots' specs, id order.
        control_dt: Control period (s).
        kick_max_speed: Kick speed of the rules (m/s).
        ball_decel: Rolling deceleration of the ball (m/s²), for prediction.
        half_duration_s: Length of a half (s), for the observation's time-left scale.
    """

    field: FieldGeometry
    blue_specs: tuple[RobotSpec, ...]
    yellow_specs: tuple[RobotSpec, ...]
    control_dt: float
    kick_max_speed: float
    ball_decel: float = 0.3
    half_duration_s: float = 300.0

    @property
    def n_blue(self) -> int:
        """Blue team size."""
        return len(self.blue_specs)

    @property
    def n_yellow(self) -> int:
        """Yellow team size."""
        return len(self.yellow_specs)

    def specs(self, team: Team | str) -> tuple[RobotSpec, ...]:
        """``team``'s robot specs."""
        return self.blue_specs if Team.parse(team) is Team.BLUE else self.yellow_specs

    def team_size(self, team: Team | str) -> int:
        """``team``'s number of robots."""
        return len(self.specs(team))

    @abstractmethod
    def reset(self, seed: int | None = None) -> None:
        """Start again: a new match (simulators), or forget what was received (real world)."""

    @abstractmethod
    def frames(self) -> BackendObservation:
        """What was delivered since the last call (see :class:`BackendObservation`)."""

    @abstractmethod
    def send(self, team: Team | str, rows: np.ndarray | Sequence[Sequence[float]]) -> None:
        """Command ``team``'s robots: rows of shape (n, 5) in id order (see the module docstring)."""

    @abstractmethod
    def advance(self) -> None:
        """Move on by one control period."""

    @property
    def match_over(self) -> bool:
        """True once the match has ended (a backend that cannot tell says False)."""
        return False

    def close(self) -> None:
        """Release what the backend holds (sockets, serial ports); the default does nothing."""
        return None

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class VisionAssembler:
    """Received detection frames → :class:`~sslenv.vision.VisionFrame`\\ s for the observation builder.

    Args:
        n_blue: Blue team size.
        n_yellow: Yellow team size.
        robot_ids: Per team, the league robot id of each team index (default: index = id). Detections of other
            ids are left out.
        merge_window_s: Frames of different cameras captured within this of each other are one instant (s).
    """

    def __init__(
        self,
        n_blue: int,
        n_yellow: int,
        robot_ids: Mapping[Team, Sequence[int]] | None = None,
        merge_window_s: float = 0.008,
    ) -> None:
        self.n_blue = n_blue
        self.n_yellow = n_yellow
        self.n = n_blue + n_yellow
        ids = dict(robot_ids or {})
        self.index: dict[Team, dict[int, int]] = {}
        for team, n in ((Team.BLUE, n_blue), (Team.YELLOW, n_yellow)):
            league_ids = list(ids.get(team, range(n)))
            if len(league_ids) != n:
                raise ValueError(f"{len(league_ids)} robot ids for {n} {team.value} robots")
            self.index[team] = {int(rid): k for k, rid in enumerate(league_ids)}
        self.merge_window_s = merge_window_s
        self.reset()

    def reset(self) -> None:
        """Forget the last orientations."""
        self._orientation = np.zeros(self.n)
        self._seen_once = np.zeros(self.n, dtype=bool)
        self._number = 0

    def rename(self, frame: DetectionFrame) -> DetectionFrame:
        """``frame`` with league ids replaced by team indices (robots of unknown ids left out)."""
        out = {}
        for team, dets in ((Team.BLUE, frame.robots_blue), (Team.YELLOW, frame.robots_yellow)):
            index = self.index[team]
            if all(index.get(r.robot_id) == r.robot_id for r in dets):
                out[team] = dets
                continue
            out[team] = tuple(replace(r, robot_id=index[r.robot_id]) for r in dets if r.robot_id in index)
        if out[Team.BLUE] is frame.robots_blue and out[Team.YELLOW] is frame.robots_yellow:
            return frame
        return replace(frame, robots_blue=out[Team.BLUE], robots_yellow=out[Team.YELLOW])

    def assemble(self, frames: Iterable[DetectionFrame]) -> list[VisionFrame]:
        """Array frames of ``frames`` (already renamed), oldest first: one per capture instant.

        Within an instant, a robot seen by several cameras takes its most confident detection; every ball
        candidate is kept, the most confident first.
        """
        ordered = sorted(frames, key=lambda f: f.t_capture)
        groups: list[list[DetectionFrame]] = []
        for f in ordered:
            if groups and f.t_capture - groups[-1][0].t_capture <= self.merge_window_s:
                groups[-1].append(f)
            else:
                groups.append([f])
        return [self._one(group) for group in groups]

    def _one(self, group: list[DetectionFrame]) -> VisionFrame:
        n_blue = self.n_blue
        pose = np.zeros((self.n, 3))
        seen = np.zeros(self.n, dtype=bool)
        conf = np.full(self.n, -1.0)
        balls: list[tuple[float, float, float]] = []
        for f in group:
            for b in f.balls:
                balls.append((b.x, b.y, b.confidence))
            for offset, n, dets in ((0, n_blue, f.robots_blue), (n_blue, self.n_yellow, f.robots_yellow)):
                for r in dets:
                    if not 0 <= r.robot_id < n:
                        continue
                    i = offset + r.robot_id
                    if r.confidence > conf[i]:
                        conf[i] = r.confidence
                        pose[i] = (r.x, r.y, r.orientation)
                        seen[i] = True
        # continuous orientations: each one within π of the robot's last
        last = self._orientation
        th = pose[:, 2]
        unwrapped = last + (th - last + math.pi) % (2 * math.pi) - math.pi
        th[:] = np.where(self._seen_once, unwrapped, th)
        th[~seen] = last[~seen]
        self._orientation = th.copy()
        self._seen_once |= seen
        balls.sort(key=lambda b: -b[2])
        ball_xy = np.array([(x, y) for x, y, _ in balls]).reshape(-1, 2)
        ball_conf = np.array([c for _, _, c in balls])
        newest = max(group, key=lambda f: f.t_capture)
        self._number += 1
        return VisionFrame(
            newest.frame_number,
            newest.t_capture,
            max(f.t_sent for f in group),
            newest.camera_id,
            pose,
            seen,
            ball_xy,
            ball_conf,
        )


class RefereeTracker:
    """Completes received referee states: ``ball_in_play``, ``last_event`` and goal events.

    The rule is the embedded referee's: after a kickoff's NORMAL_START or a free kick is called, the ball is
    in play once it moved ``in_play_distance`` from where it was seen when the command came, or
    ``in_play_timeout_s`` passed; FORCE_START puts it in play at once; STOP, HALT and the preparations take
    it out.

    Args:
        in_play_distance: m.
        in_play_timeout_s: s.
    """

    def __init__(self, in_play_distance: float = 0.05, in_play_timeout_s: float = 10.0) -> None:
        self.in_play_distance = in_play_distance
        self.in_play_timeout_s = in_play_timeout_s
        self.reset()

    def reset(self) -> None:
        """Forget the game so far."""
        self._key: tuple[RefereeCommand, int] | None = None
        self._in_play = False
        self._spot: tuple[float, float] | None = None
        self._since = 0.0
        self._score: tuple[int, int] | None = None
        self._last_event = ""
        self._waiting = False

    def update(
        self, state: RefereeState, ball: tuple[float, float] | None, time: float
    ) -> tuple[RefereeState, list[str]]:
        """The completed state and the events since the last update.

        Args:
            state: The received state.
            ball: Where the ball is seen now (m), if it is.
            time: Now (s), on the clock of ``state.command_time``.
        """
        events: list[str] = []
        score = (state.score_blue, state.score_yellow)
        if self._score is not None:
            if score[0] > self._score[0]:
                events.append("goal_blue")
                self._last_event = "goal_blue"
            if score[1] > self._score[1]:
                events.append("goal_yellow")
                self._last_event = "goal_yellow"
        self._score = score
        command = state.command
        key = (command, state.command_counter)
        if key != self._key:
            self._key = key
            self._spot = None
            self._since = min(state.command_time, time)
            self._waiting = command is RefereeCommand.NORMAL_START or command.kind == "DIRECT_FREE"
            self._in_play = command is RefereeCommand.FORCE_START
        if self._waiting and not self._in_play:
            if self._spot is None and ball is not None:
                self._spot = ball
            spot = self._spot
            moved = (
                ball is not None
                and spot is not None
                and math.hypot(ball[0] - spot[0], ball[1] - spot[1]) >= self.in_play_distance
            )
            if moved or time - self._since >= self.in_play_timeout_s:
                self._in_play = True
        if state.ball_in_play == self._in_play and state.last_event == self._last_event:
            return state, events
        return replace(state, ball_in_play=self._in_play, last_event=self._last_event), events
