"""From a tactic's :class:`~playbook_agent.skills.MotionRequest` to the robot's action: Nav2Point (ERRT and
the velocity check) or a straight Go2Point, then the kicker and dribbler.

**Close range.** Within ``close_range`` (1 m by default) of its target, a robot drives straight at it under
Go2Point and gives way to no robot — no ERRT round them, no velocity check, and a ``direct`` request (the
last centimetres to the ball) without the contact check — as long as that straight line keeps out of the ball's
keep-out, any defense area the request forbids and the body of any robot standing on it away from the target
(otherwise Nav2Point plans as usual). ERRT and the velocity
check make a robot give way to every robot near its path, which is right in transit and wrong at the end of
it: the spot between an attacker and our goal, a loose ball, a ball on an opponent's dribbler are *meant* to
be contested, and a robot that steps aside for an opponent driving at it hands the ball over. Against the
``scripted`` team, whose robots never give way, planning all the way conceded 105 goals in 50 games, the close
range 63 (issue 6; docs/benchmarks.md). Contact is legal under the
env's default rules (the league's crash and pushing fouls are optional and off, SPEC §5); ``close_range=None``
plans every request to the end — the 2002 behaviour, and the setting for real robots under the league's crash
rules. Requests with ``give_way`` always plan (keeping the STOP distance; the kick skill lining up behind the
ball, where the planner's way round it makes the more accurate kick).

**Teammates.** The playbook team's robots give way to opponents only (``PlaybookTeam``'s default
``give_way_to_teammates=False`` builds its controllers with ``teammates=False``): ERRT, the velocity check and the
close-range test leave our other robots out, and two of ours that meet push each other. A controller built on its
own plans round teammates too (``teammates=True``, the 2002 behaviour); over 150 fresh games against
``scripted`` leaving them out gained 0.55 goals per game (docs/benchmarks.md, twenty-fifth session).

A ``direct`` request whose target lies inside a defense area the request must keep out of (a steal at a ball
just inside our area) is planned like any other: the planner moves the goal to the area's edge. Driven
straight, a field robot pushed into our area and squeezed the ball between itself and our clearing goalie
into our own goal (against ``scripted``).

``motion="point"`` is an ablation, not the paper's stack: every request goes straight to its target under the
baseline teams' proportional point controller (:func:`sslenv.policies.control.go_to`: no planner, no velocity
check, no trapezoidal profile). It is the reference that found the close range (docs/benchmarks.md, issue 6): adding our
velocity check to it alone made it concede as much as the stack did before.

Speed and acceleration caps of a request get their own Go2Point (a dribbling robot must not accelerate the
ball off its dribbler); those are built once per cap and kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from playbook_agent.motion import Go2Point, Go2PointConfig, MotionCommand, MotionTarget
from playbook_agent.motion.go2point import ROTATIONS
from playbook_agent.navigation import Nav2Point, SafetyConfig, VelocitySafety
from playbook_agent.navigation.obstacles import defense_area_boxes, segment_meets_boxes, static_segment_free
from playbook_agent.skills.base import MotionRequest
from playbook_agent.tactics.oroles import distance_to_segment
from playbook_agent.world import RobotState, WorldModel
from sslenv._fast import fast_init
from sslenv.field import FieldGeometry
from sslenv.policies.control import go_to
from sslenv.robots import RobotSpec
from sslenv.soccer.observation import ObjectView

__all__ = ["RobotController", "ControlOutput", "DEFAULT_CLOSE_RANGE"]

DEFAULT_CLOSE_RANGE = 1.0
_BETWEEN_FRAMES = ("follow", "replan")
_CONTEST_SLACK = 0.07  # a robot this close to contact with the target spot is contesting it (m)


@fast_init
@dataclass(frozen=True)
class ControlOutput:
    """A robot's action for the env and the command to tell the tracker.

    Attributes:
        action: ``(vx, vy, ω, kick, dribble)`` as fractions of the robot's limits (the env's velocity action).
        command: ``(vx, vy, ω)`` in SI units, robot frame (what the tracker's command model needs).
        motion: Go2Point's command.
        waypoint_final: The robot headed straight for its target (no intermediate waypoint).
    """

    action: np.ndarray
    command: tuple[float, float, float]
    motion: MotionCommand
    waypoint_final: bool


DEFENSE_MOTIONS = ("paper", "direct", "point")
"""How the defense tactics' requests are driven (``RobotController(defense_motion=...)``)."""


def _plays_ball(request: MotionRequest) -> bool:
    """The request plays the ball: a kick, the dribbler, or no keep-out round the ball."""
    return request.kick > 0.0 or request.dribble or not request.avoid_ball


class RobotController:
    """Executes motion requests for one robot.

    Args:
        spec: The robot's spec.
        dt: Control period (s).
        field: Field geometry.
        kick_max_speed: Kick speed of a kick action of 1 (m/s).
        seed: Seed of the planner.
        navigation: Keyword arguments for every :class:`~playbook_agent.navigation.Nav2Point` it builds (e.g.
            ``{"reuse_path": 0}``); ``motion`` is set per speed/acceleration cap.
        motion: ``"paper"`` (Nav2Point and Go2Point, the default) or ``"point"`` (the ablation of the module
            docstring).
        close_range: Within this distance of its target (m) a request goes straight, without robot avoidance
            (module docstring); None: always plan.
        teammates: Our other robots count in ERRT, the velocity check and the close-range test for requests
            that ask for it (``MotionRequest.mind_teammates``, the default); False: they never do — a robot gives
            way to opponents only (``PlaybookTeam(give_way_to_teammates=False)``).
        ball_motion: How a request that plays the ball (a kick, the dribbler, or no keep-out round the ball)
            is driven with ``motion="paper"``: ``"paper"`` (the default) as every other request, ``"point"``
            by the point controller of the ablation, straight at its target (see
            ``PlaybookTeam(ball_motion=...)`` for what it measured).
        defense_motion: How a request of a defense tactic (``MotionRequest.defends``) is driven with
            ``motion="paper"``: ``"paper"`` (the default) as every other, ``"direct"`` straight at its spot under
            Go2Point (no ERRT, no velocity check), ``"point"`` by the point controller straight at it.
        turn: How Go2Point times an omnidirectional robot's turn (:attr:`Go2PointConfig.rotation`):
            ``"with_translation"`` (SPEC §8, the default) or ``"fastest"``.
        approach_gain: Go2Point's proportional final approach (:attr:`Go2PointConfig.approach_gain`); None (the
            default): time-optimal to the end.
        drive_period: The drive's period when each command is held over several (``dt`` a multiple of it):
            Go2Point then asks for no more velocity change than a held command gets
            (:attr:`Go2PointConfig.drive_period`); None: ``dt``.

    Raises:
        ValueError: for an unknown ``motion``, ``ball_motion`` or ``turn``, or a ``close_range`` that is not a
            distance >= 0.
    """

    def __init__(
        self,
        spec: RobotSpec,
        dt: float,
        field: FieldGeometry,
        kick_max_speed: float,
        seed: int = 0,
        navigation: dict[str, Any] | None = None,
        motion: str = "paper",
        close_range: float | None = DEFAULT_CLOSE_RANGE,
        between_frames: str = "follow",
        teammates: bool = True,
        ball_motion: str = "paper",
        defense_motion: str = "paper",
        turn: str = "with_translation",
        approach_gain: float | None = None,
        drive_period: float | None = None,
    ):
        if turn not in ROTATIONS:
            raise ValueError(f"turn must be one of {ROTATIONS}, got {turn!r}")
        self.turn = turn
        Go2PointConfig(approach_gain=approach_gain, drive_period=drive_period)  # their checks, before anything is built
        self.approach_gain = approach_gain
        self.drive_period = drive_period
        if motion not in ("paper", "point"):
            raise ValueError(f"motion must be 'paper' or 'point', got {motion!r}")
        if ball_motion not in ("paper", "point"):
            raise ValueError(f"ball_motion must be 'paper' or 'point', got {ball_motion!r}")
        self.ball_motion = ball_motion
        if defense_motion not in DEFENSE_MOTIONS:
            raise ValueError(f"defense_motion must be one of {DEFENSE_MOTIONS}, got {defense_motion!r}")
        self.defense_motion = defense_motion
        if close_range is not None and not (
            isinstance(close_range, (int, float)) and math.isfinite(close_range) and close_range >= 0
        ):
            raise ValueError(f"close_range must be a distance >= 0 m or None, got {close_range!r}")
        if between_frames not in _BETWEEN_FRAMES:
            raise ValueError(f"between_frames must be one of {_BETWEEN_FRAMES}, got {between_frames!r}")
        self.between_frames = between_frames
        self.teammates = bool(teammates)
        self.close_range = None if close_range is None else float(close_range)
        self.motion = motion
        self.spec = spec
        # the wheel matrix's rows as floats, for the point controller's command (``spec.wheel_speeds`` builds
        # the matrix and two arrays per call)
        self._wheel_rows = tuple(tuple(float(v) for v in row) for row in spec.wheel_matrix())
        self.dt = dt
        self.field = field
        self.kick_max_speed = float(kick_max_speed)
        self._nav_options = dict(navigation or {})
        if "motion" in self._nav_options:
            raise ValueError(
                "navigation must not set 'motion': the controller makes each Go2Point's config itself (speed caps "
                "from the requests, turns from turn=...)"
            )
        self.nav = Nav2Point(spec, dt, field, motion=self._motion_config(None), seed=seed, **self._nav_options)
        self._go: dict[tuple[float | None, float | None], Go2Point] = {(None, None): self.nav.go2point}
        self._navs: dict[tuple[float | None, float | None], Nav2Point] = {(None, None): self.nav}
        self._seed = seed
        self._area_boxes: dict[str, list[tuple[float, ...]]] = {}
        # requests that skip the planner (the last centimetres to the ball) get a contact-only velocity check:
        # they may pass close to robots, never into them
        self._contact_check = VelocitySafety(
            spec.max_speed, spec.max_accel, spec.radius, SafetyConfig(clearance=0.0), forward_only=spec.is_diff
        )
        # what the last full call steered toward, for :meth:`repeat`: (request, Go2Point target, final, the
        # velocity check it ran: "full", "contact" or None, the world time it planned at, its Go2Point)
        self._last: tuple[MotionRequest, MotionTarget, bool, str | None, float, Go2Point | None] | None = None

    def reset(self, seed: int | None = None) -> None:
        """Forget the planner's cache."""
        for nav in self._navs.values():
            nav.reset(seed)
        self._last = None

    def _capped(self, max_speed: float | None, max_accel: float | None) -> tuple[Nav2Point, Go2Point]:
        key = (max_speed, max_accel)
        if key not in self._navs:
            spec = self.spec
            if max_accel is not None:
                # the front of the robot (where the ball sits) must not accelerate more than max_accel either:
                # cap the turning rate and angular acceleration accordingly
                arm = spec.radius + 0.0215
                spec = spec.with_limits(
                    max_accel=min(max_accel, spec.max_accel),
                    max_angular_speed=min(spec.max_angular_speed, math.sqrt(max_accel / arm)),
                    max_angular_accel=min(spec.max_angular_accel, max_accel / arm),
                )
            config = self._motion_config(max_speed)
            nav = Nav2Point(spec, self.dt, self.field, motion=config, seed=self._seed, **self._nav_options)
            self._navs[key] = nav
            self._go[key] = nav.go2point
        return self._navs[key], self._go[key]

    def _motion_config(self, max_speed: float | None) -> Go2PointConfig | None:
        """Go2Point's config for a request's speed cap and the controller's ``turn`` (None: the defaults)."""
        if max_speed is None and self.turn == "with_translation" and self.approach_gain is None:
            if self.drive_period is None:
                return None
        return Go2PointConfig(
            max_speed=max_speed, rotation=self.turn, approach_gain=self.approach_gain, drive_period=self.drive_period
        )

    def __call__(self, world: WorldModel, robot_id: int, request: MotionRequest) -> ControlOutput:
        """The action for our robot ``robot_id`` (which must be in ``world``)."""
        me = world.our_robot(robot_id)
        if me is None:
            raise ValueError(f"robot {robot_id} is not in the world model")
        if self._by_point(request, me):
            self._last = (request, request.target, True, "point", world.time, None)
            return self._point(me, request)
        if self.defense_motion == "direct" and request.defends and not request.direct:
            request = replace(request, direct=True)
        nav, go = self._capped(request.max_speed, request.max_accel)
        final = True
        # a direct request into a defense area it must keep out of (the ball just inside ours) is planned:
        # the planner moves the goal to the area's edge, where the robot waits for the ball to come out
        direct = request.direct and not self._in_forbidden_area(request)
        mates = request.mind_teammates and self.teammates
        if direct or self._close(world, robot_id, me, request, nav.margin, mates):
            # straight at the target: within the close range nothing gives way; otherwise (no close range, the
            # 2002 behaviour, or a request that gives way) a direct request keeps a contact-only check
            yields = self.close_range is None or request.give_way
            check = "contact" if direct and request.avoid_robots and yields else None
            motion = go(request.target, (me.x, me.y, me.theta, me.vx, me.vy, me.omega))
            if check is not None:
                motion, _ = nav.check_velocity(world, robot_id, motion, self._contact_check, teammates=mates)
            # the end of a move (often at the ball or contesting a spot) plans again on the next step
            self._last = (request, request.target, True, check, world.time, None)
        else:
            cmd = nav(
                world,
                robot_id,
                request.target,
                avoid_ball=request.avoid_ball,
                defense_areas=request.defense_areas,
                avoid_robots=request.avoid_robots,
                teammates=mates,
            )
            motion, final = cmd.motion, cmd.final
            # a command the velocity check replaced is not Go2Point's, and a robot playing the ball needs the
            # feedback of every step: both plan again on the next step (see ``between_frames``)
            replaced = cmd.safety is not None and cmd.safety.changed
            follow = None if replaced or _plays_ball(request) else nav.go2point
            self._last = (request, cmd.waypoint, final, "full" if request.avoid_robots else None, world.time, follow)
        return self._output(motion, request, final)

    def _forbidden_boxes(self, which: str) -> list[tuple[float, ...]]:
        """The defense areas ``which`` (``MotionRequest.defense_areas``), grown by the robot radius, made once."""
        boxes = self._area_boxes.get(which)
        if boxes is None:
            boxes = self._area_boxes[which] = [
                tuple(b) for b in defense_area_boxes(self.field, which, self.spec.radius)
            ]
        return boxes

    def _in_forbidden_area(self, request: MotionRequest) -> bool:
        """The request's target is inside a defense area (grown by the robot radius) the request keeps out of."""
        if request.defense_areas == "none":
            return False
        x, y = request.target.x, request.target.y
        return any(x0 < x < x1 and y0 < y < y1 for x0, y0, x1, y1 in self._forbidden_boxes(request.defense_areas))

    def _crosses_forbidden_area(self, me: RobotState, request: MotionRequest) -> bool:
        """The segment from the robot to the request's target passes through a defense area (grown by the
        robot radius) that the request keeps out of, or ends inside one."""
        if request.defense_areas == "none":
            return False
        t = request.target
        return segment_meets_boxes(me.x, me.y, t.x, t.y, self._forbidden_boxes(request.defense_areas))

    def _close(
        self, world: WorldModel, robot_id: int, me: RobotState, request: MotionRequest, margin: float, mates: bool
    ) -> bool:
        """The close-range shortcut applies: near the target, and the straight line to it is clear of the ball's
        keep-out, the forbidden defense areas and the bodies of robots standing on it (those at the target,
        contesting it, do not count)."""
        if self.close_range is None or request.give_way or not request.avoid_robots:
            return False
        t = request.target
        if math.hypot(t.x - me.x, t.y - me.y) >= self.close_range:
            return False
        # a robot standing on the way (not at the target: that one is the contest) is driven round, not into
        contact = 2.0 * self.spec.radius
        for r in (*(world.ours if mates else ()), *world.theirs):
            if r is me or math.hypot(r.x - t.x, r.y - t.y) < contact + _CONTEST_SLACK:
                continue
            if distance_to_segment(r.x, r.y, me.x, me.y, t.x, t.y) < contact:
                return False
        return static_segment_free(
            world, robot_id, (t.x, t.y), self.field, avoid_ball=request.avoid_ball,
            defense_areas=request.defense_areas, robot_radius=self.spec.radius, margin=margin,
        )  # fmt: skip

    def repeat(self, world: WorldModel, robot_id: int) -> ControlOutput | None:
        """The last call's request again without replanning, under the same velocity check. For control steps
        between two vision frames, where the world model has only been predicted forward (the obstacles are
        where the planner already put them). With ``between_frames="follow"`` a robot in transit (the last call
        went through the planner, no ball play, the velocity check left the command alone) reads its command
        off the Go2Point profiles the last call planned (:meth:`Go2Point.follow`); otherwise (and for a
        diffbot) Go2Point plans again from the robot's new state toward the waypoint chosen last time. None
        before the first call."""
        if self._last is None:
            return None
        me = world.our_robot(robot_id)
        if me is None:
            raise ValueError(f"robot {robot_id} is not in the world model")
        request, waypoint, final, check, planned_at, planner = self._last
        if check == "point":
            return self._point(me, request)
        nav, go = self._capped(request.max_speed, request.max_accel)
        state = (me.x, me.y, me.theta, me.vx, me.vy, me.omega)
        motion = None
        if self.between_frames == "follow" and planner is not None and world.time >= planned_at:
            motion = planner.follow(state, world.time - planned_at)
        if motion is None:
            motion = go(waypoint, state)
        if check is not None:
            safety = self._contact_check if check == "contact" else None
            mates = request.mind_teammates and self.teammates
            motion, _ = nav.check_velocity(world, robot_id, motion, safety, teammates=mates)
        return self._output(motion, request, final)

    def _by_point(self, request: MotionRequest, me: RobotState) -> bool:
        """The point controller drives this request: ``motion="point"``; ``ball_motion="point"`` and the
        request plays the ball; or ``defense_motion="point"``, a defense request, and the straight line from
        the robot to its target stays out of the defense areas the request keeps out of (else the paper's
        stack plans round the area, or to its edge when the target is inside)."""
        if self.motion == "point" or (self.ball_motion == "point" and _plays_ball(request)):
            return True
        return self.defense_motion == "point" and request.defends and not self._crosses_forbidden_area(me, request)

    def _point(self, me: RobotState, request: MotionRequest) -> ControlOutput:
        """``motion="point"``: the proportional point controller straight at the request's target."""
        spec = self.spec
        t = request.target
        ego = ObjectView(me.x, me.y, me.theta, me.vx, me.vy, me.omega, True, 0.0)
        fx, fy, fw = go_to(ego, spec, (t.x, t.y), t.theta, speed_limit=request.max_speed)
        vx, vy, omega = float(fx) * spec.max_speed, float(fy) * spec.max_speed, float(fw) * spec.peak_angular_speed
        wheels = tuple(r0 * vx + r1 * vy + r2 * omega for r0, r1, r2 in self._wheel_rows)
        eta = math.hypot(t.x - me.x, t.y - me.y) / max(0.8 * spec.max_speed, 1e-6)
        return self._output(MotionCommand(vx, vy, omega, wheels, eta, t), request, True)

    def _output(self, motion: MotionCommand, request: MotionRequest, final: bool) -> ControlOutput:
        kick = request.kick / self.kick_max_speed if request.kick > 0 else 0.0
        action = motion.to_action(self.spec, kick=min(kick, 1.0), dribble=1.0 if request.dribble else 0.0)
        if not all(math.isfinite(v) for v in action.tolist()):
            raise FloatingPointError(f"non-finite action {action!r} for request {request!r}")
        return ControlOutput(action, (motion.vx, motion.vy, motion.omega), motion, final)


def angle_to(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Direction from ``a`` to ``b`` (rad)."""
    return math.atan2(b[1] - a[1], b[0] - a[0])
