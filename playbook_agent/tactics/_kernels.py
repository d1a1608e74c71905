"""The region tactics' vectorised scores, compiled (:func:`sslenv._jit.compiled`).

:mod:`playbook_agent.tactics.positioning` scores 17 points per region tactic and frame with NumPy; on arrays
that small each NumPy call costs more in its fixed overhead than in arithmetic, and the three steps most
tactics share — where a robot may stand (:func:`allowed_mask`), the open angle of their goal mouth
(:func:`shot_widths`) and the widest gap between blocked intervals (:func:`widest_gap`, also the pass
lanes') — took about half of a region choice. Here they are loops over the points with the same operations
in the same order: ``math.atan2``, ``math.asin`` and ``math.hypot`` are the C library's, as NumPy's
``arctan2``, ``arcsin`` and ``hypot`` are on a machine whose NumPy has no AVX-512 (SVML) loops for them, and
there the results are NumPy's bit for bit (``tests/test_kernels.py``; within 1e-12 rad elsewhere). NaN
inputs propagate as they do through ``np.maximum``/``np.minimum``.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv._jit import compiled

__all__ = ["allowed_mask", "shot_widths", "widest_gap"]


@compiled
def _max(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.maximum`` of two floats (NaN wins)."""
    if a != a:
        return a
    if b != b:
        return b
    return a if a >= b else b


@compiled
def _min(a: float, b: float) -> float:  # pragma: no cover - compiled
    """``np.minimum`` of two floats (NaN wins)."""
    if a != a:
        return a
    if b != b:
        return b
    return a if a <= b else b


@compiled
def _gap(lo, hi, k, a_lo, a_hi):  # pragma: no cover - compiled
    """The widest part of ``[a_lo, a_hi]`` outside every interval ``[lo[j], hi[j]]``, ``j < k`` (scratch
    ``lo`` is clipped in place): ``positioning._widest_gap`` for one row."""
    if k == 0:
        return a_hi - a_lo
    for j in range(k):
        lo[j] = _min(_max(lo[j], a_lo), a_hi)
    order = np.argsort(lo[:k])
    # ties in lo may come in either order: the widest gap is the same (the second of a tie never exceeds
    # the gap before the first)
    reach = a_lo
    best = lo[order[0]] - a_lo
    for m in range(k):
        j = order[m]
        if m > 0:
            best = _max(best, lo[j] - reach)
        reach = _max(reach, _max(hi[j], a_lo))
    return _max(best, a_hi - reach)


@compiled
def widest_gap(lo, hi, a_lo, a_hi):  # pragma: no cover - compiled
    """Per row, the widest part of ``[a_lo, a_hi]`` (``(m,)``) outside every interval ``[lo, hi]`` (``(m, k)``,
    ``k >= 1``)."""
    m, k = lo.shape
    out = np.empty(m)
    row = np.empty(k)
    for i in range(m):
        for j in range(k):
            row[j] = lo[i, j]
        out[i] = _gap(row, hi[i], k, a_lo[i], a_hi[i])
    return out


@compiled
def shot_widths(px, py, ox, oy, half_length, half_goal, block):  # pragma: no cover - compiled
    """Widest open angle of the goal mouth at ``x = half_length``, ``|y| <= half_goal`` from each point
    ``(px, py)`` past robots at ``(ox, oy)`` that a line must clear by ``block`` (rad, ``(m,)``): as
    ``positioning.shot_widths`` (robots wholly behind the goal line already left out)."""
    m = px.shape[0]
    k = ox.shape[0]
    out = np.empty(m)
    lo = np.empty(k)
    hi = np.empty(k)
    for i in range(m):
        x = px[i]
        y = py[i]
        ahead = _max(half_length - x, 1e-9)
        ref = math.atan2(-y, ahead)
        a_lo = math.atan2(-half_goal - y, ahead) - ref
        a_hi = math.atan2(half_goal - y, ahead) - ref
        if k:
            for j in range(k):
                dx = ox[j] - x
                dy = oy[j] - y
                rel = math.atan2(dy, dx) - ref
                d = math.hypot(dx, dy)
                ratio = block / d if d != 0.0 else math.inf
                half = math.asin(_min(ratio, 1.0))
                lo[j] = rel - half
                hi[j] = rel + half
            w = _gap(lo, hi, k, a_lo, a_hi)
        else:
            w = a_hi - a_lo
        out[i] = 0.0 if x >= half_length else w
    return out


@compiled
def allowed_mask(px, py, bounds, avoid_x, avoid_y, avoid_r2, claim_x, claim_y, claim_r2):  # pragma: no cover - compiled
    """``positioning.allowed_points`` on the points ``(px, py)``: ``bounds`` = ``(|x| max, |y| max, defense
    area front x, defense area |y|, goal box |x|, goal box |y|)``, circles to stay out of (centres and squared
    radii; a negative one never blocks), and claimed points to keep ``sqrt(claim_r2)`` from."""
    x_max, y_max, d_x, d_y, g_x, g_y = bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5]
    goals = x_max >= g_x
    m = px.shape[0]
    out = np.empty(m, dtype=np.bool_)
    for i in range(m):
        x = px[i]
        y = py[i]
        ax = abs(x)
        ay = abs(y)
        ok = ax <= x_max and ay <= y_max and (x > d_x or ay > d_y)
        if ok and goals:
            ok = ax < g_x or ay > g_y
        if ok:
            for j in range(avoid_x.shape[0]):
                dx = x - avoid_x[j]
                dy = y - avoid_y[j]
                if not (dx * dx + dy * dy >= avoid_r2[j]):
                    ok = False
                    break
        if ok:
            for j in range(claim_x.shape[0]):
                dx = x - claim_x[j]
                dy = y - claim_y[j]
                if not (dx * dx + dy * dy >= claim_r2):
                    ok = False
                    break
        out[i] = ok
    return out
