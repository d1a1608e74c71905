"""Opponents with fixed, known strategies: the ground truth the opponent model is tested against.

Every team here is a scripted :class:`~sslenv.policies.TeamPolicy` acting from its observation vectors only
(decoded with the team's layout, team frame: own goal at −x, +y to the team's left), and drives its robots
with the baseline helpers of :mod:`sslenv.policies.control` (``go_to``, ``drive_and_kick_point``) behind a
*limiter* that makes its speed and acceleration limits exact: the helper's command is turned into a
field-frame velocity, capped at ``speed_limit`` (m/s), and changed by at most ``accel_limit × dt`` per control
step (m/s² — the physics reaches a commanded velocity change within its traction limit in one step, so the
robots accelerate and brake at exactly ``accel_limit`` while it is below the robot's 3.5 m/s²). The helpers
are given a spec whose braking acceleration is 90 % of ``accel_limit``, so they brake in time.

Registered names (``import experiments.opponents`` registers them):

==================== =============================================================================
``circle-defenders`` The paper's figure-5 strategy: goalie, two circle defenders on different radii around
                     their own goal (1.0 m and 1.6 m), an attacker and a support
``static-wall``      Goalie and three field robots holding fixed spots; one attacker
``left-attack``      Carries the ball down its own left wing (+y in its frame) before shooting
``swarm``            Sends three robots to the ball (one kicks, two press at its flanks)
``shuttle``          Every robot shuttles between two fixed points at its limits, ignoring the ball
==================== =============================================================================

All of them keep still at HALT, keep 0.65 m from the ball at the rules' restarts (STOP, the other team's
kickoff, free kick and penalty) and stay below 1.2 m/s then (except ``shuttle``, which ignores the referee
but HALT). Parameters are keyword arguments of the classes; the registry builds them with the defaults, e.g.
``CircleDefendersTeam(context, radii=(0.8, 1.3), speed_limit=1.5)`` for a variant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from sslenv.policies import TeamContext, register_team
from sslenv.policies.baselines import TeamBase
from sslenv.policies.control import drive_and_kick_point, go_to, predict, wrap_angle
from sslenv.robots import RobotSpec
from sslenv.soccer.observation import DecodedObservation, ObjectView, TeamCommand

__all__ = [
    "OpponentTeam",
    "CircleDefendersTeam",
    "StaticWallTeam",
    "LeftAttackTeam",
    "SwarmTeam",
    "ShuttleTeam",
    "OPPONENTS",
]

_STOP_SPEED = 1.2  # m/s: below the rules' 1.5 m/s STOP cap
_KEEP_DISTANCE = 0.65  # m from the ball at the other team's restarts (rules: 0.5 m)


def _per_robot(value: float | Sequence[float] | None, n: int, default: Sequence[float], name: str) -> list[float]:
    """A per-robot list from one value, a sequence of ``n`` values or None (the defaults)."""
    if value is None:
        out = [float(v) for v in default]
    elif isinstance(value, (int, float)):
        out = [float(value)] * n
    else:
        out = [float(v) for v in value]
        if len(out) != n:
            raise ValueError(f"{name}: expected {n} values (one per robot), got {len(out)}")
    for v in out:
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    return out


class OpponentTeam(TeamBase):
    """Base of the fixed-strategy opponents: decoding, the referee rules and the speed/acceleration limiter.

    Args:
        context: The team's context (velocity action mode).
        speed_limit: Speed cap (m/s), one value or one per robot; default 0.8 × each robot's ``max_speed``.
        accel_limit: Acceleration and braking cap (m/s²), one value or one per robot; default 0.7 × each
            robot's ``max_accel`` (the traction limit the baseline helpers assume).

    Subclasses implement :meth:`plan`: a command per robot index in the team frame.
    """

    def __init__(
        self,
        context: TeamContext,
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context)
        n = context.n_robots
        self.speed_limits = _per_robot(speed_limit, n, [0.8 * s.max_speed for s in context.specs], "speed_limit")
        self.accel_limits = _per_robot(accel_limit, n, [0.7 * s.max_accel for s in context.specs], "accel_limit")
        # the helpers brake at 0.7 × spec.max_accel: give them a spec that plans its braking at 90 % of our
        # limit (the margin absorbs the latency the helpers do not see, so the limiter rarely binds braking)
        self._control_specs: list[RobotSpec] = [
            replace(s, max_accel=0.9 * a / 0.7) for s, a in zip(context.specs, self.accel_limits)
        ]
        self._last_v = np.zeros((n, 2))
        self._theta = np.full(n, np.nan)  # filtered heading (rad), for the field → robot frame turn
        self._omega = np.zeros(n)  # last commanded angular velocity (rad/s)

    # ------------------------------------------------------------------------------------------- protocol

    def reset(self, seed: int | None = None) -> None:
        """A new episode (re-seeded if a seed is given)."""
        super().reset(seed)
        self._last_v[:] = 0.0
        self._theta[:] = np.nan
        self._omega[:] = 0.0

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Actions for the live agents: zero at HALT, the keep-away rule at restarts, else :meth:`plan`."""
        view = self._view(observations)
        if view is None:
            return {}
        live = [self._index[a] for a in observations]
        out: dict[str, np.ndarray] = {}
        if view.game.command is TeamCommand.HALT:
            self._last_v[:] = 0.0
            return {a: self._action(np.zeros(3)) for a in observations}
        keep_away = self._their_restart(view)
        plans = self.plan(view, live, keep_away)
        for agent in observations:
            i = self._index[agent]
            ego = view.own[i]
            if not ego.seen:
                self._last_v[i] = 0.0
                out[agent] = self._action(np.zeros(3))
                continue
            target, heading, kind = plans.get(i, ((ego.x, ego.y), None, "go"))
            if keep_away and kind != "ignore_rules":
                out[agent] = self._action(self._away(i, ego, view, target))
            elif kind == "kick":
                motion, kick = drive_and_kick_point(ego, view.ball, self._control_specs[i], target, bounds=self._bounds)
                out[agent] = self._action(self._limit(i, ego, motion), kick)
            elif kind == "push":
                motion, _ = drive_and_kick_point(ego, view.ball, self._control_specs[i], target, bounds=self._bounds)
                out[agent] = self._action(self._limit(i, ego, motion), False, dribble=True)
            else:
                motion = go_to(
                    ego,
                    self._control_specs[i],
                    target,
                    heading,
                    speed_limit=self.speed_limits[i],
                    lookahead=self.context.control_dt,
                )
                out[agent] = self._action(self._limit(i, ego, motion))
        return out

    def plan(
        self, view: DecodedObservation, live: list[int], keep_away: bool
    ) -> dict[int, tuple[tuple[float, float], float | None, str]]:
        """Per robot index: (target point or aim (m, team frame), heading (rad) or None, kind), where kind is
        ``"go"`` (drive to the point), ``"kick"`` (drive through the ball toward the aim and kick),
        ``"push"`` (drive through the ball toward the aim without kicking) or ``"ignore_rules"`` (go, also
        during restarts)."""
        raise NotImplementedError

    # ------------------------------------------------------------------------------------------- helpers

    def _away(self, i: int, ego: ObjectView, view: DecodedObservation, target: tuple[float, float]) -> np.ndarray:
        """Motion to ``target`` moved out to 0.65 m from the ball, below the STOP speed."""
        bx, by = predict(view.ball)
        dx, dy = target[0] - bx, target[1] - by
        d = math.hypot(dx, dy)
        if d < _KEEP_DISTANCE:
            if d < 1e-6:
                dx, dy, d = -1.0, 0.0, 1.0
            target = (bx + dx / d * _KEEP_DISTANCE, by + dy / d * _KEEP_DISTANCE)
        limit = min(_STOP_SPEED, self.speed_limits[i])
        heading = math.atan2(by - ego.y, bx - ego.x)
        motion = go_to(
            ego, self._control_specs[i], target, heading, speed_limit=limit, lookahead=self.context.control_dt
        )
        return self._limit(i, ego, motion, limit)

    def _limit(self, i: int, ego: ObjectView, motion: np.ndarray, speed_limit: float | None = None) -> np.ndarray:
        """The helper's normalised robot-frame command with its speed capped and its change per step bounded
        by the robot's acceleration limit (field frame).

        The helper turned its field-frame intention into the robot frame with the observed heading
        extrapolated by the observed (noisy) angular velocity; that turn is undone exactly, and the limited
        velocity is turned back with a filtered heading (the commanded angular velocity integrated, pulled
        toward the observation with gain 0.2 per step), so vision noise on the heading does not shake the
        robot sideways (at 1.5 m/s a 0.5° error is a 0.8 m/s² jolt)."""
        spec = self.context.specs[i]
        dt = self.context.control_dt
        vmax = self.speed_limits[i] if speed_limit is None else speed_limit
        step = self.accel_limits[i] * dt
        t = min(ego.age, 0.5)
        th_helper = ego.orientation + ego.omega * t
        measured = ego.orientation + self._omega[i] * t
        if math.isnan(self._theta[i]):
            self._theta[i] = measured
        else:
            predicted = self._theta[i] + self._omega[i] * dt
            self._theta[i] = wrap_angle(predicted + 0.2 * wrap_angle(measured - predicted))
        c, s = math.cos(th_helper), math.sin(th_helper)
        rx, ry = float(motion[0]) * spec.max_speed, float(motion[1]) * spec.max_speed
        if spec.is_diff:
            ry = 0.0
        wx, wy = c * rx - s * ry, s * rx + c * ry
        speed = math.hypot(wx, wy)
        if speed > vmax:
            wx, wy = wx * vmax / speed, wy * vmax / speed
        last = self._last_v[i]
        # a robot stopped or pushed far off its commanded velocity (collision, placement) restarts from what it
        # does; the observed velocity is old by the observation's age, so the margin grows with it
        if math.hypot(ego.vx - last[0], ego.vy - last[1]) > 0.8 + self.accel_limits[i] * t:
            last[0], last[1] = ego.vx, ego.vy
        dvx, dvy = wx - last[0], wy - last[1]
        dv = math.hypot(dvx, dvy)
        if dv > step:
            dvx, dvy = dvx * step / dv, dvy * step / dv
        last[0] += dvx
        last[1] += dvy
        c, s = math.cos(self._theta[i]), math.sin(self._theta[i])
        rx, ry = c * last[0] + s * last[1], -s * last[0] + c * last[1]
        if spec.is_diff:
            ry = 0.0
        w = float(motion[2])
        self._omega[i] = w * spec.peak_angular_speed
        return np.array(
            [
                max(-1.0, min(1.0, rx / spec.max_speed)),
                max(-1.0, min(1.0, ry / spec.max_speed)),
                w,
            ]
        )

    def _goalie_target(self, view: DecodedObservation) -> tuple[tuple[float, float], float]:
        """The scripted goalie: on a line 0.12 m in front of the own goal line, between ball and goal centre."""
        f = self.context.field
        bx, by = predict(view.ball)
        gx = -f.half_length + 0.12
        reach = f.goal_width / 2 - 0.04
        gy = by * (gx + f.half_length) / max(bx + f.half_length, 0.05)
        gy = max(-reach, min(reach, gy))
        return (gx, gy), math.atan2(by - gy, bx - gx)

    def _goalie(self, view: DecodedObservation, keep_away: bool) -> tuple[tuple[float, float], float | None, str]:
        """The goalie's plan: :meth:`_goalie_target`, or clearing a slow ball out of the own defense area."""
        bx, by = predict(view.ball)
        if self._in_own_area(bx, by) and not keep_away and math.hypot(view.ball.vx, view.ball.vy) < 0.5:
            return (0.0, by * 2.0), None, "kick"  # clear the ball up-field
        target, heading = self._goalie_target(view)
        return target, heading, "go"

    def _in_own_area(self, x: float, y: float) -> bool:
        f = self.context.field
        return x < -f.half_length + f.defense_depth + 0.05 and abs(y) < f.defense_width / 2 + 0.05

    def _attack(self, view: DecodedObservation) -> tuple[tuple[float, float], float | None, str]:
        """Drive the ball at the opponents' goal centre (kind ``kick``), or wait outside the own defense area
        when the ball is in it (the goalie's ball)."""
        f = self.context.field
        bx, by = predict(view.ball)
        if self._in_own_area(bx, by):
            return (-f.half_length + f.defense_depth + 0.3, by), 0.0, "go"
        return (f.half_length, 0.0), None, "kick"


class CircleDefendersTeam(OpponentTeam):
    """The paper's figure-5 strategy with a fixed role assignment.

    * robot 0 — **goalie**: on the line 0.12 m in front of its goal line, between the ball and the goal centre
      (clamped to the posts less 0.04 m); it clears a slow ball out of its defense area;
    * robots 1 and 2 — **circle defenders** on circles of ``radii`` (default 1.0 m and 1.6 m) about the own goal
      centre, at the ball's bearing from it, bearings clamped to ``max_bearing`` (default ±0.65 rad, which keeps
      the 1.6 m circle on the 2002 field); they move along their circle (steps of ≤ 0.2 rad toward the
      target bearing), so their distance from the goal centre stays at the radius;
    * robot 3 — **attacker**: drives the ball at the opponents' goal centre and kicks;
    * robot 4 — **support**: ``support_back`` (0.5 m) behind the ball in x, at ``support_y`` (0.45) × the
      half-width on the side opposite the ball, clamped to the field.

    Robots beyond five are supports as well; fewer than five drop roles from the end.

    Args:
        context: The team's context.
        radii: Circle radii of robots 1 and 2 (m).
        max_bearing: Bearing clamp of the circle defenders (rad, 0 = straight out of the goal).
        support_back: Support's x offset behind the ball (m).
        support_y: Support's |y| as a fraction of the half-width.
        speed_limit: Speed cap (m/s), one or per robot (default 0.8 × max speed).
        accel_limit: Acceleration cap (m/s²), one or per robot (default 0.7 × the traction limit).
    """

    def __init__(
        self,
        context: TeamContext,
        radii: Sequence[float] = (1.0, 1.6),
        max_bearing: float = 0.65,
        support_back: float = 0.5,
        support_y: float = 0.45,
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context, speed_limit, accel_limit)
        self.radii = tuple(float(r) for r in radii)
        if len(self.radii) != 2 or not all(r > 0 for r in self.radii):
            raise ValueError(f"radii: expected two positive radii (m), got {radii!r}")
        self.max_bearing = float(max_bearing)
        self.support_back = float(support_back)
        self.support_y = float(support_y)

    def plan(self, view, live, keep_away):
        """Fixed roles by robot index (see the class docstring)."""
        f = self.context.field
        bx, by = predict(view.ball)
        gx = -f.half_length
        plans: dict[int, tuple[tuple[float, float], float | None, str]] = {}
        plans[0] = self._goalie(view, keep_away)
        bearing = max(-self.max_bearing, min(self.max_bearing, math.atan2(by, bx - gx)))
        for k, radius in enumerate(self.radii):
            i = 1 + k
            if i >= len(view.own):
                break
            ego = view.own[i]
            ex, ey = predict(ego)
            now = math.atan2(ey, ex - gx)
            d = math.hypot(ex - gx, ey)
            step = max(-0.2, min(0.2, wrap_angle(bearing - now)))
            a = now + step if abs(d - radius) < 0.2 else bearing
            a = max(-self.max_bearing, min(self.max_bearing, a))
            plans[i] = ((gx + radius * math.cos(a), radius * math.sin(a)), a, "go")
        if len(view.own) > 3:
            plans[3] = self._attack(view)
        for i in range(4, len(view.own)):
            side = -1.0 if by > 0 else 1.0
            sx = max(-f.half_length + 0.3, min(f.half_length - 0.3, bx - self.support_back))
            sy = side * self.support_y * f.half_width * (1.0 if i % 2 == 0 else 0.5)
            plans[i] = ((sx, sy), math.atan2(by - sy, bx - sx), "go")
        return plans


class StaticWallTeam(OpponentTeam):
    """Robots that hold fixed spots, and one attacker.

    * robot 0 — **goalie** standing still at the goal centre, 0.12 m in front of the goal line (it leaves the
      spot only to clear a slow ball out of its defense area);
    * robots 1 … n−2 — hold ``spots`` (in fractions of (half-length, half-width), team frame; default
      (−0.5, 0.4), (−0.5, −0.4), (−0.15, 0.0): a wall across the own half), facing the ball;
    * the last robot — **attacker** driving the ball at the opponents' goal.

    Args:
        context: The team's context.
        spots: Spots of robots 1, 2, … as (x / half-length, y / half-width); robots without a spot attack.
        speed_limit: Speed cap (m/s), one or per robot.
        accel_limit: Acceleration cap (m/s²), one or per robot.
    """

    def __init__(
        self,
        context: TeamContext,
        spots: Sequence[tuple[float, float]] = ((-0.5, 0.4), (-0.5, -0.4), (-0.15, 0.0)),
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context, speed_limit, accel_limit)
        f = context.field
        self.spots = [(float(sx) * f.half_length, float(sy) * f.half_width) for sx, sy in spots]

    def spot_positions(self) -> dict[int, tuple[float, float]]:
        """Robot index → the spot it holds (m, team frame), the goalie's included."""
        f = self.context.field
        out = {0: (-f.half_length + 0.12, 0.0)}
        for k, spot in enumerate(self.spots[: max(self.context.n_robots - 2, 0)]):
            out[1 + k] = spot
        return out

    def plan(self, view, live, keep_away):
        """Spots for the goalie and the wall, the last robot attacks."""
        bx, by = predict(view.ball)
        spots = self.spot_positions()
        plans: dict[int, tuple[tuple[float, float], float | None, str]] = {}
        for i in range(len(view.own)):
            if i in spots:
                sx, sy = spots[i]
                plans[i] = ((sx, sy), math.atan2(by - sy, bx - sx), "go")
            else:
                plans[i] = self._attack(view)
        if self._in_own_area(bx, by) and not keep_away and math.hypot(view.ball.vx, view.ball.vy) < 0.5:
            plans[0] = ((0.0, by * 2.0), None, "kick")  # clear the ball up-field
        return plans


class LeftAttackTeam(OpponentTeam):
    """Attacks always down its own left wing (+y in its team frame; an observer in its own team frame sees
    the attack on its right, −y).

    * robot 0 — **goalie** (the scripted goalie line; clears a slow ball out of its defense area);
    * robots 1, 2 — **defenders** at (−0.6, ±0.3) × (half-length, half-width), facing the ball;
    * robot 3 — **attacker**: while the ball is short of ``shoot_x`` (0.5 × half-length) it pushes the ball
      (no kick) toward the wing point ``lane_y`` (0.6) × half-width, 0.5 m ahead of the ball; beyond, it shoots
      at the goal centre. A ball on the right is first pushed across to the left wing;
    * robot 4 (and more) — **support** running on the left wing 0.4 m behind the ball at ``lane_y``.

    Args:
        context: The team's context.
        lane_y: y of the attack lane as a fraction of the half-width (> 0: the left wing).
        shoot_x: x (fraction of the half-length) beyond which the attacker shoots.
        speed_limit: Speed cap (m/s), one or per robot.
        accel_limit: Acceleration cap (m/s²), one or per robot.
    """

    def __init__(
        self,
        context: TeamContext,
        lane_y: float = 0.6,
        shoot_x: float = 0.5,
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context, speed_limit, accel_limit)
        self.lane_y = float(lane_y)
        self.shoot_x = float(shoot_x)

    def plan(self, view, live, keep_away):
        """Goalie, two defenders, the left-wing attacker and its support."""
        f = self.context.field
        bx, by = predict(view.ball)
        lane = self.lane_y * f.half_width
        plans: dict[int, tuple[tuple[float, float], float | None, str]] = {}
        plans[0] = self._goalie(view, keep_away)
        for k, i in enumerate((1, 2)):
            sx, sy = -0.6 * f.half_length, (0.3 if k == 0 else -0.3) * f.half_width
            plans[i] = ((sx, sy), math.atan2(by - sy, bx - sx), "go")
        if self._in_own_area(bx, by):
            plans[3] = self._attack(view)
        elif bx < self.shoot_x * f.half_length:
            aim_x = min(bx + 0.5, f.half_length - 0.2)
            plans[3] = ((aim_x, lane), None, "push")
        else:
            plans[3] = ((f.half_length, 0.0), None, "kick")
        for i in range(4, len(view.own)):
            sx = max(-f.half_length + 0.3, min(f.half_length - 0.3, bx - 0.4))
            plans[i] = ((sx, lane), math.atan2(by - lane, bx - sx), "go")
        return {i: p for i, p in plans.items() if i < len(view.own)}


class SwarmTeam(OpponentTeam):
    """Sends three robots to the ball.

    * robot 0 — **goalie** (the scripted goalie line; clears a slow ball out of its defense area);
    * robot 1 — **chaser** driving the ball at the opponents' goal and kicking;
    * robots 2, 3 — **pressers** at ``press_distance`` (0.2 m) from the ball on either side of the chaser's
      line (±90° off the ball → goal direction), so three robots are within 0.3 m of the ball most of the time;
    * robot 4 (and more) — a **defender** halfway between the ball and the own goal centre, at most 0.8 m out.

    Args:
        context: The team's context.
        press_distance: Distance of the two pressers from the ball (m).
        speed_limit: Speed cap (m/s), one or per robot.
        accel_limit: Acceleration cap (m/s²), one or per robot.
    """

    sent_to_ball = 3

    def __init__(
        self,
        context: TeamContext,
        press_distance: float = 0.2,
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context, speed_limit, accel_limit)
        self.press_distance = float(press_distance)

    def plan(self, view, live, keep_away):
        """Goalie, one chaser, two pressers and a defender."""
        f = self.context.field
        bx, by = predict(view.ball)
        plans: dict[int, tuple[tuple[float, float], float | None, str]] = {}
        plans[0] = self._goalie(view, keep_away)
        plans[1] = self._attack(view)
        ux, uy = f.half_length - bx, -by
        n = math.hypot(ux, uy) or 1.0
        ux, uy = ux / n, uy / n
        hb, wb = f.half_length - 0.1, f.half_width - 0.1
        for k, i in enumerate((2, 3)):
            side = 1.0 if k == 0 else -1.0
            px = max(-hb, min(hb, bx - uy * side * self.press_distance - ux * 0.05))
            py = max(-wb, min(wb, by + ux * side * self.press_distance - uy * 0.05))
            if self._in_own_area(px, py):
                px = -f.half_length + f.defense_depth + 0.15
            plans[i] = ((px, py), math.atan2(by - py, bx - px), "go")
        gx = -f.half_length
        for i in range(4, len(view.own)):
            dx, dy = bx - gx, by
            d = math.hypot(dx, dy) or 1.0
            r = min(0.8, max(f.defense_depth + 0.25, d / 2))
            sx, sy = gx + dx / d * r, dy / d * r
            plans[i] = ((sx, sy), math.atan2(dy, dx), "go")
        return {i: p for i, p in plans.items() if i < len(view.own)}


class ShuttleTeam(OpponentTeam):
    """Every robot shuttles between two fixed points, at its speed and acceleration limits, ignoring the ball
    and the restarts (not HALT).

    Robot k runs across the field (along y, from −``reach`` to +``reach`` (0.75) × the half-width) on the line
    x = ``lanes_x[k]`` × half-length of its own half (default −0.85, −0.65, −0.45, −0.25, −0.1), turning back
    when it is within 0.03 m of the end point. With 1.5 m/s and 2 m/s² on the 2002 field every leg reaches the
    speed limit for about 0.5 s. For estimating speed and acceleration limits, lanes and recurring paths.

    Args:
        context: The team's context.
        lanes_x: x of each robot's line as a fraction of the half-length (one per robot; more robots reuse
            the list cyclically).
        reach: End points at ± this fraction of the half-width.
        speed_limit: Speed cap (m/s), one or per robot.
        accel_limit: Acceleration cap (m/s²), one or per robot.
    """

    def __init__(
        self,
        context: TeamContext,
        lanes_x: Sequence[float] = (-0.85, -0.65, -0.45, -0.25, -0.1),
        reach: float = 0.75,
        speed_limit: float | Sequence[float] | None = None,
        accel_limit: float | Sequence[float] | None = None,
    ) -> None:
        super().__init__(context, speed_limit, accel_limit)
        self.lanes_x = [float(x) for x in lanes_x]
        self.reach = float(reach)
        self._leg = np.ones(context.n_robots)

    def reset(self, seed: int | None = None) -> None:
        """New episode: every robot heads for its +y end first."""
        super().reset(seed)
        self._leg[:] = 1.0

    def end_points(self, i: int) -> tuple[tuple[float, float], tuple[float, float]]:
        """Robot ``i``'s two end points (m, team frame)."""
        f = self.context.field
        x = self.lanes_x[i % len(self.lanes_x)] * f.half_length
        y = self.reach * f.half_width
        return (x, -y), (x, y)

    def plan(self, view, live, keep_away):
        """Each robot heads for its current end point; at 0.03 m it turns to the other."""
        plans: dict[int, tuple[tuple[float, float], float | None, str]] = {}
        for i in range(len(view.own)):
            ego = view.own[i]
            low, high = self.end_points(i)
            target = high if self._leg[i] > 0 else low
            if math.hypot(ego.x - target[0], ego.y - target[1]) < 0.03:
                self._leg[i] = -self._leg[i]
                target = high if self._leg[i] > 0 else low
            plans[i] = (target, 0.0, "ignore_rules")
        return plans


OPPONENTS: dict[str, type[OpponentTeam]] = {
    "circle-defenders": CircleDefendersTeam,
    "static-wall": StaticWallTeam,
    "left-attack": LeftAttackTeam,
    "swarm": SwarmTeam,
    "shuttle": ShuttleTeam,
}
"""The fixed-strategy opponents by registered name."""

for _name, _cls in OPPONENTS.items():
    register_team(_name, _cls)
