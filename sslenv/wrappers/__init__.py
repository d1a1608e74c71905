"""Wrappers: the single-team Gymnasium environment."""

from sslenv.wrappers.single_team import SingleTeamEnv

__all__ = ["SingleTeamEnv"]
