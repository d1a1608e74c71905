"""The open-angle sweep: which directions from a point reach a target segment without hitting a robot.

One routine serves shoot (the widest open part of their goal), pass (a small target in front of the
receiver), block and the goalie (the threat to our goal) and the ``best_shot`` opponent role (SPEC §11).

Geometry (team frame: our goal at −x, theirs at +x; metres, radians counter-clockwise from +x):

* The target segment ``a–b`` is seen from ``origin`` under an angle of less than π. Directions are
  measured relative to the direction of the segment's midpoint, so no interval wraps around ±π; the
  intervals returned are absolute angles ``(low, high)`` with ``low < high`` and ``high − low`` the width
  (either end may lie just outside [−π, π]; wrap it if you need to).
* A robot is a circle of radius ``obstacle_radius``; a shot line must clear it by that plus
  ``ball_radius`` (the ball's centre travels the line), so the blocked cone of a robot at distance ``d`` has
  half-angle ``asin((obstacle_radius + ball_radius) / d)``. A robot that touches the origin (``d`` at most
  that radius) blocks the half-plane facing it (the limit of the same formula).
* A robot blocks only when part of it stands in front of the target line, i.e. its nearest point along the
  segment's normal is closer to the origin than the line; robots wholly behind the goal line do not count.
* From a point on the target line (or beyond no view at all), nothing is open.

Measured (``timeit``, best of 5, CPython 3.11, one core of the development machine; expect ±30 %):

* :func:`open_angles` — 2.7 µs with no obstacles, 5.4 µs with 5, 7.2 µs with 10 (an ``(n, 2)`` array:
  7.9 µs, the ``tolist`` costs more than it saves at this size).
* :func:`best_aim` — 9.9 µs with 5 obstacles, 10.3 µs with a previous aim, 10.7 µs with 10.
* :func:`shot_aim` from a :class:`~playbook_agent.world.WorldModel` with 10 robots — 12 µs;
  :func:`our_goal_threat` — 14 µs.

Example:
    >>> aim = best_aim((0.0, 0.0), (1.4, -0.3), (1.4, 0.3), [])
    >>> round(aim.target[0], 3), round(aim.target[1], 3), aim.open_fraction
    (1.4, 0.0, 1.0)
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from playbook_agent.evaluation import _checks, _kernels
from playbook_agent.world import WorldModel
from sslenv import _jit
from sslenv._fast import fast_init
from sslenv.config import PhysicsConfig
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = [
    "BALL_RADIUS",
    "ROBOT_RADIUS",
    "DEFAULT_AIM_HYSTERESIS",
    "Aim",
    "open_angles",
    "best_aim",
    "shot_aim",
    "our_goal_threat",
    "obstacles_from_world",
]

BALL_RADIUS: float = PhysicsConfig().ball_radius
"""Ball radius (m), the simulator's default (0.0215)."""

ROBOT_RADIUS: float = RobotSpec().radius
"""Robot body radius (m), the default robot spec's (0.09)."""

DEFAULT_AIM_HYSTERESIS: float = math.radians(1.0)
"""Keep the previous aim while its interval is within this of the widest (rad), SPEC §11."""

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi

Point = Sequence[float]


@fast_init
@dataclass(frozen=True, slots=True)
class Aim:
    """Where to aim at a target segment, and how open it is.

    Attributes:
        target: Aim point on the segment (m, team frame): the point at the angular centre of the chosen
            open interval; the segment's midpoint when nothing is open.
        angle: Direction from the origin to ``target`` (rad, wrapped to [−π, π]).
        width: Angular width of the chosen open interval (rad); 0 when nothing is open.
        interval: The chosen interval's ``(low, high)`` directions (rad, ``low <= high``, unwrapped).
        open_fraction: Fraction of the segment's length that is open, over all intervals (0–1).
        total_angle: Angle the whole segment subtends at the origin (rad).
        intervals: Every open interval, ``(low, high)`` directions (rad), in increasing angle.
        kept_previous: True when hysteresis kept the previous aim's interval over a slightly wider one.
    """

    target: tuple[float, float]
    angle: float
    width: float
    interval: tuple[float, float]
    open_fraction: float
    total_angle: float
    intervals: tuple[tuple[float, float], ...]
    kept_previous: bool = False

    @property
    def is_open(self) -> bool:
        """True when some line to the target is open."""
        return self.width > 0.0

    @property
    def width_degrees(self) -> float:
        """``width`` in degrees."""
        return math.degrees(self.width)


class _View:
    """The target segment as seen from the origin (internal; no validation)."""

    __slots__ = ("ox", "oy", "ax", "ay", "bx", "by", "ref", "rx", "ry", "nx", "ny", "h", "lo", "hi")

    def __init__(self, ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> None:
        self.ox, self.oy, self.ax, self.ay, self.bx, self.by = ox, oy, ax, ay, bx, by
        sx, sy = bx - ax, by - ay
        length = math.hypot(sx, sy)
        nx, ny = -sy / length, sx / length
        h = nx * (ax - ox) + ny * (ay - oy)
        if h < 0.0:
            nx, ny, h = -nx, -ny, -h
        self.nx, self.ny, self.h = nx, ny, h
        mx, my = 0.5 * (ax + bx) - ox, 0.5 * (ay + by) - oy
        m = math.hypot(mx, my)
        if m > 0.0:
            rx, ry = mx / m, my / m
        else:
            rx, ry = nx, ny
        self.rx, self.ry = rx, ry
        self.ref = math.atan2(ry, rx)
        ux, uy = ax - ox, ay - oy
        phi_a = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
        ux, uy = bx - ox, by - oy
        phi_b = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
        self.lo, self.hi = (phi_a, phi_b) if phi_a <= phi_b else (phi_b, phi_a)

    def fraction_at(self, phi: float) -> float:
        """Position along a→b (0 at a, 1 at b) of the ray at relative angle ``phi``."""
        c = math.cos(self.ref + phi)
        s = math.sin(self.ref + phi)
        dist = self.h / (self.nx * c + self.ny * s)
        px, py = self.ox + dist * c - self.ax, self.oy + dist * s - self.ay
        sx, sy = self.bx - self.ax, self.by - self.ay
        return (px * sx + py * sy) / (sx * sx + sy * sy)

    def point_at(self, phi: float) -> tuple[float, float]:
        """The point of the segment's line on the ray at relative angle ``phi`` (m)."""
        c = math.cos(self.ref + phi)
        s = math.sin(self.ref + phi)
        dist = self.h / (self.nx * c + self.ny * s)
        return (self.ox + dist * c, self.oy + dist * s)


def _check_common(obstacle_radius: float, ball_radius: float) -> float:
    if not (isinstance(obstacle_radius, (int, float)) and math.isfinite(obstacle_radius) and obstacle_radius >= 0):
        raise ValueError(f"obstacle_radius must be a finite number >= 0 m, got {obstacle_radius!r}")
    if not (isinstance(ball_radius, (int, float)) and math.isfinite(ball_radius) and ball_radius >= 0):
        raise ValueError(f"ball_radius must be a finite number >= 0 m, got {ball_radius!r}")
    return float(obstacle_radius) + float(ball_radius)


def _checked_view_points(origin: Point, target_a: Point, target_b: Point) -> tuple[float, ...]:
    """``(ox, oy, ax, ay, bx, by)`` as floats, or a ``ValueError`` naming the bad point."""
    ox, oy = _checks.point("origin", origin)
    ax, ay = _checks.point("target_a", target_a)
    bx, by = _checks.point("target_b", target_b)
    if ax == bx and ay == by:
        raise ValueError(f"target_a and target_b must differ, both are {(ax, ay)!r}")
    return ox, oy, ax, ay, bx, by


def _previous_point(previous: Aim | Point) -> tuple[float, float]:
    return _checks.point("previous", previous.target if isinstance(previous, Aim) else previous)


def _view(origin: Point, target_a: Point, target_b: Point) -> _View | None:
    view = _View(*_checked_view_points(origin, target_a, target_b))
    if view.h <= 1e-12:
        return None  # the origin lies on the target line: no view of it
    return view


def _checked_points(obstacles_xy: object) -> list[tuple[float, float]]:
    """``obstacles_xy`` as a list of float pairs, or a ``ValueError`` saying which entry is not a finite point."""
    if isinstance(obstacles_xy, np.ndarray):
        if obstacles_xy.size and (obstacles_xy.ndim != 2 or obstacles_xy.shape[1] != 2):
            raise ValueError(f"obstacles_xy must have shape (n, 2), got {obstacles_xy.shape}")
        obstacles_xy = obstacles_xy.tolist()
    out: list[tuple[float, float]] = []
    for i, p in enumerate(obstacles_xy):  # type: ignore[arg-type]
        try:
            px, py = p
            px, py = float(px), float(py)
        except (TypeError, ValueError):
            raise ValueError(f"obstacles_xy[{i}] must be a point (x, y), got {p!r}") from None
        if not (math.isfinite(px) and math.isfinite(py)):
            raise ValueError(f"obstacles_xy[{i}] must hold finite coordinates, got {p!r}")
        out.append((px, py))
    return out


def _sweep(view: _View, obstacles_xy: object, radius: float, trusted: bool = False) -> list[tuple[float, float]]:
    """Open intervals of relative angle, increasing, within ``[view.lo, view.hi]``. ``trusted``: the obstacles
    are already finite float pairs (a world model's robots), not checked again."""
    lo, hi = view.lo, view.hi
    ox, oy, rx, ry, nx, ny, h = view.ox, view.oy, view.rx, view.ry, view.nx, view.ny, view.h
    points = obstacles_xy if trusted else _checked_points(obstacles_xy)
    blocked: list[tuple[float, float]] = []
    for px, py in points:  # type: ignore[union-attr]
        cx = px - ox
        cy = py - oy
        if nx * cx + ny * cy - radius >= h:
            continue  # wholly behind the target line
        d = math.hypot(cx, cy)
        half = _HALF_PI if d <= radius else math.asin(radius / d)
        phi = math.atan2(rx * cy - ry * cx, rx * cx + ry * cy)
        b_lo, b_hi = phi - half, phi + half
        if b_hi > lo and b_lo < hi:
            blocked.append((b_lo, b_hi))
        if b_lo < -math.pi and b_lo + _TWO_PI < hi:  # the cone wraps past −π
            blocked.append((b_lo + _TWO_PI, b_hi + _TWO_PI))
        elif b_hi > math.pi and b_hi - _TWO_PI > lo:  # ... or past +π
            blocked.append((b_lo - _TWO_PI, b_hi - _TWO_PI))
    if not blocked:
        return [(lo, hi)]
    blocked.sort()
    free: list[tuple[float, float]] = []
    start = lo
    for b_lo, b_hi in blocked:
        if b_lo > start:
            free.append((start, min(b_lo, hi)))
        if b_hi > start:
            start = b_hi
        if start >= hi:
            break
    if start < hi:
        free.append((start, hi))
    return [iv for iv in free if iv[1] > iv[0]]


def open_angles(
    origin: Point,
    target_a: Point,
    target_b: Point,
    obstacles_xy: object = (),
    obstacle_radius: float = ROBOT_RADIUS,
    *,
    ball_radius: float = BALL_RADIUS,
    min_width: float = 0.0,
) -> tuple[tuple[float, float], ...]:
    """The open angular intervals of segment ``a–b`` seen from ``origin``, past circular obstacles.

    Args:
        origin: Where the line starts, e.g. the ball (m, team frame).
        target_a: One end of the target segment (m), e.g. a goal post.
        target_b: The other end (m).
        obstacles_xy: Centres of the robots that may block (m): an ``(n, 2)`` array or a sequence of
            ``(x, y)``. Leave out the robots that must not count (the shooter, the receiver).
        obstacle_radius: Robot radius (m, >= 0).
        ball_radius: Added to ``obstacle_radius``: the ball's centre must pass that far from a robot's
            centre (m, >= 0; 0 for a bare line of sight).
        min_width: Drop open intervals narrower than this (rad, >= 0).

    Returns:
        Open intervals ``(low, high)`` as absolute directions from the origin (rad, counter-clockwise from
        +x, ``low < high``, in increasing angle; see the module docstring on wrapping). Empty when nothing
        is open or the origin lies on the target line.

    Raises:
        ValueError: for non-finite points, equal segment ends, or a negative radius or width.
    """
    radius = _check_common(obstacle_radius, ball_radius)
    min_width = _checks.non_negative("min_width", min_width, "rad")
    view = _view(origin, target_a, target_b)
    if view is None:
        return ()
    ref = view.ref
    return tuple((ref + a, ref + b) for a, b in _sweep(view, obstacles_xy, radius) if b - a >= min_width and b > a)


def _previous_direction(view: _View, previous: Aim | Point | None) -> float | None:
    """Relative angle of the previous aim point seen from the current origin, or None."""
    if previous is None:
        return None
    px, py = _previous_point(previous)
    ux, uy = px - view.ox, py - view.oy
    if ux == 0.0 and uy == 0.0:
        return None
    return math.atan2(view.rx * uy - view.ry * ux, view.rx * ux + view.ry * uy)


def _aim_from(view: _View, free: list[tuple[float, float]], previous: Aim | Point | None, hysteresis: float) -> Aim:
    ref = view.ref
    total = view.hi - view.lo
    if not free:
        mx, my = 0.5 * (view.ax + view.bx), 0.5 * (view.ay + view.by)
        angle = math.atan2(my - view.oy, mx - view.ox)
        return Aim((mx, my), angle, 0.0, (angle, angle), 0.0, total, ())
    best = max(free, key=lambda iv: iv[1] - iv[0])
    best_width = best[1] - best[0]
    kept = False
    prev_phi = _previous_direction(view, previous)
    if prev_phi is not None:
        for iv in free:
            if iv[0] <= prev_phi <= iv[1]:
                if iv is not best and iv[1] - iv[0] >= best_width - hysteresis:
                    best, kept = iv, True
                break
    centre = 0.5 * (best[0] + best[1])
    target = view.point_at(centre)
    open_length = 0.0
    for a, b in free:
        open_length += abs(view.fraction_at(b) - view.fraction_at(a))
    angle = math.atan2(target[1] - view.oy, target[0] - view.ox)
    return Aim(
        target,
        angle,
        best[1] - best[0],
        (ref + best[0], ref + best[1]),
        min(1.0, open_length),
        total,
        tuple((ref + a, ref + b) for a, b in free),
        kept,
    )


def best_aim(
    origin: Point,
    target_a: Point,
    target_b: Point,
    obstacles_xy: object = (),
    obstacle_radius: float = ROBOT_RADIUS,
    *,
    ball_radius: float = BALL_RADIUS,
    min_width: float = 0.0,
    previous: Aim | Point | None = None,
    hysteresis: float = DEFAULT_AIM_HYSTERESIS,
) -> Aim:
    """Aim at the widest open interval of segment ``a–b`` (arguments as :func:`open_angles`).

    Hysteresis: when ``previous`` (the last :class:`Aim` or its target point) still falls inside an open
    interval whose width is within ``hysteresis`` of the widest, that interval is kept, so the aim does not
    flip between two nearly equal gaps. The aim point is the angular centre of the chosen interval (it
    follows the gap as robots move), not the literal previous point.

    Args:
        origin: Where the line starts (m, team frame).
        target_a: One end of the target segment (m).
        target_b: The other end (m).
        obstacles_xy: Robot centres that may block (m), ``(n, 2)`` or a sequence of ``(x, y)``.
        obstacle_radius: Robot radius (m, >= 0).
        ball_radius: Extra clearance for the ball (m, >= 0).
        min_width: Ignore open intervals narrower than this (rad, >= 0).
        previous: The previous aim, or None.
        hysteresis: Width advantage a new interval needs to replace the previous one (rad, >= 0).

    Returns:
        The :class:`Aim`; ``width == 0`` (and ``is_open`` False) when nothing is open.

    Raises:
        ValueError: for non-finite points, equal segment ends, or a negative radius, width or hysteresis.
    """
    radius = _check_common(obstacle_radius, ball_radius)
    min_width = _checks.non_negative("min_width", min_width, "rad")
    hysteresis = _checks.non_negative("hysteresis", hysteresis, "rad")
    return _best_aim(origin, target_a, target_b, obstacles_xy, radius, min_width, previous, hysteresis)


def _best_aim(
    origin: Point,
    target_a: Point,
    target_b: Point,
    obstacles_xy: object,
    radius: float,
    min_width: float,
    previous: Aim | Point | None,
    hysteresis: float,
    trusted: bool = False,
) -> Aim:
    """:func:`best_aim` with its numbers checked (``radius`` the sum of both radii); ``trusted``: the obstacles
    are a world model's robot centres (finite float pairs, see :func:`_sweep`), swept by the compiled
    :func:`~playbook_agent.evaluation._kernels.aim_sweep` when numba is there (the same numbers)."""
    if trusted and _jit.JIT:
        return _compiled_aim(origin, target_a, target_b, obstacles_xy, radius, min_width, previous, hysteresis)
    view = _view(origin, target_a, target_b)
    if view is None:
        ox, oy = float(origin[0]), float(origin[1])
        mx, my = 0.5 * (float(target_a[0]) + float(target_b[0])), 0.5 * (float(target_a[1]) + float(target_b[1]))
        angle = math.atan2(my - oy, mx - ox)
        return Aim((mx, my), angle, 0.0, (angle, angle), 0.0, 0.0, ())
    free = [iv for iv in _sweep(view, obstacles_xy, radius, trusted) if iv[1] - iv[0] >= min_width]
    return _aim_from(view, free, previous, hysteresis)


def _compiled_aim(
    origin: Point,
    target_a: Point,
    target_b: Point,
    obstacles_xy: object,
    radius: float,
    min_width: float,
    previous: Aim | Point | None,
    hysteresis: float,
) -> Aim:
    """:func:`_best_aim` for trusted obstacles, by :func:`~playbook_agent.evaluation._kernels.aim_sweep`."""
    ox, oy, ax, ay, bx, by = _checked_view_points(origin, target_a, target_b)
    has_previous = previous is not None
    px, py = _previous_point(previous) if has_previous else (0.0, 0.0)
    points = obstacles_xy if type(obstacles_xy) is np.ndarray else np.array(obstacles_xy, dtype=float).reshape(-1, 2)
    out = _kernels.aim_sweep(ox, oy, ax, ay, bx, by, points, radius, min_width, has_previous, px, py, hysteresis)
    kind, tx, ty, angle, width, i_lo, i_hi, fraction, total, kept, n = out[:11].tolist()
    flat = out[11 : 11 + 2 * int(n)].tolist()
    intervals = tuple(zip(flat[0::2], flat[1::2]))
    return Aim((tx, ty), angle, width, (i_lo, i_hi), fraction, total, intervals, kept == 1.0)


def obstacles_from_world(
    world: WorldModel,
    exclude_ours: Collection[int] = (),
    exclude_theirs: Collection[int] = (),
) -> list[tuple[float, float]]:
    """Centres of every tracked robot of ``world`` (ours then theirs, m, team frame), minus the excluded ids."""
    out = [(r.x, r.y) for r in world.ours if r.id not in exclude_ours]
    out.extend((r.x, r.y) for r in world.theirs if r.id not in exclude_theirs)
    return out


def _centres_array(world: WorldModel, exclude_ours: Collection[int], exclude_theirs: Collection[int]) -> np.ndarray:
    """:func:`obstacles_from_world` as an ``(n, 2)`` array."""
    flat: list[float] = []
    add = flat.append
    for r in world.ours:
        if r.id not in exclude_ours:
            add(r.x)
            add(r.y)
    for r in world.theirs:
        if r.id not in exclude_theirs:
            add(r.x)
            add(r.y)
    return np.array(flat, dtype=float).reshape(-1, 2)


def _goal_aim(
    world_or_points: WorldModel | object,
    origin: Point | None,
    field: FieldGeometry | None,
    goal_x_sign: float,
    exclude_ours: Collection[int],
    exclude_theirs: Collection[int],
    obstacle_radius: float,
    ball_radius: float,
    post_margin: float,
    previous: Aim | Point | None,
    hysteresis: float,
) -> Aim:
    if isinstance(world_or_points, WorldModel):
        if _jit.JIT:  # the compiled sweep takes an array: made from a flat list, a third of the time from pairs
            obstacles: object = _centres_array(world_or_points, exclude_ours, exclude_theirs)
        else:
            obstacles = obstacles_from_world(world_or_points, exclude_ours, exclude_theirs)
        field = field if field is not None else world_or_points.field
        if origin is None:
            origin = world_or_points.ball.position
    else:
        obstacles = world_or_points
        if field is None or origin is None:
            raise ValueError("origin and field are required when obstacles are given as points, not a WorldModel")
    post_margin = _checks.non_negative("post_margin", post_margin, "m")
    half_mouth = 0.5 * field.goal_width - post_margin
    if half_mouth <= 0.0:
        raise ValueError(f"post_margin {post_margin!r} m leaves no goal mouth (goal_width {field.goal_width} m)")
    x = goal_x_sign * field.half_length
    radius = _check_common(obstacle_radius, ball_radius)
    hysteresis = _checks.non_negative("hysteresis", hysteresis, "rad")
    trusted = isinstance(world_or_points, WorldModel)  # its robots' centres are finite floats
    return _best_aim(origin, (x, -half_mouth), (x, half_mouth), obstacles, radius, 0.0, previous, hysteresis, trusted)


def shot_aim(
    world_or_points: WorldModel | object,
    origin: Point | None = None,
    field: FieldGeometry | None = None,
    *,
    exclude_ours: Collection[int] = (),
    exclude_theirs: Collection[int] = (),
    obstacle_radius: float = ROBOT_RADIUS,
    ball_radius: float = BALL_RADIUS,
    post_margin: float = 0.0,
    previous: Aim | Point | None = None,
    hysteresis: float = DEFAULT_AIM_HYSTERESIS,
) -> Aim:
    """The best shot at the opponents' goal mouth, posts at ``(+half_length, ±goal_width/2)`` (team frame).

    Args:
        world_or_points: A :class:`~playbook_agent.world.WorldModel` (every tracked robot blocks, minus the
            excluded ids) or the blocking robot centres themselves (``(n, 2)`` or ``(x, y)`` pairs, m).
        origin: Where the shot starts (m); default the world's ball. Required with points.
        field: Field geometry; default the world's. Required with points.
        exclude_ours: Ids of our robots that do not block (e.g. the shooter).
        exclude_theirs: Ids of their robots that do not block.
        obstacle_radius: Robot radius (m).
        ball_radius: Extra clearance for the ball (m).
        post_margin: Shrink the mouth by this at each post (m, >= 0), e.g. the ball radius to keep off the
            posts.
        previous: The previous aim (hysteresis), or None.
        hysteresis: See :func:`best_aim` (rad; SPEC §11: 1°).

    Returns:
        The :class:`Aim` at their goal.
    """
    return _goal_aim(
        world_or_points,
        origin,
        field,
        1.0,
        exclude_ours,
        exclude_theirs,
        obstacle_radius,
        ball_radius,
        post_margin,
        previous,
        hysteresis,
    )


def our_goal_threat(
    world_or_points: WorldModel | object,
    origin: Point | None = None,
    field: FieldGeometry | None = None,
    *,
    exclude_ours: Collection[int] = (),
    exclude_theirs: Collection[int] = (),
    obstacle_radius: float = ROBOT_RADIUS,
    ball_radius: float = BALL_RADIUS,
    post_margin: float = 0.0,
    previous: Aim | Point | None = None,
    hysteresis: float = DEFAULT_AIM_HYSTERESIS,
) -> Aim:
    """The best shot at *our* goal mouth, posts at ``(−half_length, ±goal_width/2)``: the threat that block
    and the goalie cover. A blocker excludes itself (``exclude_ours``) to see the gap it should fill.

    Arguments and result as :func:`shot_aim` (default origin: the ball).
    """
    return _goal_aim(
        world_or_points,
        origin,
        field,
        -1.0,
        exclude_ours,
        exclude_theirs,
        obstacle_radius,
        ball_radius,
        post_margin,
        previous,
        hysteresis,
    )
