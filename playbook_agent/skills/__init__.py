"""Skills (SPEC §10): the single-robot state machines below the tactics."""

from __future__ import annotations

from playbook_agent.skills.ball import (
    DribbleSkill,
    KickConfig,
    KickSkill,
    ReceiveSkill,
    ball_on_front,
    follow_kick_config,
    wrap,
)
from playbook_agent.skills.base import MotionRequest, SkillStatus, hold

__all__ = [
    "DribbleSkill",
    "ReceiveSkill",
    "KickConfig",
    "KickSkill",
    "MotionRequest",
    "SkillStatus",
    "ball_on_front",
    "follow_kick_config",
    "hold",
    "wrap",
]
