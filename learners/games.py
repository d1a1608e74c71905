"""Seeded games for learners: :func:`play_game` (one game between two team specs, no rendering, no progress
bar) and :class:`GameJob` (a picklable description of one, for worker processes and Ray tasks).

A team spec is a registered name (``scripted``, ``playbook``, ``rl:path.zip``, ...), a picklable factory called
with the team's :class:`~sslenv.policies.TeamContext` (e.g. ``functools.partial(TunedPlaybookTeam, params=...)``),
or an already built policy (carried from game to game by the caller: that is how a selector keeps learning).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sslenv.policies.base import TeamContext, TeamPolicy, make_team, register_team, registered_teams, team_observation
from sslenv.types import Team

__all__ = ["GameJob", "observation_of", "play_game", "register_default_teams", "run_job"]

TeamSpec = Any  # str | Callable[[TeamContext], TeamPolicy] | TeamPolicy

_PLAYBOOK_TEAMS = {"formation": "playbook_agent.formation:FormationTeam"}


def register_default_teams() -> None:
    """Register the playbook layer's teams (if not yet registered) and ``rl:PATH``: what a fresh worker process
    needs to build the teams the command line knows."""
    from learners.policy import register_rl_teams
    from playbook_agent import register_playbook_teams

    register_playbook_teams()
    known = set(registered_teams())
    for name, target in _PLAYBOOK_TEAMS.items():
        if name not in known:
            register_team(name, target)
    register_rl_teams()


def observation_of(spec: TeamSpec) -> str:
    """What a team spec observes: ``"vector"`` or ``"frames"``."""
    if isinstance(spec, str):
        return team_observation(spec)
    target = spec.func if isinstance(spec, functools.partial) else spec
    return getattr(target, "observation", "vector")


def _build(spec: TeamSpec, context: TeamContext) -> TeamPolicy:
    if isinstance(spec, str):
        return make_team(spec, context)
    if isinstance(spec, TeamPolicy) and not isinstance(spec, type) and not isinstance(spec, functools.partial):
        return spec
    if callable(spec):
        return spec(context)
    raise ValueError(f"a team is a name, a factory or a policy, got {type(spec).__name__}")


def play_game(
    blue: TeamSpec,
    yellow: TeamSpec,
    seconds: float = 60.0,
    seed: int = 0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    n_robots: int | None = None,
    teams_out: dict[str, TeamPolicy] | None = None,
) -> dict[str, Any]:
    """One game of ``seconds`` (both halves together) between two team specs; returns the score.

    Args:
        blue: Blue's team spec (module docstring).
        yellow: Yellow's.
        seconds: Game length (simulated s).
        seed: Seed of the game; the teams are reset with ``seed + 1`` and ``seed + 2``.
        field: Field preset.
        realism: Realism preset.
        n_robots: Robots per team (default the field's).
        teams_out: If given, the built policies are stored in it by colour (to read their statistics).

    Returns:
        ``{"seed", "score_blue", "score_yellow", "goal_difference" (blue's), "winner", "steps", "wall_s",
        "play_statistics"}``.
    """
    from sslenv.soccer.env import SSLSoccerEnv

    if not seconds > 0:
        raise ValueError(f"seconds must be > 0, got {seconds!r}")
    env = SSLSoccerEnv(
        field=field,
        realism=realism,
        n_robots=n_robots,
        half_duration_s=seconds / 2.0,
        observe={"blue": observation_of(blue), "yellow": observation_of(yellow)},
    )
    teams = {
        Team.BLUE: _build(blue, TeamContext.from_env(env, Team.BLUE)),
        Team.YELLOW: _build(yellow, TeamContext.from_env(env, Team.YELLOW)),
    }
    teams[Team.BLUE].reset(seed + 1)
    teams[Team.YELLOW].reset(seed + 2)
    agents = {t: [a for a in env.possible_agents if a.startswith(t.value + "_")] for t in Team}
    obs, _ = env.reset(seed=seed)
    steps = 0
    start = time.perf_counter()
    while env.agents:
        actions: dict[str, np.ndarray] = {}
        for team, policy in teams.items():
            actions.update(policy.act({a: obs[a] for a in agents[team] if a in obs}))
        obs, *_ = env.step({a: actions[a] for a in env.agents if a in actions})
        steps += 1
    wall = time.perf_counter() - start
    ref = env.match.referee.raw_state
    env.close()
    if teams_out is not None:
        teams_out.update({t.value: p for t, p in teams.items()})
    sb, sy = int(ref.score_blue), int(ref.score_yellow)
    return {
        "seed": seed,
        "score_blue": sb,
        "score_yellow": sy,
        "goal_difference": sb - sy,
        "winner": "draw" if sb == sy else ("blue" if sb > sy else "yellow"),
        "steps": steps,
        "wall_s": round(wall, 4),
        "play_statistics": {
            t.value: p.play_statistics() for t, p in teams.items() if callable(getattr(p, "play_statistics", None))
        },
    }


@dataclass(frozen=True)
class GameJob:
    """One game to play somewhere (picklable; team specs must be names or picklable factories).

    Attributes:
        blue: Blue's team spec.
        yellow: Yellow's.
        seconds: Game length (simulated s).
        seed: Seed.
        field: Field preset.
        realism: Realism preset.
        tag: Free label carried into the result (e.g. the candidate index).
    """

    blue: TeamSpec
    yellow: TeamSpec
    seconds: float = 60.0
    seed: int = 0
    field: str = "cmdragons2002"
    realism: str = "cmdragons2002"
    tag: Any = None


def run_job(job: GameJob, setup: Callable[[], Any] | None = None) -> dict[str, Any]:
    """Play ``job`` in this process (after ``setup()`` and :func:`register_default_teams`); the result of
    :func:`play_game` with ``tag`` added."""
    if setup is not None:
        setup()
    register_default_teams()
    out = play_game(job.blue, job.yellow, job.seconds, job.seed, job.field, job.realism)
    out["tag"] = job.tag
    return out
