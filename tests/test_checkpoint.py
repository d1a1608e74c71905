"""Checkpointed runs (experiments.checkpoint): a tournament or an opponent-model benchmark stopped part way
resumes from its file, plays only what is missing and reports what an uninterrupted run reports; a file of
another run or of other code is refused before anything is played."""

from __future__ import annotations

import json

import pytest

import experiments.bench_opponent_model as bom
import experiments.tournament as tournament
from experiments.checkpoint import Checkpoint, code_digest

RUN = dict(games=3, minutes=0.2, seed=7, anatomy=True)


def _same(summary):
    """A summary as stored, without the games' wall times."""
    s = json.loads(json.dumps(summary))
    for r in s["results"]:
        r.pop("wall_s", None)
    return s


@pytest.fixture
def counted_games(monkeypatch):
    played = []
    real = tournament._game

    def game(job):
        played.append(job[5])
        return real(job)

    monkeypatch.setattr(tournament, "_game", game)
    return played


def test_a_stopped_tournament_resumes_from_its_checkpoint_and_reports_the_whole_runs_summary(tmp_path, counted_games):
    whole = tournament.run_tournament("scripted", "ballchaser", **RUN)
    path = tmp_path / "run.jsonl"
    first = tournament.run_tournament("scripted", "ballchaser", **RUN, checkpoint=path)
    assert _same(first) == _same(whole)
    lines = path.read_text().splitlines(keepends=True)
    assert len(lines) == 4 and json.loads(lines[0])["key"]["blue"] == "scripted"
    # a crash while the third game was written: two whole games and half a line
    path.write_text("".join(lines[:3]) + lines[3][: len(lines[3]) // 2])
    counted_games.clear()
    resumed = tournament.run_tournament("scripted", "ballchaser", **RUN, checkpoint=path)
    assert counted_games == [9]  # only the game that was lost
    assert _same(resumed) == _same(whole)
    assert len(path.read_text().splitlines()) == 4
    # nothing left to play; and the same file serves a longer run on the same teams (games keyed by seed)
    counted_games.clear()
    assert _same(tournament.run_tournament("scripted", "ballchaser", **RUN, checkpoint=path)) == _same(whole)
    assert counted_games == []
    longer = tournament.run_tournament("scripted", "ballchaser", **{**RUN, "games": 4}, checkpoint=path)
    assert counted_games == [10] and longer["games"] == 4
    assert _same(longer)["results"][:3] == _same(whole)["results"]
    assert [r["seed"] for r in longer["results"]] == [7, 8, 9, 10]


def test_a_checkpoint_of_another_run_or_of_other_code_is_refused_before_any_game(tmp_path, counted_games, monkeypatch):
    path = tmp_path / "run.jsonl"
    tournament.run_tournament("scripted", "ballchaser", games=1, minutes=0.1, seed=3, checkpoint=path)
    counted_games.clear()
    with pytest.raises(ValueError, match=r"another run \(minutes: 0.1 there, 0.2 now\)"):
        tournament.run_tournament("scripted", "ballchaser", games=1, minutes=0.2, seed=3, checkpoint=path)
    with pytest.raises(ValueError, match="another run .*yellow: 'ballchaser' there, 'idle' now"):
        tournament.run_tournament("scripted", "idle", games=1, minutes=0.1, seed=3, checkpoint=path)
    monkeypatch.setattr("experiments.checkpoint.code_digest", lambda root=None: "0" * 16)
    with pytest.raises(ValueError, match="other code"):
        tournament.run_tournament("scripted", "ballchaser", games=1, minutes=0.1, seed=3, checkpoint=path)
    assert counted_games == []


def test_unreadable_checkpoint_files_say_which_line_is_wrong(tmp_path):
    key = {"run": "x"}
    path = tmp_path / "a.jsonl"
    ck = Checkpoint(path, key, code="c")
    ck.add("1", {"score": [1, 0]})
    ck.add("2", [2, 2])
    assert Checkpoint(path, key, code="c").done == {"1": {"score": [1, 0]}, "2": [2, 2]}
    text = path.read_text().splitlines(keepends=True)
    path.write_text(text[0] + "garbage\n" + text[2])
    with pytest.raises(ValueError, match="line 2: not a JSON line"):
        Checkpoint(path, key, code="c")
    path.write_text(text[0] + '{"no id": 1}\n')
    with pytest.raises(ValueError, match=r"line 2: expected \{\"id\""):
        Checkpoint(path, key, code="c")
    other = tmp_path / "other.jsonl"
    other.write_text('{"games": 3}\n')
    with pytest.raises(ValueError, match="not an ssl-soccer checkpoint"):
        Checkpoint(other, key, code="c")
    # a header cut off by a crash: the file starts again
    cut = tmp_path / "cut.jsonl"
    cut.write_text('{"format": "ssl-soc')
    assert Checkpoint(cut, key, code="c").done == {}
    assert json.loads(cut.read_text().splitlines()[0])["key"] == key


def test_the_code_digest_follows_the_source_and_the_playbook(tmp_path):
    for top in ("sslenv", "plays"):
        (tmp_path / top).mkdir()
    (tmp_path / "sslenv" / "a.py").write_text("x = 1\n")
    (tmp_path / "plays" / "b.play").write_text("PLAY A\n")
    d = code_digest(tmp_path)
    assert d == code_digest(tmp_path) and len(d) == 16
    (tmp_path / "plays" / "b.play").write_text("PLAY B\n")
    assert code_digest(tmp_path) != d
    (tmp_path / "plays" / "b.play").write_text("PLAY A\n")
    (tmp_path / "sslenv" / "notes.txt").write_text("not code")
    assert code_digest(tmp_path) == d


def test_a_stopped_opponent_model_benchmark_plays_only_its_missing_series(tmp_path, monkeypatch):
    played = []

    def series(blue, yellow, games, minutes, seed, field="cmdragons2002", keep_weights=False):
        played.append((blue, yellow))
        k = len(blue) + len(yellow)
        scores = [((k + g) % 4, (k * g) % 3) for g in range(games)]
        return {"blue": blue, "yellow": yellow, "scores": scores, "model_seconds": 1.0, "plays": None,
                "model_predicates": [[] for _ in scores]}  # fmt: skip

    monkeypatch.setattr(bom, "play_series", series)
    opts = dict(games=4, minutes=0.5, seed=11, opponents=("static-wall", "swarm"), update_frames=100)
    whole = bom.bench_opponent_model(**opts)
    path = tmp_path / "bench.jsonl"
    bom.bench_opponent_model(**opts, checkpoint=path)
    lines = path.read_text().splitlines(keepends=True)
    assert len(lines) == 5 and len(played) == 8
    path.write_text("".join(lines[:3]))  # stopped after two of the four series
    played.clear()
    resumed = bom.bench_opponent_model(**opts, checkpoint=path)
    assert played == [("playbook-model", "swarm"), ("playbook", "swarm")]
    assert resumed["opponents"] == json.loads(json.dumps(whole["opponents"]))
    with pytest.raises(ValueError, match="another run"):
        bom.bench_opponent_model(**{**opts, "games": 5}, checkpoint=path)


def test_the_cli_takes_a_checkpoint_for_tournaments_and_the_opponent_model_benchmark_only(tmp_path, capsys):
    from experiments.cli import main

    path = tmp_path / "t.jsonl"
    argv = ["tournament", "--blue", "scripted", "--yellow", "idle", "--games", "2", "--minutes", "0.1"]
    assert main([*argv, "--checkpoint", str(path), "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["games"] == 2
    assert "2/2" in out.err and "blue 0 won, 2 drawn, 0 lost" in out.err  # the progress bar, on stderr
    assert len(path.read_text().splitlines()) == 3
    assert main([*argv, "--checkpoint", str(path), "--json", "--no-progress"]) == 0  # both games from the file
    assert capsys.readouterr().err == ""
    assert main(["bench", "tracker", "--checkpoint", str(tmp_path / "x.jsonl")]) == 2
    assert "not --checkpoint" in capsys.readouterr().err
    assert not (tmp_path / "x.jsonl").exists()
