"""Goal anatomy (experiments.goal_anatomy): the chain of touches before a goal and its category, from
synthetic worlds with known touches, and play_match / run_tournament's anatomy option in real games."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from experiments.goal_anatomy import CATEGORIES, SHOT_OUTCOMES, GoalAnatomy, summarise, summarise_shots
from sslenv.field import get_field
from sslenv.types import Team

FIELD = get_field("cmdragons2002")
DT = 1.0 / 60.0


class _Script:
    """A world of 2 blue and 2 yellow robots whose ball, robots and contacts the test sets step by step."""

    def __init__(self, sign: float = 1.0) -> None:
        self.sign = sign  # +1: blue defends -x (league frame = blue's frame)
        self.anatomy = GoalAnatomy(FIELD, n_blue=2, seconds=3.0)
        self.t = 0.0
        self.kicks = 0
        self.robots = np.zeros((4, 6))
        # blue goalie on its goal line, blue field robot, two yellow robots far away
        self.place(0, -1.3, 0.0)
        self.place(1, -0.2, 0.8)
        self.place(2, 1.0, 0.8)
        self.place(3, 1.0, -0.8)
        self.ball = np.zeros(4)
        self.blue = SimpleNamespace(requests={}, executor=SimpleNamespace(play=SimpleNamespace(name="Two Blockers")))

    def place(self, i: int, x: float, y: float) -> None:
        """Robot ``i`` at (x, y) in blue's frame."""
        self.robots[i, 0:2] = (self.sign * x, self.sign * y)

    def step(self, ball: tuple[float, float, float, float], touching=(), kicker: int = -1, label: str = "") -> None:
        """One control step: the ball (blue's frame) after it, the robots in contact, a kick."""
        self.t += DT
        self.ball = np.array(ball) * self.sign
        flags = np.zeros(4, dtype=bool)
        flags[list(touching)] = True
        if kicker >= 0:
            self.kicks += 1
        world = SimpleNamespace(
            ball=self.ball, robots=self.robots, touching=flags, kicks=self.kicks, kicker=kicker if kicker >= 0 else 0
        )
        if label:
            from playbook_agent.motion import MotionTarget
            from playbook_agent.skills import MotionRequest

            self.blue.requests = {i: MotionRequest(MotionTarget(0.0, 0.0, 0.0), label=label) for i in (0, 1)}
        signs = {Team.BLUE: self.sign, Team.YELLOW: -self.sign}
        self.anatomy.record(self.t, world, {Team.BLUE: self.blue, Team.YELLOW: SimpleNamespace()}, signs)

    def roll(self, vx: float, vy: float, until_x: float, start: tuple[float, float] | None = None) -> None:
        """The ball rolls untouched at (vx, vy) from where it is (or ``start``) until it passes ``until_x``."""
        x, y = start if start is not None else (self.sign * self.ball[0], self.sign * self.ball[1])
        assert vx < 0, "roll() moves the ball toward blue's goal"
        while x > until_x:
            x, y = x + vx * DT, y + vy * DT
            self.step((x, y, vx, vy))

    def wait(self, seconds: float) -> None:
        """The ball lies still for ``seconds``."""
        x, y = self.sign * self.ball[0], self.sign * self.ball[1]
        for _ in range(int(round(seconds / DT))):
            self.step((x, y, 0.0, 0.0))

    def goal(self, scorer: str = "yellow") -> dict:
        return self.anatomy.goal(scorer, self.sign if scorer == "yellow" else -self.sign)


def _long_shot(s: _Script, aim_y: float) -> None:
    """Yellow robot 0 (world row 2) at (0.4, 0) kicks at (−1.37, aim_y) at 4 m/s."""
    s.place(2, 0.5, 0.0)
    vx = -4.0
    vy = 4.0 * aim_y / 1.77
    s.step((0.4, 0.0, 0.0, 0.0), touching=(2,))
    s.step((0.4 + vx * DT, vy * DT, vx, vy), touching=(2,), kicker=2)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_long_shot_past_the_goalie_is_a_long_shot_it_did_not_cover(sign):
    s = _Script(sign)
    _long_shot(s, aim_y=0.2)
    s.roll(-4.0, 4.0 * 0.2 / 1.77, until_x=-1.4)
    g = s.goal()
    assert g["category"] == "shot (long)"
    assert g["goalie_in_path"] is False  # the goalie at y = 0 does not reach a ball crossing at y = 0.2
    assert g["scorer_kick"]["distance"] == pytest.approx(0.4 + FIELD.half_length, abs=0.02)
    assert g["scorer_kick"]["speed"] == pytest.approx(4.0, abs=0.1)
    assert g["last_touch"]["team"] == "yellow" and g["last_touch"]["robot_id"] == 0 and g["last_touch"]["kick"]
    assert g["conceder_play"] == "Two Blockers"


def test_a_shot_at_the_goalie_deflected_by_a_field_robot_is_a_covered_deflection():
    s = _Script()
    _long_shot(s, aim_y=0.0)
    s.place(1, -0.6, 0.05)  # our field robot in the ball's way
    s.roll(-4.0, 0.0, until_x=-0.5)
    s.step((-0.55, 0.01, -3.8, 1.2), touching=(1,), label="block")  # it glances off robot 1 toward the corner
    s.roll(-3.8, 1.2, until_x=-1.4)
    g = s.goal()
    assert g["category"] == "deflection (field robot)"
    assert g["goalie_in_path"] is True  # the undeflected shot ran at the goalie
    assert g["last_touch"]["team"] == "blue" and g["last_touch"]["robot_id"] == 1
    assert g["last_touch"]["label"] == "block"
    assert [t["team"] for t in g["chain"]] == ["yellow", "blue"]


def test_the_goalie_pushing_a_slow_ball_in_is_its_own_touch_and_a_yellow_dribble_is_a_push():
    s = _Script()
    s.step((-1.25, 0.1, 0.0, 0.0))
    for _ in range(5):
        s.step((-1.30, 0.1, -0.3, 0.0), touching=(0,), label="line up")
    s.roll(-0.3, 0.0, until_x=-1.4)
    g = s.goal()
    assert g["category"] == "own touch (goalie)"
    assert g["scorer_kick"] is None and g["goalie_in_path"] is None
    # touched where the ball lay before the contact, (-1.25, 0.1)
    assert g["last_touch_distance"] == pytest.approx(np.hypot(FIELD.half_length - 1.25, 0.1), abs=0.01)

    s = _Script()
    s.place(3, -1.1, 0.0)
    for k in range(8):  # yellow robot 1 (row 3) carries the ball in, never kicking
        s.step((-1.2 - 0.02 * k, 0.0, -1.0, 0.0), touching=(3,))
    g = s.goal()
    assert g["category"] == "push"
    assert len(g["chain"]) == 1  # one dribble, not eight touches


def test_a_ball_nobody_touched_and_bounces_off_a_wall():
    s = _Script()
    s.roll(-1.0, 0.0, until_x=-1.4, start=(-0.5, 0.0))
    assert s.goal()["category"] == "no touch"
    s = _Script()
    s.roll(-1.0, 1.0, until_x=-1.0, start=(-0.9, 0.6))
    s.roll(-1.0, -1.0, until_x=-1.4)  # off the wall: a velocity change with nobody near
    g = s.goal()
    assert g["category"] == "no touch"
    assert [t["team"] for t in g["chain"]] == [""]


def test_summarise_counts_every_category_and_the_labels_of_our_last_touches():
    records = []
    for aim in (0.2, 0.0):
        s = _Script()
        _long_shot(s, aim_y=aim)
        s.roll(-4.0, 4.0 * aim / 1.77, until_x=-1.4)
        records.append(s.goal())
    s = _Script()
    for _ in range(3):
        s.step((-1.30, 0.1, -0.3, 0.0), touching=(0,), label="line up")
    s.roll(-0.3, 0.0, until_x=-1.4)
    records.append(s.goal())
    out = summarise(records)
    assert out["goals"] == 3
    assert list(out["by_category"]) == list(CATEGORIES)
    assert out["by_category"]["shot (long)"] == 2 and out["by_category"]["own touch (goalie)"] == 1
    assert out["goalie_in_path"] == 1  # the shot at y = 0
    assert out["by_own_last_touch_label"] == {"line up": 1}
    assert out["by_conceder_play"] == {"Two Blockers": 3}


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="seconds"):
        GoalAnatomy(FIELD, 2, seconds=0.0)
    with pytest.raises(ValueError, match="n_blue"):
        GoalAnatomy(FIELD, -1)
    with pytest.raises(ValueError, match="reach"):
        GoalAnatomy(FIELD, 2, reach=float("nan"))
    s = _Script()
    s.step((0.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="scorer"):
        s.anatomy.goal("red", 1.0)
    with pytest.raises(ValueError, match="conceder_sign"):
        s.anatomy.goal("blue", 0.5)


def test_play_match_classifies_every_goal_of_a_real_game():
    from experiments.match import play_match

    r = play_match("ballchaser", "idle", minutes=1.0, seed=3, progress=False, goal_anatomy=True)
    assert r.score_blue >= 2 and r.score_yellow == 0
    assert len(r.goals) == r.score_blue + r.score_yellow
    for g in r.goals:
        assert g["scorer"] == "blue" and g["category"] in CATEGORIES
        # the chaser plays the ball into the goal of a team that never moves: it touched the ball (its last
        # touch may be followed by a bounce off a standing robot, counted as the idle team's touch)
        assert any(t["team"] == "blue" for t in g["chain"])
        assert g["category"] != "no touch"
    assert any(g["category"].startswith(("shot", "push")) for g in r.goals)
    # who had the ball while it was in play: the chaser, never the team that does not move
    p = r.possession
    assert p["seconds"]["blue"] > 5.0 and p["seconds"]["yellow"] == 0.0 and p["spells"]["blue"] >= 1
    assert 10.0 < sum(p["seconds"].values()) < r.sim_time_s  # stoppages (kickoffs after the goals) not counted


def test_a_tournament_with_anatomy_counts_the_goals_it_played():
    from experiments.tournament import run_tournament

    out = run_tournament("ballchaser", "idle", games=1, minutes=1.0, seed=3, anatomy=True)
    a = out["goal_anatomy"]
    assert a["for"]["goals"] == out["goals_for"] and a["against"]["goals"] == out["goals_against"]
    assert sum(a["for"]["by_category"].values()) == out["goals_for"]
    shots = a["shots_for"]
    assert shots["shots"] >= 1 and shots["by_outcome"]["goal"] <= out["goals_for"]
    assert out["goals_for"] >= 1
    assert all("chain" not in g for g in out["results"][0]["goals"])  # the per-game records stay small
    held = a["possession"]
    assert held["games"] == 1 and held["seconds"] == out["results"][0]["possession"]["seconds"]


def test_a_shot_the_goalie_stops_is_a_save_and_one_a_blocker_deflects_in_a_goal_via_the_field_robot():
    s = _Script()
    _long_shot(s, aim_y=0.0)
    s.roll(-4.0, 0.0, until_x=-1.18)
    s.step((-1.19, 0.0, 1.0, 0.3), touching=(0,))  # off the goalie, back into the field
    for _ in range(20):
        s.step((-1.19 + 0.016 * _, 0.005 * _, 1.0, 0.3))
    s.wait(1.2)
    shots = s.anatomy.shots
    assert len(shots) == 1
    assert shots[0]["team"] == "yellow" and shots[0]["outcome"] == "saved by goalie"
    assert shots[0]["goalie_in_path"] is True and shots[0]["field_in_path"] is False
    assert shots[0]["goalie_offset"] == pytest.approx(0.0, abs=0.005)  # straight at the goalie's centre
    assert shots[0]["distance"] == pytest.approx(0.4 + FIELD.half_length, abs=0.02)

    s = _Script()
    s.place(1, -0.6, 0.05)  # a blocker in the path before the kick
    _long_shot(s, aim_y=0.0)
    s.roll(-4.0, 0.0, until_x=-0.5)
    s.step((-0.55, 0.01, -3.8, 1.2), touching=(1,))
    s.roll(-3.8, 1.2, until_x=-1.4)
    s.goal()
    (shot,) = s.anatomy.shots
    assert shot["outcome"] == "goal" and shot["via"] == "field robot"
    assert shot["goalie_in_path"] is True and shot["field_in_path"] is True


def test_a_fast_ball_bouncing_off_a_robot_between_two_steps_is_that_robot_s_touch():
    s = _Script()
    s.place(1, -0.8, 0.0)
    _long_shot(s, aim_y=0.0)
    s.roll(-4.0, 0.0, until_x=-0.62)
    # the ball reached the robot and left it within one step: no contact flag, its velocity turned
    s.step((-0.66, 0.0, 3.0, 0.5))
    s.wait(1.2)
    (shot,) = s.anatomy.shots
    assert shot["first_touch"] == "field robot" and shot["outcome"] == "blocked by field robot"


def test_a_shot_off_the_post_and_in_is_a_goal_via_the_post_and_a_kick_away_is_no_shot():
    s = _Script()
    _long_shot(s, aim_y=FIELD.goal_width / 2 + 0.02)  # at the post
    s.roll(-4.0, 4.0 * (FIELD.goal_width / 2 + 0.02) / 1.8, until_x=-1.38)
    s.step((-1.37, 0.31, -1.0, -2.0))  # off the post, nobody near: toward the goal
    s.roll(-1.0, -2.0, until_x=-1.42)
    s.goal()
    (shot,) = s.anatomy.shots
    assert shot["outcome"] == "goal" and shot["via"] == "post or wall"

    s = _Script()
    s.place(2, -0.3, 0.0)
    s.step((-0.2, 0.0, 0.0, 0.0), touching=(2,))
    s.step((-0.2, 0.0, 4.0, 0.0), touching=(2,), kicker=2)  # yellow kicks toward its own half
    for k in range(30):
        s.step((-0.2 + 4.0 * DT * k, 0.0, 4.0, 0.0))
    s.wait(1.2)
    assert s.anatomy.shots == []


def test_summarise_shots_counts_outcomes_and_goals_by_who_stood_in_the_path():
    rows = [
        {"outcome": "goal", "via": None, "goalie_in_path": False, "field_in_path": False},
        {"outcome": "goal", "via": "field robot", "goalie_in_path": True, "field_in_path": True},
        {"outcome": "blocked by field robot", "via": None, "goalie_in_path": True, "field_in_path": True},
        {"outcome": "saved by goalie", "via": None, "goalie_in_path": True, "field_in_path": False},
    ]
    out = summarise_shots(rows)
    assert out["shots"] == 4 and list(out["by_outcome"]) == list(SHOT_OUTCOMES)
    assert out["by_outcome"]["goal"] == 2 and out["goals_via"] == {"clean": 1, "field robot": 1}
    assert out["by_path"]["both"] == {"shots": 2, "goals": 1}
    assert out["by_path"]["goalie"] == {"shots": 1, "goals": 0}
    assert out["by_path"]["neither"] == {"shots": 1, "goals": 1}


def test_compare_counts_the_anatomy_of_two_runs_over_their_shared_seeds(tmp_path, capsys):
    import json

    from experiments.cli import main
    from experiments.tournament import paired_comparison

    def goal(scorer, category):
        return {"scorer": scorer, "category": category, "conceder_play": "P", "last_touch": None}

    def shot(team, outcome):
        return {"team": team, "outcome": outcome, "via": None, "goalie_in_path": True, "field_in_path": False}

    def game(seed, goals, shots):
        blue = sum(g["scorer"] == "blue" for g in goals)
        return {"seed": seed, "score_blue": blue, "score_yellow": len(goals) - blue, "goals": goals, "shots": shots}

    before = {"results": [
        game(0, [goal("yellow", "deflection (field robot)")], [shot("yellow", "goal")]),
        game(1, [goal("yellow", "shot (long)"), goal("blue", "push")], [shot("yellow", "goal")]),
        game(2, [goal("yellow", "push")], []),  # not in the other run
    ]}  # fmt: skip
    after = {"results": [
        game(0, [], [shot("yellow", "saved by goalie")]),
        game(1, [goal("yellow", "shot (long)")], [shot("yellow", "goal"), shot("yellow", "blocked by field robot")]),
    ]}  # fmt: skip
    r = paired_comparison(before, after)
    a = r["goal_anatomy"]
    assert a["before"]["against"]["by_category"]["deflection (field robot)"] == 1
    assert a["after"]["against"]["by_category"]["deflection (field robot)"] == 0
    assert a["before"]["against"]["goals"] == 2  # seed 2 is not shared
    assert a["after"]["shots_against"]["by_outcome"]["saved by goalie"] == 1
    assert a["before"]["for"]["by_category"]["push"] == 1
    (tmp_path / "a.json").write_text(json.dumps(before))
    (tmp_path / "b.json").write_text(json.dumps(after))
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 0
    out = capsys.readouterr().out
    assert "deflection (field robot)      1 ->    0" in out
    assert "possession" not in out  # these runs did not record it
    # runs that recorded who had the ball compare it too, over the shared seeds only
    held = {"seconds": {"blue": 30.0, "loose": 60.0, "yellow": 10.0}, "spell_lengths_s": {"blue": [1.0], "yellow": []}}
    for g in before["results"] + after["results"]:
        g["possession"] = held
    before["results"][2]["possession"] = {"seconds": {"blue": 0.0, "loose": 0.0, "yellow": 900.0},
                                          "spell_lengths_s": {"blue": [], "yellow": [900.0]}}  # fmt: skip
    assert paired_comparison(before, after)["goal_anatomy"]["before"]["possession"]["share"]["blue"] == 0.3
    (tmp_path / "a.json").write_text(json.dumps(before))
    (tmp_path / "b.json").write_text(json.dumps(after))
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 0
    out = capsys.readouterr().out
    assert "before: blue 30 %, loose 60 %, yellow 10 % of the time in play (blue 2 spells, median 1.00 s" in out
    # a run without the anatomy compares as before, without its counts
    plain = {"results": [{k: v for k, v in g.items() if k not in ("goals", "shots")} for g in after["results"]]}
    assert "goal_anatomy" not in paired_comparison(before, plain)
