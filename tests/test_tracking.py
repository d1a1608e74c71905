"""Tests for sslenv.tracking (Kalman filters, Tracker) and playbook_agent.world (team-frame world model)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from experiments.bench_tracker import SmoothRandomDriver, bench_tracker, run_tracking
from playbook_agent.world import WorldModelBuilder, to_team_frame
from sslenv.config import REALISM_PRESETS, PhysicsConfig, RealismConfig, RefereeConfig
from sslenv.field import get_field
from sslenv.match import Match
from sslenv.robots import team_specs
from sslenv.tracking import (
    GATE_CHI2_2DOF,
    AngleFilter,
    BallFilter,
    PlanarFilter,
    Tracker,
    TrackerConfig,
    noise_density,
    wrap_angle,
)
from sslenv.types import BallDetection, DetectionFrame, RefereeCommand, RobotCommand, RobotDetection, Team

FIELD = get_field("cmdragons2002")
PERIOD = 1.0 / 30.0


def frame(
    t: float,
    blue: tuple[RobotDetection, ...] = (),
    yellow: tuple[RobotDetection, ...] = (),
    balls: tuple[BallDetection, ...] = (),
    camera: int = 0,
    latency: float = 0.1,
) -> DetectionFrame:
    return DetectionFrame(int(round(t / PERIOD)), t, t + latency, camera, balls, blue, yellow)


def moving_robot_frames(
    n: int, rng: np.random.Generator, v: tuple[float, float] = (0.8, -0.4), noise: float = 0.002
) -> list[DetectionFrame]:
    """Blue robot 0 at constant velocity from (−0.5, 0.3), heading 0.2 rad, detected every frame."""
    frames = []
    for k in range(n):
        t = k * PERIOD
        x, y = -0.5 + v[0] * t, 0.3 + v[1] * t
        ex, ey, eth = rng.normal(0.0, noise, 3)
        frames.append(frame(t, blue=(RobotDetection(0, x + ex, y + ey, 0.2 + eth / 4),)))
    return frames


def truth_of_moving_robot(t: float, v: tuple[float, float] = (0.8, -0.4)) -> tuple[float, float]:
    return -0.5 + v[0] * t, 0.3 + v[1] * t


def make_match(realism: RealismConfig | str, seed: int, n: int = 5) -> Match:
    realism = REALISM_PRESETS[realism] if isinstance(realism, str) else realism
    referee = RefereeConfig(place_robots=False, enforce_stop=False, half_duration_s=10_000.0)
    match = Match(FIELD, team_specs("omni", n), team_specs("omni", n), realism, PhysicsConfig(), referee)
    match.reset(np.random.SeedSequence(seed), command=RefereeCommand.FORCE_START)
    return match


# ------------------------------------------------------------------------------------------ filters
def test_planar_filter_equals_the_textbook_4x4_kalman_filter():
    rng = np.random.default_rng(0)
    f = PlanarFilter(0.1, -0.2, 0.3, 0.0, position_variance=1e-3, velocity_variance=0.5)
    x = np.array([0.1, -0.2, 0.3, 0.0])
    p = np.diag([1e-3, 1e-3, 0.5, 0.5])
    q, r = 2.0, 4e-6
    h = np.hstack([np.eye(2), np.zeros((2, 2))])
    for _ in range(50):
        dt = float(rng.uniform(0.005, 0.05))
        a = rng.normal(0.0, 1.0, 2)
        f.predict(dt, q, float(a[0]), float(a[1]))
        big_f = np.block([[np.eye(2), dt * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
        big_b = np.vstack([0.5 * dt * dt * np.eye(2), dt * np.eye(2)])
        big_q = q * np.kron(np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]]), np.eye(2))
        x = big_f @ x + big_b @ a
        p = big_f @ p @ big_f.T + big_q
        z = x[0:2] + rng.normal(0.0, 0.002, 2)
        s = h @ p @ h.T + r * np.eye(2)
        assert f.mahalanobis2(float(z[0]), float(z[1]), r) == pytest.approx(
            float((z - x[:2]) @ np.linalg.solve(s, z - x[:2]))
        )
        f.update(float(z[0]), float(z[1]), r)
        k = p @ h.T @ np.linalg.inv(s)
        x = x + k @ (z - h @ x)
        p = (np.eye(4) - k @ h) @ p
    np.testing.assert_allclose([f.x, f.y, f.vx, f.vy], x, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose([f.p_pp, f.p_pv, f.p_vv], [p[0, 0], p[0, 2], p[2, 2]], rtol=1e-9, atol=1e-15)
    assert p[0, 1] == pytest.approx(0.0, abs=1e-15)  # the axes stay independent


def test_filter_converges_on_a_constant_velocity_target():
    rng = np.random.default_rng(1)
    f = PlanarFilter(0.0, 0.0, 0.0, 0.0, position_variance=1.0, velocity_variance=4.0)
    q = noise_density(0.02, PERIOD)  # a target that holds its velocity
    vx, vy = 1.2, -0.7
    sigmas = []
    for k in range(1, 121):
        t = k / 60.0
        f.predict(1 / 60.0, q)
        f.update(0.3 + vx * t + rng.normal(0, 0.002), -0.2 + vy * t + rng.normal(0, 0.002), 0.002**2)
        sigmas.append(f.position_sigma)
    t = 2.0
    assert math.hypot(f.x - (0.3 + vx * t), f.y - (-0.2 + vy * t)) < 0.004
    assert math.hypot(f.vx - vx, f.vy - vy) < 0.03
    assert sigmas[-1] < 0.0015  # below the measurement noise
    assert f.velocity_sigma < 0.03


def test_angle_filter_tracks_a_spinning_robot_through_the_wrap():
    rng = np.random.default_rng(2)
    a = AngleFilter(3.0, 0.0, 1e-4, 16.0)
    q = noise_density(0.1, PERIOD)
    w = 3.0
    for k in range(1, 90):
        a.predict(1 / 60.0, q)
        a.update(wrap_angle(3.0 + w * k / 60.0 + rng.normal(0, 0.009)), 0.009**2)
    assert a.omega == pytest.approx(w, abs=0.2)
    assert abs(wrap_angle(a.angle - (3.0 + w * 89 / 60.0))) < 0.02
    assert -math.pi <= a.angle < math.pi


def test_ball_filter_rolls_to_a_stop_and_never_reverses():
    b = BallFilter(0.0, 0.0, 1.0, 0.5, rolling_decel=0.3)
    speed = math.hypot(1.0, 0.5)
    for _ in range(600):
        b.predict(1 / 60.0, 0.0)
        assert b.vx >= 0.0 and b.vy >= 0.0
    assert b.vx == 0.0 and b.vy == 0.0
    assert math.hypot(b.x, b.y) == pytest.approx(speed**2 / (2 * 0.3), rel=1e-9)
    assert b.y / b.x == pytest.approx(0.5)  # along the velocity


def test_commanded_velocity_response_respects_the_traction_limit():
    f = PlanarFilter(0.0, 0.0)
    f.predict_toward_velocity(0.1, 0.0, 1.0, 0.0, max_accel=3.5)
    assert f.vx == pytest.approx(0.35) and f.x == pytest.approx(0.5 * 3.5 * 0.01)
    f = PlanarFilter(0.0, 0.0)
    f.predict_toward_velocity(1.0, 0.0, 1.0, 0.0, max_accel=3.5)
    assert f.vx == pytest.approx(1.0) and f.x == pytest.approx(1.0 - 1.0 / (2 * 3.5))
    # a first-order lag (τ = 50 ms) whose initial acceleration (20 m/s²) is within the bound
    lag = PlanarFilter(0.0, 0.0)
    lag.predict_toward_velocity(0.2, 0.0, 1.0, 0.0, max_accel=100.0, time_constant=0.05)
    assert lag.vx == pytest.approx(1.0 - math.exp(-4.0))
    assert lag.x == pytest.approx(0.2 - 0.05 * (1.0 - math.exp(-4.0)))
    # ... and one whose acceleration is capped first (2 m/s² bound: ramp until the lag asks for less)
    capped = PlanarFilter(0.0, 0.0)
    capped.predict_toward_velocity(0.4, 0.0, 1.0, 0.0, max_accel=2.0, time_constant=0.1)
    ramp = (1.0 - 0.2) / 2.0  # until the gap is a_max·τ = 0.2 m/s
    assert capped.vx == pytest.approx(1.0 - 0.2 * math.exp(-(0.4 - ramp) / 0.1))
    a = AngleFilter(0.0)
    a.predict_toward_rate(0.5, 0.0, 6.0, max_alpha=18.0)
    assert a.omega == pytest.approx(6.0) and a.theta == pytest.approx(6.0 * 0.5 - 36.0 / (2 * 18.0))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["predict", "toward", "update", "impulse", "cap"]),
            st.floats(0.0, 2.0),
            st.floats(-3.0, 3.0),
        ),
        max_size=40,
    )
)
def test_filter_covariances_stay_finite_and_positive_semidefinite(operations):
    f = PlanarFilter(0.0, 0.0, position_variance=1e-4, velocity_variance=1.0)
    a = AngleFilter(0.0)
    b = BallFilter(0.0, 0.0, 1.0, 0.0, rolling_decel=0.3)
    for name, dt, value in operations:
        for flt in (f, b):
            if name == "predict":
                flt.predict(dt, 0.25)
            elif name == "toward":
                flt.predict_toward_velocity(dt, 0.25, value, -value, 3.5, time_constant=0.05 * (value > 0))
            elif name == "update":
                flt.update(value, -value, 4e-6)
            elif name == "impulse":
                flt.add_velocity_impulse(4.0, min(dt, 0.1))
            else:
                flt.cap_covariance(25.0, 25.0)
        if name == "predict":
            a.predict(dt, 4.0)
        elif name == "toward":
            a.predict_toward_rate(dt, 4.0, value, 18.0)
        elif name == "update":
            a.update(value, 1e-4)
        else:
            a.cap_covariance(16.0, 400.0)
        for p_pp, p_pv, p_vv in ((f.p_pp, f.p_pv, f.p_vv), (b.p_pp, b.p_pv, b.p_vv), (a.p_aa, a.p_aw, a.p_ww)):
            assert all(math.isfinite(v) for v in (p_pp, p_pv, p_vv))
            assert p_pp >= 0.0 and p_vv >= 0.0
            assert p_pv * p_pv <= p_pp * p_vv * (1 + 1e-6) + 1e-18


def test_filters_reject_non_finite_measurements():
    f = PlanarFilter(0.0, 0.0)
    assert not f.update(math.nan, 0.0, 1e-6)
    assert not f.update(0.0, math.inf, 1e-6)
    a = AngleFilter(0.0)
    assert not a.update(math.nan, 1e-4)
    assert (f.x, f.y, a.theta) == (0.0, 0.0, 0.0)


# ------------------------------------------------------------------------------------------ tracker
def test_tracker_gating_rejects_a_detection_one_metre_off():
    rng = np.random.default_rng(3)
    tracker = Tracker(TrackerConfig())
    frames = moving_robot_frames(40, rng)
    tracker.update(frames[:30])
    t = frames[30].t_capture
    tx, ty = truth_of_moving_robot(t)
    tracker.update([frame(t, blue=(RobotDetection(0, tx + 1.0, ty, 0.2),))])
    r = tracker.state_at(t).robot(Team.BLUE, 0)
    assert math.hypot(r.x - tx, r.y - ty) < 0.01
    assert tracker.stats.rejected == 1
    tracker.update(frames[31:])
    t = frames[-1].t_capture
    r = tracker.state_at(t).robot(Team.BLUE, 0)
    assert math.hypot(r.x - truth_of_moving_robot(t)[0], r.y - truth_of_moving_robot(t)[1]) < 0.005
    assert tracker.stats.robot_resets == 0


def test_tracker_restarts_a_track_that_keeps_being_seen_elsewhere():
    tracker = Tracker(TrackerConfig(reset_after_rejections=3))
    tracker.update([frame(k * PERIOD, blue=(RobotDetection(0, 0.0, 0.0, 0.0),)) for k in range(10)])
    moved = [frame((10 + k) * PERIOD, blue=(RobotDetection(0, 1.0, -0.5, 1.0),)) for k in range(4)]
    tracker.update(moved)
    r = tracker.state_at(moved[-1].t_capture).robot(Team.BLUE, 0)
    assert (round(r.x, 3), round(r.y, 3)) == (1.0, -0.5)
    assert tracker.stats.robot_resets == 1


def test_dropout_is_bridged_and_a_robot_missing_for_seconds_ages_out():
    rng = np.random.default_rng(4)
    config = TrackerConfig()
    tracker = Tracker(config)
    frames = moving_robot_frames(40, rng)
    tracker.update(frames[:30])
    # a dropout of four frames: the prediction bridges it
    t_gap = 34 * PERIOD
    r = tracker.state_at(t_gap).robot(Team.BLUE, 0)
    tx, ty = truth_of_moving_robot(t_gap)
    held = truth_of_moving_robot(29 * PERIOD)  # what the last detection says
    assert math.hypot(r.x - tx, r.y - ty) < 0.02 < 0.2 * math.hypot(held[0] - tx, held[1] - ty)
    tracker.update(frames[34:])
    # then the robot is missing for 3 s while the cameras keep seeing another robot
    other = RobotDetection(1, 0.5, 0.5, 0.0)
    t_end = frames[-1].t_capture + 3.0
    empty = [frame(frames[-1].t_capture + k * PERIOD, blue=(other,)) for k in range(1, 91)]
    tracker.update(empty)
    r = tracker.state_at(t_end + 0.1).robot(Team.BLUE, 0)
    assert not r.visible
    assert r.time_since_seen == pytest.approx(3.0, abs=1e-6)
    values = (r.x, r.y, r.orientation, r.vx, r.vy, r.omega, r.position_sigma, r.orientation_sigma)
    assert all(math.isfinite(v) for v in values)
    assert r.position_sigma <= config.max_position_sigma_m
    assert abs(r.x) < 2.0 and abs(r.y) < 2.0  # held still past the extrapolation horizon, not flying away
    assert tracker.state_at(t_end).robot(Team.BLUE, 1).visible
    # it comes back somewhere else: the track restarts there and is visible again
    tracker.update([frame(t_end + PERIOD, blue=(other, RobotDetection(0, -1.0, -0.8, 2.0)))])
    r = tracker.state_at(t_end + PERIOD).robot(Team.BLUE, 0)
    assert r.visible and (round(r.x, 3), round(r.y, 3)) == (-1.0, -0.8)


def test_two_cameras_seeing_the_same_objects_make_one_track_each():
    tracker = Tracker(TrackerConfig())
    for k in range(30):
        t = k * PERIOD
        x = -0.2 + 0.5 * t
        cam0 = frame(t, blue=(RobotDetection(2, x + 0.001, 0.1, 0.0),), balls=(BallDetection(0.3, 0.0 + 0.001, 0.95),))
        cam1 = frame(t, blue=(RobotDetection(2, x - 0.001, 0.1, 0.0),), balls=(BallDetection(0.3, 0.0 - 0.001, 0.95),))
        tracker.update([cam1, cam0] if k % 2 else [cam0, cam1])
    state = tracker.state_at(29 * PERIOD)
    assert tracker.track_ids(Team.BLUE) == (2,)
    assert state.robot(Team.BLUE, 2).x == pytest.approx(-0.2 + 0.5 * 29 * PERIOD, abs=0.002)
    assert state.ball.y == pytest.approx(0.0, abs=0.0005)  # the average of both cameras
    assert tracker.stats.ball_replaced == 0 and tracker.stats.rejected == 0


def test_frames_out_of_order_within_a_call_give_the_same_estimate():
    rng = np.random.default_rng(5)
    frames = moving_robot_frames(60, rng)
    ordered, shuffled = Tracker(TrackerConfig()), Tracker(TrackerConfig())
    for k in range(0, 60, 3):
        batch = frames[k : k + 3]
        ordered.update(batch)
        shuffled.update([batch[2], batch[0], batch[1]])
    assert ordered.state_at(2.1) == shuffled.state_at(2.1)
    assert ordered.stats.stale == 0
    # the same frames delivered again are repeats, not new information
    shuffled.update(frames[-3:])
    assert shuffled.state_at(2.1) == ordered.state_at(2.1) and shuffled.stats.stale == 3


def test_a_frame_older_than_the_track_is_dropped():
    tracker = Tracker(TrackerConfig())
    tracker.update([frame(1.0, blue=(RobotDetection(0, 0.0, 0.0, 0.0),))])
    tracker.update([frame(0.9, blue=(RobotDetection(0, 0.5, 0.0, 0.0),), camera=1)])  # another camera, late
    assert tracker.stats.stale == 1
    assert tracker.state_at(1.0).robot(Team.BLUE, 0).x == 0.0


def test_nan_detections_are_rejected_not_absorbed():
    rng = np.random.default_rng(6)
    tracker = Tracker(TrackerConfig())
    frames = moving_robot_frames(30, rng)
    tracker.update(frames)
    before = tracker.state_at(1.2)
    bad = frame(
        30 * PERIOD,
        blue=(RobotDetection(0, math.nan, 0.0, 0.0), RobotDetection(0, 0.0, 0.0, math.inf)),
        yellow=(RobotDetection(4, math.nan, math.nan, math.nan),),
        balls=(BallDetection(math.nan, 0.2),),
    )
    tracker.update([bad])
    after = tracker.state_at(1.2)
    assert tracker.stats.invalid == 4
    assert replace(after.robot(Team.BLUE, 0), time_since_seen=0.0) == before.robot(Team.BLUE, 0)
    assert after.yellow == () and after.ball is None
    nan_time = DetectionFrame(99, math.nan, math.nan, 0, (), (RobotDetection(0, 0.0, 0.0, 0.0),), ())
    tracker.update([nan_time])
    assert replace(tracker.state_at(1.2).robot(Team.BLUE, 0), time_since_seen=0.0) == before.robot(Team.BLUE, 0)


def test_prediction_through_the_latency_integrates_the_sent_commands():
    config = TrackerConfig(command_delay_s=1 / 60, control_period_s=1 / 60)
    tracker = Tracker(config, our_team=Team.BLUE)
    heading = math.pi / 2
    tracker.update([frame(k * PERIOD, blue=(RobotDetection(0, 0.0, 0.0, heading),)) for k in range(10)])
    t0 = 9 * PERIOD
    # from t0 on, "forward at 1 m/s" (the robot faces +y) and no turning
    for k in range(12):
        tracker.add_commands(t0 + k / 60.0, [RobotCommand(0, vx=1.0)])
    t_query = t0 + 1 / 60 + 0.3
    r = tracker.state_at(t_query).robot(Team.BLUE, 0)
    ramp = 1.0 / config.robot_max_accel  # reaches 1 m/s after this long
    expected_y = (0.3 - ramp) * 1.0 + 0.5 * ramp * 1.0
    assert r.y == pytest.approx(expected_y, abs=1e-3)
    assert abs(r.x) < 1e-3 and r.vy == pytest.approx(1.0, abs=1e-6)
    # an opponent tracker without commands predicts it standing still
    assert Tracker(config).state_at(t_query).blue == ()


def test_ball_lost_next_to_a_robot_is_carried_with_it():
    tracker = Tracker(TrackerConfig())
    for k in range(40):
        t = k * PERIOD
        x = -0.5 + 0.5 * t
        balls = (BallDetection(x + 0.11, 0.0),) if k < 20 else ()
        tracker.update([frame(t, blue=(RobotDetection(1, x, 0.0, 0.0),), balls=balls)])
    t = 39 * PERIOD
    ball = tracker.state_at(t).ball
    assert ball.carrier == (Team.BLUE, 1)
    assert ball.x == pytest.approx(-0.5 + 0.5 * t + 0.11, abs=0.01)
    assert ball.vx == pytest.approx(0.5, abs=0.05)


def test_a_ball_put_back_elsewhere_is_reacquired_at_rest_not_taken_for_a_kick():
    tracker = Tracker(TrackerConfig(), field=FIELD)
    near_wall = (-1.33, 1.075)  # next to two walls: the kick-or-bounce model is available there
    far = (-0.17, 0.95)  # where the referee puts the ball back, 1.17 m away
    frames = [frame(k * PERIOD, balls=(BallDetection(*near_wall),)) for k in range(20)]
    frames += [frame((20 + k) * PERIOD, balls=(BallDetection(*far),)) for k in range(6)]
    for f in frames:
        tracker.update([f])
        ball = tracker.state_at(f.t_capture).ball
        assert math.hypot(ball.vx, ball.vy) < 0.5  # never a 10 m/s "kick"
    assert (ball.x, ball.y) == pytest.approx(far, abs=0.005)
    assert tracker.stats.ball_replaced == 1 and tracker.stats.ball_events == 0


def test_a_kick_next_to_a_robot_is_followed_at_once():
    tracker = Tracker(TrackerConfig(), field=FIELD)
    robot = (RobotDetection(3, 0.0, 0.0, 0.0),)
    for k in range(20):
        tracker.update([frame(k * PERIOD, blue=robot, balls=(BallDetection(0.11, 0.0),))])
    for k in range(20, 26):  # kicked at 3 m/s along +x just after the frame at k = 19
        x = 0.11 + 3.0 * (k - 19) * PERIOD
        tracker.update([frame(k * PERIOD, blue=robot, balls=(BallDetection(x, 0.0),))])
        ball = tracker.state_at(k * PERIOD).ball
        assert ball.x == pytest.approx(x, abs=0.005)
    assert ball.vx == pytest.approx(3.0, abs=0.3) and tracker.stats.ball_events >= 1
    assert tracker.stats.ball_replaced == 0


def test_false_ball_detections_do_not_capture_the_ball_track():
    realism = replace(REALISM_PRESETS["cmdragons2002"], false_ball_rate=0.3, ball_dropout=0.05)
    match = make_match(realism, seed=7, n=2)
    match.world.place_ball(-0.8, 0.3, 0.9, 0.35)
    tracker = Tracker(TrackerConfig.matching(realism, match.physics_config), field=FIELD)
    truth = {round(match.time, 6): (float(match.world.ball[0]), float(match.world.ball[1]))}
    errors, multi = [], 0
    idle = np.zeros((match.n_robots, 5))
    for _ in range(600):
        match.step(idle)
        truth[round(match.time, 6)] = (float(match.world.ball[0]), float(match.world.ball[1]))
        frames = [f.to_detection_frame(match.n_blue) for f in match.frames]
        multi += sum(len(f.balls) > 1 for f in frames)
        tracker.update(frames, now=match.time)
        if frames and tracker.state_at(tracker.vision_time).ball is not None:
            b = tracker.state_at(tracker.vision_time).ball
            tx, ty = truth[round(tracker.vision_time, 6)]
            errors.append(math.hypot(b.x - tx, b.y - ty))
    errors_a = np.array(errors[10:])
    assert multi > 50  # false balls were there
    assert np.mean(errors_a > 0.05) < 0.01
    assert np.median(errors_a) < 0.003


def test_latency_compensated_prediction_beats_the_raw_detection_threefold():
    result = run_tracking("cmdragons2002", seconds=15.0, seed=3)
    ours = result["groups"]["ours"]
    assert ours["raw_position_rmse_m"] >= 3.0 * ours["tracker_position_rmse_m"]
    for group in ("theirs", "ball"):
        g = result["groups"][group]
        assert g["tracker_position_rmse_m"] < g["raw_position_rmse_m"]
    assert result["latency_s"] == pytest.approx(0.1)


def tracked_predictions(realism: str, seed: int, driver_seed: int, steps: int = 240) -> list:
    """The tracker's prediction after each of ``steps`` control steps of randomly driven robots, our commands
    recorded."""
    match = make_match(realism, seed=seed)
    tracker = Tracker(TrackerConfig.matching(match.realism, match.physics_config), Team.BLUE, FIELD)
    driver = SmoothRandomDriver(match, np.random.default_rng(driver_seed))
    out = []
    for _ in range(steps):
        commands = driver.commands()
        tracker.add_commands(match.time, commands[: match.n_blue])
        match.step(commands)
        tracker.update([f.to_detection_frame(match.n_blue) for f in match.frames], now=match.time)
        out.append(tracker.predict())
    return out


def test_same_inputs_same_estimates():
    assert tracked_predictions("realistic", 11, 12) == tracked_predictions("realistic", 11, 12)


def test_config_validation_and_matching():
    with pytest.raises(ValueError, match="position_sigma_m"):
        TrackerConfig(position_sigma_m=-0.1)
    with pytest.raises(ValueError, match="noise_interval_s"):
        TrackerConfig(noise_interval_s=0.0)
    with pytest.raises(ValueError, match="ball_confirm_hits"):
        TrackerConfig(ball_confirm_hits=0)
    config = TrackerConfig.matching(REALISM_PRESETS["realistic"], PhysicsConfig(ball_rolling_decel=0.4))
    assert config.latency_s == 0.035 and config.ball_rolling_decel == 0.4
    assert config.command_delay_s == pytest.approx(1 / 60)
    assert TrackerConfig().latency_s == 0.100 and TrackerConfig().ball_rolling_decel == 0.245
    assert TrackerConfig().gate_chi2 == GATE_CHI2_2DOF
    with pytest.raises(ValueError, match="our_team"):
        Tracker().add_commands(0.0, [RobotCommand(0)])


# ------------------------------------------------------------------------------------------ world model
def test_team_frame_for_the_team_defending_positive_x():
    frames = []
    for k in range(20):
        t = k * PERIOD
        frames.append(
            frame(
                t,
                yellow=(RobotDetection(2, 1.0 + 0.3 * t, 0.5, 0.3),),
                blue=(RobotDetection(0, -0.4, -0.6, -2.0),),
                balls=(BallDetection(0.5, -0.2),),
            )
        )
    worlds = {}
    for flip in (True, False):
        builder = WorldModelBuilder(Team.YELLOW, FIELD, n_ours=5, n_theirs=5)
        world = None
        for f in frames:
            world = builder.update([f], None, time=f.t_sent, defends_positive_x=flip)
        worlds[flip] = world
    league, turned = worlds[False], worlds[True]
    assert turned.time == pytest.approx(frames[-1].t_sent + 0.1)
    a, b = league.our_robot(2), turned.our_robot(2)
    assert (b.x, b.y, b.vx, b.vy) == pytest.approx((-a.x, -a.y, -a.vx, -a.vy))
    assert b.theta == pytest.approx(wrap_angle(0.3 + math.pi), abs=1e-3) and b.omega == pytest.approx(a.omega)
    assert b.vx == pytest.approx(-0.3, abs=0.05) and b.x < -1.0
    assert turned.their_robot(0).theta == pytest.approx(wrap_angle(-2.0 + math.pi), abs=1e-3)
    assert (turned.ball.x, turned.ball.y) == pytest.approx((-0.5, 0.2), abs=1e-3)
    assert turned.to_league(b.x, b.y) == pytest.approx((a.x, a.y))
    assert to_team_frame(1.0, 2.0, True) == (-1.0, -2.0) and to_team_frame(1.0, 2.0, False) == (1.0, 2.0)
    assert [r.id for r in turned.ours] == [2] and [r.id for r in turned.theirs] == [0]


def test_world_model_builder_in_a_match_uses_our_commands():
    match = make_match("cmdragons2002", seed=5)
    physics = match.physics_config
    builder = WorldModelBuilder(
        Team.BLUE, FIELD, 5, 5, TrackerConfig.matching(match.realism, physics), match.blue_specs
    )
    driver = SmoothRandomDriver(match, np.random.default_rng(6))
    sent = None
    history: dict[float, np.ndarray] = {}
    predictions = []
    for _ in range(360):
        world = builder.update([f.to_detection_frame(5) for f in match.frames], sent, match.time, False)
        predictions.append(world)
        sent = driver.commands()
        match.step(sent)
        history[round(match.time, 6)] = match.world.robots.copy()
    errors = []
    for world in predictions[60:]:
        truth = history.get(round(world.time, 6))
        if truth is None:
            continue
        for r in world.ours:
            errors.append(math.hypot(r.x - truth[r.id, 0], r.y - truth[r.id, 1]))
    assert len(errors) > 1000
    assert math.sqrt(np.mean(np.square(errors))) < 0.04
    assert all(len(w.ours) == 5 and len(w.theirs) == 5 for w in predictions[10:])
    never = WorldModelBuilder(Team.BLUE, FIELD, 5, 5).update([], None, 0.0, False)
    assert not never.ball.visible and never.ours == () and math.isinf(never.ball.age)


# ------------------------------------------------------------------------------------------ benchmark
def test_bench_tracker_reports_checks():
    result = bench_tracker(seconds=2.0, seed=1)
    json.dumps(result)
    assert result["checks"]
    for c in result["checks"]:
        assert set(c) == {"name", "value", "unit", "target", "met"}
        assert c["target"].split(" ")[0] in (">=", "<=")
    assert {"cmdragons2002", "realistic"} <= set(result["results"])
