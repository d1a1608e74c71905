"""The opponent model in the playbook (issue 7): predicates, tactic targets, prediction, the team's pipeline."""

from __future__ import annotations

import math

import numpy as np
import pytest

from playbook_agent.opponent_model import OpponentModel, summarize
from playbook_agent.plays import parse_plays
from playbook_agent.plays.predicates import GameState, PredicateState, evaluate_condition
from playbook_agent.tactics import TacticContext, make_tactic
from playbook_agent.tactics.positioning import scoring_frame
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.robots import omnibot
from sslenv.types import Team

FIELD = get_field("cmdragons2002")


def _world(t: float, theirs, ball=(0.3, 0.0), ours=((-0.5, 0.0),)) -> WorldModel:
    them = tuple(RobotState(x, y, 0.0, vx, vy, 0.0, True, 0.0, k) for k, (x, y, vx, vy) in enumerate(theirs))
    us = tuple(RobotState(x, y, 0.0, 0.0, 0.0, 0.0, True, 0.0, k) for k, (x, y) in enumerate(ours))
    return WorldModel(t, us, them, BallState(ball[0], ball[1], 0.0, 0.0, True, 0.0), Team.BLUE, FIELD)


def _static_then_summary(seconds: float = 30.0, spot=(0.9, 0.35), speed: float = 1.2):
    """A model of an opponent with a static robot at ``spot`` and a shuttling one (up to ``speed``)."""
    model = OpponentModel(FIELD, name="test")
    dt = 1 / 60
    for k in range(int(seconds / dt)):
        t = k * dt
        y = 0.6 * math.sin(t * speed / 0.6)
        vy = speed * math.cos(t * speed / 0.6)
        model.update(_world(t, [(spot[0], spot[1], 0.0, 0.0), (-0.3, y, 0.0, vy)]))
    return model, summarize(model)


def _ctx(world: WorldModel, summary=None, **kw) -> TacticContext:
    return TacticContext(world=world, field=FIELD, specs={0: omnibot()}, opponent=summary, **kw)


def test_opponent_predicates_are_false_without_a_model_and_follow_the_summary():
    model, summary = _static_then_summary()
    world = _world(30.0, [(0.9, 0.35, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)])
    (play,) = parse_plays("PLAY p\nAPPLICABLE opp_static_positions\nROLE 1 stop\n")
    game = GameState()
    assert not evaluate_condition(play.applicable, _ctx(world), game, PredicateState())
    assert summary.predicates()["opp_static_positions"]
    assert evaluate_condition(play.applicable, _ctx(world, summary), game, PredicateState())
    # too little data: still false
    _, early = _static_then_summary(seconds=5.0)
    assert not early.predicates()["opp_model_ready"]
    assert not evaluate_condition(play.applicable, _ctx(world, early), game, PredicateState())


def test_disrupt_static_stands_between_the_static_spot_and_the_ball_from_the_model():
    _, summary = _static_then_summary(spot=(0.9, 0.35))
    ball = (0.2, -0.3)
    # now the static robot has stepped away (say, to challenge): the model still knows its spot
    world = _world(30.0, [(0.5, -0.6, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)], ball=ball, ours=((0.0, 0.0),))
    t = make_tactic("disrupt_static", 0.25)
    spot = t.target_point(_ctx(world, summary), 0)
    ux, uy = ball[0] - 0.9, ball[1] - 0.35
    n = math.hypot(ux, uy)
    assert spot == pytest.approx((0.9 + 0.25 * ux / n, 0.35 + 0.25 * uy / n), abs=0.06)
    # without the model: the opponent nearest their goal now
    plain = t.target_point(_ctx(world), 0)
    assert math.hypot(plain[0] - 0.5, plain[1] + 0.6) == pytest.approx(0.25, abs=0.02)


def test_block_lane_and_guard_attack_side_use_the_model_and_fall_back_without_it():
    model, summary = _static_then_summary()
    world = _world(30.0, [(0.9, 0.35, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)], ball=(0.5, 0.8), ours=((-0.8, 0.0),))
    lane = summary.lane_our_half
    assert lane is not None and abs(lane[0] + 0.3) <= 0.1  # the shuttle runs along x = -0.3
    spot = make_tactic("block_lane").target_point(_ctx(world, summary), 0)
    assert spot == pytest.approx(lane[:2], abs=0.02)
    fallback = make_tactic("block_lane").target_point(_ctx(world), 0)
    assert math.hypot(fallback[0] + FIELD.half_length, fallback[1]) == pytest.approx(1.0, abs=0.02)
    guard = make_tactic("guard_attack_side")
    assert guard.side(_ctx(world)) == 1.0  # no model: the ball's side
    spot = guard.target_point(_ctx(world), 0)
    assert spot[0] < -FIELD.half_length + 1.2 and spot[1] > 0.2


def test_the_models_speed_estimate_reaches_the_pass_and_intercept_estimates():
    slow = _ctx(_world(0.0, [(0.0, 0.3, 0.0, 0.0)]), opponent_speed=0.8, opponent_accel=1.0)
    default = _ctx(_world(0.0, [(0.0, 0.3, 0.0, 0.0)]))
    fs, fd = scoring_frame(slow), scoring_frame(default)
    assert (fs.opp_speed, fs.opp_accel) == (0.8, 1.0) and fd.opp_speed == 2.0
    from playbook_agent.tactics.positioning import pass_safeties

    points = np.array([[0.8, 0.0], [0.6, 0.6]])
    assert (pass_safeties(fs, points) >= pass_safeties(fd, points)).all()
    assert (pass_safeties(fs, points) > pass_safeties(fd, points)).any()  # a slow opponent intercepts less


def test_the_team_collects_the_model_uses_its_speed_and_saves_it(tmp_path):
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    obs, _ = env.reset(seed=2, options={"command": "FORCE_START"})
    ctx = TeamContext.from_env(env, "blue")
    team = PlaybookTeam(ctx, seed=2, opponent_model=True, model_dir=tmp_path, opponent="them", model_period_s=0.5)
    plain = PlaybookTeam(ctx, seed=2)
    assert plain.opponent_model is None and plain.opponent_summary is None
    for _ in range(90):
        mine = {a: o for a, o in obs.items() if a.startswith("blue")}
        actions = team.act(mine)
        obs, *_ = env.step(actions)
    assert team.opponent_model.observed_seconds() > 1.0
    assert team.opponent_summary is not None and team.ctx.opponent is team.opponent_summary
    assert team.ctx.opponent_speed == 2.0  # not confident yet: the default model
    path = team.save_model()
    assert path is not None and path.exists()
    again = PlaybookTeam(ctx, seed=2, opponent_model=True, model_dir=tmp_path, opponent="them")
    assert again.opponent_model.observed_seconds() == pytest.approx(team.opponent_model.observed_seconds())
    with pytest.raises(TypeError, match="opponent_model"):
        PlaybookTeam(ctx, opponent_model="yes")


def test_model_plays_first_prefers_the_plays_written_for_a_finding_of_the_model():
    from playbook_agent import PlaybookTeam
    from playbook_agent.plays.playbook import Playbook
    from playbook_agent.team import _names_model_finding
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    plays = parse_plays(
        "PLAY general\nAPPLICABLE offense\nROLE 1 stop\n"
        "PLAY ready only\nAPPLICABLE opp_model_ready\nROLE 1 stop\n"
        "PLAY for statics\nAPPLICABLE offense opp_static_positions\nROLE 1 stop\n"
        "PLAY not statics\nAPPLICABLE !opp_static_positions\nROLE 1 stop\n"
    )
    assert [_names_model_finding(p) for p in plays] == [False, False, True, False]
    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    env.reset(seed=0)
    ctx = TeamContext.from_env(env, "blue")
    book = Playbook(tuple(plays), (1.0,) * len(plays))
    _, summary = _static_then_summary()
    world = _world(30.0, [(0.9, 0.35, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)], ball=(0.5, 0.0))
    game = GameState()
    for first, expected in ((False, {"general", "ready only", "for statics"}), (True, {"for statics"})):
        team = PlaybookTeam(ctx, playbook=book, model_plays_first=first)
        assert set(team._applicable(_ctx(world, summary), game)) == expected
    # without what the model found, the general plays as usual
    team = PlaybookTeam(ctx, playbook=book, model_plays_first=True)
    assert set(team._applicable(_ctx(world), game)) == {"general", "not statics"}


def _default_with_swarm():
    """The default book plus plays/defense/swarm.play (left out of it)."""
    from playbook_agent.plays import load_playbook, load_plays
    from playbook_agent.plays.playbook import Playbook

    return Playbook.of([*load_playbook("plays/default.plb"), *load_plays("plays/defense/swarm.play")])


def test_the_default_books_model_plays_answer_what_the_model_found():
    """playbook-model (model plays first) with the default book: statics with a single chaser the overload
    plays, an attack side the guard, circle defenders with a single chaser the rebound attack — and the plain
    team none of them; a swarm the general plays (the swarm plays are in a file of their own)."""
    from types import SimpleNamespace

    import experiments  # noqa: F401  (registers the teams)
    from playbook_agent import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team

    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    env.reset(seed=0)
    ctx = TeamContext.from_env(env, "blue")
    model_team, plain = make_team("playbook-model", ctx), make_team("playbook", ctx)
    ready = {"opp_model_ready": True}

    def summary(**flags):
        every = {k: False for k in ("opp_static_positions", "opp_circle_defense", "opp_attacks_left")}
        every.update(ready, **flags)
        return SimpleNamespace(predicates=lambda: every, observed_seconds=60.0, min_seconds=20.0, roles=None)

    swarm = summary(opp_swarms_ball=True, opp_attacks_right=True)
    statics = summary(opp_static_positions=True, opp_single_chaser=True, opp_attacks_right=True)
    circles = summary(opp_circle_defense=True, opp_single_chaser=True)
    theirs = [(0.9, 0.35, 0.0, 0.0), (0.2, -0.6, 0.0, 0.0)]
    cases = [
        (statics, (0.8, 0.0), {"Overload Against Statics", "Loose Ball Overload"}),
        (statics, (-0.6, 0.0), {"Guard Their Attack Side"}),
        (circles, (0.3, 0.0), {"Circle Rebound Attack"}),  # circle defenders, one chaser: our ball up-field
    ]
    for s, ball, expected in cases:
        world = _world(30.0, theirs, ball=ball, ours=((-1.2, 0.0), (-0.9, 0.5)))
        assert set(model_team._applicable(_ctx(world, s), GameState())) == expected, (ball, expected)
        general = set(plain._applicable(_ctx(world), GameState()))
        assert general and not general & expected
    # the swarm plays are out of the default book (plays/defense/swarm.play): a swarm gets the general plays,
    # and with that file included, the swarm plays
    with_swarm = PlaybookTeam(ctx, playbook=_default_with_swarm(), opponent_model=True, model_plays_first=True)
    for ball, expected in (((-0.6, 0.0), {"Swarm Defense"}), ((0.3, 0.0), {"Swarm Outlet"})):
        world = _world(30.0, theirs, ball=ball, ours=((-1.2, 0.0), (-0.9, 0.5)))
        found = set(model_team._applicable(_ctx(world, swarm), GameState()))
        assert found == set(plain._applicable(_ctx(world), GameState())) and not found & expected
        assert set(with_swarm._applicable(_ctx(world, swarm), GameState())) == expected, (ball, expected)


def test_guard_attack_side_stands_on_the_lane_the_model_saw_their_ball_use():
    """A wing attack: their robot carries the ball down our right at y = -0.7 for 30 s. The guard then stands
    on that lane in front of our goal (not at the fixed 0.45 x half-width of the ball's side)."""
    model = OpponentModel(FIELD, name="wing")
    dt = 1 / 60
    lane = -0.7
    for k in range(int(30.0 / dt)):
        t = k * dt
        x = -0.1 - (t % 5.0) * 0.2  # from midfield toward our goal, again and again
        world = _world(t, [(x - 0.1, lane, -1.0, 0.0), (0.9, 0.3, 0.0, 0.0)], ball=(x - 0.2, lane), ours=((0.5, 0.5),))
        model.update(world)
    summary = summarize(model)
    assert summary.predicates()["opp_attacks_right"]
    ball = (-0.3, lane)
    world = _world(30.0, [(-0.2, lane, -1.0, 0.0)], ball=ball, ours=((-0.9, -0.2),))
    guard = make_tactic("guard_attack_side")
    assert guard.side(_ctx(world, summary)) == -1.0
    x, y = guard.target_point(_ctx(world, summary), 0)
    assert abs(y - lane) < 0.12  # on their lane
    assert -FIELD.half_length + 0.7 <= x <= -FIELD.half_length + 1.05  # in front of our goal, toward the ball
    # without the model: the old spot, 0.45 of the half-width out on the ball's side
    x0, y0 = guard.target_point(_ctx(world), 0)
    assert abs(y0 - lane) > abs(y - lane) + 0.05


def test_shoot_past_statics_carries_the_ball_out_of_a_static_robots_shadow_only_with_the_model():
    from playbook_agent.evaluation import shot_aim

    _, summary = _static_then_summary(spot=(1.0, 0.0))
    ball = (0.5, 0.0)
    world = _world(30.0, [(1.0, 0.0, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)], ball=ball, ours=((0.38, 0.0),))
    here = shot_aim(world, ball, FIELD, exclude_ours=(0,), post_margin=0.03).width
    assert here < math.radians(4.0)  # the static robot closes the shot from the ball
    t = make_tactic("shoot_past_statics", 0.5)
    point = t.carry_point(_ctx(world, summary), world.ours[0])
    assert point is not None
    assert math.hypot(point[0] - ball[0], point[1] - ball[1]) <= 0.5 + 1e-9
    there = shot_aim(world, point, FIELD, exclude_ours=(0,), post_margin=0.03).width
    assert there >= here + math.radians(3.0)  # and the carry opens it
    # the tactic carries first: a dribble toward that point, not a kick
    request = t.tick(_ctx(world, summary), 0)
    assert t.carry_to == point and not request.kick
    # without the model, or with an open shot, it is shoot A
    assert make_tactic("shoot_past_statics").carry_point(_ctx(world), world.ours[0]) is None
    moved = _world(30.0, [(1.0, 0.6, 0.0, 0.0), (-0.3, 0.0, 0.0, 1.2)], ball=ball, ours=((0.38, 0.0),))
    assert make_tactic("shoot_past_statics").carry_point(_ctx(moved, summary), moved.ours[0]) is None
    # a robot that closes the shot but holds no static spot: nothing for the model to exploit
    other = _world(30.0, [(0.95, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)], ball=ball, ours=((0.38, 0.0),))
    _, shuttle_only = _static_then_summary(spot=(0.9, -0.8))
    assert make_tactic("shoot_past_statics").carry_point(_ctx(other, shuttle_only), other.ours[0]) is None
    # a carry that goes nowhere is a broken play, said at parse time
    from playbook_agent.plays import PlayError

    with pytest.raises(PlayError, match=r"3:8: .*'reach' expects 0 < reach <= 2000 mm, got -300 mm"):
        parse_plays("PLAY X\nAPPLICABLE offense\nROLE 1 shoot past statics -300\n")


def _circle_summary(seconds: float = 40.0, radius: float = 1.0, clamp: float = 0.5):
    """A model of an opponent whose robot 1 keeps to a circle of ``radius`` about their goal centre at the
    ball's bearing (clamped to ±``clamp`` rad), with a goalie (robot 0) between the ball and the goal centre
    and a chaser (robot 2) on the ball; the ball sweeps across their half."""
    model = OpponentModel(FIELD, name="test")
    gx = FIELD.half_length
    dt = 1 / 60
    for k in range(int(seconds / dt)):
        t = k * dt
        ball = (0.2 + 0.3 * math.sin(0.7 * t), 0.9 * math.sin(0.5 * t))
        phi = math.atan2(ball[1], gx - ball[0])
        c = min(max(phi, -clamp), clamp)
        goalie_y = ball[1] * 0.12 / (gx - ball[0])
        theirs = [(gx - 0.12, goalie_y, 0.0, 0.0), (gx - radius * math.cos(c), radius * math.sin(c), 0.0, 0.0)]
        theirs.append((ball[0] + 0.15, ball[1], 0.0, 0.0))
        model.update(_world(t, theirs, ball=ball))
    return summarize(model)


def test_shoot_past_statics_carries_past_circle_defenders_where_their_bearings_end():
    from playbook_agent.evaluation import shot_aim

    summary = _circle_summary()
    (circle,) = [r for r in summary.roles.roles if r.role == "circle"]
    assert circle.radius == pytest.approx(1.0, abs=0.05)
    lo, hi = circle.bearings
    assert lo == pytest.approx(-0.5, abs=0.1) and hi == pytest.approx(0.5, abs=0.1)
    gx = FIELD.half_length
    # the ball 1.4 m out at bearing 0.4: the circle defender stands on the line to the goal and closes it
    phi = 0.4
    ball = (gx - 1.4 * math.cos(phi), 1.4 * math.sin(phi))
    defender = (gx - math.cos(phi), math.sin(phi))
    goalie = (gx - 0.12, ball[1] * 0.12 / (gx - ball[0]))
    chaser = (ball[0] - 0.4, ball[1] - 0.3)
    world = _world(
        40.0,
        [(*goalie, 0.0, 0.0), (*defender, 0.0, 0.0), (*chaser, 0.0, 0.0)],
        ball=ball,
        ours=((ball[0] - 0.12, ball[1]),),
    )
    here = shot_aim(world, ball, FIELD, exclude_ours=(0,), post_margin=0.03).width
    assert here < math.radians(4.0)
    t = make_tactic("shoot_past_statics", 0.5)
    point = t.carry_point(_ctx(world, summary), world.ours[0])
    assert point is not None and math.hypot(point[0] - ball[0], point[1] - ball[1]) <= 0.5 + 1e-9
    # out past the end of the defender's bearings (it cannot follow there), not through it toward the goal
    assert math.atan2(point[1], gx - point[0]) > hi
    follow = (gx - math.cos(hi), math.sin(hi))  # where the defender will stand then
    there = shot_aim([goalie, follow], point, FIELD, post_margin=0.03).width
    assert there >= here + math.radians(2.0)
    # a defender that follows the ball all the way round (no bearing limit seen): nowhere to carry to
    from dataclasses import replace

    roles = tuple(replace(r, bearings=(-3.0, 3.0)) if r.role == "circle" else r for r in summary.roles.roles)
    unlimited = replace(summary, roles=replace(summary.roles, roles=roles))
    wide = t.carry_point(_ctx(world, unlimited), world.ours[0])
    assert wide is None or math.hypot(gx - wide[0], wide[1]) > 1.0 + 0.2
    # without the model: shoot A
    assert make_tactic("shoot_past_statics").carry_point(_ctx(world), world.ours[0]) is None


def _swarm_model(seconds: float = 25.0) -> OpponentModel:
    """A model of an opponent that keeps three robots within 0.3 m of a ball moving about midfield."""
    model = OpponentModel(FIELD, name="swarm")
    dt = 1 / 30
    for k in range(int(seconds / dt)):
        t = k * dt
        bx, by = 0.5 * math.sin(0.4 * t), 0.4 * math.cos(0.3 * t)
        theirs = [(FIELD.half_length - 0.15, 0.0, 0.0, 0.0)]
        theirs += [(bx + 0.2 * math.cos(a), by + 0.2 * math.sin(a), 0.0, 0.0) for a in (0.0, 2.1, -2.1)]
        theirs += [(0.9, 0.0, 0.0, 0.0)]
        model.update(_world(t, theirs, ball=(bx, by)))
    return model


@pytest.mark.parametrize("meet_swarm", [True, False])
def test_against_a_swarm_the_models_team_meets_rolling_balls_on_the_dribbler(meet_swarm):
    from playbook_agent import PlaybookTeam
    from playbook_agent.skills import KickConfig
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    swarm = _swarm_model()
    assert summarize(swarm).predicates()["opp_swarms_ball"]
    static, _ = _static_then_summary()
    assert not summarize(static).predicates()["opp_swarms_ball"]
    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"})
    obs, _ = env.reset(seed=3, options={"command": "FORCE_START"})
    ctx = TeamContext.from_env(env, "blue")
    own = KickConfig(pull_out=0.2)
    teams = {
        "swarm": PlaybookTeam(ctx, seed=3, opponent_model=swarm, meet_swarm=meet_swarm, kick=own),
        "static": PlaybookTeam(ctx, seed=3, opponent_model=static, meet_swarm=meet_swarm, kick=own),
        "plain": PlaybookTeam(ctx, seed=3, kick=own),
    }
    for _ in range(30):  # the first frames arrive through the vision latency
        mine = {a: o for a, o in obs.items() if a.startswith("blue")}
        for team in teams.values():
            actions = team.act(mine)
        obs, *_ = env.step(actions)
    kick = teams["swarm"].ctx.kick
    if meet_swarm:
        assert kick.meet_coming and kick.pull_out == 0.2  # the team's own parameters, meeting on
    else:
        assert kick is own
    assert teams["static"].ctx.kick is own and teams["plain"].ctx.kick is own


def test_a_running_kick_skill_follows_the_kick_parameters_of_the_frame():
    from playbook_agent.skills import KickConfig, KickSkill, follow_kick_config

    skill = KickSkill(omnibot(), FIELD)
    skill.pushing = True
    meet = KickConfig(meet_coming=True)
    follow_kick_config(skill, meet)
    assert skill.config is meet and skill.pushing  # its state kept
    follow_kick_config(skill, None)
    assert skill.config == KickConfig() and not skill.config.meet_coming
