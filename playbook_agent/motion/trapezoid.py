"""The 1D time-optimal trapezoidal profile (SPEC §8, the paper's section 2.1 "Motion Control").

A point on a line with ``|a| <= a_max`` and ``|v| <= v_max`` goes from ``(x0, v0)`` to ``(x1, v1)`` as fast
as possible: accelerate at the limit, coast at the speed bound, brake at the limit ("trapezoid control").
When it moves away from the target, or cannot stop in time, the first part brakes and the profile
overshoots and comes back: that is the same rule with the other sign, so it needs no special case. A start
speed above the bound is first braked to the bound, then the rule applies from there.

The profile is a sequence of :class:`Segment` s of constant acceleration, each with its end time, the way a
bang-bang trajectory is built from parts. :func:`time_1d` is the closed-form duration of the same profile
without building it (used inside searches).

The safety factor belongs to the caller (Go2Point plans with ``a_max / DEFAULT_SAFETY_FACTOR``):
:func:`plan_1d` is exact for the limits it is given.

Example:
    >>> p = plan_1d(0.0, 0.0, 1.0, 0.0, a_max=2.0, v_max=10.0)  # a triangle: 1 m at 2 m/s²
    >>> round(p.duration, 6), round(p.velocity(p.duration / 2), 6)
    (1.414214, 1.414214)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sslenv._jit import compiled

__all__ = ["DEFAULT_SAFETY_FACTOR", "Segment", "Profile1D", "plan_1d", "time_1d", "check_limits"]

DEFAULT_SAFETY_FACTOR = 1.1
"""Go2Point plans with the traction limit divided by this (the 2002 team's factor)."""

_MIN_SEGMENT_S = 1e-12
_ROOT_SLACK = 1e-9  # relative rounding slack when choosing the root of the peak speed


def check_limits(a_max: float, v_max: float) -> None:
    """Raise ``ValueError`` unless both limits are finite and positive."""
    if not (isinstance(a_max, (int, float)) and math.isfinite(a_max) and a_max > 0):
        raise ValueError(f"a_max must be a finite number > 0 (m/s² or rad/s²), got {a_max!r}")
    if not (isinstance(v_max, (int, float)) and math.isfinite(v_max) and v_max > 0):
        raise ValueError(f"v_max must be a finite number > 0 (m/s or rad/s), got {v_max!r}")


def _check_state(**values: float) -> None:
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ValueError(f"{name} must be a finite number, got {value!r}")


@compiled
def _phases(d: float, v0: float, v1: float, a: float, vm: float) -> tuple[float, float, float, float, float, float]:
    """The profile's parts for a displacement ``d`` (no validation; ``a, vm > 0``, ``|v1| <= vm``).

    Returns:
        ``(t_pre, a_pre, t_ramp, s, t_coast, t_brake)``: an optional part braking a start speed above
        the bound (``t_pre`` s at ``a_pre``), then ``t_ramp`` s at ``s * a`` (``s`` = ±1), ``t_coast`` s at
        zero acceleration and ``t_brake`` s at ``-s * a``.
    """
    t_pre = a_pre = 0.0
    if v0 > vm:
        t_pre, a_pre = (v0 - vm) / a, -a
        d -= 0.5 * (v0 + vm) * t_pre
        v0 = vm
    elif v0 < -vm:
        t_pre, a_pre = (-vm - v0) / a, a
        d -= 0.5 * (v0 - vm) * t_pre
        v0 = -vm
    # displacement of going straight from v0 to v1 at the limit: with more, the first part accelerates
    # forward (s = +1), with less backward (s = -1)
    d_direct = (v0 + v1) * abs(v1 - v0) / (2.0 * a)
    s = 1.0 if d > d_direct else -1.0
    sv0, sv1 = s * v0, s * v1
    # peak speed (in the direction s) of a ramp-then-brake profile: vp² = s·a·d + (v0² + v1²)/2
    root = math.sqrt(max(s * a * d + 0.5 * (v0 * v0 + v1 * v1), 0.0))
    lowest = sv0 if sv0 > sv1 else sv1
    # the peak must be reached from both ends: s·vp >= max(s·v0, s·v1); take the quicker root that is
    peak = -root if -root >= lowest - _ROOT_SLACK * (abs(v0) + abs(v1)) else root
    if peak > vm:
        t_ramp = (vm - sv0) / a
        t_brake = (vm - sv1) / a
        coast = s * d - (2.0 * vm * vm - v0 * v0 - v1 * v1) / (2.0 * a)
        t_coast = coast / vm if coast > 0.0 else 0.0
    else:
        t_ramp = (peak - sv0) / a if peak > sv0 else 0.0
        t_brake = (peak - sv1) / a if peak > sv1 else 0.0
        t_coast = 0.0
    return t_pre, a_pre, t_ramp, s, t_coast, t_brake


@compiled
def _time(d: float, v0: float, v1: float, a: float, vm: float) -> float:
    """Unvalidated :func:`time_1d` for a displacement ``d`` (s): :func:`_phases` summed, the same arithmetic
    written out without building its tuple (the searches of Go2Point call this hundreds of times a frame;
    compiled, :mod:`sslenv._jit`)."""
    t_pre = 0.0
    if v0 > vm:
        t_pre = (v0 - vm) / a
        d -= 0.5 * (v0 + vm) * t_pre
        v0 = vm
    elif v0 < -vm:
        t_pre = (-vm - v0) / a
        d -= 0.5 * (v0 - vm) * t_pre
        v0 = -vm
    d_direct = (v0 + v1) * abs(v1 - v0) / (2.0 * a)
    s = 1.0 if d > d_direct else -1.0
    sv0, sv1 = s * v0, s * v1
    q = s * a * d + 0.5 * (v0 * v0 + v1 * v1)
    root = math.sqrt(q) if q > 0.0 else 0.0
    lowest = sv0 if sv0 > sv1 else sv1
    peak = -root if -root >= lowest - _ROOT_SLACK * (abs(v0) + abs(v1)) else root
    if peak > vm:
        coast = s * d - (2.0 * vm * vm - v0 * v0 - v1 * v1) / (2.0 * a)
        return t_pre + (vm - sv0) / a + (coast / vm if coast > 0.0 else 0.0) + (vm - sv1) / a
    return t_pre + ((peak - sv0) / a if peak > sv0 else 0.0) + 0.0 + ((peak - sv1) / a if peak > sv1 else 0.0)


def time_1d(x0: float, v0: float, x1: float, v1: float, a_max: float, v_max: float) -> float:
    """Duration of the time-optimal profile from ``(x0, v0)`` to ``(x1, v1)`` (s), in closed form.

    Equals ``plan_1d(...).duration`` without building the profile.

    Args:
        x0: Start position (m, or rad for rotations).
        v0: Start velocity (m/s); may exceed ``v_max`` (it is braked to the bound first).
        x1: Target position (m).
        v1: Target velocity (m/s), ``|v1| <= v_max``.
        a_max: Acceleration bound (m/s²), > 0.
        v_max: Speed bound (m/s), > 0.

    Raises:
        ValueError: for NaN/infinite inputs, non-positive limits or ``|v1| > v_max``.
    """
    _check_state(x0=x0, v0=v0, x1=x1, v1=v1)
    check_limits(a_max, v_max)
    _check_target_speed(v1, v_max)
    return _time(x1 - x0, v0, v1, a_max, v_max)


def _check_target_speed(v1: float, v_max: float) -> None:
    if abs(v1) > v_max * (1.0 + 1e-12):
        raise ValueError(f"target velocity {v1!r} exceeds the speed bound v_max={v_max!r}: expected |v1| <= v_max")


@dataclass(frozen=True, slots=True)
class Segment:
    """One part of constant acceleration.

    Attributes:
        t_start: Start time (s, from the start of the profile).
        t_end: End time (s).
        acceleration: Constant acceleration over the part (m/s²).
        x_start: Position at ``t_start`` (m).
        v_start: Velocity at ``t_start`` (m/s).
    """

    t_start: float
    t_end: float
    acceleration: float
    x_start: float
    v_start: float

    @property
    def duration(self) -> float:
        """Length of the part (s)."""
        return self.t_end - self.t_start

    @property
    def x_end(self) -> float:
        """Position at ``t_end`` (m)."""
        tau = self.t_end - self.t_start
        return self.x_start + tau * (self.v_start + 0.5 * self.acceleration * tau)

    @property
    def v_end(self) -> float:
        """Velocity at ``t_end`` (m/s)."""
        return self.v_start + self.acceleration * (self.t_end - self.t_start)


@dataclass(frozen=True, slots=True)
class Profile1D:
    """A time-optimal 1D profile: parts of constant acceleration, then the target state.

    Before ``t = 0`` the profile is evaluated at 0; after ``duration`` it continues from ``(x1, v1)`` at
    constant velocity ``v1`` (zero acceleration).

    Attributes:
        x0: Start position (m).
        v0: Start velocity (m/s).
        x1: Target position (m).
        v1: Target velocity (m/s).
        a_max: Acceleration bound it was planned with (m/s²).
        v_max: Speed bound it was planned with (m/s).
        segments: The parts, in time order, back to back from ``t = 0``.
        duration: End time of the last part (s); 0 when there is nothing to do.
    """

    x0: float
    v0: float
    x1: float
    v1: float
    a_max: float
    v_max: float
    segments: tuple[Segment, ...]
    duration: float

    @classmethod
    def stationary(cls, x: float = 0.0, v: float = 0.0, a_max: float = 1.0, v_max: float = 1.0) -> Profile1D:
        """A profile with nothing to do: it holds ``x`` (moving at ``v``) from ``t = 0``."""
        return cls(x, v, x, v, a_max, v_max, (), 0.0)

    # ---------------------------------------------------------------------------------------- scalar
    def state(self, t: float) -> tuple[float, float, float]:
        """``(position, velocity, acceleration)`` at time ``t`` (m, m/s, m/s²), scalar and fast."""
        if t >= self.duration:
            tau = t - self.duration
            return self.x1 + self.v1 * tau, self.v1, 0.0
        if t < 0.0:
            t = 0.0
        for seg in self.segments:
            if t < seg.t_end:
                tau = t - seg.t_start
                acc = seg.acceleration
                return seg.x_start + tau * (seg.v_start + 0.5 * acc * tau), seg.v_start + acc * tau, acc
        return self.x1, self.v1, 0.0  # pragma: no cover - t < duration always finds its part

    # ---------------------------------------------------------------------------------------- arrays
    def _arrays(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        starts = np.array([s.t_start for s in self.segments] + [self.duration])
        xs = np.array([s.x_start for s in self.segments] + [self.x1])
        vs = np.array([s.v_start for s in self.segments] + [self.v1])
        accs = np.array([s.acceleration for s in self.segments] + [0.0])
        tt = np.maximum(np.asarray(t, dtype=float), 0.0)
        k = np.clip(np.searchsorted(starts, tt, side="right") - 1, 0, len(starts) - 1)
        tau = tt - starts[k]
        acc = accs[k]
        return xs[k] + tau * (vs[k] + 0.5 * acc * tau), vs[k] + acc * tau, acc

    def position(self, t: float | np.ndarray) -> float | np.ndarray:
        """Position at time(s) ``t`` (m); vectorised over a NumPy array of times."""
        if isinstance(t, (int, float)):
            return self.state(float(t))[0]
        return self._arrays(t)[0]

    def velocity(self, t: float | np.ndarray) -> float | np.ndarray:
        """Velocity at time(s) ``t`` (m/s); vectorised over a NumPy array of times."""
        if isinstance(t, (int, float)):
            return self.state(float(t))[1]
        return self._arrays(t)[1]

    def acceleration(self, t: float | np.ndarray) -> float | np.ndarray:
        """Acceleration at time(s) ``t`` (m/s²); vectorised over a NumPy array of times."""
        if isinstance(t, (int, float)):
            return self.state(float(t))[2]
        return self._arrays(t)[2]


def _build(x0: float, v0: float, x1: float, v1: float, a: float, vm: float) -> Profile1D:
    """Unvalidated :func:`plan_1d`."""
    t_pre, a_pre, t_ramp, s, t_coast, t_brake = _phases(x1 - x0, v0, v1, a, vm)
    segments: list[Segment] = []
    t, x, v = 0.0, x0, v0
    for duration, acc in ((t_pre, a_pre), (t_ramp, s * a), (t_coast, 0.0), (t_brake, -s * a)):
        if duration > _MIN_SEGMENT_S:
            end = t + duration
            segments.append(Segment(t, end, acc, x, v))
            x += duration * (v + 0.5 * acc * duration)
            v += acc * duration
            t = end
    return Profile1D(x0, v0, x1, v1, a, vm, tuple(segments), t)


def plan_1d(x0: float, v0: float, x1: float, v1: float, a_max: float, v_max: float) -> Profile1D:
    """The time-optimal profile from ``(x0, v0)`` to ``(x1, v1)`` under ``|a| <= a_max``, ``|v| <= v_max``.

    Args:
        x0: Start position (m, or rad for rotations).
        v0: Start velocity (m/s); a speed above ``v_max`` is braked to the bound first.
        x1: Target position (m).
        v1: Target velocity (m/s), ``|v1| <= v_max``.
        a_max: Acceleration bound (m/s²), > 0. Exact: apply any safety factor before calling.
        v_max: Speed bound (m/s), > 0.

    Returns:
        The profile; its ``duration`` equals :func:`time_1d` of the same arguments.

    Raises:
        ValueError: for NaN/infinite inputs, non-positive limits or ``|v1| > v_max``.
    """
    _check_state(x0=x0, v0=v0, x1=x1, v1=v1)
    check_limits(a_max, v_max)
    _check_target_speed(v1, v_max)
    return _build(float(x0), float(v0), float(x1), float(v1), float(a_max), float(v_max))
