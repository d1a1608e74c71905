"""Obstacles for Nav2Point (SPEC §9): circles, forbidden boxes and the field bounds, in configuration space.

The planner treats the robot as a point. Every obstacle is therefore already *grown* by the robot:

- a circle's radius is the smallest allowed distance between the robot's centre and the circle's centre (m); the
  SPEC §9 clearances (teammates 0.11 m, opponents 0.10 m, the goalie 0.14 m, the ball 0.06 → 0.03 m) are used as
  given;
- a box is an axis-aligned rectangle the robot's centre must stay out of (goals, forbidden defense areas), already
  grown by the robot radius by :func:`obstacles_from_world`;
- the bounds are the rectangle the robot's centre must stay inside (the field boundary shrunk by the robot radius).

On top of that, ``margin`` inflates everything once more (circles and boxes grow, the bounds shrink), so one value
can be given a safety margin without rebuilding the obstacle set.

A point is free when it is at least the circle radius away from every circle centre, not strictly inside any
box and not strictly outside the bounds; a segment is free when every point of it is (touching is allowed).

Example:
    >>> obs = Obstacles.from_circles([(0.0, 0.0)], [0.1], bounds=(-1.0, -1.0, 1.0, 1.0))
    >>> obs.point_free([(0.0, 0.05), (0.5, 0.0)]).tolist()
    [False, True]
    >>> obs.segment_free((-0.5, 0.0), (0.5, 0.0)), obs.segment_free((-0.5, 0.2), (0.5, 0.2))
    (False, True)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from sslenv.field import FieldGeometry

if TYPE_CHECKING:
    from playbook_agent.world import RobotState, WorldModel

__all__ = [
    "Obstacles",
    "Rect",
    "obstacles_from_world",
    "meeting_point",
    "ball_clearance",
    "field_bounds",
    "goal_boxes",
    "defense_area_boxes",
    "TEAMMATE_RADIUS",
    "OPPONENT_RADIUS",
    "GOALIE_RADIUS",
    "BALL_RADIUS_FAR",
    "BALL_RADIUS_NEAR",
]

Rect = tuple[float, float, float, float]
"""An axis-aligned rectangle ``(xmin, ymin, xmax, ymax)`` (m)."""

TEAMMATE_RADIUS = 0.11
"""Clearance to a teammate's centre (m), SPEC §9."""
OPPONENT_RADIUS = 0.10
"""Clearance to an opponent's centre (m), SPEC §9."""
GOALIE_RADIUS = 0.14
"""Clearance to the opponents' goalie (m), SPEC §9."""
BALL_RADIUS_FAR = 0.06
"""Clearance to the ball when the robot is far from it (m), SPEC §9."""
BALL_RADIUS_NEAR = 0.03
"""Clearance to the ball when the robot is close to it (m), SPEC §9."""

_ESCAPE_EPS = 1e-6  # how far past an obstacle's edge a moved point is put (m)


@dataclass(frozen=True, eq=False)
class Obstacles:
    """An immutable set of configuration-space obstacles with vectorised free-space tests.

    Attributes:
        centers: Circle centres, shape (K, 2) (m).
        radii: Circle clearance radii, shape (K,) (m).
        boxes: Forbidden axis-aligned boxes, shape (M, 4) as ``(xmin, ymin, xmax, ymax)`` rows (m).
        bounds: The rectangle the robot must stay inside ``(xmin, ymin, xmax, ymax)`` (m), or None for none.
        margin: Extra inflation of every obstacle (m, ≥ 0): circles and boxes grow by it, the bounds shrink.
    """

    centers: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    radii: np.ndarray = field(default_factory=lambda: np.zeros(0))
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    bounds: Rect | None = None
    margin: float = 0.0
    # Derived, for the fast paths (effective = inflated by the margin).
    _r_eff: np.ndarray = field(init=False, repr=False)
    _r2_eff: np.ndarray = field(init=False, repr=False)
    _boxes_eff: np.ndarray = field(init=False, repr=False)
    _bounds_eff: Rect | None = field(init=False, repr=False)
    _circle_list: tuple[tuple[float, float, float], ...] = field(init=False, repr=False)
    _box_list: tuple[Rect, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        centers = np.asarray(self.centers, dtype=float).reshape(-1, 2)
        radii = np.asarray(self.radii, dtype=float).reshape(-1)
        boxes = np.asarray(self.boxes, dtype=float).reshape(-1, 4)
        if centers.shape[0] != radii.shape[0]:
            raise ValueError(f"centers has {centers.shape[0]} rows but radii has {radii.shape[0]}")
        if np.any(radii < 0) or not np.all(np.isfinite(radii)) or not np.all(np.isfinite(centers)):
            raise ValueError("circle radii must be finite and >= 0 m, centres finite")
        if np.any(boxes[:, 2] < boxes[:, 0]) or np.any(boxes[:, 3] < boxes[:, 1]):
            raise ValueError("each box must have xmin <= xmax and ymin <= ymax")
        margin = float(self.margin)
        if not margin >= 0:
            raise ValueError(f"margin must be >= 0 m, got {self.margin!r}")
        bounds: Rect | None = None
        bounds_eff: Rect | None = None
        if self.bounds is not None:
            x0, y0, x1, y1 = (float(v) for v in self.bounds)
            if not (x0 <= x1 and y0 <= y1):
                raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) with min <= max, got {self.bounds!r}")
            bounds = (x0, y0, x1, y1)
            bounds_eff = (x0 + margin, y0 + margin, x1 - margin, y1 - margin)
            if bounds_eff[0] > bounds_eff[2] or bounds_eff[1] > bounds_eff[3]:
                raise ValueError("the margin leaves no room inside the bounds")
        for arr in (centers, radii, boxes):
            arr.setflags(write=False)
        r_eff = radii + margin
        boxes_eff = boxes + np.array([-margin, -margin, margin, margin])
        set_ = object.__setattr__
        set_(self, "centers", centers)
        set_(self, "radii", radii)
        set_(self, "boxes", boxes)
        set_(self, "bounds", bounds)
        set_(self, "margin", margin)
        set_(self, "_r_eff", r_eff)
        set_(self, "_r2_eff", r_eff * r_eff)
        set_(self, "_boxes_eff", boxes_eff)
        set_(self, "_bounds_eff", bounds_eff)
        set_(self, "_circle_list", tuple((float(c[0]), float(c[1]), float(r * r)) for c, r in zip(centers, r_eff)))
        set_(self, "_box_list", tuple(tuple(float(v) for v in b) for b in boxes_eff))

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_circles(
        cls,
        centers: Sequence[Sequence[float]] | np.ndarray,
        radii: Sequence[float] | np.ndarray,
        boxes: Sequence[Sequence[float]] | np.ndarray = (),
        bounds: Rect | None = None,
        margin: float = 0.0,
    ) -> Obstacles:
        """Build from plain sequences (see the class attributes for units)."""
        return cls(
            np.asarray(centers, float).reshape(-1, 2),
            np.asarray(radii, float),
            np.asarray(boxes, float),
            bounds,
            margin,
        )

    @classmethod
    def empty(cls, bounds: Rect | None = None) -> Obstacles:
        """No circles and no boxes, optionally a bounds rectangle (m)."""
        return cls(bounds=bounds)

    def with_bounds(self, bounds: Rect | None) -> Obstacles:
        """A copy with other bounds (m)."""
        return replace(self, bounds=bounds)

    def inflated(self, margin: float) -> Obstacles:
        """A copy with another inflation margin (m)."""
        return replace(self, margin=margin)

    @property
    def n_circles(self) -> int:
        """Number of circles."""
        return int(self.radii.shape[0])

    @property
    def effective_bounds(self) -> Rect | None:
        """The bounds shrunk by the margin: where the robot's centre may be (m), or None."""
        return self._bounds_eff

    # ------------------------------------------------------------------ point tests

    def point_free(self, points: Sequence[float] | Sequence[Sequence[float]] | np.ndarray) -> np.ndarray | bool:
        """Which points are free.

        Args:
            points: One point ``(x, y)`` or an array of shape (N, 2) (m).

        Returns:
            A bool for one point, else a bool array of shape (N,).
        """
        p = np.asarray(points, dtype=float)
        single = p.ndim == 1
        p = p.reshape(-1, 2)
        free = np.ones(p.shape[0], dtype=bool)
        if self._bounds_eff is not None:
            x0, y0, x1, y1 = self._bounds_eff
            free &= (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
        if self.radii.shape[0]:
            diff = p[:, None, :] - self.centers[None, :, :]
            d2 = np.einsum("nkj,nkj->nk", diff, diff)
            free &= ~np.any(d2 < self._r2_eff[None, :], axis=1)
        if self.boxes.shape[0]:
            b = self._boxes_eff
            inside = (
                (p[:, None, 0] > b[None, :, 0])
                & (p[:, None, 0] < b[None, :, 2])
                & (p[:, None, 1] > b[None, :, 1])
                & (p[:, None, 1] < b[None, :, 3])
            )
            free &= ~np.any(inside, axis=1)
        return bool(free[0]) if single else free

    def circles_containing(self, point: Sequence[float]) -> np.ndarray:
        """Indices of the circles whose (inflated) disc strictly contains ``point`` (m)."""
        if not self.radii.shape[0]:
            return np.zeros(0, dtype=int)
        d = self.centers - np.asarray(point, dtype=float)[None, :]
        return np.flatnonzero(np.einsum("kj,kj->k", d, d) < self._r2_eff)

    # ------------------------------------------------------------------ segment tests

    def segment_free(self, a: Sequence[float], b: Sequence[float]) -> bool:
        """Whether the straight segment from ``a`` to ``b`` is free (m).

        A scalar fast path (plain Python floats, early exit): the planner calls it once per extension, where a
        NumPy call's fixed overhead would dominate for the few obstacles of a soccer field. It agrees with
        :meth:`segments_free`.
        """
        return self._segment_free_xy(float(a[0]), float(a[1]), float(b[0]), float(b[1]))

    def _segment_free_xy(self, ax: float, ay: float, bx: float, by: float) -> bool:
        bnd = self._bounds_eff
        if bnd is not None and not (
            bnd[0] <= ax <= bnd[2] and bnd[1] <= ay <= bnd[3] and bnd[0] <= bx <= bnd[2] and bnd[1] <= by <= bnd[3]
        ):
            return False  # the bounds are convex: both ends inside means the whole segment is
        dx = bx - ax
        dy = by - ay
        l2 = dx * dx + dy * dy
        for cx, cy, r2 in self._circle_list:
            fx = cx - ax
            fy = cy - ay
            t = fx * dx + fy * dy
            if t <= 0.0 or l2 == 0.0:
                ex, ey = fx, fy
            elif t >= l2:
                ex, ey = cx - bx, cy - by
            else:
                t /= l2
                ex = fx - t * dx
                ey = fy - t * dy
            if ex * ex + ey * ey < r2:
                return False
        for x0, y0, x1, y1 in self._box_list:
            t_in, t_out = 0.0, 1.0
            if dx == 0.0:
                if not x0 < ax < x1:
                    continue
            else:
                t1 = (x0 - ax) / dx
                t2 = (x1 - ax) / dx
                if t1 > t2:
                    t1, t2 = t2, t1
                t_in = max(t_in, t1)
                t_out = min(t_out, t2)
            if dy == 0.0:
                if not y0 < ay < y1:
                    continue
            else:
                t1 = (y0 - ay) / dy
                t2 = (y1 - ay) / dy
                if t1 > t2:
                    t1, t2 = t2, t1
                t_in = max(t_in, t1)
                t_out = min(t_out, t2)
            if t_in < t_out:
                return False
        return True

    def segments_free(
        self, a: np.ndarray | Sequence[Sequence[float]], b: np.ndarray | Sequence[Sequence[float]]
    ) -> np.ndarray:
        """Which segments ``a[i] → b[i]`` are free, vectorised over segments and obstacles.

        Args:
            a: Segment starts, shape (N, 2) or (2,) broadcast against ``b`` (m).
            b: Segment ends, shape (N, 2) or (2,) (m).

        Returns:
            Bool array of shape (N,).
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        a, b = np.broadcast_arrays(a, b)
        n = a.shape[0]
        free = np.ones(n, dtype=bool)
        if n == 0:
            return free
        if self._bounds_eff is not None:
            x0, y0, x1, y1 = self._bounds_eff
            for p in (a, b):
                free &= (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
        d = b - a
        if self.radii.shape[0]:
            l2 = np.einsum("nj,nj->n", d, d)
            f = self.centers[None, :, :] - a[:, None, :]  # (N, K, 2)
            dot = np.einsum("nkj,nj->nk", f, d)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(l2[:, None] > 0.0, dot / l2[:, None], 0.0)
            t = np.clip(t, 0.0, 1.0)
            e = f - t[:, :, None] * d[:, None, :]
            d2 = np.einsum("nkj,nkj->nk", e, e)
            free &= ~np.any(d2 < self._r2_eff[None, :], axis=1)
        if self.boxes.shape[0]:
            bx = self._boxes_eff
            t_in = np.zeros((n, bx.shape[0]))
            t_out = np.ones((n, bx.shape[0]))
            for axis in (0, 1):
                lo = bx[None, :, axis]
                hi = bx[None, :, axis + 2]
                start = a[:, axis, None]
                delta = d[:, axis, None]
                moving = delta != 0.0
                with np.errstate(divide="ignore", invalid="ignore"):
                    t1 = (lo - start) / delta
                    t2 = (hi - start) / delta
                tmin = np.where(moving, np.minimum(t1, t2), np.where((start > lo) & (start < hi), -np.inf, np.inf))
                tmax = np.where(moving, np.maximum(t1, t2), np.where((start > lo) & (start < hi), np.inf, -np.inf))
                t_in = np.maximum(t_in, tmin)
                t_out = np.minimum(t_out, tmax)
            free &= ~np.any(t_in < t_out, axis=1)
        return free

    def path_free(self, path: Sequence[Sequence[float]]) -> np.ndarray:
        """Which segments of a polyline are free: shape (len(path) − 1,)."""
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        return self.segments_free(p[:-1], p[1:])

    # ------------------------------------------------------------------ repair

    def clamp_to_bounds(self, point: Sequence[float]) -> tuple[float, float]:
        """The point moved into the (margin-shrunk) bounds, unchanged if it is inside (m)."""
        x, y = float(point[0]), float(point[1])
        if self._bounds_eff is None:
            return (x, y)
        x0, y0, x1, y1 = self._bounds_eff
        return (min(max(x, x0), x1), min(max(y, y0), y1))

    def nearest_free_point(self, point: Sequence[float], max_search_m: float = 2.0) -> tuple[float, float]:
        """The free point nearest to ``point`` (m); the point itself when it is free.

        Exact for a point inside one circle or one box, or in the overlap of two circles (candidates: radial
        projections, box faces, pairwise circle intersections, all put ``1e-6`` m past the edge); otherwise, and
        whenever no candidate is free, a ring search around the point (resolution 5 mm).

        Args:
            point: The point (m).
            max_search_m: Radius of the ring search (m).

        Returns:
            The nearest free point found, or the point moved into the bounds if none is found.
        """
        p = np.array([float(point[0]), float(point[1])])
        if self.point_free(p):
            return (float(p[0]), float(p[1]))
        base = np.array(self.clamp_to_bounds(p))
        cands: list[np.ndarray] = [base]
        r_eff = self._r_eff + _ESCAPE_EPS
        if self.radii.shape[0]:
            d = base[None, :] - self.centers
            dist = np.hypot(d[:, 0], d[:, 1])
            near = np.flatnonzero(dist < r_eff + 0.3)
            for k in near:
                u = d[k] / dist[k] if dist[k] > 1e-12 else np.array([1.0, 0.0])
                cands.append(self.centers[k] + u * r_eff[k])
            for i_pos, i in enumerate(near):
                for j in near[i_pos + 1 :]:
                    cands.extend(_circle_intersections(self.centers[i], r_eff[i], self.centers[j], r_eff[j]))
        for x0, y0, x1, y1 in self._box_list:
            if x0 < base[0] < x1 and y0 < base[1] < y1:
                e = _ESCAPE_EPS
                cands += [
                    np.array(v) for v in ((x0 - e, base[1]), (x1 + e, base[1]), (base[0], y0 - e), (base[0], y1 + e))
                ]
        c = np.array([self.clamp_to_bounds(q) for q in cands])
        ok = self.point_free(c)
        if np.any(ok):
            c = c[ok]
            best = c[np.argmin(np.hypot(c[:, 0] - p[0], c[:, 1] - p[1]))]
            return (float(best[0]), float(best[1]))
        radii = np.arange(0.005, max_search_m + 1e-9, 0.005)
        ang = np.linspace(0.0, 2 * math.pi, 72, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        for start in range(0, radii.shape[0], 20):
            rr = radii[start : start + 20]
            q = (base[None, None, :] + rr[:, None, None] * ring[None, :, :]).reshape(-1, 2)
            q = np.array([self.clamp_to_bounds(v) for v in q])
            ok = self.point_free(q)
            if np.any(ok):
                q = q[ok]
                best = q[np.argmin(np.hypot(q[:, 0] - p[0], q[:, 1] - p[1]))]
                return (float(best[0]), float(best[1]))
        return (float(base[0]), float(base[1]))


def _circle_intersections(c0: np.ndarray, r0: float, c1: np.ndarray, r1: float) -> list[np.ndarray]:
    d = float(np.hypot(*(c1 - c0)))
    if d < 1e-12 or d > r0 + r1 or d < abs(r0 - r1):
        return []
    a = (r0 * r0 - r1 * r1 + d * d) / (2 * d)
    h = math.sqrt(max(r0 * r0 - a * a, 0.0))
    u = (c1 - c0) / d
    m = c0 + a * u
    v = np.array([-u[1], u[0]])
    # Nudge outward from both circles' centres so the point is free of both.
    out = []
    for s in (1.0, -1.0):
        q = m + s * h * v
        for c in (c0, c1):
            w = q - c
            n = float(np.hypot(*w))
            if n > 0:
                q = q + w / n * _ESCAPE_EPS
        out.append(q)
    return out


# ---------------------------------------------------------------------- field and world


def field_bounds(field: FieldGeometry, robot_radius: float = 0.09) -> Rect:
    """Where a robot's centre may be: the boundary wall rectangle shrunk by the robot radius (m)."""
    hx = field.boundary_half_length - robot_radius
    hy = field.boundary_half_width - robot_radius
    return (-hx, -hy, hx, hy)


def goal_boxes(field: FieldGeometry, robot_radius: float = 0.09, wall_thickness: float = 0.02) -> np.ndarray:
    """Both goals (inside and walls) as solid boxes grown by the robot radius, shape (2, 4) (m)."""
    x_in = field.half_length
    x_out = field.half_length + field.goal_depth + wall_thickness
    hy = field.goal_width / 2 + wall_thickness
    g = robot_radius
    return np.array(
        [
            [-x_out - g, -hy - g, -x_in + g, hy + g],
            [x_in - g, -hy - g, x_out + g, hy + g],
        ]
    )


def defense_area_boxes(field: FieldGeometry, which: str, robot_radius: float = 0.09) -> np.ndarray:
    """The defense areas the robot must stay out of, grown by the robot radius, shape (M, 4) (m).

    Args:
        field: Field geometry (team frame: own goal at −x).
        which: ``"none"``, ``"own"``, ``"theirs"`` or ``"both"``.
        robot_radius: Robot radius (m).
    """
    if which not in ("none", "own", "theirs", "both"):
        raise ValueError(f"defense_areas must be 'none', 'own', 'theirs' or 'both', got {which!r}")
    hl = field.half_length
    hy = field.defense_width / 2 + robot_radius
    depth = field.defense_depth + robot_radius
    beyond = field.goal_runoff + robot_radius + 0.01  # reach past the goal line to the wall
    rows = []
    if which in ("own", "both"):
        rows.append([-hl - beyond, -hy, -hl + depth, hy])
    if which in ("theirs", "both"):
        rows.append([hl - depth, -hy, hl + beyond, hy])
    return np.array(rows, dtype=float).reshape(-1, 4)


def meeting_point(
    position: tuple[float, float],
    velocity: tuple[float, float],
    own_position: tuple[float, float],
    own_velocity: tuple[float, float],
    horizon_s: float,
) -> tuple[float, float]:
    """Where a moving obstacle is at the time of closest approach to the planning robot (m).

    Both move at constant velocity; the time of closest approach ``t* = −(Δp·Δv)/|Δv|²`` is clipped to
    ``[0, horizon_s]`` and the obstacle's position at ``t*`` is returned.

    Args:
        position: Obstacle position (m).
        velocity: Obstacle velocity (m/s).
        own_position: Planning robot position (m).
        own_velocity: Planning robot velocity (m/s).
        horizon_s: Cap on the look-ahead (s).
    """
    rx, ry = position[0] - own_position[0], position[1] - own_position[1]
    wx, wy = velocity[0] - own_velocity[0], velocity[1] - own_velocity[1]
    w2 = wx * wx + wy * wy
    t = 0.0 if w2 < 1e-12 else min(max(-(rx * wx + ry * wy) / w2, 0.0), horizon_s)
    return (position[0] + velocity[0] * t, position[1] + velocity[1] * t)


def ball_clearance(
    distance: float,
    far_radius: float = BALL_RADIUS_FAR,
    near_radius: float = BALL_RADIUS_NEAR,
    near_distance: float = 0.15,
    far_distance: float = 0.60,
) -> float:
    """The ball's clearance radius at a robot–ball distance (m): linear from ``near_radius`` at ``near_distance``
    (and closer) to ``far_radius`` at ``far_distance`` (and farther)."""
    if far_distance <= near_distance:
        return near_radius if distance <= near_distance else far_radius
    s = min(max((distance - near_distance) / (far_distance - near_distance), 0.0), 1.0)
    return near_radius + s * (far_radius - near_radius)


def _add_moving(
    centers: list[tuple[float, float]],
    radii: list[float],
    now: tuple[float, float],
    meeting: tuple[float, float],
    radius: float,
) -> None:
    """A moving robot blocks where it is now, where it will be at closest approach, and the way between."""
    centers.append(meeting)
    radii.append(radius)
    dx, dy = meeting[0] - now[0], meeting[1] - now[1]
    gap = math.hypot(dx, dy)
    if gap > 0.5 * radius:
        n = int(math.ceil(gap / radius))
        for k in range(n):
            t = k / n
            centers.append((now[0] + dx * t, now[1] + dy * t))
            radii.append(radius)


def obstacles_from_world(
    world: WorldModel,
    robot_id: int,
    field: FieldGeometry | None = None,
    *,
    avoid_ball: bool = True,
    ball_radius: tuple[float, float] = (BALL_RADIUS_FAR, BALL_RADIUS_NEAR),
    ball_shrink_distances: tuple[float, float] = (0.15, 0.60),
    defense_areas: str = "none",
    horizon_s: float = 0.5,
    robot_radius: float = 0.09,
    teammate_radius: float = TEAMMATE_RADIUS,
    opponent_radius: float = OPPONENT_RADIUS,
    goalie_radius: float = GOALIE_RADIUS,
    their_goalie_id: int | None = None,
    margin: float = 0.0,
) -> Obstacles:
    """The obstacles our robot ``robot_id`` plans around, from a team-frame world model (SPEC §9).

    Robots are circles at their predicted meeting point with the planning robot (:func:`meeting_point`); the
    planning robot itself is left out; a robot whose meeting point is away from where it is also blocks its way
    there (circles along the segment), so two robots do not dodge into the same spot. Circles are in
    configuration space: the planning robot's radius plus the
    SPEC §9 obstacle radius (teammate 0.11 m, opponent 0.10 m, goalie 0.14 m, ball 0.06 → 0.03 m), so a planned
    path keeps the robot's edge that far from the other robot's centre. The ball's clearance shrinks as the
    robot gets close (:func:`ball_clearance`). The goals are solid boxes, forbidden defense areas are boxes,
    and the bounds are the boundary wall shrunk by the robot radius.

    Args:
        world: The world model (team frame, own goal at −x).
        robot_id: Our planning robot's id.
        field: Field geometry; default ``world.field``.
        avoid_ball: Add the ball as an obstacle.
        ball_radius: Ball clearance ``(far, near)`` (m).
        ball_shrink_distances: Robot–ball distances ``(near, far)`` between which the ball radius shrinks (m).
        defense_areas: Forbidden defense areas: ``"none"``, ``"own"``, ``"theirs"`` or ``"both"``.
        horizon_s: Cap on the meeting-point look-ahead (s).
        robot_radius: Radius by which walls, goals and defense areas are grown (m).
        teammate_radius: Clearance to a teammate (m).
        opponent_radius: Clearance to an opponent (m).
        goalie_radius: Clearance to the opponents' goalie (m).
        their_goalie_id: Id of the opponents' goalie, or None if unknown.
        margin: Extra inflation of everything (m).

    Raises:
        ValueError: if our robot ``robot_id`` is not in the world model.
    """
    fld = field if field is not None else world.field
    me: RobotState | None = world.our_robot(robot_id)
    if me is None:
        raise ValueError(f"our robot {robot_id} is not in the world model")
    own_p, own_v = me.position, me.velocity
    centers: list[tuple[float, float]] = []
    radii: list[float] = []
    for r in world.ours:
        if r.id == robot_id:
            continue
        _add_moving(
            centers,
            radii,
            r.position,
            meeting_point(r.position, r.velocity, own_p, own_v, horizon_s),
            robot_radius + teammate_radius,
        )
    for r in world.theirs:
        clearance = goalie_radius if their_goalie_id is not None and r.id == their_goalie_id else opponent_radius
        _add_moving(
            centers,
            radii,
            r.position,
            meeting_point(r.position, r.velocity, own_p, own_v, horizon_s),
            robot_radius + clearance,
        )
    if avoid_ball:
        b = world.ball
        centre = meeting_point(b.position, b.velocity, own_p, own_v, horizon_s)
        dist = math.hypot(b.x - own_p[0], b.y - own_p[1])
        centers.append(centre)
        radii.append(robot_radius + ball_clearance(dist, ball_radius[0], ball_radius[1], *ball_shrink_distances))
    boxes = np.concatenate([goal_boxes(fld, robot_radius), defense_area_boxes(fld, defense_areas, robot_radius)])
    return Obstacles.from_circles(centers, radii, boxes, field_bounds(fld, robot_radius), margin)
