"""``ssl-soccer bench agent`` (issue 6): a tiny run is well formed and its figures are consistent."""

from __future__ import annotations

import json
import math

from experiments.bench_agent import bench_agent, speed_variants


def test_tiny_agent_bench_reports_its_three_checks_with_consistent_figures() -> None:
    r = bench_agent(seconds=2.0, games=2)
    json.dumps(r)  # JSON-ready
    # the real-time factor pools the mirror games: between the slowest and the fastest of them
    assert r["playbook_vs_playbook_games"] == 2 and len(r["playbook_vs_playbook_per_game"]) == 2
    speed = r["playbook_vs_playbook_real_time_factor"]
    assert min(r["playbook_vs_playbook_per_game"]) <= speed <= max(r["playbook_vs_playbook_per_game"])
    names = [c["name"] for c in r["checks"]]
    assert len(names) == 3 and any("median" in n for n in names) and any("p99" in n for n in names)
    for c in r["checks"]:
        assert set(c) >= {"name", "value", "unit", "target", "met"}
        assert math.isfinite(c["value"]) and c["value"] > 0
        op, bound = c["target"].split()
        assert c["met"] == (c["value"] <= float(bound) if op == "<=" else c["value"] >= float(bound))
    # 2 s at 60 Hz: one timed act per control step; the frames timed are those with a camera frame (30 Hz)
    assert abs(r["control_steps"] - 120) <= 2
    assert abs(r["frames"] - 60) <= 3
    assert r["frame_ms_median"] <= r["frame_ms_p99"] <= r["frame_ms_max"]
    assert 0 < r["step_ms_mean"] < r["frame_ms_max"]


def test_speed_variants_run_side_by_side() -> None:
    v = speed_variants(seconds=1.0, repeats=1)
    assert set(v) == {"every_step", "vision", "vision_reuse", "vision_reuse_follow", "vision_reuse_hold"}
    for entry in v.values():
        assert len(entry["runs"]) == 1 and entry["median"] > 0


def test_the_mirror_game_count_is_checked() -> None:
    import pytest

    with pytest.raises(ValueError, match="games must be"):
        bench_agent(seconds=1.0, games=0)
