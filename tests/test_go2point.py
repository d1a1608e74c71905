"""Go2Point (SPEC §8): driving omni- and diffbots to target poses in the real environment, and its contract.

The environment runs with the ``ideal`` realism (true state, no command latency); each move is simulated by
the motion benchmark's runner, so the tests and ``experiments/bench_motion.py`` measure the same thing.
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
import pytest
from wallclock import describe, relative_cost, units

from experiments.bench_motion import BALL, Move, bench_motion, bystander_poses, run_move, run_suite
from playbook_agent.motion import Go2Point, Go2PointConfig, MotionTarget, plan_2d, time_1d, wrap_angle
from sslenv import ssl_soccer_v0
from sslenv.field import get_field
from sslenv.robots import diffbot, omnibot

DT = 1.0 / 60.0
REST = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def envs():
    made = {d: ssl_soccer_v0.parallel_env(realism="ideal", observe="truth", blue_robots=d) for d in ("omni", "diff")}
    yield made
    for env in made.values():
        env.close()


def _clear_field(env, pose: tuple[float, float, float]) -> None:
    """Reset with blue_1 at ``pose``, the other robots along the touch lines and the ball in a corner."""
    env.reset(seed=0, options={"command": "FORCE_START", "robots": {"blue_1": pose, **bystander_poses()}, "ball": BALL})


def _run(envs, move: Move, config: Go2PointConfig | None = None) -> dict:
    return run_move(envs[move.drive], move, config or Go2PointConfig(), seed=0)


# ---------------------------------------------------------------------------------------------- in the env
@pytest.mark.parametrize(
    "move",
    [
        Move("omni", (-0.8, -0.3, 0.0), REST, (0.6, 0.4, 1.0)),
        Move("omni", (0.9, 0.5, 2.0), REST, (-0.7, -0.6, -2.5)),
        Move("omni", (0.2, 0.0, 0.0), (-1.0, 0.0, 2.0), (0.9, 0.0, 0.5)),  # moving away: brake, come back
        Move("omni", (-0.8, -0.3, 0.0), (0.0, 1.0, 0.0), (0.6, 0.4, 1.0)),  # moving across the line
    ],
)
def test_omnibot_reaches_the_pose_within_1_10_of_the_bound(envs, move):
    result = _run(envs, move)
    assert result["arrived"], result
    assert result["final_error_m"] <= 0.02
    # arrival: inside 2 cm and 2° for good, against the lower bound
    assert result["arrival_s"] <= 1.10 * result["bound_s"], result
    # settle: also at rest. From rest, or moving along the line, the bound is the exact optimum. Moving
    # across the line it is the projection bound, below the optimum: there the reference is the best
    # feasible plan (the synchronised trapezoid with the full limits); the optimum lies between the two.
    spec = envs["omni"].specs[1]
    reference = result["bound_s"]
    if move.velocity[1] != 0.0:
        feasible = plan_2d(move.start[0:2], move.velocity[0:2], move.target[0:2], (0.0, 0.0), spec.max_accel, 2.0)
        assert reference <= feasible.duration
        reference = max(reference, feasible.duration)
    assert result["settle_s"] <= 1.10 * reference, result


@pytest.mark.parametrize(
    "move",
    [
        # 20° off the line to the target, target orientation along the line
        Move("diff", (-0.8, -0.3, 0.0), REST, (0.6, 0.2, math.atan2(0.5, 1.4))),
        # already rolling forward, 25° off the line; the target orientation along the line
        Move("diff", (0.8, 0.5, math.pi + 0.8), (-0.6 * math.cos(0.8), -0.6 * math.sin(0.8), 0.0), (-0.6, 0.0, -2.8)),
    ],
)
def test_diffbot_reaches_the_pose_within_1_25_of_the_bound(envs, move):
    result = _run(envs, move)
    assert result["arrived"], result
    assert result["final_error_m"] <= 0.02
    assert result["arrival_s"] <= 1.25 * result["bound_s"], result
    assert result["max_command_vy"] == 0.0


def test_diffbot_facing_away_turns_in_place_first_and_never_moves_sideways(envs):
    env = envs["diff"]
    move = Move("diff", (-0.8, -0.3, 2.5), REST, (0.6, 0.2, 0.0))
    go = Go2Point(env.specs[1], DT)
    first = go(MotionTarget(*move.target), (*move.start, *REST))
    assert first.turning_in_place and first.vx == 0.0 and first.vy == 0.0
    assert first.omega < 0.0  # the shorter way round to the target direction (2.5 → 0.34 rad)
    result = _run(envs, move)
    assert result["arrived"], result
    assert result["final_error_m"] <= 0.02
    assert result["max_command_vy"] == 0.0
    # the velocity follows the heading: only the drive model's one-step lag shows sideways
    assert result["max_lateral_speed"] < 0.05, result
    # turning first costs time the holonomic bound does not count; it still arrives in good time
    assert result["arrival_s"] <= 2.0 * result["bound_s"], result


def test_target_outside_the_field_is_clamped_and_reported(envs):
    field = get_field("cmdragons2002")
    spec = omnibot()
    go = Go2Point(spec, DT, field=field)
    cmd = go(MotionTarget(5.0, -3.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert cmd.clamped
    assert cmd.target.x == pytest.approx(field.boundary_half_length - spec.radius)
    assert cmd.target.y == pytest.approx(-(field.boundary_half_width - spec.radius))
    assert not go(MotionTarget(0.5, 0.5, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)).clamped
    assert not Go2Point(spec, DT)(MotionTarget(5.0, -3.0, 0.0), (0.0,) * 6).clamped  # no field, no clamping
    # in the env the robot drives to the clamped target and stops there, a radius from the wall
    env = envs["omni"]
    _clear_field(env, (0.5, 0.0, 0.0))
    world = env.match.world
    go = Go2Point(env.specs[1], DT, field=env.field)
    for _ in range(180):
        env.step({"blue_1": go(MotionTarget(3.0, 0.0, 0.0), world.robots[1]).to_action(env.specs[1])})
    x, y = world.robots[1, 0:2]
    assert x == pytest.approx(field.boundary_half_length - spec.radius, abs=0.02)
    assert abs(y) < 0.02


def test_speed_cap_is_respected(envs):
    config = Go2PointConfig(max_speed=1.3)
    go = Go2Point(omnibot(), DT, config)
    cmd = go(MotionTarget(1.2, 0.0, 0.0), (-1.2, 0.0, 0.0, 1.29, 0.0, 0.0))
    assert math.hypot(cmd.vx, cmd.vy) <= 1.3 + 1e-9
    env = envs["omni"]
    _clear_field(env, (-1.1, 0.0, 0.0))
    world = env.match.world
    go = Go2Point(env.specs[1], DT, config)
    top = 0.0
    for _ in range(120):
        env.step({"blue_1": go(MotionTarget(1.1, 0.0, 0.0), world.robots[1]).to_action(env.specs[1])})
        top = max(top, math.hypot(*world.robots[1, 3:5]))
    assert 1.25 < top <= 1.3 + 1e-6


# ---------------------------------------------------------------------------------------------- contract
def test_command_is_robot_centric_with_matching_wheel_speeds():
    spec = omnibot()
    go = Go2Point(spec, DT)
    # facing +y, the target straight along +x is to the robot's right: vy < 0, no forward part
    cmd = go(MotionTarget(1.0, 0.0, math.pi / 2), (0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0))
    assert cmd.vy < 0.0 and abs(cmd.vx) < 1e-12
    assert cmd.vy == pytest.approx(-spec.max_accel / 1.1 * DT)  # the plan's velocity one period ahead
    assert cmd.wheel_speeds == pytest.approx(tuple(spec.wheel_speeds(cmd.vx, cmd.vy, cmd.omega)))
    diff = diffbot()
    cmd = Go2Point(diff, DT)(MotionTarget(1.0, 0.3, 0.0), (0.0, 0.0, 0.1, 0.3, 0.0, 0.0))
    assert cmd.vy == 0.0
    assert cmd.wheel_speeds == pytest.approx(tuple(diff.wheel_speeds(cmd.vx, 0.0, cmd.omega)))


def test_rotation_finishes_with_the_translation_using_less_than_the_limit():
    spec = omnibot()
    cmd = Go2Point(spec, DT)(MotionTarget(2.0, 0.0, 0.3), (-0.5, 0.0, 0.0, 0.0, 0.0, 0.0))
    # a long move and a small turn: the turn is stretched over the move, far below max_angular_accel·dt
    assert 0.0 < cmd.omega < 0.2 * spec.max_angular_accel * DT
    assert cmd.eta == pytest.approx(Go2Point(spec, DT)(MotionTarget(2.0, 0.0, 0.0), (-0.5,) + (0.0,) * 5).eta)


def test_holding_at_the_target_finishes_the_rotation():
    go = Go2Point(omnibot(), DT)
    cmd = go(MotionTarget(0.0, 0.0, 1.0), (0.004, -0.003, 0.0, 0.01, 0.0, 0.0))
    assert cmd.holding and cmd.vx == 0.0 and cmd.vy == 0.0
    assert cmd.omega > 0.0
    diff = Go2Point(diffbot(), DT)(MotionTarget(0.0, 0.0, -1.0), (0.004, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert diff.holding and diff.vx == 0.0 and diff.omega < 0.0


def test_eta_estimates_the_arrival(envs):
    move = Move("omni", (-0.8, -0.3, 0.0), REST, (0.6, 0.4, 1.0))
    eta = Go2Point(envs["omni"].specs[1], DT)(MotionTarget(*move.target), (*move.start, *REST)).eta
    result = _run(envs, move)
    assert eta == pytest.approx(result["settle_s"], rel=0.1)


def test_target_speed_is_reached_at_the_target(envs):
    spec = omnibot()
    go = Go2Point(spec, DT)
    cmd = go(MotionTarget(0.3, 0.0, 0.0, speed=1.0), (0.0,) * 6)
    assert cmd.eta == pytest.approx(time_1d(0.0, 0.0, 0.3, 1.0, spec.max_accel / 1.1, spec.max_speed))
    # in the env the robot passes the target at the desired speed
    env = envs["omni"]
    _clear_field(env, (-0.8, 0.0, 0.0))
    world = env.match.world
    go = Go2Point(env.specs[1], DT)
    closest = (math.inf, 0.0)
    for _ in range(90):
        env.step({"blue_1": go(MotionTarget(0.2, 0.0, 0.0, speed=1.0), world.robots[1]).to_action(env.specs[1])})
        x, y, _, vx, vy, _ = world.robots[1].tolist()
        closest = min(closest, (math.hypot(x - 0.2, y), math.hypot(vx, vy)))
    assert closest[0] < 0.02
    assert closest[1] == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize(
    ("target", "state"),
    [
        (MotionTarget(math.nan, 0.0, 0.0), (0.0,) * 6),
        (MotionTarget(0.0, math.inf, 0.0), (0.0,) * 6),
        ((0.0, 0.0, math.nan), (0.0,) * 6),
        (MotionTarget(0.0, 0.0, 0.0, speed=-1.0), (0.0,) * 6),
        (MotionTarget(0.0, 0.0, 0.0, speed=math.nan), (0.0,) * 6),
        ((1.0, 0.0), (0.0,) * 6),  # too short
        (MotionTarget(1.0, 0.0, 0.0), (0.0, 0.0, math.nan, 0.0, 0.0, 0.0)),
        (MotionTarget(1.0, 0.0, 0.0), np.array([0.0, 0.0, 0.0, math.inf, 0.0, 0.0])),
        (MotionTarget(1.0, 0.0, 0.0), (0.0,) * 5),
    ],
)
def test_bad_input_raises_value_error(target, state):
    for spec in (omnibot(), diffbot()):
        with pytest.raises(ValueError):
            Go2Point(spec, DT)(target, state)


def test_bad_configuration_raises_value_error():
    with pytest.raises(ValueError):
        Go2Point(omnibot(), 0.0)
    with pytest.raises(ValueError):
        Go2Point(omnibot(), math.nan)
    with pytest.raises(ValueError):
        Go2PointConfig(safety_factor=0.9)
    with pytest.raises(ValueError):
        Go2PointConfig(max_speed=-1.0)
    with pytest.raises(ValueError):
        Go2PointConfig(sync_method="bisect")  # type: ignore[arg-type]


def _along_moves_median_ms(spec, moves: int = 8, seed: int = 0) -> float:
    """Go2Point's median compute time per control step (ms) while it drives a robot through ``moves`` random moves
    (its command integrated as the robot's motion), the best of two passes per step: the workload of
    ``bench motion`` in the env."""
    rng = np.random.default_rng(seed)
    go = Go2Point(spec, DT)
    times = []
    for _ in range(moves):
        target = MotionTarget(*rng.uniform(-1.2, 1.2, 2), rng.uniform(-math.pi, math.pi))
        x, y, th = (*rng.uniform(-1.2, 1.2, 2), rng.uniform(-math.pi, math.pi))
        vx = vy = w = 0.0
        for _ in range(90):
            best = math.inf
            for _ in range(2):
                start = time.perf_counter()
                c = go(target, (x, y, th, vx, vy, w))
                best = min(best, time.perf_counter() - start)
            times.append(best)
            cth, sth = math.cos(th), math.sin(th)
            vx, vy, w = cth * c.vx - sth * c.vy, sth * c.vx + cth * c.vy, c.omega
            x, y, th = x + vx * DT, y + vy * DT, th + w * DT
    return statistics.median(times) * 1e3


@pytest.mark.parametrize("spec", [omnibot(), diffbot()], ids=["omni", "diff"])
def test_one_call_along_a_move_takes_under_0_2_ms(spec):
    """The issue's figure (median <= 0.2 ms per call), as ``bench motion`` times it, in reference units
    (``tests/wallclock.py``: the target on the reference machine, robust to a shared machine's slow seconds).
    The p99 is ``bench motion``'s check."""
    ratio, rounds = relative_cost(lambda: _along_moves_median_ms(spec))
    assert ratio < units(0.2), f"{spec.drive}: " + describe(ratio, rounds)


@pytest.mark.parametrize("spec", [omnibot(), diffbot()], ids=["omni", "diff"])
def test_one_cold_call_from_a_random_state_is_fast(spec):
    # harder than the calls along a move (every call a new plan from a random moving state): a regression check
    # at twice the 0.2 ms, in reference units (about 0.2 ms on the reference machine)
    rng = np.random.default_rng(0)
    go = Go2Point(spec, DT)
    cases = [
        (
            MotionTarget(*rng.uniform(-1.2, 1.2, 2), rng.uniform(-math.pi, math.pi)),
            (*rng.uniform(-1.2, 1.2, 2), rng.uniform(-math.pi, math.pi), *rng.uniform(-1.0, 1.0, 2), 0.5),
        )
        for _ in range(300)
    ]

    def measure() -> float:
        times = []
        for target, state in cases:
            start = time.perf_counter()
            go(target, state)
            times.append(time.perf_counter() - start)
        return statistics.median(times) * 1e3

    ratio, rounds = relative_cost(measure)
    assert ratio < units(0.4), f"{spec.drive}: " + describe(ratio, rounds)


# ---------------------------------------------------------------------------------------------- benchmark
def test_motion_benchmark_runs_a_tiny_suite():
    result = run_suite(moves=4, seed=1)
    assert set(result["results"]) == {"omni_exact", "diff_exact", "omni_one_shot", "diff_one_shot"}
    assert result["results"]["diff_exact"]["max_command_vy"] == 0.0
    for c in result["checks"]:
        assert set(c) == {"name", "value", "unit", "target", "met"}
        assert isinstance(c["met"], bool) and isinstance(c["value"], float)
    names = [c["name"] for c in result["checks"]]
    assert any("median" in n for n in names) and any("final position error" in n for n in names)
    with pytest.raises(ValueError):
        run_suite(moves=2, realism="cmdragons2002")  # needs a state source (a tracker)


def test_motion_benchmark_with_the_tracker_under_latency_and_noise():
    record = bench_motion(moves=4, seed=2)
    tracked = record["cmdragons2002"]["results"]
    assert tracked["omni_exact"]["not_arrived"] == 0
    assert tracked["omni_exact"]["max_final_error_m"] <= 0.02
    # latency and noise cost time, but the tracker keeps the robot close to the ideal run
    assert tracked["omni_exact"]["mean_settle_ratio"] < 1.6
    names = [c["name"] for c in record["checks"]]
    assert any(
        n.startswith("cmdragons2002, tracker:") and "1.25" in c["target"]
        for n, c in zip(names, record["checks"])
        if "mean arrival" in n
    )


def test_wrapped_heading_error_helper_agrees():
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


@pytest.mark.parametrize("make", [omnibot, diffbot])
def test_an_unreachable_pass_through_speed_never_makes_the_robot_back_away(make):
    # a waypoint 2 cm ahead to pass at 0.5 m/s cannot be reached at that speed from rest: the robot must
    # still head for it (arriving slower), not back off for a run-up
    go = Go2Point(make(), 1 / 60)
    cmd = go(MotionTarget(1.28, 0.63, math.pi, 0.5), (1.30, 0.63, math.pi, 0.0, 0.0, 0.0))
    world_vx = math.cos(math.pi) * cmd.vx - math.sin(math.pi) * cmd.vy
    assert world_vx < -1e-3


def test_follow_reads_the_next_command_off_the_last_plan_as_planning_again_would():
    """Between vision frames the team reads commands off the profiles of its last decision (``follow``) instead
    of planning again from the predicted state: along the plan the two agree."""
    target = MotionTarget(1.2, -0.6, 1.5)
    go = Go2Point(omnibot(), DT)
    assert go.follow((0.0, 0.0, 0.0, 0.0, 0.0, 0.0), DT) is None  # nothing planned yet
    state = (0.1, 0.2, -0.3, 0.4, 0.1, 0.5)
    go(target, state)
    translation, rotation = go._plans[0], go._plans[1]
    for k in (1, 2, 5):
        t = k * DT
        x, y, vx, vy = translation.state(t)[:4]
        th, w = rotation.state(t)[:2]
        on_plan = (x, y, th, vx, vy, w)
        followed = go.follow(on_plan, t)
        replanned = Go2Point(omnibot(), DT)(target, on_plan)
        assert math.hypot(followed.vx - replanned.vx, followed.vy - replanned.vy) < 0.02  # m/s
        assert abs(followed.omega - replanned.omega) < 0.05  # rad/s
        assert abs(followed.eta - replanned.eta) < 0.02  # s
    with pytest.raises(ValueError, match="elapsed"):
        go.follow(state, -0.1)
    diff = Go2Point(diffbot(), DT)
    diff(target, state)
    assert diff.follow(state, DT) is None  # a diffbot always plans again


@pytest.mark.parametrize("method", ["exact", "one_shot"])
def test_the_command_path_reads_the_profiles_velocity_without_building_them(method) -> None:
    """Go2Point's per-step path (``_plan_2d_velocity``, ``_rotation_rate``; compiled when numba is there) gives
    what the profile objects give at one period, bit for bit, compiled and as Python, on random moves: starts
    above the speed bound, moving away, a target speed, tiny and zero turns, spins either way."""
    from playbook_agent.motion.sync_2d import _plan_2d, _plan_2d_velocity, _plan_rotation, _rotation_rate

    rng = np.random.default_rng(17)
    fast_2d = [_plan_2d_velocity, getattr(_plan_2d_velocity, "py_func", _plan_2d_velocity)]
    fast_rot = [_rotation_rate, getattr(_rotation_rate, "py_func", _rotation_rate)]
    checked = 0
    for k in range(400):
        x0, y0, x1, y1 = rng.uniform(-3.0, 3.0, 4)
        if k % 10 == 0:
            x1, y1 = x0 + rng.normal(0, 1e-3), y0 + rng.normal(0, 1e-3)
        vx0, vy0 = rng.normal(0.0, 1.2, 2) * (2.5 if k % 7 == 0 else 1.0)
        dist = math.hypot(x1 - x0, y1 - y0)
        vt = 0.0 if k % 3 else rng.uniform(0.0, 1.5)
        tvx, tvy = vt * (x1 - x0) / dist, vt * (y1 - y0) / dist
        a, vm, t = 2.7, 2.0, float(rng.choice([DT, 0.0, 0.4, 5.0]))
        plan = _plan_2d(x0, y0, vx0, vy0, x1, y1, tvx, tvy, a, vm, method, 1e-3, 60)
        want = (*plan.state(t)[2:4], plan.duration, True)
        for fn in fast_2d:
            got = fn(x0, y0, vx0, vy0, x1, y1, tvx, tvy, dist, a, vm, method == "exact", 1e-3, 60, t)
            assert tuple(got) == want, (k, fn)
        th0, w0 = rng.uniform(-math.pi, math.pi), rng.normal(0.0, 4.0) * (k % 2)
        th1 = th0 + (rng.normal(0.0, 1e-7) if k % 11 == 0 else rng.uniform(-4.0, 4.0))
        rot = _plan_rotation(th0, w0, th1, plan.duration, 20.0, 8.0, 1e-4)
        for fn in fast_rot:
            assert tuple(fn(th0, w0, th1, plan.duration, 20.0, 8.0, 1e-4, t)) == (rot.state(t)[1], rot.duration), k
        checked += 1
    assert checked == 400
    # at the target the fast path hands over to the profile objects (which choose a frame from the velocities)
    assert _plan_2d_velocity(1.0, 1.0, 0.2, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 2.7, 2.0, True, 1e-3, 60, DT)[3] is False


def test_follow_reads_the_profiles_the_last_command_planned() -> None:
    """The profiles are built only when ``follow`` asks, from the last command's inputs, and a new command
    replaces them."""
    go = Go2Point(omnibot(), DT)
    state = (0.0, 0.0, 0.0, 0.3, 0.0, 0.0)
    first = go.command(MotionTarget(1.0, 0.5, 1.0), state)
    assert go._built is None  # nothing built by the command itself
    plan, rotation = go._plans[0], go._plans[1]
    assert max(plan.duration, rotation.duration) == first.eta
    followed = go.follow(state, 0.0)  # at no elapsed time: the command itself
    assert (followed.vx, followed.vy, followed.omega) == (first.vx, first.vy, first.omega)
    go.command(MotionTarget(-1.0, 0.0, 0.0), state)
    assert go._plans[0].x_axis.x1 == pytest.approx(1.0)  # the new move is 1 m long, in its own frame


def test_fastest_rotation_turns_at_once_and_still_arrives_facing_the_target() -> None:
    """``rotation="fastest"``: on a long move the turn runs at the angular limit from the first period (the
    default spreads it over the move) and ends long before the robot arrives; both end at the target angle."""
    from sslenv.robots import omnibot

    spec = omnibot()
    dt = 1 / 60
    target = MotionTarget(2.0, 0.0, math.pi / 2)
    with pytest.raises(ValueError, match="rotation"):
        Go2PointConfig(rotation="slowest")
    ends = {}
    for rotation in ("with_translation", "fastest"):
        go = Go2Point(spec, dt, Go2PointConfig(rotation=rotation))
        state = np.zeros(6)
        first = None
        turned_at = None
        for k in range(600):
            cmd = go(target, state)
            first = cmd.omega if first is None else first
            c, s = math.cos(state[2]), math.sin(state[2])
            state[3:5] = (c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy)
            state[5] = cmd.omega
            state[:3] += state[3:] * dt
            if turned_at is None and abs(wrap_angle(state[2] - target.theta)) < 0.02:
                turned_at = k * dt
        ends[rotation] = (first, turned_at, state.copy())
    (w_sync, t_sync, end_sync), (w_fast, t_fast, end_fast) = ends["with_translation"], ends["fastest"]
    assert w_fast == pytest.approx(spec.max_angular_accel * dt, rel=1e-6)
    assert 0 < w_sync < 0.5 * w_fast
    assert t_fast < 0.5 * t_sync
    for end in (end_sync, end_fast):
        assert math.hypot(end[0] - 2.0, end[1]) < 0.02 and abs(wrap_angle(end[2] - target.theta)) < 0.02


@pytest.mark.parametrize("make", [omnibot, diffbot])
def test_proportional_approach_holds_speed_to_gain_times_distance_and_still_arrives(make) -> None:
    """``approach_gain=k``: the commanded speed never exceeds ``k`` × the distance left, except while braking at
    the traction limit down to it (the time-optimal default is far above it near the end, braking late onto the
    spot), and the robot still ends on the target."""
    spec = make()
    dt = 1 / 60
    target = MotionTarget(1.0, 0.2, 0.0)
    with pytest.raises(ValueError, match="approach_gain"):
        Go2PointConfig(approach_gain=0.0)
    with pytest.raises(ValueError, match="approach_gain"):
        Go2PointConfig(approach_gain=float("nan"))
    worst = {}
    step = spec.max_accel * dt
    for gain in (None, 3.0):
        go = Go2Point(spec, dt, Go2PointConfig(approach_gain=gain))
        state = np.zeros(6)
        state[2] = math.atan2(0.2, 1.0)  # a diffbot facing its target
        ratio = 0.0
        for _ in range(900):
            cmd = go(target, state)
            dist = math.hypot(target.x - state[0], target.y - state[1])
            speed, commanded = math.hypot(state[3], state[4]), math.hypot(cmd.vx, cmd.vy)
            if dist > 0.02 and commanded >= speed - 0.99 * step:  # (braking as hard as it can is not counted)
                ratio = max(ratio, commanded / dist)
            c, s = math.cos(state[2]), math.sin(state[2])
            state[3:5] = (c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy)
            state[5] = cmd.omega
            state[:3] += state[3:] * dt
        worst[gain] = ratio
        assert math.hypot(state[0] - target.x, state[1] - target.y) < 0.02, (gain, state)
    assert worst[3.0] <= 3.0 + 1e-9
    assert worst[None] > 4.0  # the default brakes at the traction limit: far above 3 /s near the end


def test_proportional_approach_applies_to_follow_as_to_command() -> None:
    spec = omnibot()
    go = Go2Point(spec, 1 / 60, Go2PointConfig(approach_gain=3.0))
    state = (0.9, 0.0, 0.0, 1.5, 0.0, 0.0)  # 0.1 m short of the target, fast
    cmd = go(MotionTarget(1.0, 0.0, 0.0), state)
    followed = go.follow(state, 0.0)
    assert (followed.vx, followed.vy) == pytest.approx((cmd.vx, cmd.vy))
    assert math.hypot(cmd.vx, cmd.vy) < 1.5  # braking harder than time-optimal toward 0.3 m/s


def test_a_command_held_over_two_drive_periods_asks_only_what_the_drive_gets_without_slipping(envs) -> None:
    """One command per camera frame (two drive periods): planned over the frame, the change of velocity slips in
    both periods (the drive gets 0.7 of its limit); with ``drive_period`` it asks for 1 + 0.7 periods' worth
    and the robot gains speed about 1.2x faster (the physics: ``sslenv.physics.world``)."""
    env = envs["omni"]
    spec = omnibot()
    ctrl = 1 / 60
    with pytest.raises(ValueError, match="drive_period"):
        Go2PointConfig(drive_period=-1.0)
    reached = {}
    for drive in (None, ctrl):
        _clear_field(env, (-1.0, 0.0, 0.0))
        world = env.unwrapped.match.world
        go = Go2Point(spec, 2 * ctrl, Go2PointConfig(drive_period=drive))
        action = None
        for k in range(18):  # 0.3 s
            if k % 2 == 0:
                state = tuple(float(v) for v in world.robots[1])
                action = go(MotionTarget(1.0, 0.0, 0.0), state).to_action(spec)
            env.step({a: (action if a == "blue_1" else np.zeros(5)) for a in env.agents})
        reached[drive] = math.hypot(*world.robots[1][3:5])
    slipping = spec.slip_factor * spec.max_accel * 0.3
    assert reached[None] == pytest.approx(slipping, rel=0.03)  # slips all the way
    assert reached[ctrl] == pytest.approx((1 + spec.slip_factor) / 2 * spec.max_accel * 0.3, rel=0.03)
    assert reached[ctrl] > 1.15 * reached[None]
    # one command per drive period: nothing changes
    assert Go2Point(spec, ctrl, Go2PointConfig(drive_period=ctrl))._limits.step == spec.max_accel * ctrl
