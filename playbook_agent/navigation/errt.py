"""ERRT: the RRT path planner with a waypoint cache of CMDragons'02 (paper §2.2, SPEC §9).

Each plan grows a tree from the start. A target is chosen each iteration — the goal with probability ``pg``, a
random waypoint from the cache with probability ``pr``, a uniform random point in the bounds otherwise — and the
tree node nearest to it is extended by a fixed step toward it when that segment is free. The search stops when a
node comes within ``goal_tolerance`` of the goal or a new nearest-to-goal node sees it (goal connection, below),
and the goal itself is then connected; or at the budget. After every plan the cache is updated, so the path
found in this frame biases the next frame's search: that is what makes frame-rate replanning among moving robots
cheap.

Contract (after OMPL's ``RRT`` and ER-Force's path planner):

- a private ``numpy.random.Generator`` seeded at construction: the same seed and the same plan calls give the
  same results (unless ``time_budget_s`` cuts a search short, which depends on the machine);
- a budget: ``max_nodes`` iterations, optionally a time budget too;
- a status: ``"trivial"`` (the straight line is free, no tree) and ``"reached"`` are exact; ``"partial"`` is the
  approximate best path, to the tree node nearest the goal; ``"failed"`` means no progress at all (the path is
  just the start, or the start and its escape point);
- the probabilities are settable (:attr:`ERRTPlanner.config` is replaceable, with validation).

Nearest-node search: a linear scan of the tree (≤ 400 nodes) for the smallest *squared* distance, the
"vectorised equivalent" of the 2002 KD-tree that SPEC §9 allows (rebuilding a ``scipy.spatial.cKDTree`` per
query cost 24–47 µs; it cannot insert incrementally). The loop runs compiled
(:func:`~playbook_agent.navigation._kernels.grow_block`, see :mod:`sslenv._jit`) — one block of 64 random
draws per call, the same draws and the same tree as the Python loop, :meth:`ERRTPlanner._grow_python`, which
stays as the reference and the path without numba. Squared distances, not NumPy's complex ``abs``: that one
rounds differently from machine to machine (its SIMD loops), so the same seed could grow another tree
elsewhere. Plan time on ``bench errt`` (2026-12-24): median 0.11 ms, p99 0.35 ms; in one game played both
ways the compiled growth took 0.17 ms a plan against 2.03 ms (docs/benchmarks.md).

Deviations from the 2002 paper (each switchable in :class:`ERRTConfig`; figures from ``bench errt`` with its
defaults — 300 static scenes, 50 replanning sequences of 60 frames, seed 0 — on the 2-core development machine;
"replanning" figures are ERRT means over the 3000 frames, the plain-RRT baseline needs 54.5 nodes there):

- **Goal connection** (``goal_connect``, ERRT only): whenever a new node is the nearest to the goal so far, the
  straight segment from it to the goal is tested and, when free, the goal is added as its child and the search
  ends — one long test per such node (~3 µs) instead of stepping on 0.1 m at a time toward a goal already in
  sight. Replanning: 29.3 → 18.5 nodes, 68 → 41 iterations, median plan time 0.27 → 0.16 ms; it is what brings
  the RRT / ERRT node ratio from 1.86 to 2.94. :class:`RRTPlanner` stays the plain goal-biased RRT of SPEC §9
  without it; given the same connection the RRT baseline would need 22.3 nodes (ratio 1.2), so most of the
  node saving over plain RRT is the connection and the rest the cache.
- **Fresh random states** (``fresh_random_states``): a cache slot that holds no waypoint (at start, or refreshed
  after a failed plan) draws a new uniform random state each time it is picked, instead of reusing the one
  random point stored there. The 100 stored points of a fresh cache are soon covered by the tree (and skipped)
  or keep pulling it to the same few spots; with fresh states a first plan is exactly a goal-biased RRT (plus the
  connection), so it cannot do worse than one. Static success ERRT − RRT with stored states (the other two
  deviations on): −0.023 on wall_goal, +0.046 on narrow_gap; with fresh states ≥ 0 in every class (0 on both,
  +0.023 on crowded_5v5, from the connection). Replanning is unaffected (18.8 → 18.5 nodes).
- **Stale cache** (``cache_stale_after``): a covered cache pick (see ``cache_covered_distance``) is skipped as
  before during the first 200 iterations, and becomes a uniform random state after that: a plan that has not
  reached the goal by then is following a cache made stale by moving robots and needs exploration. Replanning
  success 0.974 → 0.994 (iterations 47.7 → 40.8, nodes 18.4 → 18.5).

The speed work changes no result (the short-segment grid of
:class:`~playbook_agent.navigation.obstacles.Obstacles`, scalar point tests, scalar-first smoothing) or only
which of two equidistant nodes is extended (the nearest node to the goal is the tracked best node, no scan; the
best node's step toward the goal, once blocked, is not tested again). With all three deviations off, the paper's
algorithm measures 27.3 nodes, ratio 1.997, replanning success 0.974, static success ERRT − RRT −0.023
(wall_goal) and −0.070 (narrow_gap), plan time median 0.29 ms and p99 1.58 ms, against 0.62 ms and 2.50 ms
before the speed work (medians of three runs; all three on: 0.17 ms and 1.74 ms).

Example:
    >>> from playbook_agent.navigation.obstacles import Obstacles
    >>> planner = ERRTPlanner(seed=1)
    >>> wall = Obstacles.from_circles([(0.0, y) for y in (-0.2, 0.0, 0.2)], [0.12] * 3, bounds=(-1, -1, 1, 1))
    >>> result = planner.plan((-0.6, 0.0), (0.6, 0.0), wall)
    >>> result.status, result.path[0], result.path[-1]
    ('reached', (-0.6, 0.0), (0.6, 0.0))
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from playbook_agent.navigation import _kernels
from playbook_agent.navigation.obstacles import Obstacles, Rect
from playbook_agent.navigation.smoothing import shortcut_path
from sslenv import _jit
from sslenv._fast import fast_init

__all__ = ["ERRTConfig", "PlanResult", "PlanStatus", "ERRTPlanner", "RRTPlanner", "path_length"]

PlanStatus = Literal["trivial", "reached", "partial", "failed"]
Point = tuple[float, float]

_BLOCK = 64  # random draws are made in blocks of this many iterations


@dataclass(frozen=True)
class ERRTConfig:
    """ERRT parameters; the defaults are the 2002 values of SPEC §9.

    Attributes:
        max_nodes: Iteration budget per plan (each iteration tries one extension).
        cache_size: Waypoint cache slots.
        goal_probability: ``pg``, probability of targeting the goal.
        cache_probability: ``pr``, probability of targeting a random cached waypoint (0 gives plain RRT).
        step: Extension step (m).
        goal_tolerance: A node this close to the goal counts as reaching it (m).
        time_budget_s: Optional wall-clock budget per plan (s); None for the node budget only.
        cache_write_probability: Probability of writing a plan's nodes into the cache when the goal was not
            reached (otherwise one random slot is refreshed with a random point).
        cache_covered_distance: A cached waypoint whose nearest tree node is at most this far away counts as
            covered and adds no node (m). Not in the 2002 paper: without it every cached point of the last few
            paths grows its own near-duplicate node (measured: 92 → 68 mean nodes on the replanned wall scene,
            same success rate). 0 gives the paper's plain behaviour.
        goal_connect: Try the straight segment to the goal from every new node nearer the goal than all before
            it, and finish when it is free (not in the paper; see the module docstring). Forced off for
            :class:`RRTPlanner`.
        fresh_random_states: A cache slot holding no waypoint draws a fresh uniform random state whenever it is
            picked, instead of the one random point stored in it (not in the paper; see the module docstring).
        cache_stale_after: From this iteration of a plan on, a covered cache pick targets a uniform random state
            instead of being skipped; None: always skipped, the behaviour without the fallback (not in the paper;
            see the module docstring).
    """

    max_nodes: int = 400
    cache_size: int = 100
    goal_probability: float = 0.15
    cache_probability: float = 0.75
    step: float = 0.10
    goal_tolerance: float = 0.10
    time_budget_s: float | None = None
    cache_write_probability: float = 0.1
    cache_covered_distance: float = 0.05
    goal_connect: bool = True
    fresh_random_states: bool = True
    cache_stale_after: int | None = 200

    def __post_init__(self) -> None:
        if self.max_nodes < 0:
            raise ValueError(f"max_nodes must be >= 0, got {self.max_nodes}")
        if self.cache_size < 1:
            raise ValueError(f"cache_size must be >= 1, got {self.cache_size}")
        for name in ("goal_probability", "cache_probability", "cache_write_probability"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v}")
        if self.goal_probability + self.cache_probability > 1.0 + 1e-12:
            raise ValueError("goal_probability + cache_probability must be <= 1")
        if not self.step > 0:
            raise ValueError(f"step must be > 0 m, got {self.step}")
        if not self.cache_covered_distance >= 0:
            raise ValueError(f"cache_covered_distance must be >= 0 m, got {self.cache_covered_distance}")
        if self.cache_stale_after is not None and self.cache_stale_after < 0:
            raise ValueError(f"cache_stale_after must be >= 0 iterations or None, got {self.cache_stale_after}")
        if not self.goal_tolerance >= 0:
            raise ValueError(f"goal_tolerance must be >= 0 m, got {self.goal_tolerance}")
        if self.time_budget_s is not None and not self.time_budget_s >= 0:
            raise ValueError(f"time_budget_s must be >= 0 s or None, got {self.time_budget_s}")


@fast_init
@dataclass(frozen=True)
class PlanResult:
    """The outcome of one plan.

    Attributes:
        status: ``"trivial"``, ``"reached"``, ``"partial"`` or ``"failed"`` (see the module docstring).
        path: The tree path as (x, y) points (m): the start first; the goal last when reached. After an escape
            the second point is the escape point.
        smoothed: The shortcut-smoothed path, same ends (m).
        waypoint: What the robot should head for: the first point of ``smoothed`` after the start, or the start
            when there is none (m).
        goal: The goal actually planned to, after clamping and moving it out of obstacles (m).
        goal_moved: The requested goal was inside an obstacle and was moved to the nearest free point.
        goal_clamped: The requested goal was outside the bounds and was clamped into them.
        escaped: The start was inside an obstacle (or outside the bounds); the first segment leaves it.
        nodes: Tree nodes added (the root not counted).
        iterations: Iterations used (extension attempts).
        time_s: Wall-clock time of the plan (s).
    """

    status: PlanStatus
    path: tuple[Point, ...]
    smoothed: tuple[Point, ...]
    waypoint: Point
    goal: Point
    goal_moved: bool
    goal_clamped: bool
    escaped: bool
    nodes: int
    iterations: int
    time_s: float

    @property
    def reached(self) -> bool:
        """The path ends at the goal (status ``"trivial"`` or ``"reached"``)."""
        return self.status in ("trivial", "reached")

    @property
    def exact(self) -> bool:
        """OMPL's name for :attr:`reached`."""
        return self.reached


class ERRTPlanner:
    """The execution-extended RRT with a persistent waypoint cache.

    Args:
        config: Parameters (default: the 2002 values).
        seed: Seed of the planner's private random generator.

    Example:
        >>> planner = ERRTPlanner(seed=0)
        >>> planner.goal_probability = 0.2
        >>> planner.config.goal_probability
        0.2
    """

    _uses_cache = True

    def __init__(self, config: ERRTConfig | None = None, seed: int | None = None) -> None:
        self._config = self._checked(config if config is not None else ERRTConfig())
        self._seed = seed
        self._rng = np.random.default_rng(seed)
        self._cache: np.ndarray | None = None  # (cache_size, 2), filled on the first plan
        # The same slots for the search: a waypoint, or None for a slot holding a random state (fresh_random_states)
        self._cache_points: list[Point | None] = []
        self._mirror: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # see _cache_arrays
        self._last_work: tuple[Obstacles, tuple[float, ...], Obstacles] | None = None  # see _working_obstacles

    # ------------------------------------------------------------------ parameters

    def _checked(self, config: ERRTConfig) -> ERRTConfig:
        if not isinstance(config, ERRTConfig):
            raise TypeError(f"config must be an ERRTConfig, got {type(config).__name__}")
        return config

    @property
    def config(self) -> ERRTConfig:
        """The parameters; assign a new :class:`ERRTConfig` to change them."""
        return self._config

    @config.setter
    def config(self, config: ERRTConfig) -> None:
        config = self._checked(config)
        if self._cache is not None and (
            config.cache_size != self._cache.shape[0] or config.fresh_random_states != self._config.fresh_random_states
        ):
            self._cache = None
        self._config = config

    @property
    def goal_probability(self) -> float:
        """``pg``."""
        return self._config.goal_probability

    @goal_probability.setter
    def goal_probability(self, value: float) -> None:
        self.config = replace(self._config, goal_probability=float(value))

    @property
    def cache_probability(self) -> float:
        """``pr``."""
        return self._config.cache_probability

    @cache_probability.setter
    def cache_probability(self, value: float) -> None:
        self.config = replace(self._config, cache_probability=float(value))

    @property
    def cache(self) -> np.ndarray | None:
        """A copy of the waypoint cache, shape (cache_size, 2) (m); None before the first plan."""
        if self._cache is None:
            return None
        out = self._cache.copy()  # the random states, overwritten by the waypoints written since
        for k, q in enumerate(self._cache_points):
            if q is not None:
                out[k] = q
        return out

    def reset(self, seed: int | None = None) -> None:
        """Clear the cache; reseed the generator when a seed is given."""
        self._cache = None
        if seed is not None:
            self._seed = seed
            self._rng = np.random.default_rng(seed)

    # ------------------------------------------------------------------ planning

    def plan(
        self,
        start: Sequence[float],
        goal: Sequence[float],
        obstacles: Obstacles,
        bounds: Rect | None = None,
        max_nodes: int | None = None,
    ) -> PlanResult:
        """Plan from ``start`` to ``goal`` among ``obstacles``.

        Args:
            start: Robot position (m); it may be inside an obstacle, then it is escaped first.
            goal: Target (m); moved to the nearest free point if inside an obstacle, clamped into the bounds.
            obstacles: The obstacles.
            bounds: Sampling and validity rectangle ``(xmin, ymin, xmax, ymax)`` (m); intersected with the
                obstacles' bounds. Default: the obstacles' bounds.
            max_nodes: This plan's iteration budget instead of the configuration's (e.g. a smaller one while
                the goal stays unreachable); None: ``config.max_nodes``.

        Returns:
            The :class:`PlanResult`.

        Raises:
            ValueError: when neither ``bounds`` nor ``obstacles.bounds`` is given, or they do not overlap.
        """
        t0 = time.perf_counter()
        cfg = self._config
        work = self._working_obstacles(obstacles, bounds)
        box = work.effective_bounds
        assert box is not None
        if self._cache is None:
            self._init_cache(box)

        sx, sy = float(start[0]), float(start[1])
        gx0, gy0 = float(goal[0]), float(goal[1])
        gx, gy = work.clamp_to_bounds((gx0, gy0))
        goal_clamped = (gx, gy) != (gx0, gy0)
        goal_moved = False
        if not work.point_free((gx, gy)):
            gx, gy = work.nearest_free_point((gx, gy))
            goal_moved = True
        prefix: list[Point] = []
        escaped = False
        rx, ry = sx, sy
        if not work.point_free((sx, sy)):
            rx, ry = work.nearest_free_point((sx, sy))
            prefix = [(sx, sy)]
            escaped = True
        root = (rx, ry)
        goal_pt = (gx, gy)

        if work._segment_free_xy(rx, ry, gx, gy):
            tree_path = [root] if root == goal_pt else [root, goal_pt]
            return self._finish(
                "trivial", prefix, tree_path, work, goal_pt, goal_moved, goal_clamped, escaped, 0, 0, t0, box
            )
        budget = cfg.max_nodes if max_nodes is None else int(max_nodes)
        if budget < 0:
            raise ValueError(f"max_nodes must be >= 0 or None, got {max_nodes!r}")
        if budget == 0:
            return self._finish(
                "failed", prefix, [root], work, goal_pt, goal_moved, goal_clamped, escaped, 0, 0, t0, box
            )
        status, tree_path, nodes, iterations = self._grow(root, goal_pt, work, box, t0, budget)
        return self._finish(
            status, prefix, tree_path, work, goal_pt, goal_moved, goal_clamped, escaped, nodes, iterations, t0, box
        )

    def _working_obstacles(self, obstacles: Obstacles, bounds: Rect | None) -> Obstacles:
        if bounds is None:
            if obstacles.bounds is None:
                raise ValueError("plan needs bounds: pass bounds= or give the obstacles bounds")
            return obstacles
        key = tuple(float(v) for v in bounds)
        last = self._last_work
        if last is not None and last[0] is obstacles and last[1] == key:
            return last[2]  # the same (immutable) obstacles and bounds as the last plan: reuse it (and its grid)
        work = self._with_bounds(obstacles, key)  # type: ignore[arg-type]
        self._last_work = (obstacles, key, work)
        return work

    @staticmethod
    def _with_bounds(obstacles: Obstacles, b: Rect) -> Obstacles:
        if obstacles.bounds is not None and obstacles.bounds != b:
            o = obstacles.bounds
            b = (max(b[0], o[0]), max(b[1], o[1]), min(b[2], o[2]), min(b[3], o[3]))
            if b[0] > b[2] or b[1] > b[3]:
                raise ValueError("bounds and obstacles.bounds do not overlap")
        return obstacles if obstacles.bounds == b else obstacles.with_bounds(b)  # type: ignore[arg-type]

    def _init_cache(self, box: Rect) -> None:
        self._mirror = None
        self._cache = self._random_points(self._config.cache_size, box)
        if self._config.fresh_random_states:
            self._cache_points = [None] * self._config.cache_size
        else:
            self._cache_points = [(float(x), float(y)) for x, y in self._cache.tolist()]

    def _random_points(self, n: int, box: Rect) -> np.ndarray:
        u = self._rng.random((n, 2))
        return np.column_stack([box[0] + u[:, 0] * (box[2] - box[0]), box[1] + u[:, 1] * (box[3] - box[1])])

    def _grow(
        self, root: Point, goal: Point, work: Obstacles, box: Rect, t0: float, n_max: int
    ) -> tuple[PlanStatus, list[Point], int, int]:
        if _jit.JIT:
            return self._grow_compiled(root, goal, work, box, t0, n_max)
        return self._grow_python(root, goal, work, box, t0, n_max)

    def _grow_compiled(
        self, root: Point, goal: Point, work: Obstacles, box: Rect, t0: float, n_max: int
    ) -> tuple[PlanStatus, list[Point], int, int]:
        """:meth:`_grow_python` with its loop compiled (:func:`~playbook_agent.navigation._kernels.grow_block`),
        one block of random draws per call: the same tree, draw for draw. A time budget is checked between
        blocks of 64 iterations instead of every iteration."""
        cfg = self._config
        pg = cfg.goal_probability
        pr = cfg.cache_probability if self._uses_cache else 0.0
        n_cache = len(self._cache_points)
        stale_after = n_max if cfg.cache_stale_after is None else cfg.cache_stale_after
        params = np.array(
            [
                pg,
                pg + pr,
                n_cache / pr if pr > 0.0 else 0.0,
                cfg.cache_covered_distance,
                cfg.step,
                cfg.goal_tolerance * cfg.goal_tolerance,
                1.0 if cfg.goal_connect else 0.0,
                stale_after,
                box[0],
                box[1],
                box[2] - box[0],
                box[3] - box[1],
            ]
        )
        cache_x, cache_y, cache_ok = self._cache_arrays()
        bounds, circles, boxes = work._kernel_arrays()
        gx, gy = goal
        zx = np.empty(n_max + 2)
        zy = np.empty(n_max + 2)
        parent = np.full(n_max + 2, -1, dtype=np.int64)
        zx[0], zy[0] = root
        n, best, goal_blocked, reached, it = 1, 0, -1, -1, 0
        best_d2 = (root[0] - gx) * (root[0] - gx) + (root[1] - gy) * (root[1] - gy)
        budget = cfg.time_budget_s
        perf = time.perf_counter
        rng = self._rng
        while it < n_max and reached < 0:
            if budget is not None and perf() - t0 >= budget:
                break
            draws = rng.random((_BLOCK, 3))
            it, n, best, best_d2, goal_blocked, reached = _kernels.grow_block(
                draws, it, n_max, zx, zy, parent, n, best, best_d2, goal_blocked, gx, gy, params,
                cache_x, cache_y, cache_ok, bounds, circles, boxes,
            )  # fmt: skip
        status, chain = _tree_path(zx.tolist(), zy.tolist(), parent.tolist(), reached, best, goal)
        return status, chain, n - 1, it

    def _cache_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The search's cache slots as arrays for the compiled loop: x, y and whether the slot holds a point
        (made from :attr:`_cache_points` once, then kept in step by :meth:`_set_slot`)."""
        if self._mirror is None:
            pts = self._cache_points
            ok = np.array([q is not None for q in pts], dtype=np.bool_)
            xy = np.array([q if q is not None else (0.0, 0.0) for q in pts], dtype=float).reshape(-1, 2)
            self._mirror = (np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]), ok)
        return self._mirror

    def _set_slot(self, k: int, q: Point | None) -> None:
        """Cache slot ``k`` now holds waypoint ``q`` (None: a random state)."""
        self._cache_points[k] = q
        if self._mirror is not None:
            xs, ys, ok = self._mirror
            if q is None:
                ok[k] = False
            else:
                xs[k], ys[k], ok[k] = q[0], q[1], True

    def _grow_python(
        self, root: Point, goal: Point, work: Obstacles, box: Rect, t0: float, n_max: int
    ) -> tuple[PlanStatus, list[Point], int, int]:
        """The tree search in Python: the reference for the compiled loop, used without numba."""
        cfg = self._config
        step = cfg.step
        tol2 = cfg.goal_tolerance * cfg.goal_tolerance
        pg = cfg.goal_probability
        pr = cfg.cache_probability if self._uses_cache else 0.0
        pgr = pg + pr
        covered = cfg.cache_covered_distance
        connect = cfg.goal_connect
        stale_after = n_max if cfg.cache_stale_after is None else cfg.cache_stale_after
        budget = cfg.time_budget_s
        cache = self._cache_points
        n_cache = len(cache)
        slot_scale = n_cache / pr if pr > 0.0 else 0.0
        x0, y0 = box[0], box[1]
        wx, wy = box[2] - box[0], box[3] - box[1]
        gx, gy = goal
        seg_free = work._segment_free_xy
        perf = time.perf_counter
        sqrt = math.sqrt

        zx = np.empty(n_max + 2)  # tree nodes' x and y, for the nearest-node scan
        zy = np.empty(n_max + 2)
        xs = [0.0] * (n_max + 2)
        ys = [0.0] * (n_max + 2)
        parent = [-1] * (n_max + 2)
        zx[0], zy[0] = root
        xs[0], ys[0] = root
        n = 1
        best = 0
        best_d2 = (root[0] - gx) * (root[0] - gx) + (root[1] - gy) * (root[1] - gy)
        goal_blocked = -1  # the best node whose step toward the goal was found blocked (it stays blocked)
        reached = -1
        draws: list[list[float]] = []
        it = 0
        while it < n_max:
            if budget is not None and perf() - t0 >= budget:
                break
            k = it % _BLOCK
            if k == 0:
                draws = self._rng.random((_BLOCK, 3)).tolist()
            c, u, v = draws[k]
            it += 1
            if c < pg:
                # The node nearest the goal is the best node, tracked already: no scan.
                if best == goal_blocked:
                    continue
                i = best
                tx, ty = gx, gy
                d = sqrt(best_d2)
            else:
                near = 0.0
                if c < pgr:
                    slot = int((c - pg) * slot_scale)
                    q = cache[slot if slot < n_cache else n_cache - 1]
                else:
                    q = None
                if q is None:  # a uniform random state (also for a cache slot that holds no waypoint)
                    tx, ty = x0 + u * wx, y0 + v * wy
                else:
                    tx, ty = q
                    near = covered
                ex = zx[:n] - tx
                ey = zy[:n] - ty
                d2 = ex * ex + ey * ey
                i = int(d2.argmin())
                d = sqrt(float(d2[i]))
                if d <= near and it > stale_after:
                    tx, ty = x0 + u * wx, y0 + v * wy
                    ex = zx[:n] - tx
                    ey = zy[:n] - ty
                    d2 = ex * ex + ey * ey
                    i = int(d2.argmin())
                    d = sqrt(float(d2[i]))
                elif d <= near:
                    continue
                if d == 0.0:
                    continue
            px, py = xs[i], ys[i]
            if d > step:
                s = step / d
                nx, ny = px + (tx - px) * s, py + (ty - py) * s
            else:
                nx, ny = tx, ty
            if not seg_free(px, py, nx, ny):
                if c < pg:
                    goal_blocked = i
                continue
            zx[n] = nx
            zy[n] = ny
            xs[n], ys[n] = nx, ny
            parent[n] = i
            n += 1
            d2 = (nx - gx) * (nx - gx) + (ny - gy) * (ny - gy)
            is_best = d2 < best_d2
            if is_best:
                best, best_d2 = n - 1, d2
                if d2 == 0.0:
                    reached = n - 1
                    break
            if (d2 <= tol2 or (connect and is_best)) and seg_free(nx, ny, gx, gy):
                zx[n] = gx
                zy[n] = gy
                xs[n], ys[n] = gx, gy
                parent[n] = n - 1
                n += 1
                reached = n - 1
                break
        status, chain = _tree_path(xs, ys, parent, reached, best, goal)
        return status, chain, n - 1, it

    def _finish(
        self,
        status: PlanStatus,
        prefix: list[Point],
        tree_path: list[Point],
        work: Obstacles,
        goal: Point,
        goal_moved: bool,
        goal_clamped: bool,
        escaped: bool,
        nodes: int,
        iterations: int,
        t0: float,
        box: Rect,
    ) -> PlanResult:
        smooth = shortcut_path(tree_path, work) if len(tree_path) > 2 else list(tree_path)
        path = tuple(prefix + tree_path)
        smoothed = tuple(prefix + smooth)
        waypoint = smoothed[1] if len(smoothed) > 1 else smoothed[0]
        if self._uses_cache:
            self._update_cache(status, tree_path, box)
        return PlanResult(
            status=status,
            path=path,
            smoothed=smoothed,
            waypoint=waypoint,
            goal=goal,
            goal_moved=goal_moved,
            goal_clamped=goal_clamped,
            escaped=escaped,
            nodes=nodes,
            iterations=iterations,
            time_s=time.perf_counter() - t0,
        )

    def _update_cache(self, status: PlanStatus, tree_path: list[Point], box: Rect) -> None:
        cache = self._cache
        assert cache is not None
        points = tree_path[1:]  # the start is where the robot already is
        reached = status in ("trivial", "reached")
        rng, n = self._rng, cache.shape[0]
        # uniform slots as floor(u * n) of uniform doubles: Generator.integers costs ten times as much per call
        # for the few numbers drawn here, and every plan (most of them trivial) draws
        if points and (reached or rng.random() < self._config.cache_write_probability):
            for u, q in zip(rng.random(len(points)).tolist(), points):
                self._set_slot(min(int(u * n), n - 1), q)
        else:
            w, u, v = rng.random(3).tolist()
            k = min(int(w * n), n - 1)
            q = (box[0] + u * (box[2] - box[0]), box[1] + v * (box[3] - box[1]))
            cache[k] = q  # the array holds the slots' random states, the list what the search uses
            self._set_slot(k, None if self._config.fresh_random_states else q)


def _tree_path(
    xs: list[float], ys: list[float], parent: list[int], reached: int, best: int, goal: Point
) -> tuple[PlanStatus, list[Point]]:
    """The status and the tree path from the root to the goal node (``reached`` ≥ 0) or to the node nearest
    the goal (``best``)."""
    chain = []
    j = reached if reached >= 0 else best
    while j >= 0:
        chain.append((xs[j], ys[j]))
        j = parent[j]
    chain.reverse()
    if reached >= 0:
        chain[-1] = goal  # exact
        return "reached", chain
    return ("partial" if len(chain) > 1 else "failed"), chain


class RRTPlanner(ERRTPlanner):
    """Plain goal-biased RRT, the baseline (SPEC §9): ERRT's code path with the cache disabled (``pr = 0``) and
    no goal connection (SPEC §9: "no cache, goal bias only").

    Args:
        config: Parameters; ``cache_probability`` is forced to 0 and ``goal_connect`` to False.
        seed: Seed of the planner's private random generator.
    """

    _uses_cache = False

    def _checked(self, config: ERRTConfig) -> ERRTConfig:
        config = super()._checked(config)
        if config.cache_probability == 0.0 and not config.goal_connect:
            return config
        return replace(config, cache_probability=0.0, goal_connect=False)


def path_length(path: Sequence[Sequence[float]]) -> float:
    """Length of a polyline (m)."""
    return float(sum(math.dist(a, b) for a, b in zip(path[:-1], path[1:])))
