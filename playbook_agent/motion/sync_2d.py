"""Two synchronised 1D profiles for a traction-limited robot, and the rotation that ends with them (SPEC §8).

After the paper: a frame at the robot, rotated so that its x axis points at the target. The x axis then
carries the move; the y axis only cancels the start velocity across the line (and reaches a lateral target
velocity, if one is asked for). Each axis is a 1D time-optimal profile
(:mod:`playbook_agent.motion.trapezoid`); the acceleration and speed bounds are split between them,
``a_x = a·cos α``, ``a_y = a·sin α`` (and the speed bound alike, below), so that ``|a| <= a_max`` holds at
every instant, and ``α`` is chosen so that both axes finish together:

* ``method="exact"``: a binary search on ``α`` — start at π/4 and halve the step — until the two axis times
  agree within ``tolerance`` (1 ms), at most ``max_iterations`` steps (then the best split seen). The x
  time grows with ``α`` and the y time shrinks (for axes that start within their share of the speed bound),
  so the crossing also minimises the later of the two: the result is within ``tolerance`` of the best split.
* ``method="one_shot"``: the 2002 code's single proportional split from the axis times with the full
  bounds, ``cos α = tx / sqrt(tx² + ty²)``, ``sin α = ty / sqrt(tx² + ty²)``. The axes then generally do
  not finish together.

The speed bound is split the same way, ``v_x = v_max·cos β``, ``v_y = v_max·sin β``, with ``β = α`` except
where the target velocity needs a larger share on one axis (``β`` is then clamped to
``asin(|v1y| / v_max) <= β <= acos(|v1x| / v_max)``). Hence ``|v| <= v_max`` whenever each axis *starts* within
its share too (always so from rest). An axis that starts above its share is braked to it first (the 1D rule)
while the other may already run at its own share, so the speed can exceed ``v_max`` for a while; keeping each
start within its share instead would, for a start at full speed sideways, leave the forward axis a share of
almost nothing for the whole profile. Go2Point caps its command at ``v_max``, and replans every period.

An axis that finishes first holds its target state: at rest it waits, but with a target velocity it keeps
moving. With a target velocity the axes therefore meet the target together only as well as they are
synchronised (within ``|v1|·tolerance``). The exact split cannot always synchronise then: the 1D time jumps
where arriving at ``v1 != 0`` starts to need a reverse loop, and an axis already in its (moving) target state
takes no time whatever its share. ``Profile2D.synchronised`` reports it; each axis still reaches its own
target state. Ending at rest (Go2Point's default) the axis times are continuous and always meet.

:func:`plan_rotation` gives the orientation profile that finishes with the translation using the smallest
angular acceleration that does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from playbook_agent.motion.trapezoid import (
    _MIN_SEGMENT_S,
    Profile1D,
    _build,
    _check_target_speed,
    _phases,
    _time,
    check_limits,
)
from sslenv._jit import compiled

__all__ = ["Profile2D", "SyncMethod", "plan_2d", "plan_rotation", "wrap_angle", "DEFAULT_SYNC_TOLERANCE_S"]

SyncMethod = Literal["exact", "one_shot"]
DEFAULT_SYNC_TOLERANCE_S = 1e-3
"""The exact split stops when the two axis times agree within this (s)."""

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
_TINY = 1e-12
_METHODS = ("exact", "one_shot")


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to [-π, π) (rad)."""
    return (angle + math.pi) % _TWO_PI - math.pi


def _finite(name: str, *values: float) -> None:
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise ValueError(f"{name} must be finite numbers, got {values!r}")


@dataclass(frozen=True, slots=True)
class Profile2D:
    """A synchronised 2D translation profile.

    Attributes:
        origin: World position of the frame's origin, the start position (m).
        frame_angle: World angle of the frame's x axis, the direction to the target (rad).
        x_axis: Profile along the frame's x axis (m, from 0 at the origin).
        y_axis: Profile along the frame's y axis (m, from 0).
        split_angle: The acceleration split ``α``: the x axis got ``cos α`` of ``a_max``, the y axis ``sin α``
            (rad).
        speed_split_angle: The speed split ``β`` (``α`` unless the target velocity needs more room, see the
            module docstring) (rad).
        method: ``"exact"`` or ``"one_shot"``.
        duration: When the later axis finishes (s).
        synchronised: The axes finish within the tolerance of each other (or one axis has nothing to do).
    """

    origin: tuple[float, float]
    frame_angle: float
    x_axis: Profile1D
    y_axis: Profile1D
    split_angle: float
    speed_split_angle: float
    method: str
    duration: float
    synchronised: bool

    def _to_world(self, fx: float, fy: float) -> tuple[float, float]:
        c, s = math.cos(self.frame_angle), math.sin(self.frame_angle)
        return c * fx - s * fy, s * fx + c * fy

    def _to_world_array(self, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.frame_angle), math.sin(self.frame_angle)
        return np.stack([c * fx - s * fy, s * fx + c * fy], axis=-1)

    def state(self, t: float) -> tuple[float, float, float, float, float, float]:
        """World ``(x, y, vx, vy, ax, ay)`` at time ``t`` (m, m/s, m/s²), scalar and fast."""
        px, vx, ax = self.x_axis.state(t)
        py, vy, ay = self.y_axis.state(t)
        c, s = math.cos(self.frame_angle), math.sin(self.frame_angle)
        ox, oy = self.origin
        return (
            ox + c * px - s * py,
            oy + s * px + c * py,
            c * vx - s * vy,
            s * vx + c * vy,
            c * ax - s * ay,
            s * ax + c * ay,
        )

    def position(self, t: float | np.ndarray) -> tuple[float, float] | np.ndarray:
        """World position at time(s) ``t`` (m): a pair, or shape (n, 2) for an array of times."""
        if isinstance(t, (int, float)):
            px, py = self._to_world(self.x_axis.position(float(t)), self.y_axis.position(float(t)))
            return self.origin[0] + px, self.origin[1] + py
        return self._to_world_array(self.x_axis.position(t), self.y_axis.position(t)) + np.asarray(self.origin)

    def velocity(self, t: float | np.ndarray) -> tuple[float, float] | np.ndarray:
        """World velocity at time(s) ``t`` (m/s): a pair, or shape (n, 2)."""
        if isinstance(t, (int, float)):
            return self._to_world(self.x_axis.velocity(float(t)), self.y_axis.velocity(float(t)))
        return self._to_world_array(self.x_axis.velocity(t), self.y_axis.velocity(t))

    def acceleration(self, t: float | np.ndarray) -> tuple[float, float] | np.ndarray:
        """World acceleration at time(s) ``t`` (m/s²): a pair, or shape (n, 2)."""
        if isinstance(t, (int, float)):
            return self._to_world(self.x_axis.acceleration(float(t)), self.y_axis.acceleration(float(t)))
        return self._to_world_array(self.x_axis.acceleration(t), self.y_axis.acceleration(t))


@compiled
def _exact_split(
    dist: float,
    v0x: float,
    v0y: float,
    v1x: float,
    v1y: float,
    a: float,
    vm: float,
    lo: float,
    hi: float,
    tolerance: float,
    max_iterations: int,
) -> float:
    """The acceleration split by binary search on (0, π/2): the first guess π/4, then halving steps,
    until the axis times agree within ``tolerance`` (the best split seen after ``max_iterations``).
    (Go2Point's hottest loop: compiled, :mod:`sslenv._jit`.)"""
    low, high = 0.0, _HALF_PI
    alpha = 0.5 * _HALF_PI
    best_alpha, best_time = alpha, math.inf
    inf = math.inf
    slack = 1.0 + 1e-12
    s1x, s1y = abs(v1x), abs(v1y)
    for _ in range(max_iterations):
        beta = lo if alpha < lo else (hi if alpha > hi else alpha)
        ax, vx = a * math.cos(alpha), vm * math.cos(beta)
        ay, vy = a * math.sin(alpha), vm * math.sin(beta)
        tx = inf if ax <= 0.0 or vx <= 0.0 or s1x > vx * slack else _time(dist, v0x, v1x, ax, vx)
        ty = inf if ay <= 0.0 or vy <= 0.0 or s1y > vy * slack else _time(0.0, v0y, v1y, ay, vy)
        later = tx if tx > ty else ty
        if later < best_time:
            best_alpha, best_time = alpha, later
        if abs(tx - ty) <= tolerance:
            return alpha
        if tx > ty:  # x is the slower axis: give it more
            high = alpha
        else:
            low = alpha
        alpha = 0.5 * (low + high)
    return best_alpha


def plan_2d(
    position: tuple[float, float],
    velocity: tuple[float, float],
    target: tuple[float, float],
    target_velocity: tuple[float, float] = (0.0, 0.0),
    a_max: float = 3.5,
    v_max: float = 2.0,
    *,
    method: SyncMethod = "exact",
    tolerance: float = DEFAULT_SYNC_TOLERANCE_S,
    max_iterations: int = 60,
) -> Profile2D:
    """Synchronised 2D profile from ``(position, velocity)`` to ``(target, target_velocity)``.

    Args:
        position: Start position, world frame (m).
        velocity: Start velocity, world frame (m/s).
        target: Target position, world frame (m).
        target_velocity: Velocity at the target, world frame (m/s), ``|·| <= v_max``.
        a_max: Bound on the norm of the acceleration (m/s²). Exact: apply a safety factor before calling.
        v_max: Bound on the speed (m/s).
        method: ``"exact"`` (binary search on the split) or ``"one_shot"`` (the 2002 proportional split).
        tolerance: The exact split stops when the axis times agree within this (s).
        max_iterations: Most bisection steps of the exact split (it keeps the best split it saw).

    Returns:
        The profile; ``|a(t)| <= a_max`` at every instant, and ``|v(t)| <= v_max`` when each axis starts
        within its share of the speed bound (always so from rest; see the module docstring).

    Raises:
        ValueError: for NaN/infinite inputs, non-positive limits, ``|target_velocity| > v_max``, a target
            velocity at the bound with a start velocity across it (the other axis would get no speed), or
            an unknown method.
    """
    x0, y0 = float(position[0]), float(position[1])
    vx0, vy0 = float(velocity[0]), float(velocity[1])
    x1, y1 = float(target[0]), float(target[1])
    vx1, vy1 = float(target_velocity[0]), float(target_velocity[1])
    _finite("position, velocity, target and target_velocity", x0, y0, vx0, vy0, x1, y1, vx1, vy1)
    check_limits(a_max, v_max)
    if method not in _METHODS:
        raise ValueError(f"unknown synchronisation method {method!r}; expected one of {_METHODS}")
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise ValueError(f"tolerance must be a finite number of seconds > 0, got {tolerance!r}")
    _check_target_speed(math.hypot(vx1, vy1), v_max)
    return _plan_2d(x0, y0, vx0, vy0, x1, y1, vx1, vy1, float(a_max), float(v_max), method, tolerance, max_iterations)


@compiled
def _split(
    dist: float,
    c: float,
    s: float,
    vx0: float,
    vy0: float,
    vx1: float,
    vy1: float,
    a: float,
    vm: float,
    exact: bool,
    tolerance: float,
    max_iterations: int,
) -> tuple[float, float, float, float, bool, bool, float, float, bool]:
    """The velocities in the frame whose x axis is ``(c, s)``, which axes are idle, and the acceleration and
    speed splits ``α``, ``β``: ``(v0x, v0y, v1x, v1y, x_idle, y_idle, α, β, ok)``; ``ok`` False when a target
    velocity at the speed bound leaves the other axis no share (the caller reports it). Compiled; shared by
    :func:`_plan_2d` and :func:`_plan_2d_velocity`."""
    v0x, v0y = c * vx0 + s * vy0, c * vy0 - s * vx0
    v1x, v1y = c * vx1 + s * vy1, c * vy1 - s * vx1
    # an axis already in its target state needs no acceleration: it holds (or keeps) its velocity
    y_idle = abs(v0y - v1y) <= _TINY
    x_idle = dist <= _TINY and abs(v0x - v1x) <= _TINY
    # the speed split leaves each axis room for its target velocity (see the module docstring)
    lo = math.asin(min(abs(v1y) / vm, 1.0))
    hi = math.acos(min(abs(v1x) / vm, 1.0))
    if hi < lo:  # pragma: no cover - |v1| <= vm keeps this range non-empty
        lo = hi
    if (not y_idle and hi <= 1e-9) or (not x_idle and lo >= _HALF_PI - 1e-9):
        return v0x, v0y, v1x, v1y, x_idle, y_idle, 0.0, 0.0, False
    if y_idle:
        alpha = 0.0
    elif x_idle:
        alpha = _HALF_PI
    elif exact:
        alpha = _exact_split(dist, v0x, v0y, v1x, v1y, a, vm, lo, hi, tolerance, max_iterations)
    else:
        alpha = math.atan2(_time(0.0, v0y, v1y, a, vm), _time(dist, v0x, v1x, a, vm))
    beta = lo if alpha < lo else (hi if alpha > hi else alpha)
    return v0x, v0y, v1x, v1y, x_idle, y_idle, alpha, beta, True


def _plan_2d(
    x0: float,
    y0: float,
    vx0: float,
    vy0: float,
    x1: float,
    y1: float,
    vx1: float,
    vy1: float,
    a: float,
    vm: float,
    method: str,
    tolerance: float,
    max_iterations: int,
) -> Profile2D:
    """Unvalidated :func:`plan_2d` (the fast path Go2Point uses)."""
    dx, dy = x1 - x0, y1 - y0
    dist = math.hypot(dx, dy)
    if dist > 0.0:
        c, s = dx / dist, dy / dist
    else:  # at the target: any frame works; take one in which the y axis has nothing to do
        ex, ey = vx0 - vx1, vy0 - vy1
        norm = math.hypot(ex, ey)
        if norm <= _TINY:
            ex, ey = vx1, vy1
            norm = math.hypot(ex, ey)
        c, s = (ex / norm, ey / norm) if norm > _TINY else (1.0, 0.0)
    frame_angle = math.atan2(s, c)
    v0x, v0y, v1x, v1y, x_idle, y_idle, alpha, beta, ok = _split(
        dist, c, s, vx0, vy0, vx1, vy1, a, vm, method == "exact", tolerance, max_iterations
    )
    if not ok:
        raise ValueError(
            "a target velocity at the speed bound leaves the other axis no share of it, so the start "
            f"velocity across it cannot be cancelled (|target_velocity| = {math.hypot(v1x, v1y):.6g} m/s, "
            f"v_max = {vm:.6g} m/s): ask for a target speed below v_max"
        )
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    if x_idle:
        px = Profile1D.stationary(0.0, v1x, a * ca, vm * cb)
    else:
        px = _build(0.0, v0x, dist, v1x, a * ca, vm * cb)
    if y_idle:
        py = Profile1D.stationary(0.0, v1y, a * sa, vm * sb)
    else:
        py = _build(0.0, v0y, 0.0, v1y, a * sa, vm * sb)
    duration = px.duration if px.duration > py.duration else py.duration
    # an idle axis at rest can wait; one that keeps moving meets the target only at its own time (0)
    synchronised = (x_idle and v1x == 0.0) or (y_idle and v1y == 0.0) or abs(px.duration - py.duration) <= tolerance
    return Profile2D((x0, y0), frame_angle, px, py, alpha, beta, method, duration, synchronised)


def plan_rotation(
    theta0: float,
    omega0: float,
    theta1: float,
    duration: float,
    alpha_max: float,
    omega_max: float,
    *,
    tolerance: float = 1e-4,
) -> Profile1D:
    """The rotation to ``theta1`` (ending at rest) that finishes at ``duration`` with the least angular
    acceleration that does.

    The way round is the quicker one at ``alpha_max`` (from rest: the shorter angle). When even the
    time-optimal rotation needs longer than ``duration`` (or ``duration`` is 0), the time-optimal rotation
    is returned and its ``duration`` is that longer time.

    Args:
        theta0: Start orientation (rad).
        omega0: Start angular velocity (rad/s); above ``omega_max`` it is braked to the bound first.
        theta1: Target orientation (rad); any multiple of 2π away means the same.
        duration: Time the rotation should take: the translation's (s, >= 0).
        alpha_max: Angular acceleration bound (rad/s²).
        omega_max: Angular speed bound (rad/s).
        tolerance: Accuracy of the finishing time when it is stretched to ``duration`` (s).

    Returns:
        A 1D profile in angle, from ``theta0`` to ``theta0 + Δ`` (Δ the wrapped turn, not reduced further),
        whose ``a_max`` is the angular acceleration it uses.

    Raises:
        ValueError: for NaN/infinite inputs, a negative duration or non-positive limits.
    """
    _finite("theta0, omega0, theta1 and duration", theta0, omega0, theta1, duration)
    check_limits(alpha_max, omega_max)
    if duration < 0:
        raise ValueError(f"duration must be >= 0 s, got {duration!r}")
    return _plan_rotation(
        float(theta0), float(omega0), float(theta1), float(duration), float(alpha_max), float(omega_max), tolerance
    )


def _plan_rotation(
    theta0: float, omega0: float, theta1: float, duration: float, alpha_max: float, omega_max: float, tolerance: float
) -> Profile1D:
    """Unvalidated :func:`plan_rotation`."""
    delta = wrap_angle(theta1 - theta0)
    other = delta - _TWO_PI if delta > 0 else delta + _TWO_PI
    t_best = _time(delta, omega0, 0.0, alpha_max, omega_max)
    if omega0 != 0.0:  # spinning the other way round may be quicker than stopping and turning back
        t_other = _time(other, omega0, 0.0, alpha_max, omega_max)
        if t_other < t_best:
            delta, t_best = other, t_other
    if t_best <= _TINY:
        return Profile1D.stationary(theta0, 0.0, alpha_max, omega_max)
    if t_best >= duration - tolerance:
        return _build(theta0, omega0, theta0 + delta, 0.0, alpha_max, omega_max)
    hi = _least_acceleration(delta, omega0, duration, alpha_max, omega_max, tolerance)
    return _build(theta0, omega0, theta0 + delta, 0.0, hi, omega_max)


@compiled
def _least_acceleration(
    delta: float, omega0: float, duration: float, alpha_max: float, omega_max: float, tolerance: float
) -> float:
    """The least acceleration bound that still turns by ``delta`` within ``duration`` (the time shrinks as the
    bound grows), to ``tolerance``; compiled (:mod:`sslenv._jit`)."""
    hi = alpha_max
    lo = alpha_max
    found = False
    for _ in range(60):
        lo *= 0.25
        if _time(delta, omega0, 0.0, lo, omega_max) > duration:
            found = True
            break
    if not found:  # pragma: no cover - the time grows without bound as the acceleration shrinks
        lo = 0.0
    for _ in range(60):
        # geometric bisection: the acceleration wanted spans orders of magnitude (a tiny turn over a long
        # translation needs ~1e-16 rad/s²), and halving [lo, hi] linearly would not resolve it
        mid = math.sqrt(lo * hi) if lo > 0.0 else 0.5 * (lo + hi)
        t_mid = _time(delta, omega0, 0.0, mid, omega_max)
        if t_mid > duration:
            lo = mid
        else:
            hi = mid
            if duration - t_mid <= tolerance:
                break
    return hi


# ------------------------------------------------------------------------------------ Go2Point's fast path
# The velocity and duration of the profiles above at one time, without building them: the same arithmetic in
# the same order as :func:`_build`, :meth:`Profile1D.state`, :func:`_plan_2d`, :meth:`Profile2D.state` and
# :func:`_plan_rotation` (``tests/test_kernels.py`` checks they agree bit for bit), compiled
# (:mod:`sslenv._jit`). Go2Point calls these every control step and builds the profile objects only when
# :meth:`~playbook_agent.motion.go2point.Go2Point.follow` needs them.


@compiled
def _velocity_at(x0: float, v0: float, x1: float, v1: float, a: float, vm: float, t: float) -> tuple[float, float]:
    """``(velocity at t, duration)`` of ``_build(x0, v0, x1, v1, a, vm)``."""
    t_pre, a_pre, t_ramp, s, t_coast, t_brake = _phases(x1 - x0, v0, v1, a, vm)
    if t < 0.0:
        t = 0.0
    start, v = 0.0, v0
    out = v1
    found = False
    for duration, acc in ((t_pre, a_pre), (t_ramp, s * a), (t_coast, 0.0), (t_brake, -s * a)):
        if duration > _MIN_SEGMENT_S:
            end = start + duration
            if not found and t < end:
                out = v + acc * (t - start)
                found = True
            v += acc * duration
            start = end
    if t >= start:
        out = v1
    return out, start


@compiled
def _plan_2d_velocity(
    x0: float,
    y0: float,
    vx0: float,
    vy0: float,
    x1: float,
    y1: float,
    vx1: float,
    vy1: float,
    dist: float,
    a: float,
    vm: float,
    exact: bool,
    tolerance: float,
    max_iterations: int,
    t: float,
) -> tuple[float, float, float, bool]:
    """``(vx, vy, duration, ok)`` of ``_plan_2d(...)`` at time ``t``; ``dist`` is ``math.hypot(x1 - x0, y1 -
    y0)`` (CPython's, which numba's does not match to the last bit). ``ok`` False: at the target (``dist`` 0) or
    the target velocity's error case — call :func:`_plan_2d` instead."""
    if not dist > 0.0:
        return 0.0, 0.0, 0.0, False
    dx, dy = x1 - x0, y1 - y0
    c, s = dx / dist, dy / dist
    frame_angle = math.atan2(s, c)
    v0x, v0y, v1x, v1y, x_idle, y_idle, alpha, beta, ok = _split(
        dist, c, s, vx0, vy0, vx1, vy1, a, vm, exact, tolerance, max_iterations
    )
    if not ok:
        return 0.0, 0.0, 0.0, False
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    if x_idle:
        ux, dux = v1x, 0.0
    else:
        ux, dux = _velocity_at(0.0, v0x, dist, v1x, a * ca, vm * cb, t)
    if y_idle:
        uy, duy = v1y, 0.0
    else:
        uy, duy = _velocity_at(0.0, v0y, 0.0, v1y, a * sa, vm * sb, t)
    c, s = math.cos(frame_angle), math.sin(frame_angle)
    return c * ux - s * uy, s * ux + c * uy, dux if dux > duy else duy, True


@compiled
def _rotation_rate(
    theta0: float,
    omega0: float,
    theta1: float,
    duration: float,
    alpha_max: float,
    omega_max: float,
    tolerance: float,
    t: float,
) -> tuple[float, float]:
    """``(angular velocity at t, duration)`` of ``_plan_rotation(...)``."""
    delta = (theta1 - theta0 + math.pi) % _TWO_PI - math.pi
    other = delta - _TWO_PI if delta > 0 else delta + _TWO_PI
    t_best = _time(delta, omega0, 0.0, alpha_max, omega_max)
    if omega0 != 0.0:
        t_other = _time(other, omega0, 0.0, alpha_max, omega_max)
        if t_other < t_best:
            delta, t_best = other, t_other
    if t_best <= _TINY:
        return 0.0, 0.0
    if t_best >= duration - tolerance:
        return _velocity_at(theta0, omega0, theta0 + delta, 0.0, alpha_max, omega_max, t)
    hi = _least_acceleration(delta, omega0, duration, alpha_max, omega_max, tolerance)
    return _velocity_at(theta0, omega0, theta0 + delta, 0.0, hi, omega_max, t)
