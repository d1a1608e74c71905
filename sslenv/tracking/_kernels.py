"""The tracker's command integration compiled (see :mod:`sslenv._jit`).

Predicting our robots through the latency integrates every command sent since their last detection, one
piece per control period (:meth:`Tracker._move_commanded <sslenv.tracking.tracker.Tracker._move_commanded>`
packs the filters and calls :func:`move_commanded`): the world model does it for five robots every control
step. The loop calls the filters' own arithmetic (:func:`~sslenv.tracking.kalman._toward_velocity`,
:func:`~sslenv.tracking.kalman._toward_rate`, :func:`~sslenv.tracking.kalman._covariance`); compiled, it
returns what its Python source returns, bit for bit (``tests/test_kernels.py``), and without numba the
source itself runs.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv._jit import compiled
from sslenv.tracking.kalman import _covariance, _toward_rate, _toward_velocity

__all__ = ["move_commanded", "move_commanded_packed"]


@compiled
def _predict(s, dt, q, qw):  # pragma: no cover - compiled
    """``PlanarFilter.predict`` and ``AngleFilter.predict`` without inputs on the packed state ``s``."""
    if dt <= 0.0:
        return
    h = 0.5 * dt * dt
    s[0] += s[2] * dt + 0.0 * h
    s[1] += s[3] * dt + 0.0 * h
    s[2] += 0.0 * dt
    s[3] += 0.0 * dt
    s[4], s[5], s[6] = _covariance(s[4], s[5], s[6], dt, q)
    s[7] += s[8] * dt + 0.5 * 0.0 * dt * dt
    s[8] += 0.0 * dt
    s[9], s[10], s[11] = _covariance(s[9], s[10], s[11], dt, qw)


@compiled
def move_commanded(
    s, times, values, t0, t1, vmax, amax, wmax, alpha, lateral, tau, period, q, qw, q_opp, qw_opp, eps
):  # pragma: no cover - compiled
    """Integrate the commands ``values`` (n, 3) sent at ``times`` (n,) from ``t0`` to ``t1`` on the packed
    filter state ``s`` = ``(x, y, vx, vy, p_pp, p_pv, p_vv, theta, omega, p_aa, p_aw, p_ww)`` (in place)."""
    n = times.shape[0]
    t = t0
    i = np.searchsorted(times, t0 + eps, side="right") - 1
    if i < 0:  # before the first command: constant velocity
        end = times[0] if times[0] < t1 else t1
        _predict(s, end - t, q_opp, qw_opp)
        t = end
        i = 0
    while t < t1 - eps:
        start = times[i]
        if i + 1 < n:
            nxt = times[i + 1]
        else:  # the last command is held; the robot re-applies it in its own frame every period
            start += math.floor((t - start) / period + 1e-6) * period
            nxt = start + period
        end = nxt if nxt < t1 else t1
        ux = values[i, 0]
        uy = values[i, 1]
        uw = values[i, 2]
        if not lateral:
            uy = 0.0
        th0 = s[7] - s[8] * (t - start)
        cth, sth = math.cos(th0), math.sin(th0)
        tx, ty = cth * ux - sth * uy, sth * ux + cth * uy
        speed = math.sqrt(tx * tx + ty * ty)
        if speed > vmax:
            k = vmax / speed
            tx, ty = tx * k, ty * k
        if uw > wmax:
            uw = wmax
        elif uw < -wmax:
            uw = -wmax
        h = end - t
        if h > 0.0:
            s[0], s[1], s[2], s[3] = _toward_velocity(s[0], s[1], s[2], s[3], h, tx, ty, amax, tau)
            s[4], s[5], s[6] = _covariance(s[4], s[5], s[6], h, q)
            s[7], s[8] = _toward_rate(s[7], s[8], h, uw, alpha, tau)
            s[9], s[10], s[11] = _covariance(s[9], s[10], s[11], h, qw)
        t = end
        if i + 1 < n and end >= times[i + 1] - eps:
            i += 1
    if t < t1:
        _predict(s, t1 - t, q, qw)


@compiled
def move_commanded_packed(s, times, values, t0, t1, p):  # pragma: no cover - compiled
    """:func:`move_commanded` with its twelve parameters in one array ``p`` = ``(vmax, amax, wmax, alpha,
    lateral (0 or 1), tau, period, q, qw, q_opp, qw_opp, eps)``: a call from Python costs less with fewer
    arguments to convert."""
    move_commanded(
        s, times, values, t0, t1, p[0], p[1], p[2], p[3], p[4] != 0.0, p[5], p[6], p[7], p[8], p[9], p[10], p[11]
    )
