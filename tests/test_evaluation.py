"""playbook_agent.evaluation: open angles, ball prediction, intercepts, passes, possession, regions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from playbook_agent.evaluation import (
    BALL_DECEL,
    BALL_RADIUS,
    ROBOT_RADIUS,
    Aim,
    Circle,
    Hysteresis,
    Possession,
    PossessionTracker,
    Rect,
    ball_position_at,
    ball_stop_point,
    ball_stop_time,
    ball_velocity_at,
    best_aim,
    best_point,
    intercept,
    open_angles,
    our_goal_threat,
    pass_evaluation,
    pass_kick_speed,
    pass_time,
    robot_time_to_point,
    shot_aim,
    threshold_with_hysteresis,
    time_to_travel,
)
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.config import PhysicsConfig
from sslenv.field import get_field
from sslenv.robots import RobotSpec
from sslenv.types import Team

FIELD = get_field("cmdragons2002")  # length 2.8, goal width 0.6
POST_A = (FIELD.half_length, -FIELD.goal_width / 2)
POST_B = (FIELD.half_length, FIELD.goal_width / 2)
R_EFF = ROBOT_RADIUS + BALL_RADIUS


def _robot(robot_id: int, x: float, y: float) -> RobotState:
    return RobotState(x, y, 0.0, 0.0, 0.0, 0.0, True, 0.0, robot_id)


def _world(ours, theirs, ball=(0.0, 0.0), time=0.0) -> WorldModel:
    return WorldModel(
        time,
        tuple(_robot(i, x, y) for i, (x, y) in enumerate(ours)),
        tuple(_robot(i, x, y) for i, (x, y) in enumerate(theirs)),
        BallState(ball[0], ball[1], 0.0, 0.0, True, 0.0),
        Team.BLUE,
        FIELD,
    )


def test_defaults_match_the_simulator():
    assert BALL_RADIUS == PhysicsConfig().ball_radius == 0.0215
    assert BALL_DECEL == PhysicsConfig().ball_rolling_decel == 0.3
    assert ROBOT_RADIUS == RobotSpec().radius


# ---------------------------------------------------------------- aim


def test_empty_goal_is_one_interval_of_the_full_angle_aimed_at_the_centre():
    origin = (0.5, 0.0)
    full = 2 * math.atan(0.3 / 0.9)
    intervals = open_angles(origin, POST_A, POST_B, [])
    assert len(intervals) == 1
    low, high = intervals[0]
    assert high - low == pytest.approx(full)
    assert low == pytest.approx(-full / 2) and high == pytest.approx(full / 2)
    aim = shot_aim([], origin, FIELD)
    assert aim.target == pytest.approx((FIELD.half_length, 0.0))
    assert aim.width == pytest.approx(full) and aim.total_angle == pytest.approx(full)
    assert aim.open_fraction == pytest.approx(1.0) and aim.is_open and not aim.kept_previous


def test_robot_in_front_of_the_goal_splits_it_and_the_aim_takes_the_wider_side():
    origin = (0.5, 0.0)
    robot = (1.2, 0.05)  # a little to +y of the centre line: the −y side is wider
    aim = shot_aim([robot], origin, FIELD)
    assert len(aim.intervals) == 2
    (lo1, hi1), (lo2, hi2) = aim.intervals
    assert lo1 < hi1 < lo2 < hi2
    assert hi1 - lo1 > hi2 - lo2
    assert aim.interval == pytest.approx(aim.intervals[0])
    assert aim.target[0] == pytest.approx(FIELD.half_length) and aim.target[1] < -0.1
    # the blocked cone is exactly 2·asin((robot + ball radius) / d) wide
    d = math.hypot(robot[0] - origin[0], robot[1] - origin[1])
    assert lo2 - hi1 == pytest.approx(2 * math.asin(R_EFF / d))
    # the aim direction bisects the chosen interval
    assert aim.angle == pytest.approx((lo1 + hi1) / 2)
    assert 0.0 < aim.open_fraction < 1.0


def test_ball_radius_narrows_the_opening():
    with_ball = best_aim((0.5, 0.0), POST_A, POST_B, [(1.2, 0.05)])
    bare = best_aim((0.5, 0.0), POST_A, POST_B, [(1.2, 0.05)], ball_radius=0.0)
    assert bare.width > with_ball.width + 0.01


def test_robots_behind_the_goal_line_or_the_shooter_do_not_block():
    origin = (0.5, 0.0)
    (full,) = open_angles(origin, POST_A, POST_B, [])
    for obstacles in ([(1.6, 0.0)], [(0.2, 0.0)], np.array([[1.6, 0.0], [0.2, 0.0]])):  # behind line, shooter
        (interval,) = open_angles(origin, POST_A, POST_B, obstacles)
        assert interval == pytest.approx(full)


def test_a_wall_of_robots_closes_the_goal():
    aim = shot_aim([(1.3, y) for y in (-0.2, 0.0, 0.2)], (0.5, 0.0), FIELD)
    assert not aim.is_open and aim.width == 0.0 and aim.intervals == () and aim.open_fraction == 0.0
    assert aim.target == pytest.approx((FIELD.half_length, 0.0))


def test_touching_robot_blocks_the_half_plane_facing_it():
    # a robot touching the ball from the goal side blocks the whole goal; from behind, nothing
    assert open_angles((0.5, 0.0), POST_A, POST_B, [(0.6, 0.0)]) == ()
    assert len(open_angles((0.5, 0.0), POST_A, POST_B, [(0.4, 0.0)])) == 1


def test_from_the_target_line_nothing_is_open():
    assert open_angles((1.4, 0.0), POST_A, POST_B, []) == ()
    aim = best_aim((1.4, 0.5), POST_A, POST_B, [])
    assert not aim.is_open and aim.total_angle == 0.0


def test_hysteresis_keeps_the_previous_gap_unless_the_new_one_is_much_wider():
    origin = (0.5, 0.0)
    # a robot slightly to −y makes the +y gap a little wider (about 0.5°)
    slight = [(1.2, -0.004)]
    first = shot_aim(slight, origin, FIELD)
    assert first.target[1] > 0
    lower_gap_aim = (FIELD.half_length, -0.2)
    kept = shot_aim(slight, origin, FIELD, previous=lower_gap_aim)
    assert kept.kept_previous and kept.target[1] < 0
    assert first.width - kept.width < math.radians(1.0)
    # a robot further off makes the difference several degrees: switch
    much = [(1.2, -0.05)]
    switched = shot_aim(much, origin, FIELD, previous=kept)
    assert not switched.kept_previous and switched.target[1] > 0
    # zero hysteresis never keeps the narrower gap
    assert shot_aim(slight, origin, FIELD, previous=lower_gap_aim, hysteresis=0.0).target[1] > 0


def test_world_model_helpers_exclude_the_shooter_and_see_our_goal():
    # our shooter stands beside the ball, on the line to the +y part of their goal
    world = _world(ours=[(0.5, 0.0), (-1.3, 0.0)], theirs=[(1.25, -0.1)], ball=(0.4, 0.0))
    with_shooter = shot_aim(world)
    without = shot_aim(world, exclude_ours={0})
    assert with_shooter.open_fraction < without.open_fraction
    assert without.target[1] > 0  # the opponent blocks the −y side
    threat = our_goal_threat(world, origin=(0.0, 0.0), exclude_ours={1})
    assert threat.target[0] == pytest.approx(-FIELD.half_length)
    assert threat.open_fraction == pytest.approx(1.0)
    covered = our_goal_threat(world, origin=(0.0, 0.0))  # the goalie covers the centre
    assert len(covered.intervals) == 2 and covered.open_fraction < 0.7
    # from a world model (its robots not checked again) the same aim as from the same centres given as points
    points = [(0.5, 0.0), (-1.3, 0.0), (1.25, -0.1)]
    assert shot_aim(world) == shot_aim(points, (0.4, 0.0), FIELD)
    assert covered == our_goal_threat(points, (0.0, 0.0), FIELD)


def test_aim_rejects_bad_input():
    with pytest.raises(ValueError, match="obstacle_radius"):
        open_angles((0, 0), POST_A, POST_B, [], -0.1)
    with pytest.raises(ValueError, match="origin"):
        open_angles((math.nan, 0), POST_A, POST_B, [])
    with pytest.raises(ValueError, match="obstacles_xy\\[1\\]"):
        open_angles((0, 0), POST_A, POST_B, [(1, 0), (math.inf, 0)])
    with pytest.raises(ValueError, match="must differ"):
        best_aim((0, 0), POST_A, POST_A, [])
    with pytest.raises(ValueError, match="hysteresis"):
        best_aim((0, 0), POST_A, POST_B, [], hysteresis=-1.0)
    with pytest.raises(ValueError, match="required"):
        shot_aim([(1.0, 0.0)])
    with pytest.raises(ValueError, match="shape"):
        open_angles((0, 0), POST_A, POST_B, np.zeros((2, 3)))


def _ray_blocked(origin, direction, obstacles, radius, normal, h) -> bool:
    ux, uy = math.cos(direction), math.sin(direction)
    for x, y in obstacles:
        cx, cy = x - origin[0], y - origin[1]
        if normal[0] * cx + normal[1] * cy - radius >= h:
            continue
        along = cx * ux + cy * uy
        dist = math.hypot(cx, cy) if along < 0 else abs(cx * uy - cy * ux)
        if dist <= radius:
            return True
    return False


coordinate = st.floats(-1.3, 1.3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    origin=st.tuples(st.floats(-1.3, 1.2), coordinate),
    obstacles=st.lists(st.tuples(coordinate, coordinate), max_size=6),
)
def test_open_intervals_are_exactly_the_unblocked_directions(origin, obstacles):
    # robots that contain the origin block a half-plane by convention; leave them out of this check
    obstacles = [p for p in obstacles if math.hypot(p[0] - origin[0], p[1] - origin[1]) > R_EFF + 1e-3]
    intervals = open_angles(origin, POST_A, POST_B, obstacles)
    ref = math.atan2(-origin[1], FIELD.half_length - origin[0])
    lo = math.atan2(POST_A[1] - origin[1], POST_A[0] - origin[0])
    hi = math.atan2(POST_B[1] - origin[1], POST_B[0] - origin[0])
    for low, high in intervals:
        assert low < high
        assert lo - 1e-9 <= low and high <= hi + 1e-9
    for (_, h1), (l2, _) in zip(intervals, intervals[1:]):
        assert h1 < l2
    h = FIELD.half_length - origin[0]
    for direction in np.linspace(lo, hi, 97)[1:-1]:
        inside = any(low + 1e-6 < direction < high - 1e-6 for low, high in intervals)
        outside = all(direction < low - 1e-6 or direction > high + 1e-6 for low, high in intervals)
        blocked = _ray_blocked(origin, direction, obstacles, R_EFF, (1.0, 0.0), h)
        if inside:
            assert not blocked
        elif outside:
            assert blocked
    assert abs(ref) < math.pi


# ---------------------------------------------------------------- ball


def test_ball_position_matches_numerical_integration_and_stops_at_the_stop_point():
    p, v = (0.1, -0.2), (1.2, 0.9)
    dt = 1e-4
    x, y = p
    vx, vy = v
    for step in range(1, 60001):  # 6 s: the ball (1.5 m/s) stops at 5 s
        speed = math.hypot(vx, vy)
        if speed > 0:
            k = max(0.0, speed - BALL_DECEL * dt) / speed
            nvx, nvy = vx * k, vy * k
            x += 0.5 * (vx + nvx) * dt
            y += 0.5 * (vy + nvy) * dt
            vx, vy = nvx, nvy
        if step % 5000 == 0:
            t = step * dt
            assert ball_position_at(p, v, t) == pytest.approx((x, y), abs=1e-6)
            assert ball_velocity_at(p, v, t) == pytest.approx((vx, vy), abs=1e-6)
    stop = ball_stop_point(p, v)
    assert stop == pytest.approx((x, y), abs=1e-6)
    assert ball_position_at(p, v, 100.0) == pytest.approx(stop)
    assert ball_stop_time(v) == pytest.approx(5.0)
    assert ball_velocity_at(p, v, 5.0) == pytest.approx((0.0, 0.0))


@settings(max_examples=100, deadline=None)
@given(
    speed=st.floats(0.05, 6.0),
    heading=st.floats(-math.pi, math.pi),
    fraction=st.floats(0.0, 0.999),
    decel=st.floats(0.05, 2.0),
)
def test_time_to_travel_inverts_the_rolling_model(speed, heading, fraction, decel):
    v = (speed * math.cos(heading), speed * math.sin(heading))
    stop_distance = speed * speed / (2 * decel)
    t = time_to_travel((0.0, 0.0), v, fraction * stop_distance, decel)
    assert 0.0 <= t <= speed / decel + 1e-12
    x, y = ball_position_at((0.0, 0.0), v, t, decel)
    assert math.hypot(x, y) == pytest.approx(fraction * stop_distance, abs=1e-9)
    assert time_to_travel((0.0, 0.0), v, stop_distance * 1.001 + 1e-9, decel) == math.inf


def test_pass_kick_speed_makes_the_ball_arrive_at_the_asked_speed():
    kick = pass_kick_speed(2.0, 1.0)
    assert kick == pytest.approx(math.sqrt(1.0 + 2 * 0.3 * 2.0))
    t = pass_time((0.0, 0.0), (2.0, 0.0), kick)
    assert math.hypot(*ball_velocity_at((0, 0), (kick, 0), t)) == pytest.approx(1.0)
    assert pass_kick_speed(2.0, 3.0, max_speed=2.5) == 2.5
    assert pass_time((0.0, 0.0), (2.0, 0.0), 1.0) == math.inf  # 1 m/s rolls 1.67 m


def test_ball_functions_reject_bad_input():
    with pytest.raises(ValueError, match="decel"):
        ball_position_at((0, 0), (1, 0), 1.0, decel=0.0)
    with pytest.raises(ValueError, match="decel"):
        ball_stop_point((0, 0), (1, 0), decel=-0.3)
    with pytest.raises(ValueError, match="t must be >= 0"):
        ball_position_at((0, 0), (1, 0), -1.0)
    with pytest.raises(ValueError, match="v must be a point"):
        time_to_travel((0, 0), (math.nan, 0), 1.0)
    with pytest.raises(ValueError, match="distance"):
        time_to_travel((0, 0), (1, 0), -1.0)
    with pytest.raises(ValueError, match="robot speed"):
        intercept((0, 0), (1, 0), (1, 1), -2.0)
    with pytest.raises(ValueError, match="reach"):
        intercept((0, 0), (1, 0), (1, 1), reach=-0.1)
    with pytest.raises(ValueError, match="arrive_speed"):
        pass_kick_speed(1.0, -1.0)


def _gap(ball_p, ball_v, robot_p, t, reach, decel=BALL_DECEL, speed=2.0, accel=3.0):
    x, y = ball_position_at(ball_p, ball_v, t, decel)
    d = max(0.0, math.hypot(x - robot_p[0], y - robot_p[1]) - reach)
    return robot_time_to_point((0, 0), (d, 0), speed, accel) - t  # <= 0: the robot is there in time


def _brute_force_intercept(ball_p, ball_v, robot_p, reach, horizon, dt=1e-4):
    for t in np.arange(0.0, horizon + dt, dt):
        if _gap(ball_p, ball_v, robot_p, float(t), reach) <= 0.0:
            return float(t)
    return math.inf


@settings(max_examples=40, deadline=None)
@given(
    ball=st.tuples(coordinate, coordinate),
    speed=st.floats(0.0, 5.0),
    heading=st.floats(-math.pi, math.pi),
    robot=st.tuples(coordinate, coordinate),
    reach=st.sampled_from([0.0, R_EFF]),
)
def test_intercept_matches_a_brute_force_time_sampled_reference(ball, speed, heading, robot, reach):
    v = (speed * math.cos(heading), speed * math.sin(heading))
    horizon = min(3.0, speed / BALL_DECEL)
    hit = intercept(ball, v, robot, reach=reach, max_time=3.0)
    brute = _brute_force_intercept(ball, v, robot, reach, horizon)
    if math.isfinite(brute):
        assert hit.reachable
        assert hit.time <= brute + 1e-3
        # the robot is (within the tolerance's distance) at the ball then, and never earlier
        x, y = hit.point
        assert (x, y) == pytest.approx(ball_position_at(ball, v, hit.time))
        assert _gap(ball, v, robot, hit.time, reach) <= 1e-9
        assert hit.time >= brute - 1e-4  # the first sampled contact is no later than 1e-4 s after the true one
    elif hit.reachable:
        # only at the stop point, after the ball stopped within the horizon
        assert hit.ball_speed == 0.0 and hit.time >= speed / BALL_DECEL - 1e-9


def test_intercept_catches_a_fast_ball_passing_close_by():
    # 4 m/s past a robot 0.05 m off the line: sampling every 0.1 s would miss the 30 ms window
    hit = intercept((0.0, 0.0), (4.0, 0.0), (1.0, 0.05), reach=R_EFF, max_time=1.0)
    assert hit.reachable and 0.2 < hit.time < 0.25
    assert 0.75 < hit.point[0] < 1.0 and hit.point[1] == 0.0


def test_intercept_with_a_time_function_agrees_with_the_default_model():
    robot = (1.0, 0.6)
    default = intercept((0.0, 0.0), (2.0, 0.3), robot)
    sampled = intercept((0.0, 0.0), (2.0, 0.3), None, lambda x, y: robot_time_to_point(robot, (x, y)))
    assert sampled.reachable and default.reachable
    assert sampled.time == pytest.approx(default.time, abs=2e-3)
    assert sampled.point == pytest.approx(default.point, abs=5e-3)


def test_intercept_at_rest_out_of_the_field_and_past_the_horizon():
    rest = intercept((0.5, 0.5), (0.0, 0.0), (0.5, -0.5))
    assert rest.reachable and rest.point == (0.5, 0.5)
    assert rest.time == pytest.approx(robot_time_to_point((0.5, -0.5), (0.5, 0.5)))
    # a ball leaving the field past a robot far away: no intercept in play
    out = intercept((1.0, 0.0), (3.0, 0.0), (-1.0, 1.0), field=FIELD)
    assert not out.reachable and out.time == math.inf
    assert out.point[0] == pytest.approx(FIELD.half_length)
    # the same ball without the field, for a slow robot: it gets the ball where it stops
    stopped = intercept((1.0, 0.0), (3.0, 0.0), (-1.0, 1.0), 0.3)
    assert stopped.reachable and stopped.ball_speed == 0.0
    assert stopped.point == pytest.approx(ball_stop_point((1.0, 0.0), (3.0, 0.0)))
    assert not intercept((1.0, 0.0), (3.0, 0.0), (-1.0, 1.0), max_time=0.5).reachable


# ---------------------------------------------------------------- passes


def test_pass_evaluation_open_blocked_and_intercepted():
    clear = pass_evaluation((0.0, 0.0), (1.0, 0.0), [(0.5, 1.5)], kick_speed=3.0)
    assert clear.score == pytest.approx(1.0) and not clear.interceptable and clear.clearance > 0.3
    assert clear.arrival_time == pytest.approx(pass_time((0, 0), (1, 0), 3.0))
    on_line = pass_evaluation((0.0, 0.0), (1.0, 0.0), [(0.5, 0.05)], kick_speed=3.0)
    assert on_line.score == 0.0 and on_line.interceptable and on_line.interceptor == 0
    assert on_line.opponent_time < on_line.arrival_time
    assert clear.opponent_time == math.inf
    assert on_line.open_score == 0.0
    # off the line but close enough to run into it before a slow pass arrives
    slow = pass_evaluation((0.0, 0.0), (1.0, 0.0), [(0.5, 0.5)], kick_speed=1.2)
    assert slow.open_score == pytest.approx(1.0) and slow.interceptable and slow.score == 0.0
    fast = pass_evaluation((0.0, 0.0), (1.0, 0.0), [(0.5, 0.3)], kick_speed=4.0)
    assert not fast.interceptable and 0.0 < fast.score < 1.0
    short = pass_evaluation((0.0, 0.0), (2.0, 0.0), [], kick_speed=0.5)
    assert short.arrival_time == math.inf and short.score == 0.0


@settings(max_examples=40, deadline=None)
@given(
    receiver=st.tuples(st.floats(0.3, 1.3), coordinate),
    opponents=st.lists(st.tuples(coordinate, coordinate), min_size=1, max_size=5),
    kick=st.floats(1.0, 4.0),
)
def test_pass_interceptable_agrees_with_intercept(receiver, opponents, kick):
    result = pass_evaluation((0.0, 0.0), receiver, opponents, kick_speed=kick)
    assert 0.0 <= result.score <= 1.0
    d = math.hypot(*receiver)
    v = (kick * receiver[0] / d, kick * receiver[1] / d)
    if not math.isfinite(result.arrival_time):
        return
    any_hit = any(
        (h := intercept((0.0, 0.0), v, o, reach=R_EFF, max_time=result.arrival_time)).reachable
        and h.time <= result.arrival_time
        for o in opponents
    )
    assert result.interceptable == any_hit
    assert result.interceptable == (result.opponent_time <= result.arrival_time)


# ---------------------------------------------------------------- possession


def _run(tracker, times, ours, theirs, ball=(0.0, 0.0)):
    return [tracker.update_from(t, ball, ours, theirs) for t in times]


def test_possession_becomes_ours_after_0_2_s_and_theirs_after_0_3_s():
    dt = 1 / 60
    tracker = PossessionTracker()
    states = _run(tracker, [i * dt for i in range(13)], [(0.15, 0.0)], [(1.0, 0.0)])
    assert states[:12] == [Possession.LOOSE] * 12  # up to 0.183 s
    assert states[12] is Possession.OURS  # 0.2 s
    # now they take it: ours until they have been alone 0.3 s
    t0 = 13 * dt
    states = _run(tracker, [t0 + i * dt for i in range(19)], [(1.0, 0.0)], [(0.1, 0.0)])
    assert states[:18] == [Possession.OURS] * 18
    assert states[18] is Possession.THEIRS
    assert tracker.changed_at == pytest.approx(t0 + 18 * dt)


def test_possession_clock_restarts_and_nobody_at_the_ball_is_loose():
    tracker = PossessionTracker()
    _run(tracker, [0.0, 0.1, 0.15], [(0.1, 0.0)], [])
    assert tracker.update_from(0.17, (0.0, 0.0), [(0.5, 0.0)], []) is Possession.LOOSE  # a break
    assert _run(tracker, [0.2, 0.3, 0.39], [(0.1, 0.0)], [])[-1] is Possession.LOOSE
    assert tracker.update_from(0.4, (0.0, 0.0), [(0.1, 0.0)], []) is Possession.OURS
    # nobody within 0.18 m: loose at once
    assert tracker.update_from(0.5, (0.0, 0.0), [(0.181, 0.0)], [(0.0, 0.5)]) is Possession.LOOSE


def test_contested_ball_keeps_the_last_value_unless_configured_loose():
    for keep, expected in ((True, Possession.OURS), (False, Possession.LOOSE)):
        tracker = PossessionTracker(keep_when_contested=keep)
        _run(tracker, [0.0, 0.1, 0.2], [(0.1, 0.0)], [(1.0, 0.0)])
        assert tracker.state is Possession.OURS
        assert _run(tracker, [0.3, 0.4, 0.9], [(0.1, 0.0)], [(-0.1, 0.0)])[-1] is expected


def test_possession_from_a_world_model_and_time_going_back():
    tracker = PossessionTracker()
    for t in (0.0, 0.1, 0.2, 0.3):
        state = tracker.update(_world([(2.0, 0.0)], [(0.3, 0.3), (0.0, 0.12)], ball=(0.0, 0.0), time=t))
    assert state is Possession.THEIRS and state.value == "theirs"
    assert tracker.update(_world([], [(0.0, 0.1)], time=0.0)) is Possession.LOOSE  # reset by time going back
    with pytest.raises(ValueError, match="at_ball_distance"):
        PossessionTracker(at_ball_distance=-0.18)
    with pytest.raises(ValueError, match="time"):
        tracker.update_from(math.nan, (0, 0), [], [])


def test_threshold_hysteresis_holds_within_the_band():
    assert threshold_with_hysteresis(0.05, 0.0, None) is True
    assert threshold_with_hysteresis(-0.05, 0.0, True) is True  # within 0.1 m below: still on
    assert threshold_with_hysteresis(-0.11, 0.0, True) is False
    assert threshold_with_hysteresis(-0.05, 0.0, False) is False  # off stays off until the threshold
    assert threshold_with_hysteresis(0.05, 0.0, True, greater=False) is True  # "lt" with the band above
    assert threshold_with_hysteresis(0.11, 0.0, True, greater=False) is False
    h = Hysteresis(-0.7)
    assert [h.update(x) for x in (-0.75, -0.69, -0.78, -0.81, -0.75)] == [False, True, True, False, False]
    with pytest.raises(ValueError, match="band"):
        threshold_with_hysteresis(0.0, 0.0, None, band=-0.1)
    with pytest.raises(ValueError, match="finite"):
        threshold_with_hysteresis(math.nan, 0.0, None)


# ---------------------------------------------------------------- regions


def test_region_samples_lie_inside_and_spread_over_the_area():
    rng = np.random.default_rng(3)
    circle = Circle((1.0, 0.4), 0.3)
    rect = Rect.from_line((0.0, 0.0), (1.0, 1.0), 0.2)
    corners = Rect.from_corners((0.5, -0.5), (-0.5, 0.1))
    for region, centre in ((circle, (1.0, 0.4)), (rect, (0.5, 0.5)), (corners, (0.0, -0.2))):
        pts = region.sample(rng, 2000)
        assert pts.shape == (2000, 2)
        assert all(region.contains(p) for p in pts.tolist())
        assert pts.mean(axis=0) == pytest.approx(centre, abs=0.02)
    # uniform by area: a quarter of a disc's samples fall within half its radius
    r = np.hypot(*(circle.sample(rng, 4000) - circle.center).T)
    assert np.mean(r < 0.15) == pytest.approx(0.25, abs=0.03)
    assert not rect.contains((1.0, 0.0)) and rect.contains((0.95, 0.95))
    assert rect.clamp((2.0, 2.0)) == pytest.approx((1.0, 1.0))
    assert rect.clamp((1.0, 0.0)) == pytest.approx((0.5 + 0.1 / math.sqrt(2), 0.5 - 0.1 / math.sqrt(2)))
    assert circle.clamp((3.0, 0.4)) == pytest.approx((1.3, 0.4))


def test_best_point_beats_the_mean_and_is_reproducible():
    region = Rect.from_corners((0.0, -1.0), (1.0, 1.0))

    def score(x, y):
        return -math.hypot(x - 0.8, y - 0.3)

    best = best_point(region, score, np.random.default_rng(7), n_samples=64)
    randoms = [score(*p) for p in region.sample(np.random.default_rng(8), 200).tolist()]
    assert best.score > np.mean(randoms) + 0.3
    assert best.score == pytest.approx(score(*best.point))
    assert best_point(region, score, np.random.default_rng(7), n_samples=64) == best
    vectorized = best_point(
        region, lambda p: -np.hypot(p[:, 0] - 0.8, p[:, 1] - 0.3), np.random.default_rng(7), 64, vectorized=True
    )
    assert vectorized.point == pytest.approx(best.point)


def test_best_point_hysteresis_keeps_a_nearly_as_good_previous_point():
    region = Circle((0.0, 0.0), 0.5)

    def score(x, y):
        return x  # best at the +x edge

    previous = (0.4, 0.0)
    kept = best_point(region, score, np.random.default_rng(1), 32, previous=previous, hysteresis=0.2)
    assert kept.kept_previous and kept.point == previous and kept.score == pytest.approx(0.4)
    moved = best_point(region, score, np.random.default_rng(1), 32, previous=(-0.4, 0.0), hysteresis=0.2)
    assert not moved.kept_previous and moved.point[0] > 0.3
    outside = best_point(region, score, np.random.default_rng(1), 32, previous=(2.0, 0.0), hysteresis=10.0)
    assert not outside.kept_previous and region.contains(outside.point)


def test_regions_reject_bad_input():
    with pytest.raises(ValueError, match="radius"):
        Circle((0.0, 0.0), -0.1)
    with pytest.raises(ValueError, match="center"):
        Circle((math.nan, 0.0), 0.1)
    with pytest.raises(ValueError, match="width"):
        Rect.from_line((0, 0), (1, 0), -0.2)
    with pytest.raises(ValueError, match="hysteresis"):
        best_point(Circle((0, 0), 1), lambda x, y: 0.0, np.random.default_rng(0), previous=(0, 0), hysteresis=-1)
    with pytest.raises(ValueError, match="nothing to score"):
        best_point(Circle((0, 0), 1), lambda x, y: 0.0, np.random.default_rng(0), n_samples=0)


def test_aim_is_a_frozen_value():
    aim = best_aim((0.0, 0.0), POST_A, POST_B)
    assert isinstance(aim, Aim)
    with pytest.raises(AttributeError):
        aim.width = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    "ball",
    [
        (-0.65, -0.63, -1.53, -3.03),  # off the touch-line wall, then the goal-line wall beside the goal
        (0.3, 0.5, 2.0, 2.5),  # into a corner: two bounces
        (0.0, 0.7, 0.0, 3.0),  # straight at the touch-line wall
    ],
)
def test_walled_ball_prediction_follows_the_simulated_bounces(ball):
    from playbook_agent.evaluation.ball import ball_position_walled
    from sslenv.ssl_soccer_v0 import SSLSoccerEnv

    env = SSLSoccerEnv(field="cmdragons2002", realism="ideal", n_robots=1)
    env.reset(
        seed=0,
        options={
            "robots": {"blue_0": (0.0, 0.0, 0.0), "yellow_0": (0.5, -0.2, 0.0)},
            "ball": ball,
            "command": "STOP",
        },
    )
    world = env.match.world
    p, v = tuple(world.ball[:2]), tuple(world.ball[2:4])
    # robots out of the ball's way: park them in the corners the paths do not reach
    world.place_robot(0, -1.2, 1.0, 0.0)
    world.place_robot(1, 1.2, -1.0, 0.0)
    dt = env.physics_config.dt
    zero = {a: np.zeros(5, dtype=np.float32) for a in env.agents}
    for step in range(1, 91):
        env.step(zero)
        if step % 15 == 0:
            t = step * dt
            walled = ball_position_walled(p, v, t, env.physics_config.ball_rolling_decel, env.field)
            straight = ball_position_at(p, v, t, env.physics_config.ball_rolling_decel)
            sim = tuple(world.ball[:2])
            assert math.hypot(walled[0] - sim[0], walled[1] - sim[1]) < 0.06, (t, walled, sim)
            assert abs(walled[0]) <= env.field.half_length and abs(walled[1]) <= env.field.half_width
    # the straight-line model leaves the field on these paths (the point of the walled one)
    assert abs(straight[0]) > env.field.half_length or abs(straight[1]) > env.field.half_width
    env.close()


def test_walled_ball_prediction_without_walls_is_the_straight_one():
    from playbook_agent.evaluation.ball import ball_position_walled
    from sslenv.field import FIELD_PRESETS

    field = FIELD_PRESETS["division_b"]
    assert ball_position_walled((0, 0), (3, 1), 2.0, 0.3, field) == ball_position_at((0, 0), (3, 1), 2.0, 0.3)
    assert ball_position_walled((0, 0), (3, 1), 2.0, 0.3, None) == ball_position_at((0, 0), (3, 1), 2.0, 0.3)
    # a ball into the goal mouth stops on the goal line
    walled = FIELD_PRESETS["cmdragons2002"]
    x, y = ball_position_walled((0.0, 0.0), (-3.0, 0.05), 2.0, 0.3, walled)
    assert x == pytest.approx(-walled.boundary_half_length + 0.0215) and abs(y) < walled.goal_width / 2
