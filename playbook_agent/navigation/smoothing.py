"""Post-planning path smoothing (SPEC §9): the 2002 greedy waypoint and full shortcut smoothing.

Both only ever replace a run of path segments by one straight segment that
:meth:`~playbook_agent.navigation.obstacles.Obstacles.segments_free` accepts, and each visibility question is
asked for all later nodes at once (one batched call per smoothed segment).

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


def farthest_visible(path: np.ndarray, i: int, obstacles: Obstacles) -> int:
    """The largest index ``j > i`` such that the straight segment ``path[i] → path[j]`` is free.

    Falls back to ``i + 1`` when no later node is visible (the original segment is kept as it is).

    Args:
        path: Nodes, shape (N, 2) (m).
        i: Index of the node to look from (``i < N − 1``).
        obstacles: The obstacles.
    """
    later = path[i + 1 :]
    free = obstacles.segments_free(path[i], later)
    hits = np.flatnonzero(free)
    return i + 1 + int(hits[-1]) if hits.size else i + 1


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
    keep = [0]
    i = 0
    while i < n - 1:
        i = farthest_visible(p, i, obstacles)
        keep.append(i)
    out: list[Point] = []
    for k in keep:
        q = (float(p[k, 0]), float(p[k, 1]))
        if not out or out[-1] != q:
            out.append(q)
    return out
