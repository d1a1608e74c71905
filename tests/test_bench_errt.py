"""The ERRT benchmark: a tiny run's record, the visibility-graph shortest path, the picture."""

from __future__ import annotations

import math

import numpy as np
import pytest

from experiments.bench_errt import CLASSES, bench_errt, make_scene, shortest_path_length
from playbook_agent.navigation import ERRTPlanner, Obstacles, RRTPlanner, path_length

BOUNDS = (-1.5, -1.2, 1.5, 1.2)


@pytest.fixture(scope="module")
def tiny() -> dict:
    return bench_errt(scenes=14, sequences=2, frames=20, seed=0)


def test_tiny_run_reports_every_class_and_well_formed_checks(tiny: dict) -> None:
    assert set(tiny["static"]) == set(CLASSES)
    for kind in CLASSES:
        st = tiny["static"][kind]
        assert st["scenes"] == 2
        for name in ("errt", "rrt"):
            s = st[name]
            assert 0.0 <= s["success"] <= 1.0
            assert s["collisions"] == 0
            assert s["nodes_mean"] >= 0
            assert s["time_median_ms"] <= s["time_p99_ms"] + 1e-9
    assert tiny["static"]["unreachable"]["errt"]["success"] == 0.0  # the ring is sealed
    assert "correct_partial" in tiny["static"]["unreachable"]["errt"]
    rep = tiny["replanning"]
    assert rep["sequences"] == 2 and rep["frames"] == 20
    assert rep["errt"]["collisions"] == 0 and rep["rrt"]["collisions"] == 0
    names = [c["name"] for c in tiny["checks"]]
    assert len(names) == len(set(names)) == len(CLASSES) + 4
    for c in tiny["checks"]:
        assert set(c) == {"name", "value", "unit", "target", "met"}
        assert isinstance(c["met"], bool)
        assert c["target"].split(" ")[0] in ("<=", ">=")


def test_scene_classes_are_deterministic_and_well_posed() -> None:
    for i, kind in enumerate(CLASSES):
        a = make_scene(kind, np.random.default_rng((3, i)), i)
        b = make_scene(kind, np.random.default_rng((3, i)), i)
        assert a.start == b.start and a.goal == b.goal
        np.testing.assert_array_equal(a.obstacles.centers, b.obstacles.centers)
        assert a.obstacles.point_free(a.goal)
        assert a.obstacles.point_free(a.start) == (kind != "start_inside")


def _tangent_arc_tangent(d: float, r: float) -> float:
    """Shortest path between two points at distance ``d`` either side of a circle of radius ``r``."""
    return 2 * math.sqrt(d * d - r * r) + r * (math.pi - 2 * math.acos(r / d))


@pytest.mark.parametrize("r", [0.1, 0.3, 0.6])
def test_shortest_path_matches_tangent_arc_tangent(r: float) -> None:
    obs = Obstacles.from_circles([(0.0, 0.0)], [r], bounds=BOUNDS)
    got = shortest_path_length(obs, (-1.0, 0.0), (1.0, 0.0), per_circle=96)
    exact = _tangent_arc_tangent(1.0, r)
    assert exact - 1e-9 <= got <= exact * 1.02


def test_shortest_path_around_a_box_and_when_enclosed() -> None:
    box = Obstacles.from_circles([], [], boxes=[(-0.2, -0.5, 0.2, 0.5)], bounds=BOUNDS)
    exact = 2 * math.hypot(0.8, 0.5) + 0.4
    assert shortest_path_length(box, (-1.0, 0.0), (1.0, 0.0)) == pytest.approx(exact, rel=1e-3)
    ring = [(0.25 * math.cos(a), 0.25 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)]
    sealed = Obstacles.from_circles(ring, [0.1] * 12, bounds=BOUNDS)
    assert math.isinf(shortest_path_length(sealed, (-1.0, 0.3), (0.0, 0.0)))
    assert shortest_path_length(sealed, (-1.0, 0.5), (1.0, 0.5)) == pytest.approx(2.0)  # free straight line


@pytest.mark.parametrize(
    "centres, radii, boxes",
    [
        ([(0.0, 0.0)], [0.3], []),
        ([(0.0, 0.05), (0.45, -0.1)], [0.2, 0.15], []),
        ([(0.0, y) for y in np.arange(-1.1, 0.5, 0.15)], [0.1] * 11, []),
        ([(0.4, 0.3)], [0.12], [(-0.2, -0.6, 0.1, 0.4)]),
    ],
)
def test_shortest_path_is_no_longer_than_any_planner_path(centres, radii, boxes) -> None:
    obs = Obstacles.from_circles(centres, radii, boxes, bounds=BOUNDS)
    start, goal = (-1.0, 0.1), (1.0, -0.05)
    best = shortest_path_length(obs, start, goal, per_circle=96)
    assert math.isfinite(best)
    for planner_type in (ERRTPlanner, RRTPlanner):
        for seed in range(4):
            res = planner_type(seed=seed).plan(start, goal, obs)
            if res.reached:
                assert best <= path_length(res.smoothed) + 1e-9
                assert best <= path_length(res.path) + 1e-9


def test_picture_is_written(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "errt.png"
    record = bench_errt(scenes=7, sequences=1, frames=5, seed=1, picture=str(out))
    assert record["picture"] == str(out)
    assert out.exists() and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
