"""Tests for sslenv.vision (VisionSystem, VisionFrame) and the realism presets as a Match delivers them."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from sslenv import ssl_soccer_v0
from sslenv.config import REALISM_PRESETS, PhysicsConfig, RealismConfig, RefereeConfig
from sslenv.field import FieldGeometry, get_field
from sslenv.match import Match
from sslenv.robots import team_specs
from sslenv.types import RefereeCommand
from sslenv.vision import VisionFrame, VisionSystem

DT = PhysicsConfig().dt
RB = PhysicsConfig().ball_radius
ROBOT_R = 0.09
ROBOT_H = 0.15


def vision(
    realism: RealismConfig, n: int = 4, field: str | FieldGeometry = "cmdragons2002", seed: int = 0
) -> VisionSystem:
    system = VisionSystem(get_field(field), realism, np.full(n, ROBOT_R), np.full(n, ROBOT_H), RB, DT)
    system.reset(np.random.default_rng(seed))
    return system


def static_robots(n: int = 4) -> np.ndarray:
    """(N, 6) robot states spread over the cmdragons field, at rest, headings away from ±π."""
    robots = np.zeros((n, 6))
    robots[:, 0] = np.linspace(-1.0, 1.0, n)
    robots[:, 1] = 0.6
    robots[:, 2] = np.linspace(-1.0, 1.0, n)
    return robots


STATIC_BALL = np.array([0.2, -0.5, 0.0, 0.0])


def capture_many(system: VisionSystem, robots: np.ndarray, ball: np.ndarray, n_frames: int) -> list[VisionFrame]:
    period = system.period if system.period is not None else DT
    frames = []
    for k in range(n_frames):
        frame = system.capture(k * period, robots, ball)
        assert frame is not None
        frames.append(frame)
    return frames


def make_match(
    realism: str | RealismConfig,
    n: int = 2,
    field: str = "cmdragons2002",
    robots: dict[int, tuple[float, float, float]] | None = None,
    ball: tuple[float, ...] = (0.3, -0.6),
    seed: int = 0,
) -> Match:
    r = REALISM_PRESETS[realism] if isinstance(realism, str) else realism
    f = get_field(field)
    match = Match(f, team_specs("omni", n), team_specs("omni", n), r, PhysicsConfig(), RefereeConfig())
    if robots is None:
        xs = np.linspace(-1.0, 1.0, 2 * n)
        robots = {i: (float(xs[i]), 0.7, 0.0) for i in range(2 * n)}
    match.reset(np.random.SeedSequence(seed), robots=robots, ball=ball, command=RefereeCommand.FORCE_START)
    return match


# ----------------------------------------------------------------------------------------- latency
def test_cmdragons_frames_show_the_truth_of_100ms_ago() -> None:
    realism = REALISM_PRESETS["cmdragons2002"]
    sigma = realism.position_noise_m
    match = make_match(
        "cmdragons2002",
        robots={0: (-1.2, 0.0, 0.0), 1: (-1.0, 0.8, 0.0), 2: (1.0, 0.8, 0.0), 3: (1.0, -0.8, 0.0)},
        ball=(0.0, -0.7),
    )
    history = {0: (match.world.robots[:, 0:3].copy(), match.world.ball[0:2].copy())}
    cmd = np.zeros((4, 5))
    cmd[0, 0] = 1.0  # robot 0 drives along +x at 1 m/s
    checked = 0
    for step in range(1, 100):
        match.step(cmd)
        history[step] = (match.world.robots[:, 0:3].copy(), match.world.ball[0:2].copy())
        now = match.time
        for frame in match.frames:
            assert frame.t_sent - frame.t_capture == pytest.approx(0.100, abs=DT)
            assert frame.t_capture <= now - 0.100 + 1e-9  # delivered only after the latency ...
            assert now - frame.t_sent < DT + 1e-9  # ... and no later than the step after it
            if step < 45 or not frame.robot_seen[0]:
                continue  # wait until robot 0 is at its constant speed
            truth_pose, truth_ball = history[round(frame.t_capture / DT)]
            detected = frame.robot_pose[0]
            assert np.all(np.abs(detected[0:2] - truth_pose[0, 0:2]) < 5 * sigma)
            assert abs(math.remainder(detected[2] - truth_pose[0, 2], 2 * math.pi)) < 5 * realism.orientation_noise_rad
            # not the current pose: at 1 m/s the robot moved 0.1 m since the capture
            assert match.world.robots[0, 0] - detected[0] == pytest.approx(0.100, abs=5 * sigma + 0.01)
            if frame.balls.shape[0]:
                assert np.all(np.abs(frame.balls[0] - truth_ball) < 5 * sigma)
            checked += 1
    assert checked >= 20
    assert match.world.robots[0, 3] == pytest.approx(1.0, abs=1e-6)


def test_jitter_delays_frames_but_never_below_the_latency() -> None:
    realism = REALISM_PRESETS["realistic"]
    frames = capture_many(vision(realism), static_robots(), STATIC_BALL, 2000)
    delays = np.array([f.t_sent - f.t_capture for f in frames])
    assert delays.min() >= realism.vision_latency_s - 1e-12
    # |N(0, σ)| has mean σ·√(2/π)
    extra = delays - realism.vision_latency_s
    assert extra.mean() == pytest.approx(realism.vision_jitter_s * math.sqrt(2 / math.pi), rel=0.1)


# ----------------------------------------------------------------------------------------- noise
@pytest.mark.parametrize("preset", ["cmdragons2002", "realistic"])
def test_noise_sigma_matches_preset(preset: str) -> None:
    realism = replace(REALISM_PRESETS[preset], ball_occlusion=False, false_ball_rate=0.0)
    robots = static_robots()
    frames = capture_many(vision(realism, seed=3), robots, STATIC_BALL, 4000)
    errors, angle_errors, ball_errors = [], [], []
    for f in frames:
        seen = f.robot_seen
        errors.append((f.robot_pose[seen, 0:2] - robots[seen, 0:2]).ravel())
        angle_errors.append(np.remainder(f.robot_pose[seen, 2] - robots[seen, 2] + math.pi, 2 * math.pi) - math.pi)
        if f.balls.shape[0]:
            ball_errors.append(f.balls[0] - STATIC_BALL[0:2])
    pos, ang, bal = np.concatenate(errors), np.concatenate(angle_errors), np.concatenate(ball_errors)
    assert pos.size > 20000
    assert np.std(pos) == pytest.approx(realism.position_noise_m, rel=0.2)
    assert np.std(ang) == pytest.approx(realism.orientation_noise_rad, rel=0.2)
    assert np.std(bal) == pytest.approx(realism.position_noise_m, rel=0.2)
    # unbiased
    assert abs(pos.mean()) < 4 * realism.position_noise_m / math.sqrt(pos.size)
    assert abs(ang.mean()) < 4 * realism.orientation_noise_rad / math.sqrt(ang.size)


def test_custom_noise_sigma_is_used() -> None:
    realism = RealismConfig(position_noise_m=0.01, orientation_noise_rad=0.05, robot_dropout=0.0, ball_dropout=0.0)
    robots = static_robots()
    frames = capture_many(vision(realism), robots, STATIC_BALL, 1000)
    pos = np.concatenate([(f.robot_pose[:, 0:2] - robots[:, 0:2]).ravel() for f in frames])
    assert np.std(pos) == pytest.approx(0.01, rel=0.1)


# ----------------------------------------------------------------------------------------- dropouts
@pytest.mark.parametrize("preset", ["cmdragons2002", "realistic"])
def test_dropouts_match_their_rate(preset: str) -> None:
    realism = replace(REALISM_PRESETS[preset], ball_occlusion=False, false_ball_rate=0.0)
    n_frames = 6000
    robots = static_robots()
    frames = capture_many(vision(realism, seed=11), robots, STATIC_BALL, n_frames)
    robot_missing = np.mean([~f.robot_seen for f in frames])
    ball_missing = np.mean([f.balls.shape[0] == 0 for f in frames])
    n_robot_samples = n_frames * robots.shape[0]
    for observed, p, n in (
        (robot_missing, realism.robot_dropout, n_robot_samples),
        (ball_missing, realism.ball_dropout, n_frames),
    ):
        se = math.sqrt(p * (1 - p) / n)
        assert abs(observed - p) < 4 * se, (observed, p)
    # robots drop out independently of each other
    all_seen = np.mean([f.robot_seen.all() for f in frames])
    p_all = (1 - realism.robot_dropout) ** robots.shape[0]
    assert abs(all_seen - p_all) < 4 * math.sqrt(p_all * (1 - p_all) / n_frames)


# ----------------------------------------------------------------------------------------- frame rate
@pytest.mark.parametrize("preset, rate", [("cmdragons2002", 30.0), ("realistic", 60.0)])
def test_frame_rate_when_stepped_at_60hz(preset: str, rate: float) -> None:
    match = make_match(preset)
    captures = []
    steps = 180
    for _ in range(steps):
        match.step(np.zeros((4, 5)))
        captures += [f.t_capture for f in match.frames]
    diffs = np.diff(captures)
    np.testing.assert_allclose(diffs, 1.0 / rate, atol=1e-9)
    # frames captured over the run: one at reset plus the rate × the simulated time
    assert match.vision.frame_number == pytest.approx(1 + rate * steps * DT, abs=1)
    numbers = [f.frame_number for f in match.frames]
    assert numbers == sorted(numbers)


# ----------------------------------------------------------------------------------------- ideal
def test_ideal_env_observation_equals_truth_observation() -> None:
    env_ideal = ssl_soccer_v0.parallel_env(realism="ideal")
    env_truth = ssl_soccer_v0.parallel_env(realism="ideal", observe="truth")
    obs_a, _ = env_ideal.reset(seed=5)
    obs_b, _ = env_truth.reset(seed=5)
    start = env_ideal.state()[: 6 * 10].reshape(10, 6).copy()
    rng = np.random.default_rng(1)
    agents = list(env_ideal.possible_agents)
    for step in range(200):
        assert set(obs_a) == set(obs_b)
        for agent in obs_a:
            assert np.array_equal(obs_a[agent], obs_b[agent]), (step, agent)
        if not env_ideal.agents:
            break
        actions = {a: rng.uniform(-1, 1, 5).astype(np.float32) for a in agents}
        obs_a, *_ = env_ideal.step(actions)
        obs_b, *_ = env_truth.step(actions)
        if step % 50 == 0 and obs_a:
            # and it is the truth: the decoded ball is where the world has it (blue sees the league frame)
            w = env_ideal.match.world
            ball = env_ideal.decode("blue_0", obs_a["blue_0"]).ball
            sign = -1.0 if env_ideal.match.referee.state.blue_on_positive_half else 1.0
            assert ball.visible and ball.age == pytest.approx(0.0, abs=1e-6)
            assert ball.x == pytest.approx(sign * w.ball[0], abs=1e-3)
            assert ball.y == pytest.approx(sign * w.ball[1], abs=1e-3)
    np.testing.assert_array_equal(env_ideal.state(), env_truth.state())
    # not a trivially static world: random actions moved the robots
    moved = np.hypot(*(env_ideal.state()[: 6 * 10].reshape(10, 6)[:, 0:2] - start[:, 0:2]).T)
    assert moved.max() > 0.1


def test_ideal_frames_are_exact_and_immediate() -> None:
    match = make_match("ideal")
    rng = np.random.default_rng(0)
    for _ in range(60):
        cmd = np.zeros((4, 5))
        cmd[:, 0:3] = rng.uniform(-1, 1, (4, 3))
        match.step(cmd)
        assert len(match.frames) == 1
        frame = match.frames[0]
        assert frame.t_capture == frame.t_sent == pytest.approx(match.time, abs=1e-12)
        assert frame.robot_seen.all()
        np.testing.assert_array_equal(frame.robot_pose[:, 0:2], match.world.robots[:, 0:2])
        np.testing.assert_allclose(
            np.remainder(frame.robot_pose[:, 2] - match.world.robots[:, 2] + math.pi, 2 * math.pi) - math.pi,
            0.0,
            atol=1e-12,
        )
        assert frame.balls.shape == (1, 2)
        np.testing.assert_array_equal(frame.balls[0], match.world.ball[0:2])


def test_non_ideal_presets_are_not_ideal() -> None:
    assert REALISM_PRESETS["ideal"].is_ideal
    assert not REALISM_PRESETS["cmdragons2002"].is_ideal
    assert not REALISM_PRESETS["realistic"].is_ideal


# ----------------------------------------------------------------------------------------- occlusion
@pytest.mark.parametrize("field_name", ["cmdragons2002", "division_b"])
@pytest.mark.parametrize("ball_xy", [(0.9, 0.7), (-1.0, -0.6)])
def test_robot_between_camera_and_ball_hides_it(field_name: str, ball_xy: tuple[float, float]) -> None:
    field = get_field(field_name)
    realism = replace(REALISM_PRESETS["realistic"], false_ball_rate=0.0)
    assert realism.ball_occlusion
    bx, by = ball_xy
    cams = field.camera_positions()
    # the camera that covers the ball: the one above its strip of the field
    cx, cy = min(cams, key=lambda c: abs(c[0] - bx))
    assert field.camera_height > ROBOT_H
    ux, uy = (cx - bx), (cy - by)
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    gap = ROBOT_R + RB + 0.005  # the robot touches the ball
    ball = np.array([bx, by, 0.0, 0.0])
    n_frames = 1500
    results = {}
    for side, sign in (("between", 1.0), ("behind", -1.0)):
        robots = np.zeros((2, 6))
        robots[0, 0:3] = (bx + sign * ux * gap, by + sign * uy * gap, 0.0)
        robots[1, 0:3] = (-bx, -by, 0.0)  # far away, in the open
        frames = capture_many(vision(realism, n=2, field=field_name, seed=4), robots, ball, n_frames)
        results[side] = np.mean([f.balls.shape[0] > 0 for f in frames])
    assert results["between"] == 0.0
    p = 1 - realism.ball_dropout
    assert abs(results["behind"] - p) < 4 * math.sqrt(p * (1 - p) / n_frames)


def test_occlusion_depends_on_the_camera_ray_not_just_on_distance() -> None:
    # a robot beside the ball (perpendicular to the camera ray) does not hide it
    field = get_field("cmdragons2002")
    realism = replace(REALISM_PRESETS["realistic"], ball_dropout=0.0, false_ball_rate=0.0)
    ((cx, cy),) = field.camera_positions()
    bx, by = 1.0, 0.0
    ball = np.array([bx, by, 0.0, 0.0])
    gap = ROBOT_R + RB + 0.005
    beside = np.array([[bx, by + gap, 0.0, 0, 0, 0], [-1.0, 0.8, 0.0, 0, 0, 0]])
    between = np.array([[bx - gap, by, 0.0, 0, 0, 0], [-1.0, 0.8, 0.0, 0, 0, 0]])
    assert cx < bx
    seen_beside = [f.balls.shape[0] for f in capture_many(vision(realism, n=2), beside, ball, 100)]
    seen_between = [f.balls.shape[0] for f in capture_many(vision(realism, n=2), between, ball, 100)]
    assert all(k == 1 for k in seen_beside)
    assert all(k == 0 for k in seen_between)


# ----------------------------------------------------------------------------------------- false balls
@pytest.mark.parametrize("ball_dropout", [0.0, 1.0])
def test_false_ball_detections_at_configured_rate(ball_dropout: float) -> None:
    rate = 0.2
    realism = RealismConfig(false_ball_rate=rate, ball_dropout=ball_dropout, robot_dropout=0.0)
    field = get_field("cmdragons2002")
    n_frames = 5000
    frames = capture_many(vision(realism, seed=8), static_robots(), STATIC_BALL, n_frames)
    true_seen = 1 if ball_dropout == 0.0 else 0
    false_counts = np.array([f.balls.shape[0] - true_seen for f in frames])
    assert set(np.unique(false_counts)) <= {0, 1}
    observed = false_counts.mean()
    assert abs(observed - rate) < 4 * math.sqrt(rate * (1 - rate) / n_frames)
    false_balls = np.array([f.balls[true_seen] for f in frames if f.balls.shape[0] > true_seen])
    assert np.all(np.abs(false_balls[:, 0]) <= field.half_length)
    assert np.all(np.abs(false_balls[:, 1]) <= field.half_width)
    # they are spread over the field, not copies of the real ball
    assert np.std(false_balls[:, 0]) > 0.5 and np.std(false_balls[:, 1]) > 0.4
    if true_seen:
        # the real ball comes first and is the more confident
        for f in frames:
            assert np.all(np.abs(f.balls[0] - STATIC_BALL[0:2]) < 5 * realism.position_noise_m)
            if f.balls.shape[0] == 2:
                assert f.ball_confidence[0] > f.ball_confidence[1]


def test_no_false_balls_when_rate_is_zero() -> None:
    realism = RealismConfig(false_ball_rate=0.0, ball_dropout=0.0)
    frames = capture_many(vision(realism), static_robots(), STATIC_BALL, 2000)
    assert all(f.balls.shape[0] == 1 for f in frames)


# ----------------------------------------------------------------------------------------- seeds
def _frames_of_run(seed: int, steps: int = 90) -> list[VisionFrame]:
    match = make_match("realistic", seed=seed)
    cmd = np.zeros((4, 5))
    cmd[:, 0] = 0.5
    cmd[:, 2] = 1.0
    frames = []
    for _ in range(steps):
        match.step(cmd)
        frames += match.frames
    return frames


def test_same_seed_same_frames_different_seed_different_noise() -> None:
    a, b, c = _frames_of_run(3), _frames_of_run(3), _frames_of_run(4)
    assert len(a) == len(b) > 50
    for fa, fb in zip(a, b, strict=True):
        assert fa.frame_number == fb.frame_number and fa.t_capture == fb.t_capture and fa.t_sent == fb.t_sent
        np.testing.assert_array_equal(fa.robot_pose, fb.robot_pose)
        np.testing.assert_array_equal(fa.robot_seen, fb.robot_seen)
        np.testing.assert_array_equal(fa.balls, fb.balls)
    by_number = {f.frame_number: f for f in c}
    common = [(fa, by_number[fa.frame_number]) for fa in a if fa.frame_number in by_number]
    assert len(common) > 50
    differing = sum(not np.array_equal(fa.robot_pose, fc.robot_pose) for fa, fc in common)
    assert differing == len(common)
    # yet both are noisy views of (nearly) the same world
    for fa, fc in common[:10]:
        assert np.abs(fa.robot_pose[:, 0:2] - fc.robot_pose[:, 0:2]).max() < 0.05


def test_reset_clears_the_latency_queue() -> None:
    match = make_match(
        "cmdragons2002", robots={0: (-1.0, 0.9, 0.0), 1: (-0.5, 0.9, 0.0), 2: (0.5, 0.9, 0.0), 3: (1.0, 0.9, 0.0)}
    )
    for _ in range(4):  # two frames are in flight
        match.step(np.zeros((4, 5)))
    match.reset(np.random.SeedSequence(1), command=RefereeCommand.FORCE_START)  # kickoff formation
    formation = match.world.robots[:, 0:2].copy()
    assert np.abs(formation[:, 1] - 0.9).min() > 0.1
    delivered = []
    for _ in range(6):  # 0.1 s: only the frame captured at the reset is due
        match.step(np.zeros((4, 5)))
        delivered += match.frames
    assert len(delivered) == 1
    assert delivered[0].frame_number == 1 and delivered[0].t_capture == 0.0
    seen = delivered[0].robot_seen
    assert np.abs(delivered[0].robot_pose[seen, 0:2] - formation[seen]).max() < 0.02
