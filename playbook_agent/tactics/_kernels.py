"""The region tactics' vectorised scores, compiled (:func:`sslenv._jit.compiled`).

:mod:`playbook_agent.tactics.positioning` scores 17 points per region tactic and frame with NumPy; on arrays that
small each NumPy call costs more in its fixed overhead than in arithmetic, and the three steps most tactics share
— where a robot may stand (:func:`allowed_mask`), the open angle of their goal mouth (:func:`shot_widths`) and the
widest gap between blocked intervals (:func:`widest_gap`, also the pass lanes') — took about half of a region
choice; the pass lanes' open share (:func:`lane_open`), the passes' safety against the opponents' reach
(:func:`pass_safety`, with NumPy's ``interp`` as :func:`interp`) and the loose ball's times to its path
(:func:`times_to_path`) were most of the rest. Here they are loops over the points with the same operations in the
same order: ``math.atan2``, ``math.asin`` and ``math.hypot`` are the C library's, as NumPy's ``arctan2``,
``arcsin`` and ``hypot`` are on a machine whose NumPy has no AVX-512 (SVML) loops for them, and there the results
are NumPy's bit for bit (``tests/test_kernels.py``; within 1e-12 rad elsewhere). NaN inputs propagate as they do
through ``np.maximum``/``np.minimum``.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv._jit import compiled

__all__ = ["allowed_mask", "interp", "lane_open", "pass_safety", "shot_widths", "times_to_path", "widest_gap"]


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


@compiled
def lane_open(ux, uy, dist, lane_x, lane_y, lane_half, robot_radius, block):  # pragma: no cover - compiled
    """``positioning._lane_open``: the open share of each pass target (``2 r`` wide, ``r`` in front of the
    point at ``dist`` along ``(ux, uy)`` from the ball) past the robots at ``(lane_x, lane_y)`` relative to
    the ball, each blocking ``lane_half`` either side of its direction when it stands before the target."""
    m = ux.shape[0]
    k = lane_x.shape[0]
    out = np.empty(m)
    lo = np.empty(k)
    hi = np.empty(k)
    for i in range(m):
        reach = _max(dist[i] - robot_radius, 1e-6)
        alpha = math.atan2(robot_radius, reach)
        u = ux[i]
        v = uy[i]
        for j in range(k):
            ox = lane_x[j]
            oy = lane_y[j]
            along = u * ox + v * oy
            rel = math.atan2(u * oy - v * ox, along)
            half = lane_half[j] if along - block < reach else -4.0
            lo[j] = rel - half
            hi[j] = rel + half
        out[i] = _gap(lo, hi, k, -alpha, alpha) / (2.0 * alpha)
    return out


@compiled
def interp(x, xp, fp):  # pragma: no cover - compiled
    """``np.interp(x, xp, fp)`` for one float and increasing ``xp``, by NumPy's steps (its slope, its fallbacks
    for a NaN result), so the same number."""
    n = xp.shape[0]
    if x != x:
        return x
    if x > xp[n - 1]:
        return fp[n - 1]
    if x < xp[0]:
        return fp[0]
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # xp[lo] <= x < xp[hi], or x == xp[n - 1]
        mid = (lo + hi) >> 1
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    j = n - 1 if x == xp[n - 1] else lo
    if j == n - 1:
        return fp[j]
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    out = slope * (x - xp[j]) + fp[j]
    if out != out:
        out = slope * (x - xp[j + 1]) + fp[j + 1]
        if out != out and fp[j] == fp[j + 1]:
            out = fp[j]
    return out


@compiled
def pass_safety(
    ux, uy, dist, bx, by, decel, kick_max, arrive_speed, fractions, cover_t, cover_d, opp_x, opp_y, reach, scale
):  # pragma: no cover - compiled
    """``positioning._safety``: each pass's smallest clearance from the opponents' reach over its sampled
    flight (the kick that arrives at ``arrive_speed``, capped at ``kick_max``), over ``scale`` (0-1); 0 for a
    pass the capped kick cannot take that far."""
    m = ux.shape[0]
    k = opp_x.shape[0]
    nt = fractions.shape[0]
    out = np.empty(m)
    two_decel = 2.0 * decel
    half_decel = 0.5 * decel
    for i in range(m):
        d = dist[i]
        s0 = _min(math.sqrt(arrive_speed * arrive_speed + two_decel * d), kick_max)
        disc = s0 * s0 - two_decel * d
        if k == 0:
            out[i] = 1.0 if disc >= 0.0 else 0.0
            continue
        arrival = 2.0 * d / (s0 + math.sqrt(_max(disc, 0.0)))
        clearance = math.inf
        for j in range(nt):
            t = arrival * fractions[j]
            along = t * (s0 - half_decel * t)
            covered = interp(t, cover_t, cover_d)
            qx = bx + ux[i] * along
            qy = by + uy[i] * along
            for o in range(k):
                c = math.hypot(qx - opp_x[o], qy - opp_y[o]) - covered
                clearance = _min(clearance, c)
        safety = _min(_max((clearance - reach) * (1.0 / scale), 0.0), 1.0)
        out[i] = 0.0 if disc < 0.0 else safety
    return out


@compiled
def times_to_path(sx, sy, path_x, path_y, times, reach, speed, accel):  # pragma: no cover - compiled
    """``positioning._times_to_path``: each start's earliest time at the ball on its sampled path (the first
    sample it reaches no later than the ball, else its arrival at the last one), under the robot model
    (``positioning._robot_times``)."""
    m = sx.shape[0]
    n = path_x.shape[0]
    out = np.empty(m)
    d_ramp = 0.5 * speed * speed / accel
    tail = 0.5 * speed / accel
    for i in range(m):
        best = math.inf
        for j in range(n):
            d = math.hypot(sx[i] - path_x[j], sy[i] - path_y[j]) - reach
            if d <= d_ramp:
                arrive = math.sqrt(2.0 * _max(d, 0.0) / accel)
            else:
                arrive = d / speed + tail
            if j == n - 1:
                meet = _max(arrive, times[j])
            else:
                meet = times[j] if arrive <= times[j] else math.inf
            best = _min(best, meet)
        out[i] = best
    return out
