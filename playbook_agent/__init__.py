"""The CMDragons'02 team: tracking, Go2Point, Nav2Point (ERRT), tactics, the play language, the play executor
and the adaptive play selector — ``PlaybookTeam`` puts them together as a team policy.

This package imports only ``sslenv`` (a test enforces the layering).

Example:
    >>> from playbook_agent import PlaybookTeam   # PlaybookTeam(TeamContext.from_env(env, "blue"))
"""

from __future__ import annotations

import functools
from typing import Any

__all__ = ["PlaybookTeam", "register_playbook_teams"]

_TEAMS = {
    "playbook": "PlaybookTeam",
    "playbook-model": "ModelPlaybookTeam",
    "playbook-point": "PointPlaybookTeam",
    "playbook-ballpoint": "BallPointPlaybookTeam",
    "playbook-defpoint": "DefensePointPlaybookTeam",
    "playbook-defdirect": "DefenseDirectPlaybookTeam",
    "playbook-defpaper": "DefensePaperPlaybookTeam",
    "playbook-meet": "MeetPlaybookTeam",
}


def register_playbook_teams() -> None:
    """Register the team names ``playbook``, ``playbook-model``, ``playbook-point``, ``playbook-ballpoint``,
    ``playbook-defpoint``, ``playbook-defdirect``, ``playbook-defpaper`` and ``playbook-meet``
    (where not registered yet) and, for each, the prefix ``NAME:PATH`` — that team playing the playbook file
    ``PATH`` instead of the shipped one (:func:`playbook_agent.team.playbook_team_factory`). Lazy: nothing heavy
    is imported until a team is built. Called by ``experiments`` on import and by the learners' worker
    processes."""
    from sslenv.policies.base import register_team, register_team_prefix, registered_teams

    known = set(registered_teams())
    for name, cls in _TEAMS.items():
        if name not in known:
            register_team(name, f"playbook_agent.team:{cls}")
        register_team_prefix(name, functools.partial(_playbook_file, name))


def _playbook_file(kind: str, path: str) -> Any:
    from playbook_agent.team import playbook_team_factory

    return playbook_team_factory(kind, path)


def __getattr__(name: str) -> Any:
    if name == "PlaybookTeam":  # lazily: importing the package stays cheap
        from playbook_agent.team import PlaybookTeam

        return PlaybookTeam
    raise AttributeError(f"module 'playbook_agent' has no attribute {name!r}")
