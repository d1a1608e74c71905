"""The ssl-soccer command line: a match with a video and JSON, the env benchmark's record."""

from __future__ import annotations

import json
import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

from experiments.bench import bench_env, check  # noqa: E402
from experiments.cli import main  # noqa: E402


def test_match_command_writes_video_and_json(tmp_path, capsys):
    video = tmp_path / "match.gif"
    result = tmp_path / "result.json"
    code = main(
        [
            "match",
            "--blue",
            "scripted",
            "--yellow",
            "ballchaser",
            "--minutes",
            "0.2",
            "--seed",
            "2",
            "--video",
            str(video),
            "--json",
            str(result),
            "--no-progress",
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "final score" in out
    assert video.stat().st_size > 1000
    record = json.loads(result.read_text())
    assert record["steps"] == pytest.approx(0.2 * 60 * 60, abs=2)
    assert record["winner"] in ("blue", "yellow", "draw")
    assert set(record["provenance"]) >= {"commit", "dirty", "time_utc"}
    import imageio.v3 as iio

    frames = iio.imread(video, index=None)
    assert frames.shape[0] >= 2 and frames.shape[-1] in (3, 4)


def test_match_command_reports_bad_input(capsys):
    assert main(["match", "--blue", "nobody", "--no-progress", "--minutes", "0.01"]) == 2
    assert "unknown team" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["match", "--field", "moon"])


def test_teams_command_lists_baselines(capsys):
    assert main(["teams"]) == 0
    listed = capsys.readouterr().out.split()
    assert "scripted" in listed
    assert {"playbook:PATH", "playbook-model:PATH", "rl:PATH", "path/to/file.py:ClassName"} <= set(listed)


def test_bench_env_record_has_the_issue_checks():
    record = bench_env(repeats=1, steps=60)
    names = [c["name"] for c in record["checks"]]
    assert any("steps per second" in n for n in names)
    assert sum("bare-physics" in n for n in names) == 2
    for c in record["checks"]:
        assert set(c) == {"name", "value", "unit", "target", "met"}
        assert isinstance(c["value"], float) and c["value"] > 0
        assert c["met"] == check(c["name"], c["value"], c["unit"], c["target"])["met"]
    r = record["results"]["6v6_division_b"]
    assert r["robots"] == 12 and r["env_steps_per_s"] > 0 and r["bare_physics_steps_per_s"] > r["env_steps_per_s"]


def test_check_direction():
    assert check("x", 2.0, "u", "<= 3.0")["met"] and not check("x", 4.0, "u", "<= 3.0")["met"]
    assert check("y", 5000.0, "u", ">= 3000")["met"] and not check("y", 10.0, "u", ">= 3000")["met"]


def test_bench_tracker_command_prints_checks(capsys):
    assert main(["bench", "tracker", "--seconds", "2", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["benchmark"] == "tracker"
    names = [c["name"] for c in record["checks"]]
    assert any("their robots" in n for n in names) and any("ball" in n for n in names)
    assert all(isinstance(c["met"], bool) for c in record["checks"])
    # where the figures came from: this checkout's commit (or None outside git), the machine and when
    p = record["provenance"]
    assert p["commit"] is None or (len(p["commit"]) == 40 and int(p["commit"], 16) >= 0)
    assert p["dirty"] in (True, False, None) and p["cpus"] >= 1 and p["time_utc"].endswith("+00:00")


def test_provenance_names_the_commit_of_the_code_that_was_imported(tmp_path, monkeypatch):
    import subprocess

    from experiments import provenance as prov

    monkeypatch.chdir(tmp_path)  # the working directory does not matter, the package's checkout does
    p = prov.provenance()
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=prov.code_root(), capture_output=True, text=True)
    if head.returncode == 0 and (prov.code_root() / ".git").exists():
        assert p["commit"] == head.stdout.strip()
        assert isinstance(p["dirty"], bool)
    else:
        assert p["commit"] is None and p["dirty"] is None
    # no git at all: no commit, no crash
    monkeypatch.setattr(prov, "_git", lambda *args: None)
    assert prov.provenance()["commit"] is None and prov.provenance()["dirty"] is None


def test_bench_rejects_options_of_another_benchmark(capsys):
    assert main(["bench", "env", "--moves", "3"]) == 2
    assert "takes --repeats" in capsys.readouterr().err
    assert main(["bench", "env", "--keep-weights"]) == 2
    assert "not --keep-weights" in capsys.readouterr().err  # the flag as typed, not its dest name


def test_bench_errt_command_includes_the_crossing_runs(capsys):
    assert main(["bench", "errt", "--scenes", "14", "--sequences", "2", "--crossing-runs", "1", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["crossing"]["runs"] == 1 and record["crossing"]["robots"] == 5
    names = [c["name"] for c in record["checks"]]
    assert any("crossing runs: collisions" in n for n in names) and any("replanning" in n for n in names)


def test_tournament_reports_win_rates_with_wilson_intervals(capsys):
    import json

    from experiments.cli import main
    from experiments.tournament import wilson_interval

    assert main(["tournament", "--blue", "scripted", "--yellow", "idle", "--games", "2", "--minutes", "0.2",
                 "--json"]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    assert summary["games"] == 2 and summary["wins"] + summary["draws"] + summary["losses"] == 2
    lo, hi = summary["win_rate_wilson95"]
    assert 0.0 <= lo <= summary["win_rate"] <= hi <= 1.0
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert main(["tournament", "--games", "0"]) == 2


def test_model_command_collects_saves_and_redraws(tmp_path, capsys):
    from experiments.cli import main

    assert main(["model", "--opponent", "static-wall", "--seconds", "8", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "roles:" in out and (tmp_path / "static-wall.npz").exists()
    assert len(list(tmp_path.glob("opponent_model_*.png"))) == 4
    assert main(["model", "--from", str(tmp_path / "static-wall.npz"), "--out", str(tmp_path / "again")]) == 0
    assert len(list((tmp_path / "again").glob("*.png"))) == 4
    assert main(["model", "--from", str(tmp_path / "nothing.npz")]) != 0
    assert "no such model file" in capsys.readouterr().err


def test_run_command_needs_a_serial_port_for_real_robots_and_plays_the_embedded_sim(capsys):
    from experiments.cli import main

    assert main(["run", "--backend", "real"]) != 0
    assert "--serial" in capsys.readouterr().err
    assert main(["run", "--backend", "sim", "--duration", "2", "--no-referee"]) == 0
    out = capsys.readouterr().out
    record = json.loads(out[out.index("{") :])
    assert record["backend"] == "sim" and record["sim_time_s"] == pytest.approx(2.0, abs=0.05)


def test_bench_hardware_prints_checks(capsys):
    from experiments.cli import main

    assert main(["bench", "hardware", "--seconds", "2", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    names = [c["name"] for c in record["checks"]]
    assert record["checks"] and all({"name", "value", "unit", "target", "met"} <= set(c) for c in record["checks"])
    assert any("radio" in n or "path" in n for n in names)


def test_tournament_with_the_league_fouls_counts_them(capsys):
    import json

    from experiments.cli import main

    args = ["tournament", "--blue", "scripted", "--yellow", "ballchaser", "--games", "2", "--minutes", "0.5", "--json"]
    assert main(args + ["--fouls"]) == 0
    summary = json.loads(capsys.readouterr().out)
    per_game = [r["fouls"] for r in summary["results"]]
    total: dict[str, int] = {}
    for counts in per_game:
        for event, n in counts.items():
            total[event] = total.get(event, 0) + n
    assert summary["fouls"] == total and sum(total.values()) > 0  # these two teams foul within a minute
    assert all(e.startswith(("defender_in", "attacker_in", "dribbled", "kicked", "crash")) for e in total)
    # without the flag the referee calls none, and the summary has no foul counts
    assert main(args) == 0
    plain = json.loads(capsys.readouterr().out)
    assert "fouls" not in plain and all("fouls" not in r for r in plain["results"])


def test_compare_pairs_two_tournaments_by_seed(tmp_path, capsys):
    from experiments.cli import main
    from experiments.tournament import paired_comparison

    def summary(scores):
        return {"results": [{"seed": s, "score_blue": b, "score_yellow": y} for s, (b, y) in scores.items()]}

    before = summary({0: (0, 2), 1: (1, 1), 2: (0, 1), 7: (3, 0)})
    after = summary({0: (1, 2), 1: (2, 1), 2: (0, 0), 9: (0, 5)})  # seeds 7 and 9 are not shared
    r = paired_comparison(before, after)
    assert r["seeds"] == 3 and r["difference_mean"] == pytest.approx(1.0)
    assert r["before"] == {"won": 0, "drawn": 1, "lost": 2, "goals_for": 1, "goals_against": 4}
    assert r["after"]["won"] == 1 and r["after"]["drawn"] == 1
    assert r["difference_95"][0] == pytest.approx(1.0) and r["difference_95"][1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="share 1 seed"):
        paired_comparison(before, summary({7: (0, 0)}))
    with pytest.raises(ValueError, match="results"):
        paired_comparison({}, after)
    (tmp_path / "a.json").write_text(json.dumps(before))
    (tmp_path / "b.json").write_text(json.dumps(after))
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 0
    assert "+1.00" in capsys.readouterr().out
    (tmp_path / "c.json").write_text("not json")
    assert main(["compare", str(tmp_path / "a.json"), str(tmp_path / "c.json")]) != 0


def test_every_help_text_renders(capsys):
    """`--help` of the program and of each subcommand prints (a stray `%` in a help string once crashed it)."""
    from experiments.cli import build_parser

    parser = build_parser()
    subactions = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    names = list(subactions[0].choices)
    assert "tournament" in names and "bench" in names
    for argv in [["--help"]] + [[name, "--help"] for name in names]:
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0, argv
        assert "usage:" in capsys.readouterr().out


def test_a_closed_output_pipe_ends_the_command_quietly(tmp_path):
    """`ssl-soccer compare A B | head -1`: when the reader of stdout goes away the command stops without a
    traceback (it printed one from `print` before) and reports SIGPIPE's shell status."""
    import subprocess
    import sys

    games = {"results": [{"seed": s, "score_blue": s % 3, "score_yellow": 1} for s in range(40)]}
    (tmp_path / "a.json").write_text(json.dumps(games))
    (tmp_path / "b.json").write_text(json.dumps(games))
    proc = subprocess.Popen(
        [sys.executable, "-m", "experiments.cli", "compare", str(tmp_path / "a.json"), str(tmp_path / "b.json")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
    )
    proc.stdout.close()  # the reader is gone before the command writes anything
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert "Traceback" not in err and "BrokenPipe" not in err, err
