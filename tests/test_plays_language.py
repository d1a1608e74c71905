"""The play language (SPEC §12): table 1 of the paper parses as printed, errors name file/line/column,
canonical printing round-trips, coordinates and regions resolve (A/B/S, ball-relative, dynamic, frozen,
scaled between fields), every predicate on synthetic worlds with its hysteresis, playbooks with weights."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

from playbook_agent.evaluation import Circle, Rect
from playbook_agent.plays import (
    CircleRegion,
    Coord,
    GameState,
    Play,
    Playbook,
    PlayError,
    Predicate,
    PredicateState,
    RectRegion,
    Role,
    TacticCall,
    evaluate_condition,
    evaluate_predicate,
    field_scale,
    format_play,
    format_plays,
    get_predicate,
    load_playbook,
    load_plays,
    parse_play,
    parse_playbook,
    parse_plays,
    predicate_names,
    register_predicate,
    strong_side,
)
from playbook_agent.plays.predicates import _PREDICATES
from playbook_agent.tactics import TacticContext
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.types import RefereeCommand, RefereeState, Team

PLAYS_DIR = Path(__file__).resolve().parents[1] / "plays"
F2002 = get_field("cmdragons2002")
FB = get_field("division_b")

# Table 1 exactly as the paper's text prints it (from the PDF; the blank lines are the extraction's).
TABLE1 = """PLAY Naive Offense

APPLICABLE offense

DONE failure !offense

FIXEDROLES 1 3 4 2

ROLE 1 shoot true

ROLE 2 block 300 700 1

ROLE 3 defend lane ...

ROLE 4 block 900 1400 -1

PLAY Corner Out and Cross

APPLICABLE offense in-their-corner

DONE success !offense their-side

!in-their-corner

DONE failure !offense

FIXEDROLES 1 3 4 2

ROLE 1 pass 2

block 900 1400 -1

ROLE 2 position for pass { c { B 1100 400 } 300 }
receive pass

pass 3

ROLE 3 position for pass { c { B 1100 -400 } 300 }
none

none

receive pass

shoot

ROLE 4 block 300 700 1
"""


# --------------------------------------------------------------------------------------------- synthetic worlds


def _robot(i: int, x: float, y: float) -> RobotState:
    return RobotState(x, y, 0.0, 0.0, 0.0, 0.0, True, 0.0, i)


def _ctx(
    ball=(0.0, 0.0), ours=((-1.2, 0.0),), theirs=((1.2, 0.0),), field=F2002, possession="loose", goalie=None, t=0.0
) -> TacticContext:
    world = WorldModel(
        t,
        tuple(_robot(i, *p) for i, p in enumerate(ours)),
        tuple(_robot(i, *p) for i, p in enumerate(theirs)),
        BallState(ball[0], ball[1], 0.0, 0.0, True, 0.0),
        Team.BLUE,
        field,
    )
    return TacticContext(world=world, field=field, specs={}, possession=possession, their_goalie_id=goalie)


def _pred(text: str) -> Predicate:
    """One predicate parsed from its text."""
    play = parse_play(f"PLAY p\nAPPLICABLE {text}\nROLE 1 stop\n")
    (conj,) = play.applicable
    (p,) = conj
    return p


def _holds(text: str, ctx, game=None, state=None, reference="cmdragons2002") -> bool:
    return evaluate_predicate(_pred(text), ctx, game, state, reference)


# --------------------------------------------------------------------------------------------- 1. table 1


def _check_table1(plays: list[Play]) -> None:
    naive, corner = plays
    assert naive.name == "Naive Offense"
    assert naive.applicable == ((Predicate("offense"),),)
    assert naive.done == (("failed", (Predicate("offense", negated=True),)),)
    assert naive.timeout == 25.0 and naive.fixed_roles == (1, 3, 4, 2) and naive.oroles == ()
    assert [r.number for r in naive.roles] == [1, 2, 3, 4]
    assert naive.roles[0].steps == (TacticCall("shoot", ("A",)),)  # shoot true = aim
    assert naive.roles[1].steps == (TacticCall("block", (0.3, 0.7, 1)),)
    assert naive.roles[1].steps[0].args == pytest.approx((0.3, 0.7, 1))
    assert isinstance(naive.roles[1].steps[0].args[2], int)
    assert naive.roles[2].steps == (TacticCall("defend_lane", ()),)  # "..." = the defaults
    assert naive.roles[3].steps == (TacticCall("block", (0.9, 1.4, -1)),)

    assert corner.name == "Corner Out and Cross"
    assert corner.applicable == ((Predicate("offense"), Predicate("in_their_corner")),)
    assert corner.done == (
        # the continuation line '!in-their-corner' continues (AND) the DONE success line it wraps
        ("succeeded", (Predicate("offense", negated=True), Predicate("their_side"),
                       Predicate("in_their_corner", negated=True))),
        ("failed", (Predicate("offense", negated=True),)),
    )  # fmt: skip
    assert corner.fixed_roles == (1, 3, 4, 2)
    r1, r2, r3, r4 = corner.roles
    assert r1.steps == (TacticCall("pass", (2,)), TacticCall("block", (0.9, 1.4, -1)))
    region2 = CircleRegion(Coord(1.1, 0.4, "B"), 0.3)
    region3 = CircleRegion(Coord(1.1, -0.4, "B"), 0.3)
    assert r2.steps == (
        TacticCall("position_for_pass", (region2,)),
        TacticCall("receive_pass"),
        TacticCall("pass", (3,)),
    )
    assert r3.steps == (
        TacticCall("position_for_pass", (region3,)),
        None,
        None,
        TacticCall("receive_pass"),
        TacticCall("shoot"),
    )
    assert r4.steps == (TacticCall("block", (0.3, 0.7, 1)),)
    assert corner.n_steps == 5
    # `none` keeps the previous tactic; past its end a role keeps its last tactic
    assert r3.call_at(1) == r3.call_at(2) == r3.steps[0] and r3.call_at(3).name == "receive_pass"
    assert not r3.changes_at(1) and r3.changes_at(3)
    assert r1.call_at(4).name == "block" and r4.call_at(3).name == "block"
    assert corner.roles[1].steps[0].ball is False and r1.steps[0].ball is True


def test_table1_parses_exactly_as_printed():
    _check_table1(parse_plays(TABLE1, "table1"))


def test_table1_file_under_plays_parses():
    plays = load_plays(PLAYS_DIR / "table1.play")
    _check_table1(plays)
    assert plays == parse_plays(TABLE1)
    assert plays[1].source.endswith("table1.play") and plays[1].line is not None


def test_table1_circle_region_resolves_by_ball_side_on_the_2002_field():
    corner = parse_plays(TABLE1)[1]
    region = corner.roles[1].steps[0].args[0]
    for ball_y, sign in ((0.5, 1), (0.0, 1), (-0.3, -1)):
        c = region.resolve(_ctx(ball=(1.0, ball_y)))
        assert isinstance(c, Circle)
        assert c.center == pytest.approx((1.1, 0.4 * sign)) and c.radius == pytest.approx(0.3)
    # role 3's circle is on the other side of the ball
    c3 = corner.roles[2].steps[0].args[0].resolve(_ctx(ball=(1.0, 0.5)))
    assert c3.center == pytest.approx((1.1, -0.4))


def test_table1_plays_instantiate_as_tactics():
    corner = parse_plays(TABLE1)[1]
    for role in corner.roles:
        for call in role.steps:
            if call is not None:
                tactic = call.instantiate(F2002)
                assert tactic.name == call.name
    block = corner.roles[3].steps[0].instantiate()
    assert (block.dmin, block.dmax, block.side) == pytest.approx((0.3, 0.7, 1))
    shoot = parse_plays(TABLE1)[0].roles[0].steps[0].instantiate()
    assert shoot.mode == "A"


# --------------------------------------------------------------------------------------------- 2. errors

ERRORS = [
    # (text, line, column, words in the message)
    ("PLAY p\nAPPLICABLE offense\nDONE offense\nROLE 1 stop\n", 3, 6, ["outcome", "success"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 dance 3\n", 3, 8, ["unknown tactic 'dance'", "position_for_pass"]),
    ("PLAY p\nAPPLICABLE offence\nROLE 1 stop\n", 2, 12, ["unknown predicate 'offence'", "offense"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 block 300 700 1 4\n", 3, 24, ["at most 3 parameter", "block"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 position for pass 300\n", 3, 26, ["expects a region"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 pass { 100 200 }\n", 3, 13, ["expects a whole number"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 position for pass\n", 3, 8, ["needs parameter 'region'"]),
    ("PLAY p\nAPPLICABLE ball_x_gt\nROLE 1 stop\n", 2, 12, ["takes 1 parameter", "{ball_x_gt a}"]),
    ("PLAY p\nAPPLICABLE {offense 3}\nROLE 1 stop\n", 2, 13, ["takes no parameters"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 2 stop\n", 3, 6, ["expected ROLE 1"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 none\n", 3, 8, ["starts with 'none'"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 pass 5\nROLE 2 stop\n", 3, 13, ["refers to role 5", "1..2"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 pass 1\nROLE 2 stop\n", 3, 13, ["refers to itself"]),
    ("PLAY p\nAPPLICABLE offense\nOROLE 1 tallest\nROLE 1 stop\n", 3, 9, ["tallest", "best_shot"]),
    ("PLAY p\nAPPLICABLE offense\nFIXEDROLES 1 3\nROLE 1 stop\n", 3, 14, ["FIXEDROLES lists role 3"]),
    ("PLAY p\nFIELD division_c\nAPPLICABLE offense\nROLE 1 stop\n", 2, 7, ["division_c", "division_b"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 position for pass { c { B 1 2 } 300\n", 3, 43, ["'}'"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 block ... 300\n", 3, 14, ["'...'", "last"]),
    ("PLAY p\nDONE failure defense\nROLE 1 stop\n", 1, 6, ["no APPLICABLE"]),
    ("PLAY p\nAPPLICABLE offense\n", 1, 6, ["no ROLE"]),
    ("PLAY p\nAPPLICABLE offense @\nROLE 1 stop\n", 2, 20, ["unexpected '@'"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 mark 1 sideways\n", 3, 15, ["one of", "our_goal"]),
    ("PLAY p\nAPPLICABLE offense\nTIMEOUT 5\nTIMEOUT 6\nROLE 1 stop\n", 4, 1, ["second TIMEOUT"]),
    ("PLAY p\nAPPLICABLE offense\nTIMEOUT -5\nROLE 1 stop\n", 3, 9, ["TIMEOUT expects"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 shoot D\n", 3, 8, ["deflecting role"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 stop\nPLAY p\nAPPLICABLE offense\nROLE 1 stop\n", 4, 1, ["second play"]),
    ("APPLICABLE offense\n", 1, 1, ["unexpected 'APPLICABLE'", "'PLAY'"]),
    ("PLAY p\nAPPLICABLE offense\nROLE one stop\n", 3, 6, ["a whole number"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 position { X 1 2 }\n", 3, 19, ["side letter"]),
    ("PLAY p\nAPPLICABLE offense\nROLE 1 position for pass { C { 1 2 } -5 }\n", 3, 38, ["radius must be >= 0"]),
]


@pytest.mark.parametrize(("text", "line", "column", "words"), ERRORS)
def test_errors_give_file_line_column_and_what_was_expected(text, line, column, words):
    with pytest.raises(PlayError) as info:
        parse_plays(text, "bad.play")
    err = info.value
    assert isinstance(err, ValueError)
    assert (err.line, err.column) == (line, column), str(err)
    message = str(err)
    assert message.startswith(f"bad.play:{line}:{column}: "), message
    for w in words:
        assert w in message, message
    assert "^" in message  # the offending line is shown with a caret


def test_a_text_with_an_error_never_half_loads(tmp_path):
    good = parse_plays(TABLE1)
    broken = TABLE1 + "\nPLAY Third\nAPPLICABLE offense\nROLE 1 kick\n"
    with pytest.raises(PlayError, match="unknown tactic 'kick'"):
        parse_plays(broken)
    path = tmp_path / "broken.play"
    path.write_text(broken)
    with pytest.raises(PlayError) as info:
        load_plays(path)
    assert info.value.source == str(path) and info.value.line == TABLE1.count("\n") + 4
    assert parse_plays(TABLE1) == good
    with pytest.raises(PlayError, match="cannot read"):
        load_plays(tmp_path / "missing.play")


def test_comments_blank_lines_indentation_and_crlf():
    text = (
        "# header\r\n\r\nPLAY  Spaced   Name   # trailing comment\r\n"
        "   APPLICABLE offense   # why\r\n\t# a comment line\r\n"
        "ROLE 1 shoot\r\n    none\r\n  pass 2 # passing\r\nROLE 2 receive-pass"
    )
    (play,) = parse_plays(text)
    assert play.name == "Spaced   Name"
    assert play.roles[0].steps == (TacticCall("shoot"), None, TacticCall("pass", (2,)))
    assert play.roles[1].steps == (TacticCall("receive_pass"),)
    assert parse_plays("") == [] and parse_plays("# nothing\n\n") == []


def test_names_case_hyphens_underscores_and_multiword_tactics():
    a = parse_play("PLAY p\nAPPLICABLE In-Their_Corner\nROLE 1 Position For Pass { C { 0 0 } 100 }\n")
    b = parse_play("PLAY p\nAPPLICABLE in_their_corner\nROLE 1 position_for_pass { C { 0 0 } 100 }\n")
    c = parse_play("PLAY p\nAPPLICABLE in-their-corner\nROLE 1 position-for pass { C { 0 0 } 100 }\n")
    assert a == b == c
    # longest match: `position` is a tactic too, but `position for pass` wins
    d = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1 position { 100 200 } 90\n")
    assert d.roles[0].steps[0] == TacticCall("position", (Coord(0.1, 0.2), math.radians(90)))
    # choice words: hyphens for underscores, any case; shoot true/false
    e = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1 shoot false\nROLE 2 mark 1 Their-Goal\nROLE 3 shoot d 1\n")
    assert e.roles[0].steps[0].args == ("N",)
    assert e.roles[1].steps[0].args == (1, "their_goal")
    assert e.roles[2].steps[0].args == ("D", 1)


def test_file_field_and_play_field_and_oroles():
    text = (
        "FIELD division_b\nPLAY a\nAPPLICABLE offense\nROLE 1 stop\n"
        "PLAY b\nFIELD cmdragons2002\nAPPLICABLE offense\nOROLE 2 Closest-To-Ball\nROLE 1 mark 2\n"
    )
    a, b = parse_plays(text)
    assert a.field == "division_b" and b.field == "cmdragons2002"
    assert b.oroles == ((2, "closest_to_ball"),) and b.opponent_roles == {2: "closest_to_ball"}


# --------------------------------------------------------------------------------------------- 3. round trip


def _example_plays() -> list[Play]:
    plays = []
    for name in ("table1.play", "examples.play", "division_b.play"):
        plays += load_plays(PLAYS_DIR / name)
    return plays


def _generated_play_texts(n: int, seed: int = 7) -> list[str]:
    """Random but valid plays from the language's pieces."""
    rng = random.Random(seed)
    preds0 = [n for n in predicate_names() if get_predicate(n).n_args == 0]
    preds1 = [n for n in predicate_names() if get_predicate(n).n_args == 1]

    def pred() -> str:
        bang = "!" if rng.random() < 0.3 else ""
        if rng.random() < 0.3:
            return f"{bang}{{{rng.choice(preds1)} {rng.randint(-1400, 1400)}}}"
        return bang + rng.choice(preds0).replace("_", rng.choice("_-"))

    def coord() -> str:
        flags = rng.choice(["", "A", "B", "S", "BB", "AB", "SB", "Bd", "b"])
        tail = " d" if rng.random() < 0.2 else ""
        return f"{{ {flags} {rng.randint(-1400, 1400)} {rng.uniform(-1100, 1100):.1f}{tail} }}"

    def region() -> str:
        if rng.random() < 0.5:
            return f"{{ {rng.choice('Cc')} {coord()} {rng.randint(0, 500)} }}"
        return f"{{ R {coord()} {coord()} {rng.randint(0, 500)} }}"

    def tactic(n_roles: int, me: int) -> str:
        other = rng.choice([k for k in range(1, n_roles + 1) if k != me] or [None])
        options = [
            f"block {rng.randint(100, 500)} {rng.randint(500, 1500)} {rng.choice([-1, 0, 1])}",
            "defend lane ...",
            f"defend_point {coord()} 400 {rng.randint(500, 900)}",
            f"position for {rng.choice(['pass', 'rebound', 'deflection', 'loose ball'])} {region()}",
            f"dribble to {rng.choice(['pass', 'shoot'])} {region()}",
            f"position {coord()} {rng.randint(-180, 180)}",
            f"mark {rng.randint(1, 4)} {rng.choice(['ball', 'our_goal', 'shot'])}",
            "receive pass",
            "shoot",
            "shoot true",
            "goalie",
            "clear",
        ]
        if other is not None:
            options += [f"pass {other}", f"shoot D {other}"]
        return rng.choice(options)

    texts = []
    for i in range(n):
        n_roles = rng.randint(1, 5)
        lines = [f"PLAY Generated {i}"]
        if rng.random() < 0.3:
            lines.append("FIELD division_b")
        for _ in range(rng.randint(1, 3)):
            lines.append("APPLICABLE " + " ".join(pred() for _ in range(rng.randint(1, 3))))
            if rng.random() < 0.3:
                lines.append(" ".join(pred() for _ in range(rng.randint(1, 2))))
        for _ in range(rng.randint(0, 2)):
            outcome = rng.choice(["success", "failure", "succeeded", "failed", "completed", "aborted"])
            lines.append(f"DONE {outcome} " + " ".join(pred() for _ in range(rng.randint(1, 3))))
        if rng.random() < 0.5:
            lines.append(f"TIMEOUT {rng.choice([10, 12.5, 25, 40])}")
        if rng.random() < 0.5:
            lines.append("FIXEDROLES " + " ".join(str(k) for k in rng.sample(range(1, n_roles + 1), n_roles)))
        if rng.random() < 0.4:
            lines.append("OROLE 1 " + rng.choice(["best_shot", "most-downfield", "goalie"]))
        for k in range(1, n_roles + 1):
            lines.append(f"ROLE {k} {tactic(n_roles, k)}")
            for _ in range(rng.randint(0, 3)):
                lines.append("none" if rng.random() < 0.3 else tactic(n_roles, k))
        texts.append("\n".join(lines) + "\n")
    return texts


def test_parse_print_parse_is_identity_on_the_example_plays():
    plays = _example_plays()
    assert len(plays) >= 5
    text = format_plays(plays)
    again = parse_plays(text)
    assert again == plays
    assert format_plays(again) == text  # the canonical form is a fixed point
    for p in plays:
        assert parse_play(format_play(p)) == p == parse_play(p.format())


def test_parse_print_parse_is_identity_on_generated_plays():
    texts = _generated_play_texts(60)
    for text in texts:
        plays = parse_plays(text, "generated")
        printed = format_plays(plays)
        assert parse_plays(printed) == plays, printed
        assert format_plays(parse_plays(printed)) == printed


def test_round_trip_ignores_positions_but_keeps_meaning():
    a = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1 block 300 700 1\n")
    b = parse_play("\n\n# moved\nPLAY p\n  APPLICABLE   offense\nROLE 1   block 300 700 1\n")
    assert a == b and a.line != b.line
    c = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1 block 300 701 1\n")
    assert a != c


# --------------------------------------------------------------------------------------------- 4. coordinates


def test_absolute_ball_side_and_strong_side_coordinates():
    ctx = _ctx(ball=(0.2, -0.5), theirs=((0.5, 0.6), (0.4, 0.3), (0.1, -0.2)))
    assert Coord(1.0, 0.4).resolve(ctx) == pytest.approx((1.0, 0.4))
    assert Coord(1.0, 0.4, "A").resolve(ctx) == pytest.approx((1.0, 0.4))
    assert Coord(1.0, 0.4, "B").resolve(ctx) == pytest.approx((1.0, -0.4))  # ball at y < 0
    assert Coord(1.0, 0.4, "S").resolve(ctx) == pytest.approx((1.0, 0.4))  # two of three opponents at y > 0
    # a tie goes to the ball's side; their goalie does not count
    tie = _ctx(ball=(0.0, -0.1), theirs=((0.5, 0.6), (0.4, -0.3)))
    assert strong_side(tie) == -1 and Coord(0.0, 0.3, "S").resolve(tie) == pytest.approx((0.0, -0.3))
    goalie = _ctx(ball=(0.0, 0.5), theirs=((1.3, -0.1), (0.4, -0.3), (0.2, 0.4)), goalie=0)
    assert strong_side(goalie) == 1


def test_ball_relative_coordinates():
    ctx = _ctx(ball=(0.3, -0.2))
    assert Coord(-0.1, 0.2, "A", ball_relative=True).resolve(ctx) == pytest.approx((0.2, 0.0))
    assert Coord(-0.1, 0.2, "B", ball_relative=True).resolve(ctx) == pytest.approx((0.2, -0.4))  # mirrored offset
    play = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1 position { BB -300 200 } 0\n")
    assert play.roles[0].steps[0].args[0] == Coord(-0.3, 0.2, "B", ball_relative=True)


def test_parsed_flags_for_every_convention():
    def coord(text):
        return parse_play(f"PLAY p\nAPPLICABLE offense\nROLE 1 position {text}\n").roles[0].steps[0].args[0]

    assert coord("{ 100 -200 }") == Coord(0.1, -0.2)
    assert coord("{ A 100 -200 }") == Coord(0.1, -0.2)
    assert coord("{ b 100 -200 }") == Coord(0.1, -0.2, "B")
    assert coord("{ S 100 -200 }") == Coord(0.1, -0.2, "S")
    assert coord("{ SB 100 -200 }") == Coord(0.1, -0.2, "S", True)
    assert coord("{ AB 100 -200 }") == Coord(0.1, -0.2, "A", True)
    assert coord("{ B 100 -200 d }") == coord("{ Bd 100 -200 }") == Coord(0.1, -0.2, "B", False, True)
    assert coord("{ BBd 1.5e2 -200 }") == Coord(0.15, -0.2, "B", True, True)


def test_frozen_at_first_use_per_instance_and_dynamic_every_frame():
    frozen_spec = Coord(-0.2, 0.0, "A", ball_relative=True)
    dynamic_spec = Coord(-0.2, 0.0, "A", ball_relative=True, dynamic=True)
    frozen, dynamic = frozen_spec.instance(), dynamic_spec.instance()
    first, later = _ctx(ball=(0.0, 0.0)), _ctx(ball=(0.5, 0.3))
    assert frozen.resolve(first) == pytest.approx((-0.2, 0.0)) and frozen.frozen is not None
    assert frozen.resolve(later) == pytest.approx((-0.2, 0.0))  # frozen
    assert dynamic.resolve(first) == pytest.approx((-0.2, 0.0))
    assert dynamic.resolve(later) == pytest.approx((0.3, 0.3))  # follows the ball
    assert dynamic.frozen is None
    # another instance of the same parsed coordinate freezes its own value; reset forgets
    other = frozen_spec.instance()
    assert other.resolve(later) == pytest.approx((0.3, 0.3))
    frozen.reset()
    assert frozen.resolve(later) == pytest.approx((0.3, 0.3))
    # the parsed value itself is stateless
    assert frozen_spec.resolve(first) == pytest.approx((-0.2, 0.0))


def test_frozen_ball_side_and_dynamic_side_hysteresis():
    spec = Coord(1.1, 0.4, "B")
    inst = spec.instance()
    assert inst.resolve(_ctx(ball=(0.0, -0.2)))[1] == pytest.approx(-0.4)
    assert inst.resolve(_ctx(ball=(0.0, 0.5)))[1] == pytest.approx(-0.4)  # frozen on the first side
    dyn = Coord(1.1, 0.4, "B", dynamic=True).instance()
    ys = [dyn.resolve(_ctx(ball=(0.0, by)))[1] for by in (0.2, -0.03, 0.02, -0.06, 0.04, 0.06)]
    assert ys == pytest.approx([0.4, 0.4, 0.4, -0.4, -0.4, 0.4])  # flips only 0.05 m past the centre line


def test_regions_resolve_freeze_and_instantiate_fresh_copies():
    play = parse_play(
        "PLAY p\nAPPLICABLE offense\n"
        "ROLE 1 position for pass { C { BB 300 0 } 200 }\n"
        "ROLE 2 dribble to shoot { R { A 600 -100 } { A 1000 300 } 400 }\n"
    )
    circle_call, rect_call = play.roles[0].steps[0], play.roles[1].steps[0]
    rect = rect_call.args[0].resolve(_ctx())
    assert isinstance(rect, Rect)
    assert rect.center == pytest.approx((0.8, 0.1))
    assert rect.half_extents == pytest.approx((math.hypot(0.4, 0.4) / 2, 0.2))
    t1, t2 = circle_call.instantiate(), circle_call.instantiate()
    first, later = _ctx(ball=(0.1, 0.2)), _ctx(ball=(-0.5, -0.3))
    assert t1.region.resolve(first).center == pytest.approx((0.4, 0.2))
    assert t1.region.resolve(later).center == pytest.approx((0.4, 0.2))  # frozen in t1
    assert t2.region.resolve(later).center == pytest.approx((-0.2, -0.3))  # t2 has its own copy
    t1.region.reset()
    assert t1.region.resolve(later).center == pytest.approx((-0.2, -0.3))
    dyn = CircleRegion(Coord(0.3, 0.0, "A", True, True), 0.2).instance()
    assert dyn.resolve(first).center == pytest.approx((0.4, 0.2))
    assert dyn.resolve(later).center == pytest.approx((-0.2, -0.3))
    assert RectRegion(Coord(0, 0), Coord(0.5, 0), 0.2).dynamic is False


def test_scaling_to_division_b():
    sx, sy, s = field_scale("cmdragons2002", FB)
    assert (sx, sy, s) == pytest.approx((9 / 2.8, 6 / 2.3, 0.5 * (9 / 2.8 + 6 / 2.3)))
    ctx = _ctx(ball=(1.0, 0.5), field=FB)
    corner = parse_plays(TABLE1)[1]
    c = corner.roles[1].steps[0].args[0].resolve(ctx)
    assert c.center == pytest.approx((1.1 * sx, 0.4 * sy)) and c.radius == pytest.approx(0.3 * s)
    assert Coord(-0.1, 0.1, "A", True).resolve(ctx) == pytest.approx((1.0 - 0.1 * sx, 0.5 + 0.1 * sy))
    # tactic lengths scale by the mean ratio when a tactic is made for the field
    block = corner.roles[3].steps[0].instantiate(FB)
    assert (block.dmin, block.dmax, block.side) == pytest.approx((0.3 * s, 0.7 * s, 1))
    # a play written for division B is not scaled there, and is scaled down on the 2002 field
    (wide,) = load_plays(PLAYS_DIR / "division_b.play")
    assert wide.field == "division_b"
    region = wide.roles[1].steps[0].args[0]
    assert region.resolve(_ctx(ball=(2.0, 1.0), field=FB)).center == pytest.approx((3.0, -1.5))
    small = region.resolve(_ctx(ball=(0.5, 0.3), field=F2002))
    back = field_scale("division_b", F2002)[2]  # the mean of the inverse ratios
    assert small.center == pytest.approx((3.0 / sx, -1.5 / sy)) and small.radius == pytest.approx(0.6 * back)
    b2002 = wide.roles[2].steps[0].instantiate(F2002)
    assert (b2002.dmin, b2002.dmax) == pytest.approx((1.0 * back, 2.0 * back))
    # the ball thresholds scale too: {ball_x_gt -700} on division B is at -0.7 * sx
    assert _holds("{ball_x_gt -700}", _ctx(ball=(-0.7 * sx + 0.05, 0.0), field=FB))
    assert not _holds("{ball_x_gt -700}", _ctx(ball=(-0.7 * sx - 0.05, 0.0), field=FB))
    assert _holds("{ball_absy_gt 2000}", _ctx(ball=(0.0, 2.05), field=FB), reference="division_b")


# --------------------------------------------------------------------------------------------- 5. predicates


def test_every_required_predicate_is_registered():
    required = (
        "offense defense our_ball their_ball loose_ball our_side their_side midfield in_our_corner "
        "in_their_corner our_kickoff their_kickoff our_freekick their_freekick our_penalty their_penalty"
    ).split()
    for name in required:
        assert get_predicate(name).n_args == 0
    for name in ("ball_x_gt", "ball_x_lt", "ball_absy_gt", "ball_absy_lt", "n_opponents_our_side"):
        assert get_predicate(name).n_args == 1
    assert get_predicate("In-Their-Corner").name == "in_their_corner"
    with pytest.raises(KeyError, match="known predicates"):
        get_predicate("nope")


def test_possession_offense_and_defense():
    for possession, ball_x, offense in (
        ("ours", -1.0, True),
        ("ours", 1.0, True),
        ("loose", 0.5, True),
        ("loose", -0.5, False),
        ("theirs", 0.5, False),
        ("theirs", -0.5, False),
    ):
        ctx = _ctx(ball=(ball_x, 0.0), possession=possession)
        assert _holds("offense", ctx) is offense
        assert _holds("defense", ctx) is (not offense)
        assert _holds("!offense", ctx) is (not offense)
        assert _holds("our_ball", ctx) is (possession == "ours")
        assert _holds("their_ball", ctx) is (possession == "theirs")
        assert _holds("loose_ball", ctx) is (possession == "loose")


def test_field_position_predicates():
    hl, hw = F2002.half_length, F2002.half_width
    assert _holds("our_side", _ctx(ball=(-0.3, 0.0))) and not _holds("their_side", _ctx(ball=(-0.3, 0.0)))
    assert _holds("their_side", _ctx(ball=(0.3, 0.0))) and not _holds("our_side", _ctx(ball=(0.3, 0.0)))
    assert _holds("midfield", _ctx(ball=(0.4, 0.9))) and not _holds("midfield", _ctx(ball=(0.5, 0.0)))
    assert hl / 3 == pytest.approx(0.4667, abs=1e-3)
    assert _holds("in_their_corner", _ctx(ball=(1.2, -1.0)))
    assert _holds("in_their_corner", _ctx(ball=(1.2, 1.0)))
    assert not _holds("in_their_corner", _ctx(ball=(1.2, 0.2)))  # in front of their goal
    assert not _holds("in_their_corner", _ctx(ball=(0.5, 1.0)))  # along the touch line, not near the goal line
    assert not _holds("in_their_corner", _ctx(ball=(-1.2, 1.0)))
    assert _holds("in_our_corner", _ctx(ball=(-1.2, 1.0))) and not _holds("in_our_corner", _ctx(ball=(1.2, 1.0)))
    assert 0.55 * hw == pytest.approx(0.6325)
    assert _holds("{ball_x_gt -700}", _ctx(ball=(-0.6, 0.0))) and not _holds("{ball_x_gt -700}", _ctx(ball=(-0.8, 0)))
    assert _holds("{ball_x_lt -700}", _ctx(ball=(-0.8, 0.0))) and not _holds("{ball_x_lt -700}", _ctx(ball=(-0.6, 0)))
    assert _holds("{ball_absy_gt 500}", _ctx(ball=(0, -0.6))) and not _holds("{ball_absy_gt 500}", _ctx(ball=(0, 0.4)))
    assert _holds("{ball_absy_lt 500}", _ctx(ball=(0, -0.4))) and not _holds("{ball_absy_lt 500}", _ctx(ball=(0, 0.6)))


def test_n_opponents_our_side_counts_opponents():
    ctx = _ctx(theirs=((-0.5, 0.0), (-0.1, 0.3), (0.4, 0.0), (1.3, 0.0)))
    assert _holds("{n_opponents_our_side 2}", ctx)
    assert _holds("{n_opponents_our_side 0}", ctx)
    assert not _holds("{n_opponents_our_side 3}", ctx)


def _sweep(text: str, values, axis: int = 0) -> list[bool]:
    state = PredicateState()
    pred = _pred(text)
    out = []
    for v in values:
        ball = (v, 0.0) if axis == 0 else (0.0, v)
        out.append(evaluate_predicate(pred, _ctx(ball=ball), None, state))
    return out


def test_ball_thresholds_have_a_0_1_m_hysteresis():
    # on at the threshold, off only 0.1 m past it the other way
    assert _sweep("{ball_x_gt 500}", [0.45, 0.51, 0.45, 0.41, 0.39, 0.45, 0.51]) == [
        False,
        True,
        True,
        True,
        False,
        False,
        True,
    ]
    assert _sweep("{ball_x_lt 0}", [0.05, -0.01, 0.05, 0.09, 0.11]) == [False, True, True, True, False]
    assert _sweep("their_side", [-0.05, 0.01, -0.05, -0.11, -0.05]) == [False, True, True, False, False]
    assert _sweep("our_side", [0.05, -0.01, 0.05, 0.11]) == [False, True, True, False]
    lim = F2002.half_length / 3
    assert _sweep("midfield", [lim + 0.05, lim - 0.01, lim + 0.05, lim + 0.11]) == [False, True, True, False]
    assert _sweep("{ball_absy_gt 500}", [0.45, -0.51, 0.45, -0.39], axis=1) == [False, True, True, False]
    assert _sweep("{ball_absy_lt 500}", [0.55, -0.49, 0.55, -0.61], axis=1) == [False, True, True, False]
    # without a state the comparison is plain
    assert [_holds("{ball_x_gt 500}", _ctx(ball=(x, 0.0))) for x in (0.51, 0.45)] == [True, False]


def test_corner_hysteresis_and_negation_share_the_memory():
    state = PredicateState()
    corner, not_corner = _pred("in_their_corner"), _pred("!in_their_corner")
    x_in = F2002.half_length * 2 / 3
    for ball, expected in (((x_in + 0.02, 1.0), True), ((x_in - 0.05, 1.0), True), ((x_in - 0.12, 1.0), False)):
        ctx = _ctx(ball=ball)
        assert evaluate_predicate(corner, ctx, None, state) is expected
        assert evaluate_predicate(not_corner, ctx, None, state) is (not expected)
    assert len(state) >= 2
    state.reset()
    assert len(state) == 0


def test_conditions_evaluate_every_predicate_so_hysteresis_follows():
    play = parse_play("PLAY p\nAPPLICABLE their_ball {ball_x_gt 500}\nAPPLICABLE our_ball\nROLE 1 stop\n")
    state = PredicateState()
    # their_ball is false, but ball_x_gt still sees the ball at 0.51 m and turns on
    assert not play.is_applicable(_ctx(ball=(0.51, 0.0), possession="loose"), None, state)
    assert play.is_applicable(_ctx(ball=(0.45, 0.0), possession="theirs"), None, state)  # hysteresis kept it on
    assert play.is_applicable(_ctx(possession="ours"), None, state)
    assert not evaluate_condition((), _ctx())


def test_set_piece_predicates_read_the_game_state():
    us, them = Team.BLUE, Team.YELLOW
    ctx = _ctx()
    cases = {
        RefereeCommand.PREPARE_KICKOFF_BLUE: "our_kickoff",
        RefereeCommand.PREPARE_KICKOFF_YELLOW: "their_kickoff",
        RefereeCommand.PREPARE_PENALTY_BLUE: "our_penalty",
        RefereeCommand.PREPARE_PENALTY_YELLOW: "their_penalty",
        RefereeCommand.DIRECT_FREE_BLUE: "our_freekick",
        RefereeCommand.DIRECT_FREE_YELLOW: "their_freekick",
    }
    names = sorted(set(cases.values()))
    for command, name in cases.items():
        game = GameState(command, us)
        assert [n for n in names if _holds(n, ctx, game)] == [name]
        # the same command seen by the other team swaps ours and theirs
        swapped = name.replace("our_", "x_").replace("their_", "our_").replace("x_", "their_")
        assert [n for n in names if _holds(n, ctx, GameState(command, them))] == [swapped]
    # a free kick that has been taken is over; NORMAL_START without a restart is nothing
    assert not _holds("our_freekick", ctx, GameState(RefereeCommand.DIRECT_FREE_BLUE, us, ball_in_play=True))
    assert not any(_holds(n, ctx, GameState(RefereeCommand.NORMAL_START, us)) for n in names)
    assert not any(_holds(n, ctx, GameState()) for n in names)
    # our team defaults to the world model's
    assert _holds("our_kickoff", ctx, GameState(RefereeCommand.PREPARE_KICKOFF_BLUE))


def test_game_state_from_referee_keeps_the_restart_through_normal_start():
    seq = [
        (RefereeCommand.STOP, False, []),
        (RefereeCommand.PREPARE_KICKOFF_YELLOW, False, ["our_kickoff"]),
        (RefereeCommand.NORMAL_START, False, ["our_kickoff"]),
        (RefereeCommand.NORMAL_START, True, []),
        (RefereeCommand.DIRECT_FREE_BLUE, False, ["their_freekick"]),
        (RefereeCommand.DIRECT_FREE_BLUE, True, []),
        (RefereeCommand.PREPARE_PENALTY_BLUE, False, ["their_penalty"]),
        (RefereeCommand.NORMAL_START, False, ["their_penalty"]),
    ]
    names = ["our_kickoff", "their_kickoff", "our_freekick", "their_freekick", "our_penalty", "their_penalty"]
    game = None
    for command, in_play, expected in seq:
        game = GameState.from_referee(RefereeState(command=command, ball_in_play=in_play), "yellow", game)
        assert [n for n in names if _holds(n, _ctx(), game)] == expected, command


def test_predicate_registry_for_the_opponent_model():
    calls = []

    def fn(env, a):
        calls.append(a)
        return env.ball.x > a / 1000.0

    register_predicate("test-ball-beyond", fn, 1, "test only")
    try:
        with pytest.raises(ValueError, match="already registered"):
            register_predicate("test_ball_beyond", fn, 1)
        play = parse_play("PLAY p\nAPPLICABLE {test_ball_beyond 200}\nROLE 1 stop\n")
        assert play.is_applicable(_ctx(ball=(0.3, 0.0))) and calls == [200.0]
        assert "test_ball_beyond" in predicate_names()
    finally:
        _PREDICATES.pop("test_ball_beyond", None)
    with pytest.raises(PlayError, match="unknown predicate"):
        parse_play("PLAY p\nAPPLICABLE {test_ball_beyond 200}\nROLE 1 stop\n")


def test_table1_conditions_on_synthetic_worlds():
    naive, corner = parse_plays(TABLE1)
    state = PredicateState()
    in_corner = _ctx(ball=(1.2, 0.9), possession="ours")
    assert naive.is_applicable(in_corner, None, state) and corner.is_applicable(in_corner, None, state)
    assert corner.done_outcome(in_corner, None, state) is None
    middle = _ctx(ball=(0.0, 0.0), possession="ours")
    assert not corner.is_applicable(middle, None, PredicateState())
    assert corner.done_outcome(middle, None, PredicateState()) is None  # still ours: the cross goes on
    out = _ctx(ball=(0.5, 0.0), possession="theirs")
    assert corner.done_outcome(out, None, PredicateState()) == "succeeded"  # out of the corner, on their side
    lost = _ctx(ball=(-0.5, 0.0), possession="theirs")
    assert corner.done_outcome(lost, None, PredicateState()) == "failed"
    assert naive.done_outcome(lost, None, PredicateState()) == "failed"


# --------------------------------------------------------------------------------------------- 6. roles


def test_roles_for_drops_the_lowest_priority_roles():
    corner = parse_plays(TABLE1)[1]
    assert [r.number for r in corner.roles_for(4)] == [1, 2, 3, 4]
    assert [r.number for r in corner.roles_for(6)] == [1, 2, 3, 4]
    assert [r.number for r in corner.roles_for(2)] == [1, 2]
    assert corner.roles_for(0) == ()
    with pytest.raises(ValueError):
        corner.roles_for(-1)
    assert corner.role(3) is corner.roles[2]
    with pytest.raises(KeyError):
        corner.role(9)
    assert isinstance(corner.roles[0], Role)


# --------------------------------------------------------------------------------------------- 7. playbooks


def test_playbook_with_weights_names_and_nested_playbooks(tmp_path):
    book = load_playbook(PLAYS_DIR / "example.plb")
    assert book.as_dict() == {
        "Naive Offense": 0.5,
        "Corner Out and Cross": 1.0,
        "Strong Side Attack": 2.0,
        "Kickoff Line Up": 2.0,
    }
    assert book.weight("Strong Side Attack") == 2.0 and len(book) == 4
    assert book.play("Naive Offense") == parse_plays(TABLE1)[0]
    (tmp_path / "a.play").write_text(TABLE1)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.play").write_text("PLAY Lone\nAPPLICABLE defense\nROLE 1 goalie\n")
    (tmp_path / "sub" / "inner.plb").write_text("3 b.play\n")
    (tmp_path / "top.plb").write_text(
        "# weights\n1.5 Corner Out and Cross   # set by name before the file comes in\ninclude a.play\n"
        "2 sub/inner.plb\n0 Naive Offense\n"
    )
    top = load_playbook(tmp_path / "top.plb")
    assert top.as_dict() == {"Naive Offense": 0.0, "Corner Out and Cross": 1.5, "Lone": 6.0}
    assert load_playbook(tmp_path / "a.play").as_dict() == {"Naive Offense": 1.0, "Corner Out and Cross": 1.0}
    inline = parse_playbook("include a.play\n", tmp_path)
    assert inline.names == ("Naive Offense", "Corner Out and Cross")


def test_broken_playbooks_raise_with_place_and_never_half_load(tmp_path):
    (tmp_path / "good.play").write_text(TABLE1)
    (tmp_path / "bad.play").write_text("PLAY Bad\nAPPLICABLE offense\nROLE 1 block 300 seven\n")
    (tmp_path / "book.plb").write_text("include good.play\n2 bad.play\n")
    with pytest.raises(PlayError) as info:
        load_playbook(tmp_path / "book.plb")
    err = info.value
    assert err.source.endswith("bad.play") and (err.line, err.column) == (3, 18)
    assert "included from" in str(err) and "book.plb:2:3" in str(err)
    cases = {
        "include missing.play\n": (1, 9, "no such file"),
        "-1 good.play\n": (1, 1, "weight"),
        "2 Nonexistent Play\ninclude good.play\n": (1, 3, "no file or play named"),
        "include good.play\ninclude good.play\n": (2, 9, "already in the playbook"),
        "include good.play\nweight good.play\n": (2, 1, "unexpected"),
        "# nothing\n": (None, None, "no plays"),
        "include self.plb\n": (None, None, "include cycle"),
    }
    for text, (line, column, words) in cases.items():
        path = tmp_path / "self.plb"
        path.write_text(text)
        with pytest.raises(PlayError) as info:
            load_playbook(path)
        assert words in str(info.value), (text, str(info.value))
        if line is not None:
            assert (info.value.line, info.value.column) == (line, column), (text, str(info.value))
    with pytest.raises(PlayError, match="cannot read"):
        load_playbook(tmp_path / "none.plb")


def test_playbook_values_are_checked_and_immutable():
    plays = parse_plays(TABLE1)
    book = Playbook.of(plays, 2.0)
    assert book.weights == (2.0, 2.0) and list(book) == plays
    with pytest.raises(ValueError):
        Playbook(tuple(plays), (1.0,))
    with pytest.raises(ValueError):
        Playbook(tuple(plays), (1.0, -1.0))
    with pytest.raises(ValueError):
        Playbook((plays[0], plays[0]), (1.0, 1.0))
    with pytest.raises(AttributeError):
        book.weights = (1.0, 1.0)  # type: ignore[misc]
