"""Parser of the play language: lark (LALR, contextual lexer) and a checked tree → :class:`Play` builder.

:func:`parse_plays` parses a whole text and returns every play in it, or raises one :class:`PlayError` (the
first error found, with file, line, column and what was expected); nothing is returned for a text with an
error. See the package docstring for the language.
"""

from __future__ import annotations

import functools
import math
import re
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from playbook_agent.plays.coords import REFERENCE_FIELD, CircleRegion, Coord, RectRegion
from playbook_agent.plays.errors import PlayError
from playbook_agent.plays.grammar import PLAY_GRAMMAR
from playbook_agent.plays.model import DEFAULT_TIMEOUT, OUTCOMES, Play, Predicate, Role, TacticCall
from playbook_agent.plays.predicates import get_predicate, predicate_names
from playbook_agent.tactics.base import Param, TacticError, normalise_name, registered_tactics, tactic_class
from playbook_agent.tactics.oroles import check_opponent_role
from sslenv.field import get_field

__all__ = ["describe_expected", "load_plays", "parse_play", "parse_plays"]

_TERMINALS = {
    "_NL": "end of line",
    "$END": "end of file",
    "WORD": "a name",
    "PLAY_NAME": "a play name",
    "OUTCOME": "an outcome (success, failure, succeeded, failed, completed, aborted)",
    "INT": "a whole number",
    "SIGNED_NUMBER": "a number",
    "ELLIPSIS": "'...'",
    "BANG": "'!'",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "NONE": "'none'",
    "COORD_FLAGS": "a side letter (A, B, S, optionally B for ball-relative, d for dynamic)",
    "DYNAMIC": "'d'",
    "CIRCLE": "'C'",
    "RECT": "'R'",
    "INCLUDE": "'include'",
    "WEIGHT": "a weight (a number >= 0)",
    "PATH": "a file or play name",
}
_KEYWORDS = ("PLAY", "APPLICABLE", "DONE", "TIMEOUT", "FIXEDROLES", "OROLE", "ROLE", "FIELD")

# Choice words the language accepts as synonyms (tactic, parameter) → {word: canonical choice}.
_CHOICE_SYNONYMS: dict[tuple[str, str], dict[str, str]] = {("shoot", "mode"): {"true": "A", "false": "N"}}
# Tactic parameters naming one of *our* roles (pass k, shoot D k) rather than an opponent role (mark k).
_OUR_ROLE_PARAMS = {("pass", "role"), ("shoot", "role")}


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    return Lark(PLAY_GRAMMAR, parser="lalr", lexer="contextual", propagate_positions=True, maybe_placeholders=False)


def describe_expected(names: set[str] | frozenset[str] | list[str]) -> str:
    """Human words for a set of lark terminal names."""
    words = []
    for n in sorted(set(names)):
        if n in _TERMINALS:
            words.append(_TERMINALS[n])
        elif n in _KEYWORDS:
            words.append(f"'{n}'")
        elif not n.startswith("__"):
            words.append(n)
    words = sorted(set(words))
    if not words:
        return "nothing more"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _describe_token(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "_NL":
        return "end of line"
    value = str(tok.value)
    m = re.match(r"[A-Za-z0-9_\-.+]+|\S", value.strip())
    shown = m.group(0) if m else value
    return f"{shown!r}"


def _syntax_error(e: UnexpectedInput, text: str, source: str) -> PlayError:
    if isinstance(e, UnexpectedToken):
        tok = e.token
        line, column = getattr(tok, "line", None), getattr(tok, "column", None)
        if tok.type == "$END" or line is None:
            line, column = e.line if e.line and e.line > 0 else text.count("\n"), e.column if e.column else 1
        expected = set(e.expected)
        ip = getattr(e, "interactive_parser", None)
        if ip is not None:  # the exact set (LALR merges lookaheads; the lexer's set can be too wide)
            try:
                expected = set(ip.accepts()) or expected
            except Exception:  # pragma: no cover - keep the lexer's set
                pass
        reason = f"unexpected {_describe_token(tok)}; expected {describe_expected(expected)}"
    elif isinstance(e, UnexpectedCharacters):
        line, column = e.line, e.column
        rest = text[e.pos_in_stream :] if 0 <= e.pos_in_stream < len(text) else ""
        m = re.match(r"[A-Za-z0-9_\-.+]+|\S", rest)
        word = m.group(0) if m else rest[:1]
        reason = f"unexpected {word!r}; expected {describe_expected(e.allowed or set())}"
    elif isinstance(e, UnexpectedEOF):
        line, column = max(1, text.count("\n")), 1
        reason = f"unexpected end of file; expected {describe_expected(e.expected)}"
    else:  # pragma: no cover - lark has no other kinds
        line, column, reason = getattr(e, "line", None), getattr(e, "column", None), str(e)
    return PlayError(reason, source, line, column, text)


class _Builder:
    """Tree → plays, checking names and parameters; raises the first :class:`PlayError`."""

    def __init__(self, text: str, source: str) -> None:
        self.text = text
        self.source = source

    def error(self, reason: str, where: Any) -> PlayError:
        line, column = _pos(where)
        return PlayError(reason, self.source, line, column, self.text)

    # ------------------------------------------------------------------ file and play

    def build(self, tree: Tree) -> list[Play]:
        file_field = REFERENCE_FIELD
        plays: list[Play] = []
        seen: dict[str, int] = {}
        for child in tree.children:
            if child.data == "file_field":
                file_field = self.field_name(child.children[0])
                continue
            play = self.play(child, file_field)
            if play.name in seen:
                raise self.error(f"a second play named {play.name!r} (the first is on line {seen[play.name]})", child)
            seen[play.name] = play.line or 0
            plays.append(play)
        return plays

    def field_name(self, tok: Token) -> str:
        try:
            return get_field(str(tok)).name
        except ValueError as exc:
            raise self.error(str(exc), tok) from None

    def play(self, tree: Tree, file_field: str) -> Play:
        name_tok = tree.children[0]
        name = str(name_tok).strip()
        clauses = [c for c in tree.children[1:] if isinstance(c, Tree)]
        ref = file_field
        fields = [c for c in clauses if c.data == "field_decl"]
        if len(fields) > 1:
            raise self.error("a second FIELD line in this play", fields[1])
        if fields:
            ref = self.field_name(fields[0].children[0])
        applicable: list[tuple[Predicate, ...]] = []
        done: list[tuple[str, tuple[Predicate, ...]]] = []
        timeout: float | None = None
        fixed: tuple[int, ...] | None = None
        fixed_tree: Tree | None = None
        oroles: dict[int, str] = {}
        roles: list[Role] = []
        role_checks: list[tuple[int, Any, int, Token | Tree]] = []
        for c in clauses:
            kind = c.data
            # continuation lines (predicates only, right after an APPLICABLE or DONE line) continue that line:
            # their predicates are AND-ed with it (table 1 wraps a DONE line this way)
            if kind == "applicable":
                applicable.append(sum((self.conj(x) for x in c.children if isinstance(x, Tree)), ()))
            elif kind == "done":
                outcome = OUTCOMES[str(c.children[0])]
                done.append((outcome, sum((self.conj(x) for x in c.children[1:] if isinstance(x, Tree)), ())))
            elif kind == "timeout":
                if timeout is not None:
                    raise self.error("a second TIMEOUT line in this play", c)
                timeout = self.number(c.children[0])
                if not (math.isfinite(timeout) and timeout > 0):
                    raise self.error(f"TIMEOUT expects a number of seconds > 0, got {timeout:g}", c.children[0])
            elif kind == "fixedroles":
                if fixed is not None:
                    raise self.error("a second FIXEDROLES line in this play", c)
                fixed, fixed_tree = tuple(int(t) for t in c.children), c
            elif kind == "orole":
                k_tok, name_word = c.children
                k = int(k_tok)
                if k < 1:
                    raise self.error(f"OROLE expects an opponent-role number >= 1, got {k}", k_tok)
                if k in oroles:
                    raise self.error(f"a second OROLE {k} in this play", k_tok)
                try:
                    oroles[k] = check_opponent_role(str(name_word))
                except TacticError as exc:
                    raise self.error(str(exc), name_word) from None
            elif kind == "role":
                roles.append(self.role(c, len(roles) + 1, ref, role_checks))
            # field_decl handled above
        where = name_tok
        if not applicable:
            raise self.error(f"play {name!r} has no APPLICABLE line; expected at least one", where)
        if not roles:
            raise self.error(f"play {name!r} has no ROLE; expected at least one", where)
        n = len(roles)
        for own, value, _, at in role_checks:
            if not 1 <= value <= n:
                raise self.error(f"role {own} refers to role {value}, but the play has roles 1..{n}", at)
            if value == own:
                raise self.error(f"role {own} refers to itself", at)
        if fixed is not None:
            assert fixed_tree is not None
            for tok, r in zip(fixed_tree.children, fixed):
                if not 1 <= r <= n:
                    raise self.error(f"FIXEDROLES lists role {r}, but the play has roles 1..{n}", tok)
            if len(set(fixed)) != len(fixed):
                raise self.error("FIXEDROLES lists a role twice", fixed_tree)
        return Play(
            name=name,
            applicable=tuple(applicable),
            done=tuple(done),
            timeout=DEFAULT_TIMEOUT if timeout is None else timeout,
            fixed_roles=fixed or (),
            oroles=tuple(sorted(oroles.items())),
            roles=tuple(roles),
            field=ref,
            source=self.source,
            line=name_tok.line,
        )

    # ------------------------------------------------------------------ conditions

    def conj(self, tree: Tree) -> tuple[Predicate, ...]:
        return tuple(self.pred(p) for p in tree.children)

    def pred(self, tree: Tree) -> Predicate:
        kids = list(tree.children)
        negated = bool(kids) and isinstance(kids[0], Token) and kids[0].type == "BANG"
        if negated:
            kids = kids[1:]
        name_tok = kids[0]
        args = tuple(self.number(x) for x in kids[1:])
        try:
            d = get_predicate(str(name_tok))
        except KeyError:
            raise self.error(
                f"unknown predicate {str(name_tok)!r}; expected one of: {', '.join(predicate_names())}", name_tok
            ) from None
        if len(args) != d.n_args:
            if d.n_args and not args:
                reason = f"predicate {d.name!r} takes {d.n_args} parameter(s): write {d.signature()}"
            elif not d.n_args:
                reason = f"predicate {d.name!r} takes no parameters: write {d.name} without braces"
            else:
                reason = f"predicate {d.name!r} takes {d.n_args} parameter(s) ({d.signature()}), got {len(args)}"
            raise self.error(reason, name_tok)
        line, column = _pos(tree)
        return Predicate(d.name, args, negated, line, column)

    # ------------------------------------------------------------------ roles and tactics

    def role(self, tree: Tree, expected: int, ref: str, checks: list) -> Role:
        n_tok = tree.children[0]
        number = int(n_tok)
        if number != expected:
            raise self.error(
                f"expected ROLE {expected} (roles are numbered 1, 2, 3, ... in priority order), got ROLE {number}",
                n_tok,
            )
        steps: list[TacticCall | None] = []
        for s in tree.children[1:]:
            if not isinstance(s, Tree):
                continue
            if s.data == "none_step":
                if not steps:
                    raise self.error(f"role {number} starts with 'none'; expected a tactic for its first step", s)
                steps.append(None)
            else:
                steps.append(self.tactic(s, number, ref, checks))
        if not steps:
            raise self.error(f"role {number} has no tactic; expected a tactic after ROLE {number}", n_tok)
        return Role(number, tuple(steps), n_tok.line)

    def tactic(self, tree: Tree, own_role: int, ref: str, checks: list) -> TacticCall:
        items = [tree.children[0], *tree.children[1:]]
        words = []
        for it in items:
            tok = _word(it)
            if tok is None:
                break
            words.append(tok)
        cls = None
        used = 0
        for k in range(len(words), 0, -1):
            key = "_".join(normalise_name(str(w)) for w in words[:k])
            try:
                cls = tactic_class(key)
            except TacticError:
                continue
            used = k
            break
        first = words[0]
        if cls is None:
            shown = " ".join(str(w) for w in words)
            raise self.error(f"unknown tactic {shown!r}; expected one of: {', '.join(registered_tactics())}", first)
        rest = items[used:]
        params = cls.params
        args: list[Any] = []
        for i, it in enumerate(rest):
            if isinstance(it, Tree) and it.data == "ellipsis_item":
                if i != len(rest) - 1:
                    raise self.error("'...' (the default parameters) must be the last thing on the line", it)
                break
            if i >= len(params):
                raise self.error(
                    f"tactic {cls.name!r} takes at most {len(params)} parameter(s) ({cls.signature()}); "
                    f"unexpected extra parameter",
                    it,
                )
            value = self.arg(cls.name, params[i], it, ref)
            if (cls.name, params[i].name) in _OUR_ROLE_PARAMS and value is not None:
                checks.append((own_role, value, i, it))
            args.append(value)
        try:
            cls(*args)
        except TacticError as exc:
            raise self.error(f"{exc}", first) from None
        line, column = _pos(first)
        return TacticCall(cls.name, tuple(args), ref, line, column)

    def arg(self, tactic: str, p: Param, item: Any, ref: str) -> Any:
        expected = f"tactic {tactic!r} parameter {p.name!r} expects"
        kind = p.kind
        data = item.data if isinstance(item, Tree) else "word_item"
        if kind == "point":
            if data != "coord":
                raise self.error(f"{expected} a coordinate such as {{ B 1100 400 }}", item)
            return self.coord(item, ref)
        if kind == "region":
            if data not in ("circle", "rect"):
                raise self.error(f"{expected} a region {{ C <coord> r }} or {{ R <coord> <coord> w }}", item)
            return self.region(item, ref)
        if kind in ("number", "angle", "int", "role"):
            if data != "number_item":
                unit = {"number": "a length in mm", "angle": "an angle in degrees"}.get(kind, "a whole number")
                raise self.error(f"{expected} {unit}", item)
            v = self.number(item.children[0])
            if kind == "number":
                return v / 1000.0
            if kind == "angle":
                return math.radians(v)
            if not float(v).is_integer():
                raise self.error(f"{expected} a whole number, got {v:g}", item)
            if kind == "role" and v < 1:
                raise self.error(f"{expected} a role number >= 1, got {int(v)}", item)
            return int(v)
        if kind == "choice":
            if data == "word_item":
                raw = str(_word(item))
            elif data == "number_item":
                raw = str(item.children[0].children[0])
            else:
                raise self.error(f"{expected} one of {list(p.choices)}", item)
            raw = _CHOICE_SYNONYMS.get((tactic, p.name), {}).get(raw.lower(), raw)
            for candidate in (raw, raw.replace("-", "_")):
                try:
                    return p.check(tactic, candidate)
                except TacticError:
                    continue
            raise self.error(f"{expected} one of {list(p.choices)}, got {raw!r}", item)
        raise self.error(f"{expected} a value of kind {kind!r}, which the play language cannot write", item)

    def coord(self, tree: Tree, ref: str) -> Coord:
        flags = ""
        nums = []
        dynamic = False
        for k in tree.children:
            if isinstance(k, Token) and k.type == "COORD_FLAGS":
                flags = str(k)
            elif isinstance(k, Token) and k.type == "DYNAMIC":
                dynamic = True
            elif isinstance(k, Token) and k.type == "SIGNED_NUMBER":
                nums.append(self.number(k))
        if flags.endswith("d"):
            dynamic, flags = True, flags[:-1]
        flags = flags.upper()
        side = flags[0] if flags else "A"
        ball_relative = len(flags) > 1
        return Coord(nums[0] / 1000.0, nums[1] / 1000.0, side, ball_relative, dynamic, ref)

    def region(self, tree: Tree, ref: str) -> CircleRegion | RectRegion:
        kids = [k for k in tree.children if isinstance(k, Tree)]
        size_tree = kids[-1]
        size = self.number(size_tree)
        if size < 0:
            what = "radius" if tree.data == "circle" else "width"
            raise self.error(f"a region's {what} must be >= 0 mm, got {size:g}", size_tree)
        if tree.data == "circle":
            return CircleRegion(self.coord(kids[0], ref), size / 1000.0)
        return RectRegion(self.coord(kids[0], ref), self.coord(kids[1], ref), size / 1000.0)

    def number(self, node: Any) -> float:
        tok = node.children[0] if isinstance(node, Tree) else node
        v = float(str(tok))
        if not math.isfinite(v):
            raise self.error(f"expected a finite number, got {str(tok)!r}", tok)
        return v


def _word(item: Any) -> Token | None:
    if isinstance(item, Token) and item.type == "WORD":
        return item
    if isinstance(item, Tree) and item.data == "word_item":
        return item.children[0]
    return None


def _pos(where: Any) -> tuple[int | None, int | None]:
    if isinstance(where, Token):
        return where.line, where.column
    if isinstance(where, Tree):
        meta = where.meta
        if not getattr(meta, "empty", True):
            return meta.line, meta.column
        for k in where.children:
            line, column = _pos(k)
            if line is not None:
                return line, column
    return None, None


def parse_plays(text: str, source: str = "<text>") -> list[Play]:
    """Every play of ``text`` (the play language), or a :class:`PlayError` for the first mistake.

    Args:
        text: The file's text.
        source: Its name in messages (and in :attr:`Play.source`).
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    padded = text if text.endswith("\n") else text + "\n"
    try:
        tree = _lark().parse(padded)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, padded, source) from None
    return _Builder(padded, source).build(tree)


def parse_play(text: str, source: str = "<text>") -> Play:
    """The one play of ``text`` (a :class:`PlayError` when there is not exactly one)."""
    plays = parse_plays(text, source)
    if len(plays) != 1:
        raise PlayError(f"expected exactly one play, found {len(plays)}", source)
    return plays[0]


def load_plays(path: str | Path) -> list[Play]:
    """Every play of the file ``path``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise PlayError(f"cannot read the play file: {exc.strerror or exc}", str(p)) from None
    return parse_plays(text, str(p))
