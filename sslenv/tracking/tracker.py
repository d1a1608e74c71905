"""The tracker: detection frames and sent radio commands in, "state at time t" out (SPEC §7).

One Kalman filter per robot id per team (position and orientation) and one ball track, all in the league
frame. The tracker queues what it is told — vision frames (each with its capture time) and, for our robots,
the velocity commands sent over the radio — and answers queries for any time, usually ``now + latency``:

* Vision: the frames of one call are processed in capture-time order (they may arrive out of order; a
  frame no newer than the last one taken from its camera is a repeat and skipped);
  detections of one object from several cameras at the same capture time are fused one after the other
  (sequential updates, measurement variance divided by the detection's confidence); a detection older than
  its track is dropped (counted in :attr:`Tracker.stats`). A robot detection outside the Mahalanobis gate of
  its track's prediction is tested again under a disturbance model (the velocity jumped since the last
  frame: a collision); if it fits neither it is rejected, and after a few rejections in a row the track
  restarts at the detection (a robot that was moved by hand). Non-finite detections are ignored.
* Our robots: between two frames and beyond the last one, the prediction integrates the commands that were
  sent (rotated to the world frame by the predicted orientation, effective one radio latency after being
  sent, the velocity following at most the traction limit, optionally with a first-order lag) instead of a
  constant velocity: vision lags the robot by the vision latency, but the commands of that time are known.
* Opponents: constant velocity with a large velocity process noise.
* Ball: constant velocity with rolling friction (stopping, never reversing); a small process noise when it
  rolls free, a larger one near robots, and near robots or walls a kick-or-bounce model — a velocity jump of
  several m/s — that a detection improbable under the nominal noise is tested against, so a kick is
  followed at once without making the velocity of a resting ball noisy. The prediction bounces off the walls
  of a walled field. Among several candidates the one nearest the prediction (in Mahalanobis distance) is
  taken; the others start tentative tracks that replace the ball track only after several consistent hits
  while the ball track itself finds nothing, so false detections do not capture it. A ball that disappears
  next to a robot (occlusion, dribbling) is carried with that robot until it is seen again.
* Dropouts: a track with no detection keeps being predicted; after ``max_extrapolation_s`` it stops moving
  (its covariance keeps growing, up to a bound), after ``visible_timeout_s`` it is reported not visible.

The tracker works in the league frame; the team frame is the agent's business (``playbook_agent.world``).

Example:
    >>> from sslenv.types import DetectionFrame, RobotDetection, BallDetection, Team
    >>> tracker = Tracker(TrackerConfig(), our_team=Team.BLUE)
    >>> frame = DetectionFrame(1, 0.0, 0.1, 0, (BallDetection(0.1, 0.2),), (RobotDetection(0, 0.5, 0.0, 0.0),), ())
    >>> tracker.add_commands(0.0, [RobotCommand(0, vx=1.0)])
    >>> tracker.update([frame], now=0.1)
    >>> state = tracker.predict(0.1)   # at now + 0.1 s = 0.2 s
    >>> round(state.time, 3), state.robot(Team.BLUE, 0).x > 0.5
    (0.2, True)
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

from sslenv import _jit
from sslenv._fast import fast_init
from sslenv.tracking import _kernels
from sslenv.tracking.kalman import GATE_CHI2_2DOF, AngleFilter, BallFilter, PlanarFilter, noise_density
from sslenv.types import DetectionFrame, RobotCommand, Team

if TYPE_CHECKING:
    from sslenv.config import PhysicsConfig, RealismConfig
    from sslenv.field import FieldGeometry
    from sslenv.robots import RobotSpec

__all__ = ["TrackerConfig", "TrackedRobot", "TrackedBall", "TrackerSnapshot", "TrackerStats", "Tracker"]

_EPS = 1e-6  # time tolerance (s)
_INF = math.inf


@dataclass(frozen=True)
class TrackerConfig:
    """Tracker parameters (SPEC §7 defaults: the 2002 team's numbers).

    Velocity process noises are given as the standard deviation of the unmodelled velocity change over
    ``noise_interval_s`` (a random walk: it grows with the square root of time; with the default interval of
    1 s the unit is m/s per √s).

    Attributes:
        position_sigma_m: Standard deviation of a detected x or y (m).
        orientation_sigma_rad: Standard deviation of a detected orientation (rad).
        noise_interval_s: Reference interval of the velocity process noises below (s).
        opponent_velocity_sigma: Velocity process noise of robots without known commands (m/s per interval).
        opponent_angular_velocity_sigma: Their angular velocity process noise (rad/s per interval).
        own_velocity_sigma: Velocity process noise of our robots, whose commands are known (m/s per interval;
            the paper's omnibot figure).
        own_angular_velocity_sigma: Their angular velocity process noise (rad/s per interval).
        ball_free_velocity_sigma: Velocity process noise of a ball rolling free (m/s per interval).
        ball_near_velocity_sigma: ... of a ball near a robot or a wall (pushes, dribbling).
        ball_kick_velocity_sigma: Velocity jump (m/s) of the kick-or-bounce model: near a robot or a wall, a
            detection improbable under the nominal noise is tested again assuming the ball's velocity jumped
            since the last frame; if it fits, it is fused that way (the velocity follows at once). With the
            99.9 % gate, 2 m/s admits jumps up to about 7.4 m/s (the league's largest kick is 6.5 m/s).
        ball_event_memory_s: The kick-or-bounce model stays available this long after it was last used (s),
            so the frames right after a kick may use it too.
        impulse_max_age_s: A velocity jump (kick, bounce, collision) is assumed to have happened at most this
            long before the detection that reveals it (s); bounds those models' gates after a dropout.
        ball_near_robot_distance_m: Centre distance below which the ball counts as near a robot (m).
        ball_near_wall_distance_m: Distance from a wall below which the ball counts as near it (m; used only
            when the tracker knows a walled field).
        ball_rolling_decel: Rolling deceleration assumed for the ball (m/s²); pass the environment's.
        ball_wall_restitution: Restitution assumed for ball–wall bounces in the prediction.
        ball_radius_m: Ball radius (m), for wall bounces.
        ball_initial_velocity_sigma: Velocity uncertainty of a new ball track (m/s).
        ball_confirm_hits: Consistent detections a tentative ball track needs before it may replace the ball
            track (only when the ball track itself found nothing in that frame).
        ball_tentative_timeout_s: A tentative ball track without a hit for this long is dropped (s).
        ball_max_tentatives: At most this many tentative ball tracks are kept.
        ball_duplicate_distance_m: A second ball candidate this close to the updated ball track is the same
            ball seen again, not a new track (m).
        ball_carry_distance_m: A ball lost from sight within this centre distance of a robot is carried with
            that robot (m).
        ball_carry_timeout_s: ... for at most this long after it was last seen (s).
        robot_initial_velocity_sigma: Velocity uncertainty of a new robot track (m/s).
        robot_initial_angular_velocity_sigma: Angular velocity uncertainty of a new robot track (rad/s).
        gate_chi2: Squared Mahalanobis distance beyond which a detection is improbable (χ², 2 dof).
        robot_disturbance_velocity_sigma: Velocity jump (m/s) of the disturbance model (collisions, wheel
            slip): a robot detection outside the nominal gate is tested again assuming the velocity jumped
            since the last frame; if it fits, it is fused that way, otherwise rejected.
        reset_after_rejections: Consecutive rejected detections of a robot after which its track restarts.
        visible_timeout_s: An object not detected for this long (in capture time) is reported not visible.
        max_extrapolation_s: An object is extrapolated this long past its last detection, then held still;
            a detection after a longer gap restarts its track (s).
        max_position_sigma_m: Bound on the position standard deviation (m) during long dropouts.
        max_velocity_sigma: Bound on the velocity standard deviation (m/s).
        max_orientation_sigma_rad: Bound on the orientation standard deviation (rad).
        max_angular_velocity_sigma: Bound on the angular velocity standard deviation (rad/s).
        latency_s: Default look-ahead of :meth:`Tracker.predict` (s).
        command_delay_s: Time from sending a command to the robot executing it (s; one control step).
        control_period_s: Control period (s): a held command is re-applied in the robot frame this often.
        command_history_s: Commands older than this before the oldest track time are forgotten (s).
        robot_max_speed: Speed bound of our robots (m/s), unless robot specs are given.
        robot_max_accel: Traction limit of our robots (m/s²), unless robot specs are given.
        robot_max_angular_speed: Angular speed bound (rad/s), unless robot specs are given.
        robot_max_angular_accel: Angular acceleration bound (rad/s²), unless robot specs are given.
        command_time_constant_s: First-order response time of our robots to a command (s); 0: the velocity
            follows the command as fast as the traction limit allows.
        same_time_tolerance_s: Frames whose capture times differ by less are one instant (s).
    """

    position_sigma_m: float = 0.002
    orientation_sigma_rad: float = math.radians(0.5)
    noise_interval_s: float = 1.0
    opponent_velocity_sigma: float = 0.5
    opponent_angular_velocity_sigma: float = 2.0
    own_velocity_sigma: float = 0.1
    own_angular_velocity_sigma: float = 0.5
    ball_free_velocity_sigma: float = 0.05
    ball_near_velocity_sigma: float = 0.1
    ball_kick_velocity_sigma: float = 2.0
    ball_event_memory_s: float = 0.1
    impulse_max_age_s: float = 0.1
    ball_near_robot_distance_m: float = 0.16
    ball_near_wall_distance_m: float = 0.06
    ball_rolling_decel: float = 0.245
    ball_wall_restitution: float = 0.6
    ball_radius_m: float = 0.0215
    ball_initial_velocity_sigma: float = 3.0
    ball_confirm_hits: int = 3
    ball_tentative_timeout_s: float = 0.15
    ball_max_tentatives: int = 8
    ball_duplicate_distance_m: float = 0.03
    ball_carry_distance_m: float = 0.14
    ball_carry_timeout_s: float = 2.0
    robot_initial_velocity_sigma: float = 1.0
    robot_initial_angular_velocity_sigma: float = 3.0
    gate_chi2: float = GATE_CHI2_2DOF
    robot_disturbance_velocity_sigma: float = 1.0
    reset_after_rejections: int = 3
    visible_timeout_s: float = 0.25
    max_extrapolation_s: float = 0.5
    max_position_sigma_m: float = 5.0
    max_velocity_sigma: float = 5.0
    max_orientation_sigma_rad: float = 4.0
    max_angular_velocity_sigma: float = 20.0
    latency_s: float = 0.100
    command_delay_s: float = 1.0 / 60.0
    control_period_s: float = 1.0 / 60.0
    command_history_s: float = 1.0
    robot_max_speed: float = 2.0
    robot_max_accel: float = 3.5
    robot_max_angular_speed: float = 6.0
    robot_max_angular_accel: float = 18.0
    command_time_constant_s: float = 0.0
    same_time_tolerance_s: float = 1e-4

    def __post_init__(self) -> None:
        positive = ("noise_interval_s", "control_period_s", "robot_max_speed", "robot_max_accel")
        positive += ("robot_max_angular_speed", "robot_max_angular_accel", "gate_chi2")
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise TypeError(f"TrackerConfig.{f.name} must be a number, got {value!r}")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"TrackerConfig.{f.name} must be a finite number >= 0, got {value!r}")
            if f.name in positive and value <= 0:
                raise ValueError(f"TrackerConfig.{f.name} must be > 0, got {value!r}")
        for name in ("ball_confirm_hits", "reset_after_rejections", "ball_max_tentatives"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"TrackerConfig.{name} must be an int >= 1, got {value!r}")

    @classmethod
    def matching(cls, realism: RealismConfig, physics: PhysicsConfig, **changes: float) -> TrackerConfig:
        """The defaults adapted to an environment: its noise, latency, ball friction and control timing.

        Args:
            realism: The environment's realism preset (noise σ, vision latency, command latency).
            physics: The environment's physics (ball deceleration and radius, control rate).
            **changes: Further fields to override.
        """
        dt = physics.dt
        values: dict[str, float] = {
            "position_sigma_m": max(realism.position_noise_m, 1e-4),
            "orientation_sigma_rad": max(realism.orientation_noise_rad, math.radians(0.05)),
            "latency_s": realism.vision_latency_s,
            "command_delay_s": realism.command_latency_steps * dt,
            "control_period_s": dt,
            "ball_rolling_decel": physics.ball_rolling_decel,
            "ball_wall_restitution": physics.ball_wall_restitution,
            "ball_radius_m": physics.ball_radius,
        }
        values.update(changes)
        return cls(**values)  # type: ignore[arg-type]


@fast_init
@dataclass(frozen=True)
class TrackedRobot:
    """A robot's estimated state at a query time (league frame, SI).

    Attributes:
        team: Its team.
        robot_id: Its id.
        x: Position x (m).
        y: Position y (m).
        orientation: Heading wrapped to [−π, π) (rad).
        vx: Velocity x (m/s).
        vy: Velocity y (m/s).
        omega: Angular velocity, counter-clockwise (rad/s).
        visible: Detected within ``visible_timeout_s`` of the newest frame.
        time_since_seen: Capture time of the newest frame minus that of its last detection (s).
        position_sigma: Standard deviation of x (and of y) at the query time (m).
        orientation_sigma: Standard deviation of the orientation at the query time (rad).
    """

    team: Team
    robot_id: int
    x: float
    y: float
    orientation: float
    vx: float
    vy: float
    omega: float
    visible: bool
    time_since_seen: float
    position_sigma: float
    orientation_sigma: float


@fast_init
@dataclass(frozen=True)
class TrackedBall:
    """The ball's estimated state at a query time (league frame, SI).

    Attributes:
        x: Position x (m).
        y: Position y (m).
        vx: Velocity x (m/s).
        vy: Velocity y (m/s).
        visible: Detected within ``visible_timeout_s`` of the newest frame.
        time_since_seen: Capture time of the newest frame minus that of its last detection (s).
        position_sigma: Standard deviation of x (and of y) at the query time (m).
        velocity_sigma: Standard deviation of vx (and of vy) at the query time (m/s).
        carrier: ``(team, robot_id)`` of the robot the ball is assumed to move with while unseen, or None.
    """

    x: float
    y: float
    vx: float
    vy: float
    visible: bool
    time_since_seen: float
    position_sigma: float
    velocity_sigma: float
    carrier: tuple[Team, int] | None = None


@fast_init
@dataclass(frozen=True)
class TrackerSnapshot:
    """Everything the tracker believes at one time.

    Attributes:
        time: The query time (s).
        vision_time: Capture time of the newest frame processed (s).
        blue: Blue robots with a track, by id.
        yellow: Yellow robots with a track, by id.
        ball: The ball, or None before it was ever seen.
    """

    time: float
    vision_time: float
    blue: tuple[TrackedRobot, ...]
    yellow: tuple[TrackedRobot, ...]
    ball: TrackedBall | None

    def robots(self, team: Team) -> tuple[TrackedRobot, ...]:
        """Tracked robots of ``team``, by id."""
        return self.blue if team is Team.BLUE else self.yellow

    def robot(self, team: Team, robot_id: int) -> TrackedRobot | None:
        """Robot ``robot_id`` of ``team``, or None when it has no track."""
        for r in self.robots(team):
            if r.robot_id == robot_id:
                return r
        return None


@dataclass(frozen=True)
class TrackerStats:
    """Counters since the last reset.

    Attributes:
        frames: Frames processed.
        detections: Robot and ball detections looked at.
        invalid: Detections (or frames) with non-finite numbers, ignored.
        stale: Detections older than their track, and frames no newer than the last one of their camera
            (repeats), ignored.
        rejected: Robot detections outside the gate (of the disturbance model too).
        disturbed: Robot detections fused with the disturbance model.
        robot_resets: Robot tracks restarted (after rejections or a long gap).
        ball_events: Ball detections fused with the kick-or-bounce model.
        ball_rejected: Frames in which the ball track found no candidate in its gate although there were some.
        ball_replaced: Times a confirmed tentative track replaced the ball track.
    """

    frames: int = 0
    detections: int = 0
    invalid: int = 0
    stale: int = 0
    rejected: int = 0
    disturbed: int = 0
    robot_resets: int = 0
    ball_events: int = 0
    ball_rejected: int = 0
    ball_replaced: int = 0


class _RobotTrack:
    __slots__ = ("robot_id", "pose", "heading", "time", "last_seen", "rejections")

    def __init__(self, robot_id: int, pose: PlanarFilter, heading: AngleFilter, time: float) -> None:
        self.robot_id = robot_id
        self.pose = pose
        self.heading = heading
        self.time = time  # the filters describe this instant
        self.last_seen = time  # capture time of the last accepted detection
        self.rejections = 0


class _BallTrack:
    __slots__ = ("filter", "time", "last_seen", "last_event", "hits", "carrier")

    def __init__(self, ball: BallFilter, time: float) -> None:
        self.filter = ball
        self.time = time
        self.last_seen = time
        self.last_event = -_INF  # capture time the kick-or-bounce model was last used
        self.hits = 1
        self.carrier: tuple[Team, int, float, float] | None = None  # team, id, offset in the robot frame


class _CommandQueue:
    """Sent commands of one robot: effective times (s) and robot-frame (vx, vy, ω).

    The lists are the record; :meth:`arrays` mirrors them in NumPy buffers for the compiled integration,
    appended to in step with :meth:`add` (commands come in time order) and rebuilt only after an insertion
    out of order."""

    __slots__ = ("times", "values", "_t", "_v", "_lo", "_hi", "_synced")

    def __init__(self) -> None:
        self.times: list[float] = []
        self.values: list[tuple[float, float, float]] = []
        self._t = np.empty(64)
        self._v = np.empty((64, 3))
        self._lo = self._hi = 0  # the live rows of the buffers
        self._synced = True

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Views of the times (n,) and values (n, 3) as arrays."""
        if not self._synced:
            n = len(self.times)
            cap = max(64, 2 * n)
            self._t = np.empty(cap)
            self._v = np.empty((cap, 3))
            if n:
                self._t[:n] = self.times
                self._v[:n] = self.values
            self._lo, self._hi, self._synced = 0, n, True
        return self._t[self._lo : self._hi], self._v[self._lo : self._hi]

    def _append(self, t: float, value: tuple[float, float, float]) -> None:
        if self._hi == self._t.shape[0]:  # full: move the live rows to the front, or grow
            n = self._hi - self._lo
            cap = self._t.shape[0] if n < self._t.shape[0] // 2 else 2 * self._t.shape[0]
            t_new, v_new = np.empty(cap), np.empty((cap, 3))
            t_new[:n] = self._t[self._lo : self._hi]
            v_new[:n] = self._v[self._lo : self._hi]
            self._t, self._v, self._lo, self._hi = t_new, v_new, 0, n
        self._t[self._hi] = t
        self._v[self._hi] = value
        self._hi += 1

    def add(self, t: float, value: tuple[float, float, float]) -> None:
        times = self.times
        if not times or t > times[-1] + _EPS:
            times.append(t)
            self.values.append(value)
            if self._synced:
                self._append(t, value)
            return
        self._synced = False
        i = bisect.bisect_left(times, t - _EPS)
        if i < len(times) and abs(times[i] - t) <= _EPS:
            self.values[i] = value  # sent again for the same instant: the newer one counts
        else:
            times.insert(i, t)
            self.values.insert(i, value)

    def forget_before(self, t: float) -> None:
        """Drop commands superseded before ``t`` (the one active at ``t`` stays)."""
        times = self.times
        k = bisect.bisect_right(times, t) - 1
        if k > 0:
            del times[:k]
            del self.values[:k]
            if self._synced:
                self._lo += k


class Tracker:
    """Tracks both teams and the ball from detection frames; answers "state at time t".

    Args:
        config: Parameters.
        our_team: The team whose sent commands :meth:`add_commands` records (None: no commands, every robot
            is predicted at constant velocity).
        field: Field geometry; with a walled field the ball prediction bounces off the walls.
        our_specs: Specs of our robots by id (speed and acceleration bounds, diffbots ignore ``vy``);
            the config's bounds otherwise.
    """

    def __init__(
        self,
        config: TrackerConfig | None = None,
        our_team: Team | str | None = None,
        field: FieldGeometry | None = None,
        our_specs: Sequence[RobotSpec] | None = None,
    ) -> None:
        self.config = c = config if config is not None else TrackerConfig()
        self.our_team = None if our_team is None else Team.parse(our_team)
        self.field = field
        interval = c.noise_interval_s
        self._r = c.position_sigma_m**2
        self._r_theta = c.orientation_sigma_rad**2
        self._q_opp = noise_density(c.opponent_velocity_sigma, interval)
        self._qw_opp = noise_density(c.opponent_angular_velocity_sigma, interval)
        self._q_own = noise_density(c.own_velocity_sigma, interval)
        self._qw_own = noise_density(c.own_angular_velocity_sigma, interval)
        self._q_ball_free = noise_density(c.ball_free_velocity_sigma, interval)
        self._q_ball_near = noise_density(c.ball_near_velocity_sigma, interval)
        self._kick_var = c.ball_kick_velocity_sigma**2
        self._bump_var = c.robot_disturbance_velocity_sigma**2
        self._near2 = c.ball_near_robot_distance_m**2
        self._carry2 = c.ball_carry_distance_m**2
        self._dup2 = c.ball_duplicate_distance_m**2
        self._caps = (c.max_position_sigma_m**2, c.max_velocity_sigma**2)
        self._angle_caps = (c.max_orientation_sigma_rad**2, c.max_angular_velocity_sigma**2)
        self._default_limits = (
            c.robot_max_speed,
            c.robot_max_accel,
            c.robot_max_angular_speed,
            c.robot_max_angular_accel,
            True,
        )
        self._limits: dict[int, tuple[float, float, float, float, bool]] = {}
        self._command_params: dict[int, tuple[tuple, np.ndarray]] = {}  # move_commanded's, per robot
        for i, spec in enumerate(our_specs or ()):
            self._limits[i] = (
                spec.max_speed,
                spec.max_accel,
                max(spec.max_angular_speed, spec.max_turn_in_place_speed),
                spec.max_angular_accel,
                not spec.is_diff,
            )
        self._walls = None
        if field is not None and field.walls:
            rb = c.ball_radius_m
            self._walls = (
                field.boundary_half_length - rb,
                field.boundary_half_width - rb,
                field.half_length + field.goal_depth - rb,
                field.goal_width / 2 - rb,
            )
        self.reset()

    # ------------------------------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget every track, command and counter."""
        self._tracks: dict[Team, dict[int, _RobotTrack]] = {Team.BLUE: {}, Team.YELLOW: {}}
        self._ball: _BallTrack | None = None
        self._tentatives: list[_BallTrack] = []
        self._commands: dict[int, _CommandQueue] = {}
        self._camera_time: dict[int, float] = {}
        self._vision_time = -_INF
        self._now = -_INF
        self._counts = dict.fromkeys((f.name for f in fields(TrackerStats)), 0)

    @property
    def now(self) -> float:
        """The latest time the tracker was told about (frame delivery, ``now`` arguments, commands) (s)."""
        return self._now if self._now > -_INF else 0.0

    @property
    def vision_time(self) -> float:
        """Capture time of the newest frame processed (s); −inf before the first."""
        return self._vision_time

    @property
    def stats(self) -> TrackerStats:
        """Counters since the last reset."""
        return TrackerStats(**self._counts)

    def track_ids(self, team: Team) -> tuple[int, ...]:
        """Ids of ``team``'s robots that have a track."""
        return tuple(sorted(self._tracks[team]))

    # ------------------------------------------------------------------------------------------ inputs
    def add_commands(self, t: float, commands: np.ndarray | Sequence[RobotCommand] | Sequence[Sequence[float]]) -> None:
        """Record the velocity commands sent to our robots at time ``t``.

        Args:
            t: Send time (s); the robots execute them ``command_delay_s`` later.
            commands: Either rows indexed by robot id with robot-frame (vx, vy, ω, ...) first (m/s, m/s,
                rad/s; extra columns such as kick and dribble are ignored), or :class:`RobotCommand` values.
                Non-finite rows are ignored.

        Raises:
            ValueError: when the tracker has no ``our_team``.
        """
        if self.our_team is None:
            raise ValueError("this tracker has no our_team, so it has no robots to record commands for")
        if not math.isfinite(t):
            return
        te = t + self.config.command_delay_s
        queues = self._commands
        if isinstance(commands, np.ndarray):
            rows = commands[:, 0:3].tolist() if commands.ndim == 2 else []
            items = enumerate(rows)
        else:
            items = (
                (c.robot_id, (c.vx, c.vy, c.omega)) if isinstance(c, RobotCommand) else (i, tuple(c)[0:3])
                for i, c in enumerate(commands)
            )
        for rid, (vx, vy, w) in items:
            vx, vy, w = float(vx), float(vy), float(w)
            if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(w)):
                continue
            queue = queues.get(rid)
            if queue is None:
                queue = queues[rid] = _CommandQueue()
            queue.add(te, (vx, vy, w))
        if t > self._now:
            self._now = t

    def update(self, frames: Iterable[DetectionFrame], now: float | None = None) -> None:
        """Process the detection frames delivered since the last call.

        Args:
            frames: Frames in any order.
            now: The current time (s); defaults to the newest send time among ``frames``.
        """
        batch = list(frames)
        if len(batch) > 1:
            batch.sort(key=_capture_order)
        tol = self.config.same_time_tolerance_s
        counts = self._counts
        latest = now
        if latest is None and batch:
            latest = max(f.t_sent for f in batch)
        # a frame no newer than the last one taken from its camera is a repeat (or too late): skip it
        camera_time = self._camera_time
        fresh = []
        for f in batch:
            last = camera_time.get(f.camera_id, -_INF)
            if f.t_capture <= last + tol:
                counts["frames"] += 1
                counts["stale"] += 1
                continue
            if math.isfinite(f.t_capture):
                camera_time[f.camera_id] = f.t_capture
            fresh.append(f)
        batch = fresh
        i, n = 0, len(batch)
        while i < n:
            t = batch[i].t_capture
            j = i + 1
            while j < n and batch[j].t_capture - t <= tol:
                j += 1
            if math.isfinite(t):
                self._process(batch[i:j], t)
            else:
                counts["invalid"] += j - i
            counts["frames"] += j - i
            i = j
        if latest is not None and math.isfinite(latest) and latest > self._now:
            self._now = latest
        if self._commands and self._vision_time > -_INF:
            ours = self._tracks[self.our_team] if self.our_team is not None else {}
            oldest = min((tr.time for tr in ours.values()), default=self._vision_time)
            cutoff = min(oldest, self._vision_time) - self.config.command_history_s
            for queue in self._commands.values():
                queue.forget_before(cutoff)

    # ------------------------------------------------------------------------------------------ queries
    def state_at(self, t: float) -> TrackerSnapshot:
        """Every track predicted to time ``t`` (s) without changing the tracker.

        The tracker predicts forward only: for a ``t`` before a track's latest detection that track's latest
        estimate is returned."""
        c = self.config
        vt = self._vision_time
        timeout = c.visible_timeout_s
        per_team: dict[Team, tuple[TrackedRobot, ...]] = {}
        poses: dict[tuple[Team, int], tuple[float, float, float, float, float, float]] = {}
        for team in (Team.BLUE, Team.YELLOW):
            out = []
            for rid in sorted(self._tracks[team]):
                tr = self._tracks[team][rid]
                pose, heading = tr.pose.copy(), tr.heading.copy()
                self._advance_robot(team, tr, pose, heading, t)
                seen = vt - tr.last_seen if vt > -_INF else _INF
                th = heading.angle
                out.append(
                    TrackedRobot(
                        team,
                        rid,
                        pose.x,
                        pose.y,
                        th,
                        pose.vx,
                        pose.vy,
                        heading.omega,
                        seen <= timeout,
                        seen,
                        pose.position_sigma,
                        heading.angle_sigma,
                    )
                )
                poses[(team, rid)] = (pose.x, pose.y, heading.theta, pose.vx, pose.vy, heading.omega)
            per_team[team] = tuple(out)
        ball = None
        if self._ball is not None:
            b = self._ball
            f = b.filter.copy()
            carrier = self._advance_ball(b, f, t, poses)
            seen = vt - b.last_seen
            ball = TrackedBall(
                f.x,
                f.y,
                f.vx,
                f.vy,
                seen <= timeout,
                seen,
                f.position_sigma,
                f.velocity_sigma,
                None if carrier is None else (carrier[0], carrier[1]),
            )
        return TrackerSnapshot(t, vt, per_team[Team.BLUE], per_team[Team.YELLOW], ball)

    def predict(self, latency: float | None = None) -> TrackerSnapshot:
        """The state at :attr:`now` + ``latency`` (default ``config.latency_s``)."""
        return self.state_at(self.now + (self.config.latency_s if latency is None else latency))

    # ------------------------------------------------------------------------------------------ frames
    def _process(self, group: list[DetectionFrame], t: float) -> None:
        counts = self._counts
        r, r_theta = self._r, self._r_theta
        gate = self.config.gate_chi2
        for frame in group:
            for team, detections in ((Team.BLUE, frame.robots_blue), (Team.YELLOW, frame.robots_yellow)):
                if not detections:
                    continue
                tracks = self._tracks[team]
                counts["detections"] += len(detections)
                for d in detections:
                    x, y, th, conf = d.x, d.y, d.orientation, d.confidence
                    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(th)):
                        counts["invalid"] += 1
                        continue
                    scale = 1.0 / conf if 0.05 < conf <= 1.0 else (1.0 if conf > 1.0 else 20.0)
                    tr = tracks.get(d.robot_id)
                    if tr is None:
                        tracks[d.robot_id] = self._new_robot(d.robot_id, x, y, th, t)
                        continue
                    if t < tr.time - _EPS:
                        counts["stale"] += 1
                        continue
                    if t - tr.last_seen > self.config.max_extrapolation_s:
                        tracks[d.robot_id] = self._new_robot(d.robot_id, x, y, th, t)
                        counts["robot_resets"] += 1
                        continue
                    pose = tr.pose
                    elapsed = min(t - tr.last_seen, self.config.impulse_max_age_s)
                    self._advance_robot(team, tr, pose, tr.heading, t)
                    tr.time = t
                    rr = r * scale
                    if pose.mahalanobis2(x, y, rr) > gate:
                        if pose.impulse_mahalanobis2(x, y, rr, self._bump_var, elapsed) > gate:
                            counts["rejected"] += 1
                            tr.rejections += 1
                            if tr.rejections >= self.config.reset_after_rejections:
                                tracks[d.robot_id] = self._new_robot(d.robot_id, x, y, th, t)
                                counts["robot_resets"] += 1
                            continue
                        pose.add_velocity_impulse(self._bump_var, elapsed)
                        counts["disturbed"] += 1
                    tr.rejections = 0
                    pose.update(x, y, rr)
                    tr.heading.update(th, r_theta * scale)
                    tr.last_seen = t
        self._process_balls(group, t)
        if t > self._vision_time:
            self._vision_time = t

    def _new_robot(self, robot_id: int, x: float, y: float, th: float, t: float) -> _RobotTrack:
        c = self.config
        pose = PlanarFilter(x, y, 0.0, 0.0, self._r, c.robot_initial_velocity_sigma**2)
        heading = AngleFilter(th, 0.0, self._r_theta, c.robot_initial_angular_velocity_sigma**2)
        return _RobotTrack(robot_id, pose, heading, t)

    # ------------------------------------------------------------------------------------------ robots
    def _advance_robot(self, team: Team, tr: _RobotTrack, pose: PlanarFilter, heading: AngleFilter, t: float) -> None:
        """Predict ``pose`` and ``heading`` (the track's filters or copies of them) from ``tr.time`` to ``t``."""
        t0 = tr.time
        if t <= t0:
            return
        own = team is self.our_team
        queue = self._commands.get(tr.robot_id) if own else None
        coast = tr.last_seen + self.config.max_extrapolation_s
        t_move = t if t < coast else coast
        if t_move > t0:
            if queue is not None and queue.times:
                self._move_commanded(tr.robot_id, pose, heading, t0, t_move, queue)
            else:
                q, qw = (self._q_own, self._qw_own) if own and queue is not None else (self._q_opp, self._qw_opp)
                pose.predict(t_move - t0, q)
                heading.predict(t_move - t0, qw)
        if t > t_move:
            # held still past the extrapolation horizon, its uncertainty growing
            start = t_move if t_move > t0 else t0
            pose.stop()
            heading.stop()
            pose.predict(t - start, self._q_opp)
            heading.predict(t - start, self._qw_opp)
            pose.cap_covariance(*self._caps)
            heading.cap_covariance(*self._angle_caps)

    def _move_commanded(
        self, robot_id: int, pose: PlanarFilter, heading: AngleFilter, t0: float, t1: float, queue: _CommandQueue
    ) -> None:
        """Integrate the sent commands from ``t0`` to ``t1`` (one piece per control period):
        :func:`sslenv.tracking._kernels.move_commanded` on the filters' packed state, compiled when numba is
        there (its Python source otherwise; the same arithmetic either way)."""
        params = self._command_params.get(robot_id)
        if params is None:
            vmax, amax, wmax, alpha, lateral = self._limits.get(robot_id, self._default_limits)
            c = self.config
            numbers = (vmax, amax, wmax, alpha, lateral, c.command_time_constant_s, c.control_period_s)
            numbers += (self._q_own, self._qw_own, self._q_opp, self._qw_opp, _EPS)
            params = self._command_params[robot_id] = (numbers, np.array(numbers, dtype=float))
        s = np.array(
            [pose.x, pose.y, pose.vx, pose.vy, pose.p_pp, pose.p_pv, pose.p_vv]
            + [heading.theta, heading.omega, heading.p_aa, heading.p_aw, heading.p_ww]
        )
        times, values = queue.arrays()
        if _jit.JIT:  # one array of parameters: numba's call costs grow with the arguments' count
            _kernels.move_commanded_packed(s, times, values, t0, t1, params[1])
        else:
            integrate = _kernels.move_commanded
            getattr(integrate, "py_func", integrate)(s, times, values, t0, t1, *params[0])
        pose.x, pose.y, pose.vx, pose.vy, pose.p_pp, pose.p_pv, pose.p_vv = s[:7].tolist()
        heading.theta, heading.omega, heading.p_aa, heading.p_aw, heading.p_ww = s[7:].tolist()

    def _robot_pose_at(self, team: Team, robot_id: int, t: float) -> tuple[float, float, float, float, float, float]:
        """(x, y, θ, vx, vy, ω) of a robot track predicted to ``t``; raises KeyError if it has none."""
        tr = self._tracks[team][robot_id]
        pose, heading = tr.pose, tr.heading
        if t > tr.time:
            pose, heading = pose.copy(), heading.copy()
            self._advance_robot(team, tr, pose, heading, t)
        return pose.x, pose.y, heading.theta, pose.vx, pose.vy, heading.omega

    # ------------------------------------------------------------------------------------------ ball
    def _new_ball(self, x: float, y: float, t: float, scale: float) -> _BallTrack:
        c = self.config
        f = BallFilter(x, y, 0.0, 0.0, self._r * scale, c.ball_initial_velocity_sigma**2, c.ball_rolling_decel)
        return _BallTrack(f, t)

    def _ball_is_near(self, x: float, y: float) -> bool:
        near2 = self._near2
        for tracks in self._tracks.values():
            for tr in tracks.values():
                dx, dy = tr.pose.x - x, tr.pose.y - y
                if dx * dx + dy * dy < near2:
                    return True
        walls = self._walls
        if walls is not None:
            margin = self.config.ball_near_wall_distance_m
            if abs(y) > walls[1] - margin or abs(x) > walls[0] - margin:
                return True
        return False

    def _advance_ball(
        self,
        track: _BallTrack,
        f: BallFilter,
        t: float,
        poses: dict[tuple[Team, int], tuple[float, float, float, float, float, float]] | None = None,
    ) -> tuple[Team, int, float, float] | None:
        """Predict ``f`` (the track's filter or a copy) from ``track.time`` to ``t``; returns the carrier used.

        ``poses`` holds robot states already predicted to ``t`` (queries); without it they are computed."""
        dt = t - track.time
        carrier = track.carrier
        if carrier is not None:
            team, rid, ox, oy = carrier
            state = None
            if poses is not None:
                state = poses.get((team, rid))
            elif rid in self._tracks[team]:
                state = self._robot_pose_at(team, rid, t)
            if state is None or t - track.last_seen > self.config.ball_carry_timeout_s:
                carrier = None
            elif dt > 0.0:
                x, y, th, vx, vy, w = state
                c, s = math.cos(th), math.sin(th)
                wx, wy = c * ox - s * oy, s * ox + c * oy
                f.x, f.y = x + wx, y + wy
                f.vx, f.vy = vx - w * wy, vy + w * wx
                f.predict_covariance(dt, self._q_ball_near)
                f.cap_covariance(*self._caps)
                return carrier
        if dt <= 0.0:
            return carrier
        q = self._q_ball_near if self._ball_is_near(f.x, f.y) else self._q_ball_free
        if t - track.last_seen > self.config.max_extrapolation_s:
            f.stop()
        f.predict(dt, q)
        if self._walls is not None:
            self._bounce(f)
        f.cap_covariance(*self._caps)
        return None

    def _bounce(self, f: BallFilter) -> None:
        """Reflect a predicted ball that went through a wall of the (walled) field."""
        lim_x, lim_y, goal_x, goal_y = self._walls  # type: ignore[misc]
        e = self.config.ball_wall_restitution
        x, y = f.x, f.y
        if abs(y) > lim_y:
            edge = math.copysign(lim_y, y)
            f.y = edge - (y - edge) * e
            f.vy = -f.vy * e
        x_lim = goal_x if abs(f.y) < goal_y else lim_x
        if abs(x) > x_lim:
            edge = math.copysign(x_lim, x)
            f.x = edge - (x - edge) * e
            f.vx = -f.vx * e

    def _process_balls(self, group: list[DetectionFrame], t: float) -> None:
        counts = self._counts
        c = self.config
        r = self._r
        main = self._ball
        if main is not None and t < main.time - _EPS:
            counts["stale"] += sum(len(f.balls) for f in group)
            return
        elapsed = 0.0
        eventful = False
        if main is not None:
            elapsed = min(t - main.last_seen, c.impulse_max_age_s)
            eventful = t - main.last_event <= c.ball_event_memory_s or self._ball_is_near(main.filter.x, main.filter.y)
            self._advance_ball(main, main.filter, t)
            main.time = t
        hit = False
        leftovers: list[tuple[float, float, float]] = []
        any_candidate = False
        for frame in group:
            if not frame.balls:
                continue
            counts["detections"] += len(frame.balls)
            candidates = []
            for b in frame.balls:
                if math.isfinite(b.x) and math.isfinite(b.y) and math.isfinite(b.confidence):
                    conf = b.confidence
                    candidates.append((b.x, b.y, 1.0 / conf if 0.05 < conf <= 1.0 else (1.0 if conf > 1 else 20.0)))
                else:
                    counts["invalid"] += 1
            if not candidates:
                continue
            any_candidate = True
            if main is None:
                k = min(range(len(candidates)), key=lambda i: candidates[i][2])
                x, y, scale = candidates[k]
                main = self._ball = self._new_ball(x, y, t, scale)
                hit = True
                leftovers.extend(cand for i, cand in enumerate(candidates) if i != k)
                continue
            f = main.filter
            best, best_d2 = -1, _INF
            for i, (x, y, scale) in enumerate(candidates):
                d2 = f.mahalanobis2(x, y, r * scale)
                if d2 < best_d2:
                    best, best_d2 = i, d2
            if best_d2 > c.gate_chi2 and eventful and not hit:
                # near a robot or a wall: was it kicked or did it bounce since the last frame?
                kick, elapsed2 = self._kick_var, elapsed
                best, best_d2 = -1, _INF
                for i, (x, y, scale) in enumerate(candidates):
                    d2 = f.impulse_mahalanobis2(x, y, r * scale, kick, elapsed2)
                    if d2 < best_d2:
                        best, best_d2 = i, d2
                if best_d2 <= c.gate_chi2:
                    f.add_velocity_impulse(kick, elapsed2)
                    main.last_event = t
                    counts["ball_events"] += 1
            if best_d2 <= c.gate_chi2:
                x, y, scale = candidates[best]
                f.update(x, y, r * scale)
                hit = True
                leftovers.extend(cand for i, cand in enumerate(candidates) if i != best)
            else:
                leftovers.extend(candidates)
        if hit:
            assert main is not None
            main.last_seen = t
            main.hits += 1
            main.carrier = None
        elif any_candidate:
            counts["ball_rejected"] += 1
        if leftovers or self._tentatives:
            self._process_tentatives(leftovers, t, main if hit else None)
        if not hit and main is not None:
            promoted = self._promote(t)
            if promoted is None and main.carrier is None:
                self._maybe_carry(main, t)

    def _process_tentatives(
        self, leftovers: list[tuple[float, float, float]], t: float, main: _BallTrack | None
    ) -> None:
        c = self.config
        r = self._r
        tentatives = self._tentatives
        for tent in tentatives:
            self._advance_ball(tent, tent.filter, t)
            tent.time = t
        for x, y, scale in leftovers:
            if main is not None:
                dx, dy = x - main.filter.x, y - main.filter.y
                if dx * dx + dy * dy <= self._dup2:
                    continue  # the same ball, seen by another camera
            best, best_d2 = None, c.gate_chi2
            for tent in tentatives:
                d2 = tent.filter.mahalanobis2(x, y, r * scale)
                if d2 <= best_d2:
                    best, best_d2 = tent, d2
            if best is None:
                tentatives.append(self._new_ball(x, y, t, scale))
                continue
            best.filter.update(x, y, r * scale)
            if best.last_seen < t - _EPS:
                best.hits += 1
            best.last_seen = t
        keep = [tt for tt in tentatives if t - tt.last_seen <= c.ball_tentative_timeout_s]
        if main is not None:  # tentatives that merely follow the ball track are not alternatives to it
            fx, fy = main.filter.x, main.filter.y
            keep = [tt for tt in keep if (tt.filter.x - fx) ** 2 + (tt.filter.y - fy) ** 2 > self._dup2]
        if len(keep) > c.ball_max_tentatives:
            keep.sort(key=lambda tt: (-tt.hits, -tt.last_seen))
            keep = keep[: c.ball_max_tentatives]
        self._tentatives = keep

    def _promote(self, t: float) -> _BallTrack | None:
        best = None
        for tent in self._tentatives:
            if tent.hits >= self.config.ball_confirm_hits and tent.last_seen >= t - _EPS:
                if best is None or tent.hits > best.hits:
                    best = tent
        if best is not None:
            self._tentatives.remove(best)
            self._ball = best
            self._counts["ball_replaced"] += 1
        return best

    def _maybe_carry(self, main: _BallTrack, t: float) -> None:
        f = main.filter
        nearest, nearest_d2 = None, self._carry2
        for team, tracks in self._tracks.items():
            for rid, tr in tracks.items():
                dx, dy = f.x - tr.pose.x, f.y - tr.pose.y
                d2 = dx * dx + dy * dy
                if d2 < nearest_d2:
                    nearest, nearest_d2 = (team, rid), d2
        if nearest is None:
            return
        team, rid = nearest
        x, y, th, _, _, _ = self._robot_pose_at(team, rid, t)
        c, s = math.cos(th), math.sin(th)
        dx, dy = f.x - x, f.y - y
        main.carrier = (team, rid, c * dx + s * dy, -s * dx + c * dy)


def _capture_order(frame: DetectionFrame) -> tuple[float, int]:
    t = frame.t_capture
    return (t if math.isfinite(t) else _INF, frame.camera_id)
