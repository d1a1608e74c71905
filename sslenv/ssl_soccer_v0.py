"""SSL soccer, version 0: the public, versioned entry points (see :mod:`sslenv.soccer.env` for the card)."""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import parallel_to_aec

from sslenv.soccer.env import SSLSoccerEnv

__all__ = ["env", "parallel_env", "raw_env"]


def raw_env(**kwargs: Any) -> SSLSoccerEnv:
    """The parallel environment itself, without wrappers."""
    return SSLSoccerEnv(**kwargs)


def parallel_env(**kwargs: Any) -> SSLSoccerEnv:
    """The parallel environment (keywords as in :class:`~sslenv.soccer.env.SSLSoccerEnv`)."""
    return SSLSoccerEnv(**kwargs)


def env(**kwargs: Any):  # noqa: ANN201 - PettingZoo's AEC wrapper type
    """The AEC form, by PettingZoo's own conversion of the parallel environment."""
    return parallel_to_aec(SSLSoccerEnv(**kwargs))
