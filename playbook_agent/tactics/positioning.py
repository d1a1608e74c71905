"""Positioning tactics (paper table 2, SPEC §11): position for pass, for a loose ball, for a deflection, for a
rebound; position (go and face); stop.

The four *region* tactics choose, every frame, the best of a few random points of their region
(:func:`~playbook_agent.evaluation.best_point` with the team's seeded generator, the previous choice
competing with a hysteresis bonus so the choice does not flicker), score them with one vectorised NumPy pass
(:func:`score_points`) and drive there:

=========================  ===========================================================  ==================
tactic                     score of a point ``p`` (higher is better)                    faces
=========================  ===========================================================  ==================
position_for_pass          pass ball → p: open × (safe + 0.1), as ``pass_evaluation``'s   the ball
                           open and safety scores, × (0.4 + 0.6 · shot quality at p)
position_for_loose_ball    −(our time to the ball from p) + 0.5 · clip(their time − ours,  the ball
                           −1, 1) − 0.1 · |p − ball stop point| (intercept timing)
position_for_deflection    redirect feasibility (1 below 60° between the directions to   bisector of ball
                           ball and goal, 0 from 90°) × (0.2 + 0.8 · shot quality) ×     and goal
                           (0.5 + 0.5 · open lane ball → p)                              directions
position_for_rebound       open shot angle at their goal from p (rad)                    their goal's aim
=========================  ===========================================================  ==================

Shot quality is ``min(1, open angle / 0.3 rad)``; the open angle is the widest open interval of their goal
mouth seen from ``p``, past every robot but the positioning one (as
:func:`~playbook_agent.evaluation.shot_aim`). :func:`reference_score` computes the same criteria point by
point with the evaluation module's exact functions (``pass_evaluation``, ``shot_aim``, ``intercept``); it is
what the tests and the bench judge the choices by, and the vectorised scores approximate it (the goal mouth
and the pass target as rays, the flight as samples).

Points a field robot cannot or must not stand on never win: outside the field (robot radius plus 3 cm from
the walls), in our defense area (grown by the robot radius plus 3 cm; the goalie may), in a goal, within
0.22 m of another robot, within 0.2 m of the ball (0.55 m when the rules say keep away), within 0.3 m of a
point a teammate's positioning tactic chose this frame. If no sample of the region is allowed, the robot
goes to the region's centre moved into the allowed area. A region that cannot be resolved, or a lost ball
(unseen for more than 1 s), makes the robot hold its place.

Every region tactic is a non-ball tactic; its status is ``completed`` while the robot is on its point
(within 3 cm, slower than 0.1 m/s) and ``running`` otherwise; its cost is the travel time to the point.

Cost per frame: the frame's shared inputs (robot arrays, the ball-relative cones, the ball path and the
opponents' time to it) are built once (``ctx.memo``); each tactic scores ``N_SAMPLES`` + 1 points in one
vectorised pass (blocked cones as intervals, the widest gap by sorting; the pass flight at 8 samples, the
ball path at 32). Measured (``experiments.scenarios_positioning.tick_timing``, CPython 3.11, NumPy 2.4, a
shared 2-core machine under load ≈ 1): one frame of ``tick()`` for five robots (position, pass,
deflection, rebound, loose ball) 0.66 ms median, about 130 µs per robot; alone, the vectorised scoring of
17 points takes 100 µs (pass), 77 µs (deflection), 31 µs (rebound), 17 µs (loose ball), and
``best_point``'s own sampling and bookkeeping 17 µs.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from playbook_agent.evaluation import (
    BALL_RADIUS,
    ROBOT_ACCEL,
    ROBOT_MAX_SPEED,
    ROBOT_RADIUS,
    Aim,
    best_point,
    exit_distance,
    intercept,
    pass_evaluation,
    shot_aim,
)
from playbook_agent.motion import MotionTarget, wrap_angle
from playbook_agent.skills.base import MotionRequest, hold
from playbook_agent.tactics import _kernels
from playbook_agent.tactics.base import (
    REQUIRED,
    Param,
    Tactic,
    TacticContext,
    TacticStatus,
    register_tactic,
    resolve_point,
    resolve_region,
)
from playbook_agent.world import RobotState
from sslenv import _jit
from sslenv.field import FieldGeometry

__all__ = [
    "N_SAMPLES",
    "PositionForDeflection",
    "PositionForLooseBall",
    "PositionForPass",
    "PositionForRebound",
    "Position",
    "ScoringFrame",
    "Stop",
    "allowed_points",
    "reference_score",
    "score_points",
    "scoring_frame",
]

N_SAMPLES: int = 16
"""Random points of the region scored per frame (the previous choice is scored too)."""

HYSTERESIS: dict[str, float] = {"pass": 0.05, "loose_ball": 0.05, "deflection": 0.05, "rebound": 0.02}
"""Bonus of the previous choice, in each score's units (rebound: rad; loose ball: s)."""

ARRIVED_DISTANCE = 0.03
"""On the spot: within this of the point (m) ..."""
ARRIVED_SPEED = 0.1
"""... and slower than this (m/s)."""
ARRIVED_HEADING = 0.1
"""``position`` with an angle: and within this of it (rad)."""
STOPPED_SPEED = 0.05
"""``stop`` is completed below this speed (m/s)."""

SHOT_REFERENCE = 0.3
"""An open shot angle this wide (rad, about 17°) or wider is a full-quality shot."""
DEFLECTION_EASY = math.radians(60.0)
"""Angle between the directions to ball and goal up to which a one-touch redirect is easy (rad)."""
DEFLECTION_LIMIT = math.radians(90.0)
"""... and from which it is not feasible (rad)."""

PLACE_MARGIN = 0.03  # extra clearance of walls and the defense area (m)
ROBOT_CLEARANCE = 0.22  # a chosen point keeps this far from every other robot's centre (m)
BALL_CLEARANCE = 0.20  # ... and from the ball (m)
KEEP_AWAY_CLEARANCE = 0.55  # ... under STOP and their restarts (m)
CLAIM_CLEARANCE = 0.30  # ... and from points teammates chose this frame (m)
PASSER_DISTANCE = 0.25  # our robots this close to the ball are the passer: they do not block its lanes (m)

_BLOCK = ROBOT_RADIUS + BALL_RADIUS  # a line must clear a robot centre by this (m)
_CLAIM_R2 = CLAIM_CLEARANCE * CLAIM_CLEARANCE
_REACH = ROBOT_RADIUS + BALL_RADIUS  # a robot centre this close to the ball has it (m)
_FLIGHT_SAMPLES = 8
_FLIGHT_FRACTIONS = np.linspace(0.0, 1.0, _FLIGHT_SAMPLES)
_PATH_SAMPLES = 32
_PATH_HORIZON = 4.0  # s
_OPEN_BONUS = 0.1  # an open but interceptable lane still beats a blocked one
_ARRIVE_SPEED = 1.0  # wanted pass speed at the receiver (m/s), as pass_evaluation's default
_CLEARANCE_SCALE = 0.3  # pass_evaluation's default (m)
_BALL_LOST_AGE = 1.0  # s, as Tactic.tick

_FRAME_KEY = ("positioning", "frame")
_CLAIMS_KEY = ("positioning", "claims")
_PATH_KEY = ("positioning", "ball_path")

KINDS = ("pass", "loose_ball", "deflection", "rebound")


# --------------------------------------------------------------------------------------------- the frame


class ScoringFrame:
    """The inputs every region tactic scores with, built once per frame (:func:`scoring_frame`).

    Attributes:
        ball: Ball position (m, team frame).
        ball_velocity: Ball velocity (m/s).
        ball_lost: The ball has been unseen for more than 1 s.
        our_ids: Our robots' ids, in the order of ``ours``.
        ours: Our robots' centres, shape ``(n, 2)`` (m).
        theirs: Their robots' centres, shape ``(k, 2)`` (m).
        theirs_x: Their x coordinates, contiguous, shape ``(k,)`` (m); ``theirs_y`` likewise.
        field: Field geometry.
        decel: Ball rolling deceleration (m/s²).
        kick_max_speed: Largest kick speed (m/s).
        keep_away: Keep 0.5 m from the ball (STOP, their restarts).
        opp_speed: The opponents' speed bound in intercept estimates (m/s; the default robot model's, or the
            opponent model's estimate).
        opp_accel: Their acceleration in those estimates (m/s²).
    """

    __slots__ = (
        "opp_speed",
        "opp_accel",
        "_cover",
        "ball",
        "ball_velocity",
        "ball_lost",
        "our_ids",
        "ours",
        "theirs",
        "theirs_x",
        "theirs_y",
        "field",
        "decel",
        "kick_max_speed",
        "keep_away",
        "_views",
        "_all",
        "_shot_ok",
        "_lane_ok",
        "_lane",
        "_avoid",
    )

    def __init__(
        self,
        ball: tuple[float, float],
        ball_velocity: tuple[float, float],
        ball_lost: bool,
        our_ids: tuple[int, ...],
        ours: np.ndarray,
        theirs: np.ndarray,
        field: FieldGeometry,
        decel: float,
        kick_max_speed: float,
        keep_away: bool,
        opp_speed: float = ROBOT_MAX_SPEED,
        opp_accel: float = ROBOT_ACCEL,
    ) -> None:
        self.opp_speed = float(opp_speed)
        self.opp_accel = float(opp_accel)
        self._cover = _cover_table(self.opp_speed, self.opp_accel)
        self.ball = ball
        self.ball_velocity = ball_velocity
        self.ball_lost = ball_lost
        self.our_ids = our_ids
        self.ours = ours
        self.theirs = theirs
        self.theirs_x = np.ascontiguousarray(theirs[:, 0])
        self.theirs_y = np.ascontiguousarray(theirs[:, 1])
        self.field = field
        self.decel = decel
        self.kick_max_speed = kick_max_speed
        self.keep_away = keep_away
        self._views: dict[Any, _RobotView] = {}
        # every robot (ours first), and what each may block, for the per-robot views
        everyone = np.concatenate([ours, theirs])
        n = len(ours)
        self._all = everyone
        self._shot_ok = everyone[:, 0] - _BLOCK < field.half_length  # wholly behind their goal line: no block
        rel = everyone - np.asarray(ball)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        self._lane_ok = np.ones(len(everyone), dtype=bool)
        self._lane_ok[:n] = dist[:n] > PASSER_DISTANCE  # our robot at the ball is the passer
        half = np.arcsin(np.minimum(_BLOCK / np.maximum(dist, 1e-9), 1.0))
        self._lane = np.column_stack([rel, half])
        # circles a centre must stay out of: every robot, then the ball
        r = KEEP_AWAY_CLEARANCE if keep_away else BALL_CLEARANCE
        avoid = np.empty((len(everyone) + 1, 3))
        avoid[:-1, :2] = everyone
        avoid[:-1, 2] = ROBOT_CLEARANCE * ROBOT_CLEARANCE
        avoid[-1] = (ball[0], ball[1], -1.0 if ball_lost else r * r)
        self._avoid = avoid

    def others(self, robot_id: int | None) -> np.ndarray:
        """Every robot's centre but ours ``robot_id``, shape ``(m, 2)`` (m)."""
        return self._all[self._not_me(robot_id)]

    def mates(self, robot_id: int | None) -> np.ndarray:
        """Our robots but ``robot_id`` and those within 0.25 m of the ball (the passer), shape ``(m, 2)`` (m)."""
        n = len(self.ours)
        keep = self._not_me(robot_id)[:n] & self._lane_ok[:n]
        return self.ours[keep]

    def _not_me(self, robot_id: int | None) -> np.ndarray:
        keep = np.ones(len(self._all), dtype=bool)
        if robot_id in self.our_ids:
            keep[self.our_ids.index(robot_id)] = False
        return keep

    def view(self, robot_id: int | None, goalie: bool = False) -> _RobotView:
        """The obstacle arrays for our robot ``robot_id`` (memoised)."""
        key = (robot_id, goalie)
        view = self._views.get(key)
        if view is None:
            view = self._views[key] = _RobotView(self, robot_id, goalie)
        return view


class _RobotView:
    """One robot's obstacles this frame, in the shapes the vectorised scores use (internal)."""

    __slots__ = (
        "shot_x",
        "shot_y",
        "avoid_x",
        "avoid_y",
        "avoid_r2",
        "lane_x",
        "lane_y",
        "lane_half",
        "bounds",
        "bounds_array",
    )

    def __init__(self, frame: ScoringFrame, robot_id: int | None, goalie: bool) -> None:
        f = frame.field
        keep = frame._not_me(robot_id)
        shot = frame._all[keep & frame._shot_ok].T
        self.shot_x, self.shot_y = shot[0], shot[1]
        lane = frame._lane[keep & frame._lane_ok].T
        self.lane_x, self.lane_y, self.lane_half = lane[0], lane[1], lane[2]
        avoid = frame._avoid[np.append(keep, True)].T
        self.avoid_x, self.avoid_y, self.avoid_r2 = avoid[0], avoid[1], avoid[2]
        g = ROBOT_RADIUS + PLACE_MARGIN
        # (|x| max, |y| max, defense area front x or -inf for the goalie, defense area |y|, goal box |x|, |y|)
        self.bounds = (
            f.boundary_half_length - g,
            f.boundary_half_width - g,
            -math.inf if goalie else -f.half_length + f.defense_depth + g,
            0.5 * f.defense_width + g,
            f.half_length - g,
            0.5 * f.goal_width + 0.02 + g,
        )
        self.bounds_array = np.array(self.bounds)


def scoring_frame(ctx: TacticContext) -> ScoringFrame:
    """This frame's :class:`ScoringFrame` (memoised in ``ctx``)."""
    return ctx.memo(_FRAME_KEY, lambda: _build_frame(ctx))


def _build_frame(ctx: TacticContext) -> ScoringFrame:
    w = ctx.world
    b = w.ball
    ours = np.array([(r.x, r.y) for r in w.ours], dtype=float).reshape(-1, 2)
    theirs = np.array([(r.x, r.y) for r in w.theirs], dtype=float).reshape(-1, 2)
    lost = (not b.visible) and b.age > _BALL_LOST_AGE
    return ScoringFrame(
        (b.x, b.y),
        (b.vx, b.vy),
        lost,
        tuple(r.id for r in w.ours),
        ours,
        theirs,
        ctx.field,
        float(ctx.ball_decel),
        float(ctx.kick_max_speed),
        bool(ctx.keep_away),
        float(ctx.opponent_speed),
        float(ctx.opponent_accel),
    )


# --------------------------------------------------------------------------------------------- where one may stand


def allowed_points(
    points: np.ndarray,
    frame: ScoringFrame,
    robot_id: int | None,
    *,
    goalie: bool = False,
    claims: list[tuple[float, float]] | tuple[()] = (),
) -> np.ndarray:
    """Which of ``points`` (shape ``(m, 2)``, m) our robot ``robot_id`` may be sent to (bool, ``(m,)``).

    See the module docstring: inside the field, out of our defense area (unless ``goalie``) and the goals,
    clear of the other robots, the ball and the ``claims`` of teammates.
    """
    view = frame.view(robot_id, goalie)
    x, y = points[:, 0], points[:, 1]
    if _jit.JIT:
        c = np.asarray(claims, dtype=float).reshape(-1, 2)
        return _kernels.allowed_mask(
            x, y, view.bounds_array, view.avoid_x, view.avoid_y, view.avoid_r2, c[:, 0], c[:, 1], _CLAIM_R2
        )
    x_max, y_max, d_x, d_y, g_x, g_y = view.bounds
    ax, ay = np.abs(x), np.abs(y)
    ok = (ax <= x_max) & (ay <= y_max) & ((x > d_x) | (ay > d_y))
    if x_max >= g_x:  # the goals stand inside the run-off
        ok &= (ax < g_x) | (ay > g_y)
    ok &= (((x[:, None] - view.avoid_x) ** 2 + (y[:, None] - view.avoid_y) ** 2) >= view.avoid_r2).all(axis=1)
    if claims:
        c = np.asarray(claims, dtype=float).reshape(-1, 2)
        d2 = (x[:, None] - c[:, 0]) ** 2 + (y[:, None] - c[:, 1]) ** 2
        ok &= (d2 >= _CLAIM_R2).all(axis=1)
    return ok


def _into_allowed(point: tuple[float, float], frame: ScoringFrame, goalie: bool) -> tuple[float, float]:
    """``point`` moved into the field and out of our defense area and the goals (m)."""
    f = frame.field
    g = ROBOT_RADIUS + PLACE_MARGIN + 1e-3
    x = min(max(point[0], -f.boundary_half_length + g), f.boundary_half_length - g)
    y = min(max(point[1], -f.boundary_half_width + g), f.boundary_half_width - g)
    hy = 0.5 * f.goal_width + 0.02 + g
    if abs(x) >= f.half_length - g and abs(y) <= hy:
        x = math.copysign(f.half_length - g, x)
    if not goalie:
        hy = 0.5 * f.defense_width + g
        edge = -f.half_length + f.defense_depth + g
        if x <= edge and abs(y) <= hy:
            # out by the nearer side: the front of the area, or its side when that is in the field and nearer
            if edge - x <= hy - abs(y) or hy > f.boundary_half_width - g:
                x = edge
            else:
                y = math.copysign(hy, y if y != 0 else 1.0)
    if frame.keep_away and not frame.ball_lost:
        dx, dy = x - frame.ball[0], y - frame.ball[1]
        d = math.hypot(dx, dy)
        if 1e-9 < d < KEEP_AWAY_CLEARANCE:
            k = KEEP_AWAY_CLEARANCE / d
            x, y = frame.ball[0] + dx * k, frame.ball[1] + dy * k
    return (x, y)


# --------------------------------------------------------------------------------------------- vectorised scores

_OFFSETS: dict[tuple[int, int], np.ndarray] = {}


def _widest_gap(lo: np.ndarray, hi: np.ndarray, a_lo: np.ndarray, a_hi: np.ndarray) -> np.ndarray:
    """Per row, the widest part of ``[a_lo, a_hi]`` (``(m,)``) outside every interval ``[lo, hi]`` (``(m, k)``)."""
    if _jit.JIT:
        return _kernels.widest_gap(lo, hi, a_lo, a_hi)
    m, k = lo.shape
    lo = np.minimum(np.maximum(lo, a_lo[:, None]), a_hi[:, None])
    order = np.argsort(lo, axis=1).ravel()
    offsets = _OFFSETS.get((m, k))
    if offsets is None:
        offsets = _OFFSETS[(m, k)] = np.repeat(np.arange(0, m * k, k), k)
    order += offsets
    lo = lo.ravel()[order].reshape(m, k)
    reach = np.maximum.accumulate(np.maximum(hi.ravel()[order].reshape(m, k), a_lo[:, None]), axis=1)
    # gaps: before the first interval, between each and the reach of those before it, after the last
    gaps = np.empty((m, k + 1))
    gaps[:, 0] = lo[:, 0] - a_lo
    gaps[:, 1:k] = lo[:, 1:] - reach[:, :-1]
    gaps[:, k] = a_hi - reach[:, -1]
    return gaps.max(axis=1)


def shot_widths(points: np.ndarray, obstacles: np.ndarray | tuple, field: FieldGeometry) -> np.ndarray:
    """Widest open angle of their goal mouth from each point (rad, ``(m,)``), past circular ``obstacles``
    (robot centres, ``(k, 2)`` or a pair of ``(k,)`` x and y arrays; a line must clear them by the robot radius
    plus the ball radius), as :func:`~playbook_agent.evaluation.shot_aim`'s ``width``: each robot's blocked
    cone is an interval, and the widest gap between them is found by sorting, vectorised over the points.
    Robots wholly behind the goal line do not block."""
    if isinstance(obstacles, np.ndarray):
        obstacles = obstacles.reshape(-1, 2)
        ahead = obstacles[:, 0] - _BLOCK < field.half_length
        obstacles = (obstacles[ahead, 0], obstacles[ahead, 1])
    ox, oy = obstacles
    hl, hw = field.half_length, 0.5 * field.goal_width
    px, py = points[:, 0], points[:, 1]
    if _jit.JIT:
        return _kernels.shot_widths(px, py, np.asarray(ox, dtype=float), np.asarray(oy, dtype=float), hl, hw, _BLOCK)
    ahead = np.maximum(hl - px, 1e-9)
    ref = np.arctan2(-py, ahead)
    a_lo = np.arctan2(-hw - py, ahead) - ref
    a_hi = np.arctan2(hw - py, ahead) - ref
    if len(ox):
        dx = ox - px[:, None]
        dy = oy - py[:, None]
        # relative directions are not wrapped: one beyond ±π is behind the point and cannot block the mouth
        rel = np.arctan2(dy, dx) - ref[:, None]
        half = np.arcsin(np.minimum(_BLOCK / np.hypot(dx, dy), 1.0))
        out = _widest_gap(rel - half, rel + half, a_lo, a_hi)
    else:
        out = a_hi - a_lo
    out[px >= hl] = 0.0
    return out


def _lane_geometry(frame: ScoringFrame, points: np.ndarray) -> tuple[np.ndarray, ...]:
    dx, dy = points[:, 0] - frame.ball[0], points[:, 1] - frame.ball[1]
    dist = np.maximum(np.hypot(dx, dy), 1e-9)
    return dx / dist, dy / dist, dist


def _lane_open(view: _RobotView, ux: np.ndarray, uy: np.ndarray, dist: np.ndarray) -> np.ndarray:
    if not len(view.lane_x):
        return np.ones(len(ux))
    if _jit.JIT:
        return _kernels.lane_open(ux, uy, dist, view.lane_x, view.lane_y, view.lane_half, ROBOT_RADIUS, _BLOCK)
    reach = np.maximum(dist - ROBOT_RADIUS, 1e-6)
    alpha = np.arctan2(ROBOT_RADIUS, reach)  # half the target's angle
    ux, uy = ux[:, None], uy[:, None]
    ox, oy = view.lane_x, view.lane_y
    along = ux * ox + uy * oy
    rel = np.arctan2(ux * oy - uy * ox, along)
    half = np.where(along - _BLOCK < reach[:, None], view.lane_half, -4.0)  # only robots before the target block
    return _widest_gap(rel - half, rel + half, -alpha, alpha) / (2.0 * alpha)


def lane_open_fractions(frame: ScoringFrame, points: np.ndarray, robot_id: int | None) -> np.ndarray:
    """Open share of a pass target (``2 r`` wide, ``r`` in front of each point) seen from the ball (0–1, the
    widest open part over the whole, as ``pass_evaluation``'s ``open_score``), past their robots and ours
    but ``robot_id`` and the passer."""
    return _lane_open(frame.view(robot_id), *_lane_geometry(frame, points))


def _safety(frame: ScoringFrame, ux: np.ndarray, uy: np.ndarray, dist: np.ndarray) -> np.ndarray:
    decel = frame.decel
    s0 = np.minimum(np.sqrt(_ARRIVE_SPEED * _ARRIVE_SPEED + 2.0 * decel * dist), frame.kick_max_speed)
    disc = s0 * s0 - 2.0 * decel * dist
    if not len(frame.theirs):
        return (disc >= 0.0).astype(float)
    if _jit.JIT:
        cover_t, cover_d = frame._cover
        return _kernels.pass_safety(
            ux, uy, dist, frame.ball[0], frame.ball[1], decel, frame.kick_max_speed, _ARRIVE_SPEED,
            _FLIGHT_FRACTIONS, cover_t, cover_d, frame.theirs_x, frame.theirs_y, _REACH, _CLEARANCE_SCALE,
        )  # fmt: skip
    arrival = 2.0 * dist / (s0 + np.sqrt(np.maximum(disc, 0.0)))
    t = arrival[:, None] * _FLIGHT_FRACTIONS  # (m, t)
    along = t * (s0[:, None] - 0.5 * decel * t)
    covered = np.interp(t, *frame._cover)
    opp = frame.theirs
    gaps = np.hypot(
        (frame.ball[0] + ux[:, None] * along)[:, None, :] - opp[:, 0, None],
        (frame.ball[1] + uy[:, None] * along)[:, None, :] - opp[:, 1, None],
    )
    clearance = (gaps - covered[:, None, :]).min(axis=(1, 2))
    safety = np.minimum(np.maximum((clearance - _REACH) * (1.0 / _CLEARANCE_SCALE), 0.0), 1.0)
    safety[disc < 0.0] = 0.0
    return safety


def pass_safeties(frame: ScoringFrame, points: np.ndarray) -> np.ndarray:
    """Safety of a pass from the ball to each point against the opponents' intercepts (0–1, as
    ``pass_evaluation``'s ``safety_score``: the smallest clearance over the sampled flight over 0.3 m)."""
    return _safety(frame, *_lane_geometry(frame, points))


def _robot_reach(t: np.ndarray, speed: float = ROBOT_MAX_SPEED, accel: float = ROBOT_ACCEL) -> np.ndarray:
    """Distance the robot model covers from rest in ``t`` s (as ``pass_evaluation``)."""
    t_ramp = speed / accel
    return np.where(t <= t_ramp, 0.5 * accel * t * t, speed * (t - 0.5 * t_ramp))


_COVER_TABLES: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}


def _cover_table(speed: float, accel: float) -> tuple[np.ndarray, np.ndarray]:
    """The model is a parabola then a line: a table of its knots, exact at them, interpolated in between
    (kept per (speed, accel), rounded to 1 cm/s and 1 cm/s²)."""
    key = (round(speed, 2), round(accel, 2))
    table = _COVER_TABLES.get(key)
    if table is None:
        t = np.concatenate([np.linspace(0.0, key[0] / key[1], 33), [60.0]])
        table = (t, _robot_reach(t, *key))
        if len(_COVER_TABLES) < 256:
            _COVER_TABLES[key] = table
    return table


def _path_data(ctx: TacticContext, frame: ScoringFrame) -> tuple[np.ndarray, np.ndarray, float, tuple]:
    """Ball path samples ``(T, 2)``, their times ``(T,)``, the opponents' earliest time to the ball (s) and the
    stop point (memoised per frame)."""

    def build() -> tuple[np.ndarray, np.ndarray, float, tuple]:
        bx, by = frame.ball
        vx, vy = frame.ball_velocity
        s0 = math.hypot(vx, vy)
        decel = frame.decel
        f = frame.field
        if s0 < 1e-6:
            path = np.array([[bx, by]])
            times = np.zeros(1)
            stop = (bx, by)
        else:
            ux, uy = vx / s0, vy / s0
            horizon = min(s0 / decel, _PATH_HORIZON)
            exit_d = exit_distance(bx, by, ux, uy, f.half_length, f.half_width)
            disc = s0 * s0 - 2.0 * decel * exit_d
            if disc >= 0.0:
                horizon = min(horizon, 2.0 * exit_d / (s0 + math.sqrt(disc)) if exit_d > 0 else 0.0)
            times = np.linspace(0.0, horizon, _PATH_SAMPLES)
            along = s0 * times - 0.5 * decel * times * times
            path = np.column_stack([bx + ux * along, by + uy * along])
            stop = (float(path[-1, 0]), float(path[-1, 1]))
        t_opp = math.inf
        if len(frame.theirs):
            t_opp = float(_times_to_path(frame.theirs, path, times, frame.opp_speed, frame.opp_accel).min())
        return path, times, t_opp, stop

    return ctx.memo(_PATH_KEY, build)


def _robot_times(d: np.ndarray, speed: float = ROBOT_MAX_SPEED, accel: float = ROBOT_ACCEL) -> np.ndarray:
    """The robot model's time from rest over ``d`` m (as ``robot_time_to_point``)."""
    d_ramp = 0.5 * speed * speed / accel
    return np.where(
        d <= d_ramp,
        np.sqrt(2.0 * np.maximum(d, 0.0) / accel),
        d / speed + 0.5 * speed / accel,
    )


def _times_to_path(
    starts: np.ndarray,
    path: np.ndarray,
    times: np.ndarray,
    speed: float = ROBOT_MAX_SPEED,
    accel: float = ROBOT_ACCEL,
) -> np.ndarray:
    """Earliest time each start point (``(m, 2)``) can be at the ball on its sampled path (s, ``(m,)``): the
    first sample it reaches no later than the ball, else its arrival at the last one (where the ball stops,
    or meets the wall)."""
    if _jit.JIT:
        return _kernels.times_to_path(
            np.ascontiguousarray(starts[:, 0]), np.ascontiguousarray(starts[:, 1]),
            np.ascontiguousarray(path[:, 0]), np.ascontiguousarray(path[:, 1]), times, _REACH, speed, accel,
        )  # fmt: skip
    d = np.hypot(starts[:, None, 0] - path[:, 0], starts[:, None, 1] - path[:, 1]) - _REACH
    arrive = _robot_times(d, speed, accel)
    meet = np.where(arrive <= times, times, math.inf)
    meet[:, -1] = np.maximum(arrive[:, -1], times[-1])
    return meet.min(axis=1)


def score_points(kind: str, ctx: TacticContext, points: np.ndarray, robot_id: int | None) -> np.ndarray:
    """Vectorised scores of ``points`` (``(m, 2)``, m, team frame) for the region tactic ``kind`` (one of
    ``"pass"``, ``"loose_ball"``, ``"deflection"``, ``"rebound"``; see the module docstring), for our robot
    ``robot_id`` (it blocks nothing). Higher is better; no feasibility mask (see :func:`allowed_points`)."""
    frame = scoring_frame(ctx)
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if kind == "loose_ball":
        path, times, t_opp, stop = _path_data(ctx, frame)
        t_us = _times_to_path(points, path, times)
        edge = np.minimum(np.maximum(t_opp - t_us, -1.0), 1.0) if math.isfinite(t_opp) else 1.0
        near = np.hypot(points[:, 0] - stop[0], points[:, 1] - stop[1])
        return 0.5 * edge - t_us - 0.1 * near
    view = frame.view(robot_id)
    shot = shot_widths(points, (view.shot_x, view.shot_y), frame.field)
    if kind == "rebound":
        return shot
    quality = np.minimum(shot * (1.0 / SHOT_REFERENCE), 1.0)
    ux, uy, dist = _lane_geometry(frame, points)
    lane = _lane_open(view, ux, uy, dist)
    if kind == "pass":
        return lane * (_safety(frame, ux, uy, dist) + _OPEN_BONUS) * (0.4 + 0.6 * quality)
    if kind == "deflection":
        return _redirect_feasibility(frame, points) * (0.2 + 0.8 * quality) * (0.5 + 0.5 * lane)
    raise ValueError(f"unknown positioning score kind {kind!r}; expected one of {KINDS}")


def _redirect_feasibility(frame: ScoringFrame, points: np.ndarray) -> np.ndarray:
    """1 when the directions to the ball and to their goal's centre are within 60° of each other, 0 from 90°."""
    angle = _redirect_angles(frame, points)
    return np.minimum(np.maximum((DEFLECTION_LIMIT - angle) * (1.0 / (DEFLECTION_LIMIT - DEFLECTION_EASY)), 0.0), 1.0)


def _redirect_angles(frame: ScoringFrame, points: np.ndarray) -> np.ndarray:
    ax, ay = frame.ball[0] - points[:, 0], frame.ball[1] - points[:, 1]
    gx, gy = frame.field.half_length - points[:, 0], -points[:, 1]
    return np.abs(np.arctan2(ax * gy - ay * gx, ax * gx + ay * gy))


# --------------------------------------------------------------------------------------------- exact reference


def reference_score(kind: str, ctx: TacticContext, point: tuple[float, float], robot_id: int | None) -> float:
    """The criterion of :func:`score_points` at one point, from the evaluation module's exact functions:
    ``pass_evaluation`` (score and open score), ``shot_aim`` (width) and ``intercept`` (times). Slow
    (about 0.1 ms); for tests and benchmarks."""
    frame = scoring_frame(ctx)
    w = ctx.world
    p = (float(point[0]), float(point[1]))
    if kind == "loose_ball":
        speed = ctx.world.ball.speed
        t_us = _reference_intercept(frame, p, speed)
        t_opp = min(
            (_reference_intercept(frame, (r.x, r.y), speed, frame.opp_speed, frame.opp_accel) for r in w.theirs),
            default=math.inf,
        )
        _, _, _, stop = _path_data(ctx, frame)
        edge = max(-1.0, min(1.0, t_opp - t_us)) if math.isfinite(t_opp) else 1.0
        return -t_us + 0.5 * edge - 0.1 * math.hypot(p[0] - stop[0], p[1] - stop[1])
    exclude = () if robot_id is None else (robot_id,)
    shot = shot_aim(w, p, ctx.field, exclude_ours=exclude).width
    if kind == "rebound":
        return shot
    quality = min(shot / SHOT_REFERENCE, 1.0)
    if math.hypot(p[0] - frame.ball[0], p[1] - frame.ball[1]) <= ROBOT_RADIUS + 1e-6:
        return 0.0
    ev = pass_evaluation(
        frame.ball,
        p,
        frame.theirs,
        frame.mates(robot_id),
        max_kick_speed=frame.kick_max_speed,
        decel=frame.decel,
        opponent_speed=frame.opp_speed,
        opponent_accel=frame.opp_accel,
    )
    if kind == "pass":
        return (ev.score + _OPEN_BONUS * ev.open_score) * (0.4 + 0.6 * quality)
    if kind == "deflection":
        feas = float(_redirect_feasibility(frame, np.array([p]))[0])
        return feas * (0.2 + 0.8 * quality) * (0.5 + 0.5 * ev.open_score)
    raise ValueError(f"unknown positioning score kind {kind!r}; expected one of {KINDS}")


def _reference_intercept(
    frame: ScoringFrame,
    p: tuple[float, float],
    speed: float,
    robot_speed: float = ROBOT_MAX_SPEED,
    robot_accel: float = ROBOT_ACCEL,
) -> float:
    f = frame.field
    hit = intercept(frame.ball, frame.ball_velocity, p, decel=frame.decel, reach=_REACH, field=f)
    if hit.reachable:
        return hit.time
    # the ball leaves the field (the walls stop it there, near enough): be at the exit point
    b, v = frame.ball, frame.ball_velocity
    ux, uy = (v[0] / speed, v[1] / speed) if speed > 0 else (0.0, 0.0)
    exit_d = exit_distance(b[0], b[1], ux, uy, f.half_length, f.half_width)
    disc = speed * speed - 2.0 * frame.decel * exit_d
    t_exit = 2.0 * exit_d / (speed + math.sqrt(max(disc, 0.0))) if exit_d > 0 else 0.0
    ex, ey = b[0] + ux * exit_d, b[1] + uy * exit_d
    d = max(0.0, math.hypot(ex - p[0], ey - p[1]) - _REACH)
    return max(t_exit, float(_robot_times(np.array(d), robot_speed, robot_accel)))


# --------------------------------------------------------------------------------------------- the tactics


def _arrived(me: RobotState, point: tuple[float, float]) -> bool:
    return math.hypot(me.x - point[0], me.y - point[1]) <= ARRIVED_DISTANCE and me.speed <= ARRIVED_SPEED


def _defense_areas(ctx: TacticContext, robot_id: int) -> str:
    return "none" if ctx.goalie_id is not None and robot_id == ctx.goalie_id else "own"


def _face(me_xy: tuple[float, float], target: tuple[float, float], fallback: float) -> float:
    dx, dy = target[0] - me_xy[0], target[1] - me_xy[1]
    return math.atan2(dy, dx) if dx * dx + dy * dy > 1e-12 else fallback


def _point_label(name: str, point: tuple[float, float]) -> str:
    return f"{name} ({point[0]:.2f}, {point[1]:.2f})"


class RegionPositionTactic(Tactic):
    """Base of the four region tactics: choose the best point of the region each frame and go there.

    Subclasses set :attr:`kind` (the :func:`score_points` criterion) and may override :meth:`facing`.

    Attributes:
        point: The point chosen last (m, team frame), or None.
        score: Its vectorised score.
    """

    ball = False
    kind: ClassVar[str] = ""
    params = (Param("region", "region", REQUIRED, doc="where to stand: a circle or a rectangle"),)
    n_samples: ClassVar[int] = N_SAMPLES

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.point: tuple[float, float] | None = None
        self.score = -math.inf
        self.in_region = False
        self._aim: Aim | None = None

    def reset(self) -> None:
        super().reset()
        self.point = None
        self.score = -math.inf
        self._aim = None

    # the choice ---------------------------------------------------------------------------------------

    def choose(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        """This frame's point for our robot ``robot_id`` (m), or None when the region cannot be resolved.

        Computed once per frame and robot (``ctx.memo``), so :meth:`cost` and :meth:`tick` agree."""
        return ctx.memo(("positioning", "choice", id(self), robot_id), lambda: self._choose(ctx, robot_id))

    def _choose(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        try:
            region = resolve_region(self.region, ctx)
        except (TypeError, ValueError, AttributeError, KeyError, ArithmeticError):
            return None
        if region is None or not hasattr(region, "sample") or not hasattr(region, "contains"):
            return None
        frame = scoring_frame(ctx)
        goalie = ctx.goalie_id is not None and robot_id == ctx.goalie_id
        claimed: dict[int, tuple[float, float]] = ctx.cache.setdefault(_CLAIMS_KEY, {})
        claims = [c for key, c in claimed.items() if key != id(self)]
        if frame.ball_lost:
            point = self.point if self.point is not None else _region_centre(region, frame, goalie)
            return point
        kind = self.kind

        def score(points: np.ndarray) -> np.ndarray:
            out = np.full(len(points), -math.inf)
            ok = allowed_points(points, frame, robot_id, goalie=goalie, claims=claims)
            if ok.any():
                out[ok] = score_points(kind, ctx, points[ok], robot_id)
            return out

        previous = self.point
        if previous is not None and not (math.isfinite(previous[0]) and math.isfinite(previous[1])):
            previous = None
        try:
            best = best_point(
                region,
                score,
                ctx.rng,
                self.n_samples,
                previous=previous,
                hysteresis=HYSTERESIS[kind],
                vectorized=True,
            )
        except (TypeError, ValueError, ArithmeticError):
            return None
        if math.isfinite(best.score):
            point = (float(best.point[0]), float(best.point[1]))
            self.score = best.score
            self.in_region = True
        else:
            point = _region_centre(region, frame, goalie, robot_id)
            if point is None:
                return None
            self.score = -math.inf
            self.in_region = bool(region.contains(point))
        self.point = point
        claimed[id(self)] = point
        return point

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        exclude = self.robot_id if self.robot_id is not None else robot_id
        return self.choose(ctx, exclude)

    # the motion ---------------------------------------------------------------------------------------

    def facing(self, ctx: TacticContext, me: RobotState, point: tuple[float, float]) -> float:
        """Orientation at the point (rad): toward the ball."""
        b = ctx.world.ball
        return _face(point, (b.x, b.y), me.theta)

    def goal_aim(self, ctx: TacticContext, point: tuple[float, float], robot_id: int) -> tuple[float, float]:
        """Where a shot from ``point`` would go (the widest open part of their goal, with hysteresis)."""
        try:
            self._aim = shot_aim(ctx.world, point, ctx.field, exclude_ours=(robot_id,), previous=self._aim)
        except ValueError:
            return (ctx.field.half_length, 0.0)
        return self._aim.target

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        point = self.choose(ctx, me.id)
        areas = _defense_areas(ctx, me.id)
        if point is None:
            self.status = TacticStatus.RUNNING
            return hold(me.x, me.y, me.theta, f"{self.name}: no region, holding", defense_areas=areas)
        self.status = TacticStatus.COMPLETED if _arrived(me, point) else TacticStatus.RUNNING
        theta = self.facing(ctx, me, point)
        return MotionRequest(
            MotionTarget(point[0], point[1], theta), defense_areas=areas, label=_point_label(self.name, point)
        )


def _region_centre(
    region: Any, frame: ScoringFrame, goalie: bool, robot_id: int | None = None
) -> tuple[float, float] | None:
    centre = getattr(region, "center", None)
    try:
        cx, cy = float(centre[0]), float(centre[1])  # type: ignore[index]
    except (TypeError, ValueError, IndexError):
        return None
    if not (math.isfinite(cx) and math.isfinite(cy)):
        return None
    centre = _into_allowed((cx, cy), frame, goalie)
    if robot_id is None or frame.ball_lost:
        return centre
    # the allowed point nearest the centre on rings around it (the centre may be on a robot or the ball)
    ring = centre + _FALLBACK_RING
    ok = allowed_points(ring, frame, robot_id, goalie=goalie)
    if not ok.any():
        return centre
    x, y = ring[int(np.argmax(ok))]
    return (float(x), float(y))


_FALLBACK_RING = np.concatenate(
    [[[0.0, 0.0]]]
    + [
        r * np.column_stack([np.cos(a), np.sin(a)])
        for r, a in ((r, np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)) for r in (0.1, 0.2, 0.3, 0.45, 0.6))
    ]
)


@register_tactic
class PositionForPass(RegionPositionTactic):
    """Stand where a pass from the ball arrives safely and a shot at their goal is open; face the ball."""

    name = "position_for_pass"
    kind = "pass"
    doc = "sample the region; score by the open pass from the ball and the open shot angle; face the ball"


@register_tactic
class PositionForLooseBall(RegionPositionTactic):
    """Stand where the loose ball will come: near its predicted path and stop point, before the opponents."""

    name = "position_for_loose_ball"
    kind = "loose_ball"
    doc = "sample the region; score by our time to the ball's predicted path against theirs; face the ball"


@register_tactic
class PositionForDeflection(RegionPositionTactic):
    """Stand where a pass can be redirected at their goal in one touch; face the bisector of the directions to
    the ball and to the goal's open aim point."""

    name = "position_for_deflection"
    kind = "deflection"
    doc = "sample the region; score by the redirect angle and the open shot; face the ball–goal bisector"

    def facing(self, ctx: TacticContext, me: RobotState, point: tuple[float, float]) -> float:
        b = ctx.world.ball
        aim = self.goal_aim(ctx, point, me.id)
        to_ball = math.atan2(b.y - point[1], b.x - point[0])
        to_goal = math.atan2(aim[1] - point[1], aim[0] - point[0])
        return wrap_angle(to_goal + 0.5 * wrap_angle(to_ball - to_goal))


@register_tactic
class PositionForRebound(RegionPositionTactic):
    """Stand where a rebound off their goalie could be shot again: the widest open shot; face that shot."""

    name = "position_for_rebound"
    kind = "rebound"
    doc = "sample the region; score by the open shot angle at their goal; face the shot"

    def facing(self, ctx: TacticContext, me: RobotState, point: tuple[float, float]) -> float:
        return _face(point, self.goal_aim(ctx, point, me.id), me.theta)


@register_tactic
class Position(Tactic):
    """Go to a point and face an angle (default: face the ball). Completed while on the point (within 3 cm,
    slower than 0.1 m/s, and within 0.1 rad of the angle when one is given). A point a field robot may not
    stand on (outside the field, in our defense area or a goal) is moved to the nearest allowed one."""

    name = "position"
    ball = False
    needs_ball = False
    params = (
        Param("coord", "point", REQUIRED, doc="where to go (m, team frame)"),
        Param("angle", "angle", None, doc="orientation there (rad); default: face the ball"),
    )
    doc = "go to the point and face the angle (or the ball)"

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        try:
            x, y = resolve_point(self.coord, ctx)
        except (TypeError, ValueError, AttributeError, KeyError, ArithmeticError):
            return None
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        goalie = ctx.goalie_id is not None and robot_id == ctx.goalie_id
        return _into_allowed((x, y), scoring_frame(ctx), goalie)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        point = self.target_point(ctx, me.id)
        areas = _defense_areas(ctx, me.id)
        if point is None:
            self.status = TacticStatus.RUNNING
            return hold(me.x, me.y, me.theta, "position: bad coordinate, holding", defense_areas=areas)
        b = ctx.world.ball
        ball_known = b.visible or b.age <= _BALL_LOST_AGE
        if self.angle is not None:
            theta = float(self.angle)
        elif ball_known:
            theta = _face(point, (b.x, b.y), me.theta)
        else:
            theta = me.theta
        done = _arrived(me, point)
        if self.angle is not None:
            done = done and abs(wrap_angle(me.theta - theta)) <= ARRIVED_HEADING
        self.status = TacticStatus.COMPLETED if done else TacticStatus.RUNNING
        return MotionRequest(
            MotionTarget(point[0], point[1], theta), defense_areas=areas, label=_point_label("position", point)
        )


@register_tactic
class Stop(Tactic):
    """Halt: brake straight to rest at the robot's traction limit, then hold that spot. Completed once slower
    than 0.05 m/s."""

    name = "stop"
    ball = False
    needs_ball = False
    params = ()
    doc = "halt"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.spot: tuple[float, float, float] | None = None

    def reset(self) -> None:
        super().reset()
        self.spot = None

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        speed = me.speed
        if speed <= STOPPED_SPEED:
            if self.spot is None:
                self.spot = (me.x, me.y, me.theta)
            self.status = TacticStatus.COMPLETED
            x, y, theta = self.spot
        else:
            self.spot = None
            self.status = TacticStatus.RUNNING
            a = ctx.spec(me.id).max_accel / 1.1
            k = 0.5 * speed / a  # braking distance / speed
            x, y, theta = me.x + me.vx * k, me.y + me.vy * k, me.theta
        return MotionRequest(MotionTarget(x, y, theta), direct=True, defense_areas="none", label="stop")
