"""The play language of CMDragons'02 (paper §3.1, table 1; SPEC §12): parser, syntax tree, coordinates,
predicates, canonical printer and playbooks.

Quick use::

    from playbook_agent.plays import load_playbook, parse_plays
    plays = parse_plays(open("plays/table1.play").read(), "plays/table1.play")
    book = load_playbook("plays/example.plb")          # Playbook(plays, weights)

Files and lines
===============

Plays live in text files (``*.play``, one or more plays each); a playbook (``*.plb``) lists play files with
weights (see :mod:`playbook_agent.plays.playbook`). The grammar is a lark LALR(1) grammar
(:mod:`playbook_agent.plays.grammar`) with a contextual lexer. The language is line-oriented:

* ``#`` starts a comment to the end of the line; blank lines and indentation mean nothing; spaces and tabs
  separate words.
* Keywords are upper case: ``PLAY APPLICABLE DONE TIMEOUT FIXEDROLES OROLE ROLE FIELD``. Names (predicates,
  tactics, opponent roles) are case-insensitive and hyphens, underscores and spaces in tactic names are the
  same (``in-their-corner`` = ``in_their_corner``, ``receive pass`` = ``receive_pass``).
* Numbers: ``12``, ``-700``, ``0.5``, ``1e3``. Lengths are millimetres, angles degrees, times seconds.

A file is an optional ``FIELD <preset>`` line (the reference field of all its plays) and then plays::

    PLAY <name to the end of the line>
    FIELD <preset>                     # optional: the field the play's mm are written for (default cmdragons2002)
    APPLICABLE <pred> <pred> ...       # one or more; predicates on a line AND-ed, the lines OR-ed
    DONE <outcome> <pred> <pred> ...   # zero or more; the first line that holds (file order) ends the play
    TIMEOUT <seconds>                  # optional, default 25
    FIXEDROLES r r r r                 # optional: role numbers (each at most once), for fixed assignment
    OROLE <k> <opponent-role>          # optional: best_shot, most_downfield, most_upfield, closest_to_ball,
                                       #   closest_to_shot, best_pass, goalie
    ROLE <n> [<tactic> <params>]       # n = 1, 2, 3, ... in order (role 1 the most important)
      <tactic> <params>                # the role's sequence: one step per line
      none                             # this step keeps the previous step's tactic

The play name is the rest of the ``PLAY`` line up to a ``#``, with the outer spaces stripped; names are unique
in a file and in a playbook. The clauses may come in any order; at least one ``APPLICABLE`` and one ``ROLE``
are required. Outcomes:
``success`` / ``succeeded``, ``failure`` / ``failed``, ``completed``, ``aborted`` (stored as the canonical
``succeeded``, ``failed``, ``completed``, ``aborted``).

**Continuation lines.** A line made only of predicates directly after an ``APPLICABLE`` or ``DONE`` line (or
after another such continuation line) continues that line: its predicates are AND-ed with it. Table 1 of the
paper, as its text comes out of the PDF, prints ``!in-their-corner`` alone on the line after ``DONE success
!offense their-side``; it is read as the wrapped end of that line (``DONE success !offense their-side
!in-their-corner``). Read as a separate OR-ed line instead, the play would end "successfully" the moment the
ball left the corner, before its cross could happen, so the paper's sequence (pass, receive, pass, receive,
shoot) could never run.

Predicates
==========

Written bare (``offense``), negated with ``!`` (``!offense``), parameterised in braces
(``{ball_x_gt -700}``, ``!{ball_absy_lt 300}``). Every predicate of a condition is evaluated every frame
(no short-circuit), so the hysteresis memories follow the ball. Evaluation inputs
(:mod:`playbook_agent.plays.predicates`): the frame's :class:`~playbook_agent.tactics.TacticContext` (team
frame: our goal at −x; ``ctx.possession`` from the team's possession tracker: a team is at the ball within
0.18 m, the ball is ours after 0.2 s alone there, theirs after 0.3 s), a :class:`GameState` (referee command,
our team, the set piece a ``NORMAL_START`` follows, whether the ball is in play;
:meth:`GameState.from_referee` builds it frame by frame) and the team's :class:`PredicateState` (one
:class:`~playbook_agent.evaluation.Hysteresis` per predicate and threshold; band 0.1 m: ``x > t`` turns on at
``t`` and off below ``t − 0.1``, ``x < t`` on at ``t`` and off above ``t + 0.1``).

==========================  ============================================================================
``offense``                 our ball, or a loose ball on their side (``their_side``)
``defense``                 not ``offense``
``our_ball``                possession is ours
``their_ball``              possession is theirs
``loose_ball``              possession is nobody's
``our_side``                ball x < 0 (hysteresis)
``their_side``              ball x > 0 (hysteresis; near x = 0 both sides may hold for up to 0.1 m)
``midfield``                |ball x| < 1/3 of the half length (the middle third; hysteresis)
``in_their_corner``         ball x > 2/3 of the half length and |ball y| > 0.55 of the half width
                            (within 1/3 half length of their goal line and 0.45 half width of a touch
                            line; hysteresis on both)
``in_our_corner``           the same at our end (x < −2/3 of the half length)
``our_kickoff``             referee ``PREPARE_KICKOFF`` for us, or the ``NORMAL_START`` after it until the
                            ball is in play; ``their_kickoff`` for them
``our_penalty``             the same with ``PREPARE_PENALTY``; ``their_penalty`` for them
``our_freekick``            ``DIRECT_FREE`` for us before the ball is in play; ``their_freekick`` for them
``{ball_x_gt a}``           ball x > a mm (a scaled by the field length ratio; hysteresis)
``{ball_x_lt a}``           ball x < a mm
``{ball_absy_gt a}``        |ball y| > a mm (a scaled by the field width ratio; hysteresis)
``{ball_absy_lt a}``        |ball y| < a mm
``{n_opponents_our_side a}`` at least a opponents (a count, not mm) have x < 0
==========================  ============================================================================

More predicates (the opponent model's) are added with :func:`register_predicate` before the plays using
them are parsed; an unknown name is a parse error.

Tactics and parameters
======================

A step is a tactic name, written with spaces (as the paper prints them: ``position for pass``,
``receive pass``, ``defend lane``) or underscores, followed by its parameters (SPEC §11). Multi-word names are
resolved against the tactic registry by the longest match of the leading words. Parameters by kind: lengths
(``number``) in mm (stored in metres: ``block 300 700 1`` → ``(0.3, 0.7, 1)``), angles in degrees (stored in
radians), integers and role numbers, choice words (``shoot A|N|D k``, ``mark k our_goal``), points as
coordinates and regions as below. ``...`` as the last parameter means "the remaining parameters take this
tactic's defaults" (``defend lane ...``); omitted trailing parameters default too. ``shoot true`` is
``shoot A`` (aim), ``shoot false`` is ``shoot N``; bare ``shoot`` aims. ``pass k`` and ``shoot D k`` must
name another role of the play. Counts and types are checked by the tactic itself
(:meth:`~playbook_agent.tactics.Tactic.check_params`); any error is a parse error.

Coordinates and regions
=======================

``{ x y }`` (mm) is absolute; a leading letter chooses the side convention: ``A`` absolute, ``B`` y mirrored
to the ball's side, ``S`` y mirrored to the opponents' strong side (more opponents, their goalie left out;
tie → ball side). A second ``B`` (``BB``, ``AB``, ``SB``) makes the point relative to the ball. A ``d`` after
the numbers (``{ B 1100 400 d }``) or glued to the letters (``{ Bd 1100 400 }``) makes it dynamic
(re-evaluated every frame); otherwise it is frozen at first use — per play instance
(:meth:`TacticCall.instantiate` gives each tactic fresh :class:`~playbook_agent.plays.coords.CoordInstance`
copies). Regions: circle ``{ C <coord> r }`` (also ``c``, as the paper prints it) and rectangle
``{ R <coord> <coord> w }`` (the band of width w around the segment between the two points).

Fields: a play is written for its reference field (``cmdragons2002`` unless ``FIELD <preset>``); on another
field x is scaled by the length ratio, y by the width ratio, and radii, widths and tactic length parameters
by the mean of the two ratios (:func:`~playbook_agent.plays.coords.field_scale`).

Playbooks
=========

A ``.plb`` file has one entry per line: ``include <file>`` (every play of a ``.play`` file with weight 1, or
another ``.plb`` with its weights), ``<weight> <file>`` (the same with that weight; for a ``.plb`` its weights
are multiplied), ``<weight> <play name>`` (the weight of a play some line includes). Paths are relative to
the ``.plb``; include cycles and duplicate play names are errors. :func:`load_playbook` returns a
:class:`Playbook` (``plays``, ``weights``); a ``.play`` path gives its plays with weight 1.

Errors
======

Every syntax, name or parameter error raises :class:`PlayError` (a ``ValueError``) whose message is
``file:line:column: what is wrong; expected ...`` followed by the line and a caret. A text or playbook with
an error returns nothing (no half-loaded playbook).

Canonical form
==============

:func:`format_play` prints a play back (keywords upper case, names with underscores, one line per OR-ed
conjunction, numbers in mm); ``parse_plays(format_plays(plays)) == plays``.

Roles and robots: :meth:`Play.roles_for` keeps the highest-priority roles for fewer robots.
"""

from __future__ import annotations

from playbook_agent.plays.coords import (
    REFERENCE_FIELD,
    CircleRegion,
    Coord,
    CoordInstance,
    RectRegion,
    RegionInstance,
    ball_side,
    field_scale,
    strong_side,
)
from playbook_agent.plays.errors import PlayError
from playbook_agent.plays.formatter import format_play, format_plays
from playbook_agent.plays.model import DEFAULT_TIMEOUT, OUTCOMES, Play, Predicate, Role, TacticCall
from playbook_agent.plays.parser import load_plays, parse_play, parse_plays
from playbook_agent.plays.playbook import Playbook, load_playbook, parse_playbook
from playbook_agent.plays.predicates import (
    GameState,
    PredicateConfig,
    PredicateEnv,
    PredicateState,
    evaluate_condition,
    evaluate_conjunctions,
    evaluate_predicate,
    get_predicate,
    predicate_names,
    register_predicate,
)

__all__ = [
    "DEFAULT_TIMEOUT",
    "OUTCOMES",
    "REFERENCE_FIELD",
    "CircleRegion",
    "Coord",
    "CoordInstance",
    "GameState",
    "Play",
    "PlayError",
    "Playbook",
    "Predicate",
    "PredicateConfig",
    "PredicateEnv",
    "PredicateState",
    "RectRegion",
    "RegionInstance",
    "Role",
    "TacticCall",
    "ball_side",
    "evaluate_condition",
    "evaluate_conjunctions",
    "evaluate_predicate",
    "field_scale",
    "format_play",
    "format_plays",
    "get_predicate",
    "load_playbook",
    "load_plays",
    "parse_play",
    "parse_playbook",
    "parse_plays",
    "predicate_names",
    "register_predicate",
    "strong_side",
]
