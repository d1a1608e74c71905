"""The play language's syntax tree: immutable values (SPEC §12; see the package docstring).

Source positions (``line``, ``column``, ``source``) are kept for messages but take no part in equality, so
``parse(format(play)) == play`` compares what the plays mean, not where they were written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import TYPE_CHECKING, Any

from playbook_agent.plays.coords import REFERENCE_FIELD, CircleRegion, Coord, RectRegion, field_scale
from playbook_agent.tactics.base import Tactic, tactic_class
from sslenv.field import FieldGeometry, get_field

if TYPE_CHECKING:
    from playbook_agent.plays.predicates import GameState, PredicateState

__all__ = [
    "DEFAULT_TIMEOUT",
    "OUTCOMES",
    "Conjunction",
    "Play",
    "Predicate",
    "Role",
    "TacticCall",
]

DEFAULT_TIMEOUT = 25.0
"""A play's timeout when it gives none (s)."""

OUTCOMES: dict[str, str] = {
    "success": "succeeded",
    "succeeded": "succeeded",
    "failure": "failed",
    "failed": "failed",
    "completed": "completed",
    "aborted": "aborted",
}
"""Outcome words of ``DONE`` → the canonical outcome (the :class:`~playbook_agent.tactics.TacticStatus`
values)."""


@dataclass(frozen=True)
class Predicate:
    """One predicate of a condition.

    Attributes:
        name: Canonical name (lower case, underscores).
        args: Parameters as written (the ball predicates take millimetres on the reference field).
        negated: Written with ``!``.
    """

    name: str
    args: tuple[float, ...] = ()
    negated: bool = False
    line: int | None = dc_field(default=None, compare=False, repr=False)
    column: int | None = dc_field(default=None, compare=False, repr=False)

    def format(self) -> str:
        """Canonical text: ``offense``, ``!their_side``, ``{ball_x_gt -700}``."""
        if self.args:
            text = "{" + " ".join([self.name, *(_num(a) for a in self.args)]) + "}"
        else:
            text = self.name
        return ("!" if self.negated else "") + text

    def __str__(self) -> str:
        return self.format()


Conjunction = tuple[Predicate, ...]
"""Predicates that must all hold (one line of ``APPLICABLE`` or ``DONE``)."""


def _num(value: float) -> str:
    v = round(float(value), 9)
    return str(int(v)) if v.is_integer() else repr(v)


@dataclass(frozen=True)
class TacticCall:
    """One step of a role: a tactic and its parameters.

    Attributes:
        name: The registered tactic name (underscores).
        args: The parameters given, converted to their kinds: numbers (lengths) in metres on the reference field,
            angles in radians, integers, choice words (canonical), :class:`~playbook_agent.plays.coords.Coord`
            for points and :class:`~playbook_agent.plays.coords.CircleRegion` /
            :class:`~playbook_agent.plays.coords.RectRegion` for regions. Omitted trailing parameters (and
            ``...``) are not stored: the tactic's defaults apply.
        reference: The reference field the lengths are written for.
    """

    name: str
    args: tuple[Any, ...] = ()
    reference: str = dc_field(default=REFERENCE_FIELD, repr=False)
    line: int | None = dc_field(default=None, compare=False, repr=False)
    column: int | None = dc_field(default=None, compare=False, repr=False)

    @property
    def tactic_class(self) -> type[Tactic]:
        """The tactic's class."""
        return tactic_class(self.name)

    @property
    def ball(self) -> bool:
        """A ball tactic (the active player's)."""
        return bool(self.tactic_class.ball)

    def scaled_args(self, field: FieldGeometry | str | None = None) -> list[Any]:
        """The arguments for ``field`` (default: the reference field): lengths scaled by the mean ratio of the
        fields, coordinates and regions as fresh per-instance copies (frozen at their first use)."""
        _, _, s = field_scale(self.reference, get_field(field if field is not None else self.reference))
        out: list[Any] = []
        for p, v in zip(self.tactic_class.params, self.args):
            if isinstance(v, (Coord, CircleRegion, RectRegion)):
                out.append(v.instance())
            elif p.kind == "number":
                out.append(float(v) * s)
            else:
                out.append(v)
        return out

    def instantiate(self, field: FieldGeometry | str | None = None) -> Tactic:
        """A new tactic for ``field`` (see :meth:`scaled_args`); coordinates resolve on ``ctx.field``."""
        return self.tactic_class(*self.scaled_args(field))

    def format(self) -> str:
        """Canonical text: ``block 300 700 1``, ``position_for_pass { C { B 1100 400 } 300 }``."""
        parts = [self.name]
        for p, v in zip(self.tactic_class.params, self.args):
            parts.append(_format_arg(p.kind, v))
        return " ".join(parts)

    def __str__(self) -> str:
        return self.format()


def _format_arg(kind: str, value: Any) -> str:
    if isinstance(value, (Coord, CircleRegion, RectRegion)):
        return value.format()
    if kind == "number":
        return _num(float(value) * 1000.0)
    if kind == "angle":
        return _num(math.degrees(float(value)))
    return str(value)


@dataclass(frozen=True)
class Role:
    """A role: its number (priority, 1 most important) and its sequence of steps.

    Attributes:
        number: Role number.
        steps: One entry per step; None is ``none`` (keep the previous step's tactic). The first is never None.
    """

    number: int
    steps: tuple[TacticCall | None, ...]
    line: int | None = dc_field(default=None, compare=False, repr=False)

    def call_at(self, step: int) -> TacticCall:
        """The tactic in force at ``step`` (0-based): the last one at or before it (past the end: the last)."""
        k = min(max(step, 0), len(self.steps) - 1)
        while self.steps[k] is None:
            k -= 1
        call = self.steps[k]
        assert call is not None
        return call

    def changes_at(self, step: int) -> bool:
        """A new tactic starts at ``step`` (it has an entry there that is not ``none``)."""
        return 0 <= step < len(self.steps) and self.steps[step] is not None


@dataclass(frozen=True)
class Play:
    """A parsed play.

    Attributes:
        name: The text after ``PLAY``.
        applicable: The ``APPLICABLE`` lines: OR of conjunctions.
        done: ``(outcome, conjunction)`` per ``DONE`` line; outcome is ``succeeded``, ``failed``, ``completed``
            or ``aborted``. The first holding line (in file order) ends the play.
        timeout: Seconds (default 25).
        fixed_roles: ``FIXEDROLES`` (empty when not given).
        oroles: ``(k, opponent-role name)`` per ``OROLE`` line.
        roles: The roles in priority order.
        field: The reference field preset name.
        source: The file (or ``"<text>"``) it came from.
        line: The line of its ``PLAY``.
    """

    name: str
    applicable: tuple[Conjunction, ...]
    done: tuple[tuple[str, Conjunction], ...] = ()
    timeout: float = DEFAULT_TIMEOUT
    fixed_roles: tuple[int, ...] = ()
    oroles: tuple[tuple[int, str], ...] = ()
    roles: tuple[Role, ...] = ()
    field: str = REFERENCE_FIELD
    source: str = dc_field(default="<text>", compare=False, repr=False)
    line: int | None = dc_field(default=None, compare=False, repr=False)

    @property
    def n_steps(self) -> int:
        """The longest role sequence."""
        return max((len(r.steps) for r in self.roles), default=0)

    @property
    def opponent_roles(self) -> dict[int, str]:
        """``OROLE`` as a mapping (for ``TacticContext.opponent_roles``)."""
        return dict(self.oroles)

    def role(self, number: int) -> Role:
        """Role ``number``."""
        for r in self.roles:
            if r.number == number:
                return r
        raise KeyError(f"play {self.name!r} has no role {number}")

    def roles_for(self, n_field_robots: int) -> tuple[Role, ...]:
        """The roles played by ``n_field_robots`` robots: the lowest-priority roles dropped when there are too
        few robots; all of them otherwise (the extra robots get the executor's default tactic)."""
        if n_field_robots < 0:
            raise ValueError(f"n_field_robots must be >= 0, got {n_field_robots}")
        return self.roles[:n_field_robots]

    def is_applicable(self, ctx: Any, game: GameState | None = None, state: PredicateState | None = None) -> bool:
        """Whether an ``APPLICABLE`` line holds (see :func:`~playbook_agent.plays.predicates.evaluate_condition`)."""
        from playbook_agent.plays.predicates import evaluate_condition

        return evaluate_condition(self.applicable, ctx, game, state, self.field)

    def done_outcome(self, ctx: Any, game: GameState | None = None, state: PredicateState | None = None) -> str | None:
        """The outcome of the first ``DONE`` line that holds, or None."""
        from playbook_agent.plays.predicates import evaluate_conjunctions

        values = evaluate_conjunctions([c for _, c in self.done], ctx, game, state, self.field)
        for (outcome, _), v in zip(self.done, values):
            if v:
                return outcome
        return None

    def format(self) -> str:
        """The canonical text (see :func:`~playbook_agent.plays.formatter.format_play`)."""
        from playbook_agent.plays.formatter import format_play

        return format_play(self)
