"""Reference times for a move: lower bounds on what any controller can achieve (the benchmark's yardstick).

The robot is a traction-circle point mass: ``|a| <= a_max`` (the norm, any direction), ``|v| <= v_max``;
it starts at ``p0`` with velocity ``v0`` and must end at rest at ``p1``. Its orientation is a second,
independent 1D system with ``|α| <= alpha_max``, ``|ω| <= omega_max``.

:func:`translation_time_bound` is a **lower bound** on the minimum time of the point mass, and it is
**exact** when the start is at rest (or moving along the line to the target): the straight-line trapezoid
is then the time-optimal motion. With a start velocity across the line it is the *projection bound*: any
feasible 2D motion, seen along a unit direction ``n``, is a feasible 1D motion with ``|a·n| <= a_max`` and
``|v·n| <= v_max`` from ``(p0·n, v0·n)`` to ``(p1·n, 0)``, so it takes at least the 1D time-optimal time
along ``n``. The bound is the largest of these over ``n`` (a sweep plus a local refinement; any ``n`` gives a
valid bound, so an imperfect maximisation only loosens it). It is not the exact minimum time in that case
(the optimal 2D control turns its direction during the move); it is a bound from below.

:func:`rotation_time_bound` is the exact time-optimal rotation (the quicker way round), and
:func:`pose_time_bound` the later of the two: a pose cannot be reached before either part is done.
"""

from __future__ import annotations

import math

from playbook_agent.motion.sync_2d import wrap_angle
from playbook_agent.motion.trapezoid import _time, check_limits

__all__ = ["translation_time_bound", "rotation_time_bound", "pose_time_bound"]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _finite(name: str, *values: float) -> None:
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise ValueError(f"{name} must be finite numbers, got {values!r}")


def _projected_time(angle: float, dx: float, dy: float, vx: float, vy: float, a: float, vm: float) -> float:
    c, s = math.cos(angle), math.sin(angle)
    return _time(c * dx + s * dy, c * vx + s * vy, 0.0, a, vm)


def translation_time_bound(
    position: tuple[float, float],
    velocity: tuple[float, float],
    target: tuple[float, float],
    a_max: float,
    v_max: float,
    *,
    directions: int = 64,
) -> float:
    """Lower bound on the time a point mass needs from ``(position, velocity)`` to rest at ``target`` (s).

    Exact for a start at rest or a start velocity along the line to the target; otherwise the projection
    bound described in the module docstring.

    Args:
        position: Start position (m).
        velocity: Start velocity (m/s), ``|velocity| <= v_max`` (above it, the bound assumes the 1D
            convention of braking to the bound first along each direction).
        target: Target position (m).
        a_max: Traction limit, the bound on ``|a|`` (m/s²).
        v_max: Speed bound (m/s).
        directions: Projection directions swept over [0, π) before the local refinement.

    Raises:
        ValueError: for NaN/infinite inputs or non-positive limits.
    """
    x0, y0 = float(position[0]), float(position[1])
    vx, vy = float(velocity[0]), float(velocity[1])
    x1, y1 = float(target[0]), float(target[1])
    _finite("position, velocity and target", x0, y0, vx, vy, x1, y1)
    check_limits(a_max, v_max)
    dx, dy = x1 - x0, y1 - y0
    dist = math.hypot(dx, dy)
    speed = math.hypot(vx, vy)
    if speed == 0.0 or (dist > 0.0 and abs(dx * vy - dy * vx) <= 1e-12 * dist * speed):
        # exact: the straight line (both the displacement and the velocity lie along it)
        if dist > 0.0:
            return _time(dist, (dx * vx + dy * vy) / dist, 0.0, a_max, v_max)
        return _time(0.0, speed, 0.0, a_max, v_max)
    a, vm = float(a_max), float(v_max)
    step = math.pi / directions
    samples = [(_projected_time(k * step, dx, dy, vx, vy, a, vm), k * step) for k in range(directions)]
    best, at = max(samples)
    # golden-section refinement around the best sampled direction (keeps the best value it evaluates)
    lo, hi = at - step, at + step
    m1 = hi - _GOLDEN * (hi - lo)
    m2 = lo + _GOLDEN * (hi - lo)
    f1 = _projected_time(m1, dx, dy, vx, vy, a, vm)
    f2 = _projected_time(m2, dx, dy, vx, vy, a, vm)
    for _ in range(40):
        if f1 > f2:
            hi, m2, f2 = m2, m1, f1
            m1 = hi - _GOLDEN * (hi - lo)
            f1 = _projected_time(m1, dx, dy, vx, vy, a, vm)
        else:
            lo, m1, f1 = m1, m2, f2
            m2 = lo + _GOLDEN * (hi - lo)
            f2 = _projected_time(m2, dx, dy, vx, vy, a, vm)
        best = max(best, f1, f2)
    return best


def rotation_time_bound(theta0: float, omega0: float, theta1: float, alpha_max: float, omega_max: float) -> float:
    """Time-optimal rotation from ``(theta0, omega0)`` to rest at ``theta1`` (any multiple of 2π), the
    quicker way round (s). Exact.

    Raises:
        ValueError: for NaN/infinite inputs or non-positive limits.
    """
    _finite("theta0, omega0 and theta1", theta0, omega0, theta1)
    check_limits(alpha_max, omega_max)
    delta = wrap_angle(float(theta1) - float(theta0))
    other = delta - 2.0 * math.pi if delta > 0 else delta + 2.0 * math.pi
    return min(
        _time(delta, float(omega0), 0.0, float(alpha_max), float(omega_max)),
        _time(other, float(omega0), 0.0, float(alpha_max), float(omega_max)),
    )


def pose_time_bound(
    pose: tuple[float, float, float],
    velocity: tuple[float, float, float],
    target: tuple[float, float, float],
    a_max: float,
    v_max: float,
    alpha_max: float,
    omega_max: float,
) -> float:
    """Lower bound on the time to reach a pose at rest: the later of the translation and rotation bounds (s).

    Args:
        pose: Start (x, y, θ) (m, m, rad).
        velocity: Start (vx, vy, ω), world frame (m/s, m/s, rad/s).
        target: Target (x, y, θ).
        a_max: Traction limit (m/s²).
        v_max: Speed bound (m/s).
        alpha_max: Angular acceleration bound (rad/s²).
        omega_max: Angular speed bound (rad/s).
    """
    t_move = translation_time_bound(pose[0:2], velocity[0:2], target[0:2], a_max, v_max)
    t_turn = rotation_time_bound(pose[2], velocity[2], target[2], alpha_max, omega_max)
    return max(t_move, t_turn)
