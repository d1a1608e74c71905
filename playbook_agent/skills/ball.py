"""Ball skills (SPEC §10): get behind the ball and kick it along a line, receive a moving ball, carry it on the
dribbler, take it from an opponent.

Each is a small state machine over the team-frame world model (already predicted through the latency, so
"the ball" is where it will be when this frame's command takes effect). They return
:class:`~playbook_agent.skills.MotionRequest` values and keep a :class:`~playbook_agent.skills.SkillStatus`.

Kicking geometry (the simulator's and a real kicker's): the ball leaves along the robot's heading, so a kick
is aimed by the robot's orientation; the kicker fires when the ball is on its front within a small cone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from playbook_agent.evaluation import _kernels
from playbook_agent.evaluation.ball import BALL_RADIUS as _WALL_BALL_RADIUS
from playbook_agent.evaluation.ball import ball_position_walled, robot_time_to_point
from playbook_agent.motion import MotionTarget
from playbook_agent.skills.base import MotionRequest, SkillStatus
from playbook_agent.world import RobotState, WorldModel
from sslenv import _jit
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = ["KickSkill", "KickConfig", "ReceiveSkill", "DribbleSkill", "wrap", "ball_on_front"]

BALL_RADIUS = 0.0215
_TURNED_COS = math.cos(math.radians(5.0))  # a lining-up direction this far from the aim counts as turned
_PINNED_SPEED = 0.3  # m/s: a slower ball against a wall is taken on the dribbler (a faster one bounces off)
_PULL_TURN = math.radians(20.0)  # a turn with the ball larger than this, against a wall, pulls it out first


def wrap(a: float) -> float:
    """Angle wrapped to [−π, π)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def ball_on_front(me: RobotState, bx: float, by: float, spec: RobotSpec, slack: float = 0.03) -> bool:
    """The ball touches (or nearly touches) the robot's front, where the kicker and dribbler are."""
    dx, dy = bx - me.x, by - me.y
    c, s = math.cos(me.theta), math.sin(me.theta)
    forward = dx * c + dy * s
    lateral = -dx * s + dy * c
    return 0.0 < forward < spec.radius + BALL_RADIUS + slack and abs(lateral) < 0.5 * forward + 0.01


@dataclass(frozen=True)
class KickConfig:
    """Parameters of :class:`KickSkill`.

    Attributes:
        stand_off: Distance of the lining-up point behind the ball's centre (m).
        line_tolerance: Lateral distance from the ball→aim line within which the robot starts pushing (m).
        line_release: Lateral distance beyond which a push is abandoned (m).
        push_speed: Speed of the last approach through the ball (m/s).
        aim_tolerance: Heading error within which the kicker is armed (rad).
        kicked_speed: Ball speed along the aim line that counts as "kicked" (m/s).
        wall_run: A kick direction the lining-up rule turned away from the aim must carry the ball at least
            this far before a wall (m); a shorter one (a slow ball in a corner or against a wall, aimed along
            or across it) is not kicked: the robot takes the ball on its dribbler and pulls it out instead.
        wall_gap: A ball whose centre is within this of a wall (outside the goal mouths) is pulled out
            before the robot turns with it by more than 20° (m): turning in place there drags the ball along
            the wall and off the dribbler.
        pull_out: How far the robot backs off with the ball before it turns (m).
        wall_control_own_half: Take a pinned ball on the dribbler (``wall_run``, ``wall_gap``) in our half too;
            off by default: there a quick kick away, even off a wall, beats the seconds the pull-out takes.
        pressed_radius: With an opponent's centre this near the ball the skill kicks as before, off the wall if
            need be, instead of taking the ball on its dribbler (m).
        meet_coming: A rolling ball that will run into the robot before it is behind it (the ball between
            ``meet_speed`` m/s, its path within the robot's reach of the robot's centre, arriving within
            ``meet_time`` s) is met facing it with the dribbler on (``"meet"``), on the point of its path
            nearest the robot; the turn with the ball and the kick from the dribbler follow. Off, the robot
            keeps lining up round the ball and the ball bounces off its side or back. Not for a ball coming
            from within ``meet_aim_cone`` of the aim (lining up there is already a first-time kick back).
            Off by default (the team ``playbook-meet`` turns it on). Measured (docs/benchmarks.md, thirty-sixth
            session): a ball rolling at a robot told to shoot, 20 trials of 4 s: at 1.3 m/s 19 goals
            against 8, at 0.8 m/s 20 against 20; 100 games against ``scripted`` paired by seed, +0.03 goals per
            game (−0.31 to +0.37): the skill is better, the team no different.
        meet_speed: (lowest, highest) ball speed the meeting is for (m/s; the simulator's dribbler catches a ball
            up to 1.5 m/s faster than its front).
        meet_time: How soon the ball must arrive (s).
        meet_aim_cone: Half-angle of the cone round the aim a ball coming from which is kicked first time (rad).

    The line tolerances and the push speed were 0.035 / 0.07 m and 0.9 m/s: accurate, but a robot that had
    to be within 3.5 cm of the line before pushing lost most ball battles to an opponent that simply drives
    through the ball. The kick still fires only within ``aim_tolerance`` of the aim. In team scenarios
    against the ``scripted`` team (``experiments.team_scenarios``, 60 trials of 8 s each): ball in their half,
    we scored 7 and conceded 3 (0.035 / 0.07 / 0.9: 3 and 5); ball in ours, conceded 8 (seeds 0–29: 4
    against 6).
    """

    stand_off: float = 0.22
    line_tolerance: float = 0.06
    line_release: float = 0.10
    push_speed: float = 1.2
    aim_tolerance: float = 0.06
    kicked_speed: float = 1.0
    wall_run: float = 0.4
    wall_gap: float = 0.07
    pull_out: float = 0.25
    wall_control_own_half: bool = False
    pressed_radius: float = 0.25
    meet_coming: bool = False
    meet_speed: tuple[float, float] = (0.3, 1.8)
    meet_time: float = 0.8
    meet_aim_cone: float = math.radians(25.0)


_DEFAULT_KICK = KickConfig()  # shared: frozen


class KickSkill:
    """Go behind the ball on the ball→aim line, drive through it and kick when aligned.

    Near a wall the lining-up point may be off the field; the skill then turns the kick direction away from
    the aim until one is on it (:meth:`_reachable`). In their half, with no opponent within
    ``config.pressed_radius`` of the ball, when that direction would send a slow ball into a wall within
    ``config.wall_run`` (a ball in a corner, or against the end wall beside their goal), it does not kick: it
    comes at the ball from the open side with the dribbler on (``"come to the wall"``, ``"dribble in"``), backs
    off with it (``"pull out"``) and turns with it to the aim itself. Pressed, or in our half, it kicks as it
    always did, off the wall if need be: there a quick touch is worth more than the seconds control takes.
    Measured (``experiments.scenarios_ball.corner_shot_trial``: a ball pinned in their corner, the scripted
    goalie in its goal, 12 trials of 6 s): before, 1 goal, 63 of 65 kicks into a wall and the ball still in
    the corner after 6 s in 4 trials; now 10 goals, no kick into a wall, the ball out of the corner in every
    trial. In 10 games against ``scripted`` 178 of our 284 kicks had been kicks from their corners, nearly all
    into a wall.

    Args:
        spec: The robot's spec.
        field: Field geometry (to keep the lining-up point reachable).
        config: Parameters.
    """

    def __init__(self, spec: RobotSpec, field: FieldGeometry, config: KickConfig | None = None) -> None:
        self.spec = spec
        self.field = field
        self.config = config if config is not None else _DEFAULT_KICK
        self.status = SkillStatus.RUNNING
        self.pushing = False
        self.armed_at: float | None = None
        self.swing_side = 0.0
        self.locked: tuple[float, float] | None = None
        self.eta = math.inf
        self.no_room = False  # the last call (asked to check) found no legal lining-up point within 90° of the aim
        self.meeting = False  # the last call met a ball coming at the robot (KickConfig.meet_coming)

    def reset(self) -> None:
        """Start over."""
        self.status = SkillStatus.RUNNING
        self.pushing = False
        self.armed_at = None
        self.swing_side = 0.0
        self.locked = None
        self.no_room = False
        self.meeting = False

    def _free(self, px: float, py: float, defense_areas: str) -> bool:
        """The robot's centre may stand at (px, py): on the field, out of the forbidden defense areas."""
        f = self.field
        if abs(px) > f.boundary_half_length - self.spec.radius - 0.005:
            return False
        if abs(py) > f.boundary_half_width - self.spec.radius - 0.005:
            return False
        grow = self.spec.radius + 0.01
        if abs(py) < f.defense_width / 2 + grow:
            area_x = f.half_length - f.defense_depth - grow
            if defense_areas in ("own", "both") and px < -area_x:
                return False
            if defense_areas in ("theirs", "both") and px > area_x:
                return False
        return True

    def _reachable(
        self, bx: float, by: float, ux: float, uy: float, defense_areas: str = "own", check_room: bool = False
    ) -> tuple[float, float, float]:
        """The aim direction and stand-off to use: the lining-up point must be on the field and out of the
        defense areas the robot may not enter. Near a wall the stand-off shrinks first (down to just behind
        the ball), then the direction turns away by the smallest angle that works (toward the aim side
        first). With ``check_room``, :attr:`no_room` says whether nothing within 90° of the aim was legal because
        of the areas (not the walls); otherwise it stays False (the search costs nothing extra)."""
        contact = self.spec.radius + BALL_RADIUS + 0.03

        def free(px: float, py: float) -> bool:
            return self._free(px, py, defense_areas)

        base = math.atan2(uy, ux)
        self.no_room = False
        for k in range(19):  # 0, ±10°, ±20°, ... ±180°
            if k == 10 and check_room and defense_areas != "none":
                # nothing within ±90° of the aim: the areas' doing when the walls alone would leave room there
                self.no_room = self._room_within_quarter(bx, by, base, contact)
            for sign in (1.0,) if k == 0 else (1.0, -1.0):
                a = base + sign * math.radians(10.0 * k)
                cx, cy = math.cos(a), math.sin(a)
                for back in (self.config.stand_off, contact):
                    if free(bx - cx * back, by - cy * back):
                        return cx, cy, back
        return ux, uy, contact

    def _room_within_quarter(self, bx: float, by: float, base: float, contact: float) -> bool:
        """Some lining-up point within ±90° of the aim direction ``base`` is on the field (areas ignored)."""
        for k in range(10):
            for sign in (1.0, -1.0):
                a = base + sign * math.radians(10.0 * k)
                c, s = math.cos(a), math.sin(a)
                if any(self._free(bx - c * back, by - s * back, "none") for back in (self.config.stand_off, contact)):
                    return True
        return False

    def _hold_out(self, world: WorldModel, me: RobotState, defense_areas: str) -> MotionRequest:
        """Wait facing the ball at the nearest point out of the forbidden areas (straight up-field or out to
        the side of the area), not touching it: no kick of this robot can be lined up legally."""
        f = self.field
        grow = self.spec.radius + 0.01 + 0.02
        ball = world.ball
        candidates = [(me.x, me.y)]
        if defense_areas in ("own", "both"):
            candidates.append((max(me.x, -(f.half_length - f.defense_depth) + grow), me.y))
        if defense_areas in ("theirs", "both"):
            candidates.append((min(me.x, f.half_length - f.defense_depth - grow), me.y))
        side = f.defense_width / 2 + grow
        candidates.append((me.x, math.copysign(max(abs(me.y), side), me.y if me.y != 0.0 else 1.0)))
        free = [c for c in candidates if self._free(c[0], c[1], defense_areas)]
        tx, ty = min(free or candidates[1:2] or candidates, key=lambda c: math.hypot(c[0] - me.x, c[1] - me.y))
        self.pushing = False
        self.eta = 2.0
        return MotionRequest(
            MotionTarget(tx, ty, math.atan2(ball.y - ty, ball.x - tx), 0.0),
            avoid_ball=True,
            defense_areas=defense_areas,
            label="wait: no room out of the area",
        )

    def _ball_limits(self) -> tuple[float, float]:
        """Where the ball's centre can be: |x| and |y| bounds of the walls (m)."""
        f = self.field
        return f.boundary_half_length - BALL_RADIUS, f.boundary_half_width - BALL_RADIUS

    def wall_run(self, bx: float, by: float, ux: float, uy: float) -> float:
        """How far a ball at (bx, by) kicked along the unit vector (ux, uy) rolls before it meets a wall
        (m; the goal mouths are open: ``inf`` for a kick into a goal)."""
        lx, ly = self._ball_limits()
        mouth = 0.5 * self.field.goal_width
        run = math.inf
        if ux > 1e-9 or ux < -1e-9:
            t = ((lx if ux > 0 else -lx) - bx) / ux
            if t >= 0.0 and abs(by + uy * t) >= mouth:
                run = t
        if uy > 1e-9 or uy < -1e-9:
            t = ((ly if uy > 0 else -ly) - by) / uy
            if 0.0 <= t < run:
                run = t
        return max(run, 0.0)

    def _escape(self, bx: float, by: float, reach: float = 0.2) -> tuple[float, float] | None:
        """The unit direction from the walls within ``reach`` of the ball into the field, or None."""
        lx, ly = self._ball_limits()
        mouth = 0.5 * self.field.goal_width
        ex = -math.copysign(1.0, bx) if abs(bx) > lx - reach and abs(by) >= mouth else 0.0
        ey = -math.copysign(1.0, by) if abs(by) > ly - reach else 0.0
        n = math.hypot(ex, ey)
        return None if n == 0.0 else (ex / n, ey / n)

    @staticmethod
    def _pressed(world: WorldModel, radius: float) -> bool:
        """An opponent is within ``radius`` of the ball (centres, m)."""
        b = world.ball
        r2 = radius * radius
        return any((r.x - b.x) ** 2 + (r.y - b.y) ** 2 < r2 for r in world.theirs)

    def _near_wall(self, bx: float, by: float) -> bool:
        """The ball is within ``config.wall_gap`` of a wall (the goal mouths are not walls)."""
        lx, ly = self._ball_limits()
        gap = self.config.wall_gap
        return abs(by) > ly - gap or (abs(bx) > lx - gap and abs(by) >= 0.5 * self.field.goal_width)

    def _clamp_robot(self, px: float, py: float) -> tuple[float, float]:
        """A robot position kept inside the walls."""
        f = self.field
        hx = f.boundary_half_length - self.spec.radius - 0.005
        hy = f.boundary_half_width - self.spec.radius - 0.005
        return min(max(px, -hx), hx), min(max(py, -hy), hy)

    def _meet_point(
        self, me: RobotState, ball, aim_ux: float, aim_uy: float, ball_decel: float
    ) -> tuple[float, float, float] | None:
        """Where and facing which way to meet a rolling ball that will run into the robot (``meet_coming`` in
        :class:`KickConfig`): the point of its path nearest the robot's centre and the heading toward the
        ball; while it arrives, the robot's own position (it holds still: an accelerating front cannot catch
        it). None when there is nothing to meet."""
        cfg = self.config
        speed = ball.speed
        mx, my = me.x - ball.x, me.y - ball.y
        reach = self.spec.radius + BALL_RADIUS
        if self.meeting and math.hypot(mx, my) < reach + 0.05 and mx * ball.vx + my * ball.vy >= 0.0:
            return me.x, me.y, math.atan2(-my, -mx)
        if not cfg.meet_speed[0] <= speed <= cfg.meet_speed[1]:
            return None
        dx, dy = ball.vx / speed, ball.vy / speed
        if -(dx * aim_ux + dy * aim_uy) > math.cos(cfg.meet_aim_cone):
            return None  # it comes from the aim: lined up, the push kicks it back first time
        s = mx * dx + my * dy  # how far ahead of the ball along its path we are
        if s <= reach or abs(-mx * dy + my * dx) > reach + 0.03:
            return None  # beside or behind it, or its path misses us
        if speed * speed / (2.0 * max(ball_decel, 1e-3)) < s - reach or (s - reach) / speed > cfg.meet_time:
            return None  # it stops short of us, or arrives too late to matter now
        return ball.x + dx * s, ball.y + dy * s, math.atan2(-dy, -dx)

    def _lead_time(self, me: RobotState, ball, ball_decel: float) -> float:
        """The first time (s, sampled every 0.05 s up to 1.5 s) at which the robot, at 0.8 of its top speed,
        can be at the rolling ball's predicted position (walls followed); 1.5 s when it cannot."""
        speed = max(self.spec.max_speed * 0.8, 0.1)
        accel = max(self.spec.max_accel, 0.1)
        reach = self.spec.radius + BALL_RADIUS
        p, v = (ball.x, ball.y), (ball.vx, ball.vy)
        f = self.field
        numbers = (ball.x, ball.y, ball.vx, ball.vy, me.x, me.y, ball_decel)
        numeric = all(isinstance(v, (int, float)) for v in numbers)
        if _jit.JIT and numeric and math.isfinite(sum(numbers)) and ball_decel > 0:
            # compiled: the same samples and numbers (bad input takes the Python path, which says what is wrong)
            walls = f is not None and f.walls
            r = _WALL_BALL_RADIUS  # ball_position_walled's
            hx, hy, mouth = (
                (f.boundary_half_length - r, f.boundary_half_width - r, f.goal_width / 2 - r) if walls else (0.0,) * 3
            )
            return _kernels.lead_time(
                *map(float, numbers[:6]), speed, accel, reach, float(ball_decel), walls, hx, hy, mouth, 0.6, 4
            )
        for k in range(1, 31):
            t = 0.05 * k
            x, y = ball_position_walled(p, v, t, ball_decel, self.field)
            d = max(0.0, math.hypot(x - me.x, y - me.y) - reach)
            if robot_time_to_point((0.0, 0.0), (d, 0.0), speed, accel) <= t:
                return t
        return 1.5

    def __call__(
        self,
        world: WorldModel,
        me: RobotState,
        aim: tuple[float, float],
        kick_speed: float,
        ball_decel: float = 0.3,
        defense_areas: str = "own",
        aim_tolerance: float | None = None,
        hold_when_no_room: bool = False,
    ) -> MotionRequest:
        """This frame's request: line up, push, kick.

        Args:
            world: The world model.
            me: Our robot's state.
            aim: Where the ball should go (m).
            kick_speed: Kick speed (m/s).
            ball_decel: Ball deceleration for predicting a rolling ball (m/s²).
            defense_areas: Areas to stay out of.
            aim_tolerance: Heading error within which to kick (rad); default the config's.
            hold_when_no_room: When no lining-up point within 90° of the aim is out of the forbidden areas
                (a ball in our defense area's margin, playable only by kicking it back toward our goal line),
                wait outside them instead (where the league's rules make a touch from inside a penalty kick;
                the goalie plays such a ball). Not when the ball is already on our front.
        """
        cfg = self.config
        tol = cfg.aim_tolerance if aim_tolerance is None else aim_tolerance
        ball = world.ball
        # lead a rolling ball to where we can first meet it (off the walls on a walled field)
        bx, by = ball.x, ball.y
        if ball.speed > 0.05:
            t_lead = self._lead_time(me, ball, ball_decel) if not self.pushing else 0.1
            bx, by = ball_position_walled((ball.x, ball.y), (ball.vx, ball.vy), t_lead, ball_decel, self.field)
        dx, dy = aim[0] - bx, aim[1] - by
        n = math.hypot(dx, dy)
        if n < 1e-6:
            dx, dy, n = 1.0, 0.0, 1.0
        ux, uy, back = self._reachable(bx, by, dx / n, dy / n, defense_areas, check_room=hold_when_no_room)
        # a direction turned away from the aim to find room behind the ball can point into a wall (a ball in a
        # corner: every lining-up point on the field is between the ball and the corner): never kick that
        aim_ux, aim_uy = dx / n, dy / n
        turned = ux * aim_ux + uy * aim_uy < _TURNED_COS
        # control costs seconds: only in their half (in ours any touch away is worth more) and with no opponent
        # near the ball (a pressed ball is better kicked, even off a wall, than held while they close in)
        controlled = (cfg.wall_control_own_half or bx > 0.0) and not self._pressed(world, cfg.pressed_radius)
        walled = controlled and turned and ball.speed < _PINNED_SPEED and self.wall_run(bx, by, ux, uy) < cfg.wall_run
        if self.pushing and self.locked is not None:
            # committed: a small change of aim during the push keeps the line it started on
            lx, ly = self.locked
            if lx * ux + ly * uy > math.cos(0.25):
                ux, uy = lx, ly
        self.locked = (ux, uy)
        heading = math.atan2(uy, ux)
        rx, ry = me.x - bx, me.y - by
        along = rx * ux + ry * uy  # < 0: behind the ball
        lateral = -rx * uy + ry * ux
        heading_err = abs(wrap(heading - me.theta))
        # kicked? after we armed the kicker, the ball runs from us toward the aim (the direction from the
        # robot, not from a ball predicted ahead: a lead past the target would turn it round)
        ax, ay = aim[0] - me.x, aim[1] - me.y
        an = math.hypot(ax, ay) or 1.0
        bv_aim = (ball.vx * ax + ball.vy * ay) / an
        kicked_speed = min(cfg.kicked_speed, 0.6 * max(kick_speed, 0.3))  # a soft pass counts too
        away = math.hypot(ball.x - me.x, ball.y - me.y) > self.spec.radius + BALL_RADIUS + 0.03
        if self.armed_at is not None and bv_aim > kicked_speed and away:
            self.status = SkillStatus.SUCCEEDED
        contact = self.spec.radius + BALL_RADIUS
        if not self.pushing and ball.speed < 0.5 and ball_on_front(me, ball.x, ball.y, self.spec, slack=0.02):
            # the ball is already on our front (received, stolen, dribbled): turn with it, then kick — at the
            # aim itself (turning in place needs no room behind the ball)
            if turned:
                heading = math.atan2(aim_uy, aim_ux)
                heading_err = abs(wrap(heading - me.theta))
            if controlled and heading_err > _PULL_TURN and self._near_wall(ball.x, ball.y):
                # against a wall: back off with the ball first, turning there would drag it off the dribbler
                c, s = math.cos(me.theta), math.sin(me.theta)
                tx, ty = self._clamp_robot(me.x - c * cfg.pull_out, me.y - s * cfg.pull_out)
                self.eta = cfg.pull_out / 0.5 + heading_err / 3.0
                return MotionRequest(
                    MotionTarget(tx, ty, me.theta, 0.0),
                    dribble=True,
                    avoid_ball=False,
                    avoid_robots=False,
                    direct=True,
                    defense_areas=defense_areas,
                    max_speed=0.5,
                    max_accel=1.0,
                    label="pull out",
                )
            kick = 0.0
            if heading_err < tol:
                kick = kick_speed
                if self.armed_at is None:
                    self.armed_at = world.time
            self.eta = heading_err / 3.0
            return MotionRequest(
                MotionTarget(me.x, me.y, heading, 0.0),
                kick=kick,
                dribble=True,
                avoid_ball=False,
                direct=True,
                defense_areas=defense_areas,
                max_accel=1.2,
                label="turn with the ball" if kick == 0 else "kick from the dribbler",
            )
        if hold_when_no_room and self.no_room:
            return self._hold_out(world, me, defense_areas)
        if walled:
            # no kick from here reaches anything: take the ball on the dribbler from the open side
            self.pushing = False
            e = self._escape(bx, by) or (-aim_ux, -aim_uy)
            dist = math.hypot(rx, ry)
            self.eta = dist / max(self.spec.max_speed * 0.6, 0.1) + 0.5
            face = math.atan2(-e[1], -e[0])
            if dist < 0.3:
                tx, ty = self._clamp_robot(bx + e[0] * (contact - 0.02), by + e[1] * (contact - 0.02))
                return MotionRequest(
                    MotionTarget(tx, ty, face, 0.0),
                    dribble=True,
                    avoid_ball=False,
                    avoid_robots=False,
                    direct=True,
                    defense_areas=defense_areas,
                    max_speed=0.8,
                    label="dribble in",
                )
            tx, ty = self._clamp_robot(bx + e[0] * (contact + 0.12), by + e[1] * (contact + 0.12))
            return MotionRequest(
                MotionTarget(tx, ty, face, 0.0), dribble=True, defense_areas=defense_areas, label="come to the wall"
            )
        meet = self._meet_point(me, ball, aim_ux, aim_uy, ball_decel) if cfg.meet_coming and not self.pushing else None
        self.meeting = meet is not None
        if meet is not None:
            # the ball will run into us before we are behind it: take it on the dribbler, facing it
            px, py, face = meet
            self.swing_side = 0.0
            self.eta = math.hypot(px - ball.x, py - ball.y) / max(ball.speed, 0.1) + 0.5
            return MotionRequest(
                MotionTarget(*self._clamp_robot(px, py), face, 0.0),
                dribble=True,
                avoid_ball=False,
                direct=True,
                defense_areas=defense_areas,
                label="meet",
            )
        if self.pushing:
            if abs(lateral) > cfg.line_release or along > -contact * 0.3 or heading_err > 0.35:
                self.pushing = False
        elif abs(lateral) < cfg.line_tolerance and -back - 0.08 < along < -contact + 0.01 and heading_err < 0.2:
            self.pushing = True
        dist = math.hypot(rx, ry)
        self.eta = dist / max(self.spec.max_speed * 0.6, 0.1) + (0.0 if self.pushing else 0.4)
        if self.pushing:
            # through the ball, steering back onto the line
            tx, ty = bx + ux * 0.12, by + uy * 0.12
            # the ball leaves at the kick speed plus the robot's own velocity: ask for the difference
            v_fwd = me.vx * ux + me.vy * uy
            kick = max(kick_speed - max(v_fwd, 0.0), 0.05) if heading_err < tol else 0.0
            if kick > 0 and self.armed_at is None:
                self.armed_at = world.time
            return MotionRequest(
                MotionTarget(tx, ty, heading, cfg.push_speed),
                kick=kick,
                avoid_ball=False,
                direct=True,
                defense_areas=defense_areas,
                max_speed=cfg.push_speed,
                label="push and kick" if kick else "push",
            )
        # lining up: a point behind the ball (come round it when on the wrong side)
        tx, ty = bx - ux * back, by - uy * back
        if self.swing_side == 0.0 and along > -0.5 * contact and abs(lateral) < 0.3:
            # in front of or beside the ball: go round it on our side (kept until we are behind it)
            self.swing_side = math.copysign(1.0, lateral if abs(lateral) > 1e-3 else 1.0)
        elif self.swing_side != 0.0 and (along < -0.08 or abs(lateral) > 0.45):
            self.swing_side = 0.0
        if self.swing_side != 0.0:
            # round the ball on our side, or the other if ours is off the field or in a defense area
            for side, off in ((self.swing_side, 0.3), (self.swing_side, 0.2), (-self.swing_side, 0.3)):
                sx, sy = bx - ux * 0.12 - uy * side * off, by - uy * 0.12 + ux * side * off
                if self._free(sx, sy, defense_areas):
                    self.swing_side = side
                    tx, ty = sx, sy
                    break
        near = dist < 0.45
        return MotionRequest(
            MotionTarget(tx, ty, heading, 0.0),
            avoid_ball=True,
            defense_areas=defense_areas,
            direct=near and along < -contact and abs(lateral) < 0.15,
            label="line up",
            give_way=True,  # getting behind the ball on the aim line: the planner's way round is the better
        )  # one (table 1's passes reach their receiver more often), and the push that follows contests the ball


def _unit(dx: float, dy: float) -> tuple[float, float, float]:
    n = math.hypot(dx, dy)
    return (dx / n, dy / n, n) if n > 1e-9 else (1.0, 0.0, 0.0)


def follow_kick_config(skill: KickSkill, config: KickConfig | None) -> None:
    """Give a running kick skill the parameters ``config`` (None: the defaults), keeping its state: the tactics
    call this every frame with ``TacticContext.kick``, which a team may change during a game
    (``PlaybookTeam(meet_swarm=...)``)."""
    skill.config = config if config is not None else _DEFAULT_KICK


class ReceiveSkill:
    """Meet a moving ball on its path facing it with the dribbler on, cushion it, and hold it.

    While the ball is not coming, the robot waits at a given point facing the ball; a slow ball nearby is
    collected. Succeeds when the ball sits on the robot's front and moves with it; fails when a ball that
    was coming has gone past.

    Args:
        spec: The robot's spec.
        cushion: Speed at which the robot backs along the ball's path as it arrives (m/s). 0 by default: a
            dribbler catches a ball best from a robot at rest (an accelerating front cannot hold it).
    """

    def __init__(self, spec: RobotSpec, cushion: float = 0.0) -> None:
        self.spec = spec
        self.cushion = cushion
        self.status = SkillStatus.RUNNING
        self.coming = False
        self.incoming: tuple[float, float] | None = None
        self.held_frames = 0
        self.eta = math.inf

    def reset(self) -> None:
        """Start over."""
        self.status = SkillStatus.RUNNING
        self.coming = False
        self.incoming = None
        self.held_frames = 0

    def __call__(
        self,
        world: WorldModel,
        me: RobotState,
        wait_point: tuple[float, float] | None = None,
        ball_decel: float = 0.3,
        defense_areas: str = "own",
        collect_distance: float = 0.6,
    ) -> MotionRequest:
        """This frame's request (see the class docstring)."""
        ball = world.ball
        contact = self.spec.radius + BALL_RADIUS
        rel_v = math.hypot(ball.vx - me.vx, ball.vy - me.vy)
        if ball_on_front(me, ball.x, ball.y, self.spec) and rel_v < 0.8:
            self.held_frames += 1
            if self.held_frames >= 3:
                self.status = SkillStatus.SUCCEEDED
        else:
            self.held_frames = 0
        dx, dy, speed = _unit(ball.vx, ball.vy)
        mx, my = me.x - ball.x, me.y - ball.y
        s = mx * dx + my * dy  # how far along the ball's path we are
        lateral = -mx * dy + my * dx
        coming = speed > 0.25 and s > 0.0 and abs(lateral) < 0.6
        if coming:
            self.coming = True
            self.incoming = (dx, dy)
        elif self.coming and self.incoming is not None:
            # gone past: beyond us along the way it came, and away from us (a bounce off our front is not)
            ix, iy = self.incoming
            beyond = -(mx * ix + my * iy)
            if beyond > 0.15 and math.hypot(mx, my) > 0.3:
                self.status = SkillStatus.FAILED
        if coming:
            stop = speed * speed / (2 * ball_decel)
            along = min(s, max(stop - 0.05, 0.0))
            px, py = ball.x + dx * along, ball.y + dy * along
            t_ball = along / max(speed, 0.1)
            self.eta = t_ball
            near = math.hypot(px - me.x, py - me.y) < 0.25 and s < 0.6
            return MotionRequest(
                MotionTarget(px, py, math.atan2(-dy, -dx), self.cushion if s < 0.4 else 0.0),
                dribble=True,
                avoid_ball=False,
                direct=near,
                defense_areas=defense_areas,
                label="receive",
            )
        dist = math.hypot(mx, my)
        if dist < collect_distance and speed < 0.5 or wait_point is None:
            # collect the (slow) ball: face it and drive onto it with the dribbler on
            ux, uy, _ = _unit(-mx, -my)
            heading = math.atan2(uy, ux)
            tx, ty = ball.x - ux * (contact - 0.01), ball.y - uy * (contact - 0.01)
            facing = abs(wrap(heading - me.theta)) < 0.25
            if not facing and dist < contact + 0.08:
                tx, ty = ball.x - ux * (contact + 0.06), ball.y - uy * (contact + 0.06)
            self.eta = dist / max(self.spec.max_speed * 0.5, 0.1)
            return MotionRequest(
                MotionTarget(tx, ty, heading, 0.0),
                dribble=True,
                avoid_ball=False,
                direct=dist < 0.4,
                defense_areas=defense_areas,
                max_speed=1.0 if dist < 0.4 else None,
                label="collect",
            )
        wx, wy = wait_point
        self.eta = math.hypot(wx - me.x, wy - me.y) / max(self.spec.max_speed * 0.6, 0.1)
        return MotionRequest(
            MotionTarget(wx, wy, math.atan2(ball.y - wy, ball.x - wx), 0.0),
            dribble=dist < 0.8,
            defense_areas=defense_areas,
            label="wait for the ball",
        )


class DribbleSkill:
    """Carry the ball on the dribbler to a point, gently enough that it stays on.

    Moves with the ball in front, facing the direction of travel, at a capped speed and acceleration (the
    dribbler holds the ball only while its contact point accelerates less than the simulator's
    ``dribbler_max_accel``, 2.2 m/s² by default); a ball that comes off is collected again. Succeeds at
    the point with the ball; fails when the ball has been off the dribbler for ``lost_after`` seconds.

    Args:
        spec: The robot's spec.
        max_speed: Speed cap while dribbling (m/s).
        max_accel: Acceleration cap while dribbling (m/s²).
        lost_after: Time without the ball before giving up (s).
    """

    def __init__(self, spec: RobotSpec, max_speed: float = 0.8, max_accel: float = 1.2, lost_after: float = 1.0):
        self.spec = spec
        self.max_speed = max_speed
        self.max_accel = max_accel
        self.lost_after = lost_after
        self.status = SkillStatus.RUNNING
        self.lost_since: float | None = None
        self.collect = ReceiveSkill(spec)
        self.eta = math.inf

    def reset(self) -> None:
        """Start over."""
        self.status = SkillStatus.RUNNING
        self.lost_since = None
        self.collect.reset()

    def __call__(
        self,
        world: WorldModel,
        me: RobotState,
        point: tuple[float, float],
        final_heading: float | None = None,
        tolerance: float = 0.08,
        defense_areas: str = "own",
    ) -> MotionRequest:
        """This frame's request: carry the ball to ``point`` and face ``final_heading`` there."""
        ball = world.ball
        have = ball_on_front(me, ball.x, ball.y, self.spec, slack=0.04)
        if not have:
            if self.lost_since is None:
                self.lost_since = world.time
            if world.time - self.lost_since > self.lost_after:
                self.status = SkillStatus.FAILED
            return self.collect(world, me, None, defense_areas=defense_areas, collect_distance=2.0)
        self.lost_since = None
        dx, dy, dist = _unit(point[0] - me.x, point[1] - me.y)
        heading = math.atan2(dy, dx) if dist > 0.15 or final_heading is None else final_heading
        turn = abs(wrap(heading - me.theta))
        self.eta = dist / max(self.max_speed * 0.7, 0.1) + turn / 2.0
        if dist < tolerance and (final_heading is None or abs(wrap(final_heading - me.theta)) < 0.15):
            self.status = SkillStatus.SUCCEEDED
        # turn toward the direction of travel before carrying (a turn with the ball swings it sideways)
        speed_cap = self.max_speed if turn < 0.5 else 0.25
        tx, ty = (point[0], point[1]) if turn < 1.0 or dist < 0.15 else (me.x, me.y)
        return MotionRequest(
            MotionTarget(tx, ty, heading, 0.0),
            dribble=True,
            avoid_ball=False,
            defense_areas=defense_areas,
            max_speed=speed_cap,
            max_accel=self.max_accel,
            label="dribble",
        )
