"""Motion control, the lowest layer of the team (SPEC §8): trapezoid profiles, 2D synchronisation, Go2Point.

* :mod:`~playbook_agent.motion.trapezoid` — the 1D time-optimal profile (:func:`plan_1d`, :func:`time_1d`).
* :mod:`~playbook_agent.motion.sync_2d` — two axes synchronised under a traction circle (:func:`plan_2d`),
  and the rotation that ends with them (:func:`plan_rotation`).
* :mod:`~playbook_agent.motion.go2point` — :class:`Go2Point`: target pose + robot state → velocity command.
* :mod:`~playbook_agent.motion.bound` — time-optimal lower bounds, the benchmark's reference.
"""

from __future__ import annotations

from playbook_agent.motion.bound import pose_time_bound, rotation_time_bound, translation_time_bound
from playbook_agent.motion.go2point import Go2Point, Go2PointConfig, MotionCommand, MotionTarget
from playbook_agent.motion.sync_2d import DEFAULT_SYNC_TOLERANCE_S, Profile2D, plan_2d, plan_rotation, wrap_angle
from playbook_agent.motion.trapezoid import DEFAULT_SAFETY_FACTOR, Profile1D, Segment, plan_1d, time_1d

__all__ = [
    "DEFAULT_SAFETY_FACTOR",
    "DEFAULT_SYNC_TOLERANCE_S",
    "Go2Point",
    "Go2PointConfig",
    "MotionCommand",
    "MotionTarget",
    "Profile1D",
    "Profile2D",
    "Segment",
    "plan_1d",
    "plan_2d",
    "plan_rotation",
    "pose_time_bound",
    "rotation_time_bound",
    "time_1d",
    "translation_time_bound",
    "wrap_angle",
]
