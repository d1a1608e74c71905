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

Each test has a scalar form (one point or segment as Python floats: what the planner asks, a few hundred times
per plan) and a batched NumPy form; the two do the same floating-point operations in the same order, so they
give the same answers bit for bit, which the smoothing (batched) and the planner (scalar) rely on.

Example:
    >>> obs = Obstacles.from_circles([(0.0, 0.0)], [0.1], bounds=(-1.0, -1.0, 1.0, 1.0))
    >>> obs.point_free([(0.0, 0.05), (0.5, 0.0)]).tolist()
    [False, True]
    >>> obs.segment_free((-0.5, 0.0), (0.5, 0.0)), obs.segment_free((-0.5, 0.2), (0.5, 0.2))
    (False, True)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from playbook_agent.navigation import _kernels
from sslenv import _jit
from sslenv.field import FieldGeometry

if TYPE_CHECKING:
    from playbook_agent.world import RobotState, WorldModel

__all__ = [
    "Obstacles",
    "Rect",
    "obstacles_from_world",
    "static_segment_free",
    "segment_meets_boxes",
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

_GRID_REACH = 0.125  # segments at most this long in x and in y are tested against one grid cell's obstacles (m)
_GRID_CELL = 0.25  # grid cell side (m)
_GRID_AFTER = 12  # build an obstacle set's grid on its 12th short-segment test (most sets never see that many)
_ESCAPE_EPS = 1e-6  # how far past an obstacle's edge a moved point is put (m)
_LAZY_ARRAYS = frozenset({"centers", "radii", "_r_eff", "_r2_eff"})  # made on first use by _of_lists' sets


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
    _grid: _LazyGrid = field(init=False, repr=False)
    _kernel: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        centers = np.asarray(self.centers, dtype=float).reshape(-1, 2)
        radii = np.asarray(self.radii, dtype=float).reshape(-1)
        boxes = np.asarray(self.boxes, dtype=float).reshape(-1, 4)
        if centers.shape[0] != radii.shape[0]:
            raise ValueError(f"centers has {centers.shape[0]} rows but radii has {radii.shape[0]}")
        # Checked on Python lists: a few NumPy reductions cost more than the whole loop for a field's obstacles.
        cx, cy, rl, bl = centers[:, 0].tolist(), centers[:, 1].tolist(), radii.tolist(), boxes.tolist()
        finite = math.isfinite
        if not all(r >= 0.0 and finite(r) for r in rl) or not all(finite(v) for v in cx + cy):
            raise ValueError("circle radii must be finite and >= 0 m, centres finite")
        if any(b[2] < b[0] or b[3] < b[1] for b in bl):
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
        boxes_eff = boxes + np.array([-margin, -margin, margin, margin]) if margin else boxes
        box_list = tuple(map(tuple, boxes_eff.tolist() if margin else bl))
        self._fill(centers, radii, boxes, bounds, margin, boxes_eff, box_list, bounds_eff, cx, cy)

    def _fill(
        self,
        centers: np.ndarray,
        radii: np.ndarray,
        boxes: np.ndarray,
        bounds: Rect | None,
        margin: float,
        boxes_eff: np.ndarray,
        box_list: tuple[Rect, ...],
        bounds_eff: Rect | None,
        cx: list[float],
        cy: list[float],
    ) -> None:
        """Set the (checked) fields and what the fast paths derive from them; ``cx``, ``cy``: the centres' columns
        as lists."""
        r_eff = radii + margin
        r2 = r_eff * r_eff
        set_ = object.__setattr__
        set_(self, "centers", centers)
        set_(self, "radii", radii)
        set_(self, "boxes", boxes)
        set_(self, "bounds", bounds)
        set_(self, "margin", margin)
        set_(self, "_r_eff", r_eff)
        set_(self, "_r2_eff", r2)
        set_(self, "_boxes_eff", boxes_eff)
        set_(self, "_bounds_eff", bounds_eff)
        set_(self, "_circle_list", tuple(zip(cx, cy, r2.tolist())))
        set_(self, "_box_list", box_list)
        set_(self, "_grid", _LazyGrid())
        set_(self, "_kernel", None)

    @classmethod
    def _of_lists(
        cls,
        centers: list[tuple[float, float]],
        radii: list[float],
        boxes: np.ndarray,
        bounds: Rect | None,
        margin: float,
        boxes_eff: np.ndarray,
        box_list: tuple[Rect, ...],
        bounds_eff: Rect | None,
    ) -> Obstacles:
        """What the constructor makes of ``centers`` and ``radii`` (Python lists, checked the same way) with a
        field's static part already derived (:func:`_static_effective`): :func:`obstacles_from_world` builds a
        set per robot per frame, and the constructor's array round trips were a third of its cost."""
        finite = math.isfinite
        for (x, y), r in zip(centers, radii):
            if not (r >= 0.0 and finite(r) and finite(x) and finite(y)):
                raise ValueError("circle radii must be finite and >= 0 m, centres finite")
        if len(centers) != len(radii):
            raise ValueError(f"centers has {len(centers)} rows but radii has {len(radii)}")
        # the circle arrays (centers, radii and their inflated forms) are made on first use (__getattr__): the
        # planner reads the tuples, and most sets are used for a few segment tests and dropped
        r2 = [(r + margin) * (r + margin) for r in radii]  # as the array arithmetic: (r + margin)², in float64
        self = object.__new__(cls)
        set_ = object.__setattr__
        set_(self, "_lists", (centers, radii))
        set_(self, "boxes", boxes)
        set_(self, "bounds", bounds)
        set_(self, "margin", margin)
        set_(self, "_boxes_eff", boxes_eff)
        set_(self, "_bounds_eff", bounds_eff)
        set_(self, "_circle_list", tuple((x, y, q) for (x, y), q in zip(centers, r2)))
        set_(self, "_box_list", box_list)
        set_(self, "_grid", _LazyGrid())
        set_(self, "_kernel", None)
        return self

    def __getattr__(self, name: str) -> Any:
        """The circle arrays of a set made by :meth:`_of_lists`, built on first use (the same arrays as the
        constructor's)."""
        if name not in _LAZY_ARRAYS:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        lists = self.__dict__.get("_lists")
        if lists is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        c = np.array(lists[0], dtype=float).reshape(-1, 2)
        r = np.array(lists[1], dtype=float)
        c.setflags(write=False)
        r.setflags(write=False)
        r_eff = r + self.margin
        set_ = object.__setattr__
        set_(self, "centers", c)
        set_(self, "radii", r)
        set_(self, "_r_eff", r_eff)
        set_(self, "_r2_eff", r_eff * r_eff)
        return getattr(self, name)

    def _kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The effective bounds (4,) (NaN when none), circles (K, 3) as ``(x, y, r²)`` and boxes (M, 4), as
        the compiled segment test takes them (:mod:`playbook_agent.navigation._kernels`); made once per set."""
        if self._kernel is None:
            b = self._bounds_eff
            key = (b, self._box_list)
            static = _KERNEL_STATIC.get(key)
            if static is None:  # a field's static part: the same for every set planned on it
                bounds = np.array(b if b is not None else (math.nan,) * 4, dtype=float)
                boxes = np.array(self._box_list, dtype=float).reshape(-1, 4)
                static = (bounds, boxes)  # shared: nothing writes to them (writable, as numba's signatures expect)
                if len(_KERNEL_STATIC) < 256:
                    _KERNEL_STATIC[key] = static
            circles = np.array([v for c in self._circle_list for v in c], dtype=float).reshape(-1, 3)
            object.__setattr__(self, "_kernel", (static[0], circles, static[1]))
        return self._kernel  # type: ignore[return-value]

    def _radii_eff(self) -> np.ndarray:
        """The inflated radii (K,) (m): ``_r_eff``, or for a set from lists whose arrays are not made yet, that
        array alone (the same sums)."""
        r = self.__dict__.get("_r_eff")
        if r is None:
            m = self.margin
            r = np.array([v + m for v in self._lists[1]], dtype=float)
        return r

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
        if type(points) is tuple and len(points) == 2:  # the planner's case: a scalar test, same arithmetic
            return self._point_free_xy(float(points[0]), float(points[1]))
        p = np.asarray(points, dtype=float)
        single = p.ndim == 1
        if single:
            return self._point_free_xy(float(p[0]), float(p[1]))
        p = p.reshape(-1, 2)
        free = np.ones(p.shape[0], dtype=bool)
        x, y = p[:, 0], p[:, 1]
        if self._bounds_eff is not None:
            x0, y0, x1, y1 = self._bounds_eff
            free &= (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        if self.radii.shape[0]:
            dx = x[:, None] - self.centers[None, :, 0]
            dy = y[:, None] - self.centers[None, :, 1]
            free &= ~np.any(dx * dx + dy * dy < self._r2_eff[None, :], axis=1)
        if self.boxes.shape[0]:
            b = self._boxes_eff
            inside = (
                (x[:, None] > b[None, :, 0])
                & (x[:, None] < b[None, :, 2])
                & (y[:, None] > b[None, :, 1])
                & (y[:, None] < b[None, :, 3])
            )
            free &= ~np.any(inside, axis=1)
        return free

    def _point_free_xy(self, x: float, y: float) -> bool:
        """:meth:`point_free` for one point given as two floats (the same arithmetic as the batched test)."""
        bnd = self._bounds_eff
        if bnd is not None and not (bnd[0] <= x <= bnd[2] and bnd[1] <= y <= bnd[3]):
            return False
        for cx, cy, r2 in self._circle_list:
            dx = x - cx
            dy = y - cy
            if dx * dx + dy * dy < r2:
                return False
        for x0, y0, x1, y1 in self._box_list:
            if x0 < x < x1 and y0 < y < y1:
                return False
        return True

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
        :meth:`segments_free` bit for bit (the same operations). A segment at most 0.125 m long in x and in y
        is only tested against the obstacles of the grid cell it starts in (:class:`_LazyGrid`, built on the
        set's 12th such test; same answers). Measured on the replanning benchmark's 9-robot sets: 0.8 µs per
        0.1 m extension against 3.4 µs for the loop over every obstacle before; a field-long segment 2.7 µs.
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
        circles: Sequence[tuple[float, float, float]] = self._circle_list
        boxes: Sequence[Rect] = self._box_list
        if -_GRID_REACH <= dx <= _GRID_REACH and -_GRID_REACH <= dy <= _GRID_REACH and bnd is not None:
            g = self._grid
            cells = g.cells
            if cells is None:
                cells = g.build(self)
            if cells is not None:
                ix = int((ax - g.x0) * g.inv)
                iy = int((ay - g.y0) * g.inv)
                if 0 <= ix < g.nx and 0 <= iy < g.ny:  # always, as (ax, ay) is inside the bounds
                    cell = cells.get(ix * g.ny + iy)
                    if cell is None:
                        return True  # no obstacle near this cell
                    circles, boxes = cell
        return _segment_misses(ax, ay, bx, by, dx, dy, circles, boxes)

    def segments_free(
        self, a: np.ndarray | Sequence[Sequence[float]], b: np.ndarray | Sequence[Sequence[float]]
    ) -> np.ndarray:
        """Which segments ``a[i] → b[i]`` are free, vectorised over segments and obstacles.

        The same arithmetic, operation for operation, as the scalar :meth:`segment_free`, so the two agree
        bit for bit (smoothing uses this one, the planner the scalar one).

        Args:
            a: Segment starts, shape (N, 2) or (2,) broadcast against ``b`` (m).
            b: Segment ends, shape (N, 2) or (2,) (m).

        Returns:
            Bool array of shape (N,).
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        if a.shape[0] != b.shape[0]:
            a, b = np.broadcast_arrays(a, b)
        n = a.shape[0]
        if n == 0:
            return np.ones(0, dtype=bool)
        ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
        if self._bounds_eff is not None:
            x0, y0, x1, y1 = self._bounds_eff
            free = (ax >= x0) & (ax <= x1) & (ay >= y0) & (ay <= y1)
            free &= (bx >= x0) & (bx <= x1) & (by >= y0) & (by <= y1)
        else:
            free = np.ones(n, dtype=bool)
        dx = bx - ax
        dy = by - ay
        if self.radii.shape[0]:
            cx = self.centers[None, :, 0]
            cy = self.centers[None, :, 1]
            dxc, dyc = dx[:, None], dy[:, None]
            l2 = dx * dx + dy * dy
            still = l2 == 0.0
            l2c = l2[:, None]
            fx = cx - ax[:, None]
            fy = cy - ay[:, None]
            t = fx * dxc + fy * dyc
            tt = t / np.where(still, 1.0, l2)[:, None]  # (no 0/0: those rows take the t <= 0 branch below)
            ex = fx - tt * dxc
            ey = fy - tt * dyc
            d2 = ex * ex + ey * ey
            at_b = t >= l2c
            if at_b.any():
                gx = cx - bx[:, None]
                gy = cy - by[:, None]
                d2 = np.where(at_b, gx * gx + gy * gy, d2)
            at_a = (t <= 0.0) | still[:, None]
            d2 = np.where(at_a, fx * fx + fy * fy, d2)
            free &= ~(d2 < self._r2_eff[None, :]).any(axis=1)
        if self.boxes.shape[0]:
            bxs = self._boxes_eff
            t_in: np.ndarray | float = 0.0
            t_out: np.ndarray | float = 1.0
            for start, delta, lo, hi in ((ax, dx, bxs[:, 0], bxs[:, 2]), (ay, dy, bxs[:, 1], bxs[:, 3])):
                s0 = start[:, None]
                moving = (delta != 0.0)[:, None]
                dl = np.where(moving, delta[:, None], 1.0)
                with np.errstate(over="ignore"):  # a tiny delta gives ±inf: the slab test handles it
                    t1 = (lo[None, :] - s0) / dl
                    t2 = (hi[None, :] - s0) / dl
                inside = (lo[None, :] < s0) & (s0 < hi[None, :])
                tmin = np.where(moving, np.minimum(t1, t2), np.where(inside, -np.inf, np.inf))
                tmax = np.where(moving, np.maximum(t1, t2), np.inf)
                t_in = np.maximum(t_in, tmin)
                t_out = np.minimum(t_out, tmax)
            free &= ~(t_in < t_out).any(axis=1)  # type: ignore[union-attr]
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
        px, py = float(point[0]), float(point[1])
        if self._point_free_xy(px, py):
            return (px, py)
        bx, by = self.clamp_to_bounds((px, py))
        if _jit.JIT:  # the candidates compiled (the same ones, in the same order)
            bounds, circles, boxes = self._kernel_arrays()
            radii = self._radii_eff()
            found, x, y = _kernels.nearest_free_candidate(px, py, bounds, circles, radii, boxes, _ESCAPE_EPS)
            if found:
                return (float(x), float(y))
            return self._ring_search(px, py, bx, by, max_search_m)
        cands: list[tuple[float, float]] = [(bx, by)]
        sqrt = math.sqrt
        near: list[tuple[float, float, float]] = []
        for (cx, cy, _), r in zip(self._circle_list, self._r_eff.tolist()):
            r += _ESCAPE_EPS
            dx, dy = bx - cx, by - cy
            dist = sqrt(dx * dx + dy * dy)
            if dist < r + 0.3:
                ux, uy = (dx / dist, dy / dist) if dist > 1e-12 else (1.0, 0.0)
                cands.append((cx + ux * r, cy + uy * r))
                near.append((cx, cy, r))
        for i, c0 in enumerate(near):
            for c1 in near[i + 1 :]:
                cands.extend(_circle_intersections(c0, c1))
        for x0, y0, x1, y1 in self._box_list:
            if x0 < bx < x1 and y0 < by < y1:
                e = _ESCAPE_EPS
                cands += [(x0 - e, by), (x1 + e, by), (bx, y0 - e), (bx, y1 + e)]
        best: tuple[float, float] | None = None
        best_d = math.inf
        for q in cands:
            q = self.clamp_to_bounds(q)
            if self._point_free_xy(q[0], q[1]):
                ex, ey = q[0] - px, q[1] - py
                d = sqrt(ex * ex + ey * ey)
                if d < best_d:
                    best, best_d = q, d
        if best is not None:
            return best
        return self._ring_search(px, py, bx, by, max_search_m)

    def _ring_search(self, px: float, py: float, bx: float, by: float, max_search_m: float) -> tuple[float, float]:
        """:meth:`nearest_free_point`'s fallback: rings of 72 points every 5 mm round the clamped point
        (compiled: :func:`~playbook_agent.navigation._kernels.ring_search`, the same points in the same order)."""
        radii, ring = _rings(max_search_m)
        if _jit.JIT:
            bounds, circles, boxes = self._kernel_arrays()
            _, x, y = _kernels.ring_search(px, py, bx, by, radii, ring, bounds, circles, boxes)
            return (float(x), float(y))
        p = np.array([px, py])
        base = np.array([bx, by])
        for start in range(0, radii.shape[0], 20):
            rr = radii[start : start + 20]
            q = (base[None, None, :] + rr[:, None, None] * ring[None, :, :]).reshape(-1, 2)
            if self._bounds_eff is not None:  # clamp_to_bounds on every row
                x0, y0, x1, y1 = self._bounds_eff
                q[:, 0] = np.minimum(np.maximum(q[:, 0], x0), x1)
                q[:, 1] = np.minimum(np.maximum(q[:, 1], y0), y1)
            ok = self.point_free(q)
            if np.any(ok):
                q = q[ok]
                hit = q[np.argmin(np.hypot(q[:, 0] - p[0], q[:, 1] - p[1]))]
                return (float(hit[0]), float(hit[1]))
        return (float(base[0]), float(base[1]))


_RINGS: dict[float, tuple[np.ndarray, np.ndarray]] = {}
_KERNEL_STATIC: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}  # (bounds, boxes) arrays by their tuples


def _rings(max_search_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The ring search's radii (every 5 mm up to ``max_search_m``) and its 72 unit directions (kept per
    radius, read-only)."""
    rings = _RINGS.get(max_search_m)
    if rings is None:
        radii = np.arange(0.005, max_search_m + 1e-9, 0.005)
        ang = np.linspace(0.0, 2 * math.pi, 72, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        radii.setflags(write=False)
        ring.setflags(write=False)
        rings = (radii, ring)
        if len(_RINGS) < 64:
            _RINGS[max_search_m] = rings
    return rings


class _LazyGrid:
    """A coarse grid over an obstacle set's bounds: for each cell, the circles and boxes that a segment starting
    in it and at most ``_GRID_REACH`` long in x and in y could touch.

    The planner's extension test (one 0.1 m segment per iteration, SPEC §9) then loops over the zero to three
    obstacles of one cell instead of all of them. It is a conservative filter — a cell keeps every obstacle
    whose bounding box, grown by ``_GRID_REACH`` (+ 1 nm against rounding), overlaps it — followed by the exact
    test, so answers are identical to the full loop. Built on the ``_GRID_AFTER``-th short test of the set, so
    the many obstacle sets that are only asked a few questions never pay for it. Only non-empty cells are
    stored (a dict keyed by ``ix * ny + iy``).
    """

    __slots__ = ("count", "cells", "x0", "y0", "nx", "ny", "inv")

    def __init__(self) -> None:
        self.count = 0
        self.cells: dict[int, tuple[list[tuple[float, float, float]], list[Rect]]] | None = None

    def build(self, obs: Obstacles) -> dict[int, tuple[list[tuple[float, float, float]], list[Rect]]] | None:
        """Count one short test; build and return the cells on the ``_GRID_AFTER``-th (None before)."""
        self.count += 1
        if self.count < _GRID_AFTER:
            return None
        bnd = obs._bounds_eff
        assert bnd is not None
        x0, y0 = bnd[0], bnd[1]
        w, h = bnd[2] - x0, bnd[3] - y0
        inv = 1.0 / max(_GRID_CELL, math.sqrt(w * h / 4096.0))  # at most ~4096 cells
        nx, ny = int(w * inv) + 1, int(h * inv) + 1
        cells: dict[int, tuple[list[tuple[float, float, float]], list[Rect]]] = {}
        reach = _GRID_REACH + 1e-9
        floor = math.floor
        items: list[tuple[int, tuple[float, float, float] | Rect, float, float, float, float]] = [
            (0, c, c[0] - r, c[1] - r, c[0] + r, c[1] + r) for c, r in zip(obs._circle_list, obs._r_eff.tolist())
        ]
        items += [(1, b, *b) for b in obs._box_list]
        for kind, item, lx, ly, hx, hy in items:
            i0 = max(0, floor((lx - reach - x0) * inv))
            i1 = min(nx - 1, floor((hx + reach - x0) * inv))
            j0 = max(0, floor((ly - reach - y0) * inv))
            j1 = min(ny - 1, floor((hy + reach - y0) * inv))
            for i in range(i0, i1 + 1):
                base = i * ny
                for key in range(base + j0, base + j1 + 1):
                    cell = cells.get(key)
                    if cell is None:
                        cell = cells[key] = ([], [])
                    cell[kind].append(item)  # type: ignore[arg-type]
        self.x0, self.y0, self.nx, self.ny, self.inv = x0, y0, nx, ny, inv
        self.cells = cells
        return cells


def _circle_intersections(c0: tuple[float, float, float], c1: tuple[float, float, float]) -> list[tuple[float, float]]:
    """The two intersection points of circles ``(x, y, r)``, each nudged ``_ESCAPE_EPS`` out of both."""
    x0, y0, r0 = c0
    x1, y1, r1 = c1
    ex, ey = x1 - x0, y1 - y0
    d = math.sqrt(ex * ex + ey * ey)
    if d < 1e-12 or d > r0 + r1 or d < abs(r0 - r1):
        return []
    a = (r0 * r0 - r1 * r1 + d * d) / (2 * d)
    h = math.sqrt(max(r0 * r0 - a * a, 0.0))
    ux, uy = (x1 - x0) / d, (y1 - y0) / d
    mx, my = x0 + a * ux, y0 + a * uy
    out = []
    for s in (1.0, -1.0):
        qx, qy = mx - s * h * uy, my + s * h * ux
        for cx, cy, _ in (c0, c1):  # nudge outward from both centres so the point is free of both
            wx, wy = qx - cx, qy - cy
            n = math.sqrt(wx * wx + wy * wy)
            if n > 0:
                qx, qy = qx + wx / n * _ESCAPE_EPS, qy + wy / n * _ESCAPE_EPS
        out.append((qx, qy))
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
    t = _meeting_time(
        position[0] - own_position[0],
        position[1] - own_position[1],
        velocity[0] - own_velocity[0],
        velocity[1] - own_velocity[1],
        horizon_s,
    )
    return (position[0] + velocity[0] * t, position[1] + velocity[1] * t)


def _meeting_time(rx: float, ry: float, wx: float, wy: float, horizon_s: float) -> float:
    """:func:`meeting_point`'s time of closest approach for the relative position ``(rx, ry)`` and velocity
    ``(wx, wy)``, clipped to ``[0, horizon_s]`` (s)."""
    w2 = wx * wx + wy * wy
    return 0.0 if w2 < 1e-12 else min(max(-(rx * wx + ry * wy) / w2, 0.0), horizon_s)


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


def _segment_misses(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    dx: float,
    dy: float,
    circles: Sequence[tuple[float, float, float]],
    boxes: Sequence[Rect],
) -> bool:
    """The segment ``a → b`` (``d = b − a``) misses every circle ``(x, y, r²)`` (the inflated ones) and every
    box (open interiors): :meth:`Obstacles._segment_free_xy` past its bounds test."""
    l2 = dx * dx + dy * dy
    for cx, cy, r2 in circles:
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
    for x0, y0, x1, y1 in boxes:  # slabs: blocked when the segment's parameter interval inside is not empty
        t_in, t_out = 0.0, 1.0
        if dx == 0.0:
            if not x0 < ax < x1:
                continue
        else:
            t1 = (x0 - ax) / dx
            t2 = (x1 - ax) / dx
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > t_in:
                t_in = t1
            if t2 < t_out:
                t_out = t2
            if t_in >= t_out:
                continue  # the y slab can only shrink the interval
        if dy == 0.0:
            if not y0 < ay < y1:
                continue
        else:
            t1 = (y0 - ay) / dy
            t2 = (y1 - ay) / dy
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > t_in:
                t_in = t1
            if t2 < t_out:
                t_out = t2
        if t_in < t_out:
            return False
    return True


def segment_meets_boxes(ax: float, ay: float, bx: float, by: float, boxes: Sequence[Rect]) -> bool:
    """The segment ``a → b`` passes through (or ends in) the open interior of one of ``boxes``."""
    return not _segment_misses(ax, ay, bx, by, bx - ax, by - ay, (), boxes)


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
    teammates: bool = True,
    robots: bool = True,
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
        teammates: Our other robots are obstacles (False: opponents only).
        robots: False: no robots at all (the ball, goals, areas and bounds only).

    Raises:
        ValueError: if our robot ``robot_id`` is not in the world model.
    """
    fld = field if field is not None else world.field
    me: RobotState | None = world.our_robot(robot_id)
    if me is None:
        raise ValueError(f"our robot {robot_id} is not in the world model")
    mx, my, mvx, mvy = me.x, me.y, me.vx, me.vy
    own_p, own_v = (mx, my), (mvx, mvy)
    centers: list[tuple[float, float]] = []
    radii: list[float] = []
    for r in world.ours if teammates and robots else ():
        if r.id == robot_id:
            continue
        x, y, vx, vy = r.x, r.y, r.vx, r.vy
        t = _meeting_time(x - mx, y - my, vx - mvx, vy - mvy, horizon_s)
        _add_moving(centers, radii, (x, y), (x + vx * t, y + vy * t), robot_radius + teammate_radius)
    for r in world.theirs if robots else ():
        clearance = goalie_radius if their_goalie_id is not None and r.id == their_goalie_id else opponent_radius
        x, y, vx, vy = r.x, r.y, r.vx, r.vy
        t = _meeting_time(x - mx, y - my, vx - mvx, vy - mvy, horizon_s)
        _add_moving(centers, radii, (x, y), (x + vx * t, y + vy * t), robot_radius + clearance)
    if avoid_ball:
        centre, radius = _ball_circle(world, own_p, own_v, horizon_s, robot_radius, ball_radius, ball_shrink_distances)
        centers.append(centre)
        radii.append(radius)
    return Obstacles._of_lists(centers, radii, *_static_effective(fld, defense_areas, robot_radius, float(margin)))


def _ball_circle(
    world: WorldModel,
    own_p: tuple[float, float],
    own_v: tuple[float, float],
    horizon_s: float,
    robot_radius: float,
    ball_radius: tuple[float, float],
    ball_shrink_distances: tuple[float, float],
) -> tuple[tuple[float, float], float]:
    """The ball's circle for a robot at ``own_p`` moving at ``own_v``: its meeting point and radius (m)."""
    b = world.ball
    centre = meeting_point(b.position, b.velocity, own_p, own_v, horizon_s)
    dist = math.hypot(b.x - own_p[0], b.y - own_p[1])
    return centre, robot_radius + ball_clearance(dist, ball_radius[0], ball_radius[1], *ball_shrink_distances)


def static_segment_free(
    world: WorldModel,
    robot_id: int,
    end: tuple[float, float],
    field: FieldGeometry | None = None,
    *,
    avoid_ball: bool = True,
    defense_areas: str = "none",
    robot_radius: float = 0.09,
    margin: float = 0.0,
    horizon_s: float = 0.5,
    ball_radius: tuple[float, float] = (BALL_RADIUS_FAR, BALL_RADIUS_NEAR),
    ball_shrink_distances: tuple[float, float] = (0.15, 0.60),
) -> bool:
    """Whether the straight line from our robot ``robot_id`` to ``end`` is free of the ball (if
    ``avoid_ball``), the goals, the forbidden defense areas and the walls: what
    ``obstacles_from_world(..., robots=False)`` would answer for that segment (the same numbers), without
    building the set — the controller's close-range test asks it once per frame and robot.

    Raises:
        ValueError: if our robot ``robot_id`` is not in the world model.
    """
    me: RobotState | None = world.our_robot(robot_id)
    if me is None:
        raise ValueError(f"our robot {robot_id} is not in the world model")
    fld = field if field is not None else world.field
    _, _, _, _, box_list, bnd = _static_effective(fld, defense_areas, robot_radius, float(margin))
    ax, ay = me.position
    bx, by = float(end[0]), float(end[1])
    if not (bnd[0] <= ax <= bnd[2] and bnd[1] <= ay <= bnd[3] and bnd[0] <= bx <= bnd[2] and bnd[1] <= by <= bnd[3]):
        return False
    circles: tuple[tuple[float, float, float], ...] = ()
    if avoid_ball:
        (cx, cy), r = _ball_circle(world, me.position, me.velocity, horizon_s, robot_radius, ball_radius,
                                   ball_shrink_distances)  # fmt: skip
        r_eff = r + float(margin)
        circles = ((cx, cy, r_eff * r_eff),)
    return _segment_misses(ax, ay, bx, by, bx - ax, by - ay, circles, box_list)


@functools.lru_cache(maxsize=256)
def _static_obstacles(field: FieldGeometry, defense_areas: str, robot_radius: float) -> tuple[np.ndarray, Rect]:
    """The goal and defense-area boxes (read-only) and the bounds of a field, made once per field, area choice
    and radius (every plan of every robot needs them)."""
    boxes = np.concatenate([goal_boxes(field, robot_radius), defense_area_boxes(field, defense_areas, robot_radius)])
    boxes.setflags(write=False)
    return boxes, field_bounds(field, robot_radius)


@functools.lru_cache(maxsize=256)
def _static_effective(
    field: FieldGeometry, defense_areas: str, robot_radius: float, margin: float
) -> tuple[np.ndarray, Rect, float, np.ndarray, tuple[Rect, ...], Rect]:
    """:func:`_static_obstacles` with what :class:`Obstacles` derives from them for ``margin``: ``(boxes,
    bounds, margin, effective boxes, effective boxes as tuples, effective bounds)``, checked as its constructor
    checks them."""
    boxes, bounds = _static_obstacles(field, defense_areas, robot_radius)
    probe = Obstacles(boxes=boxes, bounds=bounds, margin=margin)  # the constructor's checks and arithmetic
    probe._boxes_eff.setflags(write=False)  # shared by every set made from this cache entry
    return boxes, probe.bounds, probe.margin, probe._boxes_eff, probe._box_list, probe._bounds_eff
