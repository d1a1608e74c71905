"""Kalman filter pieces for the tracker (SPEC §7): planar constant velocity, orientation, rolling ball.

Every filter here is a constant-velocity Kalman filter with a continuous white-noise acceleration process
(spectral density ``q``, m²/s³ for positions, rad²/s³ for angles) and direct position measurements.

Why no NumPy matrices: with isotropic noise (the same ``q`` and measurement variance for x and y, the same
initial uncertainty) the 4-state filter on (x, y, vx, vy) splits into two independent 2-state filters whose
covariances evolve identically, because covariance propagation never looks at the data. So one 2 × 2
covariance — three floats — serves both axes *exactly*: the textbook 4 × 4 filter gives the same numbers
(a test checks it). On arrays this small the closed-form float arithmetic is about ten times faster than
NumPy's per-call overhead, and the tracker runs these filters for every object of every frame.

Known inputs (a commanded velocity, rolling friction) move the mean as a nonlinear model; the covariance
follows the constant-velocity Jacobian (an extended-Kalman-filter simplification that keeps x and y
independent).

Units: metres, seconds, radians.
"""

from __future__ import annotations

import math

from sslenv._jit import compiled

__all__ = [
    "GATE_CHI2_1DOF",
    "GATE_CHI2_2DOF",
    "AngleFilter",
    "BallFilter",
    "PlanarFilter",
    "noise_density",
    "wrap_angle",
]

GATE_CHI2_2DOF = 13.8155
"""χ² threshold with 2 degrees of freedom at 99.9 %: a planar detection beyond it is improbable."""
GATE_CHI2_1DOF = 10.828
"""χ² threshold with 1 degree of freedom at 99.9 %."""

_TWO_PI = 2.0 * math.pi
_isfinite = math.isfinite


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to [−π, π) (rad)."""
    return (angle + math.pi) % _TWO_PI - math.pi


def noise_density(sigma: float, interval_s: float) -> float:
    """Spectral density (unit²/s³) of a white-noise acceleration whose velocity random walk has standard
    deviation ``sigma`` (unit/s) after ``interval_s`` seconds: ``sigma² / interval_s``."""
    if not interval_s > 0:
        raise ValueError(f"interval_s must be > 0, got {interval_s!r}")
    return sigma * sigma / interval_s


def _capped(p11: float, p12: float, p22: float, max11: float, max22: float) -> tuple[float, float, float]:
    """A 2×2 covariance (p11, p12, p22) with its variances capped and the covariance kept consistent."""
    p11 = min(p11, max11)
    p22 = min(p22, max22)
    bound = math.sqrt(p11 * p22)
    return p11, min(max(p12, -bound), bound), p22


class PlanarFilter:
    """Constant-velocity Kalman filter of a point in the plane: state (x, y, vx, vy).

    x and y share one covariance ``[[p_pp, p_pv], [p_pv, p_vv]]`` (see the module docstring), so the full
    4 × 4 covariance is ``kron(I2, P)``.

    Args:
        x: Initial x (m).
        y: Initial y (m).
        vx: Initial x velocity (m/s).
        vy: Initial y velocity (m/s).
        position_variance: Initial variance of each position coordinate (m²).
        velocity_variance: Initial variance of each velocity coordinate (m²/s²).
    """

    __slots__ = ("x", "y", "vx", "vy", "p_pp", "p_pv", "p_vv")

    def __init__(
        self,
        x: float,
        y: float,
        vx: float = 0.0,
        vy: float = 0.0,
        position_variance: float = 1e-4,
        velocity_variance: float = 1.0,
    ) -> None:
        self.x = float(x)
        self.y = float(y)
        self.vx = float(vx)
        self.vy = float(vy)
        self.p_pp = float(position_variance)
        self.p_pv = 0.0
        self.p_vv = float(velocity_variance)

    def copy(self) -> PlanarFilter:
        """An independent copy."""
        other = PlanarFilter.__new__(type(self))
        other.x, other.y, other.vx, other.vy = self.x, self.y, self.vx, self.vy
        other.p_pp, other.p_pv, other.p_vv = self.p_pp, self.p_pv, self.p_vv
        return other

    # ------------------------------------------------------------------------------------ prediction
    def predict_covariance(self, dt: float, q: float) -> None:
        """Propagate only the covariance over ``dt`` (constant-velocity model, white acceleration density
        ``q``); for callers that move the mean themselves (a ball carried by a robot)."""
        if dt <= 0.0:
            return
        self.p_pp, self.p_pv, self.p_vv = _covariance(self.p_pp, self.p_pv, self.p_vv, dt, q)

    def predict(self, dt: float, q: float, ax: float = 0.0, ay: float = 0.0) -> None:
        """Advance by ``dt`` seconds with a known constant acceleration input.

        Args:
            dt: Time step (s, ≥ 0).
            q: Process noise: spectral density of the unknown acceleration (m²/s³).
            ax: Known x acceleration over the step (m/s²).
            ay: Known y acceleration over the step (m/s²).
        """
        if dt <= 0.0:
            return
        h = 0.5 * dt * dt
        self.x += self.vx * dt + ax * h
        self.y += self.vy * dt + ay * h
        self.vx += ax * dt
        self.vy += ay * dt
        self.predict_covariance(dt, q)

    def predict_toward_velocity(
        self,
        dt: float,
        q: float,
        target_vx: float,
        target_vy: float,
        max_accel: float,
        time_constant: float = 0.0,
    ) -> None:
        """Advance by ``dt`` while the velocity follows a commanded velocity (a velocity-controlled robot).

        The velocity approaches the target at most at ``max_accel`` (the traction limit); with
        ``time_constant`` > 0 it is a first-order lag, ``dv/dt = (target − v) / τ``, whose acceleration is
        capped at ``max_accel``; with 0 it is a pure rate limit (reaches the target as fast as traction
        allows).

        Args:
            dt: Time step (s).
            q: Process noise density (m²/s³).
            target_vx: Commanded world-frame x velocity (m/s).
            target_vy: Commanded world-frame y velocity (m/s).
            max_accel: Acceleration bound (m/s²); ``inf`` jumps to the target.
            time_constant: First-order response time τ (s); 0 for a pure rate limit.
        """
        if dt <= 0.0:
            return
        self.x, self.y, self.vx, self.vy = _toward_velocity(
            self.x, self.y, self.vx, self.vy, dt, target_vx, target_vy, max_accel, time_constant
        )
        self.predict_covariance(dt, q)

    def add_velocity_impulse(self, variance: float, elapsed: float) -> None:
        """Add the uncertainty of a sudden velocity change (a kick, a bounce, a collision) that happened
        ``elapsed`` seconds ago: ``P += variance · [[elapsed², elapsed], [elapsed, 1]]``.

        Args:
            variance: Variance of each velocity coordinate's jump (m²/s²).
            elapsed: Time since the jump (s).
        """
        self.p_pp += variance * elapsed * elapsed
        self.p_pv += variance * elapsed
        self.p_vv += variance

    def impulse_mahalanobis2(self, zx: float, zy: float, r: float, variance: float, elapsed: float) -> float:
        """:meth:`mahalanobis2` as it would be after :meth:`add_velocity_impulse` (without changing anything)."""
        ex, ey = zx - self.x, zy - self.y
        return (ex * ex + ey * ey) / (self.p_pp + variance * elapsed * elapsed + r)

    def stop(self) -> None:
        """Set the velocity estimate to zero (its uncertainty stays): an object no longer extrapolated."""
        self.vx = 0.0
        self.vy = 0.0

    def cap_covariance(self, max_position_variance: float, max_velocity_variance: float) -> None:
        """Bound the covariance (keeps it finite and positive semi-definite during long dropouts)."""
        self.p_pp, self.p_pv, self.p_vv = _capped(
            self.p_pp, self.p_pv, self.p_vv, max_position_variance, max_velocity_variance
        )

    # ------------------------------------------------------------------------------------ measurement
    def mahalanobis2(self, zx: float, zy: float, r: float) -> float:
        """Squared Mahalanobis distance of a position measurement (χ² with 2 dof if the model holds).

        Args:
            zx: Measured x (m).
            zy: Measured y (m).
            r: Measurement variance of each coordinate (m²).
        """
        ex, ey = zx - self.x, zy - self.y
        return (ex * ex + ey * ey) / (self.p_pp + r)

    def update(self, zx: float, zy: float, r: float) -> bool:
        """Fuse a position measurement.

        Args:
            zx: Measured x (m).
            zy: Measured y (m).
            r: Measurement variance of each coordinate (m²).

        Returns:
            False (and no change) when the measurement is not finite, else True.
        """
        if not (_isfinite(zx) and _isfinite(zy) and _isfinite(r)) or r < 0.0:
            return False
        a, b = self.p_pp, self.p_pv
        s = a + r
        if s <= 0.0:
            return False
        ka, kb = a / s, b / s
        ex, ey = zx - self.x, zy - self.y
        self.x += ka * ex
        self.y += ka * ey
        self.vx += kb * ex
        self.vy += kb * ey
        self.p_pp = a - ka * a
        self.p_pv = b - ka * b
        self.p_vv -= kb * b
        return True

    # ------------------------------------------------------------------------------------ read-out
    @property
    def position_sigma(self) -> float:
        """Standard deviation of each position coordinate (m)."""
        return math.sqrt(max(self.p_pp, 0.0))

    @property
    def velocity_sigma(self) -> float:
        """Standard deviation of each velocity coordinate (m/s)."""
        return math.sqrt(max(self.p_vv, 0.0))

    @property
    def speed(self) -> float:
        """Estimated speed (m/s)."""
        return math.hypot(self.vx, self.vy)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(x={self.x:.4f}, y={self.y:.4f}, vx={self.vx:.3f}, vy={self.vy:.3f}, "
            f"sigma_p={self.position_sigma:.4f}, sigma_v={self.velocity_sigma:.3f})"
        )


class BallFilter(PlanarFilter):
    """A rolling ball: constant velocity with rolling friction.

    The prediction decelerates the ball at ``rolling_decel`` along its velocity and stops it at zero speed
    (friction never reverses it). The process noise is chosen per call by the caller: large near robots
    (kicks, dribbling, deflections), small for a ball rolling free.

    Args:
        x: Initial x (m).
        y: Initial y (m).
        vx: Initial x velocity (m/s).
        vy: Initial y velocity (m/s).
        position_variance: Initial position variance (m²).
        velocity_variance: Initial velocity variance (m²/s²).
        rolling_decel: Rolling deceleration (m/s², ≥ 0).
    """

    __slots__ = ("rolling_decel",)

    def __init__(
        self,
        x: float,
        y: float,
        vx: float = 0.0,
        vy: float = 0.0,
        position_variance: float = 1e-4,
        velocity_variance: float = 1.0,
        rolling_decel: float = 0.245,
    ) -> None:
        super().__init__(x, y, vx, vy, position_variance, velocity_variance)
        if not (rolling_decel >= 0.0 and math.isfinite(rolling_decel)):
            raise ValueError(f"rolling_decel must be a finite number >= 0, got {rolling_decel!r}")
        self.rolling_decel = float(rolling_decel)

    def copy(self) -> BallFilter:
        """An independent copy."""
        other = super().copy()
        assert isinstance(other, BallFilter)
        other.rolling_decel = self.rolling_decel
        return other

    def predict(self, dt: float, q: float, ax: float = 0.0, ay: float = 0.0) -> None:
        """Advance by ``dt`` with rolling friction (plus an optional known acceleration).

        Args:
            dt: Time step (s).
            q: Process noise density (m²/s³).
            ax: Extra known x acceleration (m/s²), applied as a constant over ``dt``.
            ay: Extra known y acceleration (m/s²).
        """
        if dt <= 0.0:
            return
        if ax != 0.0 or ay != 0.0:
            super().predict(dt, q, ax, ay)
            return
        vx, vy = self.vx, self.vy
        speed = math.hypot(vx, vy)
        d = self.rolling_decel
        if speed <= 0.0 or d <= 0.0:
            self.x += vx * dt
            self.y += vy * dt
        else:
            t = speed / d  # time to stop
            if t > dt:
                t = dt
            travel = speed * t - 0.5 * d * t * t
            k = travel / speed
            self.x += vx * k
            self.y += vy * k
            keep = (speed - d * t) / speed
            self.vx = vx * keep
            self.vy = vy * keep
        self.predict_covariance(dt, q)


class AngleFilter:
    """Constant-velocity Kalman filter of an orientation: state (θ, ω).

    θ is kept continuous (unwrapped); innovations are wrapped, so a detection at −π + ε matches a track at
    π − ε. Read the wrapped value from :attr:`angle`.

    Args:
        theta: Initial orientation (rad).
        omega: Initial angular velocity (rad/s).
        angle_variance: Initial orientation variance (rad²).
        rate_variance: Initial angular-velocity variance (rad²/s²).
    """

    __slots__ = ("theta", "omega", "p_aa", "p_aw", "p_ww")

    def __init__(
        self, theta: float, omega: float = 0.0, angle_variance: float = 1e-4, rate_variance: float = 4.0
    ) -> None:
        self.theta = float(theta)
        self.omega = float(omega)
        self.p_aa = float(angle_variance)
        self.p_aw = 0.0
        self.p_ww = float(rate_variance)

    def copy(self) -> AngleFilter:
        """An independent copy."""
        other = AngleFilter.__new__(AngleFilter)
        other.theta, other.omega = self.theta, self.omega
        other.p_aa, other.p_aw, other.p_ww = self.p_aa, self.p_aw, self.p_ww
        return other

    def predict_covariance(self, dt: float, q: float) -> None:
        """Propagate only the covariance over ``dt`` (density ``q``, rad²/s³)."""
        if dt <= 0.0:
            return
        self.p_aa, self.p_aw, self.p_ww = _covariance(self.p_aa, self.p_aw, self.p_ww, dt, q)

    def predict(self, dt: float, q: float, alpha: float = 0.0) -> None:
        """Advance by ``dt`` with a known constant angular acceleration ``alpha`` (rad/s²).

        Args:
            dt: Time step (s).
            q: Process noise density (rad²/s³).
            alpha: Known angular acceleration (rad/s²).
        """
        if dt <= 0.0:
            return
        self.theta += self.omega * dt + 0.5 * alpha * dt * dt
        self.omega += alpha * dt
        self.predict_covariance(dt, q)

    def predict_toward_rate(
        self, dt: float, q: float, target_omega: float, max_alpha: float, time_constant: float = 0.0
    ) -> None:
        """Advance by ``dt`` while ω follows a commanded rate (see
        :meth:`PlanarFilter.predict_toward_velocity`).

        Args:
            dt: Time step (s).
            q: Process noise density (rad²/s³).
            target_omega: Commanded angular velocity (rad/s).
            max_alpha: Angular acceleration bound (rad/s²); ``inf`` jumps to the target.
            time_constant: First-order response time (s); 0 for a pure rate limit.
        """
        if dt <= 0.0:
            return
        self.theta, self.omega = _toward_rate(self.theta, self.omega, dt, target_omega, max_alpha, time_constant)
        self.predict_covariance(dt, q)

    def stop(self) -> None:
        """Set the angular velocity estimate to zero (its uncertainty stays)."""
        self.omega = 0.0

    def cap_covariance(self, max_angle_variance: float, max_rate_variance: float) -> None:
        """Bound the covariance (keeps it finite and positive semi-definite)."""
        self.p_aa, self.p_aw, self.p_ww = _capped(
            self.p_aa, self.p_aw, self.p_ww, max_angle_variance, max_rate_variance
        )

    def mahalanobis2(self, z: float, r: float) -> float:
        """Squared Mahalanobis distance of an orientation measurement ``z`` (rad) with variance ``r``."""
        e = wrap_angle(z - self.theta)
        return e * e / (self.p_aa + r)

    def update(self, z: float, r: float) -> bool:
        """Fuse an orientation measurement (rad, any wrapping) with variance ``r`` (rad²).

        Returns:
            False (and no change) when the measurement is not finite, else True.
        """
        if not (_isfinite(z) and _isfinite(r)) or r < 0.0:
            return False
        a, b = self.p_aa, self.p_aw
        s = a + r
        if s <= 0.0:
            return False
        ka, kb = a / s, b / s
        e = (z - self.theta + math.pi) % _TWO_PI - math.pi
        self.theta += ka * e
        self.omega += kb * e
        self.p_aa = a - ka * a
        self.p_aw = b - ka * b
        self.p_ww -= kb * b
        return True

    @property
    def angle(self) -> float:
        """Orientation wrapped to [−π, π) (rad)."""
        return wrap_angle(self.theta)

    @property
    def angle_sigma(self) -> float:
        """Standard deviation of the orientation (rad)."""
        return math.sqrt(max(self.p_aa, 0.0))

    def __repr__(self) -> str:
        return f"AngleFilter(theta={self.theta:.4f}, omega={self.omega:.3f}, sigma={self.angle_sigma:.4f})"


# ------------------------------------------------------------------------------ the predictions' arithmetic
# Module functions on floats, compiled when numba is there (sslenv._jit), so that the tracker's compiled
# command integration (sslenv.tracking._kernels) runs exactly the filters' own arithmetic.


@compiled
def _covariance(p11: float, p12: float, p22: float, dt: float, q: float) -> tuple[float, float, float]:
    """A constant-velocity 2 × 2 covariance propagated over ``dt`` (> 0) with white-acceleration density ``q``."""
    dt2 = dt * dt
    return p11 + (2.0 * p12 * dt + p22 * dt2 + q * dt2 * dt / 3.0), p12 + p22 * dt + q * dt2 / 2.0, p22 + q * dt


@compiled
def _toward_velocity(
    x: float, y: float, vx: float, vy: float, dt: float, target_vx: float, target_vy: float, max_accel: float,
    time_constant: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """The mean of :meth:`PlanarFilter.predict_toward_velocity` over ``dt`` (> 0): new ``(x, y, vx, vy)``."""
    dx, dy = target_vx - vx, target_vy - vy
    need = math.sqrt(dx * dx + dy * dy)
    if need < 1e-12:
        return x + vx * dt, y + vy * dt, vx, vy
    ux, uy = dx / need, dy / need
    # phase 1: accelerate at the limit until the gap closes (τ = 0) or the lag takes over (τ > 0)
    lag_gap = max_accel * time_constant
    if max_accel == math.inf:
        t1 = 0.0
        if time_constant <= 0.0:
            vx, vy = target_vx, target_vy
            need = 0.0
    else:
        t1 = (need - lag_gap) / max_accel if need > lag_gap else 0.0
        t1 = min(t1, dt)
    if t1 > 0.0:
        h = 0.5 * max_accel * t1 * t1
        x += vx * t1 + ux * h
        y += vy * t1 + uy * h
        vx += ux * max_accel * t1
        vy += uy * max_accel * t1
        need -= max_accel * t1
    rest = dt - t1
    if rest > 0.0:
        if time_constant > 0.0 and need > 0.0:
            # phase 2: exponential approach v = target − gap·e^(−t/τ)
            decay = math.exp(-rest / time_constant)
            gx, gy = ux * need, uy * need
            x += target_vx * rest - gx * time_constant * (1.0 - decay)
            y += target_vy * rest - gy * time_constant * (1.0 - decay)
            vx = target_vx - gx * decay
            vy = target_vy - gy * decay
        else:
            x += vx * rest
            y += vy * rest
    return x, y, vx, vy


@compiled
def _toward_rate(
    theta: float, omega: float, dt: float, target_omega: float, max_alpha: float, time_constant: float
) -> tuple[float, float]:
    """The mean of :meth:`AngleFilter.predict_toward_rate` over ``dt`` (> 0): new ``(theta, omega)``."""
    need = target_omega - omega
    th = theta
    if max_alpha == math.inf and time_constant <= 0.0:
        omega = target_omega
        need = 0.0
    t1 = 0.0
    if need != 0.0 and max_alpha != math.inf:
        gap = abs(need) - max_alpha * time_constant
        if gap > 0.0:
            t1 = min(gap / max_alpha, dt)
            a = max_alpha if need > 0 else -max_alpha
            th += omega * t1 + 0.5 * a * t1 * t1
            omega += a * t1
            need = target_omega - omega
    rest = dt - t1
    if rest > 0.0:
        if time_constant > 0.0 and need != 0.0:
            decay = math.exp(-rest / time_constant)
            th += target_omega * rest - need * time_constant * (1.0 - decay)
            omega = target_omega - need * decay
        else:
            th += omega * rest
    return th, omega
