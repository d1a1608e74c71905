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


def _stored(seed: int, with_model: list[list[int]], without: list[list[int]], **changes) -> dict:
    """A record as ``bench opponent-model --json`` stores it (built from scores; no games played)."""
    from experiments.bench_opponent_model import _paired, _record

    plays = [{"play": "P", "runs": 2, "seconds": 10.0, "goals_for": 1, "weight": 3.0}]
    entry = {
        "with_model": _record([tuple(g) for g in with_model]),
        "without_model": _record([tuple(g) for g in without]),
        "paired": _paired([tuple(g) for g in with_model], [tuple(g) for g in without]),
        "model_seconds": 100.0,
        "scores": {"with_model": with_model, "without_model": without},
        "plays": {"with_model": plays, "without_model": plays},
        "model_predicates": {"opp_swarms_ball": 1},
    }
    record = {
        "benchmark": "opponent-model", "games": len(with_model), "minutes": 2.0, "seed": seed,
        "arms": ["playbook-model", "playbook"], "keep_weights": False, "update": {"median_ms": 0.07 + seed / 1000},
        "opponents": {"swarm": entry}, "checks": [],
    }  # fmt: skip
    record.update(changes)
    return record


def test_pooling_two_series_recomputes_every_figure_over_all_their_games() -> None:
    from experiments.bench_opponent_model import _paired, pool_opponent_model

    a = _stored(0, [[2, 0], [1, 1], [0, 1]], [[1, 0], [0, 2], [0, 1]])
    b = _stored(3, [[3, 0], [1, 0]], [[1, 1], [1, 0]])
    pooled = pool_opponent_model([b, a])  # any order: games are put in seed order
    entry = pooled["opponents"]["swarm"]
    assert pooled["games"] == 5 and pooled["seed"] == 0
    assert entry["scores"]["with_model"] == [[2, 0], [1, 1], [0, 1], [3, 0], [1, 0]]
    expected = _paired([(2, 0), (1, 1), (0, 1), (3, 0), (1, 0)], [(1, 0), (0, 2), (0, 1), (1, 1), (1, 0)])
    assert entry["paired"] == pytest.approx(expected)
    assert entry["with_model"]["goals_for"] == 7 and entry["without_model"]["goals_against"] == 4
    assert entry["plays"]["with_model"] == [{"play": "P", "runs": 4, "seconds": 20.0, "goals_for": 2}]
    assert entry["model_predicates"] == {"opp_swarms_ball": 2}
    assert pooled["update"]["median_ms"] == pytest.approx(0.073)  # the slower series' median
    better = next(c for c in pooled["checks"] if "improves" in c["name"])
    assert better["value"] == (expected["difference_mean"] > 0)
    assert pooled["same_commit"] is None  # these records do not say where they came from


def test_pooling_keeps_each_parts_provenance_and_says_whether_one_commit_made_them() -> None:
    from experiments.bench_opponent_model import pool_opponent_model

    def made(commit: str, dirty: bool = False) -> dict:
        return {"commit": commit, "dirty": dirty, "time_utc": "2026-12-14T19:00:00+00:00"}

    a = _stored(0, [[1, 0], [0, 0]], [[0, 0], [0, 1]], provenance=made("a" * 40))
    b = _stored(2, [[1, 0], [2, 0]], [[0, 0], [1, 1]], provenance=made("a" * 40))
    pooled = pool_opponent_model([a, b])
    assert pooled["same_commit"] is True
    assert [p["provenance"]["commit"] for p in pooled["pooled_from"]] == ["a" * 40, "a" * 40]
    other = _stored(2, [[1, 0], [2, 0]], [[0, 0], [1, 1]], provenance=made("b" * 40))
    assert pool_opponent_model([a, other])["same_commit"] is False
    dirty = _stored(2, [[1, 0], [2, 0]], [[0, 0], [1, 1]], provenance=made("a" * 40, dirty=True))
    assert pool_opponent_model([a, dirty])["same_commit"] is False


def test_pooling_refuses_overlapping_seeds_and_different_protocols() -> None:
    from experiments.bench_opponent_model import pool_opponent_model

    a = _stored(0, [[1, 0], [0, 0]], [[0, 0], [0, 1]])
    with pytest.raises(ValueError, match="seeds overlap"):
        pool_opponent_model([a, _stored(1, [[1, 0], [0, 0]], [[0, 0], [0, 1]])])
    with pytest.raises(ValueError, match="differ in 'minutes'"):
        pool_opponent_model([a, _stored(2, [[1, 0], [0, 0]], [[0, 0], [0, 1]], minutes=1.0)])
    with pytest.raises(ValueError, match="at least two"):
        pool_opponent_model([a])
    with pytest.raises(ValueError, match="not an opponent-model benchmark"):
        pool_opponent_model([a, {"benchmark": "agent"}])


def test_cli_pools_stored_records_and_refuses_options_that_would_play(tmp_path, capsys) -> None:
    from experiments.cli import main

    paths = []
    for seed in (0, 2):
        path = tmp_path / f"r{seed}.json"
        path.write_text(json.dumps(_stored(seed, [[1, 0], [2, 0]], [[0, 0], [1, 1]])))
        paths.append(str(path))
    assert main(["bench", "opponent-model", "--pool", *paths, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["games"] == 4 and [(p["seed"], p["games"]) for p in out["pooled_from"]] == [(0, 2), (2, 2)]
    assert main(["bench", "opponent-model", "--pool", *paths, "--games", "5"]) != 0
    assert "plays no games: it takes no --games" in capsys.readouterr().err
    assert main(["bench", "opponent-model", "--pool", paths[0], str(tmp_path / "missing.json")]) != 0
    assert "no benchmark record at" in capsys.readouterr().err


def test_compare_takes_one_arm_of_opponent_model_records_over_their_shared_seeds(tmp_path, capsys) -> None:
    from experiments.bench_opponent_model import arm_games, pool_opponent_model
    from experiments.cli import main

    old = _stored(0, [[1, 0], [0, 0], [2, 1]], [[0, 0], [0, 1], [1, 1]])
    new = _stored(1, [[3, 0], [1, 0], [0, 2]], [[1, 0], [0, 2], [0, 0]])  # seeds 1-3: shares 1 and 2
    games = arm_games(old, arm="with_model")
    assert games["blue"] == "playbook-model" and games["yellow"] == "swarm"
    assert [(g["seed"], g["score_blue"], g["score_yellow"]) for g in games["results"]] == [
        (0, 1, 0),
        (1, 0, 0),
        (2, 2, 1),
    ]
    # a pooled record numbers its games by the seeds of its parts
    pooled = pool_opponent_model([old, _stored(5, [[0, 1], [1, 1]], [[0, 0], [0, 0]])])
    assert [g["seed"] for g in arm_games(pooled, "swarm")["results"]] == [0, 1, 2, 5, 6]
    with pytest.raises(ValueError, match="did not play 'static-wall'"):
        arm_games(old, "static-wall")
    with pytest.raises(ValueError, match="arm must be"):
        arm_games(old, arm="both")
    with pytest.raises(ValueError, match="not an opponent-model"):
        arm_games({"benchmark": "agent"})
    (tmp_path / "old.json").write_text(json.dumps(old))
    (tmp_path / "new.json").write_text(json.dumps(new))
    assert main(["compare", str(tmp_path / "old.json"), str(tmp_path / "new.json")]) == 0
    out = capsys.readouterr().out
    # shared seeds 1 and 2: model arm (0 : 0, 2 : 1) before, (3 : 0, 1 : 0) after: +3 and +0 → +1.50
    assert "over 2 shared seeds" in out and "+1.50" in out
    args = ["compare", str(tmp_path / "old.json"), str(tmp_path / "old.json"), "--before-arm", "without_model"]
    assert main(args) == 0
    # the record's own paired figure: with − without over its three games
    assert f"{old['opponents']['swarm']['paired']['difference_mean']:+.2f}" in capsys.readouterr().out


def test_arms_take_any_team_names_and_the_shipped_book_by_path_plays_the_named_teams_games() -> None:
    from pathlib import Path

    book = Path(__file__).resolve().parents[1] / "plays" / "default.plb"
    r = bench_opponent_model(
        games=2,
        minutes=0.1,
        opponents=("static-wall",),
        update_frames=200,
        arms=(f"playbook-model:{book}", "playbook-model"),
    )
    assert r["arms"] == [f"playbook-model:{book}", "playbook-model"]
    entry = r["opponents"]["static-wall"]
    assert entry["scores"]["with_model"] == entry["scores"]["without_model"]
    assert entry["plays"]["with_model"] == entry["plays"]["without_model"]  # the same games, play for play
    assert entry["paired"]["difference_mean"] == 0.0
    with pytest.raises(ValueError, match="arms must be two different team names"):
        bench_opponent_model(games=2, opponents=("static-wall",), arms=("playbook", "playbook"))
    with pytest.raises(ValueError, match="unknown team 'nobody'"):
        bench_opponent_model(games=2, opponents=("nobody",))
    with pytest.raises(ValueError, match="no playbook file"):
        bench_opponent_model(games=2, opponents=("swarm",), arms=("playbook-model:missing.plb", "playbook"))


def test_cli_arms_are_two_comma_separated_team_names(capsys) -> None:
    from experiments.cli import main

    assert main(["bench", "opponent-model", "--arms", "playbook-model", "--games", "2"]) != 0
    assert "arms must be two different team names, WITH,WITHOUT" in capsys.readouterr().err
    assert main(["bench", "agent", "--arms", "playbook-model,playbook"]) != 0
    assert "not --arms" in capsys.readouterr().err
