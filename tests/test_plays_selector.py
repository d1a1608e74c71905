"""The adaptive play selector: weighted choice, the multiplicative weight rule and SPEC §14's credit rules."""

from __future__ import annotations

import math

import pytest

from playbook_agent.plays.selector import PlaySelector, SelectorConfig


def test_a_single_applicable_play_is_picked_and_none_gives_none():
    sel = PlaySelector({"a": 1.0, "b": 5.0}, seed=1)
    assert sel.select(["a"], now=0.0) == "a"
    assert sel.select([], now=1.0) is None


def test_choice_is_in_proportion_to_weight_and_seeded():
    picks = [PlaySelector({"a": 1.0, "b": 3.0}, seed=s).select(["a", "b"], 0.0) for s in range(400)]
    share = picks.count("b") / len(picks)
    assert abs(share - 0.75) < 4 * math.sqrt(0.75 * 0.25 / 400)
    again = [PlaySelector({"a": 1.0, "b": 3.0}, seed=s).select(["a", "b"], 0.0) for s in range(400)]
    assert picks == again


def test_the_weight_rule_is_multiplicative_and_floored():
    sel = PlaySelector({"a": 2.0}, SelectorConfig(floor=0.05))
    sel.credit("a", "success", now=1.0, ran_s=3.0)
    sel.credit("a", "success", now=2.0, ran_s=3.0)
    sel.credit("a", "failure", now=3.0, ran_s=3.0)
    sel.credit("a", "completed", now=4.0, ran_s=3.0)
    assert sel.weights["a"] == pytest.approx(2.0 * 4 ** (2 - 1) * (4 / 3) ** 1)
    for k in range(20):
        sel.credit("a", "failure", now=5.0 + k, ran_s=3.0)
    assert sel.weights["a"] == pytest.approx(2.0 * 0.05)  # never dies
    assert [h.outcome for h in sel.history][:4] == ["success", "success", "failure", "completed"]


def test_a_play_that_ran_under_a_second_is_not_credited():
    sel = PlaySelector({"a": 1.0})
    sel.credit("a", "success", now=1.0, ran_s=0.5)
    assert sel.weights["a"] == 1.0 and not sel.history


def test_goals_go_to_the_running_play_after_two_seconds_else_to_the_previous_one():
    sel = PlaySelector({"a": 1.0, "b": 1.0})
    sel.start("a", 0.0)
    sel.start("b", 5.0)  # a ran 5 s and ended at 5 s
    assert sel.event("goal", ours=True, now=6.0) == "a"  # b ran only 1 s: a (ended 1 s ago) is responsible
    assert sel.weights["a"] == 4.0 and sel.weights["b"] == 1.0
    assert sel.event("goal", ours=False, now=8.0) == "b"  # b has run 3 s now
    assert sel.weights["b"] == 0.25
    assert sel.event("free_kick", ours=True, now=9.0) == "b"
    assert sel.weights["b"] == pytest.approx(0.25 * 4 / 3)


def test_a_play_that_ended_long_ago_gets_no_credit_for_a_late_goal():
    sel = PlaySelector({"a": 1.0, "b": 1.0})
    sel.start("a", 0.0)
    sel.end(3.0)
    sel.start("b", 9.0)
    # 9.5: b ran 0.5 s (too short to be responsible, and to be credited), a ended 6.5 s ago
    assert sel.event("goal", ours=True, now=9.5) == "b"
    assert sel.weights == {"a": 1.0, "b": 1.0}


def test_weights_are_saved_and_loaded_per_opponent(tmp_path):
    path = tmp_path / "weights.json"
    sel = PlaySelector({"a": 1.0, "b": 1.0})
    sel.credit("a", "success", 1.0, 2.0)
    sel.save(path, opponent="cmu")
    other = PlaySelector({"a": 1.0, "b": 2.0})
    other.credit("b", "failure", 1.0, 2.0)
    other.save(path, opponent="scripted")
    fresh = PlaySelector({"a": 1.0, "b": 1.0, "c": 1.0})
    assert fresh.load(path, opponent="cmu") and fresh.weights == {"a": 4.0, "b": 1.0, "c": 1.0}
    assert not fresh.load(path, opponent="nobody")
    assert PlaySelector({"b": 1.0}).load(path, "scripted")


def test_bad_input_is_rejected_with_clear_messages(tmp_path):
    with pytest.raises(ValueError, match="at least one play"):
        PlaySelector({})
    with pytest.raises(ValueError, match="weight must be"):
        PlaySelector({"a": 0.0})
    sel = PlaySelector({"a": 1.0})
    with pytest.raises(ValueError, match="unknown play"):
        sel.select(["z"], 0.0)
    with pytest.raises(ValueError, match="outcome must be one of"):
        sel.credit("a", "won", 0.0, 2.0)
    with pytest.raises(ValueError, match="event kind"):
        sel.event("corner", True, 0.0)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not a weights file"):
        sel.load(bad)
