"""The team's world model: the tracker's estimate, predicted through the latency, in the team frame.

The environment and the tracker speak the league frame. The agent converts once, here, to the *team frame*
of the paper, in which its own goal is at −x and the x axis points at the opponents' goal: when the team
defends the goal at +x the league frame is turned by π (x, y and velocities negated, orientations + π,
angular velocities unchanged); otherwise the two frames coincide. Everything above this module uses the
team frame.

Example:
    >>> from sslenv.field import get_field
    >>> from sslenv.types import DetectionFrame, RobotDetection, Team
    >>> builder = WorldModelBuilder(Team.BLUE, get_field("cmdragons2002"), n_ours=5, n_theirs=5)
    >>> frame = DetectionFrame(1, 0.0, 0.1, 0, (), (RobotDetection(0, 1.0, 0.5, 0.0),), ())
    >>> world = builder.update([frame], None, time=0.1, defends_positive_x=True)
    >>> r = world.our_robot(0)
    >>> round(r.x, 3), round(r.y, 3), round(r.theta, 3)
    (-1.0, -0.5, -3.142)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from sslenv._fast import fast_init
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec
from sslenv.tracking import TrackedBall, TrackedRobot, Tracker, TrackerConfig, wrap_angle
from sslenv.types import DetectionFrame, RefereeCommand, RobotCommand, Team

__all__ = [
    "BallState",
    "RobotState",
    "WorldModel",
    "WorldModelBuilder",
    "default_tracker_config",
    "frames_view",
    "goalie_ids",
    "keeps_away",
    "to_team_frame",
]


def to_team_frame(x: float, y: float, flip: bool) -> tuple[float, float]:
    """A league-frame point or vector in the team frame (and back: the map is its own inverse).

    Args:
        x: League x (m or m/s).
        y: League y.
        flip: True when the team defends the goal at +x.
    """
    return (-x, -y) if flip else (x, y)


class _Moving:
    """Position, velocity and speed of a state with ``x, y, vx, vy`` fields."""

    x: float
    y: float
    vx: float
    vy: float

    @property
    def position(self) -> tuple[float, float]:
        """(x, y) (m)."""
        return (self.x, self.y)

    @property
    def velocity(self) -> tuple[float, float]:
        """(vx, vy) (m/s)."""
        return (self.vx, self.vy)

    @property
    def speed(self) -> float:
        """Speed (m/s)."""
        return math.hypot(self.vx, self.vy)


@fast_init
@dataclass(frozen=True)
class RobotState(_Moving):
    """A robot in the team frame (own goal at −x), at the world model's time.

    Attributes:
        x: Position x (m).
        y: Position y (m).
        theta: Heading wrapped to [−π, π) (rad).
        vx: Velocity x (m/s).
        vy: Velocity y (m/s).
        omega: Angular velocity, counter-clockwise (rad/s).
        visible: Detected recently (within the tracker's ``visible_timeout_s`` of the newest frame).
        age: Capture time of the newest frame minus that of the robot's last detection (s).
        id: Robot id within its team.
        position_sigma: Standard deviation of x (and of y) of the estimate (m).
    """

    x: float
    y: float
    theta: float
    vx: float
    vy: float
    omega: float
    visible: bool
    age: float
    id: int
    position_sigma: float = 0.0


@fast_init
@dataclass(frozen=True)
class BallState(_Moving):
    """The ball in the team frame, at the world model's time.

    Attributes:
        x: Position x (m).
        y: Position y (m).
        vx: Velocity x (m/s).
        vy: Velocity y (m/s).
        visible: Detected recently.
        age: Capture time of the newest frame minus that of the ball's last detection (s); ``inf`` before the
            ball was ever seen (then the state is the centre spot, at rest).
        position_sigma: Standard deviation of x (and of y) of the estimate (m).
        carrier_id: Id of the robot the unseen ball is assumed to move with, or None.
        carrier_is_ours: True when that robot is ours.
    """

    x: float
    y: float
    vx: float
    vy: float
    visible: bool
    age: float
    position_sigma: float = 0.0
    carrier_id: int | None = None
    carrier_is_ours: bool = False


@fast_init
@dataclass(frozen=True)
class WorldModel:
    """What the team believes about the world at ``time`` (team frame).

    Attributes:
        time: The time the estimate is for: the update's time plus the latency (s).
        ours: Our robots that have a track, by id.
        theirs: Their robots that have a track, by id.
        ball: The ball.
        team: Our team.
        field: Field geometry (symmetric, so the same in both frames).
        defends_positive_x: True when our goal is at +x in the league frame (the team frame is turned by π).
        vision_time: Capture time of the newest detection frame used (s).
    """

    time: float
    ours: tuple[RobotState, ...]
    theirs: tuple[RobotState, ...]
    ball: BallState
    team: Team
    field: FieldGeometry
    defends_positive_x: bool = False
    vision_time: float = -math.inf

    def our_robot(self, robot_id: int) -> RobotState | None:
        """Our robot ``robot_id``, or None when it has no track."""
        return self._ours_by_id.get(robot_id)

    @cached_property
    def _ours_by_id(self) -> dict[int, RobotState]:
        """``ours`` by id (the first of a repeated id, as a scan would find), made on first use: a frame asks
        for our robots by id some forty times."""
        return {r.id: r for r in reversed(self.ours)}

    def their_robot(self, robot_id: int) -> RobotState | None:
        """Their robot ``robot_id``, or None when it has no track."""
        return _find(self.theirs, robot_id)

    def to_league(self, x: float, y: float) -> tuple[float, float]:
        """A team-frame point (or vector) in the league frame."""
        return to_team_frame(x, y, self.defends_positive_x)


def _find(robots: tuple[RobotState, ...], robot_id: int) -> RobotState | None:
    for r in robots:
        if r.id == robot_id:
            return r
    return None


def _robot_state(r: TrackedRobot, flip: bool) -> RobotState:
    k = -1.0 if flip else 1.0
    theta = wrap_angle(r.orientation + math.pi) if flip else r.orientation
    return RobotState(
        x=k * r.x,
        y=k * r.y,
        theta=theta,
        vx=k * r.vx,
        vy=k * r.vy,
        omega=r.omega,
        visible=r.visible,
        age=r.time_since_seen,
        id=r.robot_id,
        position_sigma=r.position_sigma,
    )


def _ball_state(b: TrackedBall | None, flip: bool, team: Team) -> BallState:
    if b is None:
        return BallState(0.0, 0.0, 0.0, 0.0, False, math.inf, math.inf)
    carrier_id, ours = (None, False) if b.carrier is None else (b.carrier[1], b.carrier[0] is team)
    k = -1.0 if flip else 1.0
    return BallState(
        k * b.x, k * b.y, k * b.vx, k * b.vy, b.visible, b.time_since_seen, b.position_sigma, carrier_id, ours
    )


class WorldModelBuilder:
    """Feeds a :class:`~sslenv.tracking.Tracker` and turns its prediction into a team-frame world model.

    Args:
        team: Our team.
        field: Field geometry.
        n_ours: Our robot ids are ``0..n_ours-1``; detections with other ids are left out of the model.
        n_theirs: Their robot ids are ``0..n_theirs-1``.
        tracker_config: Tracker parameters (its ``latency_s`` is the look-ahead of :meth:`update`).
        our_specs: Specs of our robots by id (speed and acceleration bounds for the command model).
    """

    def __init__(
        self,
        team: Team | str,
        field: FieldGeometry,
        n_ours: int,
        n_theirs: int,
        tracker_config: TrackerConfig | None = None,
        our_specs: Sequence[RobotSpec] | None = None,
    ) -> None:
        if n_ours < 0 or n_theirs < 0:
            raise ValueError(f"team sizes must be >= 0, got n_ours={n_ours}, n_theirs={n_theirs}")
        self.team = Team.parse(team)
        self.field = field
        self.n_ours = int(n_ours)
        self.n_theirs = int(n_theirs)
        self.tracker = Tracker(tracker_config, self.team, field, our_specs)
        self._last_time: float | None = None

    @property
    def latency(self) -> float:
        """Look-ahead of the world model past the update's time (s)."""
        return self.tracker.config.latency_s

    def reset(self) -> None:
        """Forget everything (a new episode)."""
        self.tracker.reset()
        self._last_time = None

    def update_from_view(self, view: object, sent_commands: np.ndarray | None) -> WorldModel:
        """:meth:`update` from one agent's ``"frames"`` observation (:class:`~sslenv.soccer.env.TeamFrames`):
        its frames, time and the side the referee says we defend."""
        referee = view.referee  # type: ignore[attr-defined]
        return self.update(
            view.frames,
            sent_commands,
            view.time,
            referee.defends_positive_x(self.team),  # type: ignore[attr-defined]
        )

    def update(
        self,
        frames: Iterable[DetectionFrame],
        sent_commands: np.ndarray | Sequence[RobotCommand] | None,
        time: float,
        defends_positive_x: bool,
        sent_time: float | None = None,
    ) -> WorldModel:
        """Take this step's frames and the commands sent since the last update; return the world model at
        ``time + latency``.

        Args:
            frames: Detection frames delivered since the last update (league frame, any order).
            sent_commands: The commands sent to our robots after the previous update (robot frame, so the
                same in either field frame): rows by robot id (vx, vy, ω, ...) or :class:`RobotCommand`
                values; None if nothing was sent.
            time: The current time (s).
            defends_positive_x: True when our goal is at +x (league frame) — it changes at half time.
            sent_time: When ``sent_commands`` were sent (s); default the previous update's time (one control
                period before ``time`` on the first update).

        Returns:
            The team-frame world model predicted to ``time + latency``.
        """
        tracker = self.tracker
        if sent_commands is not None and len(sent_commands) > 0:
            if sent_time is None:
                sent_time = self._last_time if self._last_time is not None else time - tracker.config.control_period_s
            tracker.add_commands(sent_time, sent_commands)
        tracker.update(frames, now=time)
        self._last_time = time
        snapshot = tracker.state_at(time + tracker.config.latency_s)
        flip = bool(defends_positive_x)
        ours = tuple(_robot_state(r, flip) for r in snapshot.robots(self.team) if r.robot_id < self.n_ours)
        theirs = tuple(_robot_state(r, flip) for r in snapshot.robots(self.team.opponent) if r.robot_id < self.n_theirs)
        return WorldModel(
            snapshot.time,
            ours,
            theirs,
            _ball_state(snapshot.ball, flip, self.team),
            self.team,
            self.field,
            flip,
            snapshot.vision_time,
        )


def default_tracker_config(control_dt: float, ball_decel: float) -> TrackerConfig:
    """The tracker a team builds when it is not given one: the world model looks one control period ahead
    (when the command sent now takes effect), with the default noise model."""
    return TrackerConfig(
        latency_s=control_dt,
        command_delay_s=control_dt,
        control_period_s=control_dt,
        ball_rolling_decel=ball_decel,
    )


def frames_view(observations: dict[str, Any], team: str) -> Any:
    """The :class:`~sslenv.soccer.env.TeamFrames` a frames-observing team acts on (the same object for all
    its agents), checked: an env built without ``observe="frames"`` hands out vectors, which such a team
    cannot read.

    Raises:
        TypeError: when the observation is not a team-frames object (says how to make the env give one).
    """
    view = next(iter(observations.values()))
    if not (hasattr(view, "referee") and hasattr(view, "frames") and hasattr(view, "time")):
        kind = f"{type(view).__name__} of shape {view.shape}" if hasattr(view, "shape") else type(view).__name__
        raise TypeError(
            f"{team} observes raw detection frames, but got a {kind}: build the env with observe='frames' "
            "(or per team, observe={'blue': 'frames'}; sslenv.policies.team_observation(name) says what a "
            "registered team wants)"
        )
    return view


def keeps_away(command: RefereeCommand, team: Team, ball_in_play: bool = False) -> bool:
    """The rules make ``team`` keep its distance from the ball: STOP, and the opponents' free kicks,
    kickoffs and penalties until they are taken (``ball_in_play``, as ``RefereeState.ball_in_play``: the
    command of a free kick stays on after the kick, while the ball is in play)."""
    if command is RefereeCommand.STOP:
        return True
    return (
        not ball_in_play
        and command.team is team.opponent
        and command.kind in ("DIRECT_FREE", "PREPARE_KICKOFF", "PREPARE_PENALTY")
    )


def goalie_ids(referee: object, team: Team) -> tuple[int, int]:
    """Our goalie's id and theirs, from a :class:`~sslenv.types.RefereeState`."""
    blue, yellow = referee.blue_goalie, referee.yellow_goalie  # type: ignore[attr-defined]
    return (blue, yellow) if team is Team.BLUE else (yellow, blue)
