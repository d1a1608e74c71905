"""Tactics (paper table 2, SPEC §11): the registry, the tactic base, the robot controller and a tactic team.

Example:
    >>> from playbook_agent.tactics import make_tactic
    >>> make_tactic("shoot", "A")
    <shoot 'A' None running>
"""

from __future__ import annotations

from playbook_agent.tactics.base import (
    Param,
    Tactic,
    TacticContext,
    TacticError,
    TacticStatus,
    make_tactic,
    normalise_name,
    register_tactic,
    registered_tactics,
    resolve_point,
    resolve_region,
    tactic_class,
    travel_time,
)
from playbook_agent.tactics.controller import ControlOutput, RobotController
from playbook_agent.tactics.team import TacticTeam

__all__ = [
    "ControlOutput",
    "Param",
    "RobotController",
    "Tactic",
    "TacticContext",
    "TacticError",
    "TacticStatus",
    "TacticTeam",
    "make_tactic",
    "normalise_name",
    "register_tactic",
    "registered_tactics",
    "resolve_point",
    "resolve_region",
    "tactic_class",
    "travel_time",
]
