"""Wall-clock bounds that hold on a shared machine: the code's time measured against a reference workload.

A bound in milliseconds fails whenever the machine runs slow — on a shared machine whole seconds run at half
speed (seen on 2026-12-23: the same code took 1.3 ms or 2.5 ms per positioning frame from one run to the next).
Here each measurement of the code is paired with a measurement, right before it, of a fixed reference workload
of the same kind of work (pure-Python float arithmetic, small function calls, attribute access, a few small
NumPy calls): a slow second slows both, and their ratio is the code's cost in *reference units*. The median ratio
over several interleaved rounds is taken: a round in which only one of the pair ran slow moves it neither way
(the best ratio would let a round with a slow reference hide a slower code).

A bound is an issue's target in milliseconds converted at the reference machine's speed: ``REFERENCE_MS`` is
what the reference workload took there — the 2-core machine of 2026-12-23, median of 15 runs in its fast phase
(1.23 ms; in its slow phase, minutes later, 2.15 ms, with every code-to-reference ratio below unchanged within
10 %) — so ``units(target_ms)`` asks for the target on that machine, and for the same share of any other
machine's speed. Ratios measured there: Go2Point along a move 0.035 (omni) and 0.085 (diff) units, the
opponent-model update 0.05–0.07, a positioning frame of five robots 0.93–1.06.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable

import numpy as np

__all__ = ["REFERENCE_MS", "describe", "reference_workload", "reference_ms", "relative_cost", "units"]

REFERENCE_MS = 1.23  # ms; see the module docstring


class _Body:
    __slots__ = ("x", "y", "vx", "vy")

    def __init__(self, x: float, y: float, vx: float, vy: float) -> None:
        self.x, self.y, self.vx, self.vy = x, y, vx, vy


def _step(b: _Body, dt: float, tx: float, ty: float) -> float:
    dx, dy = tx - b.x, ty - b.y
    d = math.hypot(dx, dy)
    if d > 1e-9:
        s = min(2.0, math.sqrt(2.0 * 3.0 * d))
        b.vx += (dx / d * s - b.vx) * 0.5
        b.vy += (dy / d * s - b.vy) * 0.5
    b.x += b.vx * dt
    b.y += b.vy * dt
    return d


def reference_workload(n: int = 200) -> float:
    """A fixed workload of the kind the agent's hot paths do; returns a checksum so nothing is optimised away."""
    bodies = [_Body(0.1 * k, -0.05 * k, 0.0, 0.0) for k in range(8)]
    total = 0.0
    arr = np.zeros(8)
    for i in range(n):
        tx, ty = math.cos(i * 0.01), math.sin(i * 0.013)
        for k, b in enumerate(bodies):
            total += _step(b, 1 / 60, tx + 0.01 * k, ty)
        if i % 25 == 0:
            arr[:] = [b.x for b in bodies]
            total += float(np.argmin(np.abs(arr - tx)))
    return total


def reference_ms(repeats: int = 5) -> float:
    """The best of ``repeats`` timings of :func:`reference_workload` (ms)."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        reference_workload()
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def relative_cost(measure: Callable[[], float], rounds: int = 5) -> tuple[float, list[tuple[float, float]]]:
    """The code's cost in reference units: the median over ``rounds`` of (``measure()`` in ms) / (the reference
    workload's time in ms, timed right before it).

    Args:
        measure: Runs the code and returns its time figure in milliseconds (a median per call, say).
        rounds: Interleaved rounds.

    Returns:
        (median ratio, every round's (code ms, reference ms)).
    """
    pairs = []
    for _ in range(rounds):
        ref = reference_ms()
        pairs.append((float(measure()), ref))
    return statistics.median(code / ref for code, ref in pairs), pairs


def units(target_ms: float) -> float:
    """An issue's target (ms on the reference machine) in reference units."""
    return target_ms / REFERENCE_MS


def describe(ratio: float, pairs: list[tuple[float, float]]) -> str:
    """A failure message: the ratio, its millisecond equivalent on the reference machine, and the raw rounds."""
    med_ref = statistics.median(r for _, r in pairs)
    rounds = ", ".join(f"{c:.3f}/{r:.3f}" for c, r in pairs)
    return (
        f"{ratio:.4f} reference units = {ratio * REFERENCE_MS:.3f} ms on the reference machine "
        f"(reference {med_ref:.3f} ms here; rounds code/ref ms: {rounds})"
    )
