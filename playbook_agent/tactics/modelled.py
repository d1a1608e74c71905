"""Tactics whose target comes from the opponent model (SPEC §15, issue 7): a spot the opponents hold, the lane
they use most in our half, the side their attacks come from.

Each reads ``ctx.opponent`` (an :class:`~playbook_agent.opponent_model.OpponentSummary`, set by a
:class:`~playbook_agent.team.PlaybookTeam` built with ``opponent_model=True``). Without a model, or before it
is confident (``opp_model_ready``), each falls back to the same idea from the current frame alone, so a play
using them still does something sensible — and the difference the model makes is measurable:

* ``disrupt_static d`` — stand ``d`` m from the opponent's static position nearest their goal (the one that
  holds a spot longest there, e.g. a circle or wall defender), toward the ball: between it and the ball, where
  it would block a pass or a shot from. Fallback: their field robot nearest their goal now.
* ``block_lane`` — stand on the busiest cell of the opponents' movement lanes in our half, facing the ball
  (the model's ``lane_our_half``). Fallback: between the ball and our goal, 1 m out.
* ``shoot_past_statics reach`` — shoot; but when robots standing on the model's static spots close the shot
  from the ball (it is narrower than 4° and opens by 3° or more without them), first carry the ball up to
  ``reach`` m to the point where those robots — which hold their spots rather than follow the ball — leave the
  widest shot, then shoot (at most 2.5 s of carrying). Against circle defenders on their circles the
  candidates are scored with each defender moved to the candidate's bearing on its circle (within the bearings
  the model saw it take) and their goalie where the model's fit puts it, and a carry must not run into a
  defender that follows it: the open shots are past the end of a defender's bearings. Fallback: ``shoot A``.
* ``guard_attack_side`` — hold a defensive spot on the side (our team frame) their attacks come from, toward
  the ball: with the model on their lane, 0.75 m in front of our goal line at the mean y of their ball in our
  half (kept 0.3–0.8 of the half-width out on that side), where a wing attack carries the ball to; without
  it 0.9 m out at 0.45 of the half-width on the ball's side.
"""

from __future__ import annotations

import math
from typing import Any

from playbook_agent.evaluation import shot_aim
from playbook_agent.skills import DribbleSkill, MotionRequest, SkillStatus
from playbook_agent.tactics.ball import Shoot
from playbook_agent.tactics.base import Param, TacticContext, TacticError, register_tactic
from playbook_agent.tactics.defense import _DefenseTactic, defend_point_spot
from playbook_agent.world import RobotState

__all__ = ["DisruptStatic", "BlockLane", "GuardAttackSide", "ShootPastStatics", "model_ready"]

Point = tuple[float, float]


def model_ready(ctx: TacticContext) -> Any:
    """The opponent summary when the model is confident, else None."""
    summary = getattr(ctx, "opponent", None)
    if summary is None or summary.observed_seconds < summary.min_seconds:
        return None
    return summary


def _toward(a: Point, b: Point, d: float) -> Point:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return a
    d = min(d, n)
    return a[0] + dx / n * d, a[1] + dy / n * d


@register_tactic
class DisruptStatic(_DefenseTactic):
    """Stand between the opponents' static position nearest their goal and the ball (see the module docstring)."""

    name = "disrupt_static"
    params = (Param("d", "number", 0.25, doc="distance from the static spot toward the ball (m)"),)
    doc = "stand d m from the opponents' static spot nearest their goal, toward the ball (opponent model)"

    def target(self, ctx: TacticContext) -> Point | None:
        """The static spot (team frame), from the model or, without one, the frame."""
        f = ctx.field
        goal = (f.half_length, 0.0)
        summary = model_ready(ctx)
        if summary is not None:
            spots = [
                s for s in summary.statics if s.robot_id != ctx.their_goalie_id and s.x > 0.0 and s.fraction >= 0.3
            ]
            if spots:
                s = min(spots, key=lambda s: math.hypot(s.x - goal[0], s.y - goal[1]) - 0.5 * s.fraction)
                return s.x, s.y
        theirs = [r for r in ctx.world.theirs if r.id != ctx.their_goalie_id and r.x > 0.0]
        if not theirs:
            return None
        r = min(theirs, key=lambda r: math.hypot(r.x - goal[0], r.y - goal[1]))
        return r.x, r.y

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        t = self.target(ctx)
        if t is None:
            self.reason = "no opponent in their half"
            return None
        b = ctx.world.ball
        self.reason = ""
        return _toward(t, (b.x, b.y), self.d)


@register_tactic
class BlockLane(_DefenseTactic):
    """Stand on the busiest opponent lane in our half (see the module docstring)."""

    name = "block_lane"
    params = ()
    doc = "stand on the busiest cell of the opponents' movement lanes in our half (opponent model)"

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        summary = model_ready(ctx)
        if summary is not None and summary.lane_our_half is not None:
            x, y, _ = summary.lane_our_half
            return x, y
        b = ctx.world.ball
        f = ctx.field
        return defend_point_spot((-f.half_length, 0.0), (b.x, b.y), 1.0, 1.0, 0.0)


@register_tactic
class GuardAttackSide(_DefenseTactic):
    """Defend the side of our half the opponents attack from (see the module docstring)."""

    name = "guard_attack_side"
    params = (Param("r", "number", 0.25, doc="how far from the guard spot toward the ball it may step (m)"),)
    doc = "hold a spot on their attack lane in front of our goal, on their attack side (opponent model)"

    def side(self, ctx: TacticContext) -> float:
        """+1 (our left, y > 0), −1 (right) or 0 (centre)."""
        summary = model_ready(ctx)
        if summary is not None and summary.attacks.seconds >= 1.0:
            return {"left": 1.0, "right": -1.0, "centre": 0.0}.get(summary.attacks.side, 0.0)
        b = ctx.world.ball
        return 1.0 if b.y > 0.1 else -1.0 if b.y < -0.1 else 0.0

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        f = ctx.field
        side = self.side(ctx)
        c = (-f.half_length + 0.9, side * 0.45 * f.half_width)
        summary = model_ready(ctx)
        if summary is not None and side != 0.0 and math.isfinite(summary.attacks.mean_y):
            # on their lane: the mean y of their ball in our half, kept on the attack side
            y = side * min(max(side * summary.attacks.mean_y, 0.3 * f.half_width), 0.8 * f.half_width)
            c = (-f.half_length + 0.75, y)
        b = ctx.world.ball
        return defend_point_spot(c, (b.x, b.y), 0.0, self.r, 0.14)


_OPEN_ENOUGH = math.radians(4.0)  # a shot this open is taken at once
_CARRY_GAIN = math.radians(3.0)  # a carry must open the shot by this much to be worth it
_CARRY_SECONDS = 2.5  # then shoot from wherever the ball is
_HELD = 0.15  # a robot this close to a static spot is holding it (m)
_DIRECTIONS = tuple((math.cos(a), math.sin(a)) for a in (k * math.pi / 6 for k in range(12)))


def _held_statics(ctx: TacticContext, summary: Any, skip: set[int] | frozenset[int] = frozenset()) -> list[Point]:
    """Where their robots that stand within 0.15 m of one of the model's static spots (held for 30 % of the
    time or more) are now, leaving out the ids in ``skip``."""
    spots = [(s.x, s.y) for s in summary.statics if s.fraction >= 0.3]
    return [
        (r.x, r.y)
        for r in ctx.world.theirs
        if r.id not in skip and any(math.hypot(r.x - sx, r.y - sy) < _HELD for sx, sy in spots)
    ]


def _circles_on_post(ctx: TacticContext, summary: Any) -> list[tuple[int, float, tuple[float, float] | None]]:
    """(id, radius, bearings) of the model's circle defenders that are on their circle now (within 0.15 m)."""
    by_id = {r.id: r for r in ctx.world.theirs}
    gx = ctx.field.half_length
    out = []
    for role in summary.roles.roles:
        r = by_id.get(role.robot_id)
        if role.role != "circle" or role.radius is None or r is None:
            continue
        if abs(math.hypot(gx - r.x, r.y) - role.radius) <= _HELD:
            out.append((role.robot_id, role.radius, role.bearings))
    return out


def _on_circle(f: Any, radius: float, bearings: tuple[float, float] | None, p: Point) -> Point:
    """Where a circle defender of ``radius`` stands for a ball at ``p``: at the ball's bearing from their goal
    centre, kept within ``bearings``."""
    gx = f.half_length
    phi = math.atan2(p[1], gx - p[0])
    if bearings is not None:
        phi = min(max(phi, bearings[0]), bearings[1])
    return gx - radius * math.cos(phi), radius * math.sin(phi)


def _path_clear(f: Any, circles: list[Any], a: Point, p: Point) -> bool:
    """Whether a ball carried from ``a`` to ``p`` keeps 0.22 m from every circle defender following it, on the
    way and there."""
    for s in (0.25, 0.5, 0.75, 1.0):
        q = (a[0] + (p[0] - a[0]) * s, a[1] + (p[1] - a[1]) * s)
        for _, radius, bearings in circles:
            c = _on_circle(f, radius, bearings, q)
            if math.hypot(q[0] - c[0], q[1] - c[1]) < 0.22:
                return False
    return True


def _goalie_on_post(ctx: TacticContext, summary: Any):
    """Their goalie's place for a ball at p, from the model's fit of its y on the ball's y (at its x now; the
    fit's y kept inside the posts), or None without a seen goalie or a fit."""
    g = summary.goalie
    if g is None or g.robot_id is None or not (math.isfinite(g.gain) and math.isfinite(g.offset)):
        return None
    me = next((r for r in ctx.world.theirs if r.id == g.robot_id), None)
    if me is None:
        return None
    reach = ctx.field.goal_width / 2

    def place(p: Point) -> Point:
        return me.x, min(max(g.gain * p[1] + g.offset, -reach), reach)

    return place


@register_tactic
class ShootPastStatics(Shoot):
    """``shoot A``, but a shot closed by robots that hold static spots is first carried to where they leave it
    open (see the module docstring)."""

    name = "shoot_past_statics"
    params = (Param("reach", "number", 0.5, doc="farthest the ball is carried before the shot (m)"),)
    doc = (
        "shoot; when robots holding the opponent model's static spots close the shot, first carry the ball to "
        "where they leave it open (opponent model; without it, shoot A)"
    )
    mode = "A"  # Shoot's parameters, fixed: aim at the widest open angle
    role = None

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if not 0.0 < self.reach <= 2.0:
            raise TacticError(
                "tactic 'shoot_past_statics' parameter 'reach' expects 0 < reach <= 2000 mm, "
                f"got {self.reach * 1000:g} mm"
            )
        self._reset_carry()

    def _reset_carry(self) -> None:
        self.carry_to: tuple[float, float] | None = None
        self.carry_since = 0.0
        self.decided = False
        self._dribble: DribbleSkill | None = None

    def reset(self) -> None:
        super().reset()
        self._reset_carry()

    def carry_point(self, ctx: TacticContext, me: RobotState) -> tuple[float, float] | None:
        """Where to carry the ball before shooting, or None to shoot from where it is."""
        summary = model_ready(ctx)
        if summary is None:
            return None
        theirs = [(r.x, r.y) for r in ctx.world.theirs]
        circles = _circles_on_post(ctx, summary)
        if circles:
            return self._past_circles(ctx, summary, theirs, circles)
        held = _held_statics(ctx, summary)
        if not held:
            return None
        f = ctx.field
        b = ctx.world.ball
        free = [p for p in theirs if p not in held]
        now = shot_aim(theirs, (b.x, b.y), f, post_margin=0.03).width
        if now >= _OPEN_ENOUGH or shot_aim(free, (b.x, b.y), f, post_margin=0.03).width < now + _CARRY_GAIN:
            return None  # open already, or not the statics that close it
        best, best_score = None, now + _CARRY_GAIN
        for r, (x, y) in self._candidates(ctx, theirs):
            score = shot_aim(held, (x, y), f, post_margin=0.03).width - math.radians(1.0) * r
            if score > best_score:
                best, best_score = (x, y), score
        return best

    def _candidates(self, ctx: TacticContext, theirs: list[Point]):
        """(distance, point) of the carry candidates: 12 directions × 0.25 m, 0.4 m and ``reach`` from the ball,
        in the field, out of their defense area, at most 0.15 m back, 0.25 m clear of their robots."""
        f = ctx.field
        b = ctx.world.ball
        hx, hy = f.half_length - 0.2, f.half_width - 0.2
        ax, ay = f.half_length - f.defense_depth - 0.15, f.defense_width / 2 + 0.15
        for r in (0.25, 0.4, self.reach):
            for ux, uy in _DIRECTIONS:
                x, y = b.x + ux * r, b.y + uy * r
                if abs(x) > hx or abs(y) > hy or (x > ax and abs(y) < ay) or x < b.x - 0.15:
                    continue
                if any(math.hypot(x - p[0], y - p[1]) < 0.25 for p in theirs):
                    continue
                yield r, (x, y)

    def _past_circles(self, ctx: TacticContext, summary: Any, theirs: list[Point], circles: list[Any]) -> Point | None:
        """The carry point against circle defenders: where the robots on their posts — each circle defender on
        its circle at the ball's bearing from their goal centre (within the bearings the model saw it take),
        their goalie where the model's fit of its y on the ball's puts it, the robots on static spots where
        they stand — would leave the widest shot; None when no candidate opens the shot by 3° or more. The
        carry must not run into a circle defender on the way (one that follows the ball stands on the path to
        a point nearer their goal at the same bearing: only past the end of its bearings is there a way in)."""
        f = ctx.field
        b = ctx.world.ball
        now = shot_aim(theirs, (b.x, b.y), f, post_margin=0.03).width
        if now >= _OPEN_ENOUGH:
            return None
        fixed = _held_statics(ctx, summary, skip={rid for rid, _, _ in circles})
        goalie = _goalie_on_post(ctx, summary)

        def posts(p: Point) -> list[Point]:
            out = [_on_circle(f, radius, bearings, p) for _, radius, bearings in circles] + fixed
            if goalie is not None:
                out.append(goalie(p))
            return out

        best, best_score = None, now + _CARRY_GAIN
        for r, (x, y) in self._candidates(ctx, theirs):
            if not _path_clear(f, circles, (b.x, b.y), (x, y)):
                continue
            score = shot_aim(posts((x, y)), (x, y), f, post_margin=0.03).width - math.radians(1.0) * r
            if score > best_score:
                best, best_score = (x, y), score
        return best

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        b = ctx.world.ball
        if not self.decided and b.speed < 1.0 and math.hypot(b.x - me.x, b.y - me.y) < 0.3:
            self.decided = True
            self.carry_to = self.carry_point(ctx, me)
            self.carry_since = ctx.time
        if self.carry_to is not None:
            cx, cy = self.carry_to
            if math.hypot(b.x - cx, b.y - cy) < 0.12 or ctx.time - self.carry_since > _CARRY_SECONDS:
                self.carry_to = None
            else:
                if self._dribble is None:
                    self._dribble = DribbleSkill(ctx.spec(me.id))
                request = self._dribble(ctx.world, me, self.carry_to, tolerance=0.1, defense_areas=ctx.ball_areas)
                if self._dribble.status is not SkillStatus.FAILED:
                    return request
                self.carry_to = None
        return super()._tick(ctx, me)
