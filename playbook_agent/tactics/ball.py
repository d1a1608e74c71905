"""Ball tactics (table 2): shoot, pass, receive pass, receive deflection, clear, steal, active def, dribble to
pass, dribble to shoot."""

from __future__ import annotations

import math

from playbook_agent.evaluation import Aim, shot_aim
from playbook_agent.skills import KickSkill, MotionRequest, SkillStatus
from playbook_agent.tactics.base import REQUIRED, Param, Tactic, TacticContext, TacticStatus, register_tactic
from playbook_agent.world import RobotState

__all__ = ["Shoot"]

_NO_SHOT_WIDTH = math.radians(1.5)  # an open interval narrower than this is no shot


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
            self._skill = KickSkill(ctx.spec(robot_id), ctx.field)
            self._skill_robot = robot_id
        return self._skill

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        return _behind_ball(ctx, (ctx.field.half_length, 0.0))

    def _kick(self, ctx: TacticContext, me: RobotState, aim: tuple[float, float], speed: float, tol=None):
        skill = self.skill(ctx, me.id)
        request = skill(ctx.world, me, aim, speed, ctx.ball_decel, aim_tolerance=tol)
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
            from playbook_agent.tactics.base import TacticError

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
        # kick within a share of the open interval's half width
        d = math.hypot(aim.target[0] - b.x, aim.target[1] - b.y)
        tol = max(0.02, min(0.12, 0.4 * aim.width))
        del d
        return aim.target, tol

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        aim, tol = self.aim_point(ctx, me)
        return self._kick(ctx, me, aim, ctx.kick_max_speed, tol)


REQUIRED_ = REQUIRED  # re-exported for the tactic modules written against this one
