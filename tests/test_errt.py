"""ERRT / RRT path planner core (SPEC §9): obstacles, planning contract, waypoint cache, smoothing, speed."""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from wallclock import describe, relative_cost, units

from playbook_agent.navigation import (
    ERRTConfig,
    ERRTPlanner,
    Obstacles,
    PlanResult,
    RRTPlanner,
    ball_clearance,
    field_bounds,
    goal_boxes,
    greedy_waypoint,
    meeting_point,
    obstacles_from_world,
    path_length,
    shortcut_path,
    static_segment_free,
)
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.types import Team

FIELD = get_field("cmdragons2002")
BOUNDS = field_bounds(FIELD)


def wall_scene(gap_y: float = 0.8, gap: float = 0.25) -> Obstacles:
    """A wall of circles across the field at x = 0 with one gap: the hard replanning scene."""
    ys = [y for y in np.arange(-1.2, 1.21, 0.12) if abs(y - gap_y) > gap / 2 + 0.1]
    return Obstacles.from_circles([(0.0, y) for y in ys], [0.1] * len(ys), goal_boxes(FIELD), BOUNDS)


def crowded_scene(seed: int) -> Obstacles:
    """Nine other robots and the ball in the middle of the 2002 field (a 10-robot scene)."""
    rng = np.random.default_rng(seed)
    centres = np.column_stack([rng.uniform(-0.6, 0.6, 9), rng.uniform(-0.6, 0.6, 9)])
    radii = np.array([0.11] * 4 + [0.10] * 4 + [0.14])
    centres = np.vstack([centres, [[0.1, 0.05]]])
    return Obstacles.from_circles(centres, np.append(radii, 0.06), goal_boxes(FIELD), BOUNDS)


def dense_points_free(obstacles: Obstacles, a, b, n: int = 60, tol: float = 1e-9) -> bool:
    """Independent oracle: sample the segment densely and check clearances with a tiny tolerance."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    a0 = np.asarray(a, float)[None, :]
    p = a0 + (np.asarray(b, float)[None, :] - a0) * t  # exact along an axis-parallel edge
    if obstacles.radii.size:
        d = np.hypot(p[:, None, 0] - obstacles.centers[None, :, 0], p[:, None, 1] - obstacles.centers[None, :, 1])
        if np.any(d < obstacles.radii[None, :] + obstacles.margin - tol):
            return False
    if obstacles.bounds is not None:
        x0, y0, x1, y1 = obstacles.effective_bounds
        if np.any((p[:, 0] < x0 - tol) | (p[:, 0] > x1 + tol) | (p[:, 1] < y0 - tol) | (p[:, 1] > y1 + tol)):
            return False
    return True


def assert_path_valid(result: PlanResult, obstacles: Obstacles, start, goal=None) -> None:
    """Every segment free (bar the escape segment, which must end free); the ends where they belong."""
    for path in (result.path, result.smoothed):
        assert path[0] == (float(start[0]), float(start[1]))
        segs = list(zip(path[:-1], path[1:]))
        if result.escaped:
            assert obstacles.point_free(path[1]), "the escape segment must end outside every obstacle"
            segs = segs[1:]
        for a, b in segs:
            assert obstacles.segment_free(a, b), (a, b)
            assert bool(obstacles.segments_free(a, b)[0]), (a, b)
            assert dense_points_free(obstacles, a, b), (a, b)
        if result.reached:
            assert path[-1] == result.goal
    if result.reached and goal is not None and not (result.goal_moved or result.goal_clamped):
        assert result.goal == (float(goal[0]), float(goal[1]))
    assert result.waypoint == (result.smoothed[1] if len(result.smoothed) > 1 else result.smoothed[0])


# ---------------------------------------------------------------------- obstacles


def test_point_and_segment_tests_on_circles_boxes_and_bounds():
    obs = Obstacles.from_circles([(0.0, 0.0)], [0.2], boxes=[(0.5, -0.1, 0.7, 0.1)], bounds=(-1.0, -1.0, 1.0, 1.0))
    assert obs.point_free([(0.0, 0.1), (0.0, 0.3), (0.6, 0.0), (1.2, 0.0), (0.0, 0.2)]).tolist() == [
        False,
        True,
        False,
        False,
        True,  # on the edge counts as free
    ]
    assert not obs.segment_free((-0.5, 0.0), (0.3, 0.0))  # through the circle
    assert obs.segment_free((-0.5, 0.25), (0.3, 0.25))
    assert not obs.segment_free((0.3, 0.0), (0.9, 0.0))  # through the box
    assert obs.segment_free((0.3, 0.2), (0.9, 0.2))
    assert not obs.segment_free((0.3, 0.5), (1.1, 0.5))  # leaves the bounds
    assert obs.segments_free([(-0.5, 0.0), (-0.5, 0.25)], [(0.3, 0.0), (0.3, 0.25)]).tolist() == [False, True]
    inflated = obs.inflated(0.1)
    assert not inflated.segment_free((-0.5, 0.25), (0.3, 0.25))
    assert not inflated.point_free((0.95, 0.0))


@settings(max_examples=60, deadline=None)
@given(
    centres=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=0, max_size=8),
    radius=st.floats(0.02, 0.3),
    segs=st.lists(st.tuples(*[st.floats(-1.2, 1.2)] * 4), min_size=1, max_size=20),
    box=st.tuples(st.floats(-1, 0.5), st.floats(-1, 0.5), st.floats(0.01, 0.5), st.floats(0.01, 0.5)),
)
def test_scalar_and_batched_segment_tests_agree(centres, radius, segs, box):
    boxes = [(box[0], box[1], box[0] + box[2], box[1] + box[3])]
    obs = Obstacles.from_circles(centres, [radius] * len(centres), boxes, bounds=(-1.0, -1.0, 1.0, 1.0))
    a = np.array([s[:2] for s in segs])
    b = np.array([s[2:] for s in segs])
    batched = obs.segments_free(a, b)
    scalar = [obs.segment_free(p, q) for p, q in zip(a, b)]
    assert batched.tolist() == scalar
    # Sample points are rounded (p + (q − p)·t can land 1 ulp inside a box the segment ends just short of, as
    # hypothesis found), so they are checked against the obstacles shrunk by 1 nm.
    e = 1e-9
    shrunk = Obstacles.from_circles(
        centres,
        [radius - e] * len(centres),
        [(x0 + e, y0 + e, x1 - e, y1 - e) for x0, y0, x1, y1 in boxes],
        bounds=(-1.0 - e, -1.0 - e, 1.0 + e, 1.0 + e),
    )
    for p, q, ok in zip(a, b, scalar):
        if ok:  # a free segment has free sample points
            t = np.linspace(0, 1, 25)[:, None]
            # p + (q − p)·t stays exactly on a box edge the segment runs along (touching counts as free)
            assert np.all(shrunk.point_free(p + (q - p) * t) | ~obs.point_free(np.stack([p, q])).all())


def test_nearest_free_point_leaves_one_or_two_overlapping_circles():
    obs = Obstacles.from_circles([(0.0, 0.0), (0.15, 0.0)], [0.1, 0.1], bounds=(-1, -1, 1, 1))
    for p in [(0.02, 0.01), (0.075, 0.0), (0.14, -0.02)]:
        q = obs.nearest_free_point(p)
        assert obs.point_free(q)
        assert math.dist(p, q) < 0.1
    assert obs.nearest_free_point((0.5, 0.5)) == (0.5, 0.5)
    single = Obstacles.from_circles([(0.0, 0.0)], [0.2], bounds=(-1, -1, 1, 1))
    q = single.nearest_free_point((0.1, 0.0))
    assert q == pytest.approx((0.2, 0.0), abs=1e-5)


def test_meeting_point_and_ball_clearance():
    # An opponent crossing in front of a robot at rest is met where it passes closest.
    assert meeting_point((1.0, -1.0), (0.0, 1.0), (0.0, 0.0), (0.0, 0.0), horizon_s=5.0) == pytest.approx((1.0, 0.0))
    assert meeting_point((1.0, -1.0), (0.0, 1.0), (0.0, 0.0), (0.0, 0.0), horizon_s=0.5) == pytest.approx((1.0, -0.5))
    assert meeting_point((1.0, 0.0), (1.0, 0.0), (0.0, 0.0), (0.0, 0.0), horizon_s=1.0) == pytest.approx((1.0, 0.0))
    assert ball_clearance(2.0) == pytest.approx(0.06)
    assert ball_clearance(0.05) == pytest.approx(0.03)
    assert 0.03 < ball_clearance(0.4) < 0.06


def _robot(i: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> RobotState:
    return RobotState(x, y, 0.0, vx, vy, 0.0, True, 0.0, i)


def test_obstacles_from_world_skips_self_and_places_robots_ball_and_areas():
    world = WorldModel(
        time=0.0,
        ours=(_robot(0, -1.0, 0.0), _robot(1, 0.0, 0.5)),
        theirs=(_robot(0, 1.2, 0.0), _robot(1, 0.5, -1.0, 0.0, 1.0)),
        ball=BallState(-0.95, 0.0, 0.0, 0.0, True, 0.0),
        team=Team.BLUE,
        field=FIELD,
    )
    obs = obstacles_from_world(world, 0, defense_areas="theirs", their_goalie_id=0, horizon_s=0.5)
    # teammate, goalie, the moving opponent (its meeting point, then circles along its way there), ball; not us
    np.testing.assert_allclose(obs.centers[0], (0.0, 0.5))
    assert obs.radii.tolist()[:3] == pytest.approx([0.09 + 0.11, 0.09 + 0.14, 0.09 + 0.10])  # configuration space
    np.testing.assert_allclose(obs.centers[2], (0.5, -0.5))  # moving opponent at the capped meeting point
    sweep = obs.centers[3:-1]
    assert len(sweep) >= 2 and np.allclose(sweep[:, 0], 0.5) and (sweep[:, 1] >= -1.0 - 1e-9).all()
    assert (sweep[:, 1] <= -0.5).all() and obs.radii[3:-1] == pytest.approx(0.09 + 0.10)
    assert obs.n_circles == 4 + len(sweep)
    assert obs.radii[-1] == pytest.approx(0.09 + 0.03)  # the ball is close: smallest clearance
    assert not obs.point_free((FIELD.half_length - 0.1, 0.0))  # their defense area
    assert obs.point_free((-FIELD.half_length + 0.15, 0.3))  # our defense area is allowed here
    assert obs.bounds == BOUNDS
    no_ball = obstacles_from_world(world, 0, avoid_ball=False)
    assert no_ball.n_circles == obs.n_circles - 1
    ball_only = obstacles_from_world(world, 0, defense_areas="theirs", their_goalie_id=0, robots=False)
    assert ball_only.centers.tolist() == obs.centers[-1:].tolist() and ball_only.radii.tolist() == [obs.radii[-1]]
    assert ball_only.boxes.tolist() == obs.boxes.tolist() and ball_only.bounds == obs.bounds
    with pytest.raises(ValueError):
        obstacles_from_world(world, 7)


def test_obstacles_from_world_builds_what_the_constructor_builds_from_the_same_circles():
    """The world's fast constructor (lists in, a field's boxes derived once) makes the attributes the checked
    constructor makes, for every margin and area choice; its shared boxes are read-only."""
    world = WorldModel(
        time=0.0,
        ours=(_robot(0, -1.0, 0.0, 0.4, 0.1), _robot(1, 0.0, 0.5), _robot(2, 0.3, -0.2, -1.0, 0.0)),
        theirs=(_robot(0, 1.2, 0.0), _robot(1, 0.5, -1.0, 0.0, 1.0)),
        ball=BallState(-0.5, 0.3, 1.0, 0.0, True, 0.0),
        team=Team.BLUE,
        field=FIELD,
    )
    for margin in (0.0, 0.03):
        for areas in ("none", "own", "both"):
            fast = obstacles_from_world(world, 0, defense_areas=areas, margin=margin)
            slow = Obstacles.from_circles(fast.centers.tolist(), fast.radii.tolist(), fast.boxes, fast.bounds, margin)
            for name in ("centers", "radii", "boxes", "_r_eff", "_r2_eff", "_boxes_eff"):
                assert getattr(fast, name).tolist() == getattr(slow, name).tolist(), (margin, areas, name)
            for name in ("bounds", "margin", "_bounds_eff", "_circle_list", "_box_list"):
                assert getattr(fast, name) == getattr(slow, name), (margin, areas, name)
            assert not fast._boxes_eff.flags.writeable and not fast.centers.flags.writeable


def test_the_static_segment_test_answers_what_the_ball_and_areas_set_answers():
    """The controller's close-range test without building the set: the same answer as the set
    ``obstacles_from_world(..., robots=False)`` for random robots, balls (moving, near), targets (into the
    areas, past the walls), margins and area choices; both answers met."""
    rng = np.random.default_rng(4)
    answers = {True: 0, False: 0}
    hl, hw = FIELD.boundary_half_length, FIELD.boundary_half_width
    for k in range(3000):
        me = _robot(0, *rng.uniform((-hl, -hw), (hl, hw)).tolist(), *rng.normal(0.0, 1.0, 2).tolist())
        ball = rng.uniform((-hl, -hw), (hl, hw)) if k % 3 else np.array([me.x, me.y]) + rng.normal(0.0, 0.3, 2)
        bv = rng.normal(0.0, 1.5, 2) if k % 2 else np.zeros(2)
        world = WorldModel(0.0, (me,), (), BallState(*ball.tolist(), *bv.tolist(), True, 0.0), Team.BLUE, FIELD)
        end = tuple((np.array([me.x, me.y]) + rng.normal(0.0, 0.5 if k % 4 else 1.5, 2)).tolist())
        options = dict(
            avoid_ball=bool(k % 5), defense_areas=("none", "own", "theirs", "both")[k % 4],
            robot_radius=0.09, margin=(0.0, 0.02)[k % 2],
        )  # fmt: skip
        want = obstacles_from_world(world, 0, FIELD, robots=False, **options)._segment_free_xy(me.x, me.y, *end)
        assert static_segment_free(world, 0, end, FIELD, **options) is want, (k, end, options)
        answers[want] += 1
    assert min(answers.values()) > 300, answers
    with pytest.raises(ValueError, match="robot 3"):
        static_segment_free(world, 3, (0.0, 0.0))


# ---------------------------------------------------------------------- planner contract


def test_free_straight_line_is_trivial():
    obs = Obstacles.empty(BOUNDS)
    result = ERRTPlanner(seed=0).plan((-1.0, 0.0), (1.0, 0.5), obs)
    assert result.status == "trivial" and result.reached and result.exact
    assert result.path == ((-1.0, 0.0), (1.0, 0.5)) == result.smoothed
    assert result.waypoint == (1.0, 0.5)
    assert result.nodes == 0


def test_empty_obstacles_need_bounds_from_somewhere():
    obs = Obstacles.empty()
    with pytest.raises(ValueError):
        ERRTPlanner(seed=0).plan((0, 0), (1, 1), obs)
    result = ERRTPlanner(seed=0).plan((0, 0), (1, 1), obs, bounds=(-2, -2, 2, 2))
    assert result.status == "trivial"


def test_wall_scene_reaches_goal_with_free_paths():
    obs = wall_scene()
    planner = ERRTPlanner(seed=3)
    for _ in range(5):
        result = planner.plan((-0.3, -0.6), (0.3, -0.6), obs)
        assert_path_valid(result, obs, (-0.3, -0.6), (0.3, -0.6))
        if result.reached:
            assert result.status == "reached"
            assert path_length(result.smoothed) <= path_length(result.path) + 1e-9
            assert len(result.path) - 1 <= result.nodes
    assert result.time_s > 0


def test_same_seed_same_results():
    obs = wall_scene()

    def run(seed: int) -> list[tuple]:
        planner = ERRTPlanner(seed=seed)
        return [planner.plan((-0.3, -0.6), (0.3, -0.6), obs).path for _ in range(4)]

    assert run(11) == run(11)
    rrt_a = RRTPlanner(seed=5).plan((-0.3, -0.6), (0.3, -0.6), obs)
    rrt_b = RRTPlanner(seed=5).plan((-0.3, -0.6), (0.3, -0.6), obs)
    assert rrt_a.path == rrt_b.path and rrt_a.nodes == rrt_b.nodes


def test_waypoint_cache_reduces_nodes_when_replanning():
    obs = wall_scene()
    start, goal = (-0.3, -0.6), (0.3, -0.6)
    errt, rrt = ERRTPlanner(seed=1), RRTPlanner(seed=1)
    errt_nodes = [errt.plan(start, goal, obs).nodes for _ in range(30)]
    rrt_nodes = [rrt.plan(start, goal, obs).nodes for _ in range(30)]
    assert 2.0 * statistics.mean(errt_nodes) <= statistics.mean(rrt_nodes), (errt_nodes, rrt_nodes)


def test_cache_persists_and_rrt_ignores_it():
    errt = ERRTPlanner(seed=0)
    assert errt.cache is None
    errt.plan((-1.0, 0.0), (1.0, 0.0), Obstacles.empty(BOUNDS))
    cache = errt.cache
    assert cache is not None and cache.shape == (100, 2)
    assert np.any(np.all(cache == (1.0, 0.0), axis=1))  # a reached plan writes its nodes
    rrt = RRTPlanner(ERRTConfig(cache_probability=0.75), seed=0)
    assert rrt.config.cache_probability == 0.0
    rrt.cache_probability = 0.5
    assert rrt.cache_probability == 0.0
    errt.goal_probability = 0.2
    assert errt.config.goal_probability == 0.2
    with pytest.raises(ValueError):
        errt.cache_probability = 0.9  # pg + pr > 1


def test_unreachable_goal_gives_partial_path_toward_it():
    ring = [(0.6 + 0.25 * math.cos(a), 0.25 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)]
    obs = Obstacles.from_circles(ring, [0.1] * len(ring), bounds=BOUNDS)
    start, goal = (-0.8, 0.3), (0.6, 0.0)
    assert obs.point_free(goal)
    result = ERRTPlanner(seed=2).plan(start, goal, obs)
    assert result.status == "partial" and not result.reached
    assert_path_valid(result, obs, start)
    assert math.dist(result.path[-1], goal) < math.dist(start, goal) - 0.5
    assert result.waypoint != start
    assert result.iterations == 400


def test_start_inside_obstacle_escapes_first():
    obs = Obstacles.from_circles([(0.0, 0.0), (0.5, 0.0)], [0.2, 0.15], bounds=BOUNDS)
    start, goal = (0.05, 0.02), (1.0, 0.0)
    result = ERRTPlanner(seed=0).plan(start, goal, obs)
    assert result.escaped and result.reached
    assert result.path[0] == start and result.path[1] != start
    assert math.dist(result.path[1], (0.0, 0.0)) == pytest.approx(0.2, abs=1e-4)
    assert_path_valid(result, obs, start, goal)
    assert result.waypoint == result.path[1]


def test_start_outside_bounds_escapes_into_them():
    obs = Obstacles.empty(BOUNDS)
    result = ERRTPlanner(seed=0).plan((2.0, 0.0), (0.0, 0.0), obs)
    assert result.escaped and result.status == "trivial"
    assert result.path == ((2.0, 0.0), (BOUNDS[2], 0.0), (0.0, 0.0))


def test_goal_inside_obstacle_is_moved_and_reported():
    obs = Obstacles.from_circles([(0.5, 0.0)], [0.2], bounds=BOUNDS)
    result = ERRTPlanner(seed=0).plan((-1.0, 0.0), (0.45, 0.0), obs)
    assert result.goal_moved and not result.goal_clamped
    assert obs.point_free(result.goal)
    assert math.dist(result.goal, (0.5, 0.0)) == pytest.approx(0.2, abs=1e-4)
    assert result.reached and result.path[-1] == result.goal
    assert_path_valid(result, obs, (-1.0, 0.0))


def test_goal_outside_bounds_is_clamped_and_reported():
    obs = Obstacles.empty(BOUNDS)
    result = ERRTPlanner(seed=0).plan((0.0, 0.0), (5.0, -5.0), obs)
    assert result.goal_clamped and not result.goal_moved
    assert result.goal == (BOUNDS[2], BOUNDS[1])
    assert result.path[-1] == result.goal


def test_zero_budget_is_safe():
    cfg = ERRTConfig(max_nodes=0)
    free = ERRTPlanner(cfg, seed=0).plan((-1.0, 0.0), (1.0, 0.0), Obstacles.empty(BOUNDS))
    assert free.status == "trivial"
    blocked = ERRTPlanner(cfg, seed=0).plan((-1.0, 0.0), (1.0, 0.0), wall_scene())
    assert blocked.status == "failed"
    assert blocked.path == ((-1.0, 0.0),) == blocked.smoothed
    assert blocked.waypoint == (-1.0, 0.0)
    assert blocked.nodes == 0


def test_time_budget_stops_the_search():
    # The goal is sealed in a ring (wall_scene(gap=0.0) still has a hole at y = 0.8, which a fast planner finds
    # within the budget), so only the time budget can end this search.
    ring = [(0.6 + 0.25 * math.cos(a), 0.25 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)]
    obs = Obstacles.from_circles(ring, [0.1] * len(ring), bounds=BOUNDS)
    cfg = ERRTConfig(max_nodes=100_000, time_budget_s=0.002)
    t0 = time.perf_counter()
    result = RRTPlanner(cfg, seed=0).plan((-0.8, 0.3), (0.6, 0.0), obs)
    assert time.perf_counter() - t0 < 0.5
    assert result.status in ("partial", "failed")
    assert result.iterations < 100_000


def test_config_validation():
    for bad in (
        {"max_nodes": -1},
        {"goal_probability": 1.5},
        {"goal_probability": 0.5, "cache_probability": 0.6},
        {"step": 0.0},
        {"cache_size": 0},
    ):
        with pytest.raises(ValueError):
            ERRTConfig(**bad)
    with pytest.raises(TypeError):
        ERRTPlanner(config={"step": 0.1})  # type: ignore[arg-type]


# ---------------------------------------------------------------------- smoothing


def test_smoothing_shortcuts_and_greedy_waypoint():
    obs = Obstacles.from_circles([(0.5, 0.0)], [0.1])
    path = [(0.0, 0.0), (0.25, 0.15), (0.5, 0.2), (0.75, 0.15), (1.0, 0.0), (1.5, 0.0)]
    smooth = shortcut_path(path, obs)
    assert smooth[0] == path[0] and smooth[-1] == path[-1]
    assert len(smooth) < len(path)
    assert path_length(smooth) <= path_length(path)
    assert all(obs.path_free(smooth))
    assert path[greedy_waypoint(path, obs)] == smooth[1]
    assert greedy_waypoint([(0.0, 0.0)], obs) == 0
    assert shortcut_path([(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)], Obstacles.empty()) == [(0.0, 0.0), (2.0, 2.0)]


# ---------------------------------------------------------------------- invariants on random scenes


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(0, 12),
    start=st.tuples(st.floats(-1.2, 1.2), st.floats(-1.0, 1.0)),
    goal=st.tuples(st.floats(-1.5, 1.5), st.floats(-1.2, 1.2)),
    rrt=st.booleans(),
)
def test_every_returned_segment_is_free_on_random_scenes(seed, n, start, goal, rrt):
    rng = np.random.default_rng(seed)
    centres = np.column_stack([rng.uniform(-1.2, 1.2, n), rng.uniform(-1.0, 1.0, n)])
    obs = Obstacles.from_circles(centres, rng.uniform(0.05, 0.25, n), goal_boxes(FIELD), BOUNDS)
    planner = (RRTPlanner if rrt else ERRTPlanner)(ERRTConfig(max_nodes=150), seed=seed)
    for _ in range(2):
        result = planner.plan(start, goal, obs)
        assert result.status in ("trivial", "reached", "partial", "failed")
        assert_path_valid(result, obs, start, goal)
        assert obs.point_free(result.goal)


# ---------------------------------------------------------------------- speed


def test_crowded_ten_robot_scene_plans_fast():
    # frame-rate replanning of crowded scenes: median under 2 ms on the reference machine, in reference units
    # (tests/wallclock.py); the same plans every round (fresh seeded planners)
    def measure() -> float:
        times = []
        for seed in range(4):
            obs = crowded_scene(seed)
            planner = ERRTPlanner(seed=seed)
            for _ in range(15):
                t0 = time.perf_counter()
                result = planner.plan((-1.0, -0.3), (1.0, 0.3), obs)
                times.append(time.perf_counter() - t0)
                assert result.status in ("trivial", "reached", "partial")
        return statistics.median(times) * 1e3

    ratio, rounds = relative_cost(measure)
    assert ratio < units(2.0), describe(ratio, rounds)


# ---------------------------------------------------------------------- fast paths agree with the plain tests


def _reference_segment_free(obs: Obstacles, a, b) -> bool:
    """The segment test as one loop over every obstacle (no grid), the arithmetic of ``segment_free``."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    bnd = obs.effective_bounds
    if bnd is not None and not (
        bnd[0] <= ax <= bnd[2] and bnd[1] <= ay <= bnd[3] and bnd[0] <= bx <= bnd[2] and bnd[1] <= by <= bnd[3]
    ):
        return False
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    for (cx, cy), r in zip(obs.centers.tolist(), (obs.radii + obs.margin).tolist()):
        fx, fy = cx - ax, cy - ay
        t = fx * dx + fy * dy
        if t <= 0.0 or l2 == 0.0:
            ex, ey = fx, fy
        elif t >= l2:
            ex, ey = cx - bx, cy - by
        else:
            t /= l2
            ex, ey = fx - t * dx, fy - t * dy
        if ex * ex + ey * ey < r * r:
            return False
    m = obs.margin
    for x0, y0, x1, y1 in obs.boxes.tolist():
        x0, y0, x1, y1 = x0 - m, y0 - m, x1 + m, y1 + m
        t_in, t_out = 0.0, 1.0
        if dx == 0.0:
            if not x0 < ax < x1:
                continue
        else:
            t1, t2 = sorted(((x0 - ax) / dx, (x1 - ax) / dx))
            t_in, t_out = max(t_in, t1), min(t_out, t2)
        if dy == 0.0:
            if not y0 < ay < y1:
                continue
        else:
            t1, t2 = sorted(((y0 - ay) / dy, (y1 - ay) / dy))
            t_in, t_out = max(t_in, t1), min(t_out, t2)
        if t_in < t_out:
            return False
    return True


@pytest.mark.parametrize("seed", range(6))
def test_short_segment_grid_gives_the_same_answers_as_testing_every_obstacle(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 20))
    centres = np.column_stack([rng.uniform(-1.5, 1.5, n), rng.uniform(-1.2, 1.2, n)])
    margin = 0.02 if seed % 2 else 0.0
    obs = Obstacles.from_circles(centres, rng.uniform(0.03, 0.3, n), goal_boxes(FIELD), BOUNDS, margin=margin)
    assert obs._grid.cells is None  # not built before the set has been asked enough short questions
    a = np.column_stack([rng.uniform(BOUNDS[0], BOUNDS[2], 3000), rng.uniform(BOUNDS[1], BOUNDS[3], 3000)])
    # short segments of every length up to (and a bit over) the grid reach, in every direction
    b = a + rng.uniform(-0.13, 0.13, a.shape) * rng.choice([0.0, 0.5, 1.0], a.shape)
    # segments that graze circles: end exactly on the (inflated) circle, and tangent to it
    r_eff = obs.radii + margin
    k = rng.integers(0, n, 500)
    ang = rng.uniform(0, 2 * math.pi, 500)
    rim = obs.centers[k] + r_eff[k, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    tangent = np.column_stack([-np.sin(ang), np.cos(ang)]) * 0.05
    a = np.vstack([a, rim, rim - tangent])
    b = np.vstack([b, rim + rng.uniform(-0.1, 0.1, rim.shape), rim + tangent])
    got = [obs.segment_free(p, q) for p, q in zip(a, b)]
    assert obs._grid.cells is not None  # ... and then it was built and used
    assert got == [_reference_segment_free(obs, p, q) for p, q in zip(a, b)]
    assert got == obs.segments_free(a, b).tolist()  # the batched test is the same arithmetic


def test_scalar_point_test_matches_the_batched_one_on_edges():
    obs = Obstacles.from_circles([(0.0, 0.0), (0.25, 0.125)], [0.125, 0.125], [(0.5, -0.2, 0.8, 0.2)], (-1, -1, 1, 1))
    pts = [(0.125, 0.0), (0.0, -0.125), (0.05, 0.05), (0.25, 0.25), (0.5, 0.0), (0.6, 0.2), (0.6, 0.1), (1.0, 1.0)]
    pts += [(1.0 + 1e-12, 0.0), (0.6, 0.0), (-0.3, 0.7)]
    batched = obs.point_free(np.array(pts)).tolist()
    assert batched == [obs.point_free(p) for p in pts] == [obs.point_free(np.array(p)) for p in pts]
    assert batched == [True, True, False, True, True, True, False, True, False, False, True]  # rims and edges free


def test_segments_free_agrees_with_the_scalar_test_on_degenerate_segments():
    obs = Obstacles.from_circles([(0.0, 0.0)], [0.2], [(0.5, -0.2, 0.8, 0.2)], (-1, -1, 1, 1))
    segs = [
        ((0.2, -0.5), (0.2, 0.5)),  # tangent to the circle
        ((0.2, 0.0), (0.2, 0.0)),  # a point on the rim
        ((0.1, 0.0), (0.1, 0.0)),  # a point inside
        ((0.5, -0.5), (0.5, 0.5)),  # along a box edge
        ((0.4, 0.2), (0.9, 0.2)),  # along the other edge
        ((0.4, 0.0), (0.6, 0.0)),  # into the box
        ((0.3, -0.3), (0.9, 0.3)),  # diagonally through it
        ((0.9, -1.0), (0.9, 1.0)),  # along x = const beside it
        ((-1.0, -1.0), (1.0, 1.0)),  # corner to corner through the circle
    ]
    a = np.array([s[0] for s in segs])
    b = np.array([s[1] for s in segs])
    scalar = [obs.segment_free(p, q) for p, q in segs]
    assert obs.segments_free(a, b).tolist() == scalar
    assert scalar == [True, True, False, True, True, False, False, True, False]


# ---------------------------------------------------------------------- deviations from the 2002 paper


def test_first_plan_with_fresh_random_states_is_a_goal_biased_rrt():
    """With no waypoint in the cache, ERRT's first plan is exactly the tree of pr = 0 (so never worse)."""
    for seed in range(5):
        obs = crowded_scene(seed)
        errt = ERRTPlanner(seed=seed).plan((-1.0, -0.3), (1.0, 0.3), obs)
        no_cache = ERRTPlanner(ERRTConfig(cache_probability=0.0), seed=seed).plan((-1.0, -0.3), (1.0, 0.3), obs)
        assert errt.path == no_cache.path and errt.nodes == no_cache.nodes and errt.iterations == no_cache.iterations
    stored = ERRTPlanner(ERRTConfig(fresh_random_states=False), seed=0)
    stored.plan((-1.0, 0.0), (1.0, 0.0), Obstacles.empty(BOUNDS))
    assert stored.cache is not None and stored.cache.shape == (100, 2)


def test_goal_connection_ends_the_search_once_the_goal_is_in_sight():
    obs = wall_scene()
    start, goal = (-0.3, -0.6), (0.3, -0.6)
    with_c = [ERRTPlanner(seed=s).plan(start, goal, obs) for s in range(6)]
    without = [ERRTPlanner(ERRTConfig(goal_connect=False), seed=s).plan(start, goal, obs) for s in range(6)]
    for res in with_c + without:
        assert_path_valid(res, obs, start, goal)
    assert sum(r.reached for r in with_c) >= sum(r.reached for r in without)
    assert statistics.mean(r.nodes for r in with_c) < statistics.mean(r.nodes for r in without)
    # the connection is one straight segment longer than a step, ending exactly at the goal
    assert max(math.dist(*r.path[-2:]) for r in with_c if r.reached) > ERRTConfig().step
    assert max(math.dist(*r.path[-2:]) for r in without if r.reached) <= ERRTConfig().goal_tolerance + 1e-12
    rrt = RRTPlanner(ERRTConfig(goal_connect=True, cache_probability=0.5), seed=0)
    assert not rrt.config.goal_connect and rrt.config.cache_probability == 0.0


def test_stale_cache_fallback_config():
    assert ERRTConfig().cache_stale_after == 200
    ERRTConfig(cache_stale_after=None)
    ERRTConfig(cache_stale_after=0)
    with pytest.raises(ValueError):
        ERRTConfig(cache_stale_after=-1)
    obs = wall_scene()
    planner = ERRTPlanner(ERRTConfig(cache_stale_after=0), seed=4)
    for _ in range(5):
        assert_path_valid(planner.plan((-0.3, -0.6), (0.3, -0.6), obs), obs, (-0.3, -0.6), (0.3, -0.6))


def test_replanning_among_moving_obstacles_is_deterministic_and_free():
    def run(seed: int) -> list[tuple]:
        rng = np.random.default_rng(seed)
        pos = np.column_stack([rng.uniform(-0.6, 0.6, 9), rng.uniform(-0.6, 0.6, 9)])
        vel = rng.uniform(-1.5, 1.5, (9, 2))
        planner = ERRTPlanner(seed=seed)
        start, goal, out = (-1.2, 0.0), (1.2, 0.1), []
        for _ in range(25):
            obs = Obstacles.from_circles(pos, [0.2] * 9, goal_boxes(FIELD), BOUNDS)
            res = planner.plan(start, goal, obs)
            assert_path_valid(res, obs, start)
            out.append((res.status, res.path, res.smoothed))
            w = res.waypoint
            d = math.dist(start, w)
            f = min(1.0, 0.04 / d) if d > 0 else 0.0
            start = (start[0] + f * (w[0] - start[0]), start[1] + f * (w[1] - start[1]))
            pos = pos + vel / 60
        return out

    assert run(7) == run(7)


def test_planning_with_explicit_bounds_reuses_the_bounded_copy():
    obs = crowded_scene(1)
    box = (-1.2, -0.9, 1.2, 0.9)
    a = ERRTPlanner(seed=2)
    b = ERRTPlanner(seed=2)
    for _ in range(3):
        ra = a.plan((-1.0, -0.3), (1.0, 0.3), obs, bounds=box)
        rb = b.plan((-1.0, -0.3), (1.0, 0.3), obs.with_bounds(box))
        assert ra.path == rb.path and ra.smoothed == rb.smoothed
    assert a._last_work is not None and a._last_work[0] is obs


def test_nearest_free_point_leaves_a_box_by_its_nearest_face_and_matches_a_dense_search():
    obs = Obstacles.from_circles([(0.6, 0.6)], [0.1], [(-0.2, -0.1, 0.2, 0.3)], (-1, -1, 1, 1))
    q = obs.nearest_free_point((0.15, 0.0))
    assert obs.point_free(q) and q == pytest.approx((0.2, 0.0), abs=1e-5)
    rng = np.random.default_rng(0)
    ang = np.linspace(0, 2 * math.pi, 720, endpoint=False)
    for _ in range(20):
        p = (
            obs.centers[0] + rng.uniform(-0.07, 0.07, 2)
            if rng.random() < 0.5
            else rng.uniform([-0.2, -0.1], [0.2, 0.3])
        )
        q = obs.nearest_free_point(tuple(p))
        assert obs.point_free(q)
        dense = [
            r
            for r in np.arange(0.0005, 0.4, 0.0005)
            if np.any(obs.point_free(p + r * np.column_stack([np.cos(ang), np.sin(ang)])))
        ][0]
        assert math.dist(p, q) <= dense + 1e-3
