"""One team as a Gymnasium environment: the learner controls every robot of its team, the other team is
any team policy (``sslenv/SingleTeam-v0``).

Observation: the team's agents' vectors concatenated in robot-id order, shape (n × obs_size,). Action: the
agents' actions concatenated, shape (n × 5,) in [−1, 1] (``wheels`` mode: n × 6). Reward: the team's goal
reward (+1 per goal scored, −1 per goal conceded) plus the weighted shaping terms given in
``reward_shaping``. ``info`` carries the score and the shaping terms.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np

from sslenv.policies.base import TeamContext, TeamPolicy, make_team
from sslenv.soccer.env import SSLSoccerEnv
from sslenv.types import Team

__all__ = ["SingleTeamEnv"]


class SingleTeamEnv(gymnasium.Env):
    """A single-team view of :class:`~sslenv.soccer.env.SSLSoccerEnv`.

    Args:
        team: The learner's colour.
        opponent: A registered team name, ``path/file.py:ClassName``, a ``TeamPolicy`` instance, or a
            callable building one from a :class:`TeamContext`.
        end_on_goal: End the episode at the first goal (default True: the usual RL episode).
        max_cycles: Truncate after this many steps (default 1800: 30 s at 60 Hz).
        **env_kwargs: Passed to :class:`SSLSoccerEnv` (``field``, ``realism``, ``observe``, ...).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    def __init__(
        self,
        team: str | Team = "blue",
        opponent: str | TeamPolicy | Any = "idle",
        end_on_goal: bool = True,
        max_cycles: int | None = 1800,
        reward_shaping: Mapping[str, float] | None = None,
        render_mode: str | None = None,
        **env_kwargs: Any,
    ) -> None:
        self.team = Team.parse(team)
        self.env = SSLSoccerEnv(
            end_on_goal=end_on_goal,
            max_cycles=max_cycles,
            render_mode=render_mode,
            reward_shaping=reward_shaping,
            **env_kwargs,
        )
        if self.env.observe_modes[self.team] == "frames":
            raise ValueError(
                "the learner's team needs vector observations; give 'frames' only to the opponent, "
                f"e.g. observe={{'{self.team.opponent.value}': 'frames'}}"
            )
        self.render_mode = render_mode
        self.agents = tuple(a for a in self.env.possible_agents if a.startswith(self.team.value + "_"))
        self.opponent_agents = tuple(a for a in self.env.possible_agents if a not in self.agents)
        obs_space = self.env.observation_space(self.agents[0])
        n = len(self.agents)
        self.observation_space = gymnasium.spaces.Box(
            np.tile(obs_space.low, n), np.tile(obs_space.high, n), dtype=np.float32
        )
        act = self.env.action_space(self.agents[0])
        self._act_dim = act.shape[0]
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(n * self._act_dim,), dtype=np.float32)
        context = TeamContext.from_env(self.env, self.team.opponent)
        if isinstance(opponent, str):
            self.opponent = make_team(opponent, context)
        elif isinstance(opponent, TeamPolicy):
            self.opponent = opponent
        elif callable(opponent):
            self.opponent = opponent(context)
        else:
            raise ValueError(f"opponent must be a team name, a TeamPolicy or a factory, got {type(opponent).__name__}")
        self._last_obs: dict[str, np.ndarray] = {}

    def _flat(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([obs[a] for a in self.agents]).astype(np.float32, copy=False)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode (``options`` as for :meth:`SSLSoccerEnv.reset`)."""
        super().reset(seed=seed)
        obs, _ = self.env.reset(seed=seed, options=options)
        self.opponent.reset(None if seed is None else seed + 1)
        self._last_obs = obs
        return self._flat(obs), {"score": (0, 0)}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One control period: the learner's flat action, the opponent's own."""
        a = np.asarray(action, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action has shape {a.shape}; expected {self.action_space.shape} in [-1, 1]")
        actions = {agent: a[i * self._act_dim : (i + 1) * self._act_dim] for i, agent in enumerate(self.agents)}
        opp_obs = {agent: self._last_obs[agent] for agent in self.opponent_agents if agent in self._last_obs}
        actions.update(self.opponent.act(opp_obs))
        # keep the env's agent order for its fast path
        ordered = {agent: actions[agent] for agent in self.env.agents if agent in actions}
        obs, rewards, terms, truncs, infos = self.env.step(ordered)
        self._last_obs = obs
        me = self.agents[0]
        ref = self.env.match.referee.raw_state
        info = {
            "score": (ref.score(self.team), ref.score(self.team.opponent)),
            "shaping": infos[me]["shaping"],
        }
        if "events" in infos[me]:
            info["events"] = infos[me]["events"]
        flat = self._flat(obs) if obs else np.zeros(self.observation_space.shape, dtype=np.float32)
        return flat, float(rewards[me]), bool(terms[me]), bool(truncs[me]), info

    def render(self) -> np.ndarray | None:
        """Render the match (see :meth:`SSLSoccerEnv.render`)."""
        return self.env.render()

    def close(self) -> None:
        """Close the underlying environment."""
        self.env.close()
