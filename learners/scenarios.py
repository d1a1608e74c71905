"""Curriculum scenarios for RL teams (kind ``a``): :class:`ScenarioEnv`, a Gymnasium env over
:class:`~sslenv.wrappers.SingleTeamEnv` whose every episode starts from a scenario of the current stage.

=================  =========================================================================  =====
scenario           start (learner's team frame: it attacks +x)                                  s
=================  =========================================================================  =====
``empty_goal``     ball in their half, our robots anywhere from our half's front to their box;    8
                   every opponent parked at our half's touchlines and idle
``goalie``         as ``empty_goal``, but their goalie (robot 0) is in its goal and plays        10
``small_sided``    their goalie and two field robots play from their half; the rest parked;       15
                   the ball around the halfway line
``full``           a kickoff (either team), every robot plays                                     30
=================  =========================================================================  =====

All scenarios but ``full`` start with FORCE_START. Episodes end at the first goal (reward ±1 plus the
configured shaping terms) or are truncated at the stage's length. Parked robots get zero actions from
:class:`MaskedTeam` (the opponent policy still sees everything and acts; its commands for parked robots are
dropped). Team size stays the same in every stage, so one policy (one observation layout) goes through the
whole curriculum.

``control="attacker"``: the policy drives one robot of the team from that robot's own observation vector (ego
first, so one policy fits every robot): in ``empty_goal``, ``goalie`` and ``small_sided`` a single robot of ours
(a random id each episode) starts on the field and the rest are parked at our goal line's corners with zero
actions; in ``full`` every robot is on the field and the policy drives the one nearest the ball
(:func:`pick_attacker`, the rule :class:`~learners.policy.RLTeam` plays with), the others stand still.
With ``support`` (a team name, e.g. ``"scripted"``) the other robots of a ``full`` episode are not still: the
support team commands all of them at every control period and the policy's action replaces its command for the
attacker, the field robot nearest the ball (robot 0, the support team's goalie, never attacks) — training one
role inside a team. ``action_repeat=k``: every action is held for ``k`` control periods (the policy decides at
60/k Hz); the rewards of those periods are summed and an episode may end inside them.

``info`` at every step has ``scenario``; at the end of an episode also ``goal`` (+1 scored, −1 conceded, 0 none).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np

from sslenv.field import FieldGeometry
from sslenv.policies.base import TeamContext, TeamPolicy, make_team, team_observation
from sslenv.types import Team

__all__ = [
    "CONTROLS",
    "SCENARIOS",
    "MaskedTeam",
    "Scenario",
    "ScenarioEnv",
    "check_support",
    "pick_attacker",
    "sample_start",
]

_R = 0.09  # robot radius used for spacing (m)
_BALL_CLEAR = 0.2  # robots start at least this far from the ball (m)
_ATTACKER_BIAS = 0.15  # the current attacker keeps the ball unless another robot is this much nearer (m)

CONTROLS = ("team", "attacker")
"""What the learner's policy drives: ``team`` — every robot, from all their observations at once; ``attacker`` —
one robot (the one nearest the ball), from its own observation (module docstring)."""


@dataclass(frozen=True)
class Scenario:
    """A curriculum scenario.

    Attributes:
        name: Its name.
        max_seconds: Default episode length (simulated s).
        active: Which opponent robots play, given the team size (None: all).
        doc: One line.
    """

    name: str
    max_seconds: float
    active: Callable[[int], frozenset[int] | None]
    doc: str = ""


SCENARIOS: dict[str, Scenario] = {
    "empty_goal": Scenario("empty_goal", 8.0, lambda n: frozenset(), "score on an empty goal"),
    "goalie": Scenario("goalie", 10.0, lambda n: frozenset({0}), "score against a goalie"),
    "small_sided": Scenario(
        "small_sided", 15.0, lambda n: frozenset(range(min(3, n))), "their goalie and two field robots"
    ),
    "full": Scenario("full", 30.0, lambda n: None, "a full game from a kickoff"),
}
"""The curriculum's scenarios by name (see the module docstring)."""


class MaskedTeam:
    """A team policy of which only some robots play: the others get zero actions (they stand still).

    Args:
        inner: The policy.
        context: Its team context.
        active: Robot ids that play (None: all).
    """

    def __init__(self, inner: TeamPolicy, context: TeamContext, active: frozenset[int] | None = None) -> None:
        self.inner = inner
        self.context = context
        self.active = active
        self.observation = getattr(inner, "observation", "vector")
        self._index = {a: i for i, a in enumerate(context.agents)}
        self._zero = np.zeros(5 if context.action_mode == "velocity" else 6, dtype=np.float32)

    def reset(self, seed: int | None = None) -> None:
        """Reset the inner policy."""
        self.inner.reset(seed)

    def act(self, observations: dict[str, Any]) -> dict[str, np.ndarray]:
        """The inner policy's actions for active robots, zeros for the others."""
        actions = self.inner.act(observations)
        if self.active is None:
            return actions
        return {a: (actions.get(a, self._zero) if self._index[a] in self.active else self._zero) for a in observations}


def _free(x: float, y: float, placed: Sequence[tuple[float, float]], sep: float) -> bool:
    return all(math.hypot(x - px, y - py) >= sep for px, py in placed)


def _sample(
    rng: np.random.Generator,
    box: tuple[float, float, float, float],
    placed: list[tuple[float, float]],
    sep: float,
) -> tuple[float, float]:
    """A point in ``box`` (x0, x1, y0, y1) at least ``sep`` from every placed point (the last try otherwise)."""
    x0, x1, y0, y1 = box
    x = y = 0.0
    for _ in range(500):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        if _free(x, y, placed, sep):
            break
    placed.append((x, y))
    return x, y


def _parking(field: FieldGeometry, n: int) -> list[tuple[float, float]]:
    """Spots along our half's touchlines, from the halfway line back (team frame, m)."""
    hl, hw = field.half_length, field.half_width
    y = hw - 1.5 * _R
    spots = []
    for k in range(n):
        side = 1.0 if k % 2 == 0 else -1.0
        x = -0.25 * hl - (k // 2) * 3.0 * _R
        spots.append((max(x, -hl + 0.3), side * y))
    return spots


def _our_parking(field: FieldGeometry, n: int) -> list[tuple[float, float]]:
    """Spots for our parked robots: along our goal line's corners, away from the goal mouth (team frame, m)."""
    hl, hw = field.half_length, field.half_width
    x = -hl + 1.5 * _R
    spots = []
    for k in range(n):
        side = 1.0 if k % 2 == 0 else -1.0
        spots.append((x, side * (hw - 1.5 * _R - (k // 2) * 3.0 * _R)))
    return spots


def check_support(support: str, control: str, owner: str) -> None:
    """Raise ``ValueError`` unless ``support`` can play the other robots of a learned ``control`` policy: the
    policy must drive one attacker and the support team act from vector observations (``owner`` names what
    asks, for the message)."""
    if control != "attacker":
        raise ValueError(f"{owner}: a support team ({support!r}) plays the robots a learned attacker does not; "
                         f"it needs control='attacker' (--control attacker), got control={control!r}")  # fmt: skip
    mode = team_observation(support)
    if mode != "vector":
        raise ValueError(f"{owner}: support team {support!r} acts from {mode!r} observations; expected a team "
                         "acting from 'vector' observations (e.g. scripted)")  # fmt: skip


def pick_attacker(
    positions: Sequence[tuple[float, float]],
    ball: tuple[float, float],
    current: int = -1,
    eligible: Sequence[int] | None = None,
) -> int:
    """The robot index nearest ``ball`` among ``eligible`` (default all), the ``current`` one kept unless another
    is more than 0.15 m nearer (m; −1 when nobody is eligible)."""
    ids = list(range(len(positions))) if eligible is None else list(eligible)
    if not ids:
        return -1

    def cost(i: int) -> float:
        x, y = positions[i]
        return math.hypot(x - ball[0], y - ball[1]) - (_ATTACKER_BIAS if i == current else 0.0)

    return min(ids, key=cost)


def sample_start(
    scenario: str,
    rng: np.random.Generator,
    field: FieldGeometry,
    n_ours: int,
    n_theirs: int,
    learner: int | None = None,
) -> dict[str, Any]:
    """A scenario start in the learner's team frame: ``{"ours": [(x, y, θ)...], "theirs": [...], "ball": (x, y),
    "command": "FORCE_START"}``, or ``{"kickoff": "us" | "them"}`` for ``full`` (m, rad).

    ``learner``: only our robot with this index is placed in play; the others are parked at our goal line's
    corners (``control="attacker"``).

    Raises:
        ValueError: for an unknown scenario.
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; expected one of {sorted(SCENARIOS)}")
    if scenario == "full":
        return {"kickoff": "us" if rng.random() < 0.5 else "them"}
    hl, hw = field.half_length, field.half_width
    sep = 2 * _R + 0.06
    placed: list[tuple[float, float]] = []
    theirs: list[tuple[float, float, float]] = []
    parking = _parking(field, n_theirs)
    active = SCENARIOS[scenario].active(n_theirs)
    for i in range(n_theirs):
        if active is not None and i in active:
            continue
        x, y = parking[i]
        placed.append((x, y))
        theirs.append((x, y, 0.0))
    if scenario == "small_sided":
        ball_box = (-0.3 * hl, 0.4 * hl, -0.7 * hw, 0.7 * hw)
        ours_box = (-0.7 * hl, 0.5 * hl, -0.85 * hw, 0.85 * hw)
    else:
        ball_box = (0.15 * hl, 0.7 * hl, -0.6 * hw, 0.6 * hw)
        ours_box = (-0.2 * hl, 0.75 * hl, -0.85 * hw, 0.85 * hw)
    ball = _sample(rng, ball_box, placed, _R + 0.05)
    placed_with_ball = placed  # the ball's spot is in `placed` now; robots keep _BALL_CLEAR from it
    active_poses: dict[int, tuple[float, float, float]] = {}
    for i in sorted(active or ()):
        if i == 0:  # their goalie in its goal mouth, facing the field
            gx, gy = hl - 1.5 * _R, float(rng.uniform(-0.1, 0.1)) * field.goal_width
            placed_with_ball.append((gx, gy))
            active_poses[i] = (gx, gy, math.pi)
        else:
            x, y = _sample(rng, (0.1 * hl, 0.8 * hl, -0.8 * hw, 0.8 * hw), placed_with_ball, max(sep, _BALL_CLEAR))
            active_poses[i] = (x, y, math.pi)
    ours = []
    if learner is not None:
        spots = iter(_our_parking(field, n_ours - 1))
        for i in range(n_ours):
            if i != learner:
                x, y = next(spots)
                placed_with_ball.append((x, y))
                ours.append((x, y, 0.0))
    for i in range(n_ours):
        if learner is not None and i != learner:
            continue
        x, y = _sample(rng, ours_box, placed_with_ball, max(sep, _BALL_CLEAR))
        pose = (x, y, float(rng.uniform(-math.pi, math.pi)))
        if learner is None:
            ours.append(pose)
        else:
            ours.insert(i, pose)
    # the parked robots come first in `theirs`: put every opponent in id order
    by_id: list[tuple[float, float, float]] = []
    parked = iter(theirs)
    for i in range(n_theirs):
        by_id.append(active_poses[i] if i in active_poses else next(parked))
    return {"ours": ours, "theirs": by_id, "ball": ball, "command": "FORCE_START"}


def _to_league(pose: Sequence[float], team: Team) -> tuple[float, ...]:
    """Team frame → league frame at the start of a match (blue defends −x in the first half)."""
    if team is Team.BLUE:
        return tuple(float(v) for v in pose)
    if len(pose) == 3:
        return (-float(pose[0]), -float(pose[1]), math.atan2(-math.sin(pose[2]), -math.cos(pose[2])))
    return (-float(pose[0]), -float(pose[1]))


class ScenarioEnv(gymnasium.Env):
    """The single-team env whose episodes start from curriculum scenarios (see the module docstring).

    Args:
        opponent: The opponent: a registered team name, ``rl:path.zip``, a :class:`TeamPolicy` factory
            (called with the opponent's :class:`TeamContext`), or a mapping scenario name → one of those for
            per-stage opponents.
        scenarios: The stages' scenarios, in order (the env starts in stage 0; :meth:`set_stage` moves on).
        max_seconds: Episode length per stage (simulated s; None entries: the scenario's default).
        team: The learner's colour.
        field: Field preset.
        realism: Realism preset.
        n_robots: Robots per team (default the field's).
        reward_shaping: Weights of the env's shaping terms.
        seed: Seed of the scenario sampler (``reset(seed=...)`` re-seeds it).
        control: ``"team"`` (the policy drives every robot) or ``"attacker"`` (one robot, from its own
            observation; module docstring).
        action_repeat: Control periods every action is held for (1: the policy acts at 60 Hz).
        features: ``"raw"`` (the env's vectors) or ``"egocentric"`` (each robot's vector followed by
            :data:`learners.features.EGO_FEATURES`).
        support: With ``control="attacker"``: a team acting from vector observations that plays our other
            robots in ``full`` episodes (module docstring); None: they stand still.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        opponent: str | Callable[[TeamContext], TeamPolicy] | Mapping[str, Any] = "idle",
        scenarios: Sequence[str] = ("full",),
        max_seconds: Sequence[float | None] | None = None,
        team: str = "blue",
        field: str = "cmdragons2002",
        realism: str = "cmdragons2002",
        n_robots: int | None = None,
        reward_shaping: Mapping[str, float] | None = None,
        seed: int | None = None,
        render_mode: str | None = None,
        control: str = "team",
        action_repeat: int = 1,
        features: str = "raw",
        support: str | None = None,
    ) -> None:
        from learners.features import EGO_FEATURES, FEATURES
        from sslenv.wrappers.single_team import SingleTeamEnv

        if features not in FEATURES:
            raise ValueError(f"features must be one of {FEATURES}, got {features!r}")
        self.features = features
        if control not in CONTROLS:
            raise ValueError(f"control must be one of {CONTROLS}, got {control!r}")
        if isinstance(action_repeat, bool) or not isinstance(action_repeat, int) or action_repeat < 1:
            raise ValueError(
                f"action_repeat must be a positive int (control periods per action), got {action_repeat!r}"
            )
        if support is not None:
            check_support(support, control, "ScenarioEnv")
        self.control = control
        self.action_repeat = action_repeat
        self.scenarios = tuple(scenarios)
        if not self.scenarios:
            raise ValueError("ScenarioEnv needs at least one scenario")
        for s in self.scenarios:
            if s not in SCENARIOS:
                raise ValueError(f"unknown scenario {s!r}; expected one of {sorted(SCENARIOS)}")
        seconds = list(max_seconds) if max_seconds is not None else [None] * len(self.scenarios)
        if len(seconds) != len(self.scenarios):
            raise ValueError(f"max_seconds has {len(seconds)} entries for {len(self.scenarios)} scenarios")
        self.max_seconds = [
            SCENARIOS[s].max_seconds if v is None else float(v) for s, v in zip(self.scenarios, seconds)
        ]
        self.team = Team.parse(team)
        self.render_mode = render_mode
        self._opponent_spec = opponent
        self._kwargs = {
            "team": self.team,
            "field": field,
            "realism": realism,
            "n_robots": n_robots,
            "reward_shaping": dict(reward_shaping or {}),
            "end_on_goal": True,
            "max_cycles": None,
            "render_mode": render_mode,
        }
        self._envs: dict[str, tuple[SingleTeamEnv, MaskedTeam]] = {}
        self.stage = 0
        first = self._env_for(self.scenarios[0])[0]
        self.field = first.env.field
        self.dt = first.env.physics_config.dt
        self.n_ours = len(first.agents)
        self.n_theirs = len(first.opponent_agents)
        self._obs_size = first.observation_space.shape[0] // self.n_ours
        self._act_size = first.action_space.shape[0] // self.n_ours
        low, high = first.observation_space.low, first.observation_space.high
        n_views = self.n_ours
        if control == "attacker":
            low, high, n_views = low[: self._obs_size], high[: self._obs_size], 1
            self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(self._act_size,), dtype=np.float32)
        else:
            self.action_space = first.action_space
        if features == "egocentric":
            extra = np.full(len(EGO_FEATURES) * n_views, 5.0, dtype=np.float32)
            low, high = np.concatenate([low, -extra]), np.concatenate([high, extra])
        self.observation_space = gymnasium.spaces.Box(low, high, dtype=np.float32)
        layout = first.env.layouts[self.team]
        self._scale = (float(layout.x_scale), float(layout.y_scale))
        self._flat = np.zeros(first.observation_space.shape, dtype=np.float32)
        self._eligible: tuple[int, ...] = tuple(range(self.n_ours))
        self.attacker = 0
        self.support: Any = None
        if support is not None:
            self.support = make_team(support, TeamContext.from_env(first.env, self.team))
        self._supported = False
        self._rng = np.random.default_rng(seed)
        self._current: Any = None
        self._steps = 0
        self._limit = 1
        self.episode_scenario = self.scenarios[0]

    # ---------------------------------------------------------------------------------------------- opponents

    def _opponent_for(self, scenario: str) -> Any:
        spec = self._opponent_spec
        if isinstance(spec, Mapping):
            return spec.get(scenario, spec.get("default", "idle"))
        return spec

    def _env_for(self, scenario: str) -> tuple[Any, MaskedTeam]:
        from sslenv.wrappers.single_team import SingleTeamEnv

        spec = self._opponent_for(scenario)
        key = spec if isinstance(spec, str) else f"<{id(spec)}>"
        if key in self._envs:
            return self._envs[key]
        opp_colour = self.team.opponent.value
        mode = team_observation(spec) if isinstance(spec, str) else getattr(spec, "observation", "vector")
        observe = {self.team.value: "vector", opp_colour: mode}
        holder: dict[str, MaskedTeam] = {}

        def build(context: TeamContext) -> MaskedTeam:
            inner = make_team(spec, context) if isinstance(spec, str) else spec(context)
            holder["team"] = MaskedTeam(inner, context)
            return holder["team"]

        env = SingleTeamEnv(opponent=build, observe=observe, **self._kwargs)
        self._envs[key] = (env, holder["team"])
        return self._envs[key]

    # ---------------------------------------------------------------------------------------------- stages

    def set_stage(self, stage: int) -> None:
        """Episodes from the next reset on start from stage ``stage``'s scenario."""
        if not 0 <= stage < len(self.scenarios):
            raise ValueError(f"stage {stage} out of range 0..{len(self.scenarios) - 1}")
        self.stage = int(stage)

    # ---------------------------------------------------------------------------------------------- episode

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """An episode from the current stage's scenario (``options={"scenario": name}`` overrides it)."""
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        scenario = (options or {}).get("scenario", self.scenarios[self.stage])
        if scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; expected one of {sorted(SCENARIOS)}")
        seconds = (
            self.max_seconds[self.scenarios.index(scenario)]
            if scenario in self.scenarios
            else SCENARIOS[scenario].max_seconds
        )
        self.episode_scenario = scenario
        env, masked = self._env_for(scenario)
        masked.active = SCENARIOS[scenario].active(self.n_theirs)
        learner = None
        if self.control == "attacker" and scenario != "full":
            learner = int(self._rng.integers(self.n_ours))
        start = sample_start(scenario, self._rng, self.field, self.n_ours, self.n_theirs, learner=learner)
        reset_options: dict[str, Any] = {}
        if scenario == "full":
            reset_options["kickoff"] = self.team.value if start["kickoff"] == "us" else self.team.opponent.value
        else:
            robots = {}
            for i, pose in enumerate(start["ours"]):
                robots[env.agents[i]] = _to_league(pose, self.team)
            for i, pose in enumerate(start["theirs"]):
                robots[env.opponent_agents[i]] = _to_league(pose, self.team)
            reset_options.update(robots=robots, ball=_to_league(start["ball"], self.team), command=start["command"])
        episode_seed = int(self._rng.integers(2**31 - 1))
        obs, info = env.reset(seed=episode_seed, options=reset_options)
        self._current = env
        self._steps = 0
        self._limit = max(1, int(round(seconds / self.dt)))
        self._eligible = tuple(range(self.n_ours)) if learner is None else (learner,)
        self._supported = self.support is not None and scenario == "full"
        if self._supported:
            self.support.reset(episode_seed)
            if self.n_ours > 1:
                self._eligible = tuple(range(1, self.n_ours))  # robot 0 is the support team's goalie
        self.attacker = -1
        info = dict(info, scenario=scenario)
        return self._observe(obs), info

    # ---------------------------------------------------------------------------------------------- control

    def _observe(self, flat: np.ndarray) -> np.ndarray:
        """The policy's observation of the team's flat one (attacker: re-picks the attacker, its vector)."""
        from learners.features import augment

        self._flat = flat
        n = self.n_ours
        if self.control == "attacker":
            self.attacker = pick_attacker(
                self.positions(flat), self._ball(flat), self.attacker, self._eligible
            )  # fmt: skip
            k = self.attacker * self._obs_size
            flat, n = flat[k : k + self._obs_size], 1
        if self.features == "egocentric":
            return augment(flat, n, self._scale[0], self._scale[1], self.field.half_length)
        return flat

    def positions(self, flat: np.ndarray | None = None) -> list[tuple[float, float]]:
        """Our robots' observed positions (team frame, m), from the team's flat observation."""
        flat = self._flat if flat is None else flat
        sx, sy = self._scale
        return [(float(flat[i * self._obs_size]) * sx, float(flat[i * self._obs_size + 1]) * sy)
                for i in range(self.n_ours)]  # fmt: skip

    def _ball(self, flat: np.ndarray) -> tuple[float, float]:
        sx, sy = self._scale
        return float(flat[10]) * sx, float(flat[11]) * sy  # the ego block (10 values), then ball x, y

    def team_observations(self) -> dict[str, np.ndarray]:
        """Our agents' current observation vectors by agent name (for a scripted team acting in this env)."""
        agents = self._current.agents
        return {a: self._flat[i * self._obs_size : (i + 1) * self._obs_size] for i, a in enumerate(agents)}

    def team_action(self, actions: Mapping[str, np.ndarray]) -> np.ndarray:
        """This env's action from a team's per-agent actions (attacker: the current attacker's only)."""
        agents = self._current.agents
        zero = np.zeros(self._act_size, dtype=np.float32)
        if self.control == "attacker":
            return np.asarray(actions.get(agents[self.attacker], zero), dtype=np.float32)
        return np.concatenate([np.asarray(actions.get(a, zero), dtype=np.float32) for a in agents])

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One decision: ``action`` held for ``action_repeat`` control periods (see :meth:`SingleTeamEnv.step`);
        the reward is their sum."""
        if self._current is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action has shape {a.shape}; expected {self.action_space.shape} in [-1, 1]")
        if self.control == "attacker":
            full = np.zeros(self._act_size * self.n_ours, dtype=np.float32)
            k = self.attacker * self._act_size
            full[k : k + self._act_size] = a
            a = full
        total = 0.0
        terminated = truncated = False
        info: dict[str, Any] = {}
        flat = self._flat
        for _ in range(self.action_repeat):
            if self._supported:
                a = self._with_support(a)
            flat, reward, terminated, truncated, info = self._current.step(a)
            self._flat = flat
            total += reward
            self._steps += 1
            if not terminated and self._steps >= self._limit:
                truncated = True
            if terminated or truncated:
                break
        info = dict(info, scenario=self.episode_scenario)
        if terminated or truncated:
            ours, theirs = info.get("score", (0, 0))
            info["goal"] = int(np.sign(ours - theirs))
        return self._observe(flat), float(total), terminated, truncated, info

    def _with_support(self, full: np.ndarray) -> np.ndarray:
        """The support team's commands for every robot but the attacker, whose row of ``full`` is kept."""
        commands = self.support.act(self.team_observations())
        out = np.array(full, dtype=np.float32, copy=True)
        for i, agent in enumerate(self._current.agents):
            if i != self.attacker and agent in commands:
                out[i * self._act_size : (i + 1) * self._act_size] = np.asarray(commands[agent], dtype=np.float32)
        return out

    def render(self) -> np.ndarray | None:
        """Render the current episode."""
        return None if self._current is None else self._current.render()

    def close(self) -> None:
        """Close every inner env."""
        for env, _ in self._envs.values():
            env.close()
        self._envs.clear()
