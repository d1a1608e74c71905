"""Positioning tactics (table 2, SPEC §11): position for pass / loose ball / deflection / rebound, position,
stop — choice quality on fixed synthetic worlds, unit behaviour, bad input, env scenarios, speed."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest
from wallclock import describe, relative_cost, units

from experiments.scenarios import run_scenario
from experiments.scenarios_positioning import (
    FIELD,
    REGION_TACTICS,
    arrival_run,
    five_robot_team,
    percentile_of_choice,
    synthetic_case,
    synthetic_context,
    tick_timing,
)
from playbook_agent.evaluation import Circle, Rect, shot_aim
from playbook_agent.motion import wrap_angle
from playbook_agent.tactics import TacticError, TacticStatus, make_tactic, travel_time
from playbook_agent.tactics.positioning import (
    ARRIVED_DISTANCE,
    CLAIM_CLEARANCE,
    Position,
    PositionForDeflection,
    PositionForLooseBall,
    PositionForPass,
    PositionForRebound,
    Stop,
    allowed_points,
    reference_score,
    score_points,
    scoring_frame,
    shot_widths,
)
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.types import Team

KINDS = tuple(REGION_TACTICS)


def _robot(i: int, x: float, y: float, theta: float = 0.0, vx: float = 0.0, vy: float = 0.0) -> RobotState:
    return RobotState(x, y, theta, vx, vy, 0.0, True, 0.0, i)


def _world(ours, theirs, ball=(0.0, 0.0), ball_v=(0.0, 0.0), visible=True, age=0.0) -> WorldModel:
    return WorldModel(
        0.0,
        tuple(_robot(i, *p) for i, p in enumerate(ours)),
        tuple(_robot(i, *p) for i, p in enumerate(theirs)),
        BallState(ball[0], ball[1], ball_v[0], ball_v[1], visible, age),
        Team.BLUE,
        FIELD,
    )


OURS = [(-1.3, 0.0), (-0.12, 0.1), (-0.4, 0.7), (-0.5, -0.6), (-0.8, 0.2)]
THEIRS = [(1.3, 0.0), (0.6, 0.5), (0.7, -0.3), (0.2, -0.7), (-0.2, 0.6)]


def _tick(tactic, world, robot_id=4, frames=1, seed=0, **ctx_changes):
    rng = np.random.default_rng(seed)
    request = None
    for _ in range(frames):
        ctx = synthetic_context(world, rng, **ctx_changes)
        request = tactic.tick(ctx, robot_id)
    return request, ctx


# --------------------------------------------------------------------------------------------- 1. choice quality


@pytest.mark.parametrize("kind", KINDS)
def test_chosen_points_beat_random_points_of_the_region(kind):
    """On six fixed worlds the chosen point's exact criterion is at or above the 75th percentile of 200 random
    allowed points of its region (after 5 frames; the mean is well above)."""
    values = [percentile_of_choice(synthetic_case(kind, seed), frames=5) for seed in range(6)]
    assert min(values) >= 75.0, values
    assert np.mean(values) >= 90.0, values


@pytest.mark.parametrize("kind", KINDS)
def test_vectorised_scores_follow_the_exact_criterion(kind):
    case = synthetic_case(kind, 3)
    ctx = synthetic_context(case.world, np.random.default_rng(0))
    points = case.region.sample(np.random.default_rng(1), 300)
    points = points[allowed_points(points, scoring_frame(ctx), case.robot_id)]
    fast = score_points(kind, ctx, points, case.robot_id)
    exact = np.array([reference_score(kind, ctx, p, case.robot_id) for p in points.tolist()])
    assert np.corrcoef(fast, exact)[0, 1] > 0.9


def test_shot_widths_match_shot_aim():
    world = _world(OURS, THEIRS)
    rng = np.random.default_rng(5)
    points = rng.uniform((-0.5, -1.0), (1.2, 1.0), size=(200, 2))
    others = np.array([(r.x, r.y) for r in world.ours if r.id != 4] + [(r.x, r.y) for r in world.theirs])
    fast = shot_widths(points, others, FIELD)
    exact = np.array([shot_aim(world, tuple(p), FIELD, exclude_ours=(4,)).width for p in points])
    far = np.min(np.hypot(points[:, None, 0] - others[:, 0], points[:, None, 1] - others[:, 1]), axis=1) > 0.12
    np.testing.assert_allclose(fast[far], exact[far], atol=1e-9)


# --------------------------------------------------------------------------------------------- 2. unit behaviour


@pytest.mark.parametrize(
    "cls, name",
    [
        (PositionForPass, "position for pass"),
        (PositionForLooseBall, "position-for-loose-ball"),
        (PositionForDeflection, "position_for_deflection"),
        (PositionForRebound, "Position For Rebound"),
        (Position, "position"),
        (Stop, "stop"),
    ],
)
def test_registered_under_the_play_language_names(cls, name):
    args = {Position: ((0.0, 0.0),), Stop: ()}.get(cls, (Circle((0.5, 0.0), 0.3),))
    tactic = make_tactic(name, *args)
    assert isinstance(tactic, cls) and not tactic.ball


@pytest.mark.parametrize("kind", KINDS)
def test_region_tactic_goes_to_an_allowed_point_of_its_region(kind):
    region = Circle((0.5, 0.3), 0.35) if kind != "rebound" else Rect.from_corners((0.5, -0.5), (1.0, 0.5))
    ball_v = (0.6, 0.4) if kind == "loose_ball" else (0.0, 0.0)
    world = _world(OURS, THEIRS, ball=(0.0, 0.0), ball_v=ball_v)
    tactic = make_tactic(REGION_TACTICS[kind], region)
    request, ctx = _tick(tactic, world)
    p = tactic.point
    assert p is not None and region.contains(p)
    assert allowed_points(np.array([p]), scoring_frame(ctx), 4).all()
    assert (request.target.x, request.target.y) == pytest.approx(p)
    assert request.defense_areas == "own" and request.kick == 0.0 and not request.dribble
    assert tactic.status is TacticStatus.RUNNING
    # the cost is the travel time to the chosen point (same frame: the same point)
    assert tactic.cost(ctx, 4) == pytest.approx(travel_time(world.our_robot(4), p, ctx.spec(4)))


def test_facing_per_tactic():
    world = _world(OURS, THEIRS, ball=(0.0, 0.0))
    for kind in KINDS:
        tactic = make_tactic(REGION_TACTICS[kind], Circle((0.6, -0.3), 0.25))
        request, ctx = _tick(tactic, world)
        px, py = tactic.point
        to_ball = math.atan2(-py, -px)
        aim = shot_aim(world, (px, py), FIELD, exclude_ours=(4,)).target
        to_goal = math.atan2(aim[1] - py, aim[0] - px)
        expected = {
            "pass": to_ball,
            "loose_ball": to_ball,
            "deflection": to_goal + 0.5 * wrap_angle(to_ball - to_goal),
            "rebound": to_goal,
        }[kind]
        assert abs(wrap_angle(request.target.theta - expected)) < 1e-6, kind


def test_completed_when_on_the_point_and_slow():
    world = _world(OURS, THEIRS)
    tactic = make_tactic("position_for_rebound", Rect.from_corners((0.5, -0.5), (1.0, 0.5)))
    _tick(tactic, world, frames=3)
    p = tactic.point
    ours = list(OURS)
    ours[4] = (p[0] + 0.01, p[1])
    _tick(tactic, _world(ours, THEIRS), frames=1)
    assert tactic.status is TacticStatus.COMPLETED
    moving = replace(_world(ours, THEIRS), ours=(*_world(ours, THEIRS).ours[:4], _robot(4, p[0], p[1], vx=0.5)))
    _tick(tactic, moving, frames=1)
    assert tactic.status is TacticStatus.RUNNING


@pytest.mark.parametrize("kind", KINDS)
def test_choice_does_not_flicker_under_tracking_noise(kind):
    """With 1 cm of noise on every robot and the ball each frame, the chosen point changes in few frames."""
    rng = np.random.default_rng(7)
    tactic = make_tactic(REGION_TACTICS[kind], Circle((0.6, 0.2), 0.35))
    team_rng = np.random.default_rng(0)
    points = []
    for _ in range(60):
        jitter = lambda pts: [(x + rng.normal(0, 0.01), y + rng.normal(0, 0.01)) for x, y in pts]  # noqa: E731
        ball = tuple(rng.normal(0, 0.01, 2))
        world = _world(jitter(OURS), jitter(THEIRS), ball=ball, ball_v=(0.5, 0.3) if kind == "loose_ball" else (0, 0))
        tactic.tick(synthetic_context(world, team_rng), 4)
        points.append(tactic.point)
    switches = sum(1 for a, b in zip(points, points[1:]) if a != b)
    assert switches <= 12, switches


def test_choice_is_deterministic_for_a_seed():
    world = _world(OURS, THEIRS)
    runs = []
    for _ in range(2):
        tactic = make_tactic("position_for_deflection", Circle((0.6, -0.3), 0.3))
        _tick(tactic, world, frames=4, seed=11)
        runs.append(tactic.point)
    assert runs[0] == runs[1]


def test_teammates_on_the_same_region_take_different_points():
    world = _world(OURS, THEIRS)
    region = Circle((0.6, 0.0), 0.4)
    a, b = make_tactic("position for pass", region), make_tactic("position for pass", region)
    rng = np.random.default_rng(0)
    for _ in range(5):
        ctx = synthetic_context(world, rng)
        a.tick(ctx, 3)
        b.tick(ctx, 4)
        assert math.dist(a.point, b.point) >= CLAIM_CLEARANCE


def test_dynamic_region_is_resolved_every_frame():
    class BallSideRegion:
        def resolve(self, ctx):
            return Circle((0.6, math.copysign(0.4, ctx.world.ball.y)), 0.2)

    tactic = make_tactic("position_for_pass", BallSideRegion())
    _tick(tactic, _world(OURS, THEIRS, ball=(0.0, 0.3)))
    assert tactic.point[1] > 0.0
    _tick(tactic, _world(OURS, THEIRS, ball=(0.0, -0.3)))
    assert tactic.point[1] < 0.0


def test_goalie_may_choose_points_in_our_defense_area():
    region = Rect.from_corners((-1.35, -0.3), (-1.2, 0.3))  # inside our defense area
    world = _world([(-1.0, 0.0), *OURS[1:]], THEIRS, ball=(0.5, 0.0))
    field_robot = make_tactic("position_for_rebound", region)
    request, _ = _tick(field_robot, world, robot_id=4)
    assert request.target.x > -FIELD.half_length + FIELD.defense_depth + 0.09  # moved out
    goalie = make_tactic("position_for_rebound", region)
    request, _ = _tick(goalie, world, robot_id=0)
    assert region.contains(goalie.point) and request.defense_areas == "none"


def test_keep_away_keeps_the_point_half_a_metre_from_the_ball():
    world = _world(OURS, THEIRS, ball=(0.5, 0.0))
    tactic = make_tactic("position_for_loose_ball", Circle((0.5, 0.0), 0.7))
    _tick(tactic, world, keep_away=True)
    assert math.dist(tactic.point, (0.5, 0.0)) >= 0.5


def test_position_goes_and_faces_the_angle_or_the_ball():
    world = _world(OURS, THEIRS, ball=(0.5, 0.5))
    tactic = make_tactic("position", (0.2, -0.3), math.pi / 2)
    request, ctx = _tick(tactic, world)
    assert (request.target.x, request.target.y, request.target.theta) == pytest.approx((0.2, -0.3, math.pi / 2))
    assert tactic.status is TacticStatus.RUNNING
    assert tactic.cost(ctx, 4) == pytest.approx(travel_time(world.our_robot(4), (0.2, -0.3), ctx.spec(4)))
    facing = make_tactic("position", (0.2, -0.3))
    request, _ = _tick(facing, world)
    assert request.target.theta == pytest.approx(math.atan2(0.8, 0.3))
    # on the spot and turned: completed; on the spot but turned away: running
    ours = list(OURS)
    ours[4] = (0.2, -0.29)
    there = _world(ours, THEIRS)
    there = replace(there, ours=(*there.ours[:4], _robot(4, 0.2, -0.29, theta=math.pi / 2)))
    _tick(tactic, there)
    assert tactic.status is TacticStatus.COMPLETED
    _tick(tactic, _world(ours, THEIRS))
    assert tactic.status is TacticStatus.RUNNING


def test_position_moves_a_forbidden_point_out_and_resolves_coordinates():
    world = _world(OURS, THEIRS)
    request, _ = _tick(make_tactic("position", (-1.35, 0.1)), world)
    assert request.target.x >= -FIELD.half_length + FIELD.defense_depth + 0.09
    request, _ = _tick(make_tactic("position", (3.0, 5.0)), world)  # off the field
    assert abs(request.target.x) < FIELD.half_length and abs(request.target.y) < FIELD.half_width

    class Mirrored:
        def resolve(self, ctx):
            return (0.3, -ctx.world.ball.y)

    request, _ = _tick(make_tactic("position", Mirrored()), _world(OURS, THEIRS, ball=(0.0, 0.4)))
    assert (request.target.x, request.target.y) == pytest.approx((0.3, -0.4))


def test_stop_brakes_then_holds():
    tactic = make_tactic("stop")
    ours = list(OURS)
    moving = _world(ours, THEIRS)
    moving = replace(moving, ours=(*moving.ours[:4], _robot(4, 0.0, 0.0, vx=1.5)))
    request, ctx = _tick(tactic, moving)
    a = ctx.spec(4).max_accel / 1.1
    assert request.direct and request.target.x == pytest.approx(1.5**2 / (2 * a)) and request.target.y == 0.0
    assert tactic.status is TacticStatus.RUNNING
    rest = replace(moving, ours=(*moving.ours[:4], _robot(4, 0.4, 0.1, theta=0.3)))
    request, _ = _tick(tactic, rest)
    assert (request.target.x, request.target.y, request.target.theta) == pytest.approx((0.4, 0.1, 0.3))
    assert tactic.status is TacticStatus.COMPLETED
    assert tactic.cost(ctx, 4) == 0.0


# --------------------------------------------------------------------------------------------- 3. bad input


@pytest.mark.parametrize("name", list(REGION_TACTICS.values()))
def test_region_tactics_reject_bad_parameters(name):
    with pytest.raises(TacticError, match=rf"{name}.*region"):
        make_tactic(name)
    with pytest.raises(TacticError, match=rf"{name}.*at most 1 parameter.*region"):
        make_tactic(name, Circle((0, 0), 0.3), 2)
    with pytest.raises(TacticError, match=rf"{name}.*'region' expects a region"):
        make_tactic(name, 0.3)
    with pytest.raises(TacticError, match=rf"{name}.*'region' expects a region"):
        make_tactic(name, (0.5, 0.5))


def test_position_rejects_bad_parameters():
    with pytest.raises(TacticError, match=r"'position'.*coord"):
        make_tactic("position")
    with pytest.raises(TacticError, match=r"'position' takes at most 2.*coord:point \[angle:angle\]"):
        make_tactic("position", (0, 0), 1.0, 2.0)
    with pytest.raises(TacticError, match=r"'position' parameter 'coord' expects a point"):
        make_tactic("position", "here")
    with pytest.raises(TacticError, match=r"'position' parameter 'coord' expects a finite point"):
        make_tactic("position", (math.nan, 0.0))
    with pytest.raises(TacticError, match=r"'position' parameter 'angle' expects a number"):
        make_tactic("position", (0, 0), "north")


def test_stop_rejects_parameters():
    with pytest.raises(TacticError, match=r"'stop' takes at most 0"):
        make_tactic("stop", 1)
    with pytest.raises(TacticError, match=r"'stop' has no parameter"):
        make_tactic("stop", speed=0)


@pytest.mark.parametrize("kind", KINDS)
def test_degenerate_regions_and_lost_ball_hold_safely(kind):
    name = REGION_TACTICS[kind]
    world = _world(OURS, THEIRS)
    me = world.our_robot(4)
    # a zero-size region: its only point
    request, _ = _tick(make_tactic(name, Circle((0.5, 0.2), 0.0)), world)
    assert (request.target.x, request.target.y) == pytest.approx((0.5, 0.2))
    # a region wholly outside the field: the nearest allowed point, never a crash
    request, _ = _tick(make_tactic(name, Circle((5.0, 5.0), 0.2)), world)
    assert abs(request.target.x) < FIELD.half_length and abs(request.target.y) < FIELD.half_width
    # wholly on another robot: the nearest allowed point next to it
    request, _ = _tick(make_tactic(name, Circle(THEIRS[2], 0.05)), world)
    assert 0.22 <= math.dist((request.target.x, request.target.y), THEIRS[2]) <= 0.35

    class Broken:
        def resolve(self, ctx):
            raise ValueError("no ball side yet")

    class Nothing:
        def resolve(self, ctx):
            return None

    for region in (Broken(), Nothing()):
        tactic = make_tactic(name, region)
        request, ctx = _tick(tactic, world)
        assert (request.target.x, request.target.y) == (me.x, me.y) and tactic.status is TacticStatus.RUNNING
        assert tactic.cost(ctx, 4) == 0.0
    # the ball unseen for 2 s: hold
    lost = _world(OURS, THEIRS, visible=False, age=2.0)
    tactic = make_tactic(name, Circle((0.5, 0.2), 0.3))
    request, ctx = _tick(tactic, lost)
    assert (request.target.x, request.target.y) == (me.x, me.y)
    assert math.isfinite(tactic.cost(ctx, 4))
    # an untracked robot
    request = tactic.tick(synthetic_context(world, np.random.default_rng(0)), 9)
    assert math.isfinite(request.target.x)


def test_position_and_stop_do_not_need_the_ball():
    lost = _world(OURS, THEIRS, visible=False, age=math.inf)
    request, _ = _tick(make_tactic("position", (0.3, 0.3)), lost)
    assert (request.target.x, request.target.y) == pytest.approx((0.3, 0.3))
    request, _ = _tick(make_tactic("stop"), lost)
    assert request.target.x == pytest.approx(OURS[4][0])


# --------------------------------------------------------------------------------------------- 4. in the env


@pytest.mark.parametrize("kind", KINDS)
def test_region_tactic_reaches_its_point_in_the_env(kind):
    for seed in (1, 2):
        run = arrival_run(kind, seed)
        assert run.arrived, run
        assert run.contacts == 0 and run.stayed_in_region, run
        assert run.error <= 0.05


def _robot_state(env, i=4):
    x, y, th, vx, vy, _ = (float(v) for v in env.match.world.robots[i])
    return x, y, th, math.hypot(vx, vy)


def test_position_reaches_and_faces_in_the_env():
    tactic = make_tactic("position", (0.6, -0.4), 2.0)
    final = {}

    def until(env, info):
        final["pose"] = _robot_state(env)
        x, y, th, speed = final["pose"]
        there = math.hypot(x - 0.6, y + 0.4) < ARRIVED_DISTANCE and speed < 0.05 and abs(wrap_angle(th - 2.0)) < 0.05
        return "there" if there and tactic.status is TacticStatus.COMPLETED else None

    result = run_scenario({4: tactic}, {"blue_4": (-0.8, 0.5, 0.0)}, (0.0, 0.0), until=until, seconds=6.0, seed=3)
    assert result.outcome == "there" and result.contacts == 0, final


def test_stop_stops_a_moving_robot_in_the_env():
    go = make_tactic("position", (1.0, 0.6))
    stop = make_tactic("stop")
    state = {"at": None}

    def sample(env, team):
        x, y, _, speed = _robot_state(env)
        if state["at"] is None and speed > 1.0:
            state["at"] = (x, y, speed)
            team.tactics[4] = stop

    def until(env, info):
        if state["at"] is not None and stop.status is TacticStatus.COMPLETED and _robot_state(env)[3] < 0.05:
            state["end"] = _robot_state(env)
            return "stopped"
        return None

    result = run_scenario({4: go}, {"blue_4": (-0.9, -0.6, 0.0)}, (0.0, 0.9), until=until, sample=sample, seed=1)
    assert result.outcome == "stopped" and result.contacts == 0
    x0, y0, v0 = state["at"]
    braking = v0 * v0 / (2 * 3.5 / 1.1)
    assert math.hypot(state["end"][0] - x0, state["end"][1] - y0) <= 1.5 * braking + 0.1


# --------------------------------------------------------------------------------------------- 5. speed


def test_one_frame_of_five_positioning_robots_is_fast():
    # one frame of five robots on positioning tactics: median under 2 ms on the reference machine, in reference
    # units (tests/wallclock.py)
    ratio, rounds = relative_cost(lambda: tick_timing(frames=60)["median_us"] / 1e3)
    assert ratio < units(2.0), describe(ratio, rounds)


def test_tick_timing_counts_every_robot():
    team = five_robot_team()
    case = synthetic_case("pass", 0)
    ctx = synthetic_context(case.world, np.random.default_rng(0))
    t0 = time.perf_counter()
    requests = {rid: t.tick(ctx, rid) for rid, t in team.items()}
    assert time.perf_counter() - t0 < 0.5
    assert len(requests) == 5 and all(math.isfinite(r.target.x) for r in requests.values())


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
def test_region_tactic_arrival_rate_over_ten_seeds(kind):
    runs = [arrival_run(kind, seed) for seed in range(10)]
    assert sum(r.arrived for r in runs) >= 9, runs
    assert all(r.contacts == 0 and r.stayed_in_region for r in runs), runs
