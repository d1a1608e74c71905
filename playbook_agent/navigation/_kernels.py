"""Compiled inner loops of the planner and the velocity check (see :mod:`sslenv._jit`).

Two loops dominated the cost of a playbook frame: ERRT's tree growth (a nearest-node scan and a segment test
per iteration, hundreds of iterations for a goal the robots have boxed in) and the velocity check's fan of
candidate velocities. Their Python versions stay in :mod:`~playbook_agent.navigation.errt` and
:mod:`~playbook_agent.navigation.safety` as the reference (and the path without numba).

Only exactly reproducible arithmetic is used on both sides: sums, products, quotients and square roots.
NumPy's ``abs`` of a complex array is not (its SIMD loops round differently from ``math.hypot``, and from
machine to machine), which is why the planner's nearest-node scan compares squared distances.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv._jit import compiled

__all__ = [
    "grow_block",
    "nearest_free_candidate",
    "point_free",
    "ring_search",
    "safety_check",
    "safety_penalties",
    "segment_free",
]


@compiled
def segment_free(ax, ay, bx, by, bounds, circles, boxes):  # pragma: no cover - compiled
    """:meth:`Obstacles._segment_free_xy` over arrays: ``bounds`` (4,) (NaN first entry: none), ``circles``
    (K, 3) as ``(x, y, r²)``, ``boxes`` (M, 4). The same operations in the same order (the grid is only a
    filter in front of them, so it is not needed here)."""
    if not math.isnan(bounds[0]):
        if not (
            bounds[0] <= ax <= bounds[2]
            and bounds[1] <= ay <= bounds[3]
            and bounds[0] <= bx <= bounds[2]
            and bounds[1] <= by <= bounds[3]
        ):
            return False
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    for k in range(circles.shape[0]):
        cx = circles[k, 0]
        cy = circles[k, 1]
        fx = cx - ax
        fy = cy - ay
        t = fx * dx + fy * dy
        if t <= 0.0 or l2 == 0.0:
            ex = fx
            ey = fy
        elif t >= l2:
            ex = cx - bx
            ey = cy - by
        else:
            t /= l2
            ex = fx - t * dx
            ey = fy - t * dy
        if ex * ex + ey * ey < circles[k, 2]:
            return False
    for k in range(boxes.shape[0]):
        x0 = boxes[k, 0]
        y0 = boxes[k, 1]
        x1 = boxes[k, 2]
        y1 = boxes[k, 3]
        t_in = 0.0
        t_out = 1.0
        if dx == 0.0:
            if not x0 < ax < x1:
                continue
        else:
            t1 = (x0 - ax) / dx
            t2 = (x1 - ax) / dx
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > t_in:
                t_in = t1
            if t2 < t_out:
                t_out = t2
            if t_in >= t_out:
                continue
        if dy == 0.0:
            if not y0 < ay < y1:
                continue
        else:
            t1 = (y0 - ay) / dy
            t2 = (y1 - ay) / dy
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > t_in:
                t_in = t1
            if t2 < t_out:
                t_out = t2
        if t_in < t_out:
            return False
    return True


@compiled
def grow_block(
    draws,
    it,
    n_max,
    zx,
    zy,
    parent,
    n,
    best,
    best_d2,
    goal_blocked,
    gx,
    gy,
    params,
    cache_x,
    cache_y,
    cache_ok,
    bounds,
    circles,
    boxes,
):  # pragma: no cover - compiled
    """Up to ``len(draws)`` iterations of :meth:`ERRTPlanner._grow`'s loop from iteration ``it``, one row of
    ``draws`` (``c, u, v``) each, on the tree ``zx, zy, parent`` of ``n`` nodes (arrays updated in place).

    ``params``: ``pg, pgr, slot_scale, covered, step, tol2, connect, stale_after, x0, y0, wx, wy``.
    Returns ``(it, n, best, best_d2, goal_blocked, reached)``; ``reached`` ≥ 0 ends the search."""
    pg = params[0]
    pgr = params[1]
    slot_scale = params[2]
    covered = params[3]
    step = params[4]
    tol2 = params[5]
    connect = params[6] != 0.0
    stale_after = params[7]
    x0 = params[8]
    y0 = params[9]
    wx = params[10]
    wy = params[11]
    n_cache = cache_x.shape[0]
    reached = -1
    for k in range(draws.shape[0]):
        if it >= n_max:
            break
        c = draws[k, 0]
        u = draws[k, 1]
        v = draws[k, 2]
        it += 1
        if c < pg:
            if best == goal_blocked:
                continue
            i = best
            tx = gx
            ty = gy
            d = math.sqrt(best_d2)
        else:
            near = 0.0
            use_cache = False
            slot = 0
            if c < pgr:
                slot = int((c - pg) * slot_scale)
                if slot >= n_cache:
                    slot = n_cache - 1
                use_cache = cache_ok[slot]
            if use_cache:
                tx = cache_x[slot]
                ty = cache_y[slot]
                near = covered
            else:
                tx = x0 + u * wx
                ty = y0 + v * wy
            i = 0
            m = math.inf
            for j in range(n):
                ex = zx[j] - tx
                ey = zy[j] - ty
                e = ex * ex + ey * ey
                if e < m:
                    m = e
                    i = j
            d = math.sqrt(m)
            if d <= near and it > stale_after:
                tx = x0 + u * wx
                ty = y0 + v * wy
                i = 0
                m = math.inf
                for j in range(n):
                    ex = zx[j] - tx
                    ey = zy[j] - ty
                    e = ex * ex + ey * ey
                    if e < m:
                        m = e
                        i = j
                d = math.sqrt(m)
            elif d <= near:
                continue
            if d == 0.0:
                continue
        px = zx[i]
        py = zy[i]
        if d > step:
            s = step / d
            nx = px + (tx - px) * s
            ny = py + (ty - py) * s
        else:
            nx = tx
            ny = ty
        if not segment_free(px, py, nx, ny, bounds, circles, boxes):
            if c < pg:
                goal_blocked = i
            continue
        zx[n] = nx
        zy[n] = ny
        parent[n] = i
        n += 1
        d2 = (nx - gx) * (nx - gx) + (ny - gy) * (ny - gy)
        is_best = d2 < best_d2
        if is_best:
            best = n - 1
            best_d2 = d2
            if d2 == 0.0:
                reached = n - 1
                break
        if (d2 <= tol2 or (connect and is_best)) and segment_free(nx, ny, gx, gy, bounds, circles, boxes):
            zx[n] = gx
            zy[n] = gy
            parent[n] = n - 1
            n += 1
            reached = n - 1
            break
    return it, n, best, best_d2, goal_blocked, reached


@compiled
def safety_penalties(p0x, p0y, v0x, v0y, ux, uy, t, max_accel, ox, oy, ovx, ovy, allowed, contact, first_only):
    """The velocity check's penalty per candidate velocity ``(ux[c], uy[c])``
    (:meth:`~playbook_agent.navigation.safety.VelocitySafety.check`): squared penetration depth summed over
    the sample times ``t`` and the other robots (``allowed`` and ``contact`` their distance limits), contact
    weighted ten times, and the first sample time of a violation (inf: none). With ``first_only`` only the
    first candidate is evaluated, and only until its first violation (its penalty is then 1.0, not the sum)."""
    nc = ux.shape[0]
    if first_only:
        nc = 1
    pen = np.zeros(nc)
    first = np.full(nc, math.inf)
    ns = t.shape[0]
    no = ox.shape[0]
    for c in range(nc):
        dvx = ux[c] - v0x
        dvy = uy[c] - v0y
        mag = math.sqrt(dvx * dvx + dvy * dvy)
        ta = mag / max_accel
        if mag > 1e-12:
            ax = dvx / mag * max_accel
            ay = dvy / mag * max_accel
        else:
            ax = 0.0
            ay = 0.0
        total = 0.0
        for s in range(ns):
            ts = t[s]
            tc = ts if ts < ta else ta
            rest = ts - tc
            px = p0x + v0x * ts + 0.5 * ax * tc * tc + ax * tc * rest
            py = p0y + v0y * ts + 0.5 * ay * tc * tc + ay * tc * rest
            bad = False
            for o in range(no):
                qx = ox[o] + ovx[o] * ts
                qy = oy[o] + ovy[o] * ts
                ex = px - qx
                ey = py - qy
                dist = math.sqrt(ex * ex + ey * ey)
                a = allowed[o] - 1e-3 - dist
                depth = a if a > 0.0 else 0.0
                b = contact[o] - dist
                if b > 0.0:
                    depth += 10.0 * b
                if depth > 0.0:
                    bad = True
                    total += depth * depth
            if bad and first[c] == math.inf:
                first[c] = ts
                if first_only:
                    pen[c] = 1.0
                    return pen, first
        pen[c] = total
    return pen, first


@compiled
def safety_check(
    p0x,
    p0y,
    v0x,
    v0y,
    rx,
    ry,
    others,
    others_v,
    others_r,
    radius,
    clearance,
    horizon,
    max_speed,
    t,
    max_accel,
    cand_x,
    cand_y,
    bounds,
):  # pragma: no cover - compiled
    """The whole of :meth:`~playbook_agent.navigation.safety.VelocitySafety.check` after its input checks:
    ``others`` / ``others_v`` (n, 2), ``others_r`` (n,), the candidates ``cand_x, cand_y`` (the fan, a full stop
    first), ``bounds`` (4,) (NaN first: none). Returns ``(changed, vx, vy, safe, time_to_violation)``."""
    n = others.shape[0]
    own = max_speed + math.sqrt(v0x * v0x + v0y * v0y)
    keep = np.empty(n, dtype=np.int64)
    m = 0
    for k in range(n):
        dx = others[k, 0] - p0x
        dy = others[k, 1] - p0y
        vx = others_v[k, 0]
        vy = others_v[k, 1]
        reach = math.sqrt(dx * dx + dy * dy) - (math.sqrt(vx * vx + vy * vy) + own) * horizon
        if reach < others_r[k] + radius + clearance:
            keep[m] = k
            m += 1
    if m == 0:
        return False, rx, ry, True, math.inf
    ox = np.empty(m)
    oy = np.empty(m)
    ovx = np.empty(m)
    ovy = np.empty(m)
    allowed = np.empty(m)
    contact = np.empty(m)
    for j in range(m):
        k = keep[j]
        ox[j] = others[k, 0]
        oy[j] = others[k, 1]
        ovx[j] = others_v[k, 0]
        ovy[j] = others_v[k, 1]
        limit = others_r[k] + radius + clearance
        ex = ox[j] - p0x
        ey = oy[j] - p0y
        d0 = math.sqrt(ex * ex + ey * ey)
        allowed[j] = limit if limit < d0 else d0
        contact[j] = limit - clearance
    req_x = np.empty(1)
    req_y = np.empty(1)
    req_x[0] = rx
    req_y[0] = ry
    p_req, t_req = safety_penalties(
        p0x, p0y, v0x, v0y, req_x, req_y, t, max_accel, ox, oy, ovx, ovy, allowed, contact, True
    )
    if p_req[0] == 0.0:
        return False, rx, ry, True, math.inf
    pen, _ = safety_penalties(
        p0x, p0y, v0x, v0y, cand_x, cand_y, t, max_accel, ox, oy, ovx, ovy, allowed, contact, False
    )
    nc = cand_x.shape[0]
    if not math.isnan(bounds[0]):
        ts = t[t.shape[0] - 1]
        inside = np.zeros(nc, dtype=np.bool_)
        any_inside = False
        for c in range(nc):
            dvx = cand_x[c] - v0x
            dvy = cand_y[c] - v0y
            mag = math.sqrt(dvx * dvx + dvy * dvy)
            ta = mag / max_accel
            if mag > 1e-12:
                ax = dvx / mag * max_accel
                ay = dvy / mag * max_accel
            else:
                ax = 0.0
                ay = 0.0
            tc = ts if ts < ta else ta
            rest = ts - tc
            ex = p0x + v0x * ts + 0.5 * ax * tc * tc + ax * tc * rest
            ey = p0y + v0y * ts + 0.5 * ay * tc * tc + ay * tc * rest
            if ex >= bounds[0] and ex <= bounds[2] and ey >= bounds[1] and ey <= bounds[3]:
                inside[c] = True
                any_inside = True
        if any_inside:
            for c in range(nc):
                if not inside[c]:
                    pen[c] = math.inf
    best = -1
    best_cost = math.inf
    least = 0
    least_score = math.inf
    for c in range(nc):
        dx = cand_x[c] - rx
        dy = cand_y[c] - ry
        cost = math.sqrt(dx * dx + dy * dy)
        if pen[c] == 0.0 and (best < 0 or cost < best_cost):
            best = c
            best_cost = cost
        score = pen[c] + 1e-6 * cost
        if score < least_score:
            least_score = score
            least = c
    if best >= 0:
        return True, cand_x[best], cand_y[best], True, t_req[0]
    return True, cand_x[least], cand_y[least], False, t_req[0]


@compiled
def point_free(x, y, bounds, circles, boxes):  # pragma: no cover - compiled
    """:meth:`Obstacles._point_free_xy` over the arrays of :func:`segment_free`."""
    if not math.isnan(bounds[0]) and not (bounds[0] <= x <= bounds[2] and bounds[1] <= y <= bounds[3]):
        return False
    for k in range(circles.shape[0]):
        dx = x - circles[k, 0]
        dy = y - circles[k, 1]
        if dx * dx + dy * dy < circles[k, 2]:
            return False
    for k in range(boxes.shape[0]):
        if boxes[k, 0] < x < boxes[k, 2] and boxes[k, 1] < y < boxes[k, 3]:
            return False
    return True


@compiled
def _clamped(x, y, bounds):  # pragma: no cover - compiled
    if math.isnan(bounds[0]):
        return x, y
    return min(max(x, bounds[0]), bounds[2]), min(max(y, bounds[1]), bounds[3])


@compiled
def _try(qx, qy, px, py, bounds, circles, boxes, best):  # pragma: no cover - compiled
    """Candidate ``q`` (clamped into the bounds) against the best so far ``best = [found, x, y, d]``."""
    qx, qy = _clamped(qx, qy, bounds)
    if point_free(qx, qy, bounds, circles, boxes):
        ex = qx - px
        ey = qy - py
        d = math.sqrt(ex * ex + ey * ey)
        if d < best[3]:
            best[0] = 1.0
            best[1] = qx
            best[2] = qy
            best[3] = d


@compiled
def nearest_free_candidate(px, py, bounds, circles, radii, boxes, eps):  # pragma: no cover - compiled
    """The candidate part of :meth:`Obstacles.nearest_free_point` for a point that is not free: the nearest
    free one of the clamped point, radial projections out of the circles within 0.3 m, the pairwise
    intersections of those circles and the faces of the boxes holding it, all ``eps`` past the edge, in the
    reference's order. Returns ``(found, x, y)``."""
    best = np.array([0.0, 0.0, 0.0, math.inf])
    bx, by = _clamped(px, py, bounds)
    _try(bx, by, px, py, bounds, circles, boxes, best)
    k = circles.shape[0]
    near = np.empty((k, 3))
    m = 0
    for i in range(k):
        cx = circles[i, 0]
        cy = circles[i, 1]
        r = radii[i] + eps
        dx = bx - cx
        dy = by - cy
        dist = math.sqrt(dx * dx + dy * dy)
        if dist < r + 0.3:
            if dist > 1e-12:
                ux = dx / dist
                uy = dy / dist
            else:
                ux = 1.0
                uy = 0.0
            _try(cx + ux * r, cy + uy * r, px, py, bounds, circles, boxes, best)
            near[m, 0] = cx
            near[m, 1] = cy
            near[m, 2] = r
            m += 1
    for i in range(m):
        x0 = near[i, 0]
        y0 = near[i, 1]
        r0 = near[i, 2]
        for j in range(i + 1, m):
            x1 = near[j, 0]
            y1 = near[j, 1]
            r1 = near[j, 2]
            ex = x1 - x0
            ey = y1 - y0
            d = math.sqrt(ex * ex + ey * ey)
            if d < 1e-12 or d > r0 + r1 or d < abs(r0 - r1):
                continue
            a = (r0 * r0 - r1 * r1 + d * d) / (2 * d)
            h = math.sqrt(max(r0 * r0 - a * a, 0.0))
            ux = ex / d
            uy = ey / d
            mx = x0 + a * ux
            my = y0 + a * uy
            for s in (1.0, -1.0):
                qx = mx - s * h * uy
                qy = my + s * h * ux
                for c in range(2):  # nudge outward from both centres so the point is free of both
                    ccx = x0 if c == 0 else x1
                    ccy = y0 if c == 0 else y1
                    wx = qx - ccx
                    wy = qy - ccy
                    nn = math.sqrt(wx * wx + wy * wy)
                    if nn > 0:
                        qx = qx + wx / nn * eps
                        qy = qy + wy / nn * eps
                _try(qx, qy, px, py, bounds, circles, boxes, best)
    for i in range(boxes.shape[0]):
        x0 = boxes[i, 0]
        y0 = boxes[i, 1]
        x1 = boxes[i, 2]
        y1 = boxes[i, 3]
        if x0 < bx < x1 and y0 < by < y1:
            _try(x0 - eps, by, px, py, bounds, circles, boxes, best)
            _try(x1 + eps, by, px, py, bounds, circles, boxes, best)
            _try(bx, y0 - eps, px, py, bounds, circles, boxes, best)
            _try(bx, y1 + eps, px, py, bounds, circles, boxes, best)
    return best[0] > 0.0, best[1], best[2]


@compiled
def ring_search(px, py, bx, by, radii, ring, bounds, circles, boxes):  # pragma: no cover - compiled
    """:meth:`Obstacles._ring_search`: rings of ``ring`` (unit directions, ``(m, 2)``) at ``radii`` round the
    clamped point ``(bx, by)``, 20 radii at a time, each point clamped into the bounds; of the first batch
    holding a free point, the free point nearest ``(px, py)`` (the first of equals, in the reference's row
    order). Returns ``(found, x, y)``."""
    n = radii.shape[0]
    m = ring.shape[0]
    for start in range(0, n, 20):
        stop = min(start + 20, n)
        best = math.inf
        hx = 0.0
        hy = 0.0
        for i in range(start, stop):
            r = radii[i]
            for j in range(m):
                qx, qy = _clamped(bx + r * ring[j, 0], by + r * ring[j, 1], bounds)
                if point_free(qx, qy, bounds, circles, boxes):
                    d = math.hypot(qx - px, qy - py)
                    if d < best:
                        best = d
                        hx = qx
                        hy = qy
        if best < math.inf:
            return True, hx, hy
    return False, bx, by
