"""``ssl-soccer bench opponent-model`` (issue 7): a tiny run is well formed — both arms on the same seeds, the
per-game scores behind the paired figures, the checks."""

from __future__ import annotations

import json

import pytest

from experiments.bench_opponent_model import bench_opponent_model


def test_tiny_opponent_model_bench_pairs_both_arms_game_by_game() -> None:
    r = bench_opponent_model(games=2, minutes=0.1, opponents=("static-wall",), update_frames=200)
    json.dumps(r)
    entry = r["opponents"]["static-wall"]
    scores = entry["scores"]
    assert len(scores["with_model"]) == len(scores["without_model"]) == 2
    diffs = [(a - b) - (c - d) for (a, b), (c, d) in zip(scores["with_model"], scores["without_model"])]
    assert entry["paired"]["difference_mean"] == pytest.approx(sum(diffs) / 2)
    for arm in ("with_model", "without_model"):
        rec = entry[arm]
        assert rec["wins"] + rec["draws"] + rec["losses"] == 2
        assert rec["goals_for"] == sum(a for a, _ in scores[arm])
        assert {p["play"] for p in entry["plays"][arm]}  # the play statistics of the arm's team
    assert all(name.startswith("opp_") and 0 < n <= 2 for name, n in entry["model_predicates"].items())
    assert [c["name"] for c in r["checks"]][0].startswith("OpponentModel.update")
    assert all(set(c) >= {"name", "value", "unit", "target", "met"} for c in r["checks"])
    with pytest.raises(ValueError, match="games must be >= 2"):
        bench_opponent_model(games=1, opponents=("static-wall",))
