"""Ball prediction under rolling friction, intercepts, and pass evaluation (team frame, metres, seconds).

The free ball rolls in a straight line and slows at a constant deceleration ``decel`` (m/s²; the simulator's
``PhysicsConfig.ball_rolling_decel``, 0.3 by default) until it stops: at speed ``s0`` it stops after
``s0 / decel`` s, ``s0² / (2 decel)`` m from where it is. Walls, robots and kicks are not modelled here.

Robots: the default time for a robot to reach a point is accelerate-at-``accel``-then-cruise-at-``max_speed``
from rest, without braking (:func:`robot_time_to_point`; 2.0 m/s and 3.0 m/s²); any callable
``(x, y) -> seconds`` can replace it. A robot "has" the ball when its centre comes within ``reach`` of the
ball's centre.

:func:`intercept` finds the *earliest* time ``t`` at which the robot can be where the ball is. With the
default robot model it is exact (to ``tolerance``): it advances in time by steps no longer than the
clearance ``|ball(t) − robot| − reach − D(t)`` (``D(t)`` the distance the robot covers in ``t``) divided by
the largest closing speed, so no crossing is ever stepped over, even when a fast ball passes close by. With
a callable it samples every ``sample_dt`` s and bisects the first crossing, so a window narrower than
``sample_dt`` can be missed.

Measured (``timeit``, best of 5, CPython 3.11, one core of the development machine; expect ±30 %):

* :func:`ball_position_at` 0.8 µs, :func:`ball_stop_point` 0.5 µs, :func:`time_to_travel` 0.6 µs,
  :func:`pass_time` 0.6 µs, :func:`pass_kick_speed` 0.3 µs, :func:`robot_time_to_point` 0.5 µs.
* :func:`intercept`, default robot model: 5 µs (no intercept within a 0.5 s horizon), 9 µs (a 4 m/s ball
  passing a robot), 14 µs (receiving a 2 m/s ball), 25 µs (chasing a ball rolling away). With a Python
  callable ``(x, y) -> s``: 30–40 µs for the same kind of cases (one call per ``sample_dt`` of flight).
* :func:`pass_evaluation` with 5 opponents and 4 teammates: 45 µs for a safe pass, 80 µs when several
  opponents need the exact intercept check.

Example:
    >>> ball_stop_point((0.0, 0.0), (0.6, 0.0))
    (0.6, 0.0)
    >>> round(time_to_travel((0.0, 0.0), (0.6, 0.0), 0.45), 6)
    1.0
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from playbook_agent.evaluation import _checks, _kernels
from playbook_agent.evaluation.aim import BALL_RADIUS, ROBOT_RADIUS, Aim, best_aim
from sslenv.config import PhysicsConfig
from sslenv.field import FieldGeometry

__all__ = [
    "BALL_DECEL",
    "exit_distance",
    "ROBOT_MAX_SPEED",
    "ROBOT_ACCEL",
    "Intercept",
    "PassEvaluation",
    "ball_position_at",
    "ball_position_walled",
    "ball_velocity_at",
    "ball_stop_point",
    "ball_stop_time",
    "time_to_travel",
    "robot_time_to_point",
    "intercept",
    "pass_time",
    "pass_kick_speed",
    "pass_evaluation",
]

BALL_DECEL: float = PhysicsConfig().ball_rolling_decel
"""Rolling deceleration of the free ball (m/s²), the simulator's default (0.3)."""

ROBOT_MAX_SPEED: float = 2.0
"""Default robot speed bound for time estimates (m/s)."""

ROBOT_ACCEL: float = 3.0
"""Default robot acceleration for time estimates (m/s²)."""

Point = Sequence[float]
TimeToPoint = Callable[[float, float], float]


def _decel(decel: float) -> float:
    if not (isinstance(decel, (int, float)) and math.isfinite(decel) and decel > 0):
        raise ValueError(f"decel must be a finite number > 0 m/s², got {decel!r}")
    return float(decel)


def _state(p: Point, v: Point) -> tuple[float, float, float, float]:
    px, py = _checks.point("p", p)
    vx, vy = _checks.point("v", v)
    return px, py, vx, vy


def ball_position_at(p: Point, v: Point, t: float, decel: float = BALL_DECEL) -> tuple[float, float]:
    """Where the rolling ball is after ``t`` s.

    Args:
        p: Ball position now (m, team frame).
        v: Ball velocity now (m/s).
        t: Time ahead (s, >= 0).
        decel: Rolling deceleration (m/s², > 0).

    Returns:
        ``(x, y)`` (m); the stop point once the ball has stopped.

    Raises:
        ValueError: for non-finite input, ``t < 0`` or ``decel <= 0``.
    """
    px, py, vx, vy = _state(p, v)
    decel = _decel(decel)
    t = _checks.non_negative("t", t, "s")
    s0 = math.hypot(vx, vy)
    if s0 == 0.0:
        return (px, py)
    t = min(t, s0 / decel)
    k = (s0 * t - 0.5 * decel * t * t) / s0
    return (px + vx * k, py + vy * k)


def ball_position_walled(
    p: Point,
    v: Point,
    t: float,
    decel: float = BALL_DECEL,
    field: FieldGeometry | None = None,
    restitution: float = 0.6,
    max_bounces: int = 4,
) -> tuple[float, float]:
    """Where the rolling ball is after ``t`` s on a field with walls: as :func:`ball_position_at`, but the ball
    bounces off the walls of a walled ``field`` (the touch lines, and the goal lines outside the goal mouths),
    keeping its velocity along the wall and reversing the part across it scaled by ``restitution``. A ball
    entering a goal mouth stops on the goal line. Without ``field`` (or on a field without walls) this is
    :func:`ball_position_at`, whose prediction leaves the field: a robot led there chases a ball that is not
    coming.

    Args:
        p: Ball position now (m, team frame).
        v: Ball velocity now (m/s).
        t: Time ahead (s, >= 0).
        decel: Rolling deceleration (m/s², > 0).
        field: The field (its ``walls`` flag, boundary and goal width are used).
        restitution: Ball–wall coefficient of restitution (the simulator's ``ball_wall_restitution``).
        max_bounces: Bounces followed (after them the ball is held at the last wall point).
    """
    if field is None or not field.walls:
        return ball_position_at(p, v, t, decel)
    px, py, vx, vy = _state(p, v)
    decel = _decel(decel)
    t = _checks.non_negative("t", t, "s")
    hx = field.boundary_half_length - BALL_RADIUS
    hy = field.boundary_half_width - BALL_RADIUS
    mouth = field.goal_width / 2 - BALL_RADIUS
    px = min(max(px, -hx), hx) if abs(py) > mouth else px
    py = min(max(py, -hy), hy)
    for _ in range(max_bounces + 1):
        s0 = math.hypot(vx, vy)
        if s0 == 0.0 or t <= 0.0:
            return (px, py)
        ux, uy = vx / s0, vy / s0
        t_run = min(t, s0 / decel)
        d_run = s0 * t_run - 0.5 * decel * t_run * t_run
        d_wall = exit_distance(px, py, ux, uy, hx, hy)
        if d_run <= d_wall:
            return (px + ux * d_run, py + uy * d_run)
        t_wall = _travel_time(s0, d_wall, decel)
        qx, qy = px + ux * d_wall, py + uy * d_wall
        s1 = max(0.0, s0 - decel * t_wall)
        wx, wy = ux * s1, uy * s1
        x_wall = abs(abs(qx) - hx) < 1e-9 and abs(ux) > 0.0
        if x_wall and abs(qy) < mouth:
            return (qx, qy)  # into the goal
        if x_wall:
            wx = -restitution * wx
        if abs(abs(qy) - hy) < 1e-9 and abs(uy) > 0.0:
            wy = -restitution * wy
        px, py, vx, vy = qx, qy, wx, wy
        t -= t_wall
    return (px, py)


def ball_velocity_at(p: Point, v: Point, t: float, decel: float = BALL_DECEL) -> tuple[float, float]:
    """The rolling ball's velocity after ``t`` s (m/s): the same direction, speed ``max(0, s0 − decel t)``.

    Arguments as :func:`ball_position_at`.
    """
    _, _, vx, vy = _state(p, v)
    decel = _decel(decel)
    t = _checks.non_negative("t", t, "s")
    s0 = math.hypot(vx, vy)
    if s0 == 0.0:
        return (0.0, 0.0)
    k = max(0.0, s0 - decel * t) / s0
    return (vx * k, vy * k)


def ball_stop_time(v: Point, decel: float = BALL_DECEL) -> float:
    """Time until the rolling ball stops (s): ``|v| / decel``."""
    vx, vy = _checks.point("v", v)
    return math.hypot(vx, vy) / _decel(decel)


def ball_stop_point(p: Point, v: Point, decel: float = BALL_DECEL) -> tuple[float, float]:
    """Where the rolling ball stops (m): ``p + v |v| / (2 decel)``.

    Raises:
        ValueError: for non-finite input or ``decel <= 0``.
    """
    px, py, vx, vy = _state(p, v)
    k = 0.5 * math.hypot(vx, vy) / _decel(decel)
    return (px + vx * k, py + vy * k)


def _travel_time(s0: float, distance: float, decel: float) -> float:
    disc = s0 * s0 - 2.0 * decel * distance
    if disc < 0.0:
        return math.inf
    # (s0 − sqrt(disc)) / decel, written to keep precision for small decel·distance
    return 2.0 * distance / (s0 + math.sqrt(disc)) if distance > 0.0 else 0.0


def time_to_travel(p: Point, v: Point, distance: float, decel: float = BALL_DECEL) -> float:
    """Time for the rolling ball to cover ``distance`` m along its path (s); ``inf`` if it stops first.

    Args:
        p: Ball position (m). Not needed by the rolling model (the answer depends on the speed only); it is
            taken so that every ball function reads ``(p, v, ...)``, and it is validated.
        v: Ball velocity (m/s).
        distance: Path length (m, >= 0).
        decel: Rolling deceleration (m/s², > 0).

    Raises:
        ValueError: for non-finite input, ``distance < 0`` or ``decel <= 0``.
    """
    _, _, vx, vy = _state(p, v)
    distance = _checks.non_negative("distance", distance, "m")
    return _travel_time(math.hypot(vx, vy), distance, _decel(decel))


def _robot_time(d: float, max_speed: float, accel: float) -> float:
    d_ramp = 0.5 * max_speed * max_speed / accel
    if d <= d_ramp:
        return math.sqrt(2.0 * d / accel)
    return d / max_speed + 0.5 * max_speed / accel


def _robot_reach(t: float, max_speed: float, accel: float) -> float:
    """Distance the default robot model covers in ``t`` s (the inverse of :func:`_robot_time`)."""
    if t <= 0.0:
        return 0.0
    t_ramp = max_speed / accel
    if t <= t_ramp:
        return 0.5 * accel * t * t
    return max_speed * t - 0.5 * max_speed * t_ramp


def robot_time_to_point(
    robot_p: Point, point: Point, max_speed: float = ROBOT_MAX_SPEED, accel: float = ROBOT_ACCEL
) -> float:
    """Time for a robot at rest to reach ``point`` (s): accelerate at ``accel``, then cruise at ``max_speed``.

    No braking and no current velocity: an intercept estimate, optimistic for a robot that must stop there.

    Args:
        robot_p: Robot position (m, team frame).
        point: Where it goes (m).
        max_speed: Speed bound (m/s, > 0).
        accel: Acceleration (m/s², > 0).
    """
    rx, ry = _checks.point("robot_p", robot_p)
    qx, qy = _checks.point("point", point)
    return _robot_time(
        math.hypot(qx - rx, qy - ry), _checks.positive("max_speed", max_speed, "m/s"), _checks.positive("accel", accel)
    )


@dataclass(frozen=True, slots=True)
class Intercept:
    """Where and when a robot can first be at the ball.

    Attributes:
        point: The ball's position at that time (m, team frame).
        time: When the ball is there, from now (s; the robot arrives ``margin`` earlier); ``inf`` when the
            robot cannot get there within the horizon. For a ball already at rest out of the robot's reach
            while it rolled: the robot's arrival time at the stop point plus ``margin``.
        ball_speed: The ball's speed then (m/s).
        reachable: False when no intercept exists within the horizon (``max_time`` or the field).
    """

    point: tuple[float, float]
    time: float
    ball_speed: float
    reachable: bool


exit_distance = getattr(_kernels.exit_distance, "py_func", _kernels.exit_distance)
"""Path length from inside the box ``|x| <= hx, |y| <= hy`` along unit ``(ux, uy)`` to its edge (0 if out): the
Python source of :func:`playbook_agent.evaluation._kernels.exit_distance`, which the compiled lead time runs."""


def intercept(
    ball_p: Point,
    ball_v: Point,
    robot_p: Point | None,
    robot_speed_or_time_fn: float | TimeToPoint = ROBOT_MAX_SPEED,
    *,
    accel: float = ROBOT_ACCEL,
    decel: float = BALL_DECEL,
    reach: float = 0.0,
    margin: float = 0.0,
    max_time: float | None = None,
    field: FieldGeometry | None = None,
    tolerance: float = 1e-3,
    sample_dt: float = 0.02,
) -> Intercept:
    """The earliest point of the ball's predicted path the robot can reach no later than the ball.

    Args:
        ball_p: Ball position (m, team frame).
        ball_v: Ball velocity (m/s).
        robot_p: Robot position (m); may be None when a time function is given.
        robot_speed_or_time_fn: The robot's speed bound (m/s, used with ``accel`` in the default model), or
            a callable ``(x, y) -> seconds`` giving its time to reach a point.
        accel: Robot acceleration of the default model (m/s², > 0).
        decel: Ball rolling deceleration (m/s², > 0).
        reach: The robot has the ball when its centre is within this of the ball's (m, >= 0), e.g.
            ``ROBOT_RADIUS + BALL_RADIUS`` for "touches it".
        margin: The robot must be there this long before the ball (s, >= 0).
        max_time: Horizon (s, > 0); None: until the ball stops (or leaves ``field``).
        field: When given, the path ends where the ball leaves the playing area.
        tolerance: Time precision of the answer (s, > 0).
        sample_dt: Sample spacing for a callable time function (s, > 0).

    With the default model the answer is the first contact to within ``tolerance`` (a contact window shorter
    than half a tolerance may be stepped over). With a callable, ``reach`` is not used (the callable's times
    are taken as they are) and the crossing is bisected to ``tolerance``.

    Returns:
        The :class:`Intercept`. If the robot cannot meet the moving ball but the ball stops within the
        horizon, the intercept is the stop point at the robot's arrival time there (``reachable`` True).

    Raises:
        ValueError: for non-finite input or non-positive ``decel``, speed, ``accel`` or tolerances.
    """
    bx, by, vx, vy = _state(ball_p, ball_v)
    decel = _decel(decel)
    reach = _checks.non_negative("reach", reach, "m")
    margin = _checks.non_negative("margin", margin, "s")
    tolerance = _checks.positive("tolerance", tolerance, "s")
    if callable(robot_speed_or_time_fn):
        time_fn: TimeToPoint | None = robot_speed_or_time_fn
        max_speed = 0.0
        sample_dt = _checks.positive("sample_dt", sample_dt, "s")
        rx = ry = 0.0
        if robot_p is not None:
            rx, ry = _checks.point("robot_p", robot_p)
    else:
        time_fn = None
        max_speed = _checks.positive("robot speed", robot_speed_or_time_fn, "m/s")
        accel = _checks.positive("accel", accel, "m/s²")
        if robot_p is None:
            raise ValueError("robot_p is required with the default (speed-based) robot model")
        rx, ry = _checks.point("robot_p", robot_p)
    s0 = math.hypot(vx, vy)
    t_stop = s0 / decel
    horizon = t_stop
    if max_time is not None:
        horizon = min(horizon, _checks.positive("max_time", max_time, "s"))
    if s0 > 0.0 and field is not None:
        exit_d = exit_distance(bx, by, vx / s0, vy / s0, field.half_length, field.half_width)
        horizon = min(horizon, _travel_time(s0, exit_d, decel))
    ux, uy = (vx / s0, vy / s0) if s0 > 0.0 else (0.0, 0.0)

    def ball_at(t: float) -> tuple[float, float, float]:
        t = min(t, t_stop)
        k = s0 * t - 0.5 * decel * t * t
        return bx + ux * k, by + uy * k, s0 - decel * t

    if time_fn is None:
        t_hit = _intercept_default(ball_at, rx, ry, s0, horizon, max_speed, accel, reach, margin, tolerance)
    else:
        t_hit = _intercept_sampled(ball_at, time_fn, horizon, reach, margin, tolerance, sample_dt)
    if t_hit is not None:
        x, y, s = ball_at(t_hit)
        return Intercept((x, y), t_hit, max(0.0, s), True)
    x, y, s = ball_at(horizon)
    if horizon < t_stop:
        return Intercept((x, y), math.inf, max(0.0, s), False)
    # the ball stops within the horizon, out of reach while it moves: the robot meets it where it rests
    if time_fn is None:
        t_robot = _robot_time(max(0.0, math.hypot(x - rx, y - ry) - reach), max_speed, accel)
    else:
        t_robot = float(time_fn(x, y))
    t_arrive = max(t_stop, t_robot + margin)
    if max_time is not None and t_arrive > max_time:
        return Intercept((x, y), math.inf, 0.0, False)
    return Intercept((x, y), t_arrive, 0.0, True)


def _intercept_default(
    ball_at: Callable[[float], tuple[float, float, float]],
    rx: float,
    ry: float,
    s0: float,
    horizon: float,
    max_speed: float,
    accel: float,
    reach: float,
    margin: float,
    tolerance: float,
) -> float | None:
    """Earliest ``t`` in ``[0, horizon]`` with clearance ``|ball(t) − robot| − reach − D(t − margin) <= 0``."""
    closing = s0 + max_speed
    min_step = 0.5 * tolerance

    def gap_at(t: float) -> float:
        x, y, _s = ball_at(t)
        return math.hypot(x - rx, y - ry) - reach - _robot_reach(t - margin, max_speed, accel)

    t_prev = t = 0.0
    while True:
        gap = gap_at(t)
        if gap <= 0.0:
            if t == 0.0:
                return 0.0
            lo, hi = t_prev, t  # a floored step may have passed the crossing: bisect back
            while hi - lo > 0.125 * tolerance:
                mid = 0.5 * (lo + hi)
                if gap_at(mid) <= 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi
        if t >= horizon:
            return None
        # the gap shrinks at most at the ball's speed plus the robot's, so this step cannot jump a crossing;
        # the floor of half a tolerance bounds the work on a path that grazes the robot's reach
        t_prev = t
        t = min(horizon, t + max(gap / closing, min_step))


def _intercept_sampled(
    ball_at: Callable[[float], tuple[float, float, float]],
    time_fn: TimeToPoint,
    horizon: float,
    reach: float,
    margin: float,
    tolerance: float,
    sample_dt: float,
) -> float | None:
    """First sampled crossing of ``time_fn(ball(t)) + margin <= t``, refined by bisection."""

    def slack(t: float) -> float:
        x, y, _s = ball_at(t)
        return float(time_fn(x, y)) + margin - t

    if slack(0.0) <= 0.0:
        return 0.0
    n = max(1, math.ceil(horizon / sample_dt))
    t_prev = 0.0
    for i in range(1, n + 1):
        t = horizon * i / n
        if slack(t) <= 0.0:
            lo, hi = t_prev, t
            while hi - lo > tolerance:
                mid = 0.5 * (lo + hi)
                if slack(mid) <= 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi
        t_prev = t
    return None


def pass_time(from_p: Point, to_p: Point, kick_speed: float, decel: float = BALL_DECEL) -> float:
    """Time for a ball kicked at ``kick_speed`` from ``from_p`` to roll to ``to_p`` (s); ``inf`` if it stops
    short.

    Args:
        from_p: Kick point (m, team frame).
        to_p: Destination (m).
        kick_speed: Ball speed off the kicker (m/s, >= 0).
        decel: Rolling deceleration (m/s², > 0).
    """
    ax, ay = _checks.point("from_p", from_p)
    bx, by = _checks.point("to_p", to_p)
    kick_speed = _checks.non_negative("kick_speed", kick_speed, "m/s")
    return _travel_time(kick_speed, math.hypot(bx - ax, by - ay), _decel(decel))


def pass_kick_speed(
    distance: float, arrive_speed: float, decel: float = BALL_DECEL, max_speed: float | None = None
) -> float:
    """Kick speed for the ball to arrive ``distance`` m away at ``arrive_speed``: ``sqrt(v² + 2·decel·d)``.

    Args:
        distance: Pass length (m, >= 0).
        arrive_speed: Wanted speed at the receiver (m/s, >= 0).
        decel: Rolling deceleration (m/s², > 0).
        max_speed: Largest kick speed (m/s, > 0), e.g. ``field.kick_max_speed``; the answer is capped there
            (the ball then arrives slower, or not at all: check with :func:`pass_time`). None: no cap.

    Returns:
        The kick speed (m/s).
    """
    distance = _checks.non_negative("distance", distance, "m")
    arrive_speed = _checks.non_negative("arrive_speed", arrive_speed, "m/s")
    speed = math.sqrt(arrive_speed * arrive_speed + 2.0 * _decel(decel) * distance)
    if max_speed is not None:
        speed = min(speed, _checks.positive("max_speed", max_speed, "m/s"))
    return speed


@dataclass(frozen=True, slots=True)
class PassEvaluation:
    """How good a pass from the ball to a receiver point is.

    Attributes:
        score: ``open_score · safety_score``, in [0, 1] (0 when the ball does not arrive).
        open_score: Fraction of the small target in front of the receiver that is open from the ball, using
            the widest interval over the target's whole angle (0–1).
        safety_score: ``clip(clearance / clearance_scale, 0, 1)``: 0 when an opponent can intercept.
        open_angle: Width of the widest open interval toward the target (rad).
        arrival_time: Ball travel time to the receiver (s; ``inf`` if it stops short).
        kick_speed: Kick speed used (m/s).
        clearance: The smallest margin, over opponents and over the flight, between an opponent's reach and
            the ball (m): ``|ball(t) − opponent| − reach − D(t)``; ``inf`` with no opponents, <= 0 when one
            can intercept.
        interceptable: True when some opponent can reach the ball before it arrives.
        opponent_time: The earliest time an opponent can take the ball before it arrives (s, from the kick;
            ``inf`` when none can): compare with ``arrival_time``.
        interceptor: Index (into ``opponents_xy``) of the opponent that intercepts first, else of the one with
            the smallest clearance; None without opponents.
        aim: The aim at the receiver's target (where to kick).
    """

    score: float
    open_score: float
    safety_score: float
    open_angle: float
    arrival_time: float
    kick_speed: float
    clearance: float
    interceptable: bool
    opponent_time: float
    interceptor: int | None
    aim: Aim


def pass_evaluation(
    ball_p: Point,
    receiver_p: Point,
    opponents_xy: object = (),
    teammates_xy: object = (),
    *,
    kick_speed: float | None = None,
    arrive_speed: float = 1.0,
    max_kick_speed: float | None = None,
    decel: float = BALL_DECEL,
    target_width: float = 2.0 * ROBOT_RADIUS,
    target_offset: float = ROBOT_RADIUS,
    obstacle_radius: float = ROBOT_RADIUS,
    ball_radius: float = BALL_RADIUS,
    opponent_speed: float = ROBOT_MAX_SPEED,
    opponent_accel: float = ROBOT_ACCEL,
    opponent_reach: float = ROBOT_RADIUS + BALL_RADIUS,
    opponent_reaction: float = 0.0,
    clearance_scale: float = 0.3,
    n_samples: int = 24,
) -> PassEvaluation:
    """Evaluate the pass from the ball to a receiver point (team frame).

    Two parts, multiplied into ``score``:

    * *open*: the open-angle sweep (:func:`~playbook_agent.evaluation.aim.best_aim`) toward a segment of
      ``target_width`` across the pass line, ``target_offset`` in front of the receiver, blocked by
      opponents and teammates (leave the passer and the receiver out of both lists);
    * *safe*: whether an opponent can intercept the ball before it arrives. Each opponent's clearance
      ``|ball(t) − opponent| − opponent_reach − D(t)`` (``D`` the default robot model's distance covered in
      ``t``) is minimised over the flight (``n_samples`` times, vectorised over opponents); the opponents
      with a small sampled clearance are checked exactly with :func:`intercept`.

    Args:
        ball_p: Where the ball is kicked from (m).
        receiver_p: The receiver's (predicted) position (m).
        opponents_xy: Opponent centres (m), ``(n, 2)`` or ``(x, y)`` pairs.
        teammates_xy: Other teammates that may block the line (m).
        kick_speed: Kick speed (m/s); None: :func:`pass_kick_speed` for ``arrive_speed``, capped at
            ``max_kick_speed``.
        arrive_speed: Wanted ball speed at the receiver (m/s).
        max_kick_speed: Largest kick speed (m/s), or None.
        decel: Rolling deceleration (m/s², > 0).
        target_width: Width of the target across the pass line (m, > 0).
        target_offset: Distance of the target in front of the receiver, toward the ball (m, >= 0).
        obstacle_radius: Robot radius for the open angle (m).
        ball_radius: Ball clearance for the open angle (m).
        opponent_speed: Opponents' speed bound (m/s).
        opponent_accel: Opponents' acceleration (m/s²).
        opponent_reach: An opponent's centre within this of the ball's takes it (m).
        opponent_reaction: Opponents start moving this long after the kick (s, >= 0); 0 is the worst case.
        clearance_scale: Clearance that counts as fully safe (m, > 0).
        n_samples: Flight samples for the clearance (>= 2).

    Returns:
        The :class:`PassEvaluation`.
    """
    bx, by = _checks.point("ball_p", ball_p)
    qx, qy = _checks.point("receiver_p", receiver_p)
    decel = _decel(decel)
    target_width = _checks.positive("target_width", target_width, "m")
    target_offset = _checks.non_negative("target_offset", target_offset, "m")
    clearance_scale = _checks.positive("clearance_scale", clearance_scale, "m")
    opponent_speed = _checks.positive("opponent_speed", opponent_speed, "m/s")
    opponent_accel = _checks.positive("opponent_accel", opponent_accel, "m/s²")
    opponent_reach = _checks.non_negative("opponent_reach", opponent_reach, "m")
    opponent_reaction = _checks.non_negative("opponent_reaction", opponent_reaction, "s")
    if not (isinstance(n_samples, int) and n_samples >= 2):
        raise ValueError(f"n_samples must be an int >= 2, got {n_samples!r}")
    dx, dy = qx - bx, qy - by
    distance = math.hypot(dx, dy)
    if distance <= target_offset:
        raise ValueError(f"the receiver must be farther than target_offset ({target_offset} m) from the ball")
    if kick_speed is None:
        kick_speed = pass_kick_speed(distance, arrive_speed, decel, max_kick_speed)
    else:
        kick_speed = _checks.positive("kick_speed", kick_speed, "m/s")
    ux, uy = dx / distance, dy / distance
    arrival = _travel_time(kick_speed, distance, decel)

    opponents = _checks.points("opponents_xy", opponents_xy)
    teammates = _checks.points("teammates_xy", teammates_xy)
    cx, cy = qx - ux * target_offset, qy - uy * target_offset
    hw = 0.5 * target_width
    aim = best_aim(
        (bx, by),
        (cx + uy * hw, cy - ux * hw),
        (cx - uy * hw, cy + ux * hw),
        list(opponents) + list(teammates),
        obstacle_radius,
        ball_radius=ball_radius,
    )
    open_score = aim.width / aim.total_angle if aim.total_angle > 0.0 else 0.0

    clearance = math.inf
    opponent_time = math.inf
    interceptor: int | None = None
    interceptable = False
    if opponents and math.isfinite(arrival):
        opp = np.asarray(opponents, dtype=float)
        t = np.arange(n_samples) * (arrival / (n_samples - 1))
        along = kick_speed * t - 0.5 * decel * t * t
        path = np.empty((n_samples, 2))
        path[:, 0] = bx + ux * along
        path[:, 1] = by + uy * along
        t_ramp = opponent_speed / opponent_accel
        t_move = np.maximum(t - opponent_reaction, 0.0)
        covered = np.where(
            t_move <= t_ramp,
            0.5 * opponent_accel * t_move * t_move,
            opponent_speed * t_move - 0.5 * opponent_speed * t_ramp,
        )
        gaps = np.hypot(path[None, :, 0] - opp[:, 0, None], path[None, :, 1] - opp[:, 1, None])
        gaps -= opponent_reach + covered[None, :]
        per_opponent = gaps.min(axis=1)
        interceptor = int(per_opponent.argmin())
        clearance = float(per_opponent[interceptor])
        # between samples the clearance can dip by at most half a step times the closing speed
        slack = 0.5 * (arrival / (n_samples - 1)) * (kick_speed + opponent_speed)
        candidates = np.flatnonzero(per_opponent <= slack)
        if candidates.size:
            # exact check, earliest sampled contact first, each later one only up to the best time so far
            crossed = gaps[candidates] <= 0.0
            first = np.where(crossed.any(axis=1), t[crossed.argmax(axis=1)], math.inf)
            t_stop = kick_speed / decel

            def ball_at(tt: float) -> tuple[float, float, float]:
                tt = min(tt, t_stop)
                k = kick_speed * tt - 0.5 * decel * tt * tt
                return bx + ux * k, by + uy * k, kick_speed - decel * tt

            for j in np.argsort(first, kind="stable").tolist():
                i = int(candidates[j])
                horizon = min(arrival, opponent_time)
                t_hit = _intercept_default(
                    ball_at,
                    opponents[i][0],
                    opponents[i][1],
                    kick_speed,
                    horizon,
                    opponent_speed,
                    opponent_accel,
                    opponent_reach,
                    opponent_reaction,
                    1e-3,
                )
                if t_hit is not None and t_hit < opponent_time:
                    opponent_time = t_hit
                    interceptor = i
        if math.isfinite(opponent_time):
            interceptable = True
            clearance = min(clearance, 0.0)
        else:
            clearance = max(clearance, 1e-6)
    if not math.isfinite(arrival):
        safety = 0.0
    elif interceptable:
        safety = 0.0
    else:
        safety = min(1.0, clearance / clearance_scale)
    score = open_score * safety
    return PassEvaluation(
        score,
        open_score,
        safety,
        aim.width,
        arrival,
        kick_speed,
        clearance,
        interceptable,
        opponent_time,
        interceptor,
        aim,
    )
