"""Evaluation: the geometry and timing the tactics, skills and plays ask about every frame (team frame).

* :mod:`~playbook_agent.evaluation.aim` — the open-angle sweep: shots at their goal, the threat to ours,
  pass lines (``open_angles``, ``best_aim``, ``shot_aim``, ``our_goal_threat``).
* :mod:`~playbook_agent.evaluation.ball` — the rolling ball, intercepts, passes (``ball_position_at``,
  ``intercept``, ``pass_evaluation``, ...).
* :mod:`~playbook_agent.evaluation.possession` — SPEC §12 possession and threshold hysteresis.
* :mod:`~playbook_agent.evaluation.regions` — circle and rectangle regions, the best sampled point.

Everything is a pure function on floats / NumPy arrays (metres, seconds, radians; own goal at −x), except
the two small stateful trackers ``PossessionTracker`` and ``Hysteresis``. Timings are in each module's
docstring.
"""

from __future__ import annotations

from playbook_agent.evaluation.aim import (
    BALL_RADIUS,
    DEFAULT_AIM_HYSTERESIS,
    ROBOT_RADIUS,
    Aim,
    best_aim,
    obstacles_from_world,
    open_angles,
    our_goal_threat,
    shot_aim,
)
from playbook_agent.evaluation.ball import (
    BALL_DECEL,
    ROBOT_ACCEL,
    ROBOT_MAX_SPEED,
    Intercept,
    PassEvaluation,
    ball_position_at,
    ball_stop_point,
    ball_stop_time,
    ball_velocity_at,
    exit_distance,
    intercept,
    pass_evaluation,
    pass_kick_speed,
    pass_time,
    robot_time_to_point,
    time_to_travel,
)
from playbook_agent.evaluation.possession import (
    AT_BALL_DISTANCE,
    BALL_THRESHOLD_BAND,
    OURS_AFTER_S,
    THEIRS_AFTER_S,
    Hysteresis,
    Possession,
    PossessionTracker,
    threshold_with_hysteresis,
)
from playbook_agent.evaluation.regions import BestPoint, Circle, Rect, Region, best_point

__all__ = [
    "AT_BALL_DISTANCE",
    "BALL_DECEL",
    "BALL_RADIUS",
    "BALL_THRESHOLD_BAND",
    "DEFAULT_AIM_HYSTERESIS",
    "OURS_AFTER_S",
    "ROBOT_ACCEL",
    "ROBOT_MAX_SPEED",
    "ROBOT_RADIUS",
    "THEIRS_AFTER_S",
    "Aim",
    "BestPoint",
    "Circle",
    "Hysteresis",
    "Intercept",
    "PassEvaluation",
    "Possession",
    "PossessionTracker",
    "Rect",
    "Region",
    "ball_position_at",
    "ball_stop_point",
    "ball_stop_time",
    "ball_velocity_at",
    "exit_distance",
    "best_aim",
    "best_point",
    "intercept",
    "obstacles_from_world",
    "open_angles",
    "our_goal_threat",
    "pass_evaluation",
    "pass_kick_speed",
    "pass_time",
    "robot_time_to_point",
    "shot_aim",
    "threshold_with_hysteresis",
    "time_to_travel",
]
