"""Playbooks: the plays a team may choose from, with their weights (SPEC §12, §14).

A playbook file (``.plb``) has one entry per line (``#`` comments, blank lines allowed)::

    include offense.play          # every play of the file, weight 1
    2.5 corner.play               # every play of the file, weight 2.5
    0.5 Naive Offense             # the weight of a play included by another line, by its name
    include defense.plb           # another playbook (its weights as given there)
    2 extra.plb                   # another playbook, its weights multiplied by 2

Paths are relative to the playbook's folder. The text after the weight is a file when it names an existing
file or ends with ``.play`` / ``.plb``, otherwise a play name (exactly as after ``PLAY``, case and spacing
aside); name entries are applied after every file is read, so they may come before the line that brings the
play in. Weights are numbers >= 0. A play name may appear once in a playbook; include cycles are errors.

:func:`load_playbook` reads everything into local values first and returns a new immutable
:class:`Playbook` only when all of it parsed: a playbook with an error (in it, or in any file it includes)
raises a :class:`~playbook_agent.plays.errors.PlayError` and never half-loads.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from lark import Lark, Token
from lark.exceptions import UnexpectedInput

from playbook_agent.plays.errors import PlayError
from playbook_agent.plays.grammar import PLAYBOOK_GRAMMAR
from playbook_agent.plays.model import Play
from playbook_agent.plays.parser import _syntax_error, load_plays, parse_plays

__all__ = ["Playbook", "load_playbook", "parse_playbook", "parse_plays", "load_plays"]


@dataclass(frozen=True)
class Playbook:
    """Plays and their weights (parallel tuples, in file order).

    Attributes:
        plays: The plays.
        weights: Their weights (>= 0).
        source: The playbook file (or ``"<text>"``).
    """

    plays: tuple[Play, ...]
    weights: tuple[float, ...]
    source: str = "<text>"

    def __post_init__(self) -> None:
        if len(self.plays) != len(self.weights):
            raise ValueError(f"{len(self.plays)} plays but {len(self.weights)} weights")
        names = [p.name for p in self.plays]
        if len(set(names)) != len(names):
            raise ValueError(f"play names must be unique in a playbook, got {names}")
        for w in self.weights:
            if not (math.isfinite(w) and w >= 0):
                raise ValueError(f"weights must be finite and >= 0, got {w!r}")

    @classmethod
    def of(cls, plays: list[Play] | tuple[Play, ...], weight: float = 1.0, source: str = "<text>") -> Playbook:
        """Every play with the same weight."""
        return cls(tuple(plays), tuple(float(weight) for _ in plays), source)

    def __len__(self) -> int:
        return len(self.plays)

    def __iter__(self) -> Iterator[Play]:
        return iter(self.plays)

    @property
    def names(self) -> tuple[str, ...]:
        """The play names."""
        return tuple(p.name for p in self.plays)

    def play(self, name: str) -> Play:
        """The play called ``name``."""
        for p in self.plays:
            if p.name == name:
                return p
        raise KeyError(f"no play {name!r} in the playbook; plays: {list(self.names)}")

    def weight(self, name: str) -> float:
        """The weight of the play called ``name``."""
        return self.weights[self.names.index(self.play(name).name)]

    def as_dict(self) -> dict[str, float]:
        """Play name → weight."""
        return dict(zip(self.names, self.weights))


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    return Lark(PLAYBOOK_GRAMMAR, parser="lalr", lexer="contextual", propagate_positions=True)


def _name_key(name: str) -> str:
    return " ".join(name.lower().split())


class _Loader:
    def __init__(self) -> None:
        self.stack: list[Path] = []

    def load(self, path: Path) -> list[tuple[Play, float, str, int, int]]:
        """(play, weight, file, line, column) per play, name entries applied."""
        real = path.resolve()
        if real in self.stack:
            chain = " -> ".join(str(p) for p in [*self.stack, real])
            raise PlayError(f"include cycle: {chain}", str(path))
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise PlayError(f"cannot read the playbook: {exc.strerror or exc}", str(path)) from None
        self.stack.append(real)
        try:
            return self.parse(text, str(path), path.parent)
        finally:
            self.stack.pop()

    def parse(self, text: str, source: str, folder: Path) -> list[tuple[Play, float, str, int, int]]:
        padded = text if text.endswith("\n") else text + "\n"
        try:
            tree = _lark().parse(padded)
        except UnexpectedInput as exc:
            raise _syntax_error(exc, padded, source) from None
        entries: list[tuple[Play, float, str, int, int]] = []
        by_name: dict[str, int] = {}
        named: list[tuple[str, float, Token]] = []

        def fail(reason: str, tok: Token) -> PlayError:
            return PlayError(reason, source, tok.line, tok.column, padded)

        for entry in tree.children:
            if entry.data == "include":
                weight, target = 1.0, entry.children[-1]
            else:
                wtok, target = entry.children
                weight = float(str(wtok))
                if not (math.isfinite(weight) and weight >= 0):
                    raise fail(f"a weight must be a number >= 0, got {str(wtok)}", wtok)
            ref = str(target).strip()
            path = folder / ref
            is_file = path.is_file() or ref.lower().endswith((".play", ".plb"))
            if not is_file:
                if entry.data == "include":
                    raise fail(f"cannot include {ref!r}: no such file (relative to {folder})", target)
                named.append((ref, weight, target))
                continue
            if not path.is_file():
                raise fail(f"no such file {ref!r} (relative to {folder})", target)
            try:
                if path.suffix.lower() == ".plb":
                    items = [(p, w * weight, f, li, co) for p, w, f, li, co in self.load(path)]
                else:
                    items = [(p, weight, str(path), p.line or 0, 1) for p in load_plays(path)]
            except PlayError as exc:
                raise exc.with_note(f"included from {source}:{target.line}:{target.column}") from None
            for item in items:
                key = _name_key(item[0].name)
                if key in by_name:
                    first = entries[by_name[key]]
                    raise fail(
                        f"play {item[0].name!r} (from {item[2]}:{item[3]}) is already in the playbook "
                        f"(from {first[2]}:{first[3]}); play names must be unique",
                        target,
                    )
                by_name[key] = len(entries)
                entries.append(item)
        for name, weight, tok in named:
            key = _name_key(name)
            if key not in by_name:
                known = ", ".join(repr(e[0].name) for e in entries) or "none"
                raise fail(
                    f"no file or play named {name!r}; expected a .play/.plb file or one of the plays: {known}", tok
                )
            p, _, f, li, co = entries[by_name[key]]
            entries[by_name[key]] = (p, weight, f, li, co)
        return entries


def load_playbook(path: str | Path) -> Playbook:
    """The playbook file ``path`` (``.plb``; a ``.play`` file gives its plays with weight 1).

    Raises:
        PlayError: for any error in the playbook or the files it includes (nothing is loaded).
    """
    p = Path(path)
    if p.suffix.lower() == ".play":
        return Playbook.of(load_plays(p), 1.0, str(p))
    entries = _Loader().load(p)
    if not entries:
        raise PlayError("the playbook has no plays; expected 'include <file>' or '<weight> <file>' lines", str(p))
    return Playbook(tuple(e[0] for e in entries), tuple(e[1] for e in entries), str(p))


def parse_playbook(text: str, folder: str | Path = ".", source: str = "<text>") -> Playbook:
    """A playbook from its text; paths are relative to ``folder``."""
    entries = _Loader().parse(text, source, Path(folder))
    if not entries:
        raise PlayError("the playbook has no plays; expected 'include <file>' or '<weight> <file>' lines", source)
    return Playbook(tuple(e[0] for e in entries), tuple(e[1] for e in entries), source)
