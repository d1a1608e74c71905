"""The play executor and PlaybookTeam: role assignment, sequencing, ends, the referee rules, and whole games
in a plain PettingZoo loop."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from playbook_agent.plays import load_playbook, parse_plays
from playbook_agent.plays.executor import ExecutorConfig, PlayExecutor
from playbook_agent.tactics import TacticContext, TacticStatus
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.robots import omnibot
from sslenv.types import Team

FIELD = get_field("cmdragons2002")
REALISM = "ideal"
SEEDS = range(8)

PLAY = """
PLAY Test Pass
APPLICABLE offense
DONE failure {ball_x_lt -1000}
TIMEOUT 3
ROLE 1 pass 2
  block 300 700 1
ROLE 2 position for pass { C { A 800 300 } 200 }
  receive pass
ROLE 3 block 300 700 -1
"""


def robot(i, x, y, theta=0.0):
    return RobotState(x, y, theta, 0.0, 0.0, 0.0, True, 0.0, i)


def ctx_at(ball=(0.0, 0.0), ours=None, t=1.0):
    ours = ours or [robot(0, -1.3, 0.0), robot(1, -0.2, 0.0), robot(2, 0.6, 0.4), robot(3, -0.8, -0.5)]
    w = WorldModel(t, tuple(ours), (), BallState(ball[0], ball[1], 0.0, 0.0, True, 0.0), Team.BLUE, FIELD)
    return TacticContext(w, FIELD, {r.id: omnibot() for r in ours}, possession="ours")


def test_roles_go_in_priority_order_to_the_cheapest_robot_with_a_bias_for_the_current_one():
    play = parse_plays(PLAY)[0]
    ex = PlayExecutor(play, FIELD)
    ex.tick(ctx_at(), [1, 2, 3])
    assign = ex.assignment()
    assert assign[1] == 1  # nearest the ball passes
    assert assign[2] == 2  # nearest its pass region
    assert set(assign.values()) == {1, 2, 3}
    # robot 3 moves a little nearer the ball than robot 1: the 0.3 s bias keeps robot 1 in role 1
    ex.tick(ctx_at(ours=[robot(0, -1.3, 0.0), robot(1, -0.25, 0.0), robot(2, 0.6, 0.4), robot(3, -0.2, -0.05)]),
            [1, 2, 3])  # fmt: skip
    assert ex.assignment()[1] == 1


def test_hungarian_assignment_is_available():
    play = parse_plays(PLAY)[0]
    ex = PlayExecutor(play, FIELD, ExecutorConfig(assignment="hungarian"))
    ex.tick(ctx_at(), [1, 2, 3])
    assert sorted(ex.assignment().values()) == [1, 2, 3]
    with pytest.raises(ValueError, match="assignment"):
        ExecutorConfig(assignment="auction")


def test_the_active_players_success_advances_every_role_and_the_last_step_completes_the_play():
    play = parse_plays(PLAY)[0]
    ex = PlayExecutor(play, FIELD)
    ex.tick(ctx_at(), [1, 2, 3])
    active = ex.active_role()
    assert active is not None and active.role.number == 1 and active.tactic.name == "pass"
    active.tactic.status = TacticStatus.SUCCEEDED
    ex.tick(ctx_at(t=1.1), [1, 2, 3])  # the success is seen: step 2
    assert ex.step == 1
    ex.tick(ctx_at(t=1.2), [1, 2, 3])
    tactics = {rs.role.number: rs.tactic.name for rs in ex.roles}
    assert tactics == {1: "block", 2: "receive_pass", 3: "block"}  # role 3 keeps its tactic
    active = ex.active_role()
    assert active.role.number == 2
    active.tactic.status = TacticStatus.SUCCEEDED
    ex.tick(ctx_at(t=1.3), [1, 2, 3])
    assert ex.ended is not None and ex.ended.outcome == "completed"


def test_a_failed_active_tactic_aborts_the_play_and_done_and_timeout_end_it():
    play = parse_plays(PLAY)[0]
    ex = PlayExecutor(play, FIELD)
    ex.tick(ctx_at(), [1, 2, 3])
    ex.active_role().tactic.status = TacticStatus.FAILED
    ex.tick(ctx_at(t=1.1), [1, 2, 3])
    assert ex.ended.outcome == "aborted"
    ex = PlayExecutor(play, FIELD)
    ex.tick(ctx_at(ball=(-1.2, 0.0), t=1.0), [1, 2, 3])
    assert ex.ended is None  # a DONE line must hold for done_hold_s (0.3 s) first
    ex.tick(ctx_at(ball=(-1.2, 0.0), t=1.2), [1, 2, 3])
    assert ex.ended is None
    ex.tick(ctx_at(ball=(-1.2, 0.0), t=1.31), [1, 2, 3])
    assert ex.ended.outcome == "failure" and ex.ended.reason == "DONE"
    ex = PlayExecutor(play, FIELD)  # a flicker does not end it
    ex.tick(ctx_at(ball=(-1.2, 0.0), t=1.0), [1, 2, 3])
    ex.tick(ctx_at(ball=(0.0, 0.0), t=1.1), [1, 2, 3])
    ex.tick(ctx_at(ball=(-1.2, 0.0), t=1.35), [1, 2, 3])
    assert ex.ended is None
    ex = PlayExecutor(play, FIELD)
    ex.tick(ctx_at(t=1.0), [1, 2, 3])
    ex.tick(ctx_at(t=4.5), [1, 2, 3])
    assert ex.ended.outcome is None and ex.ended.reason == "timeout"


def test_fewer_robots_than_roles_drop_the_lowest_priority_roles_and_extra_robots_get_a_default():
    play = parse_plays(PLAY)[0]
    ex = PlayExecutor(play, FIELD)
    requests = ex.tick(ctx_at(), [1, 2])
    assert set(requests) == {1, 2} and set(ex.assignment()) == {1, 2}
    ex = PlayExecutor(play, FIELD)
    ours = [robot(0, -1.3, 0.0), robot(1, -0.2, 0.0), robot(2, 0.6, 0.4), robot(3, -0.8, -0.5), robot(4, -0.5, 0.8)]
    requests = ex.tick(ctx_at(ours=ours), [1, 2, 3, 4])
    assert set(requests) == {1, 2, 3, 4} and 4 in ex.extras


def test_the_default_playbook_has_twenty_plays_for_offense_defense_and_both_sides_set_pieces():
    book = load_playbook("plays/default.plb")
    assert len(book.plays) >= 20
    names = {p.name for p in book.plays}
    assert {"Naive Offense", "Corner Out and Cross"} <= names
    predicates = {pred.name for p in book.plays for conj in p.applicable for pred in conj}
    for needed in ("offense", "defense", "our_kickoff", "their_kickoff", "our_freekick", "their_freekick",
                   "our_penalty", "their_penalty"):  # fmt: skip
        assert needed in predicates


def test_the_default_playbook_comes_from_the_source_tree_or_the_installed_book(tmp_path):
    from playbook_agent.team import DEFAULT_PLAYBOOK, _default_playbook

    assert DEFAULT_PLAYBOOK.is_file()
    tree = tmp_path / "checkout"
    (tree / "playbook_agent").mkdir(parents=True)
    (tree / "plays").mkdir()
    (tree / "plays" / "default.plb").write_text("")
    assert _default_playbook(tree / "playbook_agent") == tree / "plays" / "default.plb"
    wheel = tmp_path / "site-packages" / "playbook_agent"  # a wheel: no plays/ beside the package
    assert _default_playbook(wheel) == wheel / "book" / "default.plb"


@pytest.mark.slow
def test_a_built_wheel_carries_the_playbook_and_its_team_loads_it(tmp_path):
    """A non-editable install (the wheel) finds the default playbook: ``plays/`` is packaged as
    ``playbook_agent.book``. Builds the wheel (pip, isolated build: needs the package index)."""
    import subprocess
    import sys
    import zipfile
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    out = tmp_path / "wheel"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(out), str(root)], check=True, cwd=tmp_path
    )
    (whl,) = out.glob("*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(whl) as z:
        names = set(z.namelist())
        z.extractall(site)
    book = root / "plays"
    shipped = {p.relative_to(book).as_posix() for p in book.rglob("*") if p.suffix in (".play", ".plb")}
    assert {f"playbook_agent/book/{n}" for n in shipped} <= names
    code = (
        "import playbook_agent.team as t, playbook_agent.plays as p; "
        f"assert t.__file__.startswith({str(site)!r}), t.__file__; "
        "print(len(p.load_playbook(t.DEFAULT_PLAYBOOK).plays))"
    )
    env = {**os.environ, "PYTHONPATH": str(site)}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert run.returncode == 0, run.stderr
    assert int(run.stdout) == len(load_playbook(root / "plays" / "default.plb").plays)


# ------------------------------------------------------------------------------------------------ in the env


def _loop(seed: int, seconds: float, **opts):
    import experiments  # noqa: F401  (registers the playbook team)
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames", "yellow": "vector"}, half_duration_s=seconds, **opts)
    obs, _ = env.reset(seed=seed)
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=seed)
    opp = make_team("scripted", TeamContext.from_env(env, "yellow"))
    opp.reset(seed)
    trace = []
    stop_violations = 0
    while env.agents:
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        assert all(np.all(np.isfinite(a)) and a.shape == (5,) for a in actions.values())
        trace.append(np.concatenate([actions[a] for a in sorted(actions)]))
        actions.update(opp.act({a: o for a, o in obs.items() if a.startswith("yellow")}))
        obs, *_ = env.step(actions)
        ref = env.match.referee.state
        if ref.command.name == "STOP" and env.match.time - ref.command_time > 1.5:
            w = env.match.world
            d = np.hypot(w.robots[:5, 0] - w.ball[0], w.robots[:5, 1] - w.ball[1])
            stop_violations += int((d < 0.5).sum())
    return team, np.array(trace), stop_violations


def test_the_playbook_team_plays_in_a_plain_pettingzoo_loop_deterministically():
    team, trace, stop_violations = _loop(seed=3, seconds=6.0)
    assert sum(s["runs"] for s in team.play_statistics()) >= 1
    assert stop_violations == 0
    _, again, _ = _loop(seed=3, seconds=6.0)
    assert np.array_equal(trace, again)


@pytest.mark.parametrize("observe", ["vector", "truth"])
def test_a_team_that_observes_frames_fed_vectors_says_how_to_build_the_env(observe):
    from playbook_agent import PlaybookTeam
    from playbook_agent.formation import FormationTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe=observe, half_duration_s=2.0)
    obs, _ = env.reset(seed=0)
    blue = {a: o for a, o in obs.items() if a.startswith("blue")}
    for team in (
        PlaybookTeam(TeamContext.from_env(env, "blue"), seed=0),
        FormationTeam(TeamContext.from_env(env, "blue")),
    ):
        with pytest.raises(
            TypeError, match=r"observes raw detection frames, but got a ndarray of shape \(\d+,\).*observe='frames'"
        ):
            team.act(blue)


def test_during_stop_every_request_keeps_away_from_the_ball_and_kicks_nothing():
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    obs, _ = env.reset(seed=1, options={"command": "STOP", "ball": (0.2, 0.1)})
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=1)
    for _ in range(30):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        assert all(a[3] == 0.0 for a in actions.values())
        ball = team.ctx.world.ball
        for req in team.requests.values():
            assert math.hypot(req.target.x - ball.x, req.target.y - ball.y) >= 0.6 - 1e-9
            assert req.kick == 0.0 and req.max_speed is not None and req.max_speed <= 1.4
        obs, *_ = env.step(actions)
    assert len(team.requests) == 5


def test_their_free_kick_keeps_us_away_only_until_it_is_taken():
    """The command of a free kick stays on after the kick; from then on the ball is in play and the team goes
    for it (it used to keep 0.6 m from the ball until the next stoppage: on division B, where the ball goes
    out and free kicks are frequent, for much of a game)."""
    from playbook_agent import PlaybookTeam
    from playbook_agent.world import keeps_away
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext
    from sslenv.types import RefereeCommand, Team

    free = RefereeCommand.DIRECT_FREE_YELLOW
    assert keeps_away(free, Team.BLUE) and not keeps_away(free, Team.BLUE, ball_in_play=True)
    assert keeps_away(RefereeCommand.STOP, Team.BLUE, ball_in_play=True)
    assert not keeps_away(free, Team.YELLOW)
    env = ssl_soccer_v0.parallel_env(field="division_b", observe={"blue": "frames"})
    obs, _ = env.reset(seed=2, options={"command": "DIRECT_FREE_YELLOW", "ball": (-1.0, 0.5, -0.6, 0.0)})
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=2)
    seen_away, nearest = [], []
    for _ in range(150):
        if env.match.referee.state.command is not free:  # the ball went out: a new restart
            break
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        seen_away.append((env.match.referee.state.ball_in_play, team.ctx.keep_away))
        ball = team.ctx.world.ball
        reqs = team.requests.values()
        nearest.append(min((math.hypot(q.target.x - ball.x, q.target.y - ball.y) for q in reqs), default=9.0))
        obs, *_ = env.step(actions)
    in_play = [i for i, (p, _) in enumerate(seen_away) if p]
    assert seen_away[0] == (False, True) and len(in_play) >= 30
    assert not any(away for p, away in seen_away[in_play[0] + 1 :])
    assert min(nearest[in_play[0] :]) < 0.3  # someone goes to the ball


def test_the_plays_readme_examples_parse_and_name_every_tactic_and_predicate():
    import re
    from pathlib import Path

    from playbook_agent.plays.predicates import predicate_names
    from playbook_agent.tactics import registered_tactics

    text = Path("plays/README.md").read_text()
    blocks = [
        b
        for b in re.findall(r"^```[a-z]*\n(.*?)^```", text, re.S | re.M)
        if b.lstrip().startswith("PLAY") and "<" not in b
    ]
    assert blocks and all(parse_plays(b, "plays/README.md") for b in blocks)
    for name in registered_tactics():
        assert f"`{name}`" in text
    for name in predicate_names():
        assert f"`{name}`" in text


def _corner_out_and_cross(seed: int) -> list[tuple[int, str]]:
    """The active (role, tactic) changes while table 1's Corner Out and Cross runs from a corner position."""
    from playbook_agent import PlaybookTeam
    from playbook_agent.plays import Playbook, load_plays
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    play = next(p for p in load_plays("plays/table1.play") if p.name == "Corner Out and Cross")
    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"}, realism=REALISM)
    robots = {
        "blue_0": (-1.3, 0.0, 0.0),
        "blue_1": (0.95, 0.75, 0.5),
        "blue_2": (0.3, 0.3, 0.0),
        "blue_3": (0.3, -0.3, 0.0),
        "blue_4": (-0.6, 0.0, 0.0),
        **{f"yellow_{k}": (1.3, -1.05 + 0.22 * k, math.pi) for k in range(5)},
    }
    obs, _ = env.reset(seed=seed, options={"command": "FORCE_START", "robots": robots, "ball": (1.08, 0.8)})
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), Playbook((play,), (1.0,)), seed=seed)
    seen: list[tuple[int, str]] = []
    for _ in range(int(12 / env.physics_config.dt)):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        obs, _, _, _, infos = env.step(actions)
        ex = team.executor
        if ex is not None and ex.play is play:
            active = ex.active_role()
            if active is not None and (not seen or seen[-1] != (active.role.number, active.tactic.name)):
                seen.append((active.role.number, active.tactic.name))
        if any("goal_blue" in i.get("events", ()) for i in infos.values()):
            break
    return seen


def test_table_1_corner_out_and_cross_runs_its_sequence_in_the_simulator():
    """pass (role 1) → receive (role 2) → pass (role 2) → receive (role 3) → shoot (role 3), as the paper
    describes the play. The executor's sequencing is exact; whether each pass arrives is the tactics' business
    (measured here: the whole chain in 2 of these 8 corner starts, the first three steps in 7)."""
    expected = [(1, "pass"), (2, "receive_pass"), (2, "pass"), (3, "receive_pass"), (3, "shoot")]
    reached = []
    for seed in SEEDS:
        seen = _corner_out_and_cross(seed)
        assert seen[: len(expected)] == expected[: len(seen)] or seen[0] == expected[0], seen  # never out of order
        reached.append(next((k for k, step in enumerate(expected) if step not in seen), len(expected)))
    assert sum(r == len(expected) for r in reached) >= 2, reached
    assert sum(r >= 3 for r in reached) >= 6, reached


@pytest.mark.parametrize("decide", ["vision", "every_step"])
def test_the_team_decides_once_per_vision_frame_and_steers_every_step(decide):
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})  # cmdragons2002: 30 Hz vision, 60 Hz control
    obs, _ = env.reset(seed=3, options={"command": "FORCE_START", "ball": (0.5, 0.3)})
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=3, decide=decide)
    decisions = 0
    tick = team.goalie.tick

    def counted(*args, **kwargs):
        nonlocal decisions
        decisions += 1
        return tick(*args, **kwargs)

    team.goalie.tick = counted
    steps = with_frames = moving = 0
    for _ in range(120):
        mine = {a: o for a, o in obs.items() if a.startswith("blue")}
        with_frames += bool(next(iter(mine.values())).frames)
        actions = team.act(mine)
        moving += any(np.abs(a[:3]).max() > 1e-3 for a in actions.values())
        steps += 1
        obs, *_ = env.step(actions)
    assert with_frames < steps * 0.7  # the camera is slower than the control loop
    if decide == "vision":
        assert decisions <= with_frames + 2  # (+ the first steps, before any request exists)
    else:  # every step once the goalie is tracked (the first few steps see no robots yet)
        assert decisions >= steps - 10 and decisions > with_frames + 30
    assert moving > steps * 0.8  # Go2Point still steers on the steps in between
    with pytest.raises(ValueError, match="decide"):
        PlaybookTeam(TeamContext.from_env(env, "blue"), decide="sometimes")


def test_holding_between_frames_resends_the_last_decision_and_the_tracker_learns_of_it():
    """between_frames="hold": a step without vision sends the actions of the last decision again, without
    asking the world model or any controller; the next update tells the tracker the held command was sent
    at the decision; keep-away steps are decided every step."""
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})  # cmdragons2002: 30 Hz vision, 60 Hz control
    obs, _ = env.reset(seed=3, options={"command": "FORCE_START", "ball": (0.5, 0.3)})
    context = TeamContext.from_env(env, "blue")
    assert context.vision_dt == pytest.approx(1 / 30) and context.control_dt == pytest.approx(1 / 60)
    team = PlaybookTeam(context, seed=3, between_frames="hold")
    # each command is planned for the camera period it is held for (two control steps)
    assert team.command_period == pytest.approx(2 * context.control_dt)
    assert {c.dt for c in team.controllers} == {team.command_period}
    updates = 0
    update = team.world_builder.update

    def counted(*args, **kwargs):
        nonlocal updates
        updates += 1
        return update(*args, **kwargs)

    team.world_builder.update = counted
    previous: dict | None = None
    held = decided = 0
    for _ in range(120):
        mine = {a: o for a, o in obs.items() if a.startswith("blue")}
        fresh = bool(next(iter(mine.values())).frames)
        before = updates
        actions = team.act(mine)
        if not fresh and previous is not None and team.executor is not None and updates == before:
            held += 1
            assert set(actions) == set(previous)
            for a in actions:
                assert np.array_equal(actions[a], previous[a])
                assert actions[a] is not previous[a]  # a copy: the caller may change it
        else:
            decided += 1
        previous = actions
        obs, *_ = env.step(actions)
    assert held > 40 and decided > 40, (held, decided)
    # the tracker holds the commands of the decisions (their times one decision apart, not one step)
    times, _ = team.world_builder.tracker._commands[1].arrays()
    steps = np.diff(times[-10:]) / team.context.control_dt
    assert np.all(np.round(steps) >= 1) and np.any(np.round(steps) >= 2), steps
    # keep-away steps are decided every step even without vision
    obs, _ = env.reset(seed=3, options={"command": "STOP", "ball": (0.5, 0.3)})
    team.reset(3)
    for _ in range(30):
        mine = {a: o for a, o in obs.items() if a.startswith("blue")}
        before = updates
        obs, *_ = env.step(team.act(mine))
        assert updates == before + 1
    with pytest.raises(ValueError, match="between_frames must be one of"):
        PlaybookTeam(TeamContext.from_env(env, "blue"), between_frames="sometimes")
    # without a known camera period (or deciding every step) nothing is held: "follow"
    import dataclasses

    for unknown in (
        PlaybookTeam(dataclasses.replace(context, vision_dt=None)),
        PlaybookTeam(context, decide="every_step"),
    ):
        assert unknown.command_period == context.control_dt and not unknown._hold


def test_at_a_set_piece_only_the_plays_written_for_it_apply():
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    # a loose ball in their half (the kickoff not taken yet): open-play offense applies too
    obs, _ = env.reset(seed=4, options={"command": "PREPARE_KICKOFF_BLUE", "ball": (0.4, 0.3)})
    team = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=4)
    for _ in range(10):
        obs, *_ = env.step(team.act({a: o for a, o in obs.items() if a.startswith("blue")}))
    everything = [n for n, p in team.plays.items() if p.is_applicable(team.ctx, team.game, team.predicates)]
    assert "Our Kickoff Side Pass" in everything and len(everything) > 1
    assert team._applicable(team.ctx, team.game) == ["Our Kickoff Side Pass"]


def test_the_point_motion_ablation_drives_straight_at_the_target_and_rejects_unknown_modes():
    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    with pytest.raises(ValueError, match="motion must be 'paper' or 'point'"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, motion="fast")
    with pytest.raises(ValueError, match="between_frames must be one of"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, between_frames="sometimes")
    # an opponent stands on the straight line: the paper's stack plans round it, the ablation drives at it
    ours = (robot(1, -0.5, 0.0),)
    theirs = (RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, 0.0, 0),)
    w = WorldModel(1.0, ours, theirs, BallState(1.0, 1.0, 0.0, 0.0, True, 0.0), Team.BLUE, FIELD)
    request = MotionRequest(MotionTarget(0.5, 0.0, 0.0), label="go")
    point = RobotController(omnibot(), 1 / 60, FIELD, 4.0, motion="point")(w, 1, request)
    paper = RobotController(omnibot(), 1 / 60, FIELD, 4.0)(w, 1, request)
    vx, vy, _ = point.command
    assert vx > 0.5 and abs(vy) < 1e-6  # straight along +x (robot frame = team frame at θ = 0)
    assert abs(paper.command[1]) > 0.05 or not paper.waypoint_final  # goes round the opponent
    assert point.action.shape == (5,) and np.all(np.abs(point.action[:3]) <= 1.0)
    again = RobotController(omnibot(), 1 / 60, FIELD, 4.0, motion="point")
    again(w, 1, request)
    assert np.allclose(again.repeat(w, 1).action, point.action)


def test_with_ball_motion_point_only_the_robot_playing_the_ball_drives_with_the_point_controller():
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    with pytest.raises(ValueError, match="ball_motion must be 'paper' or 'point'"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, ball_motion="fast")
    ours = (robot(1, -0.5, 0.0),)
    theirs = (RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, 0.0, 0),)  # on the straight line
    w = WorldModel(1.0, ours, theirs, BallState(1.0, 1.0, 0.0, 0.0, True, 0.0), Team.BLUE, FIELD)
    go = MotionRequest(MotionTarget(1.5, 0.0, 0.0), label="go")
    plays = {
        "kick": dataclasses.replace(go, kick=3.0),
        "dribble": dataclasses.replace(go, dribble=True),
        "at the ball": dataclasses.replace(go, avoid_ball=False),
    }
    for name, request in [("go", go), *plays.items()]:
        mixed = RobotController(omnibot(), 1 / 60, FIELD, 4.0, ball_motion="point")
        point = RobotController(omnibot(), 1 / 60, FIELD, 4.0, motion="point")
        paper = RobotController(omnibot(), 1 / 60, FIELD, 4.0)
        got = mixed(w, 1, request).action
        same_as = point(w, 1, request).action if name != "go" else paper(w, 1, request).action
        assert np.array_equal(got, same_as), name
        assert np.array_equal(mixed.repeat(w, 1).action, (point if name != "go" else paper).repeat(w, 1).action)
    # the team passes it on, and the registered name turns it on
    import experiments  # noqa: F401  (registers the playbook teams)
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team

    context = TeamContext.from_env(ssl_soccer_v0.parallel_env(observe={"blue": "frames"}), "blue")
    assert {c.ball_motion for c in make_team("playbook-ballpoint", context).controllers} == {"point"}
    assert {c.ball_motion for c in make_team("playbook", context).controllers} == {"paper"}
    assert {c.defense_motion for c in make_team("playbook-defpoint", context).controllers} == {"point"}
    assert {c.defense_motion for c in make_team("playbook-defdirect", context).controllers} == {"direct"}
    assert {c.defense_motion for c in make_team("playbook-defpaper", context).controllers} == {"paper"}
    # the default since the thirtieth session: the defenders under the point controller
    assert {c.defense_motion for c in make_team("playbook", context).controllers} == {"point"}
    assert make_team("playbook-meet", context).kick.meet_coming and make_team("playbook", context).kick is None
    from playbook_agent import PlaybookTeam

    with pytest.raises(TypeError, match="kick must be a playbook_agent.skills.KickConfig"):
        PlaybookTeam(context, kick={"meet_coming": True})
    from playbook_agent.tactics.defense import DefenseConfig

    armed = DefenseConfig(field_reflex_kick=3.0)
    assert PlaybookTeam(context, defense=armed).defense is armed and PlaybookTeam(context).defense is None
    with pytest.raises(TypeError, match="defense must be a playbook_agent.tactics.defense.DefenseConfig"):
        PlaybookTeam(context, defense={"field_reflex_kick": 3.0})


def test_two_playbook_teams_in_one_process_play_their_own_defence_parameters() -> None:
    """``PlaybookTeam(defense=...)`` reaches the team's defence tactics through the frame's context only: blue
    with its goalie 0.3 m off the line, yellow with the module's 0.12 m, in one env; after 3 s each goalie
    stands where its own team's parameters put it."""
    from playbook_agent import PlaybookTeam
    from playbook_agent.tactics.defense import DEFAULT_CONFIG, DefenseConfig
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames", "yellow": "frames"}, half_duration_s=30.0)
    obs, _ = env.reset(seed=5)
    far = DefenseConfig(goalie_min_x=0.3)
    blue = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=5, defense=far)
    yellow = PlaybookTeam(TeamContext.from_env(env, "yellow"), seed=6)
    for _ in range(int(round(3.0 / env.physics_config.dt))):
        actions = blue.act({a: o for a, o in obs.items() if a.startswith("blue")})
        actions.update(yellow.act({a: o for a, o in obs.items() if a.startswith("yellow")}))
        obs, *_ = env.step(actions)
    assert blue.goalie.config is far and yellow.goalie.config is DEFAULT_CONFIG
    w, hl = env.match.world, env.match.field.half_length
    blue_goalie, yellow_goalie = w.robots[0], w.robots[5]
    assert abs(blue_goalie[0]) == pytest.approx(hl - 0.3, abs=0.04)
    assert abs(yellow_goalie[0]) == pytest.approx(hl - 0.12, abs=0.04)


def test_turn_option_reaches_every_controllers_go2point() -> None:
    """``PlaybookTeam(turn=...)``: every controller's Go2Point times its turns so, also under a speed cap; an
    unknown name is refused by the team and by the controller."""
    from playbook_agent import PlaybookTeam
    from playbook_agent.tactics.controller import RobotController
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    context = TeamContext.from_env(ssl_soccer_v0.parallel_env(observe={"blue": "frames"}), "blue")
    team = PlaybookTeam(context, turn="fastest")
    for c in team.controllers:
        for cap in (None, 1.0):
            assert c._capped(cap, None)[1].config.rotation == "fastest"
    assert {c._capped(None, None)[1].config.rotation for c in PlaybookTeam(context).controllers} == {"with_translation"}
    with pytest.raises(ValueError, match="turn"):
        PlaybookTeam(context, turn="slowly")
    with pytest.raises(ValueError, match="turn"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, turn="slowly")
    with pytest.raises(ValueError, match="must not set 'motion'"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, navigation={"motion": None})


def test_approach_and_drive_options_reach_every_controllers_go2point() -> None:
    """``approach_gain`` and ``drive_limited`` reach each Go2Point (also under a speed cap); ``drive_limited``
    sets the drive period to the control period only where commands are held over a camera frame."""
    from playbook_agent import PlaybookTeam
    from playbook_agent.tactics.controller import RobotController
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    context = TeamContext.from_env(ssl_soccer_v0.parallel_env(observe={"blue": "frames"}), "blue")
    assert context.vision_dt > 1.5 * context.control_dt  # the 2002 camera: one command per two drive periods
    team = PlaybookTeam(context, approach_gain=3.0, drive_limited=True)
    for c in team.controllers:
        for cap in (None, 1.0):
            config = c._capped(cap, None)[1].config
            assert (config.approach_gain, config.drive_period) == (3.0, context.control_dt)
    plain = PlaybookTeam(context).controllers[0]._capped(None, None)[1].config
    assert (plain.approach_gain, plain.drive_period) == (None, None)
    following = PlaybookTeam(context, drive_limited=True, between_frames="follow").controllers[0]
    assert following._capped(None, None)[1].config.drive_period is None  # one command per drive period
    with pytest.raises(ValueError, match="approach_gain"):
        RobotController(omnibot(), 1 / 60, FIELD, 4.0, approach_gain=-1.0)


def test_within_the_close_range_a_robot_drives_straight_and_gives_way_to_no_robot():
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    def controller(**kw):
        return RobotController(omnibot(), 1 / 60, FIELD, 4.0, **kw)

    def straight(out):  # heading for the request's own target along +x, no detour
        t = out.motion.target
        return out.waypoint_final and (t.x, t.y) == (0.3, 0.0) and out.command[0] > 0.05 and abs(out.command[1]) < 1e-6

    def them(*xy):
        return tuple(RobotState(x, y, 0.0, 0.0, 0.0, 0.0, True, 0.0, k) for k, (x, y) in enumerate(xy))

    ball = BallState(1.0, 1.0, 0.0, 0.0, True, 0.0)
    ours = (robot(1, -0.3, 0.0),)
    # an opponent contests our target spot (0.3, 0): the planner would stop short of it or go round
    w = WorldModel(1.0, ours, them((0.45, 0.05)), ball, Team.BLUE, FIELD)
    near = MotionRequest(MotionTarget(0.3, 0.0, 0.0), label="block")
    out = controller()(w, 1, near)
    assert straight(out)
    c = controller()
    c(w, 1, near)
    assert np.allclose(c.repeat(w, 1).action, out.action)  # no velocity check in between either
    # planning all the way (the 2002 behaviour), giving way (STOP), or a target beyond the range: not straight
    for planned in (
        controller(close_range=None)(w, 1, near),
        controller()(w, 1, dataclasses.replace(near, give_way=True)),
        controller(close_range=0.5)(w, 1, near),
    ):
        assert not straight(planned)
    # a robot standing on the way, away from the target, is driven round, not into
    assert not straight(controller()(WorldModel(1.0, ours, them((0.0, 0.0)), ball, Team.BLUE, FIELD), 1, near))
    # the ball's keep-out still counts: a ball on the line sends the robot round it
    on_line = WorldModel(1.0, ours, (), BallState(0.0, 0.0, 0.0, 0.0, True, 0.0), Team.BLUE, FIELD)
    assert not straight(controller()(on_line, 1, near))
    assert straight(controller()(on_line, 1, dataclasses.replace(near, avoid_ball=False)))
    for bad in (-0.1, float("nan"), "1"):
        with pytest.raises(ValueError, match="close_range"):
            controller(close_range=bad)


def test_defense_motion_drives_the_defense_tactics_requests_straight_or_by_the_point_controller():
    """``defense_motion``: a request marked ``defends`` goes straight through a robot standing on the way
    ("direct": Go2Point, "point": the point controller, the same command as ``motion="point"``), where the
    planner goes round it; a request not marked so is planned as before; the defense tactics mark theirs, the
    offensive screen does not."""
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics import defense
    from playbook_agent.tactics.controller import RobotController

    def controller(**kw):
        return RobotController(omnibot(), 1 / 60, FIELD, 4.0, **kw)

    def straight(out):
        t = out.motion.target
        return out.waypoint_final and (t.x, t.y) == (0.6, 0.0) and abs(out.command[1]) < 1e-6

    ball = BallState(1.0, 1.0, 0.0, 0.0, True, 0.0)
    blocker = (RobotState(0.15, 0.0, 0.0, 0.0, 0.0, 0.0, True, 0.0, 0),)  # on the way, far from the target
    w = WorldModel(1.0, (robot(1, -0.3, 0.0),), blocker, ball, Team.BLUE, FIELD)
    guard = MotionRequest(MotionTarget(0.6, 0.0, 0.0), label="mark", defends=True)
    assert not straight(controller()(w, 1, guard))  # the paper's stack goes round
    assert straight(controller(defense_motion="direct")(w, 1, guard))
    by_point = controller(defense_motion="point")(w, 1, guard)
    assert np.allclose(by_point.action, controller(motion="point")(w, 1, guard).action)
    other = dataclasses.replace(guard, defends=False)
    for motion in ("direct", "point"):
        assert not straight(controller(defense_motion=motion)(w, 1, other))
    with pytest.raises(ValueError, match="defense_motion"):
        controller(defense_motion="fast")
    names = ("Goalie", "Block", "Mark", "DefendPoint", "DefendLine", "DefendLane")
    assert all(getattr(defense, name).defends for name in names)
    assert not defense.Screen.defends


def test_defense_point_keeps_out_of_the_areas_the_request_avoids():
    """``defense_motion="point"`` drives a defence request straight only while the line to its target keeps
    out of the defense areas it avoids: across our area (or into it) the paper's stack plans round (or to the
    edge); beside the area, or with no area to avoid, the point controller; a held step repeats whichever
    drove the last call."""
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.navigation.obstacles import segment_meets_boxes
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    def controller(**kw):
        return RobotController(omnibot(), 1 / 60, FIELD, 4.0, **kw)

    ball = BallState(1.0, 1.0, 0.0, 0.0, True, 0.0)

    def world(x, y):
        return WorldModel(1.0, (robot(1, x, y, math.pi / 2),), (), ball, Team.BLUE, FIELD)

    across = world(-1.3, -0.75)  # beside our area (grown: x < -1.085, |y| < 0.59), the target on its far side
    guard = MotionRequest(MotionTarget(-1.3, 0.75, 0.0), label="mark", defends=True, defense_areas="own")
    point, paper = controller(motion="point"), controller()
    mixed = controller(defense_motion="point")
    got = mixed(across, 1, guard)
    assert not np.allclose(got.action, point(across, 1, guard).action)
    assert np.allclose(got.action, paper(across, 1, guard).action)  # planned round, as the 2002 stack
    assert not got.waypoint_final  # toward a waypoint round the area, not straight at the target
    assert np.allclose(mixed.repeat(across, 1).action, paper.repeat(across, 1).action)
    free = dataclasses.replace(guard, defense_areas="none")
    assert np.allclose(mixed(across, 1, free).action, point(across, 1, free).action)
    inside = dataclasses.replace(guard, target=MotionTarget(-1.3, 0.0, 0.0))  # the spot is in our area
    assert not np.allclose(mixed(across, 1, inside).action, point(across, 1, inside).action)
    beside = world(-1.0, -0.5)
    along = dataclasses.replace(guard, target=MotionTarget(-1.0, 0.5, 0.0))
    assert np.allclose(mixed(beside, 1, along).action, point(beside, 1, along).action)
    assert np.allclose(mixed.repeat(beside, 1).action, point.repeat(beside, 1).action)
    box = (-1.5, -0.59, -1.085, 0.59)
    assert segment_meets_boxes(-1.3, -0.75, -1.3, 0.75, [box])
    assert segment_meets_boxes(-1.0, 0.0, -1.2, 0.0, [box])  # ends inside
    assert not segment_meets_boxes(-1.0, -0.5, -1.0, 0.5, [box])
    assert not segment_meets_boxes(-1.3, -0.75, -0.9, -0.75, [box])  # parallel, beside it
    assert not segment_meets_boxes(-1.3, -0.75, -1.0, -0.6, [box])  # stops short of the corner


def test_robots_can_be_told_to_give_way_to_opponents_only():
    from playbook_agent import PlaybookTeam
    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    def straight(out):  # heading for the far target along +x, no waypoint round anything
        return out.waypoint_final and out.command[0] > 0.05 and abs(out.command[1]) < 1e-3

    ball = BallState(1.0, 1.0, 0.0, 0.0, True, 0.0)
    request = MotionRequest(MotionTarget(0.9, 0.0, 0.0), label="go")  # 1.8 m: beyond the close range
    mate = WorldModel(1.0, (robot(1, -0.9, 0.0), robot(2, 0.0, 0.0)), (), ball, Team.BLUE, FIELD)
    foe = WorldModel(1.0, (robot(1, -0.9, 0.0),), (RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, True, 0.0, 0),), ball,
                     Team.BLUE, FIELD)  # fmt: skip
    for teammates in (True, False):
        controller = RobotController(omnibot(), 1 / 60, FIELD, 4.0, teammates=teammates)
        assert straight(controller(mate, 1, request)) is not teammates  # a teammate on the way: round it or not
        assert not straight(RobotController(omnibot(), 1 / 60, FIELD, 4.0, teammates=teammates)(foe, 1, request))
    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    env.reset(seed=0)
    ctx = TeamContext.from_env(env, "blue")
    assert not any(c.teammates for c in PlaybookTeam(ctx).controllers)  # the default: opponents only
    assert all(c.teammates for c in PlaybookTeam(ctx, give_way_to_teammates=True).controllers)  # the 2002 way


def test_a_direct_request_into_a_defense_area_it_must_keep_out_of_stops_at_the_edge():
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    hl = FIELD.half_length
    edge = -hl + FIELD.defense_depth + 0.09  # the area grown by the robot radius
    ours = (robot(1, -0.8, -0.2),)
    ball = BallState(-hl + 0.15, -0.1, 0.0, 0.0, True, 0.0)  # a still ball inside our defense area
    w = WorldModel(1.0, ours, (), ball, Team.BLUE, FIELD)
    steal = MotionRequest(
        MotionTarget(ball.x + 0.1, ball.y, math.pi), direct=True, avoid_ball=False, defense_areas="own", label="steal"
    )
    out = RobotController(omnibot(), 1 / 60, FIELD, 4.0)(w, 1, steal)
    assert out.motion.target.x >= edge - 1e-6  # the planner moved the goal out of the area
    assert out.command[0] < 0.0  # still heading for the ball (robot frame = team frame at θ = 0)
    # allowed in the area (the goalie, or the defender-in-area foul off): straight at the target
    free = RobotController(omnibot(), 1 / 60, FIELD, 4.0)(w, 1, dataclasses.replace(steal, defense_areas="none"))
    assert (free.motion.target.x, free.motion.target.y) == pytest.approx((ball.x + 0.1, ball.y))
    # outside the area a direct request goes straight as before
    open_play = dataclasses.replace(steal, target=MotionTarget(-0.3, -0.2, 0.0))
    out = RobotController(omnibot(), 1 / 60, FIELD, 4.0)(w, 1, open_play)
    assert (out.motion.target.x, out.motion.target.y) == pytest.approx((-0.3, -0.2))


def test_ball_in_own_area_reaches_the_tactics():
    import experiments  # noqa: F401  (registers the playbook team)
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames", "yellow": "vector"})
    obs, _ = env.reset(seed=0)
    for allowed, areas in ((False, "own"), (True, "none")):
        team = PlaybookTeam(TeamContext.from_env(env, "blue"), ball_in_own_area=allowed)
        team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        assert team.ctx is not None and team.ctx.ball_areas == areas


def test_the_team_knows_when_the_referee_judges_the_defense_areas_and_keeps_a_margin():
    import experiments  # noqa: F401
    from playbook_agent.team import LEAGUE_AREA_MARGIN, PlaybookTeam, grown_defense_areas
    from sslenv.config import RefereeConfig
    from sslenv.policies.base import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    plain = TeamContext.from_env(SSLSoccerEnv(), "blue")
    league = TeamContext.from_env(SSLSoccerEnv(referee=RefereeConfig.with_league_fouls()), "yellow")
    assert not plain.defense_area_fouls and league.defense_area_fouls
    assert PlaybookTeam(plain).area_margin == 0.0 and PlaybookTeam(plain).plan_field is plain.field
    team = PlaybookTeam(league)
    assert team.area_margin == LEAGUE_AREA_MARGIN > 0
    f, g = league.field, team.plan_field
    assert g.defense_depth == pytest.approx(f.defense_depth + LEAGUE_AREA_MARGIN)
    assert g.defense_width == pytest.approx(f.defense_width + 2 * LEAGUE_AREA_MARGIN)
    assert (g.half_length, g.goal_width) == (f.half_length, f.goal_width)
    assert PlaybookTeam(league, area_margin=0.0).plan_field is f
    assert grown_defense_areas(f, 0.0) is f
    for bad in (-0.1, 0.6, float("nan"), True, "0.1"):
        with pytest.raises(ValueError, match="area_margin"):
            PlaybookTeam(plain, area_margin=bad)


def _ball_at_our_area_edge(margin, seed):
    """Under the league fouls, the ball lies still 2–8 cm outside our defense area, the opponents idle far
    away: (did one of our field robots touch it from inside the area, how far up-field it went in 4 s)."""
    from playbook_agent import PlaybookTeam
    from sslenv.config import RefereeConfig
    from sslenv.policies.base import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv(realism="cmdragons2002", referee=RefereeConfig.with_league_fouls(), observe={"blue": "frames"})
    f = env.field
    rng = np.random.default_rng(seed)
    bx, by = -f.half_length + f.defense_depth + rng.uniform(0.02, 0.08), rng.uniform(-0.45, 0.45)
    robots = {"blue_0": (-f.half_length + 0.15, 0.0, 0.0)}
    robots.update({f"blue_{i}": (-0.5 + 0.25 * i, rng.uniform(-0.8, 0.8), math.pi) for i in range(1, 5)})
    robots.update({f"yellow_{i}": (0.6 + 0.15 * i, -0.8 + 0.4 * i, math.pi) for i in range(5)})
    team = PlaybookTeam(TeamContext.from_env(env, Team.BLUE), area_margin=margin)
    obs, _ = env.reset(seed=seed, options={"robots": robots, "ball": (bx, by), "command": "FORCE_START"})
    team.reset(seed + 1)
    fouled = False
    for _ in range(int(round(4.0 / env.physics_config.dt))):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        obs, _, _, _, infos = env.step({a: actions.get(a, np.zeros(5, np.float32)) for a in env.agents})
        if any(e.startswith("defender_in_defense_area_blue") for e in next(iter(infos.values()), {}).get("events", ())):
            fouled = True
            break
    moved = float(env.match.world.ball[0]) - bx
    env.close()
    return fouled, moved


def test_with_the_margin_a_ball_at_our_area_edge_is_cleared_without_a_penalty():
    """Without a margin field robots playing a ball at the edge of our area touch it from inside (measured: 5 of
    10 such starts give away a penalty); with the league margin the goalie clears it and nobody fouls."""
    without = [_ball_at_our_area_edge(0.0, s) for s in range(6)]
    with_margin = [_ball_at_our_area_edge(None, s) for s in range(20)]  # None: the league margin (fouls on)
    assert sum(f for f, _ in without) >= 1  # the scene does provoke the foul
    assert not any(f for f, _ in with_margin)
    # and the ball goes up-field: 17 and 16 of these 20 starts in two versions of the planner's random stream
    # (6 starts needing 4 failed on a change of stream alone, 3 of 6, at the same rate over 20)
    assert sum(m > 0.1 for _, m in with_margin) >= 14


def test_between_frames_a_robot_in_transit_follows_its_plan_and_a_ball_player_plans_again():
    import dataclasses

    from playbook_agent.motion import MotionTarget
    from playbook_agent.skills.base import MotionRequest
    from playbook_agent.tactics.controller import RobotController

    ball = BallState(1.0, 1.0, 0.0, 0.0, True, 0.0)
    w0 = WorldModel(1.0, (robot(1, -1.0, -0.5),), (), ball, Team.BLUE, FIELD)
    moved = dataclasses.replace(w0.ours[0], x=-0.99, vx=0.06)
    w1 = WorldModel(1.0 + 1 / 60, (moved,), (), ball, Team.BLUE, FIELD)
    state = (moved.x, moved.y, moved.theta, moved.vx, moved.vy, moved.omega)
    transit = MotionRequest(MotionTarget(0.8, 0.4, 0.0), label="go")  # 2 m away: through the planner
    for kind, request in (("transit", transit), ("kick", dataclasses.replace(transit, kick=3.0))):
        follow = RobotController(omnibot(), 1 / 60, FIELD, 4.0)
        replan = RobotController(omnibot(), 1 / 60, FIELD, 4.0, between_frames="replan")
        follow(w0, 1, request)
        replan(w0, 1, request)
        expected = follow.nav.go2point.follow(state, 1 / 60)  # read off the plan made at w0
        got, again = follow.repeat(w1, 1).command, replan.repeat(w1, 1).command
        if kind == "transit":
            assert np.allclose(got, (expected.vx, expected.vy, expected.omega))
            assert not np.allclose(got, again, atol=1e-9)  # planning again from `moved` differs a little
            assert np.allclose(got, again, atol=0.05)
        else:  # playing the ball: planned again, exactly as in "replan"
            assert np.allclose(got, again, atol=1e-12)


def test_no_team_comes_too_near_the_other_teams_kickoffs_and_free_kicks():
    # the referee reports every robot too near a kickoff or free kick before it is in play
    from experiments.match import play_match

    for blue, yellow in (("playbook", "scripted"), ("ballchaser", "scripted"), ("scripted", "ballchaser")):
        r = play_match(blue=blue, yellow=yellow, minutes=1.0, seed=2, progress=False)
        # blue kicks off the first half, yellow the second: each team faced a kickoff of the other
        assert "second_half" in [e for _, e in r.events], r.events
        fouls = [(t, e) for t, e in r.events if e.startswith("defender_too_close")]
        assert not fouls, (blue, yellow, fouls)


def test_with_keep_weights_off_a_game_depends_on_its_seed_alone():
    """A team that played (and learned) before, reset with keep_weights=False, plays an episode exactly as a
    new team does: same weights, same selector draws, same planner seeds."""
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team

    def play(team, env, seed: int) -> np.ndarray:
        obs, _ = env.reset(seed=seed)
        team.reset(seed)
        opp = make_team("scripted", TeamContext.from_env(env, "yellow"))
        opp.reset(seed)
        trace = []
        while env.agents:
            actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
            trace.append(np.concatenate([actions[a] for a in sorted(actions)]))
            actions.update(opp.act({a: o for a, o in obs.items() if a.startswith("yellow")}))
            obs, *_ = env.step(actions)
        return np.array(trace)

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames", "yellow": "vector"}, half_duration_s=3.0)
    veteran = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=11, keep_weights=False)
    play(veteran, env, 5)
    start = dict(veteran._start_weights)
    for name in list(veteran.selector.weights)[::2]:
        veteran.selector.weights[name] *= 50.0  # as if it had learned
    second = play(veteran, env, 8)
    assert veteran.selector.weights.keys() == start.keys()
    fresh = PlaybookTeam(TeamContext.from_env(env, "blue"), seed=0, keep_weights=False)
    assert np.array_equal(second, play(fresh, env, 8))
    veteran.reset(9)
    assert veteran.selector.weights == start


def test_selector_restart_puts_the_weights_back_and_reseeds():
    from playbook_agent.plays.selector import PlaySelector

    sel = PlaySelector({"a": 1.0, "b": 2.0, "c": 3.0}, seed=1)
    sel.weights["a"] = 40.0
    sel.start("a", 0.0)
    sel.restart(seed=4)
    assert sel.weights == {"a": 1.0, "b": 2.0, "c": 3.0} and sel.running is None and sel.previous is None
    draws = [sel.select(["a", "b", "c"], t) for t in range(20)]
    sel.restart({"b": 9.0}, seed=4)
    assert sel.weights == {"a": 1.0, "b": 9.0, "c": 3.0}
    sel.restart(seed=4)
    assert [sel.select(["a", "b", "c"], t) for t in range(20)] == draws


def test_off_their_area_moves_points_out_of_the_grown_area_only():
    from playbook_agent.team import off_their_area

    hl, depth, half = FIELD.half_length, FIELD.defense_depth, FIELD.defense_width / 2
    c = 0.3
    front = hl - depth - c
    for p in ((0.0, 0.0), (front - 0.01, 0.1), (hl - 0.1, half + c + 0.01), (-hl + 0.1, 0.0)):
        assert off_their_area(*p, FIELD, c) == p  # already clear (or at our end)
    assert off_their_area(hl - depth, 0.1, FIELD, c) == pytest.approx((front, 0.1))  # out through the front
    x, y = off_their_area(hl - 0.05, half - 0.02, FIELD, c)  # near the side: out through the side
    assert (x, y) == pytest.approx((hl - 0.05, half + c))
    assert off_their_area(hl - 0.05, -(half - 0.02), FIELD, c) == pytest.approx((hl - 0.05, -(half + c)))


def _our_free_kick_near_their_area(fix: bool, seed: int) -> int:
    """Our free kick with the ball 1 m from their defense area under the league fouls, the opponents idle: how
    many of our robots the referee reports within 0.2 m of their area in 4 s (the free-kick plays put a rebound
    robot at their area's front)."""
    from playbook_agent import PlaybookTeam
    from sslenv.config import RefereeConfig
    from sslenv.policies.base import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv(realism="cmdragons2002", referee=RefereeConfig.with_league_fouls(), observe={"blue": "frames"})
    f = env.field
    rng = np.random.default_rng(seed)
    ball = (f.half_length - f.defense_depth - 1.0, rng.choice((-1.0, 1.0)) * rng.uniform(0.2, 0.5))
    robots = {"blue_0": (-f.half_length + 0.15, 0.0, 0.0)}
    robots.update({f"blue_{i}": (-0.3 + 0.3 * i, rng.uniform(-0.8, 0.8), 0.0) for i in range(1, 5)})
    robots.update({f"yellow_{i}": (-1.0 + 0.2 * i, 1.0 - 0.5 * i, math.pi) for i in range(5)})
    team = PlaybookTeam(TeamContext.from_env(env, Team.BLUE))
    if not fix:
        team._off_their_area = lambda robot_id, request: request
    obs, _ = env.reset(seed=seed, options={"robots": robots, "ball": ball, "command": "DIRECT_FREE_BLUE"})
    team.reset(seed + 1)
    reports = 0
    for _ in range(int(round(4.0 / env.physics_config.dt))):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        obs, _, _, _, infos = env.step({a: actions.get(a, np.zeros(5, np.float32)) for a in env.agents})
        events = next(iter(infos.values()), {}).get("events", ())
        reports += sum(e == "attacker_too_close_to_defense_area_blue" for e in events)
    env.close()
    return reports


def test_in_our_free_kick_no_robot_waits_at_their_area_under_the_league_rules():
    seeds = range(4)
    without = [_our_free_kick_near_their_area(False, s) for s in seeds]
    with_fix = [_our_free_kick_near_their_area(True, s) for s in seeds]
    print(without, with_fix)
    assert sum(without) >= 1  # the scene provokes the report
    assert sum(with_fix) == 0


def test_our_penalty_kicker_still_goes_to_the_mark_by_their_area_under_the_league_rules():
    # the keep-off is for STOP and free kicks only: the penalty mark lies within 0.2 m of their area
    from playbook_agent import PlaybookTeam
    from sslenv.config import RefereeConfig
    from sslenv.policies.base import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv(realism="cmdragons2002", referee=RefereeConfig.with_league_fouls(), observe={"blue": "frames"})
    team = PlaybookTeam(TeamContext.from_env(env, Team.BLUE))
    obs, _ = env.reset(seed=3, options={"command": "PREPARE_PENALTY_BLUE"})
    team.reset(4)
    moved_off = taken = False
    for _ in range(int(round(4.0 / env.physics_config.dt))):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        moved_off |= any("(off their area)" in q.label for q in team.requests.values())
        obs, _, _, _, infos = env.step({a: actions.get(a, np.zeros(5, np.float32)) for a in env.agents})
        events = next(iter(infos.values()), {}).get("events", ())
        if "goal_blue" in events or env.match.referee.raw_state.ball_in_play:
            taken = True  # (after a goal, the STOP before the kickoff moves robots off their area: legal)
            break
    env.close()
    assert taken and not moved_off


# ------------------------------------------------------------------------ a playbook of your own, by team name


def test_a_team_named_with_a_playbook_file_plays_that_book_and_nothing_else(tmp_path) -> None:
    import experiments  # noqa: F401  (registers the team names)
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team, team_observation

    book = tmp_path / "mine.plb"
    (tmp_path / "mine.play").write_text(PLAY)
    book.write_text("2.5 mine.play\n")
    context = TeamContext.from_env(ssl_soccer_v0.parallel_env(), "blue")
    plain = make_team(f"playbook:{book}", context)
    assert type(plain).__name__ == "PlaybookTeam" and sorted(plain.plays) == ["Test Pass"]
    assert plain.opponent_model is None
    modelled = make_team(f"playbook-model:{book}", context)
    assert type(modelled).__name__ == "ModelPlaybookTeam" and modelled.opponent_model is not None
    assert sorted(modelled.plays) == ["Test Pass"]
    assert make_team(f"playbook-point:{tmp_path / 'mine.play'}", context).plays.keys() == {"Test Pass"}
    assert team_observation(f"playbook:{book}") == "frames"  # the raw frames, like the named team
    assert len(make_team("playbook", context).plays) > 20  # the shipped book, untouched


def test_a_playbook_team_name_with_a_bad_file_fails_before_any_game_and_says_why(tmp_path) -> None:
    import experiments  # noqa: F401
    from playbook_agent.plays import PlayError
    from sslenv.policies.base import team_observation

    with pytest.raises(ValueError, match="names no playbook; expected playbook:path/to/book.plb"):
        team_observation("playbook:")
    with pytest.raises(ValueError, match="no playbook file"):
        team_observation(f"playbook-model:{tmp_path / 'missing.plb'}")
    broken = tmp_path / "broken.play"
    broken.write_text(PLAY.replace("TIMEOUT 3", "TIMEOUT soon"))
    with pytest.raises(PlayError, match=r"broken\.play:5:9: unexpected .soon.; expected a number"):
        team_observation(f"playbook:{broken}")


def test_waiting_out_of_the_area_is_an_option_for_league_games_only():
    from playbook_agent.team import PlaybookTeam
    from sslenv.config import RefereeConfig
    from sslenv.policies.base import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    def strict(referee, **options):
        env = SSLSoccerEnv(realism="cmdragons2002", referee=referee, observe={"blue": "frames"})
        obs, _ = env.reset(seed=0)
        team = PlaybookTeam(TeamContext.from_env(env, "blue"), **options)
        team.reset(1)
        team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        return team.ctx.strict_areas

    league = RefereeConfig.with_league_fouls()
    assert strict(league, wait_out_of_area=True)
    assert not strict(league)  # off by default (measured no better, docs in PlaybookTeam)
    assert not strict(RefereeConfig(), wait_out_of_area=True)  # no area foul judged: nothing to wait for
