"""A team that uses only the lowest layers — the tracker and Go2Point — end to end in the environment.

Every robot holds a formation point of its own half facing the ball (the goalie on its goal line between
ball and goal centre). It observes raw detection frames (``observation = "frames"``), tracks everything
through the latency with the commands it sent, plans every robot with Go2Point every control step and obeys
the referee: standing still at HALT, keeping 0.5 m from the ball and below 1.5 m/s at STOP and at the
opponents' restarts. It never kicks: it is the motion layer's integration test, not a soccer team.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from playbook_agent.motion import Go2Point, Go2PointConfig, MotionTarget
from playbook_agent.world import WorldModel, WorldModelBuilder, default_tracker_config, frames_view, keeps_away
from sslenv.policies.base import TeamContext
from sslenv.referee import kickoff_formation
from sslenv.types import RefereeCommand

__all__ = ["FormationTeam"]

_KEEP_AWAY = 0.6  # m from the ball while the rules say 0.5
_STOP_SPEED = 1.4  # m/s, under the 1.5 m/s STOP limit


class FormationTeam:
    """Holds a formation facing the ball, through tracking and Go2Point (see the module docstring).

    Args:
        context: The team's context (its ``latency_s`` is the look-ahead of the world model).
    """

    observation = "frames"

    def __init__(self, context: TeamContext) -> None:
        if context.action_mode != "velocity":
            raise ValueError(f"FormationTeam acts in 'velocity' action mode, not {context.action_mode!r}")
        self.context = context
        n = context.n_robots
        self._index = {a: i for i, a in enumerate(context.agents)}
        self._tracker_config = default_tracker_config(context.control_dt, context.ball_decel)
        self.world_builder = WorldModelBuilder(context.team, context.field, n, n, self._tracker_config, context.specs)
        self._go = [Go2Point(spec, context.control_dt, field=context.field) for spec in context.specs]
        self._go_slow = [
            Go2Point(spec, context.control_dt, Go2PointConfig(max_speed=_STOP_SPEED), field=context.field)
            for spec in context.specs
        ]
        self.formation = kickoff_formation(context.field, n, kicking=False, robot_radius=context.specs[0].radius)
        self._sent: np.ndarray | None = None
        self.world: WorldModel | None = None

    def reset(self, seed: int | None = None) -> None:
        """Forget the tracks (a new episode)."""
        self.world_builder.reset()
        self._sent = None
        self.world = None

    def targets(self, world: WorldModel, keep_away: bool) -> list[tuple[float, float, float]]:
        """Each robot's target pose in the team frame (m, m, rad)."""
        f = self.context.field
        ball = world.ball
        bx, by = (ball.x, ball.y) if ball.visible or ball.age < 1.0 else (0.0, 0.0)
        out = []
        for i, (x, y, _) in enumerate(self.formation):
            if i == 0:  # goalie: on the goal line, between the ball and the goal centre
                x = -f.half_length + 0.12
                y = max(-f.goal_width / 2 + 0.08, min(f.goal_width / 2 - 0.08, by * 0.5))
            if keep_away:
                dx, dy = x - bx, y - by
                d = math.hypot(dx, dy)
                if d < _KEEP_AWAY:
                    if d < 1e-6:
                        dx, dy, d = -1.0, 0.0, 1.0
                    x, y = bx + dx / d * _KEEP_AWAY, by + dy / d * _KEEP_AWAY
            out.append((x, y, math.atan2(by - y, bx - x)))
        return out

    def act(self, observations: dict[str, Any]) -> dict[str, np.ndarray]:
        """Track, plan and command every robot of the team."""
        if not observations:
            return {}
        view = frames_view(observations, "FormationTeam")
        ctx = self.context
        referee = view.referee
        world = self.world_builder.update_from_view(view, self._sent)
        self.world = world
        command = referee.command
        halted = command is RefereeCommand.HALT
        keep_away = keeps_away(command, ctx.team, referee.ball_in_play)
        targets = self.targets(world, keep_away)
        sent = np.zeros((ctx.n_robots, 3))
        actions: dict[str, np.ndarray] = {}
        for agent in observations:
            i = self._index[agent]
            robot = world.our_robot(i)
            if halted or robot is None or not robot.visible:
                actions[agent] = np.zeros(5, dtype=np.float32)
                continue
            go = self._go_slow[i] if keep_away else self._go[i]
            x, y, th = targets[i]
            cmd = go(MotionTarget(x, y, th), (robot.x, robot.y, robot.theta, robot.vx, robot.vy, robot.omega))
            sent[i] = (cmd.vx, cmd.vy, cmd.omega)
            actions[agent] = cmd.to_action(ctx.specs[i]).astype(np.float32)
        self._sent = sent
        return actions
