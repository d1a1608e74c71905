"""Argument checks shared by the evaluation modules: clear ``ValueError`` messages, cheap on the hot path."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["finite", "positive", "non_negative", "point", "points"]


def finite(name: str, value: float) -> float:
    """``value`` as a float; ``ValueError`` unless it is a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return x


def positive(name: str, value: float, unit: str = "") -> float:
    """``value`` as a float; ``ValueError`` unless it is finite and > 0."""
    x = finite(name, value)
    if not x > 0.0:
        raise ValueError(f"{name} must be > 0{' ' + unit if unit else ''}, got {value!r}")
    return x


def non_negative(name: str, value: float, unit: str = "") -> float:
    """``value`` as a float; ``ValueError`` unless it is finite and >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise ValueError(f"{name} must be >= 0{' ' + unit if unit else ''}, got {value!r}")
    return x


def point(name: str, value: Sequence[float]) -> tuple[float, float]:
    """``value`` as an ``(x, y)`` tuple of finite floats (m); ``ValueError`` otherwise."""
    try:
        x, y = value
        x = float(x)
        y = float(y)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a point (x, y) of two finite numbers, got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{name} must be a point (x, y) of two finite numbers, got {value!r}")
    return x, y


def points(name: str, value: object) -> list[list[float]] | list[tuple[float, float]]:
    """``value`` (an ``(n, 2)`` array or a sequence of ``(x, y)``) as a list of points; ``ValueError`` when
    the shape is wrong or a coordinate is not finite."""
    if isinstance(value, np.ndarray):
        if value.size == 0:
            return []
        if value.ndim != 2 or value.shape[1] != 2:
            raise ValueError(f"{name} must have shape (n, 2), got {value.shape}")
        if not np.isfinite(value).all():
            raise ValueError(f"{name} must hold finite coordinates, got {value!r}")
        return value.tolist()
    if value is None:
        return []
    out = [point(f"{name}[{i}]", p) for i, p in enumerate(value)]  # type: ignore[arg-type]
    return out
