"""The team policy protocol, and the registry of teams by name.

A team policy is built for one team and acts for all of its robots from their observations only::

    class MyTeam:
        def __init__(self, context: TeamContext) -> None: ...
        def reset(self, seed: int | None = None) -> None: ...
        def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]: ...

``observations`` holds the observations of the team's live agents (``blue_0`` …); ``act`` returns an action
for each of them. A class attribute ``observation`` says what the team wants to see: ``"vector"`` (the
default: the documented float vectors) or ``"frames"`` (raw detection frames, :class:`~sslenv.soccer.env.
TeamFrames`); match runners build the environment accordingly (:func:`team_observation`). Teams are named in
the registry (``idle``, ``random``, ``ballchaser``, ``scripted``, and what upper layers add), or given as
``path/to/file.py:ClassName``.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec
from sslenv.soccer.observation import ObservationLayout
from sslenv.types import Team

__all__ = [
    "TeamContext",
    "TeamPolicy",
    "register_team",
    "register_team_prefix",
    "make_team",
    "registered_teams",
    "registered_team_prefixes",
    "team_observation",
]


@dataclass(frozen=True)
class TeamContext:
    """What a team policy is told when it is built.

    Attributes:
        team: Its colour.
        agents: Its agents' names, robot id order.
        field: The field in use.
        specs: Its robots' specs, id order.
        control_dt: Control period (s).
        layout: Its observation layout (and decoder).
        action_mode: ``"velocity"`` or ``"wheels"``.
        kick_max_speed: Kick speed of an action's kick = 1 (m/s).
        latency_s: The system's total latency a controller must see through (s): vision latency plus the
            radio's command delay — the figure a real team calibrates for its own setup.
        ball_decel: The ball's rolling deceleration (m/s²), for prediction.
        defense_area_fouls: The referee penalises a field robot that touches the ball while inside its own
            defense area (and an attacker inside the other one) — the league's rule, optional in the embedded
            simulator (:attr:`~sslenv.config.RefereeConfig.foul_defender_in_area`). A team that knows the rule
            keeps its field robots clear of the areas (the playbook: ``PlaybookTeam(area_margin=...)``).
        vision_dt: The camera period (s) when it is longer than the control period (the cmdragons2002 realism's
            30 Hz against 60 Hz control); None when every control step brings a frame, or when it is not known.
    """

    team: Team
    agents: tuple[str, ...]
    field: FieldGeometry
    specs: tuple[RobotSpec, ...]
    control_dt: float
    layout: ObservationLayout
    action_mode: str = "velocity"
    kick_max_speed: float = 4.0
    latency_s: float = 0.0
    ball_decel: float = 0.3
    defense_area_fouls: bool = False
    vision_dt: float | None = None

    @property
    def n_robots(self) -> int:
        """Team size."""
        return len(self.agents)

    @classmethod
    def from_env(cls, env: Any, team: Team | str) -> TeamContext:
        """The context of ``team`` in an :class:`~sslenv.soccer.env.SSLSoccerEnv` (or a wrapper of one)."""
        base = getattr(env, "unwrapped", env)
        team = Team.parse(team)
        agents = tuple(a for a in base.possible_agents if a.startswith(team.value + "_"))
        offset = 0 if team is Team.BLUE else base.n_blue
        specs = tuple(base.specs[offset : offset + len(agents)])
        return cls(
            team,
            agents,
            base.field,
            specs,
            base.physics_config.dt,
            base.layout(team),
            base.action_mode,
            base.match.world.kick_max_speed,
            defense_area_fouls=bool(
                base.referee_config.foul_defender_in_area or base.referee_config.foul_attacker_in_area
            ),
            vision_dt=None if base.realism.vision_rate_hz is None else 1.0 / base.realism.vision_rate_hz,
        )


@runtime_checkable
class TeamPolicy(Protocol):
    """What every team policy provides (see the module docstring)."""

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode; re-seed if a seed is given."""

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Actions for the team's live agents."""


_REGISTRY: dict[str, str | Callable[[TeamContext], TeamPolicy]] = {}


def register_team(name: str, factory: str | Callable[[TeamContext], TeamPolicy]) -> None:
    """Register a team under ``name``: a callable taking a :class:`TeamContext`, or a lazy
    ``"package.module:ClassName"`` string (imported on first use)."""
    _REGISTRY[name] = factory


_PREFIXES: dict[str, Callable[[str], Callable[[TeamContext], TeamPolicy]]] = {}


def register_team_prefix(prefix: str, resolver: Callable[[str], Callable[[TeamContext], TeamPolicy]]) -> None:
    """Team names ``prefix:REST`` are built by ``resolver(REST)`` (e.g. ``rl:path/to/model.zip``); the factory
    it returns may carry an ``observation`` attribute like a team class."""
    if not prefix or ":" in prefix:
        raise ValueError(f"a team prefix is a non-empty word without ':', got {prefix!r}")
    _PREFIXES[prefix] = resolver


def registered_teams() -> list[str]:
    """Names of the registered teams."""
    return sorted(_REGISTRY)


def registered_team_prefixes() -> list[str]:
    """The registered team-name prefixes (``rl``, ``playbook``, ...: names ``prefix:REST``)."""
    return sorted(_PREFIXES)


def _load_file_class(spec: str) -> Callable[[TeamContext], TeamPolicy]:
    path_text, _, class_name = spec.rpartition(":")
    path = Path(path_text)
    if not path.is_file():
        raise ValueError(f"team file {path_text!r} not found (team {spec!r}: expected path/to/file.py:ClassName)")
    module_name = f"sslenv_user_team_{abs(hash(path.resolve()))}"
    module_spec = importlib.util.spec_from_file_location(module_name, path)
    if module_spec is None or module_spec.loader is None:
        raise ValueError(f"cannot import {path_text!r} as a Python module")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module
    module_spec.loader.exec_module(module)
    try:
        return getattr(module, class_name)
    except AttributeError:
        raise ValueError(f"{path_text!r} has no class {class_name!r}") from None


def _resolve(factory: str | Callable[[TeamContext], TeamPolicy]) -> Callable[[TeamContext], TeamPolicy]:
    if callable(factory):
        return factory
    module_name, _, attr = factory.partition(":")
    return getattr(importlib.import_module(module_name), attr)


def _factory(spec: str) -> Callable[[TeamContext], TeamPolicy]:
    if spec in _REGISTRY:
        return _resolve(_REGISTRY[spec])
    prefix, sep, rest = spec.partition(":")
    if sep and prefix in _PREFIXES:
        return _PREFIXES[prefix](rest)
    if spec.endswith(".py") or ".py:" in spec:
        if ":" not in spec or spec.endswith(".py"):
            raise ValueError(f"team {spec!r}: give the class too, as path/to/file.py:ClassName")
        return _load_file_class(spec)
    raise ValueError(f"unknown team {spec!r}; expected one of {registered_teams()} or path/to/file.py:ClassName")


def team_observation(spec: str) -> str:
    """What the team ``spec`` wants to observe: ``"vector"`` (default) or ``"frames"``.

    Raises:
        ValueError: for an unknown team, or an ``observation`` attribute that is neither.
    """
    wanted = getattr(_factory(spec), "observation", "vector")
    if wanted not in ("vector", "frames"):
        raise ValueError(f"team {spec!r} asks for observation {wanted!r}; expected 'vector' or 'frames'")
    return wanted


def make_team(spec: str, context: TeamContext) -> TeamPolicy:
    """Build a team from a registered name or ``path/to/file.py:ClassName``.

    Raises:
        ValueError: for an unknown name, a missing file or class, or an object that is not a team policy.
    """
    policy = _factory(spec)(context)
    if not isinstance(policy, TeamPolicy):
        raise ValueError(
            f"team {spec!r} built a {type(policy).__name__}, which lacks reset(seed) and act(observations)"
        )
    return policy
