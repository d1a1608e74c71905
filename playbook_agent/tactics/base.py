"""Tactics: the single-robot behaviours plays are made of (paper §3.1, table 2; SPEC §11).

A tactic is an object with parameters, created by name through the registry (:func:`make_tactic`, the names
of the play language: spaces, hyphens and underscores are the same). Each frame the executor calls
:meth:`Tactic.tick` with the frame's :class:`TacticContext` and the robot it is assigned to; the tactic
returns a :class:`~playbook_agent.skills.MotionRequest` and updates its :attr:`Tactic.status`. Before
assigning roles the executor asks :meth:`Tactic.cost` for every candidate robot: the estimated time the robot
needs to do the tactic's job (seconds; lower is better).

Statuses (SPEC §12 names): ``running``; ``succeeded`` and ``failed`` (a ball tactic's action worked or did
not); ``completed`` (a non-ball tactic reached what it was asked, e.g. a position); ``aborted`` (it cannot be
done, e.g. its target robot is gone).

Parameters are checked when the tactic is made: an unknown name, a wrong count or a wrong type raises a
:class:`TacticError` naming the tactic and its expected parameters.

Coordinates and regions: a tactic parameter that is a point accepts an ``(x, y)`` pair (metres, team frame)
or any object with ``resolve(ctx) -> (x, y)`` (the play language's coordinates, which depend on the ball side,
the strong side, or the ball); a region is a :class:`~playbook_agent.evaluation.Circle` or
:class:`~playbook_agent.evaluation.Rect`, or any object with ``resolve(ctx)`` returning one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, ClassVar

import numpy as np

from playbook_agent.evaluation.ball import ROBOT_ACCEL, ROBOT_MAX_SPEED
from playbook_agent.skills.base import MotionRequest, hold
from playbook_agent.world import RobotState, WorldModel
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = [
    "Param",
    "Tactic",
    "TacticContext",
    "TacticError",
    "TacticStatus",
    "make_tactic",
    "normalise_name",
    "register_tactic",
    "registered_tactics",
    "resolve_point",
    "resolve_region",
    "tactic_class",
    "travel_time",
]


class TacticError(ValueError):
    """A tactic name or its parameters are wrong."""


class TacticStatus(str, Enum):
    """A tactic's status (SPEC §12 outcome names)."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    COMPLETED = "completed"
    ABORTED = "aborted"


@dataclass
class TacticContext:
    """Everything a tactic may look at in one frame (team frame: own goal at −x).

    Attributes:
        world: The world model predicted through the latency.
        field: Field geometry.
        specs: Our robots' specs by id.
        roles: Play role number → robot id (for ``pass k`` and ``shoot D k``).
        opponent_roles: Opponent-role number → role name (the play's ``OROLE`` lines), for ``mark k``.
        possession: ``"ours"``, ``"theirs"`` or ``"loose"``.
        ball_decel: Rolling deceleration of the ball (m/s²).
        kick_max_speed: Largest kick speed of the rules in use (m/s).
        goalie_id: Our goalie's id, or None.
        their_goalie_id: Their goalie's id, or None if unknown.
        keep_away: The rules say keep 0.5 m from the ball (STOP, their restarts).
        rng: The team's seeded generator (region sampling).
        opponent: What the opponent model says about this opponent
            (:class:`~playbook_agent.opponent_model.OpponentSummary`), or None without a model; read by the
            ``opp_*`` predicates and the model's tactics (``disrupt_static``, ``block_lane``, ``guard_attack_side``).
        opponent_speed: The opponents' speed bound in intercept and pass-safety estimates (m/s): the default
            robot model's, or the model's estimate of their top speed once it is confident.
        opponent_accel: Their acceleration in those estimates (m/s²).
        ball_areas: The defense areas a robot playing the ball (kicking, stealing, collecting, dribbling) keeps
            out of: ``"own"`` (the league's rule for field robots) or ``"none"`` (our own defense area allowed,
            as when the optional defender-in-area foul is off: ``PlaybookTeam(ball_in_own_area=True)``).
        strict_areas: A field robot kicking the ball waits outside ``ball_areas`` when it cannot line up out of
            them (the league's defender-in-area foul is judged: ``PlaybookTeam`` under
            ``context.defense_area_fouls``); else it lines up and pushes from inside their margin.
        kick: Parameters of the kick skill the ball tactics and the goalie's clear use
            (:class:`~playbook_agent.skills.KickConfig`); None: its defaults.
        defense: Parameters of the defence tactics (goalie, block, mark, defend …:
            :class:`~playbook_agent.tactics.defense.DefenseConfig`) for this team; None: each tactic's own
            (the module's defaults unless set on the tactic).
        cache: Per-frame memo for evaluations several tactics share (cleared each frame by the owner).
    """

    world: WorldModel
    field: FieldGeometry
    specs: dict[int, RobotSpec]
    roles: dict[int, int] = field(default_factory=dict)
    opponent_roles: dict[int, str] = field(default_factory=dict)
    possession: str = "loose"
    ball_decel: float = 0.3
    kick_max_speed: float = 4.0
    goalie_id: int | None = 0
    their_goalie_id: int | None = None
    keep_away: bool = False
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    opponent: Any = None
    opponent_speed: float = ROBOT_MAX_SPEED
    opponent_accel: float = ROBOT_ACCEL
    ball_areas: str = "own"
    strict_areas: bool = False
    kick: Any = None
    defense: Any = None
    cache: dict[Any, Any] = field(default_factory=dict)

    @property
    def time(self) -> float:
        """World time (s)."""
        return self.world.time

    def robot(self, robot_id: int) -> RobotState | None:
        """Our robot ``robot_id`` (None if it is not tracked)."""
        return self.world.our_robot(robot_id)

    def spec(self, robot_id: int) -> RobotSpec:
        """Our robot's spec."""
        try:
            return self.specs[robot_id]
        except KeyError:
            raise TacticError(f"no spec for our robot {robot_id}; known: {sorted(self.specs)}") from None

    def memo(self, key: Any, compute: Callable[[], Any]) -> Any:
        """``compute()`` once per frame per key."""
        if key not in self.cache:
            self.cache[key] = compute()
        return self.cache[key]


def resolve_point(value: Any, ctx: TacticContext) -> tuple[float, float]:
    """A point parameter's value this frame (m)."""
    if hasattr(value, "resolve"):
        value = value.resolve(ctx)
    x, y = value
    return float(x), float(y)


def resolve_region(value: Any, ctx: TacticContext) -> Any:
    """A region parameter's value this frame (an object with ``contains``, ``sample`` and ``center``)."""
    if hasattr(value, "resolve") and not hasattr(value, "sample"):
        value = value.resolve(ctx)
    return value


# --------------------------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Param:
    """One tactic parameter.

    Attributes:
        name: Its name in error messages and docs.
        kind: ``"point"``, ``"region"``, ``"number"`` (m or plain), ``"angle"`` (rad), ``"int"``, ``"role"``
            (a play role number ≥ 1), ``"choice"``.
        default: The value when omitted; ``REQUIRED`` when it must be given.
        choices: Allowed values for ``"choice"``.
        doc: One line for the language README.
    """

    name: str
    kind: str
    default: Any = None
    choices: tuple[Any, ...] = ()
    doc: str = ""

    REQUIRED: ClassVar[object] = object()

    @property
    def required(self) -> bool:
        """Must be given."""
        return self.default is Param.REQUIRED

    def describe(self) -> str:
        """``name:kind`` with ``[...]`` around optional ones."""
        text = f"{self.name}:{self.kind}"
        if self.kind == "choice":
            text = f"{self.name}:{'|'.join(str(c) for c in self.choices)}"
        return text if self.required else f"[{text}]"

    def check(self, tactic: str, value: Any) -> Any:
        """The value converted to its kind, or a :class:`TacticError` saying what was expected."""
        expected = f"tactic {tactic!r} parameter {self.name!r} expects"
        if self.kind == "point":
            if hasattr(value, "resolve"):
                return value
            try:
                x, y = value
                x, y = float(x), float(y)
            except (TypeError, ValueError):
                raise TacticError(f"{expected} a point (x, y) in metres, got {value!r}") from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise TacticError(f"{expected} a finite point, got {value!r}")
            return (x, y)
        if self.kind == "region":
            if hasattr(value, "resolve") or (hasattr(value, "contains") and hasattr(value, "sample")):
                return value
            raise TacticError(f"{expected} a region (Circle or Rect), got {value!r}")
        if self.kind in ("number", "angle"):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise TacticError(f"{expected} a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise TacticError(f"{expected} a finite number, got {value!r}")
            return float(value)
        if self.kind in ("int", "role"):
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, np.integer))
                and not (isinstance(value, float) and value.is_integer())
            ):
                raise TacticError(f"{expected} an integer, got {value!r}")
            value = int(value)
            if self.kind == "role" and value < 1:
                raise TacticError(f"{expected} a role number >= 1, got {value}")
            return value
        if self.kind == "choice":
            key = value.lower() if isinstance(value, str) else value
            for c in self.choices:
                if (c.lower() if isinstance(c, str) else c) == key:
                    return c
            raise TacticError(f"{expected} one of {list(self.choices)}, got {value!r}")
        raise AssertionError(f"unknown parameter kind {self.kind!r}")


REQUIRED = Param.REQUIRED

# --------------------------------------------------------------------------------------------- tactic base


class Tactic:
    """Base class of every tactic (see the module docstring).

    Subclasses set :attr:`name`, :attr:`ball`, :attr:`params`, and implement :meth:`_tick` (and usually
    :meth:`cost`). Parameter values are attributes named as the parameters.
    """

    name: ClassVar[str] = ""
    aliases: ClassVar[tuple[str, ...]] = ()
    ball: ClassVar[bool] = False
    params: ClassVar[tuple[Param, ...]] = ()
    doc: ClassVar[str] = ""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        values = self.check_params(args, kwargs)
        for p, v in zip(self.params, values):
            setattr(self, p.name, v)
        self.args = tuple(values)
        self.status = TacticStatus.RUNNING
        self.robot_id: int | None = None
        self.started: float | None = None
        self.label = ""

    @classmethod
    def signature(cls) -> str:
        """``name p1:kind [p2:kind]``."""
        return " ".join([cls.name, *(p.describe() for p in cls.params)])

    @classmethod
    def check_params(cls, args: Sequence[Any], kwargs: dict[str, Any]) -> list[Any]:
        """Validate positional and keyword parameter values; returns them in order with defaults filled."""
        if len(args) > len(cls.params):
            raise TacticError(
                f"tactic {cls.name!r} takes at most {len(cls.params)} parameter(s) ({cls.signature()}), "
                f"got {len(args)}: {list(args)!r}"
            )
        names = {p.name for p in cls.params}
        unknown = set(kwargs) - names
        if unknown:
            raise TacticError(f"tactic {cls.name!r} has no parameter(s) {sorted(unknown)}; expected {cls.signature()}")
        values = []
        for k, p in enumerate(cls.params):
            if k < len(args):
                if p.name in kwargs:
                    raise TacticError(f"tactic {cls.name!r}: parameter {p.name!r} given twice")
                values.append(p.check(cls.name, args[k]))
            elif p.name in kwargs:
                values.append(p.check(cls.name, kwargs[p.name]))
            elif p.required:
                raise TacticError(
                    f"tactic {cls.name!r} needs parameter {p.name!r} ({cls.signature()}), got {len(args)} parameter(s)"
                )
            else:
                values.append(p.default)
        return values

    def reset(self) -> None:
        """Start over (a new play step or a new robot)."""
        self.status = TacticStatus.RUNNING
        self.started = None

    def tick(self, ctx: TacticContext, robot_id: int) -> MotionRequest:
        """This frame's request for our robot ``robot_id``; updates :attr:`status`.

        A robot that is not tracked holds its last known place (here: stands still at the origin of its
        request) and a tactic whose inputs are missing degrades to holding position.
        """
        if self.robot_id != robot_id:
            if self.robot_id is not None and self.status is not TacticStatus.SUCCEEDED:
                self.reset()  # a role moved to another robot starts over (a success stays a success)
            self.robot_id = robot_id
        if self.started is None:
            self.started = ctx.time
        me = ctx.robot(robot_id)
        if me is None:
            return hold(0.0, 0.0, 0.0, "not tracked")
        if self.ball and self.status is TacticStatus.SUCCEEDED:
            # its action is done (the pass is away, the shot taken): stand and watch the ball
            b = ctx.world.ball
            return hold(me.x, me.y, math.atan2(b.y - me.y, b.x - me.x), "done")
        if not ctx.world.ball.visible and ctx.world.ball.age > 1.0 and self.needs_ball:
            return hold(me.x, me.y, me.theta, "ball lost")
        request = self._tick(ctx, me)
        self.label = request.label
        return request

    needs_ball: ClassVar[bool] = True

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        raise NotImplementedError

    def cost(self, ctx: TacticContext, robot_id: int) -> float:
        """Estimated time (s) robot ``robot_id`` needs for this tactic: by default the time to reach
        :meth:`target_point` at the robot's speed bound (inf when it is not tracked)."""
        me = ctx.robot(robot_id)
        if me is None:
            return math.inf
        point = self.target_point(ctx, robot_id)
        if point is None:
            return 0.0
        return travel_time(me, point, ctx.spec(robot_id))

    def target_point(self, ctx: TacticContext, robot_id: int) -> tuple[float, float] | None:
        """Where the tactic will take the robot, for the cost (None: no place of its own)."""
        return None

    def __repr__(self) -> str:
        args = " ".join(repr(a) for a in self.args)
        return f"<{self.name}{' ' + args if args else ''} {self.status.value}>"


def travel_time(me: RobotState, point: Sequence[float], spec: RobotSpec) -> float:
    """Time to drive from the robot's state to ``point`` and stop there: a trapezoid at the spec's bounds,
    plus the time to cancel the velocity component away from it (s)."""
    dx, dy = point[0] - me.x, point[1] - me.y
    d = math.hypot(dx, dy)
    a, v = spec.max_accel / 1.1, spec.max_speed
    if d < 1e-9:
        return math.hypot(me.vx, me.vy) / a
    along = (me.vx * dx + me.vy * dy) / d
    across = abs(me.vx * dy - me.vy * dx) / d
    # 1D from speed `along` over distance d, ending at rest (max(min(along, v), -v), as the builtins pick; this
    # runs for every role and robot each frame)
    v0 = v if v < along else along
    if -v > v0:
        v0 = -v
    if v0 < 0:
        t_back = -v0 / a
        d += v0 * v0 / (2 * a)
        v0 = 0.0
    else:
        t_back = 0.0
    d_acc = (v * v - v0 * v0) / (2 * a)
    d_dec = v * v / (2 * a)
    if d >= d_acc + d_dec:
        t = (v - v0) / a + v / a + (d - d_acc - d_dec) / v
    else:
        vp = math.sqrt(max((2 * a * d + v0 * v0) / 2, 0.0))
        t = max(vp - v0, 0.0) / a + vp / a
        if vp < v0:  # overshoot: brake, come back
            t = v0 / a + math.sqrt(max(v0 * v0 / (2 * a) - d, 0.0) / a) * 2
    turn = across / a
    return t_back + (turn if turn > t else t)


# --------------------------------------------------------------------------------------------- registry

_REGISTRY: dict[str, type[Tactic]] = {}


def normalise_name(name: str) -> str:
    """Tactic names compare case-insensitively with spaces, hyphens and underscores the same."""
    return "_".join(name.strip().lower().replace("-", " ").replace("_", " ").split())


def register_tactic(cls: type[Tactic]) -> type[Tactic]:
    """Class decorator: register ``cls`` under its :attr:`~Tactic.name` and aliases."""
    for n in (cls.name, *cls.aliases):
        key = normalise_name(n)
        if key in _REGISTRY and _REGISTRY[key] is not cls:
            raise ValueError(f"tactic name {n!r} is already registered by {_REGISTRY[key].__name__}")
        _REGISTRY[key] = cls
    return cls


def registered_tactics() -> list[str]:
    """The registered tactic names (no aliases), sorted."""
    _load_library()
    return sorted({cls.name for cls in _REGISTRY.values()})


def tactic_class(name: str) -> type[Tactic]:
    """The class registered under ``name`` (spaces, hyphens, underscores and case do not matter)."""
    _load_library()
    try:
        return _REGISTRY[normalise_name(name)]
    except KeyError:
        raise TacticError(f"unknown tactic {name!r}; known tactics: {', '.join(registered_tactics())}") from None


def make_tactic(name: str, *args: Any, **kwargs: Any) -> Tactic:
    """A new tactic ``name`` with parameters (see :meth:`Tactic.check_params`)."""
    return tactic_class(name)(*args, **kwargs)


def _load_library() -> None:
    """Import the shipped tactic modules (once), so that every tactic is registered whichever module was
    imported first."""
    import playbook_agent.tactics.library  # noqa: F401  (registers the tactics)
