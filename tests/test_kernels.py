"""The compiled planner and velocity-check loops give the Python reference's results bit for bit."""

from __future__ import annotations

import functools
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from playbook_agent.navigation import _kernels
from playbook_agent.navigation.errt import ERRTConfig, ERRTPlanner, RRTPlanner
from playbook_agent.navigation.obstacles import Obstacles
from playbook_agent.navigation.safety import VelocitySafety
from sslenv import _jit

pytestmark = pytest.mark.skipif(not _jit.JIT, reason="numba is not available (or SSL_SOCCER_JIT=0)")

BOUNDS = (-3.0, -2.0, 3.0, 2.0)


def _scene(rng: np.random.Generator, n_circles: int, n_boxes: int) -> Obstacles:
    centers = rng.uniform((-2.8, -1.8), (2.8, 1.8), (n_circles, 2))
    radii = rng.uniform(0.08, 0.3, n_circles)
    lo = rng.uniform((-2.5, -1.5), (2.0, 1.2), (n_boxes, 2))
    boxes = np.hstack([lo, lo + rng.uniform(0.1, 0.8, (n_boxes, 2))])
    return Obstacles.from_circles(centers, radii, boxes, bounds=BOUNDS, margin=float(rng.choice([0.0, 0.02])))


def _both(monkeypatch: pytest.MonkeyPatch, run):
    """``run()`` with the compiled loops and again with the Python reference."""
    compiled = run()
    monkeypatch.setattr(_jit, "JIT", False)
    reference = run()
    monkeypatch.setattr(_jit, "JIT", True)
    return compiled, reference


def test_segment_test_agrees_with_the_python_one_on_random_segments() -> None:
    rng = np.random.default_rng(3)
    for k in range(40):
        obs = _scene(rng, int(rng.integers(0, 12)), int(rng.integers(0, 4)))
        bounds, circles, boxes = obs._kernel_arrays()
        ends = rng.uniform((-3.2, -2.2, -3.2, -2.2), (3.2, 2.2, 3.2, 2.2), (200, 4))
        ends[::4, 2:] = ends[::4, :2] + rng.normal(0, 0.08, (50, 2))  # short ones, the planner's case
        ends[::7, 2] = ends[::7, 0]  # vertical and horizontal ones: the slab test's special cases
        ends[::9, 3] = ends[::9, 1]
        got = [_kernels.segment_free(*e, bounds, circles, boxes) for e in ends.tolist()]
        want = [obs._segment_free_xy(*e) for e in ends.tolist()]
        assert got == want, f"scene {k}"
        assert any(got) and not all(got)


def test_compiled_nearest_free_point_is_the_reference_one(monkeypatch) -> None:
    rng = np.random.default_rng(9)
    scenes = [_scene(rng, int(rng.integers(1, 16)), int(rng.integers(0, 4))) for _ in range(30)]
    points = rng.uniform((-3.3, -2.3), (3.3, 2.3), (len(scenes), 40, 2))
    for obs, pts in zip(scenes, points):  # points inside the circles, where the candidates are needed
        pts[:10] = obs.centers[rng.integers(0, obs.n_circles, 10)] + rng.normal(0, 0.05, (10, 2))

    def run():
        return [obs.nearest_free_point(p) for obs, pts in zip(scenes, points) for p in pts.tolist()]

    compiled, reference = _both(monkeypatch, run)
    assert compiled == reference
    moved = sum(q != tuple(p) for q, p in zip(compiled, points.reshape(-1, 2).tolist()))
    assert moved > 200


def test_compiled_ring_search_is_the_reference_one(monkeypatch) -> None:
    """The fallback of nearest_free_point when no candidate is free: crowded scenes, points deep inside them,
    some with nothing free within the search radius, one scene without bounds."""
    rng = np.random.default_rng(13)
    scenes = [_scene(rng, int(rng.integers(20, 60)), int(rng.integers(0, 4))) for _ in range(12)]
    scenes.append(Obstacles.from_circles(rng.uniform(-0.5, 0.5, (30, 2)), np.full(30, 0.25)))
    points = rng.uniform((-3.3, -2.3), (3.3, 2.3), (len(scenes), 12, 2))
    searches = (2.0, 0.05, 0.5)

    def run():
        out = []
        for obs, pts in zip(scenes, points):
            for k, (px, py) in enumerate(pts.tolist()):
                bx, by = obs.clamp_to_bounds((px, py))
                out.append(obs._ring_search(px, py, bx, by, searches[k % 3]))
        return out

    compiled, reference = _both(monkeypatch, run)
    assert compiled == reference
    clamped = [scenes[i].clamp_to_bounds(tuple(p)) for i in range(len(scenes)) for p in points[i].tolist()]
    assert sum(q != c for q, c in zip(compiled, clamped)) > 50  # found a free point (not the fallback)
    assert any(q == c and not scenes[i // 12].point_free(q) for i, (q, c) in enumerate(zip(compiled, clamped)))


@pytest.mark.parametrize("planner_cls", [ERRTPlanner, RRTPlanner])
def test_compiled_tree_search_is_the_reference_one_plan_for_plan(monkeypatch, planner_cls) -> None:
    rng = np.random.default_rng(11)
    scenes = [_scene(rng, int(rng.integers(3, 14)), int(rng.integers(0, 3))) for _ in range(12)]
    queries = rng.uniform((-2.9, -1.9, -2.9, -1.9), (2.9, 1.9, 2.9, 1.9), (len(scenes), 5, 4))

    def run():
        out = []
        for config in (ERRTConfig(), ERRTConfig(max_nodes=150, goal_connect=False, cache_stale_after=None)):
            planner = planner_cls(config, seed=5)
            for obs, qs in zip(scenes, queries):  # the cache carries from plan to plan, as in a game
                for sx, sy, gx, gy in qs.tolist():
                    r = planner.plan((sx, sy), (gx, gy), obs)
                    out.append((r.status, r.path, r.smoothed, r.nodes, r.iterations))
        return out

    compiled, reference = _both(monkeypatch, run)
    assert compiled == reference
    statuses = {s for s, *_ in compiled}
    assert {"trivial", "reached"} <= statuses and statuses & {"partial", "failed"}  # every path was taken


@pytest.mark.parametrize("forward_only", [False, True])
def test_compiled_velocity_check_is_the_reference_one(monkeypatch, forward_only) -> None:
    rng = np.random.default_rng(8)
    safety = VelocitySafety(2.0, 3.0, 0.09, forward_only=forward_only)
    cases = []
    for _ in range(300):
        n = int(rng.integers(0, 10))
        p = rng.uniform(-1, 1, 2)
        others = p + rng.normal(0, 0.5, (n, 2))
        cases.append(
            (
                tuple(p),
                tuple(rng.normal(0, 0.8, 2)),
                tuple(rng.normal(0, 1.5, 2)),
                others,
                rng.normal(0, 0.7, (n, 2)),
                np.full(n, 0.09),
                float(rng.uniform(-math.pi, math.pi)),
                (-1.5, -1.2, 1.5, 1.2) if rng.random() < 0.5 else None,
            )
        )

    def run():
        return [safety.check(*c[:6], heading=c[6], bounds=c[7]) for c in cases]

    compiled, reference = _both(monkeypatch, run)
    assert compiled == reference
    assert sum(r.changed for r in compiled) > 30 and sum(not r.changed for r in compiled) > 30
    assert any(r.changed and not r.safe for r in compiled)  # the least-penetration way out was taken too


def test_the_environment_variable_switches_to_the_python_loops() -> None:
    code = "from sslenv import _jit; print(_jit.JIT)"
    env = {**os.environ, "SSL_SOCCER_JIT": "0"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_compiled_motion_searches_return_what_their_python_source_returns() -> None:
    from playbook_agent.motion.sync_2d import _exact_split, _least_acceleration
    from playbook_agent.motion.trapezoid import _phases, _time

    rng = np.random.default_rng(2)
    for _ in range(2000):
        d, v0, v1 = rng.normal(0, 2.0), rng.normal(0, 2.5), rng.uniform(-1.5, 1.5)
        a, vm = rng.uniform(0.5, 6.0), rng.uniform(1.5, 3.0)
        assert _time(d, v0, v1, a, vm) == _time.py_func(d, v0, v1, a, vm)
        assert _phases(d, v0, v1, a, vm) == _phases.py_func(d, v0, v1, a, vm)
        args = (abs(d), *rng.normal(0, 1.0, 4), a, vm, 0.1, 1.4, 1e-4, 60)
        assert _exact_split(*args) == _exact_split.py_func(*args)
        turn = (rng.uniform(-3.1, 3.1), rng.normal(0, 3.0), rng.uniform(0.0, 3.0), rng.uniform(5, 40), 10.0, 1e-4)
        assert _least_acceleration(*turn) == _least_acceleration.py_func(*turn)


def test_compiled_command_integration_is_the_trackers_python_loop(monkeypatch) -> None:
    from sslenv.types import Team
    from tests.test_tracking import tracked_predictions

    def run() -> list:
        return tracked_predictions("cmdragons2002", 4, 5)

    compiled, reference = _both(monkeypatch, run)
    assert compiled == reference
    moved = [r for r in compiled[-1].robots(Team.BLUE) if abs(r.vx) + abs(r.vy) > 0.1]
    assert moved  # the robots were driven: the commands were integrated


def test_command_queue_arrays_follow_its_lists_through_appends_inserts_and_forgetting() -> None:
    from sslenv.tracking.tracker import _CommandQueue

    rng = np.random.default_rng(6)
    queue = _CommandQueue()
    t = 0.0
    for step in range(600):
        r = rng.random()
        if r < 0.8:
            t += 1 / 60
            queue.add(t, tuple(rng.normal(size=3)))
        elif r < 0.9 and queue.times:  # out of order: sent again for an earlier instant, or in between
            when = float(rng.choice(queue.times)) + (0.0 if rng.random() < 0.5 else 0.004)
            queue.add(when, tuple(rng.normal(size=3)))
        else:
            queue.forget_before(t - float(rng.uniform(0.0, 0.5)))
        times, values = queue.arrays()
        assert times.tolist() == queue.times, step
        assert [tuple(v) for v in values.tolist()] == [tuple(v) for v in queue.values], step


def test_every_module_with_compiled_functions_keys_the_cache() -> None:
    root = _jit._ROOT
    using = sorted(
        str(p.relative_to(root))
        for package in ("sslenv", "playbook_agent")
        for p in (root / package).rglob("*.py")
        if "@compiled" in p.read_text(encoding="utf-8") and p.name != "_jit.py"
    )
    assert using == sorted(_jit.KERNEL_SOURCES)


def test_the_cache_falls_back_to_the_temp_directory_when_home_is_not_writable(monkeypatch, tmp_path) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")  # a cache home below a file cannot be made
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    monkeypatch.setattr(_jit.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    path = _jit.cache_dir()
    assert path.parent == tmp_path / "tmp" / "ssl-soccer" and path.is_dir()
    assert path.name.startswith("numba-")


def test_a_cold_cache_is_told_apart_from_a_warm_one(monkeypatch, tmp_path) -> None:
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert _jit.cache_is_cold()
    (tmp_path / "navigation_x").mkdir()
    (tmp_path / "navigation_x" / "_kernels.grow_block-1.py311.nbi").write_bytes(b"")
    assert not _jit.cache_is_cold()
    monkeypatch.setattr(_jit, "JIT", False)
    (tmp_path / "navigation_x" / "_kernels.grow_block-1.py311.nbi").unlink()
    assert not _jit.cache_is_cold()  # nothing to compile without numba


def test_py_hypot_is_cpythons_math_hypot_bit_for_bit() -> None:
    from playbook_agent.evaluation._kernels import py_hypot

    rng = np.random.default_rng(12)
    for scale in (1e-3, 1.0, 5.0, 1e3):
        for a, b in rng.uniform(-scale, scale, (20000, 2)).tolist():
            assert py_hypot(a, b) == math.hypot(a, b), (a, b)
    for a, b in ((0.0, 0.0), (-0.0, 3.0), (3.0, 4.0), (1e-300, 1e-300), (math.inf, 1.0), (1.0, -math.inf)):
        assert py_hypot(a, b) == math.hypot(a, b), (a, b)
    assert math.isnan(py_hypot(math.nan, 1.0))


def test_compiled_goal_aims_are_the_python_ones() -> None:
    """The sweep of a world model's robots at either goal mouth, compiled and in Python: the same Aim."""
    from playbook_agent.evaluation import aim as aim_module

    rng = np.random.default_rng(5)
    kept = opened = 0
    for k in range(3000):
        x = 1.4 if k % 2 else -1.4
        origin = tuple(rng.uniform((-1.5, -1.2), (1.5, 1.2)).tolist())
        n = int(rng.integers(0, 11))
        # robots anywhere, or crowding the mouth (several open gaps)
        near = sorted((x - 0.8 * math.copysign(1.0, x), x - 0.05 * math.copysign(1.0, x)))
        lo, hi = ((-1.6, -1.3), (1.6, 1.3)) if k % 4 < 2 else ((near[0], -0.6), (near[1], 0.6))
        pts = [tuple(p) for p in rng.uniform(lo, hi, (n, 2)).tolist()]
        if k % 5 == 0 and n:  # a robot on the origin (the cone covers everything)
            pts[0] = (origin[0] + float(rng.normal(0, 0.05)), origin[1] + float(rng.normal(0, 0.05)))
        view = aim_module._view(origin, (x, -0.25), (x, 0.25))
        swept = aim_module._sweep(view, pts, 0.1115, True)
        previous = None
        if k % 3 and len(swept) > 1:  # last frame's aim in the narrowest gap: hysteresis may keep it
            a, b = min(swept, key=lambda iv: iv[1] - iv[0])
            previous = view.point_at(0.5 * (a + b))
        elif k % 3:
            previous = (x, float(rng.uniform(-0.4, 0.4)))
        min_width = 0.0 if k % 4 else 0.02
        hysteresis = math.radians(1.0) if k % 7 else 0.3
        got = aim_module._compiled_aim(origin, (x, -0.25), (x, 0.25), pts, 0.1115, min_width, previous, hysteresis)
        free = [iv for iv in swept if iv[1] - iv[0] >= min_width]
        want = aim_module._aim_from(view, free, previous, hysteresis)
        assert got == want, (k, got, want)
        kept += want.kept_previous
        opened += want.is_open
    assert kept > 20 and 500 < opened < 2900, (kept, opened)  # hysteresis and closed mouths both met
    # the origin on the target line: no view, as the Python path says
    on_line = ((1.4, 0.0), (1.4, -0.25), (1.4, 0.25), [], 0.1, 0.0, None, 0.0)
    assert aim_module._compiled_aim(*on_line) == aim_module._best_aim(*on_line)


def _numpy_has_svml() -> bool:
    """NumPy's AVX-512 builds may take arctan2/arcsin from SVML, a ulp away from the C library's."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # pragma: no cover - older NumPy layouts
        return True
    return bool(features.get("AVX512_SKX"))


def _region_scores(case, kind, points, claims, robot_id, goalie, keep_away):
    from experiments.scenarios_positioning import synthetic_context
    from playbook_agent.tactics import positioning as pos

    ctx = synthetic_context(case.world, np.random.default_rng(0), keep_away=keep_away)
    frame = pos.scoring_frame(ctx)
    ok = pos.allowed_points(points, frame, robot_id, goalie=goalie, claims=claims)
    return ok, pos.score_points(kind, ctx, points, robot_id), pos.lane_open_fractions(frame, points, robot_id)


def test_compiled_region_scores_are_the_numpy_ones(monkeypatch) -> None:
    """Where a robot may stand, the open goal-mouth angle, the pass lanes and every region score: compiled
    and in NumPy, on random synthetic frames (bit for bit unless NumPy uses SVML)."""
    from experiments.scenarios_positioning import synthetic_case
    from playbook_agent.tactics import positioning as pos

    exact = not _numpy_has_svml()
    rng = np.random.default_rng(8)
    checked = allowed = 0
    for k in range(160):
        kind = pos.KINDS[k % len(pos.KINDS)]
        case = synthetic_case(kind, int(rng.integers(0, 1000)))
        points = np.vstack([case.region.sample(rng, 40), rng.uniform((-2.0, -1.5), (2.0, 1.5), (20, 2))])
        claims = [tuple(p) for p in rng.uniform((-1.0, -1.0), (1.0, 1.0), (int(rng.integers(0, 3)), 2)).tolist()]
        robot_id = case.robot_id if k % 3 else None
        goalie = k % 5 == 0

        run = functools.partial(_region_scores, case, kind, points, claims, robot_id, goalie, k % 4 == 0)
        (ok, scores, lanes), (ok_ref, scores_ref, lanes_ref) = _both(monkeypatch, run)
        np.testing.assert_array_equal(ok, ok_ref)
        if exact:
            np.testing.assert_array_equal(scores, scores_ref)
            np.testing.assert_array_equal(lanes, lanes_ref)
        np.testing.assert_allclose(scores, scores_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(lanes, lanes_ref, rtol=0, atol=1e-12)
        checked += 1
        allowed += int(ok.sum())
    assert checked == 160 and 0.2 * 160 * 60 < allowed < 0.9 * 160 * 60, allowed  # both answers met


@pytest.mark.parametrize("field_name", ["cmdragons2002", "division_b"])
def test_compiled_lead_time_is_the_python_one(monkeypatch, field_name) -> None:
    """The kick's lead time (the rolling ball followed off the walls, sampled every 0.05 s): compiled and in
    Python, the same time for random balls — fast ones into the walls and the goal mouths, slow ones, at rest."""
    from playbook_agent.skills.ball import KickSkill
    from playbook_agent.world import BallState, RobotState
    from sslenv.field import get_field
    from sslenv.robots import RobotSpec

    field = get_field(field_name)
    skill = KickSkill(RobotSpec(), field)
    rng = np.random.default_rng(3)
    hx, hy = field.boundary_half_length, field.boundary_half_width
    times = set()
    for k in range(2000):
        speed = (0.0, 0.3, 2.0, 6.0)[k % 4] * float(rng.random())
        heading = float(rng.uniform(-math.pi, math.pi))
        bx, by = rng.uniform((-hx, -hy), (hx, hy)).tolist()
        ball = BallState(bx, by, speed * math.cos(heading), speed * math.sin(heading), True, 0.0)
        mx, my = rng.uniform((-hx, -hy), (hx, hy)).tolist() if k % 5 else (bx + 0.05, by)  # or at the ball
        me = RobotState(mx, my, 0.0, 0.0, 0.0, 0.0, True, 0.0, 1)
        decel = (0.3, 0.5)[k % 2]
        got, want = _both(monkeypatch, lambda: skill._lead_time(me, ball, decel))  # noqa: B023
        assert got == want, (k, ball, me, got, want)
        times.add(want)
    assert len(times) > 20 and 1.5 in times and 0.05 in times, sorted(times)  # the first sample, and none
    for bad in ("0.3", -1.0, math.nan):  # bad input leaves the compiled path for the Python one, which says why
        with pytest.raises(ValueError, match="decel must be"):
            skill._lead_time(me, ball, bad)


def test_compiled_interp_is_numpys() -> None:
    """The safety score's table lookup: NumPy's number at the knots, between them, past both ends, for NaN."""
    from playbook_agent.tactics import _kernels as tk
    from playbook_agent.tactics.positioning import _cover_table

    xp, fp = _cover_table(2.0, 3.0)
    rng = np.random.default_rng(4)
    xs = np.concatenate([xp, rng.uniform(-1.0, 70.0, 500), rng.uniform(0.0, xp[-2], 500), [np.nan, -0.0, 1e300]])
    got = np.array([tk.interp(float(x), xp, fp) for x in xs])
    np.testing.assert_array_equal(got, np.interp(xs, xp, fp))
