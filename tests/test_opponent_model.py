"""The opponent model (issue 7, SPEC §15): bad input, decay, save/load and cost on synthetic world models, and
what it recovers in the simulator from the fixed-strategy opponents of ``experiments.opponents``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from wallclock import describe, relative_cost, units

import experiments.opponents as opponents
from experiments.opponent_figures import collect, plot_model
from playbook_agent.opponent_model import (
    OpponentModel,
    OpponentModelConfig,
    bench_update,
    histogram_quantile,
)
from playbook_agent.opponent_model import estimates as est
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.config import RefereeConfig
from sslenv.field import get_field
from sslenv.types import Team

FIELD = get_field("cmdragons2002")
DT = 1.0 / 60.0


def robot(i, x, y, vx=0.0, vy=0.0, visible=True, age=0.0):
    return RobotState(x, y, 0.0, vx, vy, 0.0, visible, age, i)


def world(t, theirs, ball=(0.0, 0.0), ours=(), ball_visible=True):
    b = BallState(ball[0], ball[1], 0.0, 0.0, ball_visible, 0.0 if ball_visible else math.inf)
    return WorldModel(t, tuple(ours), tuple(theirs), b, Team.BLUE, FIELD)


def feed(model, seconds, make, t0=0.0):
    """Feed ``seconds`` of 60 Hz frames; ``make(t)`` gives the opponents. Returns the end time."""
    n = int(round(seconds / DT))
    for k in range(n):
        t = t0 + k * DT
        model.update(world(t, make(t)))
    return t0 + n * DT


# ------------------------------------------------------------------------------------------------ unit


def test_an_empty_model_has_no_confidence_and_its_estimates_are_safe():
    model = OpponentModel(FIELD)
    assert model.observed_seconds() == 0.0 and model.confidence(3) == 0.0 and model.robot_ids == []
    summary = est.summarize(model)
    assert not any(summary.predicates().values())
    assert summary.roles.summary == "unknown" and summary.roles.circle_radii == ()
    assert math.isnan(summary.team.max_speed) and math.isnan(summary.team.max_accel)
    assert summary.ball.sent == 0 and summary.attacks.side == "unknown"
    assert est.most_occupied_cell(model) is None and est.busiest_lane_point(model) is None
    assert est.static_positions(model) == [] and est.recurring_paths(model) == []
    assert summary.to_dict()["predicates"]["opp_model_ready"] is False
    model.update(world(0.0, ()))  # no opponents at all
    model.update(world(DT, (), ball_visible=False))
    assert model.robot_ids == []


def test_confidence_grows_with_the_seconds_of_observation():
    model = OpponentModel(FIELD, OpponentModelConfig(half_life_s=None))
    seen = []
    t = 0.0
    for _ in range(3):
        t = feed(model, 2.0, lambda t: [robot(0, 0.3, 0.2, 0.5, 0.0)], t)
        seen.append(model.confidence(0))
    assert seen[0] == pytest.approx(2.0 - DT, abs=1e-6)  # the first frame weighs nothing
    assert seen[1] == pytest.approx(4.0 - DT, abs=1e-6) and seen[2] > seen[1]
    assert model.observed_seconds() == pytest.approx(6.0 - DT, abs=1e-6)
    caps = est.capabilities(model)[0]
    assert caps.speed_seconds > 5.0 and caps.max_speed == pytest.approx(0.5, abs=0.01)


def test_a_robot_missing_from_vision_is_never_differenced_across_the_gap():
    model = OpponentModel(FIELD, OpponentModelConfig(half_life_s=None))

    def make(t):
        # robot 0 runs at +1 m/s, vanishes for 0.5 s, comes back running the other way 1.2 m further on;
        # robot 1 is tracked but reported not visible for a while; robot 2 is placed (jumps 1 m) while seen
        out = []
        if not 2.0 <= t < 2.5:
            vx = 1.0 if t < 2.0 else -1.0
            x = -1.0 + t if t < 2.0 else 2.2 - t
            out.append(robot(0, x, 0.0, vx))
        out.append(robot(1, 0.5, 0.5, 0.0, 0.6, visible=not 1.0 <= t < 1.4))
        out.append(robot(2, 0.0 if t < 1.5 else 1.0, -0.5, 0.4, 0.0))
        return out

    feed(model, 4.0, make)
    caps = est.capabilities(model)
    for rid, speed in ((0, 1.0), (1, 0.6), (2, 0.4)):
        edges, h = model.speed_histogram(rid, fine=True)
        assert h[edges[1:] > speed + 0.05].sum() == 0.0  # no fake speed
        assert caps[rid].accel_seconds == 0.0  # no fake acceleration (nothing above 0.5 m/s²)
        assert caps[rid].max_speed == pytest.approx(speed, abs=0.02)


def test_more_robots_than_slots_duplicates_and_non_finite_states_are_handled():
    model = OpponentModel(FIELD)  # 5 a side: 8 slots
    assert model.capacity == 8

    def make(t):
        out = [robot(i, -1.0 + 0.15 * i, 0.3, 0.2, 0.0) for i in range(12)]
        out.append(robot(3, 1.0, 1.0))  # a duplicate id: the first one counts
        out.append(robot(20, math.nan, 0.0))  # not finite: skipped, no slot
        return out

    feed(model, 1.0, make)
    assert model.robot_ids == list(range(8)) and model.ignored_ids == {8, 9, 10, 11}
    occ = model.occupancy_grid(3)
    assert occ[model.grid.index(1.0, 1.0)] == 0.0 and occ.sum() > 0.9
    few = OpponentModel(FIELD)
    feed(few, 1.0, lambda t: [robot(7, 0.0, 0.0), robot(2, math.inf, 0.0, 0.0), robot(5, 0.3, 0.0, visible=False)])
    assert few.robot_ids == [7, 5] and few.observed_seconds(5) == 0.0 and few.observed_seconds(7) > 0.9
    assert est.summarize(few).roles.roles == ()  # too little data for roles


def test_time_running_backwards_is_a_new_episode_that_keeps_the_data():
    model = OpponentModel(FIELD, OpponentModelConfig(half_life_s=None))
    feed(model, 2.0, lambda t: [robot(0, 0.2, 0.0, 1.0, 0.0)])
    feed(model, 2.0, lambda t: [robot(0, -0.2, 0.0, 1.0, 0.0)])  # time restarts at 0
    assert model.observed_seconds(0) == pytest.approx(4.0 - 2 * DT, abs=1e-6)
    assert est.capabilities(model)[0].accel_seconds == 0.0


def test_evidence_decays_with_the_half_life_and_survives_renormalisation():
    model = OpponentModel(FIELD, OpponentModelConfig(half_life_s=10.0))
    t = feed(model, 20.0, lambda t: [robot(0, -0.5, 0.0)])
    feed(model, 20.0, lambda t: [robot(0, 0.5, 0.0)], t)
    occ = model.occupancy_grid(0)
    a, b = occ[model.grid.index(-0.5, 0.0)], occ[model.grid.index(0.5, 0.0)]
    assert a / b == pytest.approx(0.25, rel=0.01)  # 20 s older: two half-lives
    assert model.observed_seconds() == pytest.approx(10.0 / math.log(2) * (1 - 2**-4), rel=0.01)
    fast = OpponentModel(FIELD, OpponentModelConfig(half_life_s=0.05))  # ~200 half-lives: renormalises twice
    feed(fast, 10.0, lambda t: [robot(0, 0.1 * math.sin(t), 0.0)])
    assert fast.clock.gain < 1e31 and np.isfinite(fast.occupancy).all()
    assert fast.observed_seconds(0) == pytest.approx(DT / (1 - 2 ** (-DT / 0.05)), rel=1e-6)  # the frames' sum
    with pytest.raises(ValueError, match="half_life"):
        OpponentModelConfig(half_life_s=0.0)


def test_save_and_load_round_trip_per_opponent(tmp_path):
    model = OpponentModel(FIELD, name="circle defenders/v1")
    feed(model, 5.0, lambda t: [robot(0, 1.28, 0.05 * math.sin(t)), robot(3, -0.4 + 0.3 * math.sin(t), 0.2)])
    path = model.save(tmp_path)
    assert path.parent == tmp_path and path.name == "circle_defenders_v1.npz"
    again = OpponentModel.load(tmp_path, "circle defenders/v1")
    assert again.robot_ids == model.robot_ids and again.name == model.name
    for name in ("occupancy", "speed_hist", "accel_hist", "lane_dir", "dist_hist", "positions", "trip_pts"):
        assert np.allclose(getattr(again, name), getattr(model, name))
    assert again.observed_seconds() == pytest.approx(model.observed_seconds())
    assert est.capabilities(again) == est.capabilities(model)
    assert est.static_positions(again) == est.static_positions(model)
    assert est.role_structure(again) == est.role_structure(model)
    feed(again, 1.0, lambda t: [robot(0, 1.28, 0.0)])  # a loaded model keeps learning
    other = model.save(tmp_path, "someone else")
    assert other.name == "someone_else.npz"
    with pytest.raises(FileNotFoundError):
        OpponentModel.load(tmp_path, "nobody")
    with pytest.raises(ValueError, match="shapes"):
        OpponentModel.load(tmp_path, "someone else", OpponentModelConfig(cell_m=0.2))
    assert OpponentModel.load(other, "ignored", OpponentModelConfig(half_life_s=30.0)).config.half_life_s == 30.0


def test_goalie_possession_and_attack_side_from_synthetic_frames():
    model = OpponentModel(FIELD, OpponentModelConfig(half_life_s=None))

    def make(t):
        goalie = robot(4, 1.28, 0.1 * math.sin(t))
        carrier = robot(2, -0.3 - 0.1 * (t % 5), -0.7, -0.1, 0.0)  # carries the ball down our right
        return [goalie, carrier]

    n = int(6.0 / DT)
    for k in range(n):
        t = k * DT
        c = make(t)
        model.update(world(t, c, ball=(c[1].x - 0.1, -0.7), ours=(robot(0, -1.3, 0.0),)))
    g = est.goalie_estimate(model)
    assert g.robot_id == 4 and abs(g.mean_y) < 0.02 and g.seconds > 5.0
    sides = est.attack_sides(model)
    assert sides.side == "right" and sides.right == pytest.approx(1.0) and sides.region == "our_half"
    assert model.possession_seconds[0] > 5.0  # theirs


def test_histogram_quantile_interpolates_and_respects_the_floor():
    edges = np.linspace(0.0, 5.0, 51)
    h = np.zeros(50)
    h[10] = 1.0  # all in [1.0, 1.1)
    assert histogram_quantile(h, edges, 0.5) == pytest.approx(1.05)
    h[0] = 9.0
    assert histogram_quantile(h, edges, 0.5) == pytest.approx(0.0556, abs=1e-3)
    assert histogram_quantile(h, edges, 0.5, floor=0.2) == pytest.approx(1.05)
    assert math.isnan(histogram_quantile(np.zeros(50), edges, 0.5))


def test_update_costs_under_0_2_ms_for_five_opponents():
    # the target (median <= 0.2 ms for 5 opponents) in reference units (tests/wallclock.py)
    ratio, rounds = relative_cost(lambda: bench_update(400)["median_ms"])
    assert ratio < units(0.2), describe(ratio, rounds)


def test_plot_model_writes_the_figure_5_images(tmp_path):
    model = OpponentModel(FIELD, name="synthetic")
    feed(
        model,
        8.0,
        lambda t: [
            robot(0, 1.28, 0.1 * math.sin(t), 0.0, 0.1 * math.cos(t)),
            robot(1, 1.4 - math.cos(0.6 * math.sin(t)), math.sin(0.6 * math.sin(t)), 0.0, 0.5),
            robot(2, 0.7 * math.sin(2 * t), -0.5, 1.4 * math.cos(2 * t), 0.0),
        ],
    )
    paths = plot_model(model, tmp_path, prefix="m")
    assert [p.name for p in paths] == ["m_positions.png", "m_occupancy.png", "m_lanes.png", "m_speeds.png"]
    assert all(p.stat().st_size > 5000 for p in paths)


# ------------------------------------------------------------------------------------------------ teams


def test_every_opponent_is_registered_builds_and_keeps_its_speed_limit():
    from sslenv import ssl_soccer_v0
    from sslenv.policies import TeamContext, make_team, registered_teams

    assert set(opponents.OPPONENTS) <= set(registered_teams())
    env = ssl_soccer_v0.parallel_env()
    obs, _ = env.reset(seed=4, options={"command": "FORCE_START"})
    ctx = TeamContext.from_env(env, "yellow")
    teams = [make_team(name, ctx) for name in opponents.OPPONENTS]
    teams.append(opponents.CircleDefendersTeam(ctx, radii=(0.8, 1.2), speed_limit=1.0, accel_limit=2.0))
    for team in teams:
        team.reset(4)
        for _ in range(30):
            actions = team.act({a: o for a, o in obs.items() if a.startswith("yellow")})
            assert set(actions) == set(ctx.agents)
            assert all(
                a.shape == (5,) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0) for a in actions.values()
            )
    # the variant's commands stay below 1 m/s (omnibot max 2 m/s: normalised 0.5)
    assert max(float(np.hypot(a[0], a[1])) for a in actions.values()) <= 0.5 + 1e-6
    with pytest.raises(ValueError, match="radii"):
        opponents.CircleDefendersTeam(ctx, radii=(1.0,))
    with pytest.raises(ValueError, match="speed_limit"):
        opponents.ShuttleTeam(ctx, speed_limit=[1.0, 2.0])


def test_teams_of_three_robots_play_and_are_modelled():
    model = collect("circle-defenders", seconds=5.0, seed=1, env_kwargs={"n_robots": 3})
    assert model.robot_ids == [0, 1, 2] and model.observed_seconds(2) > 4.0
    model = collect("static-wall", seconds=3.0, seed=1, env_kwargs={"n_robots": 3}, model=model)
    assert model.robot_ids == [0, 1, 2]


# ------------------------------------------------------------------------------------------------ recovery


@pytest.fixture(scope="module")
def circle_model():
    return collect("circle-defenders", seconds=120.0, seed=0)


def test_circle_defenders_radii_goalie_and_role_structure_are_recovered(circle_model):
    roles = est.role_structure(circle_model)
    assert [r.role for r in roles.roles] == ["goalie", "circle", "circle", "attacker", "support"]
    assert roles.goalie_id == 0
    r1, r2 = roles.circle_radii
    assert abs(r1 - 1.0) < 0.05 and abs(r2 - 1.6) < 0.05, roles.circle_radii
    assert {r.robot_id: r.role for r in roles.roles}[1] == "circle" and roles.roles[2].robot_id == 2
    # how far round their goal the circles go: they follow the ball's bearing, clamped to ±0.65 rad (the
    # ball of this game reached the clamp on the +y side only); the other roles have no bearings
    for circle in roles.roles[1:3]:
        lo, hi = circle.bearings
        assert abs(hi - 0.65) < 0.08 and -0.7 < lo < -0.2, circle
    assert all(r.bearings is None for r in roles.roles if r.role != "circle")
    ball = est.robots_to_ball(circle_model)
    assert ball.sent == 1 and ball.sent_ids == (3,)
    summary = est.summarize(circle_model)
    assert summary.predicates()["opp_circle_defense"] and summary.predicates()["opp_single_chaser"]


def test_static_positions_of_static_wall_are_recovered_within_10_cm():
    model = collect("static-wall", seconds=90.0, seed=0)
    f = FIELD
    # the spots in the opponent's team frame, seen from ours: (x, y) → (−x, −y)
    truth = {0: (f.half_length - 0.12, 0.0)}
    for k, (sx, sy) in enumerate(((-0.5, 0.4), (-0.5, -0.4), (-0.15, 0.0))):
        truth[1 + k] = (-sx * f.half_length, -sy * f.half_width)
    found = {p.robot_id: p for p in est.static_positions(model)}
    assert set(found) == set(truth)
    for rid, (x, y) in truth.items():
        assert math.hypot(found[rid].x - x, found[rid].y - y) < 0.10, (rid, found[rid])
    roles = est.role_structure(model)
    assert [r.role for r in roles.roles].count("static") == 3 and roles.goalie_id == 0
    assert est.summarize(model).predicates()["opp_static_positions"]


SPEEDS = (1.0, 1.2, 1.5, 1.7, 1.3)
ACCELS = (2.0, 2.5, 3.0, 2.0, 1.5)


@pytest.fixture(scope="module")
def shuttle_model():
    return collect(
        lambda c: opponents.ShuttleTeam(c, speed_limit=SPEEDS, accel_limit=ACCELS),
        seconds=60.0,
        seed=0,
        observer="idle",
        env_kwargs={"referee": RefereeConfig(no_progress_s=None)},
        name="shuttle",
    )


def test_speed_and_acceleration_limits_are_recovered_within_10_percent(shuttle_model):
    caps = est.capabilities(shuttle_model)
    for rid, (speed, accel) in enumerate(zip(SPEEDS, ACCELS)):
        assert abs(caps[rid].max_speed / speed - 1) < 0.10, (rid, caps[rid])
        assert abs(caps[rid].max_accel / accel - 1) < 0.10, (rid, caps[rid])
    team = est.team_capability(shuttle_model)
    assert abs(team.max_speed / max(SPEEDS) - 1) < 0.10


def test_shuttle_lanes_and_recurring_paths_are_recovered(shuttle_model):
    f = FIELD
    paths = est.recurring_paths(shuttle_model)
    for rid, lane in enumerate((-0.85, -0.65, -0.45, -0.25, -0.1)):
        x = -lane * f.half_length
        both_ways = [p for p in paths if rid in p.robot_ids and np.abs(np.asarray(p.points)[:, 0] - x).max() < 0.1]
        assert len(both_ways) >= 2, (rid, [(p.robot_ids, p.points[0]) for p in paths])  # there and back
        assert all(p.length_m > 1.2 and p.count >= 3 for p in both_ways)
    busy = [lane for lane in est.lanes(shuttle_model, min_seconds=0.3) if abs(lane.y) < 0.5]
    assert busy and all(lane.axial > 0.8 for lane in busy)
    assert all(abs(math.sin(lane.direction)) > 0.9 for lane in busy)  # along ±y


def test_swarm_sends_three_robots_to_the_ball():
    model = collect("swarm", seconds=120.0, seed=0)
    ball = est.robots_to_ball(model)
    assert ball.sent == 3 and ball.sent_ids == (1, 2, 3), ball
    assert est.summarize(model).predicates()["opp_swarms_ball"]


def test_left_attack_comes_down_our_right():
    model = collect("left-attack", seconds=120.0, seed=0)
    sides = est.attack_sides(model)
    assert sides.side == "right" and sides.right > 0.6, sides
    assert est.summarize(model).predicates()["opp_attacks_right"]


@pytest.mark.slow
def test_recovery_holds_over_seeds_and_the_realistic_preset():
    for seed in (1, 2):
        model = collect("circle-defenders", seconds=180.0, seed=seed, realism="realistic")
        r1, r2 = est.role_structure(model).circle_radii
        assert abs(r1 - 1.0) < 0.05 and abs(r2 - 1.6) < 0.05
        assert est.robots_to_ball(collect("swarm", seconds=180.0, seed=seed)).sent == 3
        assert est.attack_sides(collect("left-attack", seconds=180.0, seed=seed)).side == "right"
