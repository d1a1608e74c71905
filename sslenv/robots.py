"""Robot specifications and wheel kinematics both ways (SPEC §2).

Velocities are robot-centric: ``vx`` toward the kicker, ``vy`` to the robot's left, ``omega``
counter-clockwise (m/s, m/s, rad/s). Wheel speeds are the wheels' rim speeds (m/s), positive when the
wheel drives the robot counter-clockwise about its centre (omni) or forward (diff).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

__all__ = ["RobotSpec", "omnibot", "diffbot", "team_specs", "TEAM_PRESETS"]

Drive = Literal["omni", "diff"]


@dataclass(frozen=True)
class RobotSpec:
    """One robot's body, limits and wheel geometry.

    Attributes:
        drive: ``"omni"`` (holonomic, 3 or 4 omni wheels) or ``"diff"`` (two wheels, no lateral motion).
        radius: Body radius (m).
        height: Body height (m), used for ball occlusion.
        mass: Body mass (kg).
        max_speed: Speed bound (m/s); an action of magnitude 1 commands this speed.
        max_accel: Traction limit (m/s²). Commanded accelerations above it make the wheels slip.
        max_angular_speed: Rotation speed bound while moving (rad/s).
        max_turn_in_place_speed: Rotation speed bound when not translating (rad/s); diffbots turn faster
            in place.
        max_angular_accel: Angular acceleration bound (rad/s²).
        wheel_angles: Angular positions of the wheels around the centre (rad, 0 = the kicker direction).
            For diffbots: ignored (the two wheels sit at ±90°).
        wheel_distance: Distance from the centre to each wheel's contact point (m).
        slip_factor: Fraction of the traction limit a slipping robot still achieves (0–1]: a controller
            that asks for more than ``max_accel`` tracks worse than one that respects it.
    """

    drive: Drive = "omni"
    radius: float = 0.09
    height: float = 0.15
    mass: float = 2.5
    max_speed: float = 2.0
    max_accel: float = 3.5
    max_angular_speed: float = 6.0
    max_turn_in_place_speed: float = 6.0
    max_angular_accel: float = 18.0
    wheel_angles: tuple[float, ...] = field(
        default_factory=lambda: (math.radians(60.0), math.radians(180.0), math.radians(300.0))
    )
    wheel_distance: float = 0.08
    slip_factor: float = 0.7

    def __post_init__(self) -> None:
        if self.drive not in ("omni", "diff"):
            raise ValueError(f"RobotSpec.drive must be 'omni' or 'diff', got {self.drive!r}")
        for attr in ("radius", "mass", "max_speed", "max_accel", "max_angular_speed", "max_angular_accel"):
            value = getattr(self, attr)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"RobotSpec.{attr} must be a finite number > 0, got {value!r}")
        if not 0 < self.slip_factor <= 1:
            raise ValueError(f"RobotSpec.slip_factor must be in (0, 1], got {self.slip_factor!r}")
        if self.drive == "omni" and len(self.wheel_angles) not in (3, 4):
            raise ValueError(f"an omnibot has 3 or 4 wheels, got {len(self.wheel_angles)} wheel angles")

    @property
    def is_diff(self) -> bool:
        """True for a differential-drive robot."""
        return self.drive == "diff"

    @property
    def peak_angular_speed(self) -> float:
        """The largest rotation speed the robot can reach (rad/s): turning in place for a diffbot. An action's
        ω = 1 commands this; the drive caps it at ``max_angular_speed`` while translating."""
        return max(self.max_angular_speed, self.max_turn_in_place_speed)

    @property
    def n_wheels(self) -> int:
        """Number of driven wheels."""
        return 2 if self.is_diff else len(self.wheel_angles)

    def wheel_matrix(self) -> np.ndarray:
        """Inverse-kinematics matrix ``M`` with ``wheels = M @ (vx, vy, omega)``; shape (n_wheels, 3)."""
        if self.is_diff:
            d = self.wheel_distance
            # left wheel at +y, right wheel at -y; both drive along +x.
            return np.array([[1.0, 0.0, -d], [1.0, 0.0, d]])
        rows = [[-math.sin(a), math.cos(a), self.wheel_distance] for a in self.wheel_angles]
        return np.array(rows)

    def wheel_speeds(self, vx: float, vy: float, omega: float) -> np.ndarray:
        """Wheel rim speeds (m/s) for a robot-frame body velocity (inverse kinematics).

        A diffbot cannot follow ``vy``; it is ignored.
        """
        return self.wheel_matrix() @ np.array([vx, 0.0 if self.is_diff else vy, omega])

    def body_velocity(self, wheels: Sequence[float] | np.ndarray) -> np.ndarray:
        """Robot-frame body velocity (vx, vy, omega) from wheel rim speeds (forward kinematics).

        Uses the least-squares solution for 4-wheel omnibots (whose wheel speeds are over-determined).

        Raises:
            ValueError: when the number of wheel speeds does not match the robot.
        """
        w = np.asarray(wheels, dtype=float).reshape(-1)
        if w.shape[0] != self.n_wheels:
            raise ValueError(f"expected {self.n_wheels} wheel speeds for a {self.drive}bot, got {w.shape[0]}")
        return self.forward_matrix() @ w

    def forward_matrix(self) -> np.ndarray:
        """Forward-kinematics matrix, shape (3, n_wheels): the pseudo-inverse of ``wheel_matrix``."""
        return np.linalg.pinv(self.wheel_matrix())

    @property
    def max_wheel_speed(self) -> float:
        """Largest wheel rim speed needed to reach ``max_speed`` in any direction or ``max_angular_speed``."""
        m = self.wheel_matrix()
        directions = np.linspace(0, 2 * math.pi, 73)
        trans = np.stack([np.cos(directions), np.sin(directions), np.zeros_like(directions)], 1) * self.max_speed
        trans_peak = float(np.abs(trans @ m.T).max())
        rot_peak = float(np.abs(m[:, 2]).max() * max(self.max_angular_speed, self.max_turn_in_place_speed))
        return max(trans_peak, rot_peak)

    def with_limits(self, **changes: float) -> RobotSpec:
        """A copy with some limits changed."""
        return replace(self, **changes)  # type: ignore[arg-type]


def omnibot(**changes: object) -> RobotSpec:
    """The default omnidirectional robot (3 wheels, 3.5 m/s² traction, 2.0 m/s peak speed)."""
    return replace(RobotSpec(), **changes)  # type: ignore[arg-type]


def diffbot(**changes: object) -> RobotSpec:
    """The default differential-drive robot (2.0 m/s², 2.0 m/s, 18 rad/s turning in place)."""
    base = RobotSpec(
        drive="diff",
        max_speed=2.0,
        max_accel=2.0,
        max_angular_speed=6.0,
        max_turn_in_place_speed=18.0,
        max_angular_accel=12.0,
        wheel_distance=0.07,
    )
    return replace(base, **changes)  # type: ignore[arg-type]


TEAM_PRESETS = ("omni", "diff", "mixed")


def team_specs(team: str | Sequence[RobotSpec], n_robots: int) -> tuple[RobotSpec, ...]:
    """Robot specs for a team of ``n_robots``.

    Args:
        team: ``"omni"`` (all omnibots), ``"diff"`` (all diffbots), ``"mixed"`` (the 2002 team's mix:
            omnibots with every other field robot a diffbot, the goalie an omnibot), or a sequence of
            ``RobotSpec`` of length ``n_robots``.
        n_robots: Team size.

    Raises:
        ValueError: for an unknown preset or a sequence of the wrong length.
    """
    if isinstance(team, str):
        if team == "omni":
            return tuple(omnibot() for _ in range(n_robots))
        if team == "diff":
            return tuple(diffbot() for _ in range(n_robots))
        if team == "mixed":
            return tuple(diffbot() if i % 2 == 1 else omnibot() for i in range(n_robots))
        raise ValueError(f"unknown team preset {team!r}; expected one of {TEAM_PRESETS} or a list of RobotSpec")
    specs = tuple(team)
    if len(specs) != n_robots:
        raise ValueError(f"expected {n_robots} RobotSpec for this field, got {len(specs)}")
    for i, spec in enumerate(specs):
        if not isinstance(spec, RobotSpec):
            raise TypeError(f"team entry {i} is {type(spec).__name__}, expected RobotSpec")
    return specs
