"""Navigation (SPEC §9): obstacles, ERRT with a waypoint cache, plain RRT, smoothing, Nav2Point, and the
velocity check under it.

Example:
    >>> from playbook_agent.navigation import ERRTPlanner, Obstacles
    >>> obs = Obstacles.from_circles([(0.0, 0.0)], [0.2], bounds=(-1.0, -1.0, 1.0, 1.0))
    >>> result = ERRTPlanner(seed=0).plan((-0.5, 0.0), (0.5, 0.0), obs)
    >>> result.status, result.path[-1]
    ('reached', (0.5, 0.0))
"""

from __future__ import annotations

from playbook_agent.navigation.errt import ERRTConfig, ERRTPlanner, PlanResult, PlanStatus, RRTPlanner, path_length
from playbook_agent.navigation.nav2point import Nav2Point, NavCommand  # noqa: E402  (uses the names above)
from playbook_agent.navigation.obstacles import (
    Obstacles,
    Rect,
    ball_clearance,
    defense_area_boxes,
    field_bounds,
    goal_boxes,
    meeting_point,
    obstacles_from_world,
    static_segment_free,
)
from playbook_agent.navigation.safety import SafetyConfig, SafetyResult, VelocitySafety
from playbook_agent.navigation.smoothing import farthest_visible, greedy_waypoint, shortcut_path

__all__ = [
    "Nav2Point",
    "NavCommand",
    "ERRTConfig",
    "ERRTPlanner",
    "Obstacles",
    "PlanResult",
    "PlanStatus",
    "RRTPlanner",
    "Rect",
    "SafetyConfig",
    "SafetyResult",
    "VelocitySafety",
    "ball_clearance",
    "defense_area_boxes",
    "farthest_visible",
    "field_bounds",
    "goal_boxes",
    "greedy_waypoint",
    "meeting_point",
    "obstacles_from_world",
    "static_segment_free",
    "path_length",
    "shortcut_path",
]
