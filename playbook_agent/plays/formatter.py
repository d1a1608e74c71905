"""Print plays in the canonical form of the play language; ``parse_plays(format_plays(p)) == p``.

Canonical form: keywords upper case; one ``APPLICABLE`` line per OR-ed conjunction and one ``DONE`` line per
``(outcome, conjunction)`` (no continuation lines); outcomes ``success`` / ``failure`` / ``completed`` /
``aborted``; predicate and tactic names with underscores; ``TIMEOUT`` only when it is not the default;
``FIELD`` only when the reference field is not the 2002 field; the first step of a role on its ``ROLE`` line,
the others indented by two spaces; numbers in millimetres (angles in degrees), integers without a decimal
point; coordinates with their letters (``{ B 1100 400 }``, ``{ 0 0 }`` for a plain absolute one) and a
trailing ``d`` when dynamic; regions as ``{ C <coord> r }`` / ``{ R <coord> <coord> w }``.
"""

from __future__ import annotations

from collections.abc import Iterable

from playbook_agent.plays.coords import REFERENCE_FIELD
from playbook_agent.plays.model import DEFAULT_TIMEOUT, Conjunction, Play, TacticCall

__all__ = ["format_play", "format_plays"]

_OUTCOME_WORDS = {"succeeded": "success", "failed": "failure", "completed": "completed", "aborted": "aborted"}


def _conj(conj: Conjunction) -> str:
    return " ".join(p.format() for p in conj)


def _step(call: TacticCall | None) -> str:
    return "none" if call is None else call.format()


def _seconds(t: float) -> str:
    return str(int(t)) if float(t).is_integer() else repr(float(t))


def format_play(play: Play) -> str:
    """One play's canonical text (ends with a newline)."""
    lines = [f"PLAY {play.name}"]
    if play.field != REFERENCE_FIELD:
        lines.append(f"FIELD {play.field}")
    lines += [f"APPLICABLE {_conj(c)}" for c in play.applicable]
    lines += [f"DONE {_OUTCOME_WORDS[o]} {_conj(c)}" for o, c in play.done]
    if play.timeout != DEFAULT_TIMEOUT:
        lines.append(f"TIMEOUT {_seconds(play.timeout)}")
    if play.fixed_roles:
        lines.append("FIXEDROLES " + " ".join(str(r) for r in play.fixed_roles))
    lines += [f"OROLE {k} {name}" for k, name in play.oroles]
    for role in play.roles:
        lines.append(f"ROLE {role.number} {_step(role.steps[0])}")
        lines += [f"  {_step(s)}" for s in role.steps[1:]]
    return "\n".join(lines) + "\n"


def format_plays(plays: Iterable[Play]) -> str:
    """Several plays, separated by blank lines."""
    return "\n".join(format_play(p) for p in plays)
