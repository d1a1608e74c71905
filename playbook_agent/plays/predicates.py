"""The play language's predicates (SPEC §12) and their evaluation with hysteresis.

A predicate is a function ``fn(env, *args) -> bool`` registered under a name with its parameter count
(:func:`register_predicate`; the opponent model adds its own the same way, before plays using them are
parsed). It sees a :class:`PredicateEnv`: the frame's :class:`~playbook_agent.tactics.TacticContext`
(``ctx.world`` in the team frame, ``ctx.field``, ``ctx.possession``), the :class:`GameState` (the referee
command, which the tactic context does not carry), the team's :class:`PredicateState` (hysteresis memory) and
the play's reference field (thresholds in millimetres are scaled from it to ``ctx.field``).

Possession is ``ctx.possession`` (the team's :class:`~playbook_agent.evaluation.PossessionTracker`: at the ball
within 0.18 m, ours after 0.2 s alone there, theirs after 0.3 s). Every ball-position threshold has a 0.1 m
hysteresis (:attr:`PredicateConfig.band`): ``x > t`` turns on at ``t`` and off only below ``t − 0.1 m``; each
(predicate, threshold) pair keeps its own :class:`~playbook_agent.evaluation.Hysteresis` in the
:class:`PredicateState` (one per team). :func:`evaluate_condition` evaluates *every* predicate of a condition
(no short-circuit) so that the memories follow the ball every frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from playbook_agent.evaluation.possession import BALL_THRESHOLD_BAND, Hysteresis
from playbook_agent.plays.coords import REFERENCE_FIELD, field_scale
from sslenv.types import RefereeCommand, RefereeState, Team

__all__ = [
    "GameState",
    "PredicateConfig",
    "PredicateDef",
    "PredicateEnv",
    "PredicateState",
    "evaluate_condition",
    "evaluate_conjunctions",
    "evaluate_predicate",
    "get_predicate",
    "predicate_names",
    "register_predicate",
]


# --------------------------------------------------------------------------------------------- inputs


@dataclass(frozen=True)
class GameState:
    """The referee's view of the game, for the set-piece predicates.

    Attributes:
        command: The current referee command (None: unknown, no set piece).
        team: Our team (None: ``ctx.world.team``).
        restart: The set-piece command (``PREPARE_KICKOFF_*``, ``PREPARE_PENALTY_*``, ``DIRECT_FREE_*``) the
            current ``NORMAL_START`` follows, or None. :meth:`from_referee` keeps it.
        ball_in_play: The restart has been taken (the ball moved), as ``RefereeState.ball_in_play``.

    A set-piece predicate (``our_kickoff``, ...) holds while the command is that set piece for that team
    (``PREPARE_KICKOFF_*``, ``PREPARE_PENALTY_*``, or ``DIRECT_FREE_*`` before the ball is in play), and also
    during the ``NORMAL_START`` that follows a ``PREPARE_*`` until the ball is in play.
    """

    command: RefereeCommand | None = None
    team: Team | None = None
    restart: RefereeCommand | None = None
    ball_in_play: bool = False

    @classmethod
    def from_referee(cls, referee: RefereeState, team: Team | str, previous: GameState | None = None) -> GameState:
        """From the referee state of this frame; ``previous`` is last frame's game state (for ``restart``)."""
        command = referee.command
        restart = None
        if command.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY", "DIRECT_FREE"):
            restart = command
        elif command is RefereeCommand.NORMAL_START and previous is not None:
            prev = previous.command
            if prev is not None and prev.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY"):
                restart = prev
            else:
                restart = previous.restart
        return cls(command, Team.parse(team), restart, bool(referee.ball_in_play))


@dataclass(frozen=True)
class PredicateConfig:
    """Tunable geometry of the predicates.

    Attributes:
        band: Hysteresis of every ball threshold (m), SPEC §12.
        midfield_fraction: ``midfield`` is ``|x| <`` this share of the half length (the middle third).
        corner_depth_fraction: A corner reaches this share of the half length in from the goal line.
        corner_width_fraction: ... and this share of the half width in from the touch line.
    """

    band: float = BALL_THRESHOLD_BAND
    midfield_fraction: float = 1.0 / 3.0
    corner_depth_fraction: float = 1.0 / 3.0
    corner_width_fraction: float = 0.45


class PredicateState:
    """One team's predicate memory: a :class:`~playbook_agent.evaluation.Hysteresis` per (predicate,
    threshold) key, made on first use.

    Args:
        config: Predicate geometry and the band.
    """

    def __init__(self, config: PredicateConfig | None = None) -> None:
        self.config = config or PredicateConfig()
        self._memory: dict[Any, Hysteresis] = {}

    def hysteresis(self, key: Any, threshold: float, greater: bool) -> Hysteresis:
        """The memory for ``key`` (a new one when the threshold changed, e.g. another field)."""
        h = self._memory.get(key)
        if h is None or h.threshold != threshold or h.greater != greater:
            h = Hysteresis(threshold, self.config.band, greater)
            self._memory[key] = h
        return h

    def reset(self) -> None:
        """Forget every memory (a new game or half)."""
        self._memory.clear()

    def __len__(self) -> int:
        return len(self._memory)


@dataclass
class PredicateEnv:
    """What a predicate function sees (see the module docstring)."""

    ctx: Any
    game: GameState
    state: PredicateState
    reference: str = REFERENCE_FIELD
    _scale: tuple[float, float, float] | None = field(default=None, repr=False)

    @property
    def ball(self) -> Any:
        """The ball (team frame)."""
        return self.ctx.world.ball

    @property
    def scale(self) -> tuple[float, float, float]:
        """``(sx, sy, mean)`` from the reference field to ``ctx.field``."""
        if self._scale is None:
            self._scale = field_scale(self.reference, self.ctx.field)
        return self._scale

    @property
    def our_team(self) -> Team:
        """Our team (the game state's, else the world model's)."""
        return self.game.team if self.game.team is not None else self.ctx.world.team

    def above(self, key: Any, value: float, threshold: float) -> bool:
        """``value > threshold`` with the band's hysteresis, remembered under ``key``."""
        return self.state.hysteresis(key, threshold, True).update(value)

    def below(self, key: Any, value: float, threshold: float) -> bool:
        """``value < threshold`` with the band's hysteresis, remembered under ``key``."""
        return self.state.hysteresis(key, threshold, False).update(value)


# --------------------------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class PredicateDef:
    """A registered predicate: name, function, parameter count and a line of documentation."""

    name: str
    fn: Callable[..., bool]
    n_args: int = 0
    doc: str = ""
    arg_names: tuple[str, ...] = ()

    def signature(self) -> str:
        """``name`` or ``{name a}``."""
        return "{" + " ".join([self.name, *self.arg_names]) + "}" if self.n_args else self.name


_PREDICATES: dict[str, PredicateDef] = {}


def _key(name: str) -> str:
    return "_".join(name.strip().lower().replace("-", " ").replace("_", " ").split())


def register_predicate(
    name: str,
    fn: Callable[..., bool],
    n_args: int = 0,
    doc: str = "",
    arg_names: Sequence[str] | None = None,
    replace: bool = False,
) -> PredicateDef:
    """Register ``fn(env, *args) -> bool`` as predicate ``name`` (hyphens, underscores and case do not matter).

    Raises:
        ValueError: when the name is taken (unless ``replace``) or ``n_args`` is negative.
    """
    key = _key(name)
    if not key:
        raise ValueError("a predicate needs a name")
    if n_args < 0:
        raise ValueError(f"n_args must be >= 0, got {n_args}")
    if key in _PREDICATES and not replace:
        raise ValueError(f"predicate {key!r} is already registered")
    names = tuple(arg_names) if arg_names is not None else tuple("abcdefgh"[:n_args])
    if len(names) != n_args:
        raise ValueError(f"predicate {key!r}: {n_args} parameter(s) but {len(names)} name(s)")
    d = PredicateDef(key, fn, int(n_args), doc, names)
    _PREDICATES[key] = d
    return d


def predicate_names() -> list[str]:
    """The registered predicate names, sorted."""
    return sorted(_PREDICATES)


def get_predicate(name: str) -> PredicateDef:
    """The predicate registered under ``name``.

    Raises:
        KeyError: for an unknown name (the message lists the known ones).
    """
    try:
        return _PREDICATES[_key(name)]
    except KeyError:
        raise KeyError(f"unknown predicate {name!r}; known predicates: {', '.join(predicate_names())}") from None


# --------------------------------------------------------------------------------------------- evaluation


def _env(ctx: Any, game: GameState | None, state: PredicateState | None, reference: str) -> PredicateEnv:
    return PredicateEnv(
        ctx, game if game is not None else GameState(), state if state is not None else PredicateState(), reference
    )


def _eval(pred: Any, env: PredicateEnv) -> bool:
    d = get_predicate(pred.name)
    value = bool(d.fn(env, *pred.args))
    return not value if pred.negated else value


def evaluate_predicate(
    pred: Any,
    ctx: Any,
    game: GameState | None = None,
    state: PredicateState | None = None,
    reference: str = REFERENCE_FIELD,
) -> bool:
    """One :class:`~playbook_agent.plays.model.Predicate` this frame (negation applied).

    Without a ``state`` the hysteresis has no memory (a plain comparison).
    """
    return _eval(pred, _env(ctx, game, state, reference))


def evaluate_conjunctions(
    conjunctions: Iterable[Sequence[Any]],
    ctx: Any,
    game: GameState | None = None,
    state: PredicateState | None = None,
    reference: str = REFERENCE_FIELD,
) -> list[bool]:
    """Each conjunction's value; every predicate is evaluated (so every hysteresis memory is updated)."""
    env = _env(ctx, game, state, reference)
    return [all([_eval(p, env) for p in conj]) for conj in conjunctions]


def evaluate_condition(
    conjunctions: Iterable[Sequence[Any]],
    ctx: Any,
    game: GameState | None = None,
    state: PredicateState | None = None,
    reference: str = REFERENCE_FIELD,
) -> bool:
    """An ``APPLICABLE``-style condition: the OR of its conjunctions (empty: False)."""
    return any(evaluate_conjunctions(conjunctions, ctx, game, state, reference))


# --------------------------------------------------------------------------------------------- the predicates


def _our_ball(env: PredicateEnv) -> bool:
    return str(getattr(env.ctx.possession, "value", env.ctx.possession)) == "ours"


def _their_ball(env: PredicateEnv) -> bool:
    return str(getattr(env.ctx.possession, "value", env.ctx.possession)) == "theirs"


def _loose_ball(env: PredicateEnv) -> bool:
    return str(getattr(env.ctx.possession, "value", env.ctx.possession)) == "loose"


def _our_side(env: PredicateEnv) -> bool:
    return env.below("our_side", env.ball.x, 0.0)


def _their_side(env: PredicateEnv) -> bool:
    return env.above("their_side", env.ball.x, 0.0)


def _offense(env: PredicateEnv) -> bool:
    ours, loose, theirs_half = _our_ball(env), _loose_ball(env), _their_side(env)
    return ours or (loose and theirs_half)


def _defense(env: PredicateEnv) -> bool:
    return not _offense(env)


def _midfield(env: PredicateEnv) -> bool:
    limit = env.state.config.midfield_fraction * env.ctx.field.half_length
    return env.below("midfield", abs(env.ball.x), limit)


def _corner_y(env: PredicateEnv) -> bool:
    f = env.ctx.field
    limit = f.half_width * (1.0 - env.state.config.corner_width_fraction)
    return env.above("corner_y", abs(env.ball.y), limit)


def _in_their_corner(env: PredicateEnv) -> bool:
    f = env.ctx.field
    near = env.above("their_corner_x", env.ball.x, f.half_length * (1.0 - env.state.config.corner_depth_fraction))
    return _corner_y(env) and near


def _in_our_corner(env: PredicateEnv) -> bool:
    f = env.ctx.field
    near = env.below("our_corner_x", env.ball.x, -f.half_length * (1.0 - env.state.config.corner_depth_fraction))
    return _corner_y(env) and near


def _set_piece(kind: str, ours: bool) -> Callable[[PredicateEnv], bool]:
    def fn(env: PredicateEnv) -> bool:
        g = env.game
        team = env.our_team if ours else env.our_team.opponent
        cmd = g.command
        if cmd is None:
            return False
        if cmd.kind == kind and cmd.team is team:
            return not g.ball_in_play if kind == "DIRECT_FREE" else True
        if cmd is RefereeCommand.NORMAL_START and not g.ball_in_play and g.restart is not None:
            return g.restart.kind == kind and g.restart.team is team
        return False

    return fn


def _ball_x_gt(env: PredicateEnv, a: float) -> bool:
    t = a / 1000.0 * env.scale[0]
    return env.above(("ball_x_gt", t), env.ball.x, t)


def _ball_x_lt(env: PredicateEnv, a: float) -> bool:
    t = a / 1000.0 * env.scale[0]
    return env.below(("ball_x_lt", t), env.ball.x, t)


def _ball_absy_gt(env: PredicateEnv, a: float) -> bool:
    t = a / 1000.0 * env.scale[1]
    return env.above(("ball_absy_gt", t), abs(env.ball.y), t)


def _ball_absy_lt(env: PredicateEnv, a: float) -> bool:
    t = a / 1000.0 * env.scale[1]
    return env.below(("ball_absy_lt", t), abs(env.ball.y), t)


def _n_opponents_our_side(env: PredicateEnv, a: float) -> bool:
    n = sum(1 for r in env.ctx.world.theirs if r.x < 0.0)
    return n >= a - 1e-9 if math.isfinite(a) else False


_BUILTIN = [
    ("offense", _offense, 0, "our ball, or a loose ball on their side (their_side)"),
    ("defense", _defense, 0, "not offense"),
    ("our_ball", _our_ball, 0, "possession is ours (0.18 m, 0.2 s alone at the ball)"),
    ("their_ball", _their_ball, 0, "possession is theirs (0.18 m, 0.3 s alone at the ball)"),
    ("loose_ball", _loose_ball, 0, "possession is nobody's"),
    ("our_side", _our_side, 0, "ball x < 0 (hysteresis 0.1 m)"),
    ("their_side", _their_side, 0, "ball x > 0 (hysteresis 0.1 m)"),
    ("midfield", _midfield, 0, "|ball x| < 1/3 of the half length (hysteresis 0.1 m)"),
    ("in_our_corner", _in_our_corner, 0, "ball x < -2/3 half length and |y| > 0.55 half width"),
    ("in_their_corner", _in_their_corner, 0, "ball x > 2/3 half length and |y| > 0.55 half width"),
    ("our_kickoff", _set_piece("PREPARE_KICKOFF", True), 0, "our kickoff (until the ball is in play)"),
    ("their_kickoff", _set_piece("PREPARE_KICKOFF", False), 0, "their kickoff"),
    ("our_freekick", _set_piece("DIRECT_FREE", True), 0, "our free kick, before it is taken"),
    ("their_freekick", _set_piece("DIRECT_FREE", False), 0, "their free kick, before it is taken"),
    ("our_penalty", _set_piece("PREPARE_PENALTY", True), 0, "our penalty (until the ball is in play)"),
    ("their_penalty", _set_piece("PREPARE_PENALTY", False), 0, "their penalty"),
]
for _name, _fn, _n, _doc in _BUILTIN:
    register_predicate(_name, _fn, _n, _doc)
register_predicate("ball_x_gt", _ball_x_gt, 1, "ball x > a mm (scaled by the length ratio; 0.1 m hysteresis)")
register_predicate("ball_x_lt", _ball_x_lt, 1, "ball x < a mm (scaled by the length ratio; 0.1 m hysteresis)")
register_predicate("ball_absy_gt", _ball_absy_gt, 1, "|ball y| > a mm (scaled by the width ratio; hysteresis)")
register_predicate("ball_absy_lt", _ball_absy_lt, 1, "|ball y| < a mm (scaled by the width ratio; hysteresis)")
register_predicate(
    "n_opponents_our_side", _n_opponents_our_side, 1, "at least a opponents have x < 0 (a is a count)", ("a",)
)


def _opponent_flag(name: str) -> Callable[[PredicateEnv], bool]:
    """A predicate read from the opponent model's summary (``ctx.opponent``); False without a model or before
    the model is confident (the summary's own rule: ``min_seconds`` of observation)."""

    def fn(env: PredicateEnv) -> bool:
        summary = getattr(env.ctx, "opponent", None)
        if summary is None:
            return False
        flags = env.ctx.memo(("opponent_flags", id(summary)), summary.predicates)
        return bool(flags.get(name, False))

    return fn


_OPPONENT = [
    ("opp_model_ready", "the opponent model has enough data (20 s of observation by default)"),
    ("opp_static_positions", "an opponent field robot holds a spot (static for half its time)"),
    ("opp_circle_defense", "an opponent defends on a circle around their goal"),
    ("opp_attacks_left", "at least half of their possession in our half is on our left (y > 0, team frame)"),
    ("opp_attacks_centre", "at least half of their possession in our half is in the centre third"),
    ("opp_attacks_right", "at least half of their possession in our half is on our right (y < 0)"),
    ("opp_swarms_ball", "they typically send 2 or more robots to the ball (within 0.3 m)"),
    ("opp_single_chaser", "they typically send exactly one robot to the ball"),
    ("opp_fast", "an opponent robot's estimated top speed is above 1.8 m/s"),
    ("opp_central_goalie", "their goalie hardly follows the ball's y (gain below 0.1)"),
]
for _name, _doc in _OPPONENT:
    register_predicate(_name, _opponent_flag(_name), 0, "opponent model: " + _doc)
del _name, _fn, _n, _doc
