"""Team scenarios (experiments.team_scenarios): sampled starts and trial outcomes."""

from __future__ import annotations

import math

import pytest

from experiments.team_scenarios import run_trial, run_trials, sample_start
from sslenv.field import get_field

FIELD = get_field("cmdragons2002")


@pytest.mark.parametrize("kind", ["defend", "attack"])
def test_starts_are_seeded_spaced_and_put_the_ball_in_the_right_half(kind):
    for seed in range(20):
        s = sample_start(kind, seed, FIELD, 5)
        assert s == sample_start(kind, seed, FIELD, 5)
        bx, by = s["ball"]
        assert (bx <= 0.0) if kind == "defend" else (bx >= 0.0)
        assert abs(bx) < FIELD.half_length and abs(by) < FIELD.half_width
        assert s["robots"]["blue_0"][0] < -FIELD.half_length + 0.2  # goalies in their goals
        assert s["robots"]["yellow_0"][0] > FIELD.half_length - 0.2
        assert len(s["robots"]) == 10 and s["command"] == "FORCE_START"
        points = [s["ball"]] + [p[:2] for p in s["robots"].values()]
        for i, p in enumerate(points):
            for q in points[i + 1 :]:
                assert math.hypot(p[0] - q[0], p[1] - q[1]) > 0.29
    assert sample_start(kind, 0, FIELD, 5) != sample_start(kind, 1, FIELD, 5)


def test_an_idle_team_concedes_to_the_ball_chaser_and_trials_repeat():
    outcomes = [run_trial("defend", seed, blue="idle", yellow="ballchaser", seconds=6.0) for seed in range(3)]
    assert -1 in outcomes and 1 not in outcomes
    assert run_trial("defend", 0, blue="idle", yellow="ballchaser", seconds=6.0) == outcomes[0]


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="unknown team scenario"):
        sample_start("corner", 0, FIELD, 5)
    with pytest.raises(ValueError, match="seconds"):
        run_trial("defend", 0, seconds=0.0)
    with pytest.raises(ValueError, match="trials"):
        run_trials("defend", trials=0)


def test_the_playbook_scores_most_of_its_penalties_against_the_scripted_goalie():
    # the referee awards the penalty (STOP, placement, PREPARE_PENALTY, NORMAL_START) and *Our Penalty* runs;
    # measured 2026-12-15: 8 of 12 on seeds 0-11 (scripted taking them: 1 of 12 against its own goalie)
    outcomes = [run_trial("penalty", seed, "playbook", "scripted") for seed in range(5)]
    assert outcomes.count(1) >= 3, outcomes
    assert -1 not in outcomes[:3]


def test_award_refuses_unknown_restarts():
    from sslenv.soccer.env import SSLSoccerEnv
    from sslenv.types import Team

    env = SSLSoccerEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="'penalty' or 'free_kick'"):
        env.match.referee.award(env.match.world, "corner", Team.BLUE)
    env.match.referee.award(env.match.world, "free_kick", Team.YELLOW, spot=(0.3, 0.2))
    assert env.match.referee.state.last_event == "awarded_free_kick_yellow"
    env.close()
