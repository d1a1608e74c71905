"""Building blocks of the opponent model: exponential forgetting without touching every bin, the field grid,
and quantiles of binned data.

Decay without per-frame work
    A histogram that forgets with half-life ``h`` multiplies every bin by ``0.5 ** (dt / h)`` each frame. To
    avoid touching whole grids every frame, :class:`DecayClock` keeps a growing *gain* ``g = 2 ** (t / h)``
    (``t`` since the last renormalisation): a sample of weight ``w`` is stored as ``w · g``, and a stored value
    ``s`` means ``s / g`` now. Old samples thus weigh ``0.5 ** (age / h)`` relative to new ones, the same as
    multiplying every bin every frame. When the gain passes 1e30 the owner rescales its arrays by ``1 / g``
    once and the gain restarts at 1 (every ~100 half-lives).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sslenv.field import FieldGeometry

__all__ = ["DecayClock", "FieldGrid", "histogram_quantile", "histogram_mean"]

_RESCALE_AT = 1e30


class DecayClock:
    """The gain of exponentially forgetting accumulators (see the module docstring).

    Args:
        half_life_s: Half-life of the evidence (s); None or ``inf`` never forgets.
    """

    def __init__(self, half_life_s: float | None) -> None:
        if half_life_s is not None and not (half_life_s > 0):
            raise ValueError(f"half_life_s must be > 0 s or None, got {half_life_s!r}")
        self.half_life_s = None if half_life_s is None or math.isinf(half_life_s) else float(half_life_s)
        self.gain = 1.0

    def advance(self, dt: float) -> bool:
        """Let ``dt`` seconds pass. Returns True when the owner must rescale its arrays by ``1 / gain`` now
        (then call :meth:`rescaled`)."""
        if self.half_life_s is None or dt <= 0.0:
            return False
        self.gain *= 2.0 ** (dt / self.half_life_s)
        return self.gain > _RESCALE_AT

    def rescaled(self) -> None:
        """The owner divided its stored values by :attr:`gain`: restart at 1."""
        self.gain = 1.0

    @property
    def scale(self) -> float:
        """Factor from stored values to current weights (``1 / gain``)."""
        return 1.0 / self.gain


@dataclass(frozen=True)
class FieldGrid:
    """Square cells over the whole floor inside the boundary walls (team frame, centred on the field).

    Attributes:
        cell: Cell side (m).
        nx: Cells along x.
        ny: Cells along y.
        x0: x of the grid's low edge (m).
        y0: y of the grid's low edge (m).
    """

    cell: float
    nx: int
    ny: int
    x0: float
    y0: float

    @classmethod
    def for_field(cls, field: FieldGeometry, cell: float = 0.1) -> FieldGrid:
        """The grid covering ``field`` up to its boundary walls with ``cell``-sized cells (m)."""
        if not (cell > 0 and math.isfinite(cell)):
            raise ValueError(f"cell must be > 0 m, got {cell!r}")
        nx = max(1, math.ceil(2 * field.boundary_half_length / cell - 1e-9))
        ny = max(1, math.ceil(2 * field.boundary_half_width / cell - 1e-9))
        return cls(float(cell), nx, ny, -nx * cell / 2, -ny * cell / 2)

    def index(self, x: float, y: float) -> tuple[int, int]:
        """The cell of a point (m); points outside go to the nearest edge cell."""
        ix = int((x - self.x0) / self.cell)
        iy = int((y - self.y0) / self.cell)
        return min(max(ix, 0), self.nx - 1), min(max(iy, 0), self.ny - 1)

    def centre(self, ix: int, iy: int) -> tuple[float, float]:
        """Centre of cell (ix, iy) (m)."""
        return self.x0 + (ix + 0.5) * self.cell, self.y0 + (iy + 0.5) * self.cell

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates, each of shape (nx, ny) (m)."""
        xs = self.x0 + (np.arange(self.nx) + 0.5) * self.cell
        ys = self.y0 + (np.arange(self.ny) + 0.5) * self.cell
        return np.meshgrid(xs, ys, indexing="ij")

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the grid (m)."""
        return self.x0, self.x0 + self.nx * self.cell, self.y0, self.y0 + self.ny * self.cell


def histogram_quantile(weights: np.ndarray, edges: np.ndarray, q: float, floor: float | None = None) -> float:
    """The ``q`` quantile of binned data, interpolated linearly within the bin it falls in.

    Args:
        weights: Bin weights (any non-negative unit), shape (n,).
        edges: Bin edges, shape (n + 1,).
        q: Quantile in [0, 1].
        floor: Only data above this value count (the bin holding it is cut in proportion).

    Returns:
        The quantile (the edges' unit), or NaN when no weight is left.
    """
    w = np.asarray(weights, dtype=float)
    e = np.asarray(edges, dtype=float)
    if floor is not None and floor > e[0]:
        w = w.copy()
        k = int(np.searchsorted(e, floor, side="right")) - 1
        if k >= len(w):
            return math.nan
        w[:k] = 0.0
        if k >= 0:
            w[k] *= max(0.0, (e[k + 1] - floor) / (e[k + 1] - e[k]))
    total = float(w.sum())
    if not total > 0:
        return math.nan
    c = np.cumsum(w)
    target = min(max(q, 0.0), 1.0) * total
    k = int(np.searchsorted(c, target, side="left"))
    k = min(k, len(w) - 1)
    before = c[k - 1] if k > 0 else 0.0
    frac = 0.0 if w[k] <= 0 else (target - before) / w[k]
    lo = e[k]
    if floor is not None and floor > lo:
        lo = floor
    return float(lo + min(max(frac, 0.0), 1.0) * (e[k + 1] - lo))


def histogram_mean(weights: np.ndarray, edges: np.ndarray) -> float:
    """Weighted mean of binned data at the bin centres, NaN when empty."""
    w = np.asarray(weights, dtype=float)
    total = float(w.sum())
    if not total > 0:
        return math.nan
    e = np.asarray(edges, dtype=float)
    return float((w * (e[:-1] + e[1:]) / 2).sum() / total)
