"""Opponent roles (SPEC §11): which opponent robot ``mark k`` and ``screen k`` mean in the current frame.

A play declares its opponent roles with ``OROLE <k> <name>`` (``ctx.opponent_roles``: role number → name).
A role number a play does not declare falls back to :data:`DEFAULT_OPPONENT_ROLES` (``1 best_shot``,
``2 closest_to_ball``, ``3 most_downfield``, ``4 closest_to_shot``, ``5 best_pass``, ``6 most_upfield``,
``7 goalie``; higher numbers repeat the field roles from ``closest_to_ball``), so the tactics work outside
plays too.

Role names (team frame: our goal at −x; every role but ``goalie`` leaves their goalie out when it is known):

* ``best_shot`` — the widest open shot at *our* goal mouth from the opponent's position (the open-angle
  sweep; their other robots and our goalie block, our field robots do not); ties go to the one nearer our
  goal. Our field robots are left out because they are the response: counting them, a marked opponent's shot
  closes, the role jumps to an unmarked one, the marker follows, and the role jumps back (measured against
  ``scripted``: the role flipped between two opponents every 0.6–1 s and two markers swapped across the field).
* ``most_downfield`` — the smallest x (deepest in our half); ``most_upfield`` — the largest x.
* ``closest_to_ball`` — the smallest distance to the ball.
* ``closest_to_shot`` — the smallest distance to the segment from the ball to our goal centre.
* ``best_pass`` — the best pass from the ball (:func:`~playbook_agent.evaluation.pass_evaluation`: our robots
  intercept, their others block), the opponent nearest the ball (the passer) left out; ties go to the one
  nearer our goal.
* ``goalie`` — ``ctx.their_goalie_id`` when it is tracked, else the opponent nearest their goal centre.

:func:`resolve_opponent_roles` resolves the roles a play declares in number order, each one leaving out the
robots the lower-numbered roles took (two markers of declared roles do not mark the same opponent; an
undeclared role number resolves on its own); it is memoised per frame in ``ctx.cache``.
A robot counts while it is tracked and was seen within :data:`PRESENT_AGE` s.

With the opponent model (``ctx.opponent``, once it has its data) the field roles leave out the robots it found
holding a post — a static spot or a circle round their goal — while they are at it
(:func:`harmless_opponents`): marking a robot that never leaves its spot wastes a defender, so the markers go
to the robots that attack instead, two on one when nobody else is left. ``screen`` keeps them (screening a robot
that blocks our shot is the point of it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection

from playbook_agent.evaluation import our_goal_threat, pass_evaluation
from playbook_agent.tactics.base import TacticContext, TacticError
from playbook_agent.world import RobotState

__all__ = [
    "DEFAULT_OPPONENT_ROLES",
    "OPPONENT_ROLE_NAMES",
    "PRESENT_AGE",
    "check_opponent_role",
    "default_opponent_role",
    "distance_to_segment",
    "harmless_opponents",
    "opponent_for_role",
    "opponent_role_name",
    "present_opponents",
    "resolve_opponent_role",
    "resolve_opponent_roles",
]

OPPONENT_ROLE_NAMES: tuple[str, ...] = (
    "best_shot",
    "most_downfield",
    "most_upfield",
    "closest_to_ball",
    "closest_to_shot",
    "best_pass",
    "goalie",
)
"""The valid opponent-role names (SPEC §11)."""

DEFAULT_OPPONENT_ROLES: dict[int, str] = {
    1: "best_shot",
    2: "closest_to_ball",
    3: "most_downfield",
    4: "closest_to_shot",
    5: "best_pass",
    6: "most_upfield",
    7: "goalie",
}
"""Role number → name for numbers a play does not declare with ``OROLE``."""

PRESENT_AGE: float = 0.5
"""An opponent whose last detection is older than this (s) is treated as gone."""

HARMLESS_SPOT_M: float = 0.25
"""How near its static spot or its circle a robot the model found holding a post counts as at it (m)."""

_PASSER_DISTANCE = 0.25  # an opponent this near the ball is the passer, not a receiver (m)


def check_opponent_role(name: str) -> str:
    """The canonical role name (case, spaces and hyphens do not matter), or a :class:`TacticError` listing the
    valid ones."""
    key = "_".join(str(name).strip().lower().replace("-", " ").replace("_", " ").split())
    if key not in OPPONENT_ROLE_NAMES:
        raise TacticError(f"unknown opponent role {name!r}; valid opponent roles: {', '.join(OPPONENT_ROLE_NAMES)}")
    return key


def default_opponent_role(k: int) -> str:
    """The default name of opponent role number ``k`` (>= 1)."""
    if k in DEFAULT_OPPONENT_ROLES:
        return DEFAULT_OPPONENT_ROLES[k]
    field_roles = ("closest_to_ball", "most_downfield", "closest_to_shot", "best_pass", "most_upfield")
    return field_roles[(k - 1) % len(field_roles)]


def opponent_role_name(ctx: TacticContext, k: int) -> str:
    """The name of opponent role ``k`` in this context: the play's ``OROLE`` or the default."""
    if k in ctx.opponent_roles:
        return check_opponent_role(ctx.opponent_roles[k])
    return default_opponent_role(k)


def present_opponents(ctx: TacticContext) -> list[RobotState]:
    """The opponents that are tracked and seen recently."""
    return [r for r in ctx.world.theirs if r.visible or r.age <= PRESENT_AGE]


def distance_to_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the point p to the segment a–b (m)."""
    sx, sy = bx - ax, by - ay
    n2 = sx * sx + sy * sy
    t = 0.0 if n2 <= 0.0 else max(0.0, min(1.0, ((px - ax) * sx + (py - ay) * sy) / n2))
    return math.hypot(px - ax - t * sx, py - ay - t * sy)


def _shot_width(ctx: TacticContext, r: RobotState) -> float:
    """The open width of ``r``'s shot at our goal, our field robots left out (only our goalie blocks); once per
    frame and robot (the roles of a play ask again for the robots a lower role left)."""
    key = ("opponent_shot_width", r.id)
    width = ctx.cache.get(key)
    if width is None:
        field_ids = ctx.memo(("our_field_ids",), lambda: tuple(o.id for o in ctx.world.ours if o.id != ctx.goalie_id))
        aim = our_goal_threat(ctx.world, (r.x, r.y), ctx.field, exclude_ours=field_ids, exclude_theirs=(r.id,))
        width = ctx.cache[key] = aim.width
    return width


def _pass_score(ctx: TacticContext, r: RobotState, candidates: list[RobotState]) -> float:
    b = ctx.world.ball
    ours = [(o.x, o.y) for o in ctx.world.ours]
    mates = [(o.x, o.y) for o in candidates if o.id != r.id]
    try:
        ev = pass_evaluation(
            (b.x, b.y),
            (r.x, r.y),
            ours,
            mates,
            max_kick_speed=ctx.kick_max_speed,
            decel=ctx.ball_decel,
            opponent_speed=ctx.opponent_speed,
            opponent_accel=ctx.opponent_accel,
        )
    except ValueError:
        return 0.0
    return ev.score


def resolve_opponent_role(
    ctx: TacticContext, name: str, exclude: Collection[int] = (), threats_only: bool = False
) -> RobotState | None:
    """The opponent filling role ``name`` this frame, leaving out the ids in ``exclude`` (None: nobody);
    ``threats_only`` leaves out the :func:`harmless_opponents` too.

    Raises:
        TacticError: for an unknown role name (the message lists the valid ones).
    """
    name = check_opponent_role(name)
    f = ctx.field
    everyone = [r for r in present_opponents(ctx) if r.id not in exclude]
    if name == "goalie":
        if ctx.their_goalie_id is not None:
            for r in everyone:
                if r.id == ctx.their_goalie_id:
                    return r
        return min(everyone, key=lambda r: math.hypot(r.x - f.half_length, r.y), default=None)
    candidates = [r for r in everyone if r.id != ctx.their_goalie_id]
    harmless = harmless_opponents(ctx) if threats_only else frozenset()
    if harmless:
        threats = [r for r in candidates if r.id not in harmless]
        if not threats:  # only robots at their posts are left: double up on a threat a lower role took
            threats = [r for r in present_opponents(ctx) if r.id != ctx.their_goalie_id and r.id not in harmless]
        candidates = threats
    if not candidates:
        return None
    b = ctx.world.ball
    gx = -f.half_length
    key: Callable[[RobotState], float | tuple[float, float]]
    if name == "most_downfield":
        key = lambda r: r.x  # noqa: E731
    elif name == "most_upfield":
        key = lambda r: -r.x  # noqa: E731
    elif name == "closest_to_ball":
        key = lambda r: math.hypot(r.x - b.x, r.y - b.y)  # noqa: E731
    elif name == "closest_to_shot":
        key = lambda r: distance_to_segment(r.x, r.y, b.x, b.y, gx, 0.0)  # noqa: E731
    elif name == "best_shot":
        key = lambda r: (-round(_shot_width(ctx, r), 6), math.hypot(r.x - gx, r.y))  # noqa: E731
    else:  # best_pass
        passer = min(candidates, key=lambda r: math.hypot(r.x - b.x, r.y - b.y))
        receivers = [r for r in candidates if r.id != passer.id and math.hypot(r.x - b.x, r.y - b.y) > _PASSER_DISTANCE]
        if not receivers:
            return None
        key = lambda r: (-round(_pass_score(ctx, r, candidates), 6), math.hypot(r.x - gx, r.y))  # noqa: E731
        candidates = receivers
    return min(candidates, key=key)


def harmless_opponents(ctx: TacticContext) -> frozenset[int]:
    """Opponents the opponent model says hold their posts and that are at them now (memoised per frame): a
    robot that holds a static spot (within :data:`HARMLESS_SPOT_M` of it), or a circle defender round their
    goal (within :data:`HARMLESS_SPOT_M` of its circle). Empty without a model or before the model has its
    ``min_seconds`` of data. With ``threats_only`` (``mark``) the field roles leave these robots out; when
    nobody else is left, a role may take a robot a lower role took."""
    summary = ctx.opponent
    if summary is None or summary.observed_seconds < summary.min_seconds:
        return frozenset()
    key = ("harmless_opponents",)
    cached = ctx.cache.get(key)
    if cached is not None:
        return cached
    by_id = {r.id: r for r in present_opponents(ctx)}
    gx = ctx.field.half_length  # their goal centre, team frame
    out = set()
    for role in summary.roles.roles:
        r = by_id.get(role.robot_id)
        if r is None:
            continue
        if role.role == "static" and role.centre is not None:
            if math.hypot(r.x - role.centre[0], r.y - role.centre[1]) <= HARMLESS_SPOT_M:
                out.add(r.id)
        elif role.role == "circle" and role.radius is not None:
            if abs(math.hypot(r.x - gx, r.y) - role.radius) <= HARMLESS_SPOT_M:
                out.add(r.id)
    result = frozenset(out)
    ctx.cache[key] = result
    return result


def resolve_opponent_roles(
    ctx: TacticContext, k: int | None = None, threats_only: bool = False
) -> dict[int, RobotState | None]:
    """The play's opponent roles this frame (the numbers of ``ctx.opponent_roles``, plus ``k`` when given),
    resolved in number order, each leaving out the robots taken by lower numbers of that set; memoised per
    frame in ``ctx.cache``. Role numbers that are neither declared nor ``k`` take nobody (two undeclared
    roles may name the same robot)."""
    numbers = tuple(sorted(set(ctx.opponent_roles) | ({k} if k is not None else set())))
    key = ("opponent_roles", numbers, threats_only)
    cached = ctx.cache.get(key)
    if cached is not None:
        return cached
    taken: list[int] = []
    out: dict[int, RobotState | None] = {}
    for j in numbers:
        r = resolve_opponent_role(ctx, opponent_role_name(ctx, j), exclude=taken, threats_only=threats_only)
        out[j] = r
        if r is not None:
            taken.append(r.id)
    ctx.cache[key] = out
    return out


def opponent_for_role(ctx: TacticContext, k: int, threats_only: bool = False) -> RobotState | None:
    """The opponent of role number ``k`` this frame (see :func:`resolve_opponent_roles`), or None."""
    return resolve_opponent_roles(ctx, k, threats_only).get(k)
