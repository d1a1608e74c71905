"""What skills and tactics hand the layer below: a motion request per robot per frame, and a status.

A :class:`MotionRequest` says where the robot should go (a :class:`~playbook_agent.motion.MotionTarget`,
team frame), how (through the planner or straight, with which obstacles), and what the kicker and dribbler
do. :class:`~playbook_agent.tactics.RobotController` turns it into the robot's action through Nav2Point and
Go2Point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from playbook_agent.motion import MotionTarget
from sslenv._fast import fast_init

__all__ = ["MotionRequest", "SkillStatus", "hold"]


class SkillStatus(str, Enum):
    """A skill's state: still working, done, or given up."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


@fast_init
@dataclass(frozen=True, slots=True)
class MotionRequest:
    """One robot's request for the next control period (team frame).

    Attributes:
        target: Where to go, the orientation there and the speed wanted there.
        kick: Kick speed to arm (m/s); 0 for no kick. The kicker fires when the ball is on it.
        dribble: Run the dribbler.
        avoid_ball: Plan around the ball (off when the robot means to touch it).
        avoid_robots: Plan around the other robots and run the velocity check (off for contact on purpose).
        direct: Skip the path planner: Go2Point straight at the target (for the last centimetres to the ball).
        defense_areas: Defense areas to stay out of: ``"none"``, ``"own"``, ``"theirs"``, ``"both"``.
        max_speed: Speed cap for this request (m/s), or None for the robot's bound.
        max_accel: Acceleration cap (m/s²), or None for the robot's traction limit (dribbling needs less).
        label: What the skill is doing, for logs and displays.
        give_way: Plan round the robots all the way to the target, even within the close range of
            :class:`~playbook_agent.tactics.controller.RobotController` (e.g. while keeping the STOP distance).
        mind_teammates: Plan round our other robots and count them in the velocity check. The goalie's
            requests do not: field robots keep out of its area and give way to it, and a goalie that planned
            round a teammate heading for the area's edge took a detour 0.2 m the wrong way for a 3 cm move and
            was still braking when the ball went in.
        defends: The request holds a defensive spot (the defense tactics: goalie, block, mark, defend point,
            line and lane; not the offensive screen), for ``PlaybookTeam(defense_motion=...)``.
    """

    target: MotionTarget
    kick: float = 0.0
    dribble: bool = False
    avoid_ball: bool = True
    avoid_robots: bool = True
    direct: bool = False
    defense_areas: str = "own"
    max_speed: float | None = None
    max_accel: float | None = None
    label: str = ""
    give_way: bool = False
    mind_teammates: bool = True
    defends: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.kick) and self.kick >= 0):
            raise ValueError(f"kick must be a finite speed >= 0 m/s, got {self.kick!r}")
        if self.defense_areas not in ("none", "own", "theirs", "both"):
            raise ValueError(f"defense_areas must be 'none', 'own', 'theirs' or 'both', got {self.defense_areas!r}")


def hold(x: float, y: float, theta: float, label: str = "hold", defense_areas: str = "own") -> MotionRequest:
    """Stand at ``(x, y)`` facing ``theta``."""
    return MotionRequest(MotionTarget(x, y, theta), label=label, defense_areas=defense_areas)
