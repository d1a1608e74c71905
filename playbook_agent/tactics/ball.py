"""Ball tactics (table 2): shoot, pass, receive pass, receive deflection, clear, steal, active def, dribble to
pass, dribble to shoot."""

from __future__ import annotations

import math

from playbook_agent.evaluation import Aim, best_aim, obstacles_from_world, pass_kick_speed, shot_aim
from playbook_agent.motion import MotionTarget
from playbook_agent.skills import (
    DribbleSkill,
    KickSkill,
    MotionRequest,
    ReceiveSkill,
    SkillStatus,
    follow_kick_config,
    hold,
)
from playbook_agent.skills.ball import ball_on_front, wrap
from playbook_agent.tactics.base import (
    REQUIRED,
    Param,
    Tactic,
    TacticContext,
    TacticError,
    TacticStatus,
    register_tactic,
    resolve_point,
    resolve_region,
)
from playbook_agent.world import RobotState

__all__ = [
    "ActiveDef",
    "Clear",
    "DribbleToPass",
    "DribbleToShoot",
    "Pass",
    "ReceiveDeflection",
    "ReceivePass",
    "Shoot",
    "Steal",
]

_NO_SHOT_WIDTH = math.radians(1.5)  # an open interval narrower than this is no shot
MAX_DEFLECTION = math.radians(55)
DEFLECT_ARRIVE_SPEED = 1.5  # m/s at the deflector  # a one-touch redirect turns the ball by at most this much


def _behind_ball(ctx: TacticContext, aim: tuple[float, float], back: float = 0.2) -> tuple[float, float]:
    b = ctx.world.ball
    dx, dy = aim[0] - b.x, aim[1] - b.y
    n = math.hypot(dx, dy) or 1.0
    return b.x - dx / n * back, b.y - dy / n * back


class _KickTactic(Tactic):
    """A ball tactic that ends in a kick: it owns a :class:`KickSkill` per robot."""

    ball = True

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._skill: KickSkill | None = None
        self._skill_robot: int | None = None

    def reset(self) -> None:
        super().reset()
        if self._skill is not None:
            self._skill.reset()

    def skill(self, ctx: TacticContext, robot_id: int) -> KickSkill:
        if self._skill is None or self._skill_robot != robot_id:
            self._skill = KickSkill(ctx.spec(robot_id), ctx.field, ctx.kick)
            self._skill_robot = robot_id
        else:
            follow_kick_config(self._skill, ctx.kick)
        return self._skill

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        return _behind_ball(ctx, (ctx.field.half_length, 0.0))

    def _kick(self, ctx: TacticContext, me: RobotState, aim: tuple[float, float], speed: float, tol=None):
        skill = self.skill(ctx, me.id)
        request = skill(
            ctx.world,
            me,
            aim,
            speed,
            ctx.ball_decel,
            defense_areas=ctx.ball_areas,
            aim_tolerance=tol,
            hold_when_no_room=ctx.strict_areas,
        )
        if skill.status is SkillStatus.SUCCEEDED:
            self.status = TacticStatus.SUCCEEDED
        return request


@register_tactic
class Shoot(_KickTactic):
    """Shoot at the widest open angle of their goal mouth (hysteresis 1°); ``N`` shoots at the centre without
    aiming; ``D k`` deflects: the kick goes to role ``k``'s robot (which receives and redirects it)."""

    name = "shoot"
    params = (
        Param("mode", "choice", "A", ("A", "N", "D", "true", "false"), "A aim (default), N no aim, D deflect"),
        Param("role", "role", None, doc="the deflecting role, with D"),
    )
    doc = "aim at the widest open angle of the goal; kick when aligned"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.mode = {"true": "A", "false": "N"}.get(str(self.mode).lower(), self.mode)
        if self.mode == "D" and self.role is None:
            raise TacticError("tactic 'shoot' with mode D needs the deflecting role: shoot D k")
        self.aim: Aim | None = None

    def reset(self) -> None:
        super().reset()
        self.aim = None

    def aim_point(self, ctx: TacticContext, me: RobotState) -> tuple[tuple[float, float], float]:
        """Where to shoot and the aim tolerance (rad)."""
        f = ctx.field
        if self.mode == "N":
            return (f.half_length, 0.0), 0.08
        if self.mode == "D" and self.role is not None and self.role in ctx.roles:
            mate = ctx.robot(ctx.roles[self.role])
            if mate is not None:
                return (mate.x, mate.y), 0.06
        b = ctx.world.ball
        aim = shot_aim(ctx.world, (b.x, b.y), f, exclude_ours=(me.id,), post_margin=0.03, previous=self.aim)
        self.aim = aim
        if aim.width < _NO_SHOT_WIDTH:
            return (f.half_length, 0.0), 0.08
        # kick within a share of the open interval (its half width is 0.5 * width)
        tol = max(0.02, min(0.12, 0.4 * aim.width))
        return aim.target, tol

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        aim, tol = self.aim_point(ctx, me)
        speed = ctx.kick_max_speed
        if self.mode == "D":  # to the deflector: a firm pass it can redirect, not a full-power shot
            b = ctx.world.ball
            d = math.hypot(aim[0] - b.x, aim[1] - b.y)
            speed = pass_kick_speed(d, DEFLECT_ARRIVE_SPEED, ctx.ball_decel, ctx.kick_max_speed)
        return self._kick(ctx, me, aim, speed, tol)


PASS_ARRIVE_SPEED = 1.0  # m/s at the receiver: well under what its dribbler catches (1.5 m/s)


@register_tactic
class Pass(_KickTactic):
    """Kick the ball to role ``k``'s robot: at the open part of a small target in front of it, at the speed
    that makes the ball arrive at about 1 m/s."""

    name = "pass"
    params = (Param("role", "role", REQUIRED, doc="the receiving role"),)
    doc = "kick to the receiver's predicted position"

    def receiver(self, ctx: TacticContext) -> RobotState | None:
        rid = ctx.roles.get(self.role)
        return None if rid is None else ctx.robot(rid)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        mate = self.receiver(ctx)
        b = ctx.world.ball
        if mate is None:
            self.status = TacticStatus.ABORTED
            return hold(me.x, me.y, math.atan2(b.y - me.y, b.x - me.x), "pass: no receiver")
        # the target: a short segment across the pass line in front of the receiver
        dx, dy = mate.x - b.x, mate.y - b.y
        d = math.hypot(dx, dy) or 1.0
        px, py = -dy / d, dx / d
        front = 0.09
        cx, cy = mate.x - dx / d * front, mate.y - dy / d * front
        half = 0.07
        others = obstacles_from_world(ctx.world, exclude_ours=(me.id, mate.id))
        aim = best_aim((b.x, b.y), (cx - px * half, cy - py * half), (cx + px * half, cy + py * half), others)
        target = aim.target if aim.is_open else (cx, cy)
        speed = pass_kick_speed(max(d - front, 0.0), PASS_ARRIVE_SPEED, ctx.ball_decel, ctx.kick_max_speed)
        tol = max(0.02, min(0.06, 0.5 * aim.width)) if aim.is_open else 0.04
        return self._kick(ctx, me, target, speed, tol)


def _lane_clear(
    ctx: TacticContext, p: tuple[float, float], u: tuple[float, float], length: float, width: float
) -> bool:
    """No opponent's centre within ``width`` of the segment from ``p`` along unit ``u`` for ``length`` m."""
    for r in ctx.world.theirs:
        rx, ry = r.x - p[0], r.y - p[1]
        along = rx * u[0] + ry * u[1]
        if -0.05 < along < length and abs(-rx * u[1] + ry * u[0]) < width:
            return False
    return True


@register_tactic
class Clear(_KickTactic):
    """Kick the ball up-field, away from danger: at the widest open stretch of the far end of the field. A robot
    already coming at the ball up-field (within 0.6 m, its approach within about 66° of +x) clears straight on
    when that way is open at the far end, or when no opponent stands within 0.22 m of the first 0.6 m of it
    (no time spent going round the ball to line up on a better direction). ``clear hurry`` goes straight on
    whenever that way is up-field at all, open or not: for a ball caged by pressing opponents, where lining up
    on an open direction takes longer than they leave."""

    name = "clear"
    params = (
        Param(
            "mode",
            "choice",
            "aim",
            ("aim", "hurry"),
            "aim (default) as above; hurry: straight on whenever that way is within 90° of up-field, open or not",
        ),
    )
    doc = "kick the ball up-field, away from danger"

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        f = ctx.field
        b = ctx.world.ball
        if self.mode == "hurry":
            way = self._straight_on(ctx, me)
            if way is not None:
                return self._kick(ctx, me, (b.x + way[0] * 2.0, b.y + way[1] * 2.0), ctx.kick_max_speed, 0.35)
        x = f.half_length
        edge = f.half_width - 0.15
        others = obstacles_from_world(ctx.world, exclude_ours=(me.id,))
        # already coming at the ball up-field? then clear straight on, where we are heading, if that way is
        # open: no time spent going round the ball to line up on the "best" direction
        dx, dy = b.x - me.x, b.y - me.y
        d = math.hypot(dx, dy)
        if d > 1e-6 and dx / d > 0.4 and d < 0.6:
            reach = (x - b.x) / (dx / d)
            py = max(-edge, min(edge, b.y + dy / d * reach))
            quick = best_aim((b.x, b.y), (x, py - 0.3), (x, py + 0.3), others)
            if quick.is_open and quick.width > math.radians(6):
                return self._kick(ctx, me, quick.target, ctx.kick_max_speed, 0.2)
            if _lane_clear(ctx, (b.x, b.y), (dx / d, dy / d), 0.6, 0.22):
                # the far end is crowded, but nothing stands in the first 0.6 m: away on our line, at once
                return self._kick(ctx, me, (b.x + dx / d * 2.0, b.y + dy / d * 2.0), ctx.kick_max_speed, 0.25)
        aim = best_aim((b.x, b.y), (x, -edge), (x, edge), others, previous=self.aim, hysteresis=math.radians(8))
        self.aim = aim
        target = aim.target if aim.is_open else (x, 0.0)
        return self._kick(ctx, me, target, ctx.kick_max_speed, 0.15)

    @staticmethod
    def _straight_on(ctx: TacticContext, me: RobotState) -> tuple[float, float] | None:
        """``hurry``: the way the ball would go with no time spent lining up — the robot's heading when the
        ball is on its front, else the line from the robot through the ball when it is within 0.6 m — if that
        way is up-field (within 90° of +x); None otherwise."""
        b = ctx.world.ball
        if ball_on_front(me, b.x, b.y, ctx.spec(me.id), slack=0.02):
            ux, uy = math.cos(me.theta), math.sin(me.theta)
        else:
            dx, dy = b.x - me.x, b.y - me.y
            d = math.hypot(dx, dy)
            if not 1e-6 < d < 0.6:
                return None
            ux, uy = dx / d, dy / d
        return (ux, uy) if ux > 0.0 else None

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.aim: Aim | None = None

    def reset(self) -> None:
        super().reset()
        self.aim = None


class _ReceiveTactic(Tactic):
    ball = True

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._skill: ReceiveSkill | None = None
        self.wait: tuple[float, float] | None = None

    def reset(self) -> None:
        super().reset()
        self._skill = None
        self.wait = None

    def skill(self, ctx: TacticContext, me: RobotState) -> ReceiveSkill:
        if self._skill is None or self._skill.spec is not ctx.spec(me.id):
            self._skill = ReceiveSkill(ctx.spec(me.id))
        return self._skill

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        me = ctx.robot(robot_id)
        return None if me is None else (me.x, me.y)


@register_tactic
class ReceivePass(_ReceiveTactic):
    """Wait where the robot is (facing the ball) until the ball comes, then meet it on its path with the
    dribbler on and control it. Succeeds with the ball on the dribbler."""

    name = "receive_pass"
    doc = "intercept and control the ball"

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        if self.wait is None:
            self.wait = (me.x, me.y)
        skill = self.skill(ctx, me)
        request = skill(ctx.world, me, self.wait, ctx.ball_decel, defense_areas=ctx.ball_areas, collect_distance=0.5)
        if skill.status is SkillStatus.SUCCEEDED:
            self.status = TacticStatus.SUCCEEDED
        elif skill.status is SkillStatus.FAILED:
            self.status = TacticStatus.FAILED
        return request

    def cost(self, ctx: TacticContext, robot_id: int) -> float:
        """Time for the ball to come to this robot's place: its distance over a pass speed."""
        me = ctx.robot(robot_id)
        if me is None:
            return math.inf
        b = ctx.world.ball
        return math.hypot(me.x - b.x, me.y - b.y) / 2.0


@register_tactic
class ReceiveDeflection(_KickTactic):
    """Meet the incoming ball on its path, turned to the bisector of the ball's incoming direction and the
    goal, with the kicker armed: the ball is redirected at their goal in one touch."""

    name = "receive_deflection"
    doc = "meet the ball and redirect it at the goal"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.wait: tuple[float, float] | None = None

    def reset(self) -> None:
        super().reset()
        self.wait = None

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        me = ctx.robot(robot_id)
        return None if me is None else (me.x, me.y)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        if self.wait is None:
            self.wait = (me.x, me.y)
        b = ctx.world.ball
        f = ctx.field
        aim = shot_aim(ctx.world, (me.x, me.y), f, exclude_ours=(me.id,), post_margin=0.03)
        gx, gy = aim.target if aim.is_open else (f.half_length, 0.0)
        speed = b.speed
        if speed > 0.3:
            dx, dy = b.vx / speed, b.vy / speed
            mx, my = me.x - b.x, me.y - b.y
            s = mx * dx + my * dy
            if s > 0.0:
                # the kicker replaces the ball's velocity by one along our heading: face the goal, as far as
                # the ball can still reach the front (within MAX_DEFLECTION of straight back at it)
                back = math.atan2(-dy, -dx)
                to_goal = math.atan2(gy - me.y, gx - me.x)
                turn = wrap(to_goal - back)
                turn = max(-MAX_DEFLECTION, min(MAX_DEFLECTION, turn))
                heading = back + turn
                hx, hy = math.cos(heading), math.sin(heading)
                reach = ctx.spec(me.id).radius + 0.0215
                # put the kicker point on the ball's path, next to where it is now
                kx, ky = me.x + hx * reach, me.y + hy * reach
                along = (kx - b.x) * dx + (ky - b.y) * dy
                px, py = b.x + dx * along, b.y + dy * along
                cx, cy = px - hx * reach, py - hy * reach
                kicked = b.vx * math.cos(to_goal) + b.vy * math.sin(to_goal) > 1.0 and s < 0.05
                if kicked:
                    self.status = TacticStatus.SUCCEEDED
                return MotionRequest(
                    MotionTarget(cx, cy, heading, 0.0),
                    kick=ctx.kick_max_speed,
                    avoid_ball=False,
                    direct=math.hypot(cx - me.x, cy - me.y) < 0.3,
                    label="deflect",
                )
            if self.status is TacticStatus.RUNNING and b.vx * (gx - b.x) + b.vy * (gy - b.y) > 0:
                self.status = TacticStatus.SUCCEEDED  # the ball runs toward the goal past us
        if math.hypot(b.x - me.x, b.y - me.y) < 0.5 and speed < 0.3:
            return self._kick(ctx, me, (gx, gy), ctx.kick_max_speed, 0.08)  # a slow ball: just shoot it
        wx, wy = self.wait
        to_ball = math.atan2(b.y - wy, b.x - wx)
        to_goal = math.atan2(gy - wy, gx - wx)
        heading = to_ball + 0.5 * wrap(to_goal - to_ball)
        return MotionRequest(MotionTarget(wx, wy, heading, 0.0), label="wait to deflect")


class _DribbleTactic(Tactic):
    """Carry the ball into a region (the point of it with the best open shot from a few samples)."""

    ball = True
    params = (Param("region", "region", REQUIRED, doc="where to carry the ball"),)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._dribble: DribbleSkill | None = None
        self.point: tuple[float, float] | None = None
        self.arrived = False

    def reset(self) -> None:
        super().reset()
        self._dribble = None
        self.point = None
        self.arrived = False

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        b = ctx.world.ball
        return (b.x, b.y)

    def _carry(self, ctx: TacticContext, me: RobotState) -> MotionRequest | None:
        """The dribbling request, or None once the ball is in the region."""
        region = resolve_region(self.region, ctx)
        if self.point is None or not region.contains(self.point):
            c = region.center if hasattr(region, "center") else region.sample(ctx.rng, 1)[0]
            self.point = (float(c[0]), float(c[1]))
        if self._dribble is None:
            self._dribble = DribbleSkill(ctx.spec(me.id))
        b = ctx.world.ball
        if region.contains((b.x, b.y)) and ball_on_front(me, b.x, b.y, ctx.spec(me.id), slack=0.04):
            self.arrived = True
        if self.arrived:
            return None
        request = self._dribble(ctx.world, me, self.point, tolerance=0.1, defense_areas=ctx.ball_areas)
        if self._dribble.status is SkillStatus.FAILED:
            self.status = TacticStatus.FAILED
        return request


@register_tactic
class DribbleToPass(_DribbleTactic):
    """Carry the ball into the region; then it is ready to pass (succeeds with the ball there)."""

    name = "dribble_to_pass"
    doc = "carry the ball to the region, then it is ready to pass"

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        request = self._carry(ctx, me)
        if request is None:
            self.status = TacticStatus.SUCCEEDED
            return MotionRequest(MotionTarget(me.x, me.y, me.theta), dribble=True, avoid_ball=False, label="ready")
        return request


@register_tactic
class DribbleToShoot(_DribbleTactic):
    """Carry the ball into the region, then shoot (succeeds when the shot is kicked)."""

    name = "dribble_to_shoot"
    doc = "carry the ball to the region, then shoot"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.shoot = Shoot()
        self.kicked = False

    def reset(self) -> None:
        super().reset()
        self.shoot = Shoot()
        self.kicked = False

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        request = None if self.arrived else self._carry(ctx, me)
        if request is not None:
            return request
        b = ctx.world.ball
        spec = ctx.spec(me.id)
        if b.speed > 1.0 and self.kicked:
            self.status = TacticStatus.SUCCEEDED
        if ball_on_front(me, b.x, b.y, spec, slack=0.04) and not self.kicked:
            # the ball is on the dribbler: turn with it to the aim, then kick
            aim, tol = self.shoot.aim_point(ctx, me)
            heading = math.atan2(aim[1] - b.y, aim[0] - b.x)
            err = abs(wrap(heading - me.theta))
            kick = ctx.kick_max_speed if err < tol else 0.0
            if kick:
                self.kicked = True
            return MotionRequest(
                MotionTarget(me.x, me.y, heading, 0.0),
                kick=kick,
                dribble=True,
                avoid_ball=False,
                direct=True,
                max_accel=1.2,
                label="turn with the ball and shoot",
            )
        request = self.shoot._tick(ctx, me)
        if self.shoot.status is TacticStatus.SUCCEEDED:
            self.status = TacticStatus.SUCCEEDED
        return request


def _ball_holder(ctx: TacticContext, within: float = 0.2) -> RobotState | None:
    b = ctx.world.ball
    best, best_d = None, within
    for r in ctx.world.theirs:
        d = math.hypot(r.x - b.x, r.y - b.y)
        if d < best_d:
            best, best_d = r, d
    return best


@register_tactic
class Steal(Tactic):
    """Take the ball from an opponent: come at the ball from our side (between it and our goal, or from
    ``coord``'s side), dribbler on, push in to knock it off their dribbler, then pull it away. Succeeds with
    the ball on our dribbler and no opponent at it."""

    name = "steal"
    ball = True
    params = (Param("coord", "point", None, doc="approach side (default: from our goal)"),)
    doc = "take the ball from an opponent"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.held = 0
        self.pull_from: tuple[float, float] | None = None

    def reset(self) -> None:
        super().reset()
        self.held = 0
        self.pull_from = None

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        b = ctx.world.ball
        return (b.x, b.y)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        b = ctx.world.ball
        spec = ctx.spec(me.id)
        f = ctx.field
        side = resolve_point(self.coord, ctx) if self.coord is not None else (-f.half_length, 0.0)
        holder = _ball_holder(ctx, 0.16)
        have = ball_on_front(me, b.x, b.y, spec, slack=0.04)
        if have and holder is None:
            self.held += 1
            if self.held >= 6:
                self.status = TacticStatus.SUCCEEDED
        elif not have:
            self.held = 0
        heading = math.atan2(b.y - me.y, b.x - me.x)
        if have:
            # pull the ball back toward our side with the dribbler, turning away from the opponent
            dx, dy = side[0] - b.x, side[1] - b.y
            d = math.hypot(dx, dy) or 1.0
            tx, ty = me.x + dx / d * 0.3, me.y + dy / d * 0.3
            return MotionRequest(
                MotionTarget(tx, ty, heading, 0.0),
                dribble=True,
                avoid_ball=False,
                avoid_robots=False,
                max_speed=0.6,
                max_accel=1.2,
                defense_areas=ctx.ball_areas,
                label="pull away",
            )
        # approach: the point on the ball's side toward `side`, then drive onto the ball
        if holder is not None:
            ax, ay = b.x - holder.x, b.y - holder.y  # their dribbler faces the ball: come at its front
            n = math.hypot(ax, ay) or 1.0
            ux, uy = ax / n, ay / n
        else:
            ux, uy = side[0] - b.x, side[1] - b.y
            n = math.hypot(ux, uy) or 1.0
            ux, uy = ux / n, uy / n
        contact = spec.radius + 0.0215
        dist = math.hypot(b.x - me.x, b.y - me.y)
        approach = math.atan2(-uy, -ux)
        if dist < 0.45:
            # close: drive at the (moving) ball, facing it, from wherever we are (a diffbot cannot strafe
            # round to the ideal side, and a push from any side knocks it off their dribbler)
            lead = min(dist / 0.8, 0.4)
            px, py = b.x + b.vx * lead, b.y + b.vy * lead
            at = math.atan2(py - me.y, px - me.x)
            tx, ty = px - math.cos(at) * (contact - 0.02), py - math.sin(at) * (contact - 0.02)
            return MotionRequest(
                MotionTarget(tx, ty, at, 0.0),
                dribble=True,
                avoid_ball=False,
                avoid_robots=False,
                direct=True,
                max_speed=0.8,
                defense_areas=ctx.ball_areas,
                label="steal: push in",
            )
        tx, ty = b.x + ux * (contact + 0.12), b.y + uy * (contact + 0.12)
        return MotionRequest(
            MotionTarget(tx, ty, approach, 0.0), dribble=True, defense_areas=ctx.ball_areas, label="steal: approach"
        )


@register_tactic
class ActiveDef(Tactic):
    """The defender that goes to the ball: steal it when an opponent has it, else clear it (toward ``coord``
    when given; in our half straight away from our goal centre, up-field otherwise).

    The clear in our half goes along the line from our goal centre through the ball, not
    at the widest open stretch of the far end: that stretch jumps as robots move, and the lining-up point
    jumped round the ball with it — a robot 0.3 m from a still ball took 1.2 s to line up in one trial against
    the ``scripted`` team, and the attacker scored first. In the defend scenario (the ball in our half, the
    ``scripted`` team, 60 trials of 8 s, run one after another with one team) 14 goals against with it, 16
    without."""

    name = "active_def"
    ball = True
    params = (Param("coord", "point", None, doc="where to clear toward (default: up-field)"),)
    doc = "the defender that goes to the ball"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.steal = Steal()
        self.clear = Clear()
        self.mode = "clear"

    def reset(self) -> None:
        super().reset()
        self.steal.reset()
        self.clear.reset()
        self.mode = "clear"

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        b = ctx.world.ball
        return (b.x, b.y)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        holder = _ball_holder(ctx, 0.24 if self.mode == "steal" else 0.16)  # hysteresis: no flicker
        mode = "steal" if holder is not None and self.mode != "steal_done" else "clear"
        if mode != self.mode:
            (self.steal if mode == "steal" else self.clear).reset()
            self.mode = mode
        if mode == "steal":
            request = self.steal._tick(ctx, me)
            if self.steal.status is TacticStatus.SUCCEEDED:
                self.mode = "clear"
            return request
        b = ctx.world.ball
        if self.coord is not None:
            target = resolve_point(self.coord, ctx)
            request = self.clear._kick(ctx, me, target, ctx.kick_max_speed, 0.15)
        elif b.x < 0.0:
            # in our half: straight away from our goal centre, a direction that moves only with the ball (the
            # widest opening up-field jumps as robots move, and the lining-up point with it)
            gx = -ctx.field.half_length
            dx, dy = b.x - gx, b.y
            n = math.hypot(dx, dy) or 1.0
            request = self.clear._kick(ctx, me, (b.x + dx / n * 2.0, b.y + dy / n * 2.0), ctx.kick_max_speed, 0.25)
        else:
            request = self.clear._tick(ctx, me)
        if self.clear.status is TacticStatus.SUCCEEDED:
            self.status = TacticStatus.SUCCEEDED
        return request
