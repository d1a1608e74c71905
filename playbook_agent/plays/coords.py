"""Coordinates and regions of the play language (SPEC §12), resolved per frame in the team frame.

A coordinate is written in millimetres on the play's *reference field* (the 2002 field unless the play says
``FIELD <preset>``) and resolved in metres on the field in use (``ctx.field``): x is scaled by the ratio of the
field lengths, y by the ratio of the widths. Lengths that have no direction (a circle's radius, a rectangle's
width, the distance parameters of tactics such as ``block dmin dmax``) are scaled by the mean of the two
ratios (:func:`field_scale`).

Side conventions (the letter after ``{``):

* ``A`` (or no letter): absolute, ``(x, y)`` as written.
* ``B``: y mirrored to the ball's side: ``y`` when the ball is at y >= 0, ``-y`` when it is at y < 0.
* ``S``: y mirrored to the opponents' *strong side*: the side (sign of y) with more opponents on it (their
  goalie, when known, left out; robots exactly at y = 0 count for neither); a tie goes to the ball's side.
* A second ``B`` (``BB``, ``AB``, ``SB``) makes the point relative to the ball: the ball's position plus the
  (mirrored, scaled) offset.
* A ``d`` (``{ B 1100 400 d }``, or glued to the letters: ``{ Bd 1100 400 }``) makes the coordinate
  *dynamic*: it is re-evaluated every frame. Without it the point is *frozen at first use*.

Freezing is per play instance: the parsed :class:`Coord` / :class:`CircleRegion` / :class:`RectRegion` are
immutable values (their :meth:`~Coord.resolve` evaluates afresh on every call), and :meth:`~Coord.instance`
makes a mutable :class:`CoordInstance` / :class:`RegionInstance` that freezes its own value at its first
``resolve`` and forgets it on :meth:`~CoordInstance.reset`. :meth:`TacticCall.instantiate
<playbook_agent.plays.model.TacticCall.instantiate>` builds a tactic with fresh instances, so two runs of a play
(or two plays sharing a parsed coordinate) never share a frozen point. A dynamic ``B``/``S`` instance also
keeps its side until the ball (for ``B``) is ``SIDE_BAND / 2`` past the centre line the other way, so a ball
rolling along y = 0 does not make the point jump from side to side every frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from playbook_agent.evaluation.regions import Circle, Rect
from sslenv.field import FieldGeometry, get_field

__all__ = [
    "REFERENCE_FIELD",
    "SIDE_BAND",
    "CircleRegion",
    "Coord",
    "CoordInstance",
    "RectRegion",
    "RegionInstance",
    "ball_side",
    "field_scale",
    "strong_side",
]

REFERENCE_FIELD = "cmdragons2002"
"""The field plays are written for unless they say otherwise (``FIELD <preset>``)."""

SIDE_BAND = 0.1
"""Hysteresis band of a dynamic ``B`` coordinate's side (m): it flips when the ball is half of this past
y = 0 on the other side."""


def field_scale(reference: str | FieldGeometry, field: FieldGeometry) -> tuple[float, float, float]:
    """``(sx, sy, s)``: length ratio, width ratio and their mean, from ``reference`` to ``field``."""
    ref = get_field(reference)
    sx = field.length / ref.length
    sy = field.width / ref.width
    return sx, sy, 0.5 * (sx + sy)


def ball_side(ctx: Any, previous: int | None = None, band: float = 0.0) -> int:
    """+1 when the ball is at y >= 0, else −1; with ``previous`` the side changes only when the ball is
    ``band / 2`` past y = 0 the other way."""
    y = ctx.world.ball.y
    if previous in (1, -1) and band > 0.0:
        if previous == 1:
            return -1 if y < -0.5 * band else 1
        return 1 if y > 0.5 * band else -1
    return 1 if y >= 0.0 else -1


def strong_side(ctx: Any, tie: int | None = None) -> int:
    """The sign of y of the side with more opponents (their known goalie left out); a tie → ``tie``, or the
    ball's side when ``tie`` is None."""
    goalie = getattr(ctx, "their_goalie_id", None)
    pos = neg = 0
    for r in ctx.world.theirs:
        if goalie is not None and r.id == goalie:
            continue
        if r.y > 0.0:
            pos += 1
        elif r.y < 0.0:
            neg += 1
    if pos != neg:
        return 1 if pos > neg else -1
    return ball_side(ctx) if tie is None else tie


def _mm(value: float) -> str:
    mm = round(value * 1000.0, 6)
    return str(int(mm)) if float(mm).is_integer() else repr(mm)


@dataclass(frozen=True)
class Coord:
    """A coordinate of the play language (immutable; see the module docstring).

    Attributes:
        x: x as written, converted to metres (reference field; an offset when ``ball_relative``).
        y: y as written, in metres (before mirroring).
        side: ``"A"`` absolute, ``"B"`` ball side, ``"S"`` strong side.
        ball_relative: The point is the ball plus the offset.
        dynamic: Re-evaluated every frame (else frozen at first use, by an instance).
        reference: The reference field preset name.
    """

    x: float
    y: float
    side: str = "A"
    ball_relative: bool = False
    dynamic: bool = False
    reference: str = REFERENCE_FIELD

    def __post_init__(self) -> None:
        if self.side not in ("A", "B", "S"):
            raise ValueError(f"Coord.side must be 'A', 'B' or 'S', got {self.side!r}")
        for v in (self.x, self.y):
            if not math.isfinite(v):
                raise ValueError(f"Coord values must be finite, got ({self.x!r}, {self.y!r})")

    def side_sign(self, ctx: Any) -> int:
        """The mirror of y this frame: always +1 for ``A``."""
        if self.side == "B":
            return ball_side(ctx)
        if self.side == "S":
            return strong_side(ctx)
        return 1

    def evaluate(self, ctx: Any, sign: int | None = None) -> tuple[float, float]:
        """The point on ``ctx.field`` this frame (m, team frame), with the side ``sign`` (default: this frame's)."""
        sx, sy, _ = field_scale(self.reference, ctx.field)
        k = self.side_sign(ctx) if sign is None else sign
        x, y = self.x * sx, self.y * sy * k
        if self.ball_relative:
            b = ctx.world.ball
            x, y = b.x + x, b.y + y
        return (x, y)

    def resolve(self, ctx: Any) -> tuple[float, float]:
        """:meth:`evaluate` (stateless: freezing needs an :meth:`instance`)."""
        return self.evaluate(ctx)

    def instance(self) -> CoordInstance:
        """A fresh instance that freezes its value at first use (unless dynamic)."""
        return CoordInstance(self)

    @property
    def flags(self) -> str:
        """The letters as printed: ``"B"``, ``"SB"``, ``""`` for plain absolute."""
        if self.side == "A" and not self.ball_relative:
            return ""
        return self.side + ("B" if self.ball_relative else "")

    def format(self) -> str:
        """Canonical text, e.g. ``{ B 1100 400 }`` or ``{ BB 100 0 d }``."""
        parts = ["{"]
        if self.flags:
            parts.append(self.flags)
        parts += [_mm(self.x), _mm(self.y)]
        if self.dynamic:
            parts.append("d")
        parts.append("}")
        return " ".join(parts)

    def __str__(self) -> str:
        return self.format()


class CoordInstance:
    """A coordinate in use by one play instance: frozen at the first :meth:`resolve` unless dynamic."""

    __slots__ = ("spec", "_frozen", "_sign")

    def __init__(self, spec: Coord) -> None:
        self.spec = spec
        self._frozen: tuple[float, float] | None = None
        self._sign: int | None = None

    @property
    def frozen(self) -> tuple[float, float] | None:
        """The frozen point, or None (not used yet, or dynamic)."""
        return self._frozen

    def reset(self) -> None:
        """Forget the frozen point and the remembered side."""
        self._frozen = None
        self._sign = None

    def resolve(self, ctx: Any) -> tuple[float, float]:
        """The point this frame (m, team frame)."""
        if self._frozen is not None:
            return self._frozen
        spec = self.spec
        sign = None
        if spec.side == "B":
            sign = self._sign = ball_side(ctx, self._sign, SIDE_BAND)
        value = spec.evaluate(ctx, sign)
        if not spec.dynamic:
            self._frozen = value
        return value

    def __repr__(self) -> str:
        return f"<{self.spec.format()} frozen={self._frozen}>"


@dataclass(frozen=True)
class CircleRegion:
    """``{ C <coord> r }``: a disc around a coordinate (immutable).

    Attributes:
        center: The centre.
        radius: Radius as written, in metres (reference field; scaled by the mean ratio).
    """

    center: Coord
    radius: float

    @property
    def dynamic(self) -> bool:
        """Its centre is dynamic."""
        return self.center.dynamic

    def build(self, ctx: Any, center: tuple[float, float]) -> Circle:
        """The disc around ``center`` with the scaled radius."""
        _, _, s = field_scale(self.center.reference, ctx.field)
        return Circle(center, self.radius * s)

    def resolve(self, ctx: Any) -> Circle:
        """The disc this frame (stateless)."""
        return self.build(ctx, self.center.resolve(ctx))

    def instance(self) -> RegionInstance:
        """A fresh instance freezing its coordinates at first use."""
        return RegionInstance(self)

    def format(self) -> str:
        """Canonical text, e.g. ``{ C { B 1100 400 } 300 }``."""
        return f"{{ C {self.center.format()} {_mm(self.radius)} }}"

    def __str__(self) -> str:
        return self.format()


@dataclass(frozen=True)
class RectRegion:
    """``{ R <coord> <coord> w }``: the rectangle around the segment between two coordinates, ``w`` across
    (immutable; :meth:`Rect.from_line <playbook_agent.evaluation.Rect.from_line>`).

    Attributes:
        start: One end of the centre line.
        end: The other end.
        width: Width across the line as written, in metres (reference field; scaled by the mean ratio).
    """

    start: Coord
    end: Coord
    width: float

    @property
    def dynamic(self) -> bool:
        """One of its ends is dynamic."""
        return self.start.dynamic or self.end.dynamic

    def build(self, ctx: Any, start: tuple[float, float], end: tuple[float, float]) -> Rect:
        """The rectangle between two resolved ends with the scaled width."""
        _, _, s = field_scale(self.start.reference, ctx.field)
        return Rect.from_line(start, end, self.width * s)

    def resolve(self, ctx: Any) -> Rect:
        """The rectangle this frame (stateless)."""
        return self.build(ctx, self.start.resolve(ctx), self.end.resolve(ctx))

    def instance(self) -> RegionInstance:
        """A fresh instance freezing its coordinates at first use."""
        return RegionInstance(self)

    def format(self) -> str:
        """Canonical text, e.g. ``{ R { A 0 0 } { A 500 0 } 200 }``."""
        return f"{{ R {self.start.format()} {self.end.format()} {_mm(self.width)} }}"

    def __str__(self) -> str:
        return self.format()


class RegionInstance:
    """A region in use by one play instance: its coordinates freeze at first use unless dynamic."""

    __slots__ = ("spec", "_coords", "_frozen")

    def __init__(self, spec: CircleRegion | RectRegion) -> None:
        self.spec = spec
        coords = (spec.center,) if isinstance(spec, CircleRegion) else (spec.start, spec.end)
        self._coords = tuple(c.instance() for c in coords)
        self._frozen: Circle | Rect | None = None

    def reset(self) -> None:
        """Forget the frozen region."""
        self._frozen = None
        for c in self._coords:
            c.reset()

    def resolve(self, ctx: Any) -> Circle | Rect:
        """The region this frame (a :class:`~playbook_agent.evaluation.Circle` or ``Rect``, m)."""
        if self._frozen is not None:
            return self._frozen
        points = [c.resolve(ctx) for c in self._coords]
        region = self.spec.build(ctx, *points)
        if not self.spec.dynamic:
            self._frozen = region
        return region

    def __repr__(self) -> str:
        return f"<{self.spec.format()} frozen={self._frozen}>"
