"""The goal-mouth sweep of :mod:`playbook_agent.evaluation.aim`, compiled (:func:`sslenv._jit.compiled`).

:func:`aim_sweep` is ``_best_aim``'s arithmetic on a world model's robot centres — the view of the target
segment, the blocked cones, the open intervals, the widest one with hysteresis, its aim point and the open
fraction — in one call, where the interpreter spends most of the time on the calls between those steps.
It returns what the Python path returns, bit for bit: every operation in the order written there, and
:func:`py_hypot` for ``math.hypot``, whose CPython algorithm (a correctly rounded sum of squares with one
correction step) differs from the C library's ``hypot`` that numba calls in about one result in two hundred.
``tests/test_kernels.py`` holds both to the Python path.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv._jit import compiled

__all__ = ["aim_sweep", "exit_distance", "lead_time", "py_hypot"]

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
_SPLIT = 134217729.0  # 2**27 + 1, Veltkamp's constant


@compiled
def _product(x: float, y: float) -> tuple[float, float]:
    """``x * y`` as an unevaluated sum ``hi + lo`` (Dekker's exact product)."""
    t = x * _SPLIT
    xh = t - (t - x)
    xl = x - xh
    t = y * _SPLIT
    yh = t - (t - y)
    yl = y - yh
    p = xh * yh
    q = xh * yl + xl * yh
    z = p + q
    return z, p - z + q + xl * yl


@compiled
def _add_product(csum: float, frac1: float, frac2: float, x: float, y: float) -> tuple[float, float, float]:
    """``x * y`` added to the sum ``csum`` without loss, the rounding errors gathered in ``frac1`` (the
    product's) and ``frac2`` (the sum's), as CPython's ``vector_norm`` does."""
    hi, lo = _product(x, y)
    s = csum + hi
    return s, frac1 + lo, frac2 + ((csum - s) + hi)


@compiled
def py_hypot(a: float, b: float) -> float:
    """CPython's ``math.hypot(a, b)`` (3.8+, the ``vector_norm`` of ``Modules/mathmodule.c``) for finite
    arguments whose larger magnitude is above about 1e-308 (inf and nan as CPython gives them; below that a plain
    square root, where CPython rescales — distances the sweep never meets)."""
    x = abs(a)
    y = abs(b)
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if math.isnan(x) or math.isnan(y):
        return math.nan
    m = x if x > y else y
    if m == 0.0:
        return m
    _, e = math.frexp(m)
    if e < -1023:  # (CPython rescales by the smallest normal and recurses; the sweep never gets here)
        return math.sqrt(x * x + y * y)
    scale = math.ldexp(1.0, -e)
    x *= scale
    y *= scale
    csum, frac1, frac2 = _add_product(1.0, 0.0, 0.0, x, x)
    csum, frac1, frac2 = _add_product(csum, frac1, frac2, y, y)
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    csum, frac1, frac2 = _add_product(csum, frac1, frac2, -h, h)
    r = csum - 1.0 + (frac1 + frac2)
    h += r / (2.0 * h)
    return h / scale


@compiled
def _at_midpoint(out, kind, ox, oy, ax, ay, bx, by):  # pragma: no cover - compiled
    """``out`` for an aim with nothing open (``kind``): at the segment's midpoint, width 0."""
    mx = 0.5 * (ax + bx)
    my = 0.5 * (ay + by)
    angle = math.atan2(my - oy, mx - ox)
    out[0] = kind
    out[1] = mx
    out[2] = my
    out[3] = angle
    out[5] = angle
    out[6] = angle
    return out


@compiled
def aim_sweep(
    ox: float,
    oy: float,
    ax: float,
    ay: float,
    bx: float,
    by: float,
    points: np.ndarray,
    radius: float,
    min_width: float,
    has_previous: bool,
    px: float,
    py: float,
    hysteresis: float,
) -> np.ndarray:
    """The aim from ``(ox, oy)`` at segment ``a–b`` past circles of ``radius`` at ``points`` (``(n, 2)``),
    ``(px, py)`` the previous aim point when ``has_previous``. Returns ``[kind, target x, target y, angle,
    width, interval low, interval high, open fraction, total angle, kept, n, low_1, high_1, ..., low_n,
    high_n]`` (the intervals absolute, as in :class:`~playbook_agent.evaluation.aim.Aim`); ``kind`` 0: the
    origin is on the target line (no view; ``total angle`` 0), 1: nothing open, 2: an aim."""
    sx = bx - ax
    sy = by - ay
    length = py_hypot(sx, sy)
    nx = -sy / length
    ny = sx / length
    h = nx * (ax - ox) + ny * (ay - oy)
    if h < 0.0:
        nx = -nx
        ny = -ny
        h = -h
    n = points.shape[0]
    out = np.zeros(11 + 2 * (2 * n + 1))
    if h <= 1e-12:
        return _at_midpoint(out, 0.0, ox, oy, ax, ay, bx, by)
    mx = 0.5 * (ax + bx) - ox
    my = 0.5 * (ay + by) - oy
    m = py_hypot(mx, my)
    if m > 0.0:
        rx = mx / m
        ry = my / m
    else:
        rx = nx
        ry = ny
    ref = math.atan2(ry, rx)
    ux = ax - ox
    uy = ay - oy
    phi_a = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
    ux = bx - ox
    uy = by - oy
    phi_b = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
    if phi_a <= phi_b:
        lo = phi_a
        hi = phi_b
    else:
        lo = phi_b
        hi = phi_a
    # blocked cones (each may add a copy shifted by 2π), kept sorted as the Python list.sort() orders them
    b_los = np.empty(2 * n)
    b_his = np.empty(2 * n)
    k = 0
    for i in range(n):
        cx = points[i, 0] - ox
        cy = points[i, 1] - oy
        if nx * cx + ny * cy - radius >= h:
            continue
        d = py_hypot(cx, cy)
        half = _HALF_PI if d <= radius else math.asin(radius / d)
        phi = math.atan2(rx * cy - ry * cx, rx * cx + ry * cy)
        c_lo = phi - half
        c_hi = phi + half
        if c_hi > lo and c_lo < hi:
            b_los[k] = c_lo
            b_his[k] = c_hi
            k += 1
        if c_lo < -math.pi and c_lo + _TWO_PI < hi:
            b_los[k] = c_lo + _TWO_PI
            b_his[k] = c_hi + _TWO_PI
            k += 1
        elif c_hi > math.pi and c_hi - _TWO_PI > lo:
            b_los[k] = c_lo - _TWO_PI
            b_his[k] = c_hi - _TWO_PI
            k += 1
    for i in range(1, k):  # insertion sort by (low, high)
        l0 = b_los[i]
        h0 = b_his[i]
        j = i - 1
        while j >= 0 and (b_los[j] > l0 or (b_los[j] == l0 and b_his[j] > h0)):
            b_los[j + 1] = b_los[j]
            b_his[j + 1] = b_his[j]
            j -= 1
        b_los[j + 1] = l0
        b_his[j + 1] = h0
    f_lo = np.empty(k + 1)
    f_hi = np.empty(k + 1)
    nf = 0
    if k == 0:
        f_lo[0] = lo
        f_hi[0] = hi
        nf = 1
    else:
        start = lo
        for i in range(k):
            if b_los[i] > start:
                f_lo[nf] = start
                f_hi[nf] = hi if hi < b_los[i] else b_los[i]
                nf += 1
            if b_his[i] > start:
                start = b_his[i]
            if start >= hi:
                break
        if start < hi:
            f_lo[nf] = start
            f_hi[nf] = hi
            nf += 1
    # the sweep's last filter (positive width, when anything blocked), then the caller's (at least min_width)
    m_free = 0
    for i in range(nf):
        if (k == 0 or f_hi[i] > f_lo[i]) and f_hi[i] - f_lo[i] >= min_width:
            f_lo[m_free] = f_lo[i]
            f_hi[m_free] = f_hi[i]
            m_free += 1
    total = hi - lo
    out[8] = total
    if m_free == 0:
        return _at_midpoint(out, 1.0, ox, oy, ax, ay, bx, by)
    best = 0
    best_width = f_hi[0] - f_lo[0]
    for i in range(1, m_free):
        w = f_hi[i] - f_lo[i]
        if w > best_width:
            best = i
            best_width = w
    kept = False
    if has_previous:
        ux = px - ox
        uy = py - oy
        if not (ux == 0.0 and uy == 0.0):
            prev_phi = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
            for i in range(m_free):
                if f_lo[i] <= prev_phi <= f_hi[i]:
                    if i != best and f_hi[i] - f_lo[i] >= best_width - hysteresis:
                        best = i
                        kept = True
                    break
    centre = 0.5 * (f_lo[best] + f_hi[best])
    c = math.cos(ref + centre)
    s = math.sin(ref + centre)
    dist = h / (nx * c + ny * s)
    tx = ox + dist * c
    ty = oy + dist * s
    ssx = bx - ax
    ssy = by - ay
    s2 = ssx * ssx + ssy * ssy
    open_length = 0.0
    for i in range(m_free):
        c = math.cos(ref + f_hi[i])
        s = math.sin(ref + f_hi[i])
        dist = h / (nx * c + ny * s)
        fb = ((ox + dist * c - ax) * ssx + (oy + dist * s - ay) * ssy) / s2
        c = math.cos(ref + f_lo[i])
        s = math.sin(ref + f_lo[i])
        dist = h / (nx * c + ny * s)
        fa = ((ox + dist * c - ax) * ssx + (oy + dist * s - ay) * ssy) / s2
        open_length += abs(fb - fa)
    out[0] = 2.0
    out[1] = tx
    out[2] = ty
    out[3] = math.atan2(ty - oy, tx - ox)
    out[4] = f_hi[best] - f_lo[best]
    out[5] = ref + f_lo[best]
    out[6] = ref + f_hi[best]
    out[7] = open_length if open_length < 1.0 else 1.0
    out[9] = 1.0 if kept else 0.0
    out[10] = m_free
    for i in range(m_free):
        out[11 + 2 * i] = ref + f_lo[i]
        out[12 + 2 * i] = ref + f_hi[i]
    return out


@compiled
def exit_distance(px: float, py: float, ux: float, uy: float, hx: float, hy: float) -> float:
    """Path length from inside the box ``|x| <= hx, |y| <= hy`` along unit ``(ux, uy)`` to its edge (0 if out).

    :func:`playbook_agent.evaluation.exit_distance` is this function's Python source (``py_func``), and the
    compiled lead time calls it compiled."""
    if abs(px) > hx or abs(py) > hy:
        return 0.0
    out = math.inf
    if ux > 0.0:
        out = (hx - px) / ux
    elif ux < 0.0:
        out = (-hx - px) / ux
    if uy > 0.0:
        v = (hy - py) / uy
        out = v if v < out else out
    elif uy < 0.0:
        v = (-hy - py) / uy
        out = v if v < out else out
    return out


@compiled
def _walled(px, py, vx, vy, t, decel, walls, hx, hy, mouth, restitution, max_bounces):  # pragma: no cover
    """``ball.ball_position_walled`` on checked numbers (``walls`` False: ``ball_position_at``)."""
    if not walls:
        s0 = py_hypot(vx, vy)
        if s0 == 0.0:
            return px, py
        stop = s0 / decel
        t = stop if stop < t else t
        k = (s0 * t - 0.5 * decel * t * t) / s0
        return px + vx * k, py + vy * k
    if abs(py) > mouth:
        px = -hx if -hx > px else px
        px = hx if hx < px else px
    py = -hy if -hy > py else py
    py = hy if hy < py else py
    for _ in range(max_bounces + 1):
        s0 = py_hypot(vx, vy)
        if s0 == 0.0 or t <= 0.0:
            return px, py
        ux = vx / s0
        uy = vy / s0
        stop = s0 / decel
        t_run = stop if stop < t else t
        d_run = s0 * t_run - 0.5 * decel * t_run * t_run
        d_wall = exit_distance(px, py, ux, uy, hx, hy)
        if d_run <= d_wall:
            return px + ux * d_run, py + uy * d_run
        disc = s0 * s0 - 2.0 * decel * d_wall
        if disc < 0.0:
            t_wall = math.inf
        else:
            t_wall = 2.0 * d_wall / (s0 + math.sqrt(disc)) if d_wall > 0.0 else 0.0
        qx = px + ux * d_wall
        qy = py + uy * d_wall
        s1 = s0 - decel * t_wall
        s1 = s1 if s1 > 0.0 else 0.0
        wx = ux * s1
        wy = uy * s1
        x_wall = abs(abs(qx) - hx) < 1e-9 and abs(ux) > 0.0
        if x_wall and abs(qy) < mouth:
            return qx, qy
        if x_wall:
            wx = -restitution * wx
        if abs(abs(qy) - hy) < 1e-9 and abs(uy) > 0.0:
            wy = -restitution * wy
        px, py, vx, vy = qx, qy, wx, wy
        t -= t_wall
    return px, py


@compiled
def lead_time(
    bx, by, bvx, bvy, mx, my, speed, accel, reach, decel, walls, hx, hy, mouth, restitution, max_bounces
):  # pragma: no cover - compiled
    """``KickSkill._lead_time``: the first of the times 0.05, 0.10, ..., 1.5 s at which a robot at
    ``(mx, my)`` (at rest, ``speed``, ``accel``, within ``reach``) can be at the rolling ball; 1.5 s when none."""
    d_ramp = 0.5 * speed * speed / accel
    for k in range(1, 31):
        t = 0.05 * k
        x, y = _walled(bx, by, bvx, bvy, t, decel, walls, hx, hy, mouth, restitution, max_bounces)
        d = py_hypot(x - mx, y - my) - reach
        d = d if d > 0.0 else 0.0
        d = py_hypot(d - 0.0, 0.0 - 0.0)  # robot_time_to_point((0, 0), (d, 0))
        need = math.sqrt(2.0 * d / accel) if d <= d_ramp else d / speed + 0.5 * speed / accel
        if need <= t:
            return t
    return 1.5
