"""The trapezoid (1D), its 2D synchronisation, the rotation profile and the time bounds (SPEC §8).

Invariants are checked on generated cases by sampling each profile densely: limits never exceeded, parts in
time order and back to back, the target state reached by integrating the parts (not by the hold state after
the end), the duration equal to the closed form; plus hand-computed time-optimal cases.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from playbook_agent.motion import (
    plan_1d,
    plan_2d,
    plan_rotation,
    pose_time_bound,
    rotation_time_bound,
    time_1d,
    translation_time_bound,
    wrap_angle,
)

SETTINGS = settings(max_examples=300, deadline=None, database=None)

positions = st.floats(-5.0, 5.0, allow_nan=False)
speeds = st.floats(-3.0, 3.0, allow_nan=False)
accels = st.floats(0.2, 10.0, allow_nan=False)
bounds = st.floats(0.2, 3.0, allow_nan=False)
fractions = st.floats(-1.0, 1.0, allow_nan=False)


def _samples(duration: float, n: int = 2001) -> np.ndarray:
    return np.linspace(0.0, duration, n)


def _end_state(profile) -> tuple[float, float]:
    """Position and velocity at the end, integrated through the parts (not the stored target)."""
    if not profile.segments:
        return profile.x0, profile.v0
    last = profile.segments[-1]
    return last.x_end, last.v_end


# ---------------------------------------------------------------------------------------------- 1D
@SETTINGS
@given(x0=positions, v0=speeds, x1=positions, v1f=fractions, a=accels, vm=bounds)
def test_1d_limits_order_final_state_and_closed_form(x0, v0, x1, v1f, a, vm):
    v1 = v1f * vm
    p = plan_1d(x0, v0, x1, v1, a, vm)
    # parts: back to back from 0, non-negative, in order, continuous in position and velocity
    t = 0.0
    x, v = x0, v0
    for seg in p.segments:
        assert seg.t_start == pytest.approx(t, abs=1e-12)
        assert seg.t_end >= seg.t_start >= 0.0
        assert seg.x_start == pytest.approx(x, abs=1e-9)
        assert seg.v_start == pytest.approx(v, abs=1e-9)
        assert abs(seg.acceleration) <= a * (1 + 1e-12)
        t, x, v = seg.t_end, seg.x_end, seg.v_end
    assert p.duration == pytest.approx(t, abs=1e-12)
    # the target state, reached by the parts themselves
    x_end, v_end = _end_state(p)
    assert x_end == pytest.approx(x1, abs=1e-6)
    assert v_end == pytest.approx(v1, abs=1e-6)
    assert p.duration == pytest.approx(time_1d(x0, v0, x1, v1, a, vm), abs=1e-9)
    # dense samples: acceleration and speed bounds
    ts = _samples(p.duration)
    assert np.all(np.abs(p.acceleration(ts)) <= a * (1 + 1e-12))
    speed_limit = max(vm, abs(v0))
    assert np.all(np.abs(p.velocity(ts)) <= speed_limit + 1e-9)
    if abs(v0) > vm:  # a start above the bound only ever slows down to it
        after = ts[ts >= (abs(v0) - vm) / a + 1e-9]
        assert np.all(np.abs(p.velocity(after)) <= vm + 1e-9)
    # the vectorised evaluation agrees with the scalar one
    for k in (0, 500, 1000, 2000):
        assert p.position(float(ts[k])) == pytest.approx(p.position(ts)[k], abs=1e-9)
        assert p.velocity(float(ts[k])) == pytest.approx(p.velocity(ts)[k], abs=1e-9)


@SETTINGS
@given(d=positions, v0=speeds, v1f=fractions, a=accels, vm=bounds)
def test_1d_fast_time_is_the_sum_of_the_phases_bit_for_bit(d, v0, v1f, a, vm):
    # the searches use `_time`, written out for speed; `_build` (the profile itself) uses `_phases`: they
    # must agree exactly, or Go2Point's split would be searched on a different profile than it builds
    from playbook_agent.motion.trapezoid import _phases, _time

    t_pre, _, t_ramp, _, t_coast, t_brake = _phases(d, v0, v1f * vm, a, vm)
    assert _time(d, v0, v1f * vm, a, vm) == t_pre + t_ramp + t_coast + t_brake


@SETTINGS
@given(d=st.floats(0.0, 10.0), a=accels, vm=bounds)
def test_1d_rest_to_rest_time_is_the_textbook_trapezoid(d, a, vm):
    expected = 2.0 * math.sqrt(d / a) if d <= vm * vm / a else d / vm + vm / a
    assert time_1d(0.0, 0.0, d, 0.0, a, vm) == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert time_1d(0.0, 0.0, -d, 0.0, a, vm) == pytest.approx(expected, rel=1e-9, abs=1e-9)


@SETTINGS
@given(x1=positions, v0f=fractions, a=accels, vm=bounds, more=st.floats(1.0, 3.0))
def test_1d_time_never_grows_with_more_capability(x1, v0f, a, vm, more):
    # the exact 2D split relies on this: an axis with a larger share is never slower. (Not for a start
    # above the speed bound: braking harder to the bound and then creeping at it can take longer.)
    v0 = v0f * vm
    assert time_1d(0.0, v0, x1, 0.0, a * more, vm) <= time_1d(0.0, v0, x1, 0.0, a, vm) + 1e-9
    assert time_1d(0.0, v0, x1, 0.0, a, vm * more) <= time_1d(0.0, v0, x1, 0.0, a, vm) + 1e-9


@pytest.mark.parametrize(
    ("x0", "v0", "x1", "v1", "a", "vm", "expected"),
    [
        (0.0, 0.0, 1.0, 0.0, 2.0, 10.0, 2.0 * math.sqrt(0.5)),  # triangle
        (0.0, 0.0, 4.0, 0.0, 2.0, 1.0, 0.5 + 4.0),  # trapezoid: ramps of 0.5 s, 3.5 m of coasting at 1 m/s
        (0.0, -1.0, 1.0, 0.0, 1.0, 10.0, 1.0 + 2.0 * math.sqrt(1.5)),  # moving away: brake 1 s, then 1.5 m
        (0.0, 2.0, 1.0, 0.0, 1.0, 10.0, 2.0 + 2.0),  # cannot stop in time: overshoot to 2 m and come back
        (0.0, 3.0, 10.0, 0.0, 1.0, 1.0, 2.0 + 5.5 + 1.0),  # above the bound: brake to 1 m/s first
        (0.0, 0.0, 0.5, 1.0, 1.0, 10.0, 1.0),  # target speed reached exactly at the target: one ramp
        (0.0, 0.0, 1.0, 1.0, 1.0, 10.0, 2.0 * math.sqrt(1.5) - 1.0),  # up to √1.5 m/s, down to 1 m/s
        (0.0, 1.0, 0.0, 0.0, 2.0, 5.0, 0.5 + 2.0 * math.sqrt(0.125)),  # at the target but moving
    ],
)
def test_1d_hand_computed_time_optimal_cases(x0, v0, x1, v1, a, vm, expected):
    p = plan_1d(x0, v0, x1, v1, a, vm)
    assert p.duration == pytest.approx(expected, rel=1e-9)
    assert _end_state(p)[0] == pytest.approx(x1, abs=1e-9)


def test_1d_brake_first_when_moving_away_then_come_back():
    p = plan_1d(0.0, -1.0, 1.0, 0.0, 1.0, 10.0)
    assert p.segments[0].acceleration > 0  # braking the backward motion is the first part
    assert min(p.position(_samples(p.duration))) == pytest.approx(-0.5, abs=1e-3)  # where it stopped
    overshoot = plan_1d(0.0, 2.0, 1.0, 0.0, 1.0, 10.0)
    assert overshoot.segments[0].acceleration < 0
    assert max(overshoot.position(_samples(overshoot.duration))) == pytest.approx(2.0, abs=1e-3)


def test_1d_holds_the_target_state_after_the_end():
    p = plan_1d(0.0, 0.0, 1.0, 0.5, 2.0, 1.0)
    assert p.position(p.duration + 2.0) == pytest.approx(1.0 + 0.5 * 2.0)
    assert p.velocity(p.duration + 2.0) == 0.5
    assert p.acceleration(p.duration + 2.0) == 0.0
    still = plan_1d(1.0, 0.0, 1.0, 0.0, 2.0, 1.0)
    assert still.duration == 0.0 and still.segments == ()


@pytest.mark.parametrize(
    "args",
    [
        (math.nan, 0.0, 1.0, 0.0, 1.0, 1.0),
        (0.0, math.inf, 1.0, 0.0, 1.0, 1.0),
        (0.0, 0.0, -math.inf, 0.0, 1.0, 1.0),
        (0.0, 0.0, 1.0, math.nan, 1.0, 1.0),
        (0.0, 0.0, 1.0, 0.0, 0.0, 1.0),
        (0.0, 0.0, 1.0, 0.0, -1.0, 1.0),
        (0.0, 0.0, 1.0, 0.0, math.nan, 1.0),
        (0.0, 0.0, 1.0, 0.0, 1.0, 0.0),
        (0.0, 0.0, 1.0, 0.0, 1.0, math.inf),
        (0.0, 0.0, 1.0, 2.0, 1.0, 1.0),  # target speed above the bound
    ],
)
def test_1d_bad_inputs_raise_value_error(args):
    with pytest.raises(ValueError):
        plan_1d(*args)
    with pytest.raises(ValueError):
        time_1d(*args)


# ---------------------------------------------------------------------------------------------- 2D
vectors = st.tuples(positions, positions)


@st.composite
def moves_2d(draw, lateral_target_velocity: bool = False):
    p0 = draw(vectors)
    p1 = draw(vectors)
    a = draw(st.floats(0.5, 6.0))
    vm = draw(st.floats(0.5, 3.0))
    speed = draw(st.floats(0.0, 1.0)) * vm
    heading = draw(st.floats(-math.pi, math.pi))
    v0 = (speed * math.cos(heading), speed * math.sin(heading))
    vt = draw(st.floats(0.0, 0.99)) * vm * draw(st.sampled_from([0.0, 1.0]))
    dx, dy = p1[0] - p0[0], p1[1] - p0[1]
    dist = math.hypot(dx, dy)
    if lateral_target_velocity:
        angle = draw(st.floats(-math.pi, math.pi))
        v1 = (vt * math.cos(angle), vt * math.sin(angle))
    else:  # Go2Point's use: the target speed along the direction of travel
        v1 = (vt * dx / dist, vt * dy / dist) if dist > 1e-9 else (0.0, 0.0)
    return p0, v0, p1, v1, a, vm


def _axes_start_within_their_share(profile) -> bool:
    """Whether each axis starts within its share of the speed bound (then |v| <= v_max throughout)."""
    return (abs(profile.x_axis.v0) <= profile.x_axis.v_max * (1 + 1e-12) or not profile.x_axis.segments) and (
        abs(profile.y_axis.v0) <= profile.y_axis.v_max * (1 + 1e-12) or not profile.y_axis.segments
    )


def _check_2d(profile, p0, v0, p1, v1, a, vm):
    ts = _samples(profile.duration)
    acc = profile.acceleration(ts)
    assert np.all(np.hypot(acc[:, 0], acc[:, 1]) <= a + 1e-9)
    vel = profile.velocity(ts)
    if _axes_start_within_their_share(profile):  # always so from rest (see sync_2d's docstring)
        assert np.all(np.hypot(vel[:, 0], vel[:, 1]) <= vm + 1e-9)
    # the parts of each axis reach the target state in the frame
    c, s = math.cos(profile.frame_angle), math.sin(profile.frame_angle)
    fx, fy = _end_state(profile.x_axis)[0], _end_state(profile.y_axis)[0]
    assert p0[0] + c * fx - s * fy == pytest.approx(p1[0], abs=1e-6)
    assert p0[1] + s * fx + c * fy == pytest.approx(p1[1], abs=1e-6)
    fvx, fvy = _end_state(profile.x_axis)[1], _end_state(profile.y_axis)[1]
    assert c * fvx - s * fvy == pytest.approx(v1[0], abs=1e-6)
    assert s * fvx + c * fvy == pytest.approx(v1[1], abs=1e-6)
    # in the world frame at the end: exact when ending at rest; with a target velocity the axis that
    # finished first kept moving, for at most the synchronisation tolerance
    if v1 == (0.0, 0.0) or profile.synchronised:
        slack = 1e-6 + math.hypot(*v1) * 1e-3
        end = profile.position(profile.duration)
        assert math.dist(end, p1) <= slack
    # scalar and vectorised evaluation agree
    k = len(ts) // 3
    assert profile.velocity(float(ts[k])) == pytest.approx(tuple(vel[k]), abs=1e-9)


@SETTINGS
@given(moves_2d())
def test_2d_exact_split_limits_synchronisation_and_final_state(case):
    p0, v0, p1, v1, a, vm = case
    profile = plan_2d(p0, v0, p1, v1, a, vm, method="exact")
    _check_2d(profile, p0, v0, p1, v1, a, vm)
    if v1 == (0.0, 0.0):
        # ending at rest, the axis times are continuous in the split: they always meet within 1 ms
        assert profile.synchronised
    if profile.synchronised and profile.x_axis.segments and profile.y_axis.segments:
        assert abs(profile.x_axis.duration - profile.y_axis.duration) <= 1e-3
    one_shot = plan_2d(p0, v0, p1, v1, a, vm, method="one_shot")
    _check_2d(one_shot, p0, v0, p1, v1, a, vm)
    # the exact split is within its tolerance of the best split, so never worse than the one-shot's
    assert profile.duration <= one_shot.duration + 1e-3


@SETTINGS
@given(moves_2d(lateral_target_velocity=True))
def test_2d_any_target_velocity_keeps_the_limits_and_reaches_the_state(case):
    p0, v0, p1, v1, a, vm = case
    for method in ("exact", "one_shot"):
        _check_2d(plan_2d(p0, v0, p1, v1, a, vm, method=method), p0, v0, p1, v1, a, vm)


def test_2d_rest_to_rest_is_the_straight_line_trapezoid():
    profile = plan_2d((0.0, 0.0), (0.0, 0.0), (3.0, 4.0), a_max=2.0, v_max=1.5)
    assert profile.duration == pytest.approx(time_1d(0.0, 0.0, 5.0, 0.0, 2.0, 1.5))
    assert profile.split_angle == 0.0
    assert profile.frame_angle == pytest.approx(math.atan2(4.0, 3.0))
    mid = profile.position(profile.duration / 2)
    assert mid[0] == pytest.approx(1.5) and mid[1] == pytest.approx(2.0)


def test_2d_lateral_velocity_is_cancelled_by_the_second_axis():
    profile = plan_2d((0.0, 0.0), (0.0, 1.0), (2.0, 0.0), a_max=3.0, v_max=2.0)
    assert 0.0 < profile.split_angle < math.pi / 2
    assert abs(profile.x_axis.duration - profile.y_axis.duration) <= 1e-3
    assert profile.y_axis.segments[0].acceleration < 0  # braking the start velocity across the line
    straight = plan_2d((0.0, 0.0), (0.0, 0.0), (2.0, 0.0), a_max=3.0, v_max=2.0)
    assert profile.duration > straight.duration


@pytest.mark.parametrize(
    "kwargs",
    [
        {"position": (math.nan, 0.0)},
        {"velocity": (0.0, math.inf)},
        {"target": (1.0, -math.inf)},
        {"target_velocity": (math.nan, 0.0)},
        {"target_velocity": (3.0, 0.0)},  # above v_max
        {"velocity": (0.0, 1.0), "target_velocity": (2.0, 0.0), "target": (1.0, 0.0)},  # at v_max: no share left
        {"a_max": 0.0},
        {"v_max": -1.0},
        {"a_max": math.nan},
        {"method": "newton"},
        {"tolerance": 0.0},
    ],
)
def test_2d_bad_inputs_raise_value_error(kwargs):
    args = {"position": (0.0, 0.0), "velocity": (0.0, 0.0), "target": (1.0, 1.0), "a_max": 2.0, "v_max": 2.0}
    with pytest.raises(ValueError):
        plan_2d(**{**args, **kwargs})


# ---------------------------------------------------------------------------------------------- rotation
@SETTINGS
@given(
    theta0=st.floats(-10.0, 10.0),
    omega0=st.floats(-8.0, 8.0),
    theta1=st.floats(-10.0, 10.0),
    duration=st.floats(0.0, 4.0),
    alpha=st.floats(1.0, 30.0),
    omega_max=st.floats(1.0, 10.0),
)
def test_rotation_finishes_with_the_translation_within_its_limits(theta0, omega0, theta1, duration, alpha, omega_max):
    rot = plan_rotation(theta0, omega0, theta1, duration, alpha, omega_max)
    fastest = rotation_time_bound(theta0, omega0, theta1, alpha, omega_max)
    if fastest <= 1e-12:
        assert rot.duration <= 1e-12  # nothing to do
    elif fastest < duration - 1e-4:
        assert rot.duration == pytest.approx(duration, abs=1e-3)  # stretched to finish together
        assert rot.a_max <= alpha
    else:
        assert rot.duration == pytest.approx(fastest, abs=1e-9)  # cannot: the time-optimal rotation
    ts = _samples(rot.duration)
    assert np.all(np.abs(rot.acceleration(ts)) <= alpha * (1 + 1e-12))
    angle, rate = _end_state(rot)
    assert abs(wrap_angle(angle - theta1)) <= 1e-6
    assert abs(rate) <= 1e-6


def test_rotation_uses_the_least_acceleration_and_the_shorter_way():
    rot = plan_rotation(0.0, 0.0, 1.0, 2.0, 18.0, 6.0)
    assert rot.duration == pytest.approx(2.0, abs=1e-3)
    assert rot.a_max == pytest.approx(4.0 * 1.0 / 2.0**2, rel=1e-2)  # rest to rest: 4Δ/T²
    back = plan_rotation(0.0, 0.0, 3.0 * math.pi / 2, 0.0, 18.0, 6.0)
    assert back.x1 == pytest.approx(-math.pi / 2)  # turning −90° rather than +270°
    with pytest.raises(ValueError):
        plan_rotation(0.0, 0.0, 1.0, -1.0, 18.0, 6.0)
    with pytest.raises(ValueError):
        plan_rotation(0.0, math.nan, 1.0, 1.0, 18.0, 6.0)
    with pytest.raises(ValueError):
        plan_rotation(0.0, 0.0, 1.0, 1.0, 0.0, 6.0)


# ---------------------------------------------------------------------------------------------- bounds
@SETTINGS
@given(moves_2d())
def test_translation_bound_is_below_every_feasible_plan(case):
    p0, v0, p1, _, a, vm = case
    bound = translation_time_bound(p0, v0, p1, a, vm)
    for method in ("exact", "one_shot"):
        # (the plan counts 1e-12 m from the target as there, which takes up to ~2e-6 s at a >= 0.5 m/s²)
        assert bound <= plan_2d(p0, v0, p1, (0.0, 0.0), a, vm, method=method).duration + 1e-5


@SETTINGS
@given(p0=vectors, p1=vectors, a=st.floats(0.5, 6.0), vm=st.floats(0.5, 3.0), along=st.floats(-1.0, 1.0))
def test_translation_bound_is_exact_from_rest_and_along_the_line(p0, p1, a, vm, along):
    dist = math.dist(p0, p1)
    assume(dist > 1e-6)
    assert translation_time_bound(p0, (0.0, 0.0), p1, a, vm) == pytest.approx(time_1d(0, 0, dist, 0, a, vm), rel=1e-9)
    u = ((p1[0] - p0[0]) / dist, (p1[1] - p0[1]) / dist)
    v0 = (along * vm * u[0], along * vm * u[1])
    exact = time_1d(0.0, along * vm, dist, 0.0, a, vm)
    assert translation_time_bound(p0, v0, p1, a, vm) == pytest.approx(exact, rel=1e-6)


def test_pose_bound_is_the_later_of_translation_and_rotation():
    move = translation_time_bound((0, 0), (0, 0), (0.1, 0), 3.5, 2.0)
    turn = rotation_time_bound(0.0, 0.0, math.pi, 18.0, 6.0)
    assert turn > move
    assert pose_time_bound((0, 0, 0), (0, 0, 0), (0.1, 0, math.pi), 3.5, 2.0, 18.0, 6.0) == pytest.approx(turn)
    with pytest.raises(ValueError):
        translation_time_bound((0, 0), (math.nan, 0), (1, 0), 3.5, 2.0)


def test_a_tiny_turn_is_stretched_to_a_long_translation_exactly():
    # found by hypothesis: a 4e-16 rad turn over ~2 s wants an acceleration of ~4e-16 rad/s², which a linear
    # bisection between 1e-37 and 1 rad/s² cannot resolve (it finished 1.2 ms early)
    rot = plan_rotation(0.0, 0.0, 3.602049813839167e-16, 1.96875, 1.0, 1.0)
    assert rot.duration == pytest.approx(1.96875, abs=1e-4)
