"""Team policies: the protocol, the registry and the shipped baseline teams."""

from sslenv.policies.base import (
    TeamContext,
    TeamPolicy,
    make_team,
    register_team,
    registered_teams,
    team_observation,
)
from sslenv.policies.baselines import BallChaserTeam, IdleTeam, RandomTeam, ScriptedTeam

__all__ = [
    "TeamContext",
    "TeamPolicy",
    "make_team",
    "register_team",
    "registered_teams",
    "team_observation",
    "IdleTeam",
    "RandomTeam",
    "BallChaserTeam",
    "ScriptedTeam",
]

register_team("idle", IdleTeam)
register_team("random", RandomTeam)
register_team("ballchaser", BallChaserTeam)
register_team("scripted", ScriptedTeam)
