"""Regions of the field and the best point in one by random sampling with hysteresis (SPEC §11–12).

The play language's regions are a circle ``{ C <coord> r }`` and a rectangle ``{ R <coord> <coord> w }``
(given in mm there; here everything is metres in the team frame, own goal at −x). :class:`Circle` and
:class:`Rect` (any orientation: from two corners, or from a centre line and a width) sample uniformly by
area from a generator passed in, so the randomness flows from the seed.

:func:`best_point` is what ``position_for_pass``, ``position_for_rebound`` and friends use: score random
samples, add the previous choice with a bonus (``hysteresis``, in score units) so the choice does not
flicker between equally good points from frame to frame, return the best.

Measured (``timeit``, best of 5, CPython 3.11, one core of the development machine): :meth:`Circle.sample`
/ :meth:`Rect.sample` of 32 points 6.8 / 8.4 µs, :meth:`Circle.contains` 0.1 µs; :func:`best_point` with 32
samples and a trivial score 20 µs (``vectorized=True``: 17 µs), i.e. about 13 µs of overhead plus the score
function's calls (scored by :func:`~playbook_agent.evaluation.aim.shot_aim`: 320 µs).

Example:
    >>> rng = np.random.default_rng(0)
    >>> best = best_point(Circle((1.0, 0.5), 0.3), lambda x, y: -abs(y), rng, n_samples=64)
    >>> abs(best.point[1] - 0.5) < 0.3 and best.score <= 0.0
    True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from playbook_agent.evaluation import _checks
from sslenv._fast import fast_init

__all__ = ["Circle", "Rect", "Region", "BestPoint", "best_point"]

Point = Sequence[float]


@dataclass(frozen=True, slots=True)
class Circle:
    """A disc.

    Attributes:
        center: Centre (m, team frame).
        radius: Radius (m, >= 0).
    """

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _checks.point("Circle.center", self.center))
        object.__setattr__(self, "radius", _checks.non_negative("Circle.radius", self.radius, "m"))

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform over the disc's area, shape ``(n, 2)`` (m)."""
        n = _count(n)
        r = self.radius * np.sqrt(rng.random(n))
        a = rng.random(n) * (2.0 * math.pi)
        out = np.empty((n, 2))
        out[:, 0] = self.center[0] + r * np.cos(a)
        out[:, 1] = self.center[1] + r * np.sin(a)
        return out

    def contains(self, point: Point) -> bool:
        """True when ``point`` (m) lies in the disc (its edge included)."""
        x, y = point
        return math.hypot(x - self.center[0], y - self.center[1]) <= self.radius + 1e-12

    def clamp(self, point: Point) -> tuple[float, float]:
        """The point of the disc nearest to ``point`` (m)."""
        x, y = point
        dx, dy = x - self.center[0], y - self.center[1]
        d = math.hypot(dx, dy)
        if d <= self.radius:
            return (float(x), float(y))
        k = self.radius / d
        return (self.center[0] + dx * k, self.center[1] + dy * k)


@dataclass(frozen=True, slots=True)
class Rect:
    """A rectangle, possibly turned.

    Attributes:
        center: Centre (m, team frame).
        half_extents: Half the size along the rectangle's own axes ``(along, across)`` (m, >= 0).
        angle: Direction of the rectangle's first axis (rad, counter-clockwise from +x); 0 is axis-aligned.
    """

    center: tuple[float, float]
    half_extents: tuple[float, float]
    angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _checks.point("Rect.center", self.center))
        hx, hy = _checks.point("Rect.half_extents", self.half_extents)
        if hx < 0 or hy < 0:
            raise ValueError(f"Rect.half_extents must be >= 0 m, got {self.half_extents!r}")
        object.__setattr__(self, "half_extents", (hx, hy))
        object.__setattr__(self, "angle", _checks.finite("Rect.angle", self.angle))

    @classmethod
    def from_corners(cls, corner_a: Point, corner_b: Point) -> Rect:
        """The axis-aligned rectangle with opposite corners ``corner_a`` and ``corner_b`` (m)."""
        ax, ay = _checks.point("corner_a", corner_a)
        bx, by = _checks.point("corner_b", corner_b)
        return cls((0.5 * (ax + bx), 0.5 * (ay + by)), (0.5 * abs(bx - ax), 0.5 * abs(by - ay)))

    @classmethod
    def from_line(cls, start: Point, end: Point, width: float) -> Rect:
        """The rectangle around the segment ``start–end`` (m), ``width`` m across it (the play language's
        ``{ R c1 c2 w }``)."""
        ax, ay = _checks.point("start", start)
        bx, by = _checks.point("end", end)
        width = _checks.non_negative("width", width, "m")
        length = math.hypot(bx - ax, by - ay)
        angle = math.atan2(by - ay, bx - ax) if length > 0 else 0.0
        return cls((0.5 * (ax + bx), 0.5 * (ay + by)), (0.5 * length, 0.5 * width), angle)

    def _local(self, x: float, y: float) -> tuple[float, float]:
        c, s = math.cos(self.angle), math.sin(self.angle)
        dx, dy = x - self.center[0], y - self.center[1]
        return (c * dx + s * dy, -s * dx + c * dy)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform over the rectangle, shape ``(n, 2)`` (m)."""
        n = _count(n)
        hx, hy = self.half_extents
        u = (rng.random(n) * 2.0 - 1.0) * hx
        v = (rng.random(n) * 2.0 - 1.0) * hy
        c, s = math.cos(self.angle), math.sin(self.angle)
        out = np.empty((n, 2))
        out[:, 0] = self.center[0] + c * u - s * v
        out[:, 1] = self.center[1] + s * u + c * v
        return out

    def contains(self, point: Point) -> bool:
        """True when ``point`` (m) lies in the rectangle (its edge included)."""
        u, v = self._local(float(point[0]), float(point[1]))
        return abs(u) <= self.half_extents[0] + 1e-12 and abs(v) <= self.half_extents[1] + 1e-12

    def clamp(self, point: Point) -> tuple[float, float]:
        """The point of the rectangle nearest to ``point`` (m)."""
        u, v = self._local(float(point[0]), float(point[1]))
        hx, hy = self.half_extents
        u, v = min(hx, max(-hx, u)), min(hy, max(-hy, v))
        c, s = math.cos(self.angle), math.sin(self.angle)
        return (self.center[0] + c * u - s * v, self.center[1] + s * u + c * v)


Region = Circle | Rect


def _count(n: int) -> int:
    if not (isinstance(n, (int, np.integer)) and n >= 0):
        raise ValueError(f"the number of samples must be an int >= 0, got {n!r}")
    return int(n)


@fast_init
@dataclass(frozen=True, slots=True)
class BestPoint:
    """The chosen point of a region.

    Attributes:
        point: The point (m, team frame).
        score: Its score as the score function gave it (without the hysteresis bonus).
        kept_previous: True when the previous point was kept.
    """

    point: tuple[float, float]
    score: float
    kept_previous: bool


def best_point(
    region: Region,
    score_fn: Callable[[float, float], float] | Callable[[np.ndarray], np.ndarray],
    rng: np.random.Generator,
    n_samples: int = 32,
    previous: Point | None = None,
    hysteresis: float = 0.05,
    *,
    vectorized: bool = False,
) -> BestPoint:
    """The best of ``n_samples`` random points of ``region`` (and the previous choice), by ``score_fn``.

    Args:
        region: Where to look.
        score_fn: Higher is better. ``(x, y) -> float``, or with ``vectorized=True`` an ``(n, 2)`` array of
            points -> ``(n,)`` scores. Non-finite scores never win.
        rng: The generator the samples come from (seeded by the caller).
        n_samples: Random samples (>= 1 unless ``previous`` is given).
        previous: The previous choice (m), or None. It competes with ``hysteresis`` added to its score, if it
            still lies in the region (a region that moved makes it a candidate no more).
        hysteresis: Bonus of the previous choice (score units, >= 0).
        vectorized: Call ``score_fn`` once on all candidates.

    Returns:
        The :class:`BestPoint`. If every score is non-finite, the region's first candidate with score
        ``-inf``.

    Raises:
        ValueError: for a negative bonus, a bad sample count, a non-finite previous point, or nothing to
            score.
    """
    n = _count(n_samples)
    hysteresis = _checks.non_negative("hysteresis", hysteresis)
    prev: tuple[float, float] | None = None
    if previous is not None:
        prev = _checks.point("previous", previous)
        if not region.contains(prev):
            prev = None
    if n == 0 and prev is None:
        raise ValueError("nothing to score: n_samples is 0 and there is no previous point in the region")
    candidates = region.sample(rng, n)
    if prev is not None:
        candidates = np.vstack([candidates, np.asarray(prev)[None, :]])
    if vectorized:
        scores = np.asarray(score_fn(candidates), dtype=float).reshape(-1)  # type: ignore[call-arg]
        if scores.shape[0] != candidates.shape[0]:
            raise ValueError(f"a vectorized score_fn must return {candidates.shape[0]} scores, got {scores.shape}")
    else:
        scores = np.array([float(score_fn(x, y)) for x, y in candidates.tolist()])  # type: ignore[call-arg]
    raw = scores.copy()
    scores[~np.isfinite(scores)] = -np.inf
    if prev is not None:
        scores[-1] += hysteresis
    i = int(np.argmax(scores))
    x, y = candidates[i].tolist()
    score = float(raw[i]) if np.isfinite(scores[i]) else -math.inf
    return BestPoint((x, y), score, prev is not None and i == candidates.shape[0] - 1)
