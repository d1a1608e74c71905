"""The last line of collision avoidance: a velocity check below the path planner.

ERRT plans around where robots *will* be (their meeting points), but a plan is a path, not a promise: an
opponent that changes course, a robot that is already inside the planning clearance, or a waypoint handed to
Go2Point at speed can still end in contact. Every period, after Go2Point, :class:`VelocitySafety` simulates
the commanded velocity a short horizon ahead — our robot accelerating toward it at its traction limit, every
other robot at its tracked constant velocity — and when that motion would bring two centres closer than the
contact distance plus a clearance (or, for a robot already inside the clearance, any closer than now), it
replaces the command by the nearest velocity, from a fan of candidates, that does not. When every candidate
violates, it takes the one of least penetration (squared depth summed over the horizon, contact weighted ten
times): the best way out.

This is a dynamic-window style filter, the layer most modern SSL teams keep under their planners; the 2002
system had no such layer (its planner alone avoided robots). Measured on the crossing benchmark
(``ssl-soccer bench crossing``), see docs/benchmarks.md.

The candidate set is fixed per instance (directions × speeds, plus the command and a full stop). The check
runs compiled (:func:`~playbook_agent.navigation._kernels.safety_check`, see :mod:`sslenv._jit`): about
10 µs for 9 other robots when the request is safe and 36 µs when the fan is searched, against 104 µs and
389 µs for the NumPy reference (:meth:`VelocitySafety._penalties` and the rest of :meth:`VelocitySafety.check`,
which give the same results bit for bit and run without numba).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from playbook_agent.navigation import _kernels
from sslenv import _jit
from sslenv._fast import fast_init

__all__ = ["SafetyConfig", "SafetyResult", "VelocitySafety"]


@dataclass(frozen=True)
class SafetyConfig:
    """Parameters of the velocity check.

    Attributes:
        horizon_s: How far ahead motions are simulated (s).
        samples: Time samples over the horizon.
        clearance: Extra distance kept beyond contact (centre distance ``r_a + r_b``) (m).
        directions: Candidate directions in the fan.
        speeds: Candidate speeds as fractions of the robot's speed bound.
    """

    horizon_s: float = 0.6
    samples: int = 12
    clearance: float = 0.05
    directions: int = 24
    speeds: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.horizon_s) and self.horizon_s > 0):
            raise ValueError(f"horizon_s must be a finite time > 0 s, got {self.horizon_s!r}")
        if self.samples < 1:
            raise ValueError(f"samples must be >= 1, got {self.samples}")
        if not (math.isfinite(self.clearance) and self.clearance >= 0):
            raise ValueError(f"clearance must be a finite distance >= 0 m, got {self.clearance!r}")
        if self.directions < 4:
            raise ValueError(f"directions must be >= 4, got {self.directions}")
        if not self.speeds or any(not (0 < s <= 1) for s in self.speeds):
            raise ValueError(f"speeds must be fractions in (0, 1], got {self.speeds!r}")


@fast_init
@dataclass(frozen=True)
class SafetyResult:
    """The checked command.

    Attributes:
        vx: World-frame velocity x to command (m/s).
        vy: World-frame velocity y to command (m/s).
        changed: True when the requested velocity was unsafe and was replaced.
        safe: True when the returned velocity has no predicted violation within the horizon.
        time_to_violation: First predicted violation of the *requested* velocity (s); inf when safe.
    """

    vx: float
    vy: float
    changed: bool
    safe: bool
    time_to_violation: float


class VelocitySafety:
    """Velocity check for one robot.

    Args:
        max_speed: The robot's speed bound (m/s).
        max_accel: The robot's acceleration for the prediction (m/s²).
        radius: The robot's radius (m).
        config: Parameters.
        forward_only: The robot cannot move sideways (a diffbot): candidates lie along ``heading`` only.

    Example:
        >>> safety = VelocitySafety(max_speed=2.0, max_accel=3.0, radius=0.09)
        >>> # an opponent 0.8 m ahead drives at us at 1 m/s; we were asked to drive at it
        >>> r = safety.check((0.0, 0.0), (0.0, 0.0), (1.0, 0.0), [(0.8, 0.0)], [(-1.0, 0.0)], [0.09])
        >>> r.changed, r.safe
        (True, True)
    """

    def __init__(
        self,
        max_speed: float,
        max_accel: float,
        radius: float,
        config: SafetyConfig | None = None,
        forward_only: bool = False,
    ) -> None:
        for name, v in (("max_speed", max_speed), ("max_accel", max_accel), ("radius", radius)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        self.config = config if config is not None else SafetyConfig()
        self.max_speed = float(max_speed)
        self.max_accel = float(max_accel)
        self.radius = float(radius)
        self.forward_only = forward_only
        cfg = self.config
        self._t = np.linspace(cfg.horizon_s / cfg.samples, cfg.horizon_s, cfg.samples)
        self._boxes: dict[tuple[float, float, float, float] | None, np.ndarray] = {}  # bounds arrays, by bounds
        angles = np.linspace(0.0, 2 * math.pi, cfg.directions, endpoint=False)
        speeds = np.asarray(cfg.speeds) * self.max_speed
        fan = (speeds[:, None] * np.exp(1j * angles)[None, :]).ravel()
        fan = np.concatenate([[0.0 + 0.0j], fan])
        self._fan_x = np.ascontiguousarray(fan.real)
        self._fan_y = np.ascontiguousarray(fan.imag)
        self._line = np.concatenate([[0.0], np.linspace(-1.0, 1.0, 2 * len(cfg.speeds) + 1)]) * self.max_speed

    def _candidates(self, heading: float) -> tuple[np.ndarray, np.ndarray]:
        """The candidate velocities besides the request: x and y arrays (m/s)."""
        if self.forward_only:
            return self._line * math.cos(heading), self._line * math.sin(heading)
        return self._fan_x, self._fan_y

    def _accelerations(self, v0x: float, v0y: float, ux: np.ndarray, uy: np.ndarray):
        """Per candidate: the time to reach it from ``v0`` at the traction limit and the acceleration vector."""
        dvx = ux - v0x
        dvy = uy - v0y
        mag = np.sqrt(dvx * dvx + dvy * dvy)
        ta = mag / self.max_accel
        moving = mag > 1e-12
        safe_mag = np.where(moving, mag, 1.0)
        ax = np.where(moving, dvx / safe_mag * self.max_accel, 0.0)
        ay = np.where(moving, dvy / safe_mag * self.max_accel, 0.0)
        return ta, ax, ay

    def _positions(self, p0x: float, p0y: float, v0x: float, v0y: float, ux: np.ndarray, uy: np.ndarray):
        """Our position at the sample times for each candidate velocity: x and y, (n_candidates, samples)."""
        t = self._t[None, :]
        ta, ax, ay = self._accelerations(v0x, v0y, ux, uy)
        tc = np.minimum(t, ta[:, None])
        rest = t - tc
        ax, ay = ax[:, None], ay[:, None]
        px = p0x + v0x * t + 0.5 * ax * tc * tc + ax * tc * rest
        py = p0y + v0y * t + 0.5 * ay * tc * tc + ay * tc * rest
        return px, py

    def _penalties(self, p0x, p0y, v0x, v0y, ux, uy, ox, oy, ovx, ovy, allowed, contact, first_only):
        """Per candidate: the penetration penalty (squared depth summed in time-major order over the samples
        and the other robots, contact weighted ten times) and the first violation time (inf: none); the
        reference for the compiled :func:`~playbook_agent.navigation._kernels.safety_penalties`, operation for
        operation (with ``first_only`` only the first candidate, penalty 1.0 when it violates)."""
        if first_only:
            ux, uy = ux[:1], uy[:1]
        px, py = self._positions(p0x, p0y, v0x, v0y, ux, uy)  # (c, s)
        t = self._t[:, None]
        qx = ox[None, :] + ovx[None, :] * t  # (s, n)
        qy = oy[None, :] + ovy[None, :] * t
        ex = px[:, :, None] - qx[None, :, :]  # (c, s, n)
        ey = py[:, :, None] - qy[None, :, :]
        d = np.sqrt(ex * ex + ey * ey)
        depth = np.maximum(allowed - 1e-3 - d, 0.0) + 10.0 * np.maximum(contact - d, 0.0)
        bad = (depth > 0).any(axis=2)  # (c, s)
        first = np.where(bad.any(axis=1), self._t[np.argmax(bad, axis=1)], math.inf)
        if first_only:
            return np.where(first < math.inf, 1.0, 0.0), first
        sq = (depth * depth).reshape(depth.shape[0], -1)
        return np.cumsum(sq, axis=1)[:, -1], first  # a running sum: the compiled loop's order

    def check(
        self,
        position: Sequence[float],
        velocity: Sequence[float],
        requested: Sequence[float],
        others: Sequence[Sequence[float]] | np.ndarray,
        others_velocity: Sequence[Sequence[float]] | np.ndarray,
        others_radius: Sequence[float] | np.ndarray,
        heading: float = 0.0,
        bounds: tuple[float, float, float, float] | None = None,
    ) -> SafetyResult:
        """Check the requested world-frame velocity against the other robots.

        Args:
            position: Our position (m).
            velocity: Our velocity (m/s).
            requested: The velocity Go2Point asks for (m/s).
            others: Other robots' positions, shape (n, 2) (m).
            others_velocity: Their velocities, shape (n, 2) (m/s).
            others_radius: Their radii (m).
            heading: Our orientation (rad), used by forward-only robots.
            bounds: Rectangle ``(xmin, ymin, xmax, ymax)`` our centre must stay in (m); candidates that leave it
                before the horizon are ruled out unless nothing else is left.
        """
        rx, ry = float(requested[0]), float(requested[1])
        others = np.asarray(others, dtype=float).reshape(-1, 2)
        if others.shape[0] == 0:
            return SafetyResult(rx, ry, False, True, math.inf)
        ov = np.asarray(others_velocity, dtype=float).reshape(-1, 2)
        orad = np.asarray(others_radius, dtype=float).reshape(-1)
        if ov.shape != others.shape or orad.shape[0] != others.shape[0]:
            raise ValueError(
                f"others {others.shape}, others_velocity {ov.shape} and others_radius {orad.shape} must agree"
            )
        cfg = self.config
        p0x, p0y = float(position[0]), float(position[1])
        v0x, v0y = float(velocity[0]), float(velocity[1])
        if _jit.JIT:
            cx, cy = self._candidates(heading)
            keyed = bounds is None or type(bounds) is tuple
            box = self._boxes.get(bounds) if keyed else None
            if box is None:  # a robot's bounds are the field's: one array each
                box = np.array(bounds if bounds is not None else (math.nan,) * 4, dtype=float)
                if keyed and len(self._boxes) < 16:
                    self._boxes[bounds] = box
            changed, vx, vy, safe, ttv = _kernels.safety_check(
                p0x, p0y, v0x, v0y, rx, ry, others, ov, orad, self.radius, cfg.clearance, cfg.horizon_s,
                self.max_speed, self._t, self.max_accel, cx, cy, box,
            )  # fmt: skip
            return SafetyResult(float(vx), float(vy), bool(changed), bool(safe), float(ttv))
        # only robots that could come within the limit during the horizon matter (plain floats: a few robots)
        sqrt = math.sqrt
        own = self.max_speed + sqrt(v0x * v0x + v0y * v0y)
        keep = []
        for k, ((x, y), (vx, vy), r) in enumerate(zip(others.tolist(), ov.tolist(), orad.tolist())):
            dx, dy = x - p0x, y - p0y
            reach = sqrt(dx * dx + dy * dy) - (sqrt(vx * vx + vy * vy) + own) * cfg.horizon_s
            if reach < r + self.radius + cfg.clearance:
                keep.append(k)
        if not keep:
            return SafetyResult(rx, ry, False, True, math.inf)
        others, ov, orad = others[keep], ov[keep], orad[keep]
        ox, oy = np.ascontiguousarray(others[:, 0]), np.ascontiguousarray(others[:, 1])
        ovx, ovy = np.ascontiguousarray(ov[:, 0]), np.ascontiguousarray(ov[:, 1])
        limit = orad + self.radius + cfg.clearance
        ex, ey = ox - p0x, oy - p0y
        allowed = np.minimum(limit, np.sqrt(ex * ex + ey * ey))  # inside the clearance already: no closer than now
        contact = limit - cfg.clearance

        def penalties(ux: np.ndarray, uy: np.ndarray, first_only: bool) -> tuple[np.ndarray, np.ndarray]:
            return self._penalties(p0x, p0y, v0x, v0y, ux, uy, ox, oy, ovx, ovy, allowed, contact, first_only)

        p_req, t_req = penalties(np.array([rx]), np.array([ry]), True)
        if p_req[0] == 0.0:
            return SafetyResult(rx, ry, False, True, math.inf)
        ttv = float(t_req[0])
        cx, cy = self._candidates(heading)  # the fan starts with a full stop
        pen, _ = penalties(cx, cy, False)
        if bounds is not None:
            px, py = self._positions(p0x, p0y, v0x, v0y, cx, cy)
            ex_, ey_ = px[:, -1], py[:, -1]
            inside = (ex_ >= bounds[0]) & (ex_ <= bounds[2]) & (ey_ >= bounds[1]) & (ey_ <= bounds[3])
            if inside.any():
                pen = np.where(inside, pen, math.inf)
        dx, dy = cx - rx, cy - ry
        cost = np.sqrt(dx * dx + dy * dy)
        safe = pen == 0.0
        if safe.any():
            k = int(np.argmin(np.where(safe, cost, math.inf)))
        else:  # the least penetration (the request's distance breaks near-ties)
            k = int(np.argmin(pen + 1e-6 * cost))
        return SafetyResult(float(cx[k]), float(cy[k]), True, bool(safe[k]), ttv)
