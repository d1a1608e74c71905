"""The observation vector: layout, builder and decoder.

Every agent gets a float32 vector in its **team frame** (its own goal at −x, the x-axis toward the
opponents' goal; in the league frame the team defending +x sees x, y, headings and velocities rotated by
π). Values are normalised and clipped to the finite bounds of :meth:`ObservationLayout.bounds`.

Layout for a team of ``n`` robots against ``m`` (blocks in this order; ``.slices`` gives each block):

====================  =====  ==========================================================================
block                 size   features (per object)
====================  =====  ==========================================================================
``ego``               10     x, y, vx, vy, ω, cos θ, sin θ, visible, age, is_diff
``ball``              6      x, y, vx, vy, visible, age
``teammates``         9(n−1) x, y, vx, vy, ω, cos θ, sin θ, visible, age — teammates in id order, ego skipped
``opponents``         9m     same, opponents in id order
``game``              21     referee command one-hot (12, team-relative, :data:`TEAM_COMMANDS`),
                             ball_in_play, stage one-hot (first half, half time, second half, post game),
                             stage time left / half length, our score / 10, their score / 10,
                             time since the newest vision frame was captured (s)
====================  =====  ==========================================================================

Scales: x by the boundary half-length (goal line + run-off + goal depth), y by the boundary half-width,
robot velocities by 4 m/s, ball velocities by 8 m/s, ω by 10 rad/s; ages in seconds (capped at 5).
*visible* is 1 when the object was in the newest delivered vision frame; *age* is the time since the frame
it was last seen in was captured (so it includes the vision latency). Velocities are finite differences of
consecutive sightings (no filtering — tracking is the agent's job). An object never seen has visible 0,
age 5 and zeros elsewhere. With ``observe="truth"`` the same layout holds the exact state (visible 1, age 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np

from sslenv.field import FieldGeometry
from sslenv.types import RefereeCommand, RefereeState, Stage, Team
from sslenv.vision import VisionFrame

__all__ = [
    "TeamCommand",
    "TEAM_COMMANDS",
    "ObservationLayout",
    "ObjectView",
    "GameView",
    "DecodedObservation",
    "ObservationBuilder",
]

ROBOT_FEATURES = ("x", "y", "vx", "vy", "omega", "cos", "sin", "visible", "age")
EGO_FEATURES = ROBOT_FEATURES + ("is_diff",)
BALL_FEATURES = ("x", "y", "vx", "vy", "visible", "age")
MAX_AGE = 5.0
ROBOT_SPEED_SCALE = 4.0
BALL_SPEED_SCALE = 8.0
OMEGA_SCALE = 10.0


class TeamCommand(IntEnum):
    """A referee command as one team sees it."""

    HALT = 0
    STOP = 1
    NORMAL_START = 2
    FORCE_START = 3
    OUR_KICKOFF = 4
    THEIR_KICKOFF = 5
    OUR_PENALTY = 6
    THEIR_PENALTY = 7
    OUR_FREE_KICK = 8
    THEIR_FREE_KICK = 9
    OUR_TIMEOUT = 10
    THEIR_TIMEOUT = 11

    @classmethod
    def of(cls, command: RefereeCommand, team: Team) -> TeamCommand:
        """The team-relative form of a league command."""
        owner = command.team
        kind = command.kind
        if owner is None:
            return cls[kind]
        ours = owner is team
        name = {
            "PREPARE_KICKOFF": "KICKOFF",
            "PREPARE_PENALTY": "PENALTY",
            "DIRECT_FREE": "FREE_KICK",
            "TIMEOUT": "TIMEOUT",
        }[kind]
        return cls[("OUR_" if ours else "THEIR_") + name]


TEAM_COMMANDS = tuple(TeamCommand)
_STAGES = (Stage.NORMAL_FIRST_HALF, Stage.NORMAL_HALF_TIME, Stage.NORMAL_SECOND_HALF, Stage.POST_GAME)
GAME_SIZE = len(TEAM_COMMANDS) + 1 + len(_STAGES) + 4


@dataclass(frozen=True)
class ObjectView:
    """One decoded object in the team frame (m, rad, m/s, rad/s, s)."""

    x: float
    y: float
    orientation: float
    vx: float
    vy: float
    omega: float
    visible: bool
    age: float

    @property
    def seen(self) -> bool:
        """True when the object has been seen at least once (its values mean something)."""
        return self.age < MAX_AGE


@dataclass(frozen=True)
class GameView:
    """The decoded game block."""

    command: TeamCommand
    ball_in_play: bool
    stage: Stage
    stage_time_left: float
    our_score: int
    their_score: int
    frame_age: float


@dataclass(frozen=True)
class DecodedObservation:
    """An observation turned back into structured, team-frame detections.

    Attributes:
        robot_index: The ego robot's id.
        own: Own robots by id (the ego included, at ``own[robot_index]``).
        opponents: Opponent robots by id.
        ball: The ball.
        game: Referee and match state.
        ego_is_diff: True when the ego robot is a diffbot.
    """

    robot_index: int
    own: tuple[ObjectView, ...]
    opponents: tuple[ObjectView, ...]
    ball: ObjectView
    game: GameView
    ego_is_diff: bool

    @property
    def ego(self) -> ObjectView:
        """The observing robot."""
        return self.own[self.robot_index]


class ObservationLayout:
    """Where everything sits in one team's observation vectors, and how to read it back.

    Args:
        field: Field geometry (position scales).
        n_own: Robots in the observing team.
        n_opponents: Robots in the other team.
        half_duration_s: Length of a half (s), the scale of the time-left feature.
    """

    def __init__(self, field: FieldGeometry, n_own: int, n_opponents: int, half_duration_s: float) -> None:
        self.field = field
        self.n_own = n_own
        self.n_opponents = n_opponents
        self.half_duration_s = half_duration_s
        self.x_scale = field.boundary_half_length + field.goal_depth
        self.y_scale = field.boundary_half_width
        nr = len(ROBOT_FEATURES)
        sizes = {
            "ego": len(EGO_FEATURES),
            "ball": len(BALL_FEATURES),
            "teammates": nr * (n_own - 1),
            "opponents": nr * n_opponents,
            "game": GAME_SIZE,
        }
        self.slices: dict[str, slice] = {}
        start = 0
        for name, size in sizes.items():
            self.slices[name] = slice(start, start + size)
            start += size
        self.size = start

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Finite (low, high) float32 arrays of the observation space."""
        low = np.full(self.size, -1.0, dtype=np.float32)
        high = np.full(self.size, 1.0, dtype=np.float32)

        def robot_block(start: int, ego: bool) -> None:
            low[start : start + 2], high[start : start + 2] = -1.5, 1.5  # positions
            low[start + 2 : start + 5], high[start + 2 : start + 5] = -2.0, 2.0  # velocities, omega
            low[start + 7], high[start + 7] = 0.0, 1.0  # visible
            low[start + 8], high[start + 8] = 0.0, MAX_AGE  # age
            if ego:
                low[start + 9], high[start + 9] = 0.0, 1.0

        robot_block(self.slices["ego"].start, True)
        b = self.slices["ball"].start
        low[b : b + 2], high[b : b + 2] = -1.5, 1.5
        low[b + 2 : b + 4], high[b + 2 : b + 4] = -2.0, 2.0
        low[b + 4], high[b + 4] = 0.0, 1.0
        low[b + 5], high[b + 5] = 0.0, MAX_AGE
        nr = len(ROBOT_FEATURES)
        for name in ("teammates", "opponents"):
            s = self.slices[name]
            for start in range(s.start, s.stop, nr):
                robot_block(start, False)
        g = self.slices["game"]
        low[g], high[g] = 0.0, 1.0
        high[g.stop - 3 : g.stop - 1] = 10.0  # scores / 10: up to 100 goals
        high[g.stop - 1] = MAX_AGE
        return low, high

    # ----------------------------------------------------------------------------------------- decode
    def _robot(self, v: np.ndarray) -> ObjectView:
        return ObjectView(
            x=float(v[0]) * self.x_scale,
            y=float(v[1]) * self.y_scale,
            orientation=math.atan2(float(v[6]), float(v[5])),
            vx=float(v[2]) * ROBOT_SPEED_SCALE,
            vy=float(v[3]) * ROBOT_SPEED_SCALE,
            omega=float(v[4]) * OMEGA_SCALE,
            visible=bool(v[7] > 0.5),
            age=float(v[8]),
        )

    def decode(self, obs: np.ndarray, robot_index: int) -> DecodedObservation:
        """Turn one agent's observation back into team-frame detections.

        Args:
            obs: The agent's observation vector.
            robot_index: The agent's robot id (``blue_3`` → 3).

        Raises:
            ValueError: for a vector of the wrong size or an id out of range.
        """
        obs = np.asarray(obs)
        if obs.shape != (self.size,):
            raise ValueError(f"expected an observation of shape ({self.size},), got {obs.shape}")
        if not 0 <= robot_index < self.n_own:
            raise ValueError(f"robot_index {robot_index} out of range 0..{self.n_own - 1}")
        nr = len(ROBOT_FEATURES)
        ego_block = obs[self.slices["ego"]]
        ego = self._robot(ego_block)
        mates_block = obs[self.slices["teammates"]]
        mates = [self._robot(mates_block[k * nr : (k + 1) * nr]) for k in range(self.n_own - 1)]
        own = tuple(mates[:robot_index] + [ego] + mates[robot_index:])
        opp_block = obs[self.slices["opponents"]]
        opponents = tuple(self._robot(opp_block[k * nr : (k + 1) * nr]) for k in range(self.n_opponents))
        b = obs[self.slices["ball"]]
        ball = ObjectView(
            x=float(b[0]) * self.x_scale,
            y=float(b[1]) * self.y_scale,
            orientation=0.0,
            vx=float(b[2]) * BALL_SPEED_SCALE,
            vy=float(b[3]) * BALL_SPEED_SCALE,
            omega=0.0,
            visible=bool(b[4] > 0.5),
            age=float(b[5]),
        )
        g = obs[self.slices["game"]]
        nc = len(TEAM_COMMANDS)
        command = TEAM_COMMANDS[int(np.argmax(g[:nc]))]
        stage = _STAGES[int(np.argmax(g[nc + 1 : nc + 1 + len(_STAGES)]))]
        rest = g[nc + 1 + len(_STAGES) :]
        game = GameView(
            command=command,
            ball_in_play=bool(g[nc] > 0.5),
            stage=stage,
            stage_time_left=float(rest[0]) * self.half_duration_s,
            our_score=int(round(float(rest[1]) * 10)),
            their_score=int(round(float(rest[2]) * 10)),
            frame_age=float(rest[3]),
        )
        return DecodedObservation(robot_index, own, opponents, ball, game, bool(ego_block[9] > 0.5))


class ObservationBuilder:
    """Keeps the latest sightings of every object (league frame) and builds every agent's vector at once.

    The build is one gather from a per-team source vector (league-frame features, and the same flipped for
    the team defending +x) through a precomputed index table, then one clip: a handful of NumPy calls for
    all agents together.

    Args:
        field: Field geometry.
        n_blue: Blue team size.
        n_yellow: Yellow team size.
        is_diff: shape (N,) drive type of every robot (blue first).
        half_duration_s: Length of a half (s).
    """

    def __init__(
        self, field: FieldGeometry, n_blue: int, n_yellow: int, is_diff: np.ndarray, half_duration_s: float
    ) -> None:
        self.n_blue = n_blue
        self.n_yellow = n_yellow
        n = n_blue + n_yellow
        self.n = n
        self.layouts = {
            Team.BLUE: ObservationLayout(field, n_blue, n_yellow, half_duration_s),
            Team.YELLOW: ObservationLayout(field, n_yellow, n_blue, half_duration_s),
        }
        self.half_duration_s = half_duration_s
        lay_b = self.layouts[Team.BLUE]
        sx, sy = 1.0 / lay_b.x_scale, 1.0 / lay_b.y_scale
        # sightings: per robot x, y, vx, vy, omega, orientation (the first five scale straight into features)
        self._scale5 = np.array([sx, sy, 1.0 / ROBOT_SPEED_SCALE, 1.0 / ROBOT_SPEED_SCALE, 1.0 / OMEGA_SCALE])
        self._scale_xy = np.array([sx, sy])
        # ---- source vector: robots (n × 9), ball (6), is_diff (n), game blue (G), game yellow (G)
        nr = len(ROBOT_FEATURES)
        self._b0 = n * nr
        self._d0 = self._b0 + len(BALL_FEATURES)
        self._g0 = {Team.BLUE: self._d0 + n, Team.YELLOW: self._d0 + n + GAME_SIZE}
        self.source_size = self._d0 + n + 2 * GAME_SIZE
        # row 0: league frame (the team defending −x); row 1: flipped (the team defending +x)
        self._pair = np.zeros((2, self.source_size), dtype=np.float32)
        self._base = self._pair[0]
        self._base[self._d0 : self._d0 + n] = np.asarray(is_diff, dtype=np.float32)
        flip = np.ones(self.source_size, dtype=np.float32)
        for i in range(n):
            for j in (0, 1, 2, 3, 5, 6):  # x, y, vx, vy, cos, sin
                flip[i * nr + j] = -1.0
        flip[self._b0 : self._b0 + 4] = -1.0
        self._flip = flip
        self._robot_view = self._base[: n * nr].reshape(n, nr)
        self._index = {}
        for blue_row in (0, 1):
            rows = []
            for team, first, count, opp_first, opp_count in (
                (Team.BLUE, 0, n_blue, n_blue, n_yellow),
                (Team.YELLOW, n_blue, n_yellow, 0, n_blue),
            ):
                row = blue_row if team is Team.BLUE else 1 - blue_row
                offset = row * self.source_size
                for k in range(count):
                    me = first + k
                    idx = [me * nr + j for j in range(nr)] + [self._d0 + me]
                    idx += list(range(self._b0, self._b0 + len(BALL_FEATURES)))
                    for mate in range(first, first + count):
                        if mate != me:
                            idx += [mate * nr + j for j in range(nr)]
                    for o in range(opp_first, opp_first + opp_count):
                        idx += [o * nr + j for j in range(nr)]
                    idx += list(range(self._g0[team], self._g0[team] + GAME_SIZE))
                    rows.append([offset + i for i in idx])
            self._index[bool(blue_row)] = np.array(rows, dtype=np.intp)
        low_b, high_b = lay_b.bounds()
        low_y, high_y = self.layouts[Team.YELLOW].bounds()
        self._low = np.concatenate([np.tile(low_b, (n_blue, 1)), np.tile(low_y, (n_yellow, 1))])
        self._high = np.concatenate([np.tile(high_b, (n_blue, 1)), np.tile(high_y, (n_yellow, 1))])
        self._game_key: tuple | None = None
        self.reset()

    def reset(self) -> None:
        """Forget every sighting."""
        n = self.n
        self.robot_state = np.zeros((n, 6))  # x, y, vx, vy, omega, orientation
        self.robot_time = np.full(n, -np.inf)
        self.robot_visible = np.zeros(n, dtype=bool)
        self.ball_pos = (0.0, 0.0)
        self.ball_vel = (0.0, 0.0)
        self.ball_time = -math.inf
        self.ball_visible = False
        self.frame_time = -math.inf
        self._oldest_time = -math.inf
        self._game_key = None
        self._unseen = True
        # views used every step (slicing costs more than the arithmetic on arrays this small)
        st = self.robot_state
        robots = self._robot_view
        self._v_state05 = st[:, 0:5]
        self._v_state_xy = st[:, 0:2]
        self._v_state_vxy = st[:, 2:4]
        self._v_state_w = st[:, 4]
        self._v_state_th = st[:, 5]
        self._v_feat05 = robots[:, 0:5]
        self._v_cos = robots[:, 5]
        self._v_sin = robots[:, 6]
        self._v_visible = robots[:, 7]
        self._v_age = robots[:, 8]
        self._v_flipped = self._pair[1]
        self._v_pair_flat = self._pair.reshape(-1)

    @property
    def robot_pose(self) -> np.ndarray:
        """shape (N, 3): last seen x, y, orientation of every robot (league frame)."""
        return self.robot_state[:, [0, 1, 5]]

    @property
    def robot_vel(self) -> np.ndarray:
        """shape (N, 3): estimated vx, vy, omega of every robot (league frame)."""
        return self.robot_state[:, 2:5]

    # ----------------------------------------------------------------------------------------- updates
    def update_frame(self, frame: VisionFrame, fresh_s: float = 0.25) -> None:
        """Take in one delivered vision frame.

        Velocities are finite differences with the previous sighting if it is at most ``fresh_s`` old (else
        0). The ball is the candidate nearest to where the previous ball would be now (within 0.5 m), else
        the most confident candidate.
        """
        t = frame.t_capture
        st = self.robot_state
        rt = self.robot_time
        pose = frame.robot_pose
        hidden: list[int] = []
        if not frame.all_seen:
            hidden = np.flatnonzero(~frame.robot_seen).tolist()
            kept_state = st[hidden]
            kept_time = rt[hidden]
        dt = t - rt
        if t - self._oldest_time > fresh_s or t <= self.frame_time:
            # some sighting is stale (or this frame is not newer): those give no velocity
            with np.errstate(divide="ignore"):
                inv = np.where((dt > fresh_s) | (dt <= 1e-9), 0.0, 1.0 / dt)
        else:
            inv = 1.0 / dt
        xy = pose[:, 0:2]
        th = pose[:, 2]
        vxy = self._v_state_vxy
        np.subtract(xy, self._v_state_xy, out=vxy)
        vxy *= inv[:, None]
        w = self._v_state_w
        np.subtract(th, self._v_state_th, out=w)
        w *= inv
        self._v_state_xy[...] = xy
        self._v_state_th[...] = th
        rt.fill(t)
        if hidden:
            st[hidden] = kept_state
            rt[hidden] = kept_time
            self._oldest_time = float(rt.min())
        else:
            self._oldest_time = t
        self.robot_visible = frame.robot_seen
        self.frame_time = t

        balls = frame.balls
        k = balls.shape[0]
        if k == 0:
            self.ball_visible = False
            return
        pick = 0
        dtb = t - self.ball_time
        if k > 1:
            pick = int(np.argmax(frame.ball_confidence))
            if dtb <= 1.0:
                gx = self.ball_pos[0] + self.ball_vel[0] * dtb
                gy = self.ball_pos[1] + self.ball_vel[1] * dtb
                dist = np.hypot(balls[:, 0] - gx, balls[:, 1] - gy)
                nearest = int(np.argmin(dist))
                if dist[nearest] <= 0.5:
                    pick = nearest
        bx, by = balls[pick].tolist()
        if 1e-9 < dtb <= fresh_s:
            self.ball_vel = ((bx - self.ball_pos[0]) / dtb, (by - self.ball_pos[1]) / dtb)
        else:
            self.ball_vel = (0.0, 0.0)
        self.ball_pos = (bx, by)
        self.ball_time = t
        self.ball_visible = True

    def update_truth(self, robots: np.ndarray, ball: np.ndarray, time: float) -> None:
        """Replace every sighting by the exact state at ``time`` (``observe="truth"`` and ideal realism)."""
        st = self.robot_state
        st[:, 0:2] = robots[:, 0:2]
        st[:, 2:5] = robots[:, 3:6]
        st[:, 5] = robots[:, 2]
        self.robot_time.fill(time)
        self._oldest_time = time
        self.robot_visible = self._all_visible
        bx, by, bvx, bvy = ball[0:4].tolist()
        self.ball_pos = (bx, by)
        self.ball_vel = (bvx, bvy)
        self.ball_time = time
        self.ball_visible = True
        self.frame_time = time

    def update_estimate(self, snapshot: Any, n_blue: int) -> None:
        """Replace every sighting by a tracker's estimate (``observe="tracked"``).

        Args:
            snapshot: A :class:`~sslenv.tracking.TrackerSnapshot` (league frame) at the query time.
            n_blue: Blue team size (robot rows: blue first).
        """
        st = self.robot_state
        rt = self.robot_time
        visible = np.zeros(self.n, dtype=bool)
        vision_time = snapshot.vision_time
        for offset, robots in ((0, snapshot.blue), (n_blue, snapshot.yellow)):
            for r in robots:
                i = offset + r.robot_id
                if i >= self.n or (offset == 0 and r.robot_id >= n_blue):
                    continue
                st[i] = (r.x, r.y, r.vx, r.vy, r.omega, r.orientation)
                rt[i] = vision_time - r.time_since_seen
                visible[i] = r.visible
        self.robot_visible = visible
        self._oldest_time = float(rt.min())
        ball = snapshot.ball
        if ball is not None:
            self.ball_pos = (ball.x, ball.y)
            self.ball_vel = (ball.vx, ball.vy)
            self.ball_time = vision_time - ball.time_since_seen
            self.ball_visible = bool(ball.visible)
        else:
            self.ball_visible = False
        self.frame_time = vision_time

    @property
    def _all_visible(self) -> np.ndarray:
        return np.ones(self.n, dtype=bool)

    # ----------------------------------------------------------------------------------------- build
    def _game_block(self, team: Team, referee: RefereeState, time_left: float, frame_age: float) -> np.ndarray:
        g = np.zeros(GAME_SIZE)
        nc = len(TEAM_COMMANDS)
        g[int(TeamCommand.of(referee.command, team))] = 1.0
        g[nc] = 1.0 if referee.ball_in_play else 0.0
        if referee.stage in _STAGES:
            g[nc + 1 + _STAGES.index(referee.stage)] = 1.0
        rest = nc + 1 + len(_STAGES)
        g[rest] = min(max(time_left / self.half_duration_s, 0.0), 1.0)
        g[rest + 1] = referee.score(team) / 10.0
        g[rest + 2] = referee.score(team.opponent) / 10.0
        g[rest + 3] = frame_age
        return g

    def build(self, time: float, referee: RefereeState, time_left: float) -> np.ndarray:
        """Every agent's observation, shape (N, size) float32: blue agents first, then yellow.

        Args:
            time: Simulation time now (s), for the ages.
            referee: Current referee state (command, stage, score, sides); its ``stage_time_left`` is not
                read (``time_left`` is).
            time_left: Seconds left in the stage.
        """
        base = self._base
        robots = self._robot_view
        th = self._v_state_th
        np.multiply(self._v_state05, self._scale5, out=self._v_feat05)
        np.cos(th, out=self._v_cos)
        np.sin(th, out=self._v_sin)
        self._v_visible[...] = self.robot_visible
        np.subtract(time, self.robot_time, out=self._v_age)
        if self._unseen:
            never = ~np.isfinite(self.robot_time)
            if never.any():
                robots[never, 0:7] = 0.0
            else:
                self._unseen = False
        b0 = self._b0
        if self.ball_time > -math.inf:
            sx, sy = self._scale_xy.tolist()
            base[b0 : b0 + 4] = (
                self.ball_pos[0] * sx,
                self.ball_pos[1] * sy,
                self.ball_vel[0] / BALL_SPEED_SCALE,
                self.ball_vel[1] / BALL_SPEED_SCALE,
            )
            base[b0 + 5] = time - self.ball_time
        else:
            base[b0 : b0 + 4] = 0.0
            base[b0 + 5] = MAX_AGE
        base[b0 + 4] = 1.0 if self.ball_visible else 0.0
        frame_age = min(time - self.frame_time, MAX_AGE) if self.frame_time > -math.inf else MAX_AGE
        key = (referee.command, referee.ball_in_play, referee.stage, referee.score_blue, referee.score_yellow)
        if key != self._game_key:
            self._game_key = key
            for team in (Team.BLUE, Team.YELLOW):
                g0 = self._g0[team]
                base[g0 : g0 + GAME_SIZE] = self._game_block(team, referee, time_left, frame_age)
        rest = len(TEAM_COMMANDS) + 1 + len(_STAGES)
        left = min(max(time_left / self.half_duration_s, 0.0), 1.0)
        for g0 in self._g0.values():
            base[g0 + rest] = left
            base[g0 + rest + 3] = frame_age
        np.multiply(base, self._flip, out=self._v_flipped)
        out = self._v_pair_flat[self._index[referee.blue_on_positive_half]]
        np.maximum(out, self._low, out=out)
        np.minimum(out, self._high, out=out)
        return out
