"""The possession share of the goal anatomy (experiments.possession_share): the play language's possession rule
applied to the true state, the same for both teams, counted only while the ball is in play."""

from __future__ import annotations

import pytest

from experiments.possession_share import STATES, PossessionShare, summarise_possession

DT = 1 / 60


def _run(share, steps, ball, blue, yellow, start=0, in_play=True):
    for k in range(start, start + steps):
        share.record(k * DT, ball, blue, yellow, in_play=in_play)
    return start + steps


def test_a_team_alone_at_the_ball_has_it_after_the_rule_s_time_and_a_loose_ball_is_nobody_s():
    share = PossessionShare()
    k = _run(share, 30, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)])  # blue alone at the ball for 0.5 s
    _run(share, 30, (0.0, 0.0), [(1.0, 0.0)], [(2.0, 0.0)], start=k)  # then nobody within 0.18 m
    s = share.summary()
    assert s["seconds"]["blue"] == pytest.approx(0.3, abs=2e-3)  # 0.2 s alone before it counts
    assert s["seconds"]["loose"] == pytest.approx(59 * DT - 0.3, abs=2e-3)
    assert s["seconds"]["yellow"] == 0.0
    assert s["spells"] == {"blue": 1, "yellow": 0} and s["median_spell_s"]["blue"] == pytest.approx(0.3, abs=2e-3)
    assert sum(s["share"].values()) == pytest.approx(1.0)


def test_the_rule_does_not_take_sides():
    """The playbook's own tracker waits longer before it gives the ball to the opponent; the statistic does
    not: the same situation with the colours swapped gives the swapped figures."""
    a, b = PossessionShare(), PossessionShare()
    k = 0
    for near, far in (((0.1, 0.0), (1.5, 0.0)), ((1.5, 0.0), (0.12, 0.0)), ((0.1, 0.0), (0.15, 0.0))):
        for j in range(20):
            a.record((k + j) * DT, (0.0, 0.0), [near], [far])
            b.record((k + j) * DT, (0.0, 0.0), [far], [near])
        k += 20
    sa, sb = a.summary(), b.summary()
    assert sa["seconds"]["blue"] == pytest.approx(sb["seconds"]["yellow"])
    assert sa["seconds"]["yellow"] == pytest.approx(sb["seconds"]["blue"])
    assert sa["spells"]["blue"] == sb["spells"]["yellow"] and sa["spells"]["yellow"] == sb["spells"]["blue"]


def test_a_contest_keeps_the_holder():
    share = PossessionShare()
    k = _run(share, 30, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)])
    _run(share, 30, (0.0, 0.0), [(0.1, 0.0)], [(-0.1, 0.0)], start=k)  # yellow arrives: both at the ball
    s = share.summary()
    assert s["seconds"]["yellow"] == 0.0 and s["spells"] == {"blue": 1, "yellow": 0}
    assert s["seconds"]["blue"] == pytest.approx(59 * DT - 0.2, abs=2e-3)


def test_stoppages_are_not_counted_and_the_rule_starts_over_after_them():
    share = PossessionShare()
    k = _run(share, 30, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)])
    k = _run(share, 120, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)], start=k, in_play=False)  # a stoppage of 2 s
    _run(share, 6, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)], start=k)  # 0.1 s in play again: not yet blue's
    s = share.summary()
    assert sum(s["seconds"].values()) == pytest.approx(29 * DT + 5 * DT, abs=2e-3)
    assert s["seconds"]["blue"] == pytest.approx(29 * DT - 0.2, abs=2e-3)
    assert s["spells"]["blue"] == 1  # the spell ended with the stoppage and none began after it


def test_bad_input_is_refused_with_what_was_wrong():
    share = PossessionShare()
    share.record(1.0, (0.0, 0.0), [], [])
    with pytest.raises(ValueError, match="backwards"):
        share.record(0.5, (0.0, 0.0), [], [])
    with pytest.raises(ValueError, match="finite"):
        share.record(float("nan"), (0.0, 0.0), [], [])
    with pytest.raises(ValueError, match="ball_xy"):
        share.record(2.0, (float("inf"), 0.0), [], [])
    with pytest.raises(ValueError, match="spell_lengths_s"):
        summarise_possession([{"seconds": {s: 1.0 for s in STATES}}])


def test_pooled_games_sum_their_seconds_and_take_the_median_of_every_spell():
    one, two = PossessionShare(), PossessionShare()
    _run(one, 60, (0.0, 0.0), [(0.1, 0.0)], [(2.0, 0.0)])
    _run(two, 60, (0.0, 0.0), [(2.0, 0.0)], [(0.1, 0.0)])
    pooled = summarise_possession([one.summary(), two.summary()])
    assert pooled["games"] == 2
    assert pooled["seconds"]["blue"] == pytest.approx(pooled["seconds"]["yellow"])
    assert pooled["spells"] == {"blue": 1, "yellow": 1} and "spell_lengths_s" not in pooled
    assert pooled["share"]["loose"] == pytest.approx(0.4 / (2 * 59 * DT), abs=1e-3)
