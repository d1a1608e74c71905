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

The candidate set is fixed per instance (directions × speeds, plus the command and a full stop), so a check
is a few NumPy array operations: about 40 µs for 10 robots on the development machine.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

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
        angles = np.linspace(0.0, 2 * math.pi, cfg.directions, endpoint=False)
        speeds = np.asarray(cfg.speeds) * self.max_speed
        fan = (speeds[:, None] * np.exp(1j * angles)[None, :]).ravel()
        self._fan = np.concatenate([[0.0 + 0.0j], fan])
        self._line = np.concatenate([[0.0], np.linspace(-1.0, 1.0, 2 * len(cfg.speeds) + 1)]) * self.max_speed

    def _candidates(self, requested: complex, heading: float) -> np.ndarray:
        if self.forward_only:
            return np.concatenate([[requested], self._line * complex(math.cos(heading), math.sin(heading))])
        return np.concatenate([[requested], self._fan])

    def _positions(self, p0: complex, v0: complex, u: np.ndarray) -> np.ndarray:
        """Our position at the sample times for each candidate velocity: (n_candidates, samples) complex."""
        t = self._t[None, :]
        dv = u - v0
        mag = np.abs(dv)
        ta = mag / self.max_accel  # time to reach the candidate velocity
        acc = np.where(mag > 1e-12, dv / np.maximum(mag, 1e-12) * self.max_accel, 0.0)[:, None]
        tc = np.minimum(t, ta[:, None])
        return p0 + v0 * t + 0.5 * acc * tc * tc + acc * tc * (t - tc)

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
        req = complex(float(requested[0]), float(requested[1]))
        others = np.asarray(others, dtype=float).reshape(-1, 2)
        if others.shape[0] == 0:
            return SafetyResult(req.real, req.imag, False, True, math.inf)
        ov = np.asarray(others_velocity, dtype=float).reshape(-1, 2)
        orad = np.asarray(others_radius, dtype=float).reshape(-1)
        if ov.shape != others.shape or orad.shape[0] != others.shape[0]:
            raise ValueError(
                f"others {others.shape}, others_velocity {ov.shape} and others_radius {orad.shape} must agree"
            )
        p0 = complex(float(position[0]), float(position[1]))
        v0 = complex(float(velocity[0]), float(velocity[1]))
        oz = others[:, 0] + 1j * others[:, 1]
        ovz = ov[:, 0] + 1j * ov[:, 1]
        limit = orad + self.radius + self.config.clearance  # (n,)
        d0 = np.abs(oz - p0)
        # only robots that could come within the limit during the horizon matter
        reach = d0 - (np.abs(ovz) + self.max_speed + abs(v0)) * self.config.horizon_s
        near = reach < limit
        if not near.any():
            return SafetyResult(req.real, req.imag, False, True, math.inf)
        oz, ovz, limit, d0 = oz[near], ovz[near], limit[near], d0[near]

        allowed = np.minimum(limit, d0)  # inside the clearance already: no closer than now
        contact = limit - self.config.clearance

        def penalties(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """Per candidate: the penetration penalty and the first violation time."""
            ours = self._positions(p0, v0, u)  # (c, s)
            theirs = oz[None, :] + ovz[None, :] * self._t[:, None]  # (s, n)
            d = np.abs(ours[:, :, None] - theirs[None, :, :])  # (c, s, n)
            depth = np.maximum(allowed - 1e-3 - d, 0.0) + 10.0 * np.maximum(contact - d, 0.0)
            bad = (depth > 0).any(axis=2)  # (c, s)
            first = np.where(bad.any(axis=1), self._t[np.argmax(bad, axis=1)], math.inf)
            return (depth * depth).sum(axis=(1, 2)), first

        p_req, t_req = penalties(np.array([req]))
        if p_req[0] == 0.0:
            return SafetyResult(req.real, req.imag, False, True, math.inf)
        ttv = float(t_req[0])
        cands = self._candidates(req, heading)[1:]
        pen, _ = penalties(cands)
        if bounds is not None:
            end = self._positions(p0, v0, cands)[:, -1]
            inside = (
                (end.real >= bounds[0]) & (end.real <= bounds[2]) & (end.imag >= bounds[1]) & (end.imag <= bounds[3])
            )
            if inside.any():
                pen = np.where(inside, pen, math.inf)
        cost = np.abs(cands - req)
        safe = pen == 0.0
        if safe.any():
            k = int(np.argmin(np.where(safe, cost, math.inf)))
        else:  # the least penetration (the request's distance breaks near-ties)
            k = int(np.argmin(pen + 1e-6 * cost))
        u = cands[k]
        return SafetyResult(float(u.real), float(u.imag), True, bool(safe[k]), ttv)
