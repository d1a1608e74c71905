"""A team policy that runs one tactic per robot: the tactics' test bench, and the executor's lower half.

``TacticTeam`` observes raw detection frames, tracks through the latency, builds the frame's
:class:`~playbook_agent.tactics.TacticContext` (possession, roles) and has each robot's tactic tick, then
turns every request into an action through a :class:`~playbook_agent.tactics.RobotController`. Robots
without a tactic stand still. It obeys HALT (everyone stops) and passes STOP and the opponents' restarts to
the tactics as ``ctx.keep_away``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from playbook_agent.evaluation import PossessionTracker
from playbook_agent.tactics.base import Tactic, TacticContext, make_tactic
from playbook_agent.tactics.controller import RobotController
from playbook_agent.world import (
    WorldModel,
    WorldModelBuilder,
    default_tracker_config,
    frames_view,
    goalie_ids,
    keeps_away,
)
from sslenv.policies.base import TeamContext
from sslenv.tracking import TrackerConfig
from sslenv.types import RefereeCommand

__all__ = ["TacticTeam"]


class TacticTeam:
    """Each robot runs its own tactic (see the module docstring).

    Args:
        context: The team's context.
        tactics: Robot id → tactic, or → ``(name, *params)``.
        tracker_config: Tracker parameters; default a tracker matched to the context's control period.
        roles: Play role number → robot id, for tactics that name roles (``pass 2``).
        seed: Seed of the planners and of region sampling.
        on_frame: Called with ``(ctx, requests)`` after every frame (tests and displays).
        kick: The kick skill's parameters (:class:`~playbook_agent.skills.KickConfig`); None: its defaults.
        defense: The defence tactics' parameters (:class:`~playbook_agent.tactics.defense.DefenseConfig`); None:
            each tactic's own.
    """

    observation = "frames"

    def __init__(
        self,
        context: TeamContext,
        tactics: dict[int, Tactic | tuple[Any, ...]] | None = None,
        tracker_config: TrackerConfig | None = None,
        roles: dict[int, int] | None = None,
        seed: int = 0,
        on_frame: Callable[[TacticContext, dict[int, Any]], None] | None = None,
        kick: Any = None,
        defense: Any = None,
    ) -> None:
        if context.action_mode != "velocity":
            raise ValueError(f"TacticTeam acts in 'velocity' action mode, not {context.action_mode!r}")
        self.context = context
        n = context.n_robots
        self._index = {a: i for i, a in enumerate(context.agents)}
        if tracker_config is None:
            tracker_config = default_tracker_config(context.control_dt, context.ball_decel)
        self.world_builder = WorldModelBuilder(context.team, context.field, n, n, tracker_config, context.specs)
        self.controllers = [
            RobotController(spec, context.control_dt, context.field, context.kick_max_speed, seed=seed * 16 + i)
            for i, spec in enumerate(context.specs)
        ]
        self.tactics: dict[int, Tactic] = {}
        for rid, t in (tactics or {}).items():
            self.tactics[int(rid)] = t if isinstance(t, Tactic) else make_tactic(*t)
        self.roles = dict(roles or {})
        self.possession = PossessionTracker()
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.on_frame = on_frame
        self.kick = kick
        self.defense = defense
        self._sent: np.ndarray | None = None
        self.world: WorldModel | None = None
        self.ctx: TacticContext | None = None

    def reset(self, seed: int | None = None) -> None:
        """Forget tracks, tactic states and planner caches (a new episode)."""
        if seed is not None:
            self.seed = seed
        self.rng = np.random.default_rng(self.seed)
        self.world_builder.reset()
        self.possession.reset()
        for c in self.controllers:
            c.reset()
        for t in self.tactics.values():
            t.reset()
        self._sent = None
        self.world = None

    def act(self, observations: dict[str, Any]) -> dict[str, np.ndarray]:
        """Track, tick every tactic, command every robot."""
        if not observations:
            return {}
        view = frames_view(observations, "TacticTeam")
        tc = self.context
        referee = view.referee
        world = self.world_builder.update_from_view(view, self._sent)
        self.world = world
        command = referee.command
        keep_away = keeps_away(command, tc.team, referee.ball_in_play)
        goalie, their_goalie = goalie_ids(referee, tc.team)
        ctx = TacticContext(
            world=world,
            field=tc.field,
            specs=dict(enumerate(tc.specs)),
            roles=self.roles,
            possession=self.possession.update(world).value,
            ball_decel=tc.ball_decel,
            kick_max_speed=tc.kick_max_speed,
            goalie_id=goalie,
            their_goalie_id=their_goalie,
            keep_away=keep_away,
            rng=self.rng,
            kick=self.kick,
            defense=self.defense,
        )
        self.ctx = ctx
        sent = np.zeros((tc.n_robots, 3))
        actions: dict[str, np.ndarray] = {}
        requests: dict[int, Any] = {}
        halted = command is RefereeCommand.HALT
        for agent in observations:
            i = self._index[agent]
            robot = world.our_robot(i)
            tactic = self.tactics.get(i)
            if halted or robot is None or tactic is None:
                actions[agent] = np.zeros(5, dtype=np.float32)
                continue
            request = tactic.tick(ctx, i)
            requests[i] = request
            out = self.controllers[i](world, i, request)
            sent[i] = out.command
            actions[agent] = out.action.astype(np.float32)
        self._sent = sent
        if self.on_frame is not None:
            self.on_frame(ctx, requests)
        return actions
