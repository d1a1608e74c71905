"""Nav2Point: a target through the obstacle field — obstacles from the world model → ERRT → the next waypoint
with a pass-through speed → Go2Point (the paper's figure 2, SPEC §9).

Every call replans (ERRT keeps its waypoint cache from the previous call, the bias of this one) and hands
Go2Point either the final target, with the requested final speed, or the first waypoint of the smoothed path,
to pass through at ``pass_speed`` while keeping the final orientation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from playbook_agent.motion import Go2Point, Go2PointConfig, MotionCommand, MotionTarget
from playbook_agent.navigation.errt import ERRTConfig, ERRTPlanner, PlanResult
from playbook_agent.navigation.obstacles import Obstacles, field_bounds, obstacles_from_world
from playbook_agent.navigation.safety import SafetyConfig, SafetyResult, VelocitySafety
from playbook_agent.world import WorldModel
from sslenv._fast import fast_init
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = ["Nav2Point", "NavCommand"]


@fast_init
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
        reuse_path: Path reuse (not in the 2002 system, which replanned every frame): when the straight line to
            the target is blocked but last call's smoothed path — from the robot's new position, through its
            remaining waypoints, to the (slightly moved) target — is still free, it is taken again without a
            search, at most this many calls in a row before a fresh plan (so a shorter way that opened up is
            found within a few frames). 0 switches it off (every call searches, the paper's behaviour).
        reuse_goal_shift: How far the target may have moved since the reused path was planned (m).
        unreachable_budget: Iteration budget of a plan toward a goal (within ``reuse_goal_shift``) that the
            previous plan could not reach (status partial or failed): such goals (a spot walled in by robots)
            otherwise cost the full budget every frame while nothing changes. The waypoint cache still carries
            the partial path. None: always the full budget (the paper's behaviour).
        check_teammates: The velocity check counts our other robots too (False: opponents only; ERRT still
            plans round teammates).
        plan_round_teammates: ERRT plans round our other robots (False: opponents, ball, walls and areas only;
            teammates may meet, legal in the env by default). With ``check_teammates=False`` too, our robots
            ignore each other like the baseline teams' (measured in docs/benchmarks.md).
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
        reuse_path: int = 4,
        reuse_goal_shift: float = 0.10,
        unreachable_budget: int | None = 100,
        check_teammates: bool = True,
        plan_round_teammates: bool = True,
    ) -> None:
        if not (math.isfinite(pass_speed) and pass_speed >= 0):
            raise ValueError(f"pass_speed must be a finite speed >= 0 m/s, got {pass_speed!r}")
        if not (isinstance(reuse_path, int) and reuse_path >= 0):
            raise ValueError(f"reuse_path must be an int >= 0 (calls in a row), got {reuse_path!r}")
        if not (math.isfinite(reuse_goal_shift) and reuse_goal_shift >= 0):
            raise ValueError(f"reuse_goal_shift must be a finite distance >= 0 m, got {reuse_goal_shift!r}")
        if unreachable_budget is not None and not (isinstance(unreachable_budget, int) and unreachable_budget >= 0):
            raise ValueError(f"unreachable_budget must be an int >= 0 or None, got {unreachable_budget!r}")
        self.unreachable_budget = unreachable_budget
        self.check_teammates = bool(check_teammates)
        self.plan_round_teammates = bool(plan_round_teammates)
        self._unreachable: tuple[float, float] | None = None
        self.reuse_path = reuse_path
        self.reuse_goal_shift = float(reuse_goal_shift)
        self._last_path: tuple[tuple[float, float], ...] | None = None
        self._reused = 0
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
        self._last_path = None
        self._reused = 0
        self._unreachable = None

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
        teammates: bool = True,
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
            teammates: False: this call leaves our other robots out of the plan and the velocity check (the
                goalie's), whatever ``plan_round_teammates`` / ``check_teammates`` say.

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
                teammates=self.plan_round_teammates and teammates,
            )
        plan = self._reuse((me.x, me.y), (target.x, target.y), obstacles) if self.reuse_path else None
        if plan is None:
            budget = None
            u = self._unreachable
            if u is not None and math.hypot(target.x - u[0], target.y - u[1]) <= self.reuse_goal_shift:
                budget = self.unreachable_budget
            plan = self.planner.plan((me.x, me.y), (target.x, target.y), obstacles, max_nodes=budget)
            unreached = plan.status in ("partial", "failed") and self.unreachable_budget is not None
            self._unreachable = (target.x, target.y) if unreached else None
            self._reused = 0
            ok = plan.status == "reached" and not plan.escaped and len(plan.smoothed) > 2
            self._last_path = plan.smoothed if ok else None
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
            motion, verdict = self.check_velocity(world, robot_id, motion, teammates=teammates)
        return NavCommand(motion, waypoint, final, plan, obstacles, verdict)

    def _reuse(self, start: tuple[float, float], goal: tuple[float, float], obstacles: Obstacles) -> PlanResult | None:
        """Last call's path again, when it is still free (see ``reuse_path``); None when a search is needed."""
        last = self._last_path
        if last is None or self._reused >= self.reuse_path:
            return None
        t0 = time.perf_counter()
        sx, sy = start
        gx, gy = goal
        end = last[-1]
        if math.hypot(gx - end[0], gy - end[1]) > self.reuse_goal_shift:
            return None
        if obstacles.clamp_to_bounds(goal) != (gx, gy) or not obstacles._point_free_xy(gx, gy):
            return None  # the planner moves such goals; let it
        if not obstacles._point_free_xy(sx, sy) or obstacles._segment_free_xy(sx, sy, gx, gy):
            return None  # an escape, or a straight line: the planner's own cheap cases
        via = list(last[1:-1])
        while len(via) > 1 and obstacles._segment_free_xy(sx, sy, via[1][0], via[1][1]):
            via.pop(0)  # already past the first waypoint: head for the next one
        path = [(sx, sy), *via, (gx, gy)]
        for a, b in zip(path, path[1:]):
            if not obstacles._segment_free_xy(a[0], a[1], b[0], b[1]):
                return None
        self._reused += 1
        self._last_path = tuple(path)
        return PlanResult(
            "reached", tuple(path), tuple(path), path[1], (gx, gy), False, False, False, 0, 0, time.perf_counter() - t0
        )

    def check_velocity(
        self,
        world: WorldModel,
        robot_id: int,
        motion: MotionCommand,
        safety: VelocitySafety | None = None,
        teammates: bool = True,
    ) -> tuple[MotionCommand, SafetyResult | None]:
        """Run the velocity check on a Go2Point command for our robot ``robot_id`` (also for commands that did
        not come through the planner); the command is rebuilt when it was replaced. ``safety`` overrides this
        instance's check (e.g. one with less clearance); without a check (``safety=False`` at construction and
        no override) the command is returned unchanged with None. ``teammates=False`` leaves our other robots
        out of it."""
        check = safety if safety is not None else self.safety
        if check is None:
            return motion, None
        me = world.our_robot(robot_id)
        if me is None:
            raise ValueError(f"robot {robot_id} is not in the world model")
        mates = [r for r in world.ours if r.id != robot_id] if self.check_teammates and teammates else []
        others = mates + list(world.theirs)
        c, s = math.cos(me.theta), math.sin(me.theta)
        wvx, wvy = c * motion.vx - s * motion.vy, s * motion.vx + c * motion.vy
        # the others as arrays made from flat lists (a third of the time of lists of pairs)
        positions: list[float] = []
        velocities: list[float] = []
        for r in others:
            positions += (r.x, r.y)
            velocities += (r.vx, r.vy)
        verdict = check.check(
            (me.x, me.y),
            (me.vx, me.vy),
            (wvx, wvy),
            np.array(positions, dtype=float).reshape(-1, 2),
            np.array(velocities, dtype=float).reshape(-1, 2),
            np.full(len(others), float(self.spec.radius)),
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
