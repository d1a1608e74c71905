"""Post-planning path smoothing (SPEC §9): the 2002 greedy waypoint and full shortcut smoothing.

Both only ever replace a run of path segments by one straight segment that
:meth:`~playbook_agent.navigation.obstacles.Obstacles.segment_free` accepts (and
:meth:`~playbook_agent.navigation.obstacles.Obstacles.segments_free`, the same arithmetic batched). Each visibility
question "which later node is the farthest one visible" is asked with scalar tests from the far end first and in
one batched call for the rest (:func:`farthest_visible`). A batched NumPy call costs 60–80 µs on the development
machine whatever its size, a scalar test 1–3 µs, and the answer is usually among the last few nodes: on the
replanning benchmark smoothing took 196 µs per plan (34 % of the plan time) with one batched call per kept node,
and takes 27 µs with the 2002 planner's tree paths and 14 µs with goal connection (``_SCALAR_TRIES`` = 24 was
the best of 8, 16, 24, 40 and unlimited; the cap bounds the cost on long zig-zag paths).

Example:
    >>> from playbook_agent.navigation.obstacles import Obstacles
    >>> obs = Obstacles.from_circles([(0.5, 0.0)], [0.1])
    >>> path = [(0.0, 0.0), (0.5, 0.2), (1.0, 0.0), (1.5, 0.0)]
    >>> shortcut_path(path, obs)
    [(0.0, 0.0), (0.5, 0.2), (1.5, 0.0)]
    >>> greedy_waypoint(path, obs)
    1
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from playbook_agent.navigation.obstacles import Obstacles

__all__ = ["farthest_visible", "greedy_waypoint", "shortcut_path"]

Point = tuple[float, float]


_SCALAR_TRIES = 24  # farthest_visible: scalar tests from the far end before one batched test of the rest


def farthest_visible(path: np.ndarray, i: int, obstacles: Obstacles) -> int:
    """The largest index ``j > i`` such that the straight segment ``path[i] → path[j]`` is free.

    Falls back to ``i + 1`` when no later node is visible (the original segment is kept as it is).

    The last ``_SCALAR_TRIES`` candidates are tried one by one from the far end with the scalar test (1–3 µs
    each, and usually one of them is visible), the rest, if none is, in one batched call (60–80 µs whatever
    its size). Both tests are the same arithmetic, so the answer is the same as testing all at once.

    Args:
        path: Nodes, shape (N, 2) (m).
        i: Index of the node to look from (``i < N − 1``).
        obstacles: The obstacles.
    """
    pts = path.tolist()
    j = _farthest_visible(pts, i, obstacles)
    if j >= 0:
        return j
    stop = -j
    free = obstacles.segments_free(path[i], path[i + 1 : stop])
    hits = np.flatnonzero(free)
    return i + 1 + int(hits[-1]) if hits.size else i + 1


def _farthest_visible(pts: list[list[float]], i: int, obstacles: Obstacles) -> int:
    """The scalar part of :func:`farthest_visible`: the index found, or ``-stop`` when the candidates below
    ``stop`` (``i + 1 ≤ j < stop``) remain to be tested in a batch."""
    n = len(pts)
    ax, ay = pts[i]
    seg_free = obstacles._segment_free_xy
    stop = max(i + 1, n - 1 - _SCALAR_TRIES)
    for j in range(n - 1, stop - 1, -1):
        q = pts[j]
        if seg_free(ax, ay, q[0], q[1]):
            return j
    return i + 1 if stop == i + 1 else -stop


def greedy_waypoint(path: Sequence[Sequence[float]], obstacles: Obstacles) -> int:
    """The 2002 waypoint: walking back from the end of the path (the node nearest the goal), the index of the
    first node visible from the start in a straight line.

    Args:
        path: Nodes, start first (m).
        obstacles: The obstacles.

    Returns:
        The waypoint's index into ``path`` (0 for a one-node path).
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    return 0 if p.shape[0] < 2 else farthest_visible(p, 0, obstacles)


def shortcut_path(path: Sequence[Sequence[float]], obstacles: Obstacles) -> list[Point]:
    """Full-path shortcut smoothing: from each kept node jump to the farthest later node it sees.

    Greedy from the start, so the first kept node after the start is :func:`greedy_waypoint`'s. The ends are
    kept exactly; consecutive duplicate nodes are dropped.

    Args:
        path: Nodes, start first (m).
        obstacles: The obstacles.

    Returns:
        The smoothed path as (x, y) tuples (m).
    """
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    n = p.shape[0]
    if n == 0:
        return []
    pts = p.tolist()
    keep = [0]
    i = 0
    while i < n - 1:
        j = _farthest_visible(pts, i, obstacles)
        if j < 0:
            free = obstacles.segments_free(p[i], p[i + 1 : -j])
            hits = np.flatnonzero(free)
            j = i + 1 + int(hits[-1]) if hits.size else i + 1
        i = j
        keep.append(i)
    out: list[Point] = []
    for k in keep:
        q = (pts[k][0], pts[k][1])
        if not out or out[-1] != q:
            out.append(q)
    return out
