"""Drive team policies from any backend, with the observations and action scaling of the environment.

:class:`TeamRunner` builds each team's :class:`~sslenv.policies.base.TeamContext` from the backend, builds the
policies (a registered name, ``path/to/file.py:ClassName``, a factory or a ready policy), and every control
period gives each team what ``SSLSoccerEnv`` would: the documented observation vectors
(:class:`~sslenv.soccer.observation.ObservationBuilder` fed with the delivered frames) or, for teams that ask
for ``observation = "frames"``, a :class:`~sslenv.soccer.env.TeamFrames` of the delivered detection frames and
the referee state. Actions (``velocity`` mode, [−1, 1]) are clipped and scaled to command rows exactly as the
environment does, and sent to the backend.

Differences from the environment: vector observations are always built from the delivered frames (the env
uses the exact state under ``realism="ideal"``); ``observe="tracked"`` is not offered (a team that wants
tracking does it itself, as the playbook does).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sslenv.backends.base import Backend, BackendObservation
from sslenv.policies.base import TeamContext, TeamPolicy, make_team, team_observation
from sslenv.soccer.env import TeamFrames, agent_name
from sslenv.soccer.observation import ObservationBuilder
from sslenv.types import Team

__all__ = ["TeamRunner", "RunResult"]

TeamSpec = str | TeamPolicy | Callable[[TeamContext], TeamPolicy]


@dataclass
class RunResult:
    """What a :meth:`TeamRunner.run` saw.

    Attributes:
        score_blue: Blue's score at the end (the referee's).
        score_yellow: Yellow's score at the end.
        goals: (backend time s, ``"blue"``/``"yellow"``) of every goal event.
        steps: Control periods run.
        sim_time_s: Backend time that passed (s).
        wall_time_s: Wall-clock time of the run (s).
        events: (backend time s, event) of every referee event.
    """

    score_blue: int = 0
    score_yellow: int = 0
    goals: list[tuple[float, str]] = field(default_factory=list)
    steps: int = 0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    events: list[tuple[float, str]] = field(default_factory=list)


class TeamRunner:
    """Team policies on a backend (see the module docstring).

    Args:
        backend: The world.
        teams: Team → policy spec (registered name, ``file.py:Class``, factory taking a ``TeamContext``, or a
            policy). Teams not given are not commanded by this runner.
        latency_s: ``TeamContext.latency_s`` given to the teams (s).
        defense_area_fouls: ``TeamContext.defense_area_fouls`` given to the teams: True where the referee
            (the league's game controller) penalises touching the ball from inside a defense area.
    """

    def __init__(
        self,
        backend: Backend,
        teams: Mapping[Team | str, TeamSpec],
        latency_s: float = 0.0,
        defense_area_fouls: bool = False,
    ) -> None:
        self.backend = backend
        nb, ny = backend.n_blue, backend.n_yellow
        specs = backend.blue_specs + backend.yellow_specs
        self.builder = ObservationBuilder(
            backend.field, nb, ny, np.array([s.is_diff for s in specs]), backend.half_duration_s
        )
        self.policies: dict[Team, TeamPolicy] = {}
        self.modes: dict[Team, str] = {}
        self.contexts: dict[Team, TeamContext] = {}
        self._scale: dict[Team, np.ndarray] = {}
        self._low = np.array([-1.0, -1.0, -1.0, 0.0, 0.0])
        kick = backend.kick_max_speed
        for key, spec in teams.items():
            team = Team.parse(key)
            team_specs = backend.specs(team)
            ctx = TeamContext(
                team,
                tuple(agent_name(team, i) for i in range(len(team_specs))),
                backend.field,
                team_specs,
                backend.control_dt,
                self.builder.layouts[team],
                "velocity",
                kick,
                latency_s,
                backend.ball_decel,
                defense_area_fouls=bool(defense_area_fouls),
            )
            if isinstance(spec, str):
                policy = make_team(spec, ctx)
                mode = team_observation(spec)
            elif isinstance(spec, TeamPolicy) and not isinstance(spec, type):
                policy = spec
                mode = getattr(spec, "observation", "vector")
            else:
                policy = spec(ctx)
                mode = getattr(policy, "observation", "vector")
            if mode not in ("vector", "frames"):
                raise ValueError(f"{team.value} team asks for observation {mode!r}; expected 'vector' or 'frames'")
            self.policies[team] = policy
            self.modes[team] = mode
            self.contexts[team] = ctx
            self._scale[team] = np.array(
                [[s.max_speed, s.max_speed, s.peak_angular_speed, kick, 1.0] for s in team_specs]
            )
        self._vector = any(m == "vector" for m in self.modes.values())
        self.observation: BackendObservation | None = None

    # ----------------------------------------------------------------------------------------- episode
    def reset(self, seed: int | None = None, reset_backend: bool = True) -> BackendObservation:
        """Reset the backend (``seed``) and the teams (blue ``seed + 1``, yellow ``seed + 2``, as a match does);
        the first observation."""
        if reset_backend:
            self.backend.reset(seed)
        for team, policy in self.policies.items():
            policy.reset(None if seed is None else seed + (1 if team is Team.BLUE else 2))
        self.builder.reset()
        return self._take(self.backend.frames())

    def _take(self, obs: BackendObservation) -> BackendObservation:
        if self._vector:
            for vf in obs.vision:
                self.builder.update_frame(vf)
        self.observation = obs
        return obs

    def observations(self, team: Team) -> dict[str, Any]:
        """What ``team``'s agents observe now (vectors or one shared :class:`TeamFrames`)."""
        obs = self.observation
        if obs is None:
            raise RuntimeError("call reset() first")
        agents = self.contexts[team].agents
        if self.modes[team] == "frames":
            view = TeamFrames(team, obs.time, obs.frames, obs.referee)
            return dict.fromkeys(agents, view)
        rows = self.builder.build(obs.time, obs.referee, obs.time_left)
        offset = 0 if team is Team.BLUE else self.backend.n_blue
        return {a: rows[offset + i] for i, a in enumerate(agents)}

    def command_rows(self, team: Team, actions: Mapping[str, Any]) -> np.ndarray:
        """Command rows from ``team``'s actions, as ``SSLSoccerEnv`` converts them (missing agents: zero).

        Raises:
            ValueError: for unknown agents, wrong shapes or non-finite values.
        """
        agents = self.contexts[team].agents
        buf = np.zeros((len(agents), 5))
        index = {a: i for i, a in enumerate(agents)}
        for agent, action in actions.items():
            i = index.get(agent)
            if i is None:
                raise ValueError(f"action for unknown agent {agent!r}; {team.value} agents are {list(agents)}")
            a = np.asarray(action, dtype=np.float64)
            if a.shape != (5,):
                raise ValueError(f"action for {agent} has shape {a.shape}; expected (5,) in [-1, 1]")
            buf[i] = a
        if not math.isfinite(float(buf.sum())):
            raise ValueError(f"{team.value} actions are not finite")
        np.maximum(buf, self._low, out=buf)
        np.minimum(buf, 1.0, out=buf)
        return buf * self._scale[team]

    def step(self) -> BackendObservation:
        """One control period: every team acts on the current observation, the backend moves on."""
        if self.observation is None:
            raise RuntimeError("call reset() first")
        for team, policy in self.policies.items():
            actions = policy.act(self.observations(team))
            self.backend.send(team, self.command_rows(team, actions))
        self.backend.advance()
        return self._take(self.backend.frames())

    def run(
        self,
        duration_s: float,
        *,
        seed: int | None = 0,
        reset: bool = True,
        progress: bool = False,
        stop: Callable[[BackendObservation], bool] | None = None,
    ) -> RunResult:
        """Run for ``duration_s`` of backend time (or until the match is over, or ``stop(observation)``).

        Args:
            duration_s: Backend time to run (s).
            seed: Seed of the reset.
            reset: Reset first (else continue).
            progress: Show a progress bar.
            stop: Ends the run early when it returns True.
        """
        obs = self.reset(seed) if reset else self.observation
        if obs is None:
            raise RuntimeError("call reset() first")
        result = RunResult()
        start_time = obs.time
        steps = max(1, int(round(duration_s / self.backend.control_dt)))
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=steps, unit="step", mininterval=0.5)
        wall = time.perf_counter()
        try:
            for _ in range(steps):
                obs = self.step()
                result.steps += 1
                for event in obs.events:
                    result.events.append((obs.time, event))
                    if event.startswith("goal_"):
                        result.goals.append((obs.time, event[len("goal_") :]))
                if bar is not None:
                    bar.update(1)
                if self.backend.match_over or (stop is not None and stop(obs)):
                    break
        finally:
            if bar is not None:
                bar.close()
        result.wall_time_s = time.perf_counter() - wall
        result.sim_time_s = obs.time - start_time
        result.score_blue = obs.referee.score_blue
        result.score_yellow = obs.referee.score_yellow
        return result
