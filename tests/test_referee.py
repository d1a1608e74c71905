"""Tests for sslenv.referee (the automatic referee) through Match scenarios: goals and kickoffs, ball out →
free kick, no-progress restarts, halves, and the STOP / HALT motion rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslenv.config import REALISM_PRESETS, PhysicsConfig, RefereeConfig
from sslenv.field import FieldGeometry, get_field
from sslenv.match import Match
from sslenv.robots import team_specs
from sslenv.types import RefereeCommand, Stage, Team

DT = PhysicsConfig().dt
RB = PhysicsConfig().ball_radius
R = 0.09
C = RefereeCommand


def make_match(field: str = "cmdragons2002", n: int | None = None, **referee: object) -> Match:
    f = get_field(field)
    n = f.robots_per_team if n is None else n
    return Match(
        f,
        team_specs("omni", n),
        team_specs("omni", n),
        REALISM_PRESETS["ideal"],
        PhysicsConfig(),
        RefereeConfig(**referee),
    )  # type: ignore[arg-type]


def idle(match: Match) -> np.ndarray:
    return np.zeros((match.n_robots, 5))


def run_until(match: Match, predicate, max_steps: int, cmd: np.ndarray | None = None) -> list[str]:
    """Step with ``cmd`` (default: everyone still) until ``predicate(match, events)``; returns all events."""
    seen: list[str] = []
    for _ in range(max_steps):
        events = match.step(idle(match) if cmd is None else cmd)
        seen += events
        if predicate(match, events):
            return seen
    raise AssertionError(
        f"condition not reached in {max_steps} steps; events {seen}, command {match.referee.state.command!r}"
    )


def command_is(command: RefereeCommand):
    return lambda m, _e: m.referee.state.command is command


def team_of(match: Match, i: int) -> Team:
    return Team.BLUE if i < match.n_blue else Team.YELLOW


def own_half_sign(match: Match, team: Team) -> float:
    """−1 when ``team`` defends −x now, +1 when it defends +x."""
    return 1.0 if match.referee.state.defends_positive_x(team) else -1.0


def assert_kickoff_formation(match: Match, kicking: Team) -> None:
    w, f = match.world, match.field
    assert w.ball == pytest.approx([0.0, 0.0, 0.0, 0.0], abs=1e-9)
    assert match.referee.state.designated_position == pytest.approx((0.0, 0.0))
    kicker_candidates = [i for i in range(match.n_robots) if team_of(match, i) is kicking]
    kicker = min(kicker_candidates, key=lambda i: math.hypot(*w.robots[i, 0:2]))
    for i in range(match.n_robots):
        x, y = w.robots[i, 0:2]
        sign = own_half_sign(match, team_of(match, i))
        assert sign * x > 0, f"robot {i} at x={x:.3f} is not in its own half"
        assert abs(x) <= f.half_length and abs(y) <= f.half_width
        if i != kicker:
            assert math.hypot(x, y) >= f.center_circle_radius + R - 1e-9, f"robot {i} is in the centre circle"
    # the kicker stands at the ball, facing it
    kx, ky, kth = w.robots[kicker, 0:3]
    assert math.hypot(kx, ky) < f.center_circle_radius
    assert math.cos(kth) * -kx + math.sin(kth) * -ky > 0


def distance_to_defense_areas(field: FieldGeometry, x: float, y: float) -> float:
    best = math.inf
    for sign in (-1.0, 1.0):
        x0, x1 = sorted((sign * (field.half_length - field.defense_depth), sign * field.half_length))
        dx = max(x0 - x, 0.0, x - x1)
        dy = max(abs(y) - field.defense_width / 2, 0.0)
        best = min(best, math.hypot(dx, dy))
    return best


# ----------------------------------------------------------------------------------------- goals
@pytest.mark.parametrize(
    "goal_x, blue_on_positive_half, scorer",
    [
        (+1.0, False, Team.BLUE),  # +x is yellow's goal in the first half
        (-1.0, False, Team.YELLOW),
        (+1.0, True, Team.YELLOW),  # sides given the other way round at reset
    ],
)
def test_goal_scores_for_the_right_team_then_stop_then_kickoff_for_the_conceding_team(
    goal_x: float, blue_on_positive_half: bool, scorer: Team
) -> None:
    match = make_match(stop_after_goal_s=0.5, prepare_kickoff_s=0.5)
    n_blue = match.n_blue
    conceding = scorer.opponent
    goalie = 0 if conceding is Team.BLUE else n_blue
    match.reset(
        np.random.SeedSequence(0),
        command=C.FORCE_START,
        blue_on_positive_half=blue_on_positive_half,
        robots={goalie: (goal_x * 1.0, 0.9, 0.0)},  # the goalie steps aside
        ball=(goal_x * 0.9, 0.1, goal_x * 3.0, 0.0),
    )
    events = run_until(match, lambda m, e: bool(e), 60)
    t_goal = match.time
    assert events == [f"goal_{scorer.value}"]
    s = match.referee.state
    assert (s.score_blue, s.score_yellow) == ((1, 0) if scorer is Team.BLUE else (0, 1))
    assert s.command is C.STOP
    assert s.last_event == f"goal_{scorer.value}"
    assert not s.ball_in_play
    # the ball is in the goal it entered
    assert goal_x * match.world.ball[0] > match.field.half_length

    events = run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 120)
    assert match.time - t_goal == pytest.approx(0.5, abs=DT + 1e-9)
    assert "goal_blue" not in events and "goal_yellow" not in events  # counted once
    s = match.referee.state
    assert s.command is C.for_team("PREPARE_KICKOFF", conceding)
    assert (s.score_blue, s.score_yellow) == ((1, 0) if scorer is Team.BLUE else (0, 1))
    assert_kickoff_formation(match, conceding)

    run_until(match, command_is(C.NORMAL_START), 60)
    assert (match.referee.state.score_blue + match.referee.state.score_yellow) == 1


def test_goal_after_half_time_counts_for_the_other_team() -> None:
    match = make_match(half_duration_s=2.0, stop_after_goal_s=0.3, prepare_kickoff_s=0.3)
    match.reset(np.random.SeedSequence(0))
    assert match.referee.state.command is C.PREPARE_KICKOFF_BLUE
    assert not match.referee.state.blue_on_positive_half
    events = run_until(match, lambda m, e: "half_time" in e, 200)
    assert match.time == pytest.approx(2.0, abs=DT + 1e-9)
    assert "second_half" in events
    s = match.referee.state
    assert s.stage is Stage.NORMAL_SECOND_HALF
    assert s.blue_on_positive_half  # ends changed
    assert s.command is C.PREPARE_KICKOFF_YELLOW  # the other team kicks off the second half
    assert_kickoff_formation(match, Team.YELLOW)
    run_until(match, command_is(C.NORMAL_START), 60)

    # the +x goal is now blue's own: a ball into it scores for yellow
    w = match.world
    w.place_robot(0, 1.0, 0.9, 0.0)  # blue's goalie, now at +x, steps aside
    w.place_ball(0.9, 0.1, 3.0, 0.0)
    events = run_until(match, lambda m, e: any(ev.startswith("goal") for ev in e), 60)
    assert "goal_yellow" in events
    s = match.referee.state
    assert (s.score_blue, s.score_yellow) == (0, 1)
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.referee.state.command is C.PREPARE_KICKOFF_BLUE
    assert_kickoff_formation(match, Team.BLUE)


def test_ball_beside_the_goal_is_no_goal_on_a_walled_field() -> None:
    match = make_match()
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, ball=(1.0, 0.7, 3.0, 0.0))
    seen = []
    for _ in range(90):
        seen += match.step(idle(match))
    assert not any(e.startswith("goal") for e in seen)
    assert match.referee.state.score_blue == match.referee.state.score_yellow == 0
    assert abs(match.world.ball[0]) < match.field.half_length  # bounced off the wall beside the goal


# ----------------------------------------------------------------------------------------- ball out
def _kick_out(match: Match, kicker: int, pose: tuple[float, float, float]) -> None:
    x, y, th = pose
    d = R + RB + 0.005
    match.reset(
        np.random.SeedSequence(0),
        command=C.FORCE_START,
        robots={kicker: pose},
        ball=(x + d * math.cos(th), y + d * math.sin(th)),
    )
    cmd = idle(match)
    cmd[kicker, 3] = 3.0
    match.step(cmd)
    assert match.world.kicks == 1 and match.world.last_touch == kicker


@pytest.mark.parametrize(
    "kicker_team, pose",
    [
        (Team.BLUE, (1.0, 2.5, math.pi / 2)),  # over the +y touch line
        (Team.YELLOW, (-1.5, -2.5, -math.pi / 2)),  # over the -y touch line
        (Team.YELLOW, (-4.0, 1.5, math.pi)),  # over the -x goal line beside the goal, near a defense area
        (Team.BLUE, (3.9, -0.7, 0.0)),  # over the +x goal line just beside the goal
    ],
)
def test_ball_out_gives_direct_free_kick_to_the_other_team(kicker_team: Team, pose: tuple[float, float, float]) -> None:
    match = make_match("division_b", stop_before_restart_s=0.5)
    f = match.field
    kicker = 1 if kicker_team is Team.BLUE else match.n_blue + 1
    _kick_out(match, kicker, pose)
    events = run_until(match, lambda m, e: bool(e), 120)
    assert events == ["ball_out"]
    t_out = match.time
    bx, by = match.world.ball[0:2]
    assert abs(bx) > f.half_length or abs(by) > f.half_width
    s = match.referee.state
    assert s.command is C.STOP and s.last_event == "ball_out"
    spot = s.designated_position
    assert spot is not None

    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.time - t_out == pytest.approx(0.5, abs=DT + 1e-9)
    s = match.referee.state
    assert s.command is C.for_team("DIRECT_FREE", kicker_team.opponent)
    assert not s.ball_in_play
    bx, by, bvx, bvy = match.world.ball
    assert (bx, by) == pytest.approx(spot)
    assert (bvx, bvy) == (0.0, 0.0)
    assert abs(bx) <= f.half_length - 0.2 + 1e-9
    assert abs(by) <= f.half_width - 0.2 + 1e-9
    assert distance_to_defense_areas(f, bx, by) >= 1.0 - 1e-9
    # placed near where it went out (same side of the field)
    assert np.sign(bx) == np.sign(pose[0]) and np.sign(by) == np.sign(pose[1])
    # robots were moved out of the stop distance
    d = np.hypot(match.world.robots[:, 0] - bx, match.world.robots[:, 1] - by)
    assert d.min() >= match.referee_config.stop_distance


def test_ball_out_last_touched_by_the_other_team() -> None:
    # blue kicks, a yellow robot in the way deflects it out: the free kick is blue's
    match = make_match("division_b", stop_before_restart_s=0.2)
    yellow = match.n_blue + 2
    match.reset(
        np.random.SeedSequence(0),
        command=C.FORCE_START,
        robots={1: (1.0, 2.0, math.pi / 2), yellow: (1.08, 2.5, 0.0)},  # a glancing hit
        ball=(1.0, 2.0 + R + RB + 0.005),
    )
    cmd = idle(match)
    cmd[1, 3] = 2.0
    match.step(cmd)
    run_until(match, lambda m, e: "ball_out" in e, 240)
    assert match.world.last_touch == yellow
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.referee.state.command is C.DIRECT_FREE_BLUE


def test_no_ball_out_on_a_walled_field() -> None:
    match = make_match("cmdragons2002")
    _kick_out(match, 1, (0.0, 0.8, math.pi / 2))
    seen = []
    for _ in range(120):
        seen += match.step(idle(match))
    assert "ball_out" not in seen
    assert match.referee.state.command is C.FORCE_START


# ----------------------------------------------------------------------------------------- no progress
def test_no_progress_triggers_stop_then_force_start() -> None:
    match = make_match(no_progress_s=2.0, stop_before_restart_s=0.5)
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, ball=(0.5, 0.5))
    events = run_until(match, lambda m, e: bool(e), 200)
    assert events == ["no_progress"]
    assert match.time == pytest.approx(2.0, abs=DT + 1e-9)
    s = match.referee.state
    assert s.command is C.STOP and s.last_event == "no_progress"
    spot = s.designated_position
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.time == pytest.approx(2.5, abs=2 * DT)
    s = match.referee.state
    assert s.command is C.FORCE_START
    assert s.ball_in_play
    f = match.field
    bx, by = match.world.ball[0:2]
    assert (bx, by) == pytest.approx(spot)
    assert distance_to_defense_areas(f, bx, by) >= 1.0 - 1e-9
    assert abs(bx) <= f.half_length - 0.2 and abs(by) <= f.half_width - 0.2


def test_no_restart_while_robots_keep_the_ball_moving() -> None:
    match = make_match("division_b", no_progress_s=2.0, stop_before_restart_s=0.5)
    carrier = 1
    match.reset(
        np.random.SeedSequence(0),
        command=C.FORCE_START,
        robots={carrier: (0.0, -1.5, 0.0)},
        ball=(R + RB + 0.005, -1.5),
    )
    cmd = idle(match)
    positions = []
    for k in range(300):  # 5 s: the carrier dribbles the ball round a circle of 0.5 m radius
        ramp = min((k + 1) * DT / 0.3, 1.0)
        cmd[carrier] = (0.5 * ramp, 0.0, 1.0 * ramp, 0.0, 1.0)
        events = match.step(cmd)
        assert not events, events
        positions.append(match.world.ball[0:2].copy())
        assert match.referee.state.command is C.FORCE_START
    # the ball did keep moving, and not out of the rule's radius only once
    path = np.array(positions)
    assert np.ptp(path[:, 0]) > 0.8 and np.ptp(path[:, 1]) > 0.8
    # control: the same start without the carrier moving is restarted
    still = make_match("division_b", no_progress_s=2.0)
    still.reset(
        np.random.SeedSequence(0),
        command=C.FORCE_START,
        robots={carrier: (0.0, -1.5, 0.0)},
        ball=(R + RB + 0.005, -1.5),
    )
    assert "no_progress" in run_until(still, lambda m, e: bool(e), 150)


def test_no_progress_rule_off() -> None:
    match = make_match(no_progress_s=None)
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, ball=(0.5, 0.5))
    for _ in range(240):
        assert not match.step(idle(match))
    assert match.referee.state.command is C.FORCE_START


# ----------------------------------------------------------------------------------------- halves
def test_halves_and_full_time() -> None:
    match = make_match(half_duration_s=1.0)
    match.reset(np.random.SeedSequence(0))
    assert match.referee.state.stage is Stage.NORMAL_FIRST_HALF
    timeline: dict[str, float] = {}
    stages = []
    for _ in range(200):
        for e in match.step(idle(match)):
            timeline.setdefault(e, match.time)
        stages.append(match.referee.state.stage)
        if match.match_over:
            break
    assert match.match_over
    assert timeline["half_time"] == pytest.approx(1.0, abs=DT + 1e-9)
    assert timeline["second_half"] == pytest.approx(1.0, abs=DT + 1e-9)
    assert timeline["full_time"] == pytest.approx(2.0, abs=DT + 1e-9)
    assert match.time == pytest.approx(2.0, abs=DT + 1e-9)
    # the stages come in order, each once
    order = [s for k, s in enumerate(stages) if k == 0 or stages[k - 1] is not s]
    assert order == [Stage.NORMAL_FIRST_HALF, Stage.NORMAL_SECOND_HALF, Stage.POST_GAME]
    s = match.referee.state
    assert s.stage is Stage.POST_GAME and s.command is C.HALT and s.last_event == "full_time"
    # nothing happens any more
    for _ in range(30):
        assert match.step(idle(match)) == []
    assert match.match_over and match.referee.state.stage is Stage.POST_GAME


def test_half_time_break_halts_the_world() -> None:
    match = make_match(half_duration_s=1.0, half_time_s=0.5)
    match.reset(np.random.SeedSequence(0))
    run_until(match, lambda m, e: "half_time" in e, 80)
    t_half = match.time
    assert match.referee.state.stage is Stage.NORMAL_HALF_TIME
    assert match.referee.state.command is C.HALT
    cmd = idle(match)
    cmd[:, 0] = 1.0
    events = run_until(match, lambda m, e: "second_half" in e, 60, cmd)
    assert match.time - t_half == pytest.approx(0.5, abs=DT + 1e-9)
    assert events == ["second_half"]
    assert match.referee.state.stage is Stage.NORMAL_SECOND_HALF


# ----------------------------------------------------------------------------------------- motion rules
def _grid_match(command: RefereeCommand) -> Match:
    match = make_match("division_b", n=3)
    robots = {i: (-3.5, -2.0 + 0.8 * i, 0.0) for i in range(6)}
    match.reset(np.random.SeedSequence(0), command=command, robots=robots, ball=(3.5, 2.8))
    return match


def test_stop_caps_robot_speed() -> None:
    cfg = RefereeConfig()
    speeds = {}
    for command in (C.STOP, C.FORCE_START):
        match = _grid_match(command)
        cmd = idle(match)
        cmd[:, 0] = 2.0
        history = []
        for _ in range(75):
            match.step(cmd)
            history.append(np.hypot(match.world.robots[:, 3], match.world.robots[:, 4]))
        speeds[command] = np.array(history)
        assert match.referee.state.command is command
    assert speeds[C.STOP].max() <= cfg.stop_speed + 1e-6
    assert speeds[C.STOP][-1] == pytest.approx(np.full(6, cfg.stop_speed), abs=1e-6)  # moving, at the cap
    assert speeds[C.FORCE_START][-1] == pytest.approx(np.full(6, 2.0), abs=1e-6)  # the cap is the referee's


def test_stop_cap_follows_the_config() -> None:
    match = make_match("division_b", n=3, stop_speed=0.8)
    match.reset(
        np.random.SeedSequence(0),
        command=C.STOP,
        robots={i: (-3.5, -2.0 + 0.8 * i, 0.0) for i in range(6)},
        ball=(3.5, 2.8),
    )
    cmd = idle(match)
    cmd[:, 1] = 2.0  # sideways this time
    for _ in range(60):
        match.step(cmd)
        assert np.hypot(match.world.robots[:, 3], match.world.robots[:, 4]).max() <= 0.8 + 1e-6
    assert match.world.robots[:, 4] == pytest.approx(np.full(6, 0.8), abs=1e-6)


def test_halt_stops_robots() -> None:
    match = _grid_match(C.HALT)
    for i in range(6):
        match.world.set_robot_velocity(i, 1.0, 0.0, 2.0)
    cmd = idle(match)
    cmd[:, 0] = 2.0
    cmd[:, 2] = 3.0
    prev = np.full(6, np.inf)
    for _ in range(60):
        match.step(cmd)
        v = np.hypot(match.world.robots[:, 3], match.world.robots[:, 4])
        assert np.all(v <= prev + 1e-12)  # only ever slowing down
        prev = v
    assert match.world.robots[:, 3:6] == pytest.approx(np.zeros((6, 3)), abs=1e-9)
    start = match.world.robots[:, 0:3].copy()
    for _ in range(30):
        match.step(cmd)
    assert match.world.robots[:, 0:3] == pytest.approx(start, abs=1e-9)


@pytest.mark.parametrize("command", [C.STOP, C.HALT])
def test_no_kicks_during_stop_or_halt(command: RefereeCommand) -> None:
    match = make_match("division_b", n=3)
    d = R + RB + 0.005
    match.reset(np.random.SeedSequence(0), command=command, robots={1: (0.0, -1.0, 0.0)}, ball=(d, -1.0))
    cmd = idle(match)
    cmd[1, 3] = 3.0
    for _ in range(10):
        match.step(cmd)
    assert match.world.kicks == 0
    assert float(np.hypot(*match.world.ball[2:4])) < 0.01


# ----------------------------------------------------------------------------------------- kickoff
def test_kickoff_sequence_and_ball_in_play_after_it_moved() -> None:
    cfg = RefereeConfig()
    match = make_match()
    match.reset(np.random.SeedSequence(0))
    s = match.referee.state
    assert s.command is C.PREPARE_KICKOFF_BLUE and not s.blue_on_positive_half and not s.ball_in_play
    assert_kickoff_formation(match, Team.BLUE)
    run_until(match, command_is(C.NORMAL_START), 60)
    assert match.time == pytest.approx(cfg.prepare_kickoff_s, abs=DT + 1e-9)
    assert not match.referee.state.ball_in_play
    kicker = 1  # the blue robot behind the ball
    assert math.hypot(*match.world.robots[kicker, 0:2]) < get_field("cmdragons2002").center_circle_radius
    cmd = idle(match)
    cmd[kicker, 0] = 0.3  # creep forward and nudge the ball
    was_in_play = False
    for _ in range(120):
        match.step(cmd)
        moved = float(np.hypot(*match.world.ball[0:2]))
        in_play = match.referee.state.ball_in_play
        if was_in_play:
            assert in_play  # and it stays in play
        else:
            # in play exactly from the first step the ball is in_play_distance from the centre spot
            assert in_play == (moved >= cfg.in_play_distance), (moved, in_play)
        was_in_play = in_play
    assert was_in_play  # it did come into play
    assert float(np.hypot(*match.world.ball[0:2])) > 0.1
    assert match.referee.state.command is C.NORMAL_START


def test_kickoff_ball_in_play_after_timeout() -> None:
    match = make_match(in_play_timeout_s=1.0)
    match.reset(np.random.SeedSequence(0))
    run_until(match, command_is(C.NORMAL_START), 60)
    t0 = match.time
    run_until(match, lambda m, _e: m.referee.state.ball_in_play, 120)
    assert match.time - t0 == pytest.approx(1.0, abs=DT + 1e-9)
    assert float(np.hypot(*match.world.ball[0:2])) < 0.01


def test_a_robot_in_the_centre_circle_before_the_kickoff_is_in_play_is_reported_once() -> None:
    match = make_match()
    match.reset(np.random.SeedSequence(0))
    run_until(match, command_is(C.NORMAL_START), 60)
    intruder = match.n_blue + 2  # yellow, not kicking
    blue_mate = 2
    x, y, th = match.world.robots[intruder, 0:3]
    events: list[str] = []
    for _ in range(10):  # where the referee put it: nothing to report
        events += match.step(idle(match))
    assert not [e for e in events if e.startswith("defender_too_close")]
    match.world.place_robot(intruder, 0.15, 0.15, th)  # inside the 0.23 m circle, in its own half
    match.world.place_robot(blue_mate, -0.6, 0.5, 0.0)  # the kicking team may stand anywhere in its half
    for _ in range(20):
        events += match.step(idle(match))
    assert events.count("defender_too_close_yellow") == 1  # once per robot and restart
    assert "defender_too_close_blue" not in events
    assert not match.referee.state.ball_in_play  # play goes on: a reported foul, not a restart


def test_a_robot_in_the_other_half_at_their_kickoff_and_near_a_free_kick_is_reported() -> None:
    match = make_match()
    match.reset(np.random.SeedSequence(0))
    run_until(match, command_is(C.NORMAL_START), 60)
    intruder = match.n_blue + 3
    th = match.world.robots[intruder, 2]
    match.world.place_robot(intruder, -0.5, -0.6, th)  # in blue's half (blue defends -x), off the circle
    assert "defender_too_close_yellow" in run_until(match, lambda m, e: bool(e), 10)
    # a free kick for yellow: blue robots keep stop_distance (0.5 m) from the ball
    match = make_match("division_b", stop_before_restart_s=0.2)
    _kick_out(match, 1, (-1.5, -2.5, -math.pi / 2))
    run_until(match, lambda m, _e: m.referee.state.command is C.DIRECT_FREE_YELLOW, 200)
    bx, by = match.world.ball[0:2]
    blue = 3
    events = [e for _ in range(5) for e in match.step(idle(match))]
    assert not [e for e in events if e.startswith("defender_too_close")]
    match.world.place_robot(blue, bx + 0.45, by, 0.0)  # edge 0.36 m from the ball
    events = [e for _ in range(5) for e in match.step(idle(match))]
    assert events.count("defender_too_close_blue") == 1


# ----------------------------------------------------------------------------------------- optional fouls
def _foul_match(**referee: object) -> Match:
    return make_match(stop_before_restart_s=0.5, **referee)


def _push(match: Match, i: int, vx: float, vy: float = 0.0) -> np.ndarray:
    cmd = idle(match)
    th = float(match.world.robots[i, 2])
    # robot-frame command for a field-frame velocity
    cmd[i, 0] = math.cos(th) * vx + math.sin(th) * vy
    cmd[i, 1] = -math.sin(th) * vx + math.cos(th) * vy
    return cmd


def test_optional_fouls_are_off_by_default() -> None:
    cfg = RefereeConfig()
    assert not cfg.fouls_enabled
    league = RefereeConfig.with_league_fouls(half_duration_s=60.0)
    assert league.fouls_enabled and league.half_duration_s == 60.0
    assert (league.max_dribble_distance, league.max_ball_speed, league.crash_speed) == (1.0, 6.5, 1.5)
    assert league.foul_defender_in_area and league.foul_attacker_in_area


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"max_dribble_distance": 0.0}, "max_dribble_distance"),
        ({"max_ball_speed": -1.0}, "max_ball_speed"),
        ({"crash_speed": float("nan")}, "crash_speed"),
        ({"penalty_mark_distance": 0}, "penalty_mark_distance"),
        ({"penalty_behind": -0.5}, "penalty_behind"),
        ({"foul_defender_in_area": 1}, "foul_defender_in_area"),
        ({"prepare_penalty_s": -1.0}, "prepare_penalty_s"),
    ],
)
def test_foul_settings_are_validated(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        RefereeConfig(**changes)


def _defender_touch(match: Match, toucher: int) -> list[str]:
    """Blue defends −x; ``toucher`` drives across blue's defense area into a ball lying there."""
    f = match.field
    bx = -f.half_length + 0.12
    others = {i: (0.3 * (i % 5) - 0.6, 0.8 if i < match.n_blue else -0.8, 0.0) for i in range(match.n_robots)}
    others[toucher] = (bx, 0.3, -math.pi / 2)
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, robots=others, ball=(bx, 0.0))
    return run_until(match, lambda m, e: bool(e), 90, _push(match, toucher, 0.0, -0.4))


def test_defender_touching_the_ball_in_its_own_area_gives_the_other_team_a_penalty() -> None:
    match = _foul_match(foul_defender_in_area=True, prepare_penalty_s=0.5)
    f = match.field
    events = _defender_touch(match, 1)  # blue 1 is not blue's goalie (robot 0)
    assert events == ["defender_in_defense_area_blue"]
    s = match.referee.state
    assert s.command is C.STOP and s.last_event == "defender_in_defense_area_blue"
    mark = (-f.half_length + f.defense_depth + 0.25, 0.0)
    assert s.designated_position == pytest.approx(mark)
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    s = match.referee.state
    assert s.command is C.PREPARE_PENALTY_YELLOW and not s.ball_in_play
    w = match.world
    assert tuple(w.ball[0:2]) == pytest.approx(mark)
    # the yellow kicker right behind the ball facing blue's goal, blue's goalie on its goal line, the
    # others a metre behind the ball; nobody overlaps
    kicker = min(range(match.n_blue, match.n_robots), key=lambda i: math.hypot(*(w.robots[i, 0:2] - w.ball[0:2])))
    kx, ky, kth = w.robots[kicker, 0:3]
    assert kx > mark[0] and abs(ky) < 1e-9 and math.cos(kth) < -0.99
    assert w.robots[0, 0] == pytest.approx(-f.half_length + R + 0.02) and abs(w.robots[0, 1]) < 0.05
    for i in range(match.n_robots):
        if i not in (0, kicker):
            assert w.robots[i, 0] >= mark[0] + 1.0 - 1e-9, f"robot {i} is not behind the ball"
        for j in range(i):
            assert math.hypot(*(w.robots[i, 0:2] - w.robots[j, 0:2])) >= 2 * R, f"robots {i} and {j} overlap"
    # kicks wait for NORMAL_START, then the kicker scores past a goalie that keeps still beside the line
    run_until(match, command_is(C.NORMAL_START), 60)
    assert not match.referee.state.ball_in_play
    match.world.place_robot(0, -f.half_length + R + 0.02, 0.25, 0.0)
    cmd = idle(match)
    cmd[kicker, 3] = 3.0
    events = run_until(match, lambda m, e: "goal_yellow" in e, 120, cmd)
    assert "goal_yellow" in events


def test_the_goalie_may_play_the_ball_in_its_area_and_the_foul_needs_its_switch() -> None:
    match = _foul_match(foul_defender_in_area=True)
    with pytest.raises(AssertionError, match="condition not reached"):
        _defender_touch(match, 0)  # the goalie: no foul
    match = _foul_match()  # the foul off (default)
    with pytest.raises(AssertionError, match="condition not reached"):
        _defender_touch(match, 1)


def test_attacker_touching_the_ball_in_the_other_area_gives_a_free_kick() -> None:
    match = _foul_match(foul_attacker_in_area=True)
    k = match.n_blue + 1  # yellow attacks −x (blue's goal) in the first half
    events = _defender_touch(match, k)
    assert events == ["attacker_in_defense_area_yellow"]
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    s = match.referee.state
    assert s.command is C.DIRECT_FREE_BLUE
    assert distance_to_defense_areas(match.field, *match.world.ball[0:2]) >= 1.0 - 1e-9
    # the attacker stays in blue's area while the free kick waits: reported once, 2 s after the stoppage
    t_foul = match.time - 0.5
    events = run_until(match, lambda m, e: bool(e), 200)
    assert events == ["attacker_too_close_to_defense_area_yellow"]
    assert match.time - t_foul == pytest.approx(2.0, abs=2 * DT)
    for _ in range(60):
        assert match.step(idle(match)) == []
    assert match.referee.state.command is C.DIRECT_FREE_BLUE


def _dribble(match: Match, distance: float) -> list[str]:
    """Blue 1 pushes the ball ahead of it along +x with its dribbler on for ``distance`` m (or 3 s)."""
    start = -0.8
    far = {i: (0.3 * (i % 5) - 0.6, 0.9 if i < match.n_blue else -0.9, 0.0) for i in range(match.n_robots)}
    far[1] = (start, 0.0, 0.0)
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, robots=far, ball=(start + R + RB + 0.001, 0.0))
    events: list[str] = []
    for _ in range(300):
        cmd = _push(match, 1, 0.6)
        cmd[1, 4] = 1.0
        events += match.step(cmd)
        if events or match.world.robots[1, 0] - start > distance:
            break
    return events


def test_dribbling_further_than_the_limit_is_a_foul_from_where_the_contact_began() -> None:
    match = _foul_match(max_dribble_distance=0.5)
    events = _dribble(match, 1.2)
    assert events == ["dribbled_too_far_blue"]
    s = match.referee.state
    assert s.command is C.STOP
    assert match.world.holder == 1 or match.world.touching[1]
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.referee.state.command is C.DIRECT_FREE_YELLOW
    # placed where the dribble began (kept clear of the defense areas)
    assert match.referee.state.designated_position == pytest.approx(
        match.referee.restart_position(-0.8 + R + RB + 0.001, 0.0), abs=0.03
    )
    match = _foul_match(max_dribble_distance=0.5)
    assert _dribble(match, 0.4) == []


@pytest.mark.parametrize("speed, foul", [(3.0, True), (1.5, False)])
def test_a_kick_above_the_speed_limit_is_a_foul(speed: float, foul: bool) -> None:
    match = _foul_match(max_ball_speed=2.0)
    d = R + RB + 0.005
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, robots={1: (0.0, 0.0, math.pi / 2)}, ball=(0.0, d))
    cmd = idle(match)
    cmd[1, 3] = speed
    events = match.step(cmd) + match.step(idle(match))
    assert match.world.kicks == 1
    if foul:
        assert events == ["kicked_too_fast_blue"]
        run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
        assert match.referee.state.command is C.DIRECT_FREE_YELLOW
    else:
        assert events == [] and match.referee.state.command is C.FORCE_START


def _crash(match: Match, v_blue: float, v_yellow: float) -> list[str]:
    """Blue 1 and yellow 1 drive at each other along y = 0 (blue from −x)."""
    far = {i: (0.3 * (i % 5) - 0.6, 0.9 if i < match.n_blue else -0.9, 0.0) for i in range(match.n_robots)}
    b, y = 1, match.n_blue + 1
    far[b] = (-0.6, 0.0, 0.0)
    far[y] = (0.6, 0.0, math.pi)
    match.reset(np.random.SeedSequence(0), command=C.FORCE_START, robots=far, ball=(0.0, -0.6))
    events: list[str] = []
    for _ in range(200):
        cmd = _push(match, b, v_blue)
        cmd[y] = _push(match, y, -v_yellow)[y]
        events += match.step(cmd)
        if events or match.world.robots[y, 0] - match.world.robots[b, 0] < 2 * R - 0.01:
            break
    return events


def test_crashing_into_a_robot_of_the_other_team_is_a_foul_of_the_faster_robot() -> None:
    match = _foul_match(crash_speed=1.5)
    events = _crash(match, 2.5, 0.0)
    assert events == ["crash_blue"]
    run_until(match, lambda m, _e: m.referee.state.command is not C.STOP, 60)
    assert match.referee.state.command is C.DIRECT_FREE_YELLOW
    # a slow bump is no foul; equally fast robots both foul and play goes on
    assert _crash(_foul_match(crash_speed=1.5), 0.8, 0.0) == []
    match = _foul_match(crash_speed=1.5)
    assert _crash(match, 1.2, 1.2) == ["crash_drawn"]
    assert match.referee.state.command is C.FORCE_START
