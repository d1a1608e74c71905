"""Tests for sslenv.physics.world (PhysicsWorld) and the wheel kinematics of sslenv.robots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sslenv.config import PhysicsConfig
from sslenv.field import get_field
from sslenv.physics.world import PhysicsWorld
from sslenv.robots import RobotSpec, diffbot, omnibot

DT = PhysicsConfig().dt
RB = PhysicsConfig().ball_radius


def make_world(
    field: str = "division_b", specs: list[RobotSpec] | None = None, config: PhysicsConfig | None = None
) -> PhysicsWorld:
    """A world with robot 0 under test (placed by the test) and a parked second robot far from everything."""
    specs = specs or [omnibot(), omnibot()]
    f = get_field(field)
    world = PhysicsWorld(f, specs, config or PhysicsConfig(), 1)
    for i in range(len(specs)):
        # park every robot in a corner row; tests move the ones they use
        world.place_robot(i, -f.half_length + 0.3 + 0.3 * i, -f.half_width + 0.2, 0.0)
    world.place_ball(f.half_length - 0.3, -f.half_width + 0.2)
    return world


def commands(world: PhysicsWorld, row: tuple[float, ...] | list[float], index: int = 0) -> np.ndarray:
    cmd = np.zeros((world.n_robots, 5))
    cmd[index, : len(row)] = row
    return cmd


def speed(world: PhysicsWorld, i: int = 0) -> float:
    return float(math.hypot(world.robots[i, 3], world.robots[i, 4]))


def front_point(world: PhysicsWorld, i: int = 0) -> np.ndarray:
    """Where the centre of a ball touching the robot's kicker would be."""
    x, y, th = world.robots[i, 0:3]
    d = world.specs[i].radius + RB
    return np.array([x + d * math.cos(th), y + d * math.sin(th)])


def ball_to_front(world: PhysicsWorld, i: int = 0) -> float:
    return float(np.hypot(*(world.ball[0:2] - front_point(world, i))))


# ----------------------------------------------------------------------------------------- drive model
def _drive(spec: RobotSpec, profile: list[tuple[float, float]], heading: float = 0.0) -> np.ndarray:
    """Drive robot 0 with a per-step robot-frame (vx, vy) profile; returns the world velocity after each step."""
    world = make_world(specs=[spec, omnibot()])
    world.place_robot(0, -3.5, -1.0, heading)
    rng = np.random.default_rng(0)
    out = []
    for vx, vy in profile:
        world.step(commands(world, (vx, vy)), rng)
        out.append(world.robots[0, 3:5].copy())
    return np.array(out)


def _time_to(velocities: np.ndarray, threshold: float) -> float:
    speeds = np.hypot(velocities[:, 0], velocities[:, 1])
    reached = np.flatnonzero(speeds >= threshold - 1e-9)
    assert reached.size, f"never reached {threshold} m/s (peak {speeds.max():.3f})"
    return (int(reached[0]) + 1) * DT


@pytest.mark.parametrize(
    "spec, direction",
    [
        pytest.param(omnibot(), (1.0, 0.0), id="omni-forward"),
        pytest.param(omnibot(), (math.sqrt(0.5), math.sqrt(0.5)), id="omni-diagonal"),
        pytest.param(diffbot(), (1.0, 0.0), id="diff-forward"),
    ],
)
def test_traction_limit_bounds_acceleration_and_slip_makes_overdriving_worse(
    spec: RobotSpec, direction: tuple[float, float]
) -> None:
    target = 2.0
    n = 120
    ux, uy = direction
    step_profile = [(target * ux, target * uy)] * n
    stepped = _drive(spec, step_profile)
    # per-step acceleration never exceeds the traction limit, from rest and all the way up
    prev = np.vstack([np.zeros((1, 2)), stepped[:-1]])
    accel = np.hypot(*(stepped - prev).T) / DT
    assert accel.max() <= spec.max_accel + 1e-6
    assert speed_at_end(stepped) == pytest.approx(target, abs=1e-6)  # it does get there

    # a controller that ramps within the limit is tracked closely
    ramp_accel = 0.98 * spec.max_accel
    ramp = [min(ramp_accel * (k + 1) * DT, target) for k in range(n)]
    ramped = _drive(spec, [(v * ux, v * uy) for v in ramp])
    tracking_error = np.abs(np.hypot(*ramped.T) - np.array(ramp))
    assert tracking_error.max() < 0.01
    # and gets to 1.5 m/s well before the over-limit step command, whose wheels slip
    t_ramp, t_step = _time_to(ramped, 1.5), _time_to(stepped, 1.5)
    assert t_ramp == pytest.approx(1.5 / ramp_accel, abs=2 * DT)
    assert t_step > t_ramp + 0.1
    # the slipping robot still accelerates (roughly at the slip fraction of the limit)
    assert t_step < 1.5 / (0.5 * spec.slip_factor * spec.max_accel)


def speed_at_end(velocities: np.ndarray) -> float:
    return float(np.hypot(*velocities[-1]))


def test_drive_velocity_is_in_the_commanded_world_direction() -> None:
    # robot-frame command (1, 0) for a robot facing +y drives it along +y
    vel = _drive(omnibot(), [(1.0, 0.0)] * 60, heading=math.pi / 2)
    assert vel[-1] == pytest.approx([0.0, 1.0], abs=1e-6)


@pytest.mark.parametrize("spec", [omnibot(), diffbot(), omnibot(max_speed=1.2)], ids=["omni", "diff", "omni-1.2"])
def test_speed_never_exceeds_max_speed(spec: RobotSpec) -> None:
    profiles = [[(5.0, 0.0)] * 150]
    if not spec.is_diff:
        profiles.append([(5.0 * math.sqrt(0.5), 5.0 * math.sqrt(0.5))] * 150)
    for profile in profiles:
        vel = _drive(spec, profile)
        speeds = np.hypot(*vel.T)
        assert speeds.max() <= spec.max_speed + 1e-9
        assert speeds[-1] >= spec.max_speed - 1e-6  # it is the bound, not something lower, that holds


# ----------------------------------------------------------------------------------------- ball rolling
@pytest.mark.parametrize("decel", [None, 0.5])
def test_rolled_ball_decelerates_at_the_rolling_deceleration(decel: float | None) -> None:
    config = PhysicsConfig() if decel is None else PhysicsConfig(ball_rolling_decel=decel)
    expected = config.ball_rolling_decel
    world = make_world(config=config)
    world.place_ball(-3.0, 0.5, 2.0, 0.0)
    rng = np.random.default_rng(0)
    t, v, x = [], [], []
    for _ in range(150):  # 2.5 s, the ball stays far from everything
        world.step(commands(world, ()), rng)
        t.append(world.time)
        v.append(math.hypot(world.ball[2], world.ball[3]))
        x.append(world.ball[0])
    t_arr, x_arr = np.array(t), np.array(x)
    slope = np.polyfit(t_arr, v, 1)[0]
    assert -slope == pytest.approx(expected, rel=0.02)
    # the motion agrees with the reported velocity: finite differences of the position decelerate too
    fd_slope = np.polyfit(t_arr[1:], np.diff(x_arr) / np.diff(t_arr), 1)[0]
    assert -fd_slope == pytest.approx(expected, rel=0.02)
    assert world.ball[1] == pytest.approx(0.5, abs=1e-9)  # straight line


def test_ball_comes_to_rest_and_stays() -> None:
    world = make_world()
    world.place_ball(-3.0, 0.5, 0.3, 0.0)
    rng = np.random.default_rng(0)
    for _ in range(120):
        world.step(commands(world, ()), rng)
    assert world.ball[2:4] == pytest.approx([0.0, 0.0], abs=1e-12)
    # v²/(2a) = 0.09/0.6 = 0.15 m
    assert world.ball[0] == pytest.approx(-3.0 + 0.3**2 / (2 * 0.3), abs=0.01)


# ----------------------------------------------------------------------------------------- kicker
def _kick(
    heading: float, kick_speed: float, seed: int, field: str = "cmdragons2002", config: PhysicsConfig | None = None
) -> tuple[PhysicsWorld, np.ndarray, float]:
    world = make_world(field, config=config)
    world.place_robot(0, 0.0, 0.0, heading)
    d = world.specs[0].radius + RB + 0.005
    world.place_ball(d * math.cos(heading), d * math.sin(heading))
    rng = np.random.default_rng(seed)
    world.step(commands(world, (0.0, 0.0, 0.0, kick_speed)), rng)
    v = world.ball[2:4].copy()
    # the ball really moves at that velocity during the next step
    p = world.ball[0:2].copy()
    world.step(commands(world, ()), rng)
    moved = float(np.hypot(*(world.ball[0:2] - p))) / DT
    return world, v, moved


@pytest.mark.parametrize("seed", range(8))
def test_kick_leaves_at_commanded_speed_along_heading(seed: int) -> None:
    heading = -math.pi + 2 * math.pi * (seed + 0.5) / 8
    world, v, moved = _kick(heading, 3.0, seed)
    assert world.kicks == 1
    assert world.last_touch == 0
    speed_ = float(np.hypot(*v))
    assert speed_ == pytest.approx(3.0, rel=0.05)
    assert moved == pytest.approx(speed_, rel=0.03)
    direction = math.atan2(v[1], v[0])
    assert abs(math.remainder(direction - heading, 2 * math.pi)) < 1e-3


def test_kick_speeds_vary_with_the_noise_but_average_the_command() -> None:
    speeds = [float(np.hypot(*_kick(0.3, 2.0, seed)[1])) for seed in range(40)]
    assert np.std(speeds) > 0.0
    assert np.mean(speeds) == pytest.approx(2.0, rel=0.015)
    assert np.std(speeds) / 2.0 == pytest.approx(PhysicsConfig().kick_speed_noise, rel=0.5)


@pytest.mark.parametrize(
    "field, config, cap",
    [
        ("cmdragons2002", None, 4.0),
        ("division_b", None, 6.5),
        ("cmdragons2002", PhysicsConfig(kick_max_speed=2.5), 2.5),
    ],
)
def test_kick_speed_is_capped_at_the_rule_maximum(field: str, config: PhysicsConfig | None, cap: float) -> None:
    for seed in range(5):
        _, v, _ = _kick(0.0, 10.0, seed, field, config)
        s = float(np.hypot(*v))
        assert 0.9 * cap <= s <= 1.1 * cap


def test_no_kick_when_ball_is_beside_or_behind_the_robot() -> None:
    for angle in (math.pi / 2, math.pi):
        world = make_world("cmdragons2002")
        world.place_robot(0, 0.0, 0.0, 0.0)
        d = world.specs[0].radius + RB + 0.005
        world.place_ball(d * math.cos(angle), d * math.sin(angle))
        world.step(commands(world, (0.0, 0.0, 0.0, 3.0)), np.random.default_rng(0))
        assert world.kicks == 0
        assert float(np.hypot(*world.ball[2:4])) < 0.1


# ----------------------------------------------------------------------------------------- dribbler
def _dribble_world(spec: RobotSpec | None = None) -> PhysicsWorld:
    world = make_world(specs=[spec or omnibot(), omnibot()])
    world.place_robot(0, 0.0, 0.0, 0.0)
    world.place_ball(world.specs[0].radius + RB + 0.005, 0.0)
    return world


def test_dribbler_keeps_ball_through_a_gentle_turn() -> None:
    world = _dribble_world()
    rng = np.random.default_rng(0)
    start = world.robots[0, 2]
    for k in range(120):  # 2 s at 1 rad/s, eased in at 6 rad/s² (0.7 m/s² at the dribbler)
        omega = min(6.0 * (k + 1) * DT, 1.0)
        world.step(commands(world, (0.0, 0.0, omega, 0.0, 1.0)), rng)
        assert world.holder == 0
        assert ball_to_front(world) < 0.03
    assert world.robots[0, 2] - start == pytest.approx(2.0, abs=0.1)  # it did turn ~2 rad


def test_dribbler_keeps_ball_while_driving_forward_gently() -> None:
    world = _dribble_world()
    rng = np.random.default_rng(0)
    ramp = [min(1.5 * (k + 1) * DT, 1.0) for k in range(90)]
    for v in ramp:
        world.step(commands(world, (v, 0.0, 0.0, 0.0, 1.0)), rng)
        assert world.holder == 0
        assert ball_to_front(world) < 0.03
    assert world.robots[0, 0] > 0.7


@pytest.mark.parametrize("manoeuvre", ["spin", "reverse"])
def test_dribbler_loses_ball_in_a_hard_manoeuvre(manoeuvre: str) -> None:
    world = _dribble_world()
    rng = np.random.default_rng(0)
    if manoeuvre == "reverse":
        # carry the ball forward gently up to 1 m/s first
        for k in range(60):
            world.step(commands(world, (min(1.5 * (k + 1) * DT, 1.0), 0.0, 0.0, 0.0, 1.0)), rng)
        hard = (-2.0, 0.0, 0.0, 0.0, 1.0)  # 3 m/s change: decelerates at > dribbler_max_accel
    else:
        for _ in range(5):
            world.step(commands(world, (0.0, 0.0, 0.3, 0.0, 1.0)), rng)
        hard = (0.0, 0.0, 6.0, 0.0, 1.0)  # ω²·r ≈ 4 m/s² at the dribbler
    assert world.holder == 0
    for _ in range(60):
        world.step(commands(world, hard), rng)
    assert world.holder == -1
    assert ball_to_front(world) > 0.05


def test_without_dribbler_turning_leaves_the_ball_behind() -> None:
    world = _dribble_world()
    rng = np.random.default_rng(0)
    ball_start = world.ball[0:2].copy()
    distances = []
    for _ in range(120):
        world.step(commands(world, (0.0, 0.0, 1.0, 0.0, 0.0)), rng)
        assert world.holder == -1
        distances.append(ball_to_front(world))
    assert distances[-1] > 0.15
    assert np.all(np.diff(distances[:60]) > 0)  # the front turns away from the ball
    assert float(np.hypot(*(world.ball[0:2] - ball_start))) < 0.01  # the ball itself stays put


def test_kick_releases_a_held_ball() -> None:
    world = _dribble_world()
    rng = np.random.default_rng(0)
    for _ in range(10):
        world.step(commands(world, (0.0, 0.0, 0.0, 0.0, 1.0)), rng)
    assert world.holder == 0
    world.step(commands(world, (0.0, 0.0, 0.0, 2.0, 1.0)), rng)
    assert world.holder == -1
    assert world.kicks == 1
    assert float(np.hypot(*world.ball[2:4])) == pytest.approx(2.0, rel=0.1)


# ----------------------------------------------------------------------------------------- diffbots
def test_diffbot_cannot_move_sideways_but_drives_forward() -> None:
    for heading in (0.0, 1.0):
        side = make_world(specs=[diffbot(), omnibot()])
        side.place_robot(0, 0.0, 0.0, heading)
        rng = np.random.default_rng(0)
        for _ in range(60):
            side.step(commands(side, (0.0, 1.0)), rng)
        assert float(np.hypot(*side.robots[0, 0:2])) < 0.01

        fwd = make_world(specs=[diffbot(), omnibot()])
        fwd.place_robot(0, 0.0, 0.0, heading)
        for _ in range(60):
            fwd.step(commands(fwd, (1.0, 0.0)), rng)
        dx, dy = fwd.robots[0, 0:2]
        assert math.hypot(dx, dy) > 0.5
        assert math.atan2(dy, dx) == pytest.approx(heading, abs=1e-6)

    # the same lateral command moves an omnibot
    omni = make_world()
    omni.place_robot(0, 0.0, 0.0, 0.0)
    for _ in range(60):
        omni.step(commands(omni, (0.0, 1.0)), rng)
    assert omni.robots[0, 1] > 0.5


# ----------------------------------------------------------------------------------------- kinematics
OMNI4 = omnibot(wheel_angles=tuple(math.radians(a) for a in (30.0, 150.0, 225.0, 315.0)))
SPECS = {"omni3": omnibot(), "omni4": OMNI4, "diff": diffbot()}
velocities = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
omegas = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(SPECS)), vx=velocities, vy=velocities, w=omegas)
def test_wheel_kinematics_round_trip(name: str, vx: float, vy: float, w: float) -> None:
    spec = SPECS[name]
    wheels = spec.wheel_speeds(vx, vy, w)
    assert wheels.shape == (spec.n_wheels,)
    body = spec.body_velocity(wheels)
    expected = [vx, 0.0 if spec.is_diff else vy, w]
    np.testing.assert_allclose(body, expected, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(["omni3", "diff"]),
    wheels=st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=3, max_size=3),
)
def test_wheel_kinematics_from_wheels_and_back(name: str, wheels: list[float]) -> None:
    # with as many wheels as (free) body velocities, every wheel vector is reachable
    spec = SPECS[name]
    w = np.array(wheels[: spec.n_wheels])
    vx, vy, omega = spec.body_velocity(w)
    np.testing.assert_allclose(spec.wheel_speeds(vx, vy, omega), w, atol=1e-9)


def test_wheel_speeds_have_the_documented_signs() -> None:
    # diff: forward drives both wheels forward; counter-clockwise turning drives the right wheel forward
    np.testing.assert_allclose(diffbot().wheel_speeds(1.0, 0.0, 0.0), [1.0, 1.0])
    left, right = diffbot().wheel_speeds(0.0, 0.0, 1.0)
    assert right > 0 > left and right == pytest.approx(-left)
    # omni: pure counter-clockwise rotation turns every wheel positively at omega × wheel distance
    spec = omnibot()
    np.testing.assert_allclose(spec.wheel_speeds(0.0, 0.0, 2.0), [2.0 * spec.wheel_distance] * 3)
    # a translation makes no net rotation
    assert spec.body_velocity(spec.wheel_speeds(1.0, -0.5, 0.0))[2] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name, n_wrong", [("omni3", 4), ("omni3", 2), ("omni4", 3), ("diff", 3), ("diff", 1)])
def test_body_velocity_with_wrong_wheel_count_raises(name: str, n_wrong: int) -> None:
    with pytest.raises(ValueError):
        SPECS[name].body_velocity(np.zeros(n_wrong))


# ----------------------------------------------------------------------------------------- walls
@pytest.mark.parametrize("ball_speed", [3.0, 6.5])
@pytest.mark.parametrize("field_name", ["cmdragons2002", "division_b"])
def test_ball_bounces_off_side_walls_without_tunnelling(field_name: str, ball_speed: float) -> None:
    field = get_field(field_name)
    wall = field.boundary_half_width  # the wall's surface: the touch line on a walled field
    # discrete contacts let the ball's centre end a control step at most one substep's travel into the wall
    allowance = ball_speed / (PhysicsConfig().control_hz * PhysicsConfig().substeps)
    rng = np.random.default_rng(0)
    for offset in np.linspace(0.0, 0.05, 6):  # different contact phases
        world = make_world(field_name)
        world.place_ball(0.3, offset, 0.2, ball_speed)
        ys, vys = [], []
        for _ in range(90):
            world.step(commands(world, ()), rng)
            ys.append(world.ball[1])
            vys.append(world.ball[3])
        ys_arr = np.array(ys)
        peak = int(np.argmax(ys_arr))
        assert ys_arr.max() <= wall + allowance
        assert ys_arr.max() > wall - RB - 0.03  # it did reach the wall
        after = slice(peak + 2, peak + 15)  # before it can reach the opposite wall
        assert np.all(np.array(vys[after]) < 0)  # it bounced back
        assert np.abs(ys_arr[after]).max() <= wall - RB + 1e-6  # into the field, not through the wall
        if field.walls:
            assert np.all(np.abs(ys_arr) <= field.half_width + allowance)
        else:
            assert ys_arr.max() > field.half_width + RB  # no wall on the touch line: the ball crosses it


def test_ball_bounces_off_wall_with_restitution() -> None:
    world = make_world("cmdragons2002")
    world.place_ball(0.3, 0.0, 0.0, 2.0)
    rng = np.random.default_rng(0)
    before = after = None
    for _ in range(60):
        vy = world.ball[3]
        world.step(commands(world, ()), rng)
        if vy > 0 and world.ball[3] < 0:
            before, after = vy, world.ball[3]
            break
    assert before is not None and after is not None
    assert -after / before == pytest.approx(PhysicsConfig().ball_wall_restitution, abs=0.08)


# ----------------------------------------------------------------------------------------- robot contacts
def _head_on(speed_: float) -> tuple[float, float]:
    world = make_world()
    world.place_robot(0, -0.5, 0.0, 0.0)
    world.place_robot(1, 0.5, 0.0, math.pi)
    cmd = np.zeros((2, 5))
    cmd[:, 0] = speed_
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(120):
        world.step(cmd, rng)
        gap = float(np.hypot(*(world.robots[0, 0:2] - world.robots[1, 0:2])))
        worst = max(worst, world.specs[0].radius + world.specs[1].radius - gap)
    return worst, float(world.robots[1, 0] - world.robots[0, 0])


@pytest.mark.parametrize("speed_", [0.5, 2.0])
def test_robots_driven_into_each_other_do_not_pass_through(speed_: float) -> None:
    worst, order = _head_on(speed_)
    assert order > 0  # still on their own sides
    assert worst < 0.09  # far less than a radius


@pytest.mark.parametrize("speed_", [0.5, 2.0])
def test_robots_driven_into_each_other_overlap_less_than_1cm(speed_: float) -> None:
    worst, _ = _head_on(speed_)
    assert worst <= 0.01
