"""The CMDragons'02 team: tracking, Go2Point, Nav2Point (ERRT), tactics, the play language, the play executor
and the adaptive play selector — ``PlaybookTeam`` puts them together as a team policy.

This package imports only ``sslenv`` (a test enforces the layering).

Example:
    >>> from playbook_agent import PlaybookTeam   # PlaybookTeam(TeamContext.from_env(env, "blue"))
"""

from __future__ import annotations

from typing import Any

__all__ = ["PlaybookTeam"]


def __getattr__(name: str) -> Any:
    if name == "PlaybookTeam":  # lazily: importing the package stays cheap
        from playbook_agent.team import PlaybookTeam

        return PlaybookTeam
    raise AttributeError(f"module 'playbook_agent' has no attribute {name!r}")
