"""SSL soccer as a PettingZoo parallel environment.

==================  ================================================================================
Import              ``from sslenv import ssl_soccer_v0`` — ``parallel_env``, ``env`` (AEC), ``raw_env``
Agents              ``blue_0 … blue_{n-1}``, ``yellow_0 … yellow_{m-1}`` (5 a side on the 2002 field)
Action shape        (5,) ``velocity`` mode; (6,) ``wheels`` mode
Action values       [−1, 1]
Observation shape   (10 + 6 + 9(n−1) + 9m + 21,) — 118 for 5 v 5, 136 for 6 v 6, 226 for 11 v 11
Observation values  finite bounds, see :mod:`sslenv.soccer.observation`
==================  ================================================================================

A small-size league match on a pymunk field: omni- and diff-drive robots with traction-limited
acceleration, a rolling ball, kickers and dribblers, an automatic referee (goals, kickoffs, ball out →
STOP → free kick, no-progress restarts, halves), and what real teams get instead of the truth: delayed,
noisy, lossy vision frames at the camera rate and lossy, delayed radio commands (realism presets
``ideal``, ``cmdragons2002``, ``realistic``).

Observations
    One float32 vector per agent in its **team frame** (own goal at −x): the ego robot first, then the
    ball, teammates, opponents and the referee/game block; layout, scales and bounds in
    :mod:`sslenv.soccer.observation`. :meth:`SSLSoccerEnv.decode` turns a vector back into structured
    detections so scripted teams can act from observations alone. ``observe="truth"`` gives the same
    layout filled with the exact current state; ``observe="tracked"`` fills it from a Kalman tracker of
    each team's own (:mod:`sslenv.tracking`, told the commands that team sent), predicted to when the next
    command takes effect — filtered velocities, no finite differences. ``observe="frames"`` gives each agent its team's
    :class:`TeamFrames` instead — the raw detection frames delivered this step plus the referee state, what
    a real team receives from SSL-Vision and the referee box (the playbook agent's input). A mapping sets
    the mode per team, e.g. ``observe={"blue": "frames", "yellow": "vector"}``.

Actions
    ``action_mode="velocity"`` (default): ``(vx, vy, ω, kick, dribble)`` — robot-frame velocity as a
    fraction of the robot's ``max_speed`` (the norm of (vx, vy) is capped there) and ``peak_angular_speed``;
    ``kick > 0`` arms the kicker at ``kick × kick_max_speed`` (it fires when the ball is on the kicker);
    ``dribble > 0`` runs the dribbler. Diffbots ignore ``vy``. ``action_mode="wheels"``:
    ``(w1, w2, w3, w4, kick, dribble)`` — wheel rim speeds as fractions of the robot's largest wheel speed
    (3-wheel omnibots ignore w4, diffbots use w1 = left, w2 = right). Values outside [−1, 1] are clipped;
    NaN or infinite values, wrong shapes and unknown agents raise ``ValueError``. Agents missing from the
    action dict get a zero action (stand still, no kick).

Rewards
    +1 to every agent of the scoring team and −1 to every agent of the conceding team, per goal.
    Named shaping terms (team frame) are in ``infos[agent]["shaping"]`` (one info dict per team, shared
    by its agents: treat it as read-only): ``ball_progress`` (m the ball
    moved toward the opponents' goal this step), ``ball_approach`` (m the team's nearest robot got closer
    to the ball) and ``kicks`` (kicks by the team this step). ``reward_shaping={"ball_progress": 0.1}``
    adds weighted terms to the reward.

Episodes
    ``end_on_goal=True`` ends the episode at the first goal (for RL); otherwise a full match of two halves
    with kickoffs after goals ends at full time. ``max_cycles`` truncates. ``reset(options=...)`` places
    robots and ball: ``{"robots": {"blue_0": (x, y, θ), ...}, "ball": (x, y[, vx, vy]), "kickoff": "yellow",
    "command": "FORCE_START", "formation": "kickoff" | "random"}`` (league frame, m and rad).

Arguments
    ``field`` (``"cmdragons2002"``, ``"division_b"``, ``"division_a"`` or a ``FieldGeometry``),
    ``realism`` (preset name or ``RealismConfig``), ``blue_robots`` / ``yellow_robots`` (``"omni"``,
    ``"diff"``, ``"mixed"`` or a list of ``RobotSpec``), ``n_robots`` (per team; default the field's),
    ``observe`` (``"vector"`` | ``"truth"`` | ``"tracked"`` | ``"frames"``, or a mapping team → mode), ``action_mode``,
    ``end_on_goal``, ``max_cycles``, ``half_duration_s``, ``physics`` (``PhysicsConfig``),
    ``referee`` (``RefereeConfig``), ``reward_shaping``, ``render_mode`` (``"rgb_array"`` | ``"human"``),
    ``render_width`` (px).

Version history
    v0: first release.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv

from sslenv._fast import fast_init
from sslenv.config import PhysicsConfig, RefereeConfig, get_realism
from sslenv.field import FieldGeometry, get_field
from sslenv.match import Match
from sslenv.robots import RobotSpec, team_specs
from sslenv.soccer.observation import DecodedObservation, ObservationBuilder, ObservationLayout
from sslenv.types import DetectionFrame, RefereeCommand, RefereeState, Team

__all__ = ["SSLSoccerEnv", "SHAPING_TERMS", "TeamFrames", "FramesSpace", "agent_name", "parse_agent"]

SHAPING_TERMS = ("ball_progress", "ball_approach", "kicks")
_OBSERVE = ("vector", "truth", "tracked", "frames")
_ACTION_MODES = ("velocity", "wheels")
_OPTION_KEYS = ("robots", "ball", "kickoff", "command", "formation")


def _observe_modes(observe: str | Mapping[str, str]) -> dict[Team, str]:
    """Per-team observation modes from ``observe`` (one mode, or a mapping team → mode)."""
    if isinstance(observe, str):
        modes = {team: observe for team in Team}
    elif isinstance(observe, Mapping):
        modes = {Team.parse(team): mode for team, mode in observe.items()}
        for team in Team:
            modes.setdefault(team, "vector")
    else:
        raise ValueError(f"observe must be a mode or a mapping team → mode, got {type(observe).__name__}")
    for mode in modes.values():
        if mode not in _OBSERVE:
            raise ValueError(f"unknown observe mode {mode!r}; expected one of {_OBSERVE}")
    vector_modes = {mode for mode in modes.values() if mode in ("vector", "truth")}
    if len(vector_modes) > 1:
        raise ValueError(
            "observe: 'vector' and 'truth' cannot be mixed between the teams (use one of them, or 'frames' for a team)"
        )
    return modes


@fast_init
@dataclass(frozen=True)
class TeamFrames:
    """The observation of a team in ``observe="frames"`` mode (the same object for all its agents).

    Attributes:
        team: The observing team.
        time: Simulation time of this step (s).
        frames: Detection frames delivered during this step (league frame), oldest first; often one,
            sometimes none (camera rate below the control rate) or several (latency jitter).
        referee: The referee state now.
    """

    team: Team
    time: float
    frames: tuple[DetectionFrame, ...]
    referee: RefereeState

    dtype = None  # like its space: not an array (PettingZoo's checks compare the two)


class FramesSpace(gymnasium.spaces.Space):
    """Observation space of ``observe="frames"`` agents: :class:`TeamFrames` values."""

    def __init__(self, team: Team, seed: int | None = None) -> None:
        super().__init__(shape=None, dtype=None, seed=seed)
        self.team = team

    def sample(self, mask: Any = None, probability: Any = None) -> TeamFrames:
        """An observation with no frames (there is no meaningful random detection stream)."""
        return TeamFrames(self.team, 0.0, (), RefereeState())

    def contains(self, x: Any) -> bool:
        """True for this team's :class:`TeamFrames`."""
        return isinstance(x, TeamFrames) and x.team is self.team

    @property
    def is_np_flattenable(self) -> bool:
        """Frames are not a fixed-size vector."""
        return False

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FramesSpace) and other.team is self.team

    def __repr__(self) -> str:
        return f"FramesSpace({self.team.value})"


def agent_name(team: Team, index: int) -> str:
    """``blue_3`` for blue robot 3."""
    return f"{team.value}_{index}"


def parse_agent(agent: str) -> tuple[Team, int]:
    """(team, robot id) of an agent name.

    Raises:
        ValueError: for a name that is not ``<blue|yellow>_<id>``.
    """
    try:
        colour, index = agent.rsplit("_", 1)
        return Team.parse(colour), int(index)
    except (ValueError, AttributeError):
        raise ValueError(f"not an agent name: {agent!r}; expected 'blue_<id>' or 'yellow_<id>'") from None


class SSLSoccerEnv(ParallelEnv):
    """The SSL soccer parallel environment (see the module docstring for the full card)."""

    metadata = {
        "name": "ssl_soccer_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 30,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        field: str | FieldGeometry = "cmdragons2002",
        realism: str | Any = "cmdragons2002",
        blue_robots: str | list[RobotSpec] = "omni",
        yellow_robots: str | list[RobotSpec] = "omni",
        n_robots: int | None = None,
        observe: str | Mapping[str, str] = "vector",
        action_mode: str = "velocity",
        end_on_goal: bool = False,
        max_cycles: int | None = None,
        half_duration_s: float | None = None,
        physics: PhysicsConfig | None = None,
        referee: RefereeConfig | None = None,
        reward_shaping: Mapping[str, float] | None = None,
        render_mode: str | None = None,
        render_width: int = 720,
    ) -> None:
        self.field = get_field(field)
        self.realism = get_realism(realism)
        self.observe_modes = _observe_modes(observe)
        if action_mode not in _ACTION_MODES:
            raise ValueError(f"unknown action_mode {action_mode!r}; expected one of {_ACTION_MODES}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        if max_cycles is not None and (not isinstance(max_cycles, int) or max_cycles < 1):
            raise ValueError(f"max_cycles must be a positive int or None, got {max_cycles!r}")
        shaping = dict(reward_shaping or {})
        unknown = set(shaping) - set(SHAPING_TERMS)
        if unknown:
            raise ValueError(f"unknown reward_shaping terms {sorted(unknown)}; expected some of {SHAPING_TERMS}")
        n = self.field.robots_per_team if n_robots is None else n_robots
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"n_robots must be a positive int, got {n_robots!r}")
        self.physics_config = physics or PhysicsConfig()
        referee_config = referee or RefereeConfig()
        if half_duration_s is not None:
            referee_config = replace(referee_config, half_duration_s=half_duration_s)
        self.referee_config = referee_config
        self.observe = observe if isinstance(observe, str) else dict(observe)
        self._truth_vectors = Team.BLUE in self.observe_modes and "truth" in self.observe_modes.values()
        self.action_mode = action_mode
        self.end_on_goal = end_on_goal
        self.max_cycles = max_cycles
        self.reward_shaping = shaping
        self.render_mode = render_mode
        self.render_width = render_width

        blue = team_specs(blue_robots, n)
        yellow = team_specs(yellow_robots, n)
        self.match = Match(self.field, blue, yellow, self.realism, self.physics_config, referee_config)
        self.specs = self.match.specs
        self.n_blue = len(blue)
        self.possible_agents = [agent_name(Team.BLUE, i) for i in range(len(blue))] + [
            agent_name(Team.YELLOW, i) for i in range(len(yellow))
        ]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._team_of = {a: (Team.BLUE if i < self.n_blue else Team.YELLOW) for a, i in self._index.items()}
        self.builder = ObservationBuilder(
            self.field,
            len(blue),
            len(yellow),
            np.array([s.is_diff for s in self.specs]),
            referee_config.half_duration_s,
        )
        self.layouts = self.builder.layouts
        low_b, high_b = self.layouts[Team.BLUE].bounds()
        low_y, high_y = self.layouts[Team.YELLOW].bounds()
        frames_spaces = {team: FramesSpace(team) for team in Team}
        vector_spaces = {
            Team.BLUE: gymnasium.spaces.Box(low_b, high_b, dtype=np.float32),
            Team.YELLOW: gymnasium.spaces.Box(low_y, high_y, dtype=np.float32),
        }
        self.observation_spaces = {
            a: frames_spaces[self._team_of[a]]
            if self.observe_modes[self._team_of[a]] == "frames"
            else vector_spaces[self._team_of[a]]
            for a in self.possible_agents
        }
        self._frames_teams = tuple(t for t in Team if self.observe_modes[t] == "frames")
        self._vector_teams = tuple(t for t in Team if self.observe_modes[t] in ("vector", "truth"))
        self._tracked_teams = tuple(t for t in Team if self.observe_modes[t] == "tracked")
        self._trackers: dict[Team, Any] = {}
        self._tracked_builders: dict[Team, ObservationBuilder] = {}
        if self._tracked_teams:
            is_diff = np.array([s.is_diff for s in self.specs])
            for team in self._tracked_teams:
                self._tracked_builders[team] = ObservationBuilder(
                    self.field, len(blue), len(yellow), is_diff, referee_config.half_duration_s
                )
        self._action_dim = 5 if action_mode == "velocity" else 6
        self.action_spaces = {
            a: gymnasium.spaces.Box(-1.0, 1.0, shape=(self._action_dim,), dtype=np.float32)
            for a in self.possible_agents
        }
        n_all = len(self.specs)
        state_size = n_all * 6 + 4
        self.state_space = gymnasium.spaces.Box(-100.0, 100.0, shape=(state_size,), dtype=np.float32)

        kick_max = self.match.world.kick_max_speed
        self._scale = np.array([[s.max_speed, s.max_speed, s.peak_angular_speed, kick_max, 1.0] for s in self.specs])
        if action_mode == "wheels":
            forward = np.zeros((n_all, 3, 4))
            wheel_max = np.zeros(n_all)
            for i, s in enumerate(self.specs):
                forward[i, :, : s.n_wheels] = s.forward_matrix()
                wheel_max[i] = s.max_wheel_speed
            self._forward = forward * wheel_max[:, None, None]
            self._kick_scale = np.array([kick_max, 1.0])
        self._actions = np.zeros((n_all, self._action_dim))
        self._action_low = np.array([-1.0] * (self._action_dim - 2) + [0.0, 0.0])
        self._commands = np.zeros((n_all, 5))
        self._renderer: Any = None
        self._root_seed = np.random.SeedSequence()
        self._cycles = 0
        self._live: frozenset[str] = frozenset()
        self._live_order: tuple[str, ...] = ()
        self._live_rows = np.zeros(0, dtype=np.intp)
        self._shaping_prev: dict[Team, tuple[float, float]] = {}

    # ----------------------------------------------------------------------------------------- spaces
    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        """The agent's observation space (the same object on every call)."""
        return self.observation_spaces[self._check_agent(agent)]

    def action_space(self, agent: str) -> gymnasium.spaces.Box:
        """The agent's action space (the same object on every call)."""
        return self.action_spaces[self._check_agent(agent)]

    def _check_agent(self, agent: str) -> str:
        if agent not in self._index:
            raise ValueError(f"unknown agent {agent!r}; agents of this env are {self.possible_agents}")
        return agent

    def layout(self, team: Team | str) -> ObservationLayout:
        """The observation layout of ``team``'s agents."""
        return self.layouts[Team.parse(team)]

    def decode(self, agent: str, observation: np.ndarray) -> DecodedObservation:
        """Structured team-frame detections from ``agent``'s observation vector."""
        team, index = parse_agent(self._check_agent(agent))
        return self.layouts[team].decode(observation, index)

    # ----------------------------------------------------------------------------------------- reset
    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Start an episode (a match from its first kickoff unless ``options`` say otherwise)."""
        if seed is not None:
            self._root_seed = np.random.SeedSequence(seed)
        episode_seed = self._root_seed.spawn(1)[0]
        match_seed, start_seed = episode_seed.spawn(2)
        options = dict(options or {})
        unknown = set(options) - set(_OPTION_KEYS)
        if unknown:
            # PettingZoo's API test passes options of its own: warn rather than fail
            gymnasium.logger.warn(f"ignoring unknown reset options {sorted(unknown)}; known: {_OPTION_KEYS}")
        kickoff = Team.parse(options.get("kickoff", "blue"))
        command = options.get("command")
        if command is not None:
            try:
                command = RefereeCommand[str(command).upper()]
            except KeyError:
                names = [c.name for c in RefereeCommand]
                raise ValueError(f"unknown referee command {options['command']!r}; expected one of {names}") from None
        formation = options.get("formation", "kickoff")
        if formation not in ("kickoff", "random"):
            raise ValueError(f"unknown formation {formation!r}; expected 'kickoff' or 'random'")
        robots: dict[int, tuple[float, float, float]] = {}
        ball = options.get("ball")
        if formation == "random":
            rng = np.random.default_rng(start_seed)
            robots, random_ball = self._random_start(rng)
            ball = ball if ball is not None else random_ball
            if command is None:
                command = RefereeCommand.FORCE_START
        for agent, pose in dict(options.get("robots") or {}).items():
            robots[self._index[self._check_agent(agent)]] = tuple(float(v) for v in pose)  # type: ignore[assignment]
        if ball is not None:
            ball = tuple(float(v) for v in ball)
        self.match.reset(match_seed, kickoff, robots=robots, ball=ball, command=command)
        self.agents = list(self.possible_agents)
        self._live = frozenset(self.agents)
        self._live_order = tuple(self.agents)
        self._live_rows = np.array([self._index[a] for a in self.agents], dtype=np.intp)
        self._cycles = 0
        self.builder.reset()
        if self._tracked_teams:
            self._new_trackers()
        self._observe_now()
        self._shaping_prev = self._shaping_states()
        obs = self._observations()
        infos = {a: {} for a in self.agents}
        if self.render_mode == "human":
            self.render()
        return obs, infos

    def _random_start(self, rng: np.random.Generator) -> tuple[dict[int, tuple[float, float, float]], tuple]:
        f = self.field
        placed: list[tuple[float, float, float]] = []
        robots: dict[int, tuple[float, float, float]] = {}
        for i, spec in enumerate(self.specs):
            for _ in range(1000):
                x = rng.uniform(-f.half_length + spec.radius, f.half_length - spec.radius)
                y = rng.uniform(-f.half_width + spec.radius, f.half_width - spec.radius)
                if all(math.hypot(x - px, y - py) > pr + spec.radius + 0.05 for px, py, pr in placed):
                    break
            placed.append((x, y, spec.radius))
            robots[i] = (float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        rb = self.physics_config.ball_radius
        for _ in range(1000):
            bx = rng.uniform(-f.half_length * 0.9, f.half_length * 0.9)
            by = rng.uniform(-f.half_width * 0.9, f.half_width * 0.9)
            if all(math.hypot(bx - px, by - py) > pr + rb + 0.05 for px, py, pr in placed):
                break
        return robots, (float(bx), float(by))

    # ----------------------------------------------------------------------------------------- step
    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One control period for every agent (see the module docstring for actions and rewards)."""
        if not self.agents:
            raise RuntimeError("the episode is over (or reset() was never called): call reset() first")
        commands = self._convert_actions(actions)
        match = self.match
        events = match.step(commands)
        self._cycles += 1
        self._observe_now()
        obs = self._observations()

        agents = self.agents
        goal_blue = goal_yellow = False
        if events:
            goal_blue = "goal_blue" in events
            goal_yellow = "goal_yellow" in events
        shaping = self._shaping()
        blue_reward = float(goal_blue) - float(goal_yellow)
        yellow_reward = -blue_reward
        if self.reward_shaping:
            sb, sy = shaping[Team.BLUE], shaping[Team.YELLOW]
            blue_reward += sum(w * sb[k] for k, w in self.reward_shaping.items())
            yellow_reward += sum(w * sy[k] for k, w in self.reward_shaping.items())
        n_blue = self.n_blue
        if len(agents) == len(self.possible_agents):
            rewards = dict(zip(agents, [blue_reward] * n_blue + [yellow_reward] * (len(agents) - n_blue)))
        else:
            team_of = self._team_of
            rewards = {a: blue_reward if team_of[a] is Team.BLUE else yellow_reward for a in agents}
        done = match.match_over or (self.end_on_goal and (goal_blue or goal_yellow))
        truncated = self.max_cycles is not None and self._cycles >= self.max_cycles and not done
        terminations = dict.fromkeys(agents, done)
        truncations = dict.fromkeys(agents, truncated)
        # one info dict per team, shared by its agents (treat as read-only)
        sb, sy = shaping[Team.BLUE], shaping[Team.YELLOW]
        if events:
            ev = tuple(events)
            info_b, info_y = {"shaping": sb, "events": ev}, {"shaping": sy, "events": ev}
        else:
            info_b, info_y = {"shaping": sb}, {"shaping": sy}
        if len(agents) == len(self.possible_agents):
            infos = dict(zip(agents, [info_b] * n_blue + [info_y] * (len(agents) - n_blue)))
        else:
            team_of = self._team_of
            infos = {a: info_b if team_of[a] is Team.BLUE else info_y for a in agents}
        if done or truncated:
            self.agents = []
            self._live = frozenset()
            self._live_order = ()
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos

    def _convert_actions(self, actions: Mapping[str, Any]) -> np.ndarray:
        if type(actions) is not dict and not isinstance(actions, Mapping):
            raise ValueError(f"actions must be a dict of agent name → action, got {type(actions).__name__}")
        buf = self._actions
        shape = (self._action_dim,)
        fast = False
        if len(actions) == len(self._live) and tuple(actions) == self._live_order:
            # fast path: one action per live agent, in agent order — one stack instead of a loop
            try:
                stacked = np.array(list(actions.values()), dtype=np.float64)
                fast = stacked.shape == (len(actions), self._action_dim)
            except (ValueError, TypeError):
                fast = False
            if fast:
                if len(actions) == len(buf):
                    buf[:] = stacked
                else:
                    buf.fill(0.0)
                    buf[self._live_rows] = stacked
        if not fast:
            buf.fill(0.0)
            index = self._index
            for agent, action in actions.items():
                i = index.get(agent)
                if i is None:
                    raise ValueError(
                        f"action for unknown agent {agent!r}; agents of this env are {self.possible_agents}"
                    )
                if agent not in self._live:
                    raise ValueError(f"action for agent {agent!r}, which is not in the current episode")
                a = action if type(action) is np.ndarray else np.asarray(action, dtype=np.float64)
                if a.shape != shape:
                    raise ValueError(f"action for {agent} has shape {a.shape}; expected {shape} in [-1, 1]")
                buf[i] = a
        if not math.isfinite(float(buf.sum())):
            bad_row = int(np.flatnonzero(~np.isfinite(buf).all(axis=1))[0])
            bad_agent = self.possible_agents[bad_row]
            raise ValueError(
                f"action for {bad_agent} is not finite ({buf[bad_row].tolist()}); expected numbers in [-1, 1]"
            )
        cmd = self._commands
        if self.action_mode == "velocity":
            # clip to [-1, 1] (kick and dribble below 0 mean "off": clipped to 0) and scale to SI
            np.maximum(buf, self._action_low, out=buf)
            np.minimum(buf, 1.0, out=buf)
            np.multiply(buf, self._scale, out=cmd)
        else:
            np.maximum(buf, self._action_low, out=buf)
            np.minimum(buf, 1.0, out=buf)
            cmd[:, 0:3] = np.einsum("nij,nj->ni", self._forward, buf[:, 0:4])
            cmd[:, 3:5] = buf[:, 4:6] * self._kick_scale
        return cmd

    # ----------------------------------------------------------------------------------------- observations
    def _observe_now(self) -> None:
        match = self.match
        if self._tracked_teams:
            self._track_now()
        if not self._vector_teams:
            return
        if self._truth_vectors or self.realism.is_ideal:
            w = match.world
            self.builder.update_truth(w.robots, w.ball, w.time)
        else:
            for frame in match.frames:
                self.builder.update_frame(frame)

    def _new_trackers(self) -> None:
        from sslenv.tracking import Tracker, TrackerConfig

        config = TrackerConfig.matching(self.realism, self.physics_config)
        for team in self._tracked_teams:
            specs = self.specs[: self.n_blue] if team is Team.BLUE else self.specs[self.n_blue :]
            self._trackers[team] = Tracker(config, team, self.field, specs)
            self._tracked_builders[team].reset()

    def _track_now(self) -> None:
        """Each tracked team's tracker takes this step's frames and the commands the team sent; its estimate
        for when the next command takes effect fills the team's observation."""
        match = self.match
        now = match.time
        frames = [f.to_detection_frame(self.n_blue) for f in match.frames]
        sent_at = now - self.physics_config.dt
        ahead = now + self.realism.command_latency_steps * self.physics_config.dt
        for team in self._tracked_teams:
            tracker = self._trackers[team]
            if self._cycles > 0:
                rows = self._commands[: self.n_blue] if team is Team.BLUE else self._commands[self.n_blue :]
                tracker.add_commands(sent_at, rows)
            tracker.update(frames, now=now)
            self._tracked_builders[team].update_estimate(tracker.state_at(ahead), self.n_blue)

    def _observations(self) -> dict[str, Any]:
        if not self.agents:
            return {}
        match = self.match
        ref = match.referee
        if not self._frames_teams and not self._tracked_teams:
            rows = self.builder.build(match.time, ref.raw_state, ref.time_left)
            return {a: rows[i] for i, a in enumerate(self.possible_agents)}
        raw = ref.raw_state
        per_team: dict[Team, Any] = {}
        if self._vector_teams:
            rows = self.builder.build(match.time, raw, ref.time_left)
            per_team.update((t, rows) for t in self._vector_teams)
        for t, builder in self._tracked_builders.items():
            per_team[t] = builder.build(match.time, raw, ref.time_left)
        team_of = self._team_of
        if self._frames_teams:
            frames = tuple(f.to_detection_frame(self.n_blue) for f in match.frames)
            state = ref.state
            views = {t: TeamFrames(t, match.time, frames, state) for t in self._frames_teams}
            return {
                a: views[team_of[a]] if team_of[a] in views else per_team[team_of[a]][i]
                for i, a in enumerate(self.possible_agents)
            }
        return {a: per_team[team_of[a]][i] for i, a in enumerate(self.possible_agents)}

    def _shaping_states(self) -> dict[Team, tuple[float, float]]:
        """(ball x toward the opponents' goal, nearest robot's distance to the ball) per team (m)."""
        w = self.match.world
        bx = float(w.ball[0])
        d = w.ball_distance.tolist()
        blue_sign = -1.0 if self.match.referee.raw_state.blue_on_positive_half else 1.0
        nb = self.n_blue
        return {
            Team.BLUE: (blue_sign * bx, min(d[:nb]) if nb else 0.0),
            Team.YELLOW: (-blue_sign * bx, min(d[nb:]) if len(d) > nb else 0.0),
        }

    def _shaping(self) -> dict[Team, dict[str, float]]:
        now = self._shaping_states()
        kicker = self.match.world.kicker
        out = {}
        for team in (Team.BLUE, Team.YELLOW):
            prev_x, prev_d = self._shaping_prev[team]
            x, d = now[team]
            kicks = 1.0 if kicker >= 0 and ((kicker < self.n_blue) == (team is Team.BLUE)) else 0.0
            progress = x - prev_x
            if abs(progress) > 1.0:  # a restart teleported the ball: no credit either way
                progress = 0.0
            approach = prev_d - d
            if abs(approach) > 1.0:
                approach = 0.0
            out[team] = {"ball_progress": progress, "ball_approach": approach, "kicks": kicks}
        self._shaping_prev = now
        return out

    def state(self) -> np.ndarray:
        """Global true state (league frame): every robot's x, y, θ, vx, vy, ω, then ball x, y, vx, vy."""
        w = self.match.world
        return np.concatenate([w.robots.ravel(), w.ball]).astype(np.float32)

    # ----------------------------------------------------------------------------------------- render
    def render(self) -> np.ndarray | None:
        """An RGB frame of the true state (``rgb_array``), or draw it in a window (``human``)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from sslenv.render import FieldRenderer

            self._renderer = FieldRenderer(self.field, self.specs, self.n_blue, self.render_width, self.render_mode)
        w = self.match.world
        frame = self._renderer.draw(w.robots, w.ball, self.match.referee.state, w.time)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
