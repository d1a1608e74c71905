"""Tracking (SPEC §7): Kalman filters per object and the tracker that predicts through the latency.

The tracker works in the league frame and answers "state at time t" from queued detection frames and, for
our own robots, the velocity commands that were sent.
"""

from __future__ import annotations

from sslenv.tracking.kalman import (
    GATE_CHI2_1DOF,
    GATE_CHI2_2DOF,
    AngleFilter,
    BallFilter,
    PlanarFilter,
    noise_density,
    wrap_angle,
)
from sslenv.tracking.tracker import (
    TrackedBall,
    TrackedRobot,
    Tracker,
    TrackerConfig,
    TrackerSnapshot,
    TrackerStats,
)

__all__ = [
    "GATE_CHI2_1DOF",
    "GATE_CHI2_2DOF",
    "AngleFilter",
    "BallFilter",
    "PlanarFilter",
    "TrackedBall",
    "TrackedRobot",
    "Tracker",
    "TrackerConfig",
    "TrackerSnapshot",
    "TrackerStats",
    "noise_density",
    "wrap_angle",
]
