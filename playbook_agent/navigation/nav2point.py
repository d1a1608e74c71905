"""Nav2Point: a target through the obstacle field — obstacles from the world model → ERRT → the next waypoint
with a pass-through speed → Go2Point (the paper's figure 2, SPEC §9).

Every call replans (ERRT keeps its waypoint cache from the previous call, the bias of this one) and hands
Go2Point either the final target, with the requested final speed, or the first waypoint of the smoothed path,
to pass through at ``pass_speed`` while keeping the final orientation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from playbook_agent.motion import Go2Point, Go2PointConfig, MotionCommand, MotionTarget
from playbook_agent.navigation.errt import ERRTConfig, ERRTPlanner, PlanResult
from playbook_agent.navigation.obstacles import Obstacles, field_bounds, obstacles_from_world
from playbook_agent.navigation.safety import SafetyConfig, SafetyResult, VelocitySafety
from playbook_agent.world import WorldModel
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = ["Nav2Point", "NavCommand"]


@dataclass(frozen=True)
class NavCommand:
    """One period's navigation output.

    Attributes:
        motion: Go2Point's command toward ``waypoint`` (robot-frame velocity, time estimate).
        waypoint: The target handed to Go2Point (team frame): the final target or an intermediate waypoint.
        final: True when ``waypoint`` is the final target.
        plan: The planner's result (status, path, smoothed path, nodes, time).
        obstacles: The obstacles planned around.
        safety: The velocity check's verdict on Go2Point's command (None when the check is off); when it
            replaced the command, ``motion`` carries the replacement.
    """

    motion: MotionCommand
    waypoint: MotionTarget
    final: bool
    plan: PlanResult
    obstacles: Obstacles
    safety: SafetyResult | None = None


class Nav2Point:
    """Navigation for one robot.

    Args:
        spec: The robot's spec.
        dt: Control period (s).
        field: Field geometry (obstacle bounds, goals, defense areas, target clamping).
        planner: ERRT parameters (the 2002 defaults if None).
        motion: Go2Point parameters.
        pass_speed: Speed at an intermediate waypoint (m/s, SPEC §9: 0.5).
        margin: Extra clearance around every obstacle (m), for tracking error and control overshoot.
        seed: Seed of the planner's private generator.
        safety: Parameters of the velocity check under the planner (:mod:`~playbook_agent.navigation.safety`);
            ``False`` switches it off.
    """

    def __init__(
        self,
        spec: RobotSpec,
        dt: float,
        field: FieldGeometry,
        planner: ERRTConfig | None = None,
        motion: Go2PointConfig | None = None,
        pass_speed: float = 0.5,
        margin: float = 0.03,
        seed: int | None = None,
        safety: SafetyConfig | bool | None = None,
    ) -> None:
        if not (math.isfinite(pass_speed) and pass_speed >= 0):
            raise ValueError(f"pass_speed must be a finite speed >= 0 m/s, got {pass_speed!r}")
        self.spec = spec
        self.field = field
        self.pass_speed = min(pass_speed, spec.max_speed * 0.9)
        self.margin = margin
        self.planner = ERRTPlanner(planner, seed)
        self.go2point = Go2Point(spec, dt, motion, field=field)
        self.safety: VelocitySafety | None = None
        if safety is not False:
            self.safety = VelocitySafety(
                spec.max_speed,
                spec.max_accel,
                spec.radius,
                safety if isinstance(safety, SafetyConfig) else None,
                forward_only=spec.is_diff,
            )
        self._bounds = field_bounds(field, spec.radius)

    def reset(self, seed: int | None = None) -> None:
        """Forget the waypoint cache (a new episode)."""
        self.planner.reset(seed)

    def __call__(
        self,
        world: WorldModel,
        robot_id: int,
        target: MotionTarget,
        *,
        avoid_ball: bool = True,
        defense_areas: str = "none",
        obstacles: Obstacles | None = None,
        avoid_robots: bool = True,
    ) -> NavCommand:
        """Plan from robot ``robot_id``'s state in ``world`` to ``target`` (team frame) and command the robot.

        Args:
            world: The team-frame world model (predicted through the latency).
            robot_id: Our robot's id.
            target: Where to go (and the speed wanted there).
            avoid_ball: Plan around the ball.
            defense_areas: Defense areas the robot must stay out of: ``"none"``, ``"own"``, ``"theirs"``,
                ``"both"``.
            obstacles: Plan around these instead of building them from ``world``.
            avoid_robots: Run the velocity check against the other robots (off for contact on purpose,
                e.g. a steal).

        Raises:
            ValueError: when ``robot_id`` is not in the world model.
        """
        me = world.our_robot(robot_id)
        if me is None:
            raise ValueError(f"robot {robot_id} is not in the world model (ours: {[r.id for r in world.ours]})")
        if obstacles is None:
            obstacles = obstacles_from_world(
                world,
                robot_id,
                self.field,
                avoid_ball=avoid_ball,
                defense_areas=defense_areas,
                robot_radius=self.spec.radius,
                margin=self.margin,
            )
        plan = self.planner.plan((me.x, me.y), (target.x, target.y), obstacles)
        goal = plan.goal
        wx, wy = plan.waypoint
        final = math.hypot(wx - goal[0], wy - goal[1]) < 1e-9 and plan.status in ("trivial", "reached")
        if final:
            waypoint = MotionTarget(goal[0], goal[1], target.theta, target.speed)
        else:
            waypoint = MotionTarget(wx, wy, target.theta, self.pass_speed)
        state = (me.x, me.y, me.theta, me.vx, me.vy, me.omega)
        motion = self.go2point(waypoint, state)
        verdict = None
        if self.safety is not None and avoid_robots:
            motion, verdict = self.check_velocity(world, robot_id, motion)
        return NavCommand(motion, waypoint, final, plan, obstacles, verdict)

    def check_velocity(
        self, world: WorldModel, robot_id: int, motion: MotionCommand, safety: VelocitySafety | None = None
    ) -> tuple[MotionCommand, SafetyResult | None]:
        """Run the velocity check on a Go2Point command for our robot ``robot_id`` (also for commands that did
        not come through the planner); the command is rebuilt when it was replaced. ``safety`` overrides this
        instance's check (e.g. one with less clearance); without a check (``safety=False`` at construction and
        no override) the command is returned unchanged with None."""
        check = safety if safety is not None else self.safety
        if check is None:
            return motion, None
        me = world.our_robot(robot_id)
        if me is None:
            raise ValueError(f"robot {robot_id} is not in the world model")
        others = [r for r in world.ours if r.id != robot_id] + list(world.theirs)
        c, s = math.cos(me.theta), math.sin(me.theta)
        wvx, wvy = c * motion.vx - s * motion.vy, s * motion.vx + c * motion.vy
        verdict = check.check(
            (me.x, me.y),
            (me.vx, me.vy),
            (wvx, wvy),
            [(r.x, r.y) for r in others],
            [(r.vx, r.vy) for r in others],
            [self.spec.radius] * len(others),
            heading=me.theta,
            bounds=self._bounds,
        )
        if not verdict.changed:
            return motion, verdict
        vx, vy = c * verdict.vx + s * verdict.vy, -s * verdict.vx + c * verdict.vy
        if self.spec.is_diff:
            vy = 0.0
        wheels = tuple(float(w) for w in self.spec.wheel_speeds(vx, vy, motion.omega))
        return replace(motion, vx=vx, vy=vy, wheel_speeds=wheels, holding=False), verdict
