"""Ball tactics: the registry's errors, their geometry on synthetic worlds, and scenarios in the environment
at cmdragons2002 realism (a few seeds here; the full counts of issue 5 are the slow tests and
``ssl-soccer bench tactics``)."""

from __future__ import annotations

import math

import pytest

from experiments import scenarios_ball as sb
from playbook_agent.evaluation import Circle
from playbook_agent.skills.ball import BALL_RADIUS
from playbook_agent.tactics import TacticContext, TacticError, TacticStatus, make_tactic, registered_tactics
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.robots import diffbot, omnibot
from sslenv.types import Team

FIELD = get_field("cmdragons2002")
BALL_TACTICS = [
    "shoot", "pass", "receive_pass", "receive_deflection", "clear", "steal", "active_def", "dribble_to_pass",
    "dribble_to_shoot",
]  # fmt: skip


def robot(i, x, y, theta=0.0, vx=0.0, vy=0.0):
    return RobotState(x, y, theta, vx, vy, 0.0, True, 0.0, i)


def world(ours, theirs=(), ball=(0.0, 0.0), ball_v=(0.0, 0.0), visible=True, age=0.0):
    b = BallState(ball[0], ball[1], ball_v[0], ball_v[1], visible, age)
    return WorldModel(1.0, tuple(ours), tuple(theirs), b, Team.BLUE, FIELD)


def ctx_for(w, roles=None, drive=omnibot):
    return TacticContext(w, FIELD, {r.id: drive() for r in w.ours}, roles=roles or {})


# ------------------------------------------------------------------------------------------------ registry


def test_every_ball_tactic_is_registered_and_flagged_as_a_ball_tactic():
    names = registered_tactics()
    for name in BALL_TACTICS:
        assert name in names
    for name in ("shoot", "clear", "receive_pass", "steal", "active_def", "receive_deflection"):
        assert make_tactic(name).ball
    assert make_tactic("pass", 2).ball
    assert make_tactic("dribble_to_pass", Circle((0.0, 0.0), 0.3)).ball


@pytest.mark.parametrize("spelling", ["receive pass", "Receive-Pass", "receive_pass", "  receive   pass "])
def test_names_are_written_with_spaces_hyphens_or_underscores(spelling):
    assert make_tactic(spelling).name == "receive_pass"


def test_unknown_tactics_and_bad_parameters_name_the_tactic_and_what_it_expects():
    with pytest.raises(TacticError, match="unknown tactic 'shot'.*shoot"):
        make_tactic("shot")
    with pytest.raises(TacticError, match=r"'pass' needs parameter 'role'"):
        make_tactic("pass")
    with pytest.raises(TacticError, match=r"'pass' takes at most 1 parameter"):
        make_tactic("pass", 1, 2)
    with pytest.raises(TacticError, match=r"'pass' parameter 'role' expects an integer"):
        make_tactic("pass", "two")
    with pytest.raises(TacticError, match="role number >= 1"):
        make_tactic("pass", 0)
    with pytest.raises(TacticError, match=r"'shoot' parameter 'mode' expects one of"):
        make_tactic("shoot", "X")
    with pytest.raises(TacticError, match="shoot D k"):
        make_tactic("shoot", "D")
    with pytest.raises(TacticError, match=r"'dribble_to_shoot' parameter 'region' expects a region"):
        make_tactic("dribble_to_shoot", (1.0, 2.0))
    with pytest.raises(TacticError, match=r"'steal' parameter 'coord' expects a point"):
        make_tactic("steal", "here")


def test_shoot_true_means_aim():
    assert make_tactic("shoot", "true").mode == "A"
    assert make_tactic("shoot", "false").mode == "N"


# ------------------------------------------------------------------------------------------------ geometry


def test_shoot_aims_past_a_goalie_at_the_wider_side_and_no_aim_shoots_at_the_centre():
    goalie = robot(0, FIELD.half_length - 0.1, 0.08)  # a little to +y: the -y side of the goal is wider
    w = world([robot(1, 0.2, 0.0)], [goalie], ball=(0.5, 0.0))
    c = ctx_for(w)
    shoot = make_tactic("shoot")
    aim, tol = shoot.aim_point(c, w.our_robot(1))
    assert aim[1] < -0.1 and 0 < tol <= 0.12
    naive = make_tactic("shoot", "N")
    assert naive.aim_point(c, w.our_robot(1))[0] == (FIELD.half_length, 0.0)


def test_shoot_lines_up_behind_the_ball_on_the_ball_goal_line():
    w = world([robot(1, -0.5, 0.6, theta=1.0)], ball=(0.3, 0.0))
    req = make_tactic("shoot").tick(ctx_for(w), 1)
    # the lining-up point is behind the ball on the line from the goal through the ball
    gx, gy = FIELD.half_length, 0.0
    ux, uy = (gx - 0.3) / math.hypot(gx - 0.3, gy), 0.0
    assert req.label == "line up"
    assert math.isclose(req.target.theta, math.atan2(uy, ux), abs_tol=0.1)
    assert req.target.x < 0.3
    assert req.kick == 0.0


def test_clear_kicks_up_field():
    w = world([robot(1, -1.0, 0.3)], [robot(1, -0.2, 0.0, math.pi)], ball=(-0.8, 0.0))
    req = make_tactic("clear").tick(ctx_for(w), 1)
    assert math.cos(req.target.theta) > 0.5  # facing the far end


def test_clear_hurry_kicks_a_caged_ball_straight_on_where_aim_turns_to_the_open_far_end():
    # the ball on the front of our robot deep in our half, facing 40° off up-field; a presser stands right in
    # front: the aimed clear turns toward the open stretch first (no kick yet), the hurried one kicks now
    me = robot(1, -1.1, -0.2, math.radians(40))
    reach = omnibot().radius + BALL_RADIUS  # the ball touching the robot's front
    ball = (me.x + math.cos(me.theta) * reach, me.y + math.sin(me.theta) * reach)
    cage = [robot(1, ball[0] + 0.15, ball[1] + 0.1), robot(2, ball[0] + 0.05, ball[1] - 0.2)]
    w = world([me], cage, ball=ball)
    aimed = make_tactic("clear").tick(ctx_for(w), 1)
    hurried = make_tactic("clear", "hurry").tick(ctx_for(w), 1)
    assert aimed.kick == 0.0
    assert hurried.kick > 0.0 and abs(hurried.target.theta - me.theta) < 0.05
    # facing our own goal the hurried clear does not kick straight on: it lines up like the aimed one
    back = robot(1, -1.1, -0.2, math.radians(150))
    ball = (back.x + math.cos(back.theta) * reach, back.y + math.sin(back.theta) * reach)
    w = world([back], cage, ball=ball)
    assert make_tactic("clear", "hurry").tick(ctx_for(w), 1).kick == 0.0
    with pytest.raises(TacticError, match="mode"):
        make_tactic("clear", "fast")


def test_pass_aborts_without_its_receiver_and_aims_at_the_receiver_otherwise():
    w = world([robot(1, -0.3, 0.0), robot(2, 1.0, 0.5)], ball=(0.0, 0.0))
    lost = make_tactic("pass", 3)
    lost.tick(ctx_for(w, roles={2: 2}), 1)
    assert lost.status is TacticStatus.ABORTED
    p = make_tactic("pass", 2)
    req = p.tick(ctx_for(w, roles={2: 2}), 1)
    assert math.isclose(req.target.theta, math.atan2(0.5, 1.0), abs_tol=0.1)


def test_receive_pass_meets_a_coming_ball_on_its_path_facing_it_with_the_dribbler_on():
    # ball at the origin rolling toward +x at 1.5 m/s; the receiver stands 0.2 m off the path, 1 m ahead
    w = world([robot(2, 1.0, 0.2, math.pi)], ball=(0.0, 0.0), ball_v=(1.5, 0.0))
    t = make_tactic("receive_pass")
    req = t.tick(ctx_for(w), 2)
    assert req.dribble and not req.avoid_ball
    assert abs(req.target.y) < 0.02 and 0.5 < req.target.x <= 1.0  # on the path, not beyond us
    assert math.isclose(abs(req.target.theta), math.pi, abs_tol=0.05)  # facing the ball


def test_receive_pass_waits_facing_the_ball_while_it_is_not_coming():
    w = world([robot(2, 1.0, 0.5)], ball=(-0.5, 0.0))
    req = make_tactic("receive_pass").tick(ctx_for(w), 2)
    assert (req.target.x, req.target.y) == (1.0, 0.5)
    assert math.isclose(req.target.theta, math.atan2(-0.5, -1.5), abs_tol=1e-6)


def test_steal_comes_at_the_front_of_the_opponent_holding_the_ball():
    holder = robot(1, 0.3, 0.0, math.pi)
    w = world([robot(1, -0.6, 0.0)], [holder], ball=(0.3 - 0.11, 0.0))
    req = make_tactic("steal").tick(ctx_for(w), 1)
    assert req.dribble
    assert req.target.x < 0.19  # on the ball's side away from the holder


def test_a_ball_tactic_holds_position_when_the_ball_is_lost_and_a_robot_that_is_not_tracked_idles():
    w = world([robot(1, -0.6, 0.2, 0.3)], ball=(0.0, 0.0), visible=False, age=2.0)
    req = make_tactic("shoot").tick(ctx_for(w), 1)
    assert (req.target.x, req.target.y, req.target.theta) == (-0.6, 0.2, 0.3) and req.label == "ball lost"
    req = make_tactic("clear").tick(ctx_for(world([robot(2, 0.0, 0.0)])), 1)
    assert req.label == "not tracked"


def test_the_cost_prefers_the_robot_nearer_the_ball():
    w = world([robot(1, -1.0, 0.0), robot(2, 0.3, 0.1)], ball=(0.5, 0.0))
    c = ctx_for(w)
    shoot = make_tactic("shoot")
    assert shoot.cost(c, 2) < shoot.cost(c, 1)
    assert math.isinf(shoot.cost(c, 4))


def test_diffbots_get_the_same_requests_without_sideways_targets():
    w = world([robot(1, -0.5, 0.6, theta=1.0)], ball=(0.3, 0.0))
    req = make_tactic("shoot").tick(ctx_for(w, drive=diffbot), 1)
    assert req.label == "line up"


# ------------------------------------------------------------------------------------------------ scenarios


def _rate(trial, seeds, key, **kw):
    results = [trial(s, **kw) for s in seeds]
    return sum(bool(r[key]) for r in results) / len(results), results


def test_shoot_scores_on_an_empty_goal():
    rate, results = _rate(sb.shoot_trial, range(6), "goal")
    assert rate >= 5 / 6, results
    assert all(r["contacts"] == 0 for r in results)


def test_a_ball_in_a_corner_is_pulled_out_and_shot_not_kicked_into_the_walls():
    # every lining-up point on the field is between the ball and the corner: before, the kick skill turned
    # its direction until it found one and kicked the ball into the walls (1 goal, 63 of 65 kicks into a
    # wall in 12 trials); now it takes the ball on its dribbler, pulls it out and turns
    trials = [sb.corner_shot_trial(seed) for seed in range(4)]
    assert sum(t["wall_kicks"] for t in trials) == 0
    assert all(t["out_at"] is not None for t in trials)
    assert sum(t["goal"] for t in trials) >= 1


def test_kick_skill_in_a_corner_takes_the_ball_on_the_dribbler_then_backs_out_before_turning():
    from playbook_agent.skills.ball import KickSkill

    spec = omnibot()
    ball = (FIELD.half_length - 0.025, FIELD.half_width - 0.025)
    aim = (FIELD.half_length, 0.0)
    skill = KickSkill(spec, FIELD)
    far = robot(1, 0.9, 0.6)
    q = skill(world([far], ball=ball), far, aim, 4.0)
    assert q.kick == 0.0 and q.dribble and q.label == "come to the wall"
    # on the field side of the ball, facing the corner
    assert q.target.x < ball[0] and q.target.y < ball[1]
    assert abs(q.target.theta - math.pi / 4) < 0.05
    near = robot(1, ball[0] - 0.2, ball[1] - 0.2, math.pi / 4)
    q = skill(world([near], ball=ball), near, aim, 4.0)
    assert q.kick == 0.0 and q.dribble and q.label == "dribble in"
    # the ball on the front, facing the corner: back out with it (no kick, no turn yet)
    d = spec.radius + 0.0215
    holding = robot(1, ball[0] - d * math.cos(math.pi / 4), ball[1] - d * math.sin(math.pi / 4), math.pi / 4)
    q = skill(world([holding], ball=ball), holding, aim, 4.0)
    assert q.label == "pull out" and q.kick == 0.0 and q.dribble
    assert q.target.x < holding.x and q.target.y < holding.y and q.target.theta == pytest.approx(math.pi / 4)
    # out in the open with the ball: turn toward the goal itself, and kick once facing it
    bx, by = 0.9, 0.6
    open_ball = robot(1, bx - d * math.cos(math.pi / 4), by - d * math.sin(math.pi / 4), math.pi / 4)
    q = skill(world([open_ball], ball=(bx, by)), open_ball, aim, 4.0)
    assert q.label == "turn with the ball" and q.kick == 0.0
    assert q.target.theta == pytest.approx(math.atan2(aim[1] - by, aim[0] - bx), abs=0.01)
    # in our half a quick touch away counts more than control: no pull-out unless configured
    from playbook_agent.skills.ball import KickConfig

    ours = (-ball[0], ball[1])
    clear_to = (0.0, 0.0)
    back = robot(1, -0.9, 0.6)
    q = KickSkill(spec, FIELD)(world([back], ball=ours), back, clear_to, 4.0)
    assert q.label not in ("come to the wall", "dribble in")
    q = KickSkill(spec, FIELD, KickConfig(wall_control_own_half=True))(world([back], ball=ours), back, clear_to, 4.0)
    assert q.label == "come to the wall"
    # pressed by an opponent at the ball: kick as before rather than hold it
    rival = robot(7, ball[0] - 0.15, ball[1] - 0.12)
    q = KickSkill(spec, FIELD)(world([far], [rival], ball=ball), far, aim, 4.0)
    assert q.label not in ("come to the wall", "dribble in")


def test_kick_skill_meets_a_ball_rolling_at_it_on_the_dribbler_when_told_to():
    from playbook_agent.skills.ball import KickConfig, KickSkill

    spec = omnibot()
    aim = (FIELD.half_length, 0.0)
    me = robot(1, 0.5, 0.0)
    coming = world([me], ball=(0.52, 0.8), ball_v=(0.0, -1.0))  # from the side, its path 2 cm off our centre
    q = KickSkill(spec, FIELD, KickConfig(meet_coming=True))(coming, me, aim, 4.0)
    assert q.label == "meet" and q.dribble and not q.avoid_ball and q.kick == 0.0
    assert q.target.x == pytest.approx(0.52) and q.target.y == pytest.approx(0.0)  # on its path, beside us
    assert q.target.theta == pytest.approx(math.pi / 2)  # facing the ball
    # the default lines up round it, as before
    assert KickSkill(spec, FIELD)(coming, me, aim, 4.0).label == "line up"
    meets = KickSkill(spec, FIELD, KickConfig(meet_coming=True))
    # not: a ball from the aim (the push kicks it back), a path that misses us, one that stops short, a shot
    for ball, v in [((1.3, 0.0), (-1.0, 0.0)), ((0.8, 0.8), (0.0, -1.0)), ((0.5, 0.8), (0.0, -0.45)),
                    ((0.5, 0.8), (0.0, -4.0))]:  # fmt: skip
        meets.reset()
        assert meets(world([me], ball=ball, ball_v=v), me, aim, 4.0).label != "meet", (ball, v)
    # arriving at our front: hold still facing it, the dribbler on, until it sits there
    meets.reset()
    meets(coming, me, aim, 4.0)
    arriving = world([me], ball=(0.5, 0.13), ball_v=(0.0, -0.9))
    q = meets(arriving, me, aim, 4.0)
    assert q.label == "meet" and q.dribble and (q.target.x, q.target.y) == (0.5, 0.0)


def test_a_ball_rolling_at_the_shooter_is_met_on_the_dribbler_and_shot_more_often():
    # a 1.3 m/s ball from the side runs into a robot lining up round it and bounces off (20 trials: 8 goals);
    # met on the dribbler it is turned with and shot (19)
    met = [sb.rolling_shot_trial(seed, 1.3, meet=True) for seed in range(6)]
    lined_up = [sb.rolling_shot_trial(seed, 1.3, meet=False) for seed in range(6)]
    assert sum(r["goal"] for r in met) >= 5, met
    assert sum(r["goal"] for r in met) > sum(r["goal"] for r in lined_up), (met, lined_up)


def test_a_diffbot_shoots_too():
    rate, results = _rate(sb.shoot_trial, range(4), "goal", drive="diff")
    assert rate >= 3 / 4, results


def test_pass_and_receive_complete_past_a_passive_opponent():
    rate, results = _rate(sb.pass_trial, range(5), "completed")
    assert rate >= 4 / 5, results
    assert all(r["contacts"] == 0 and not r["ball_out"] for r in results)  # always: no contact, ball in play


def test_clear_sends_the_ball_into_the_other_half():
    rate, results = _rate(sb.clear_trial, range(5), "cleared")
    assert rate >= 4 / 5, results
    assert sum(r["contacts"] for r in results) == 0


def test_steal_takes_the_ball_from_a_dribbling_opponent():
    rate, results = _rate(sb.steal_trial, range(4), "stolen")
    assert rate >= 3 / 4, results


@pytest.mark.parametrize("shoot", [False, True])
def test_dribble_carries_the_ball_into_the_region(shoot):
    rate, results = _rate(sb.dribble_trial, range(3), "carried", shoot=shoot)
    assert rate == 1.0, results
    assert all(r["contacts"] == 0 and not r["ball_out"] for r in results)


# ------------------------------------------------------------------------------------------------ the issue's counts


@pytest.mark.slow
def test_shoot_rates_of_issue_5():
    assert sb.rate(sb.shoot_trial, 30, "goal")["rate"] >= 0.9
    aimed = sb.rate(sb.shoot_trial, 30, "goal", goalie=True)["rate"]
    naive = sb.rate(sb.shoot_trial, 30, "goal", goalie=True, mode="N")["rate"]
    assert aimed >= 2 * naive and aimed > 0


@pytest.mark.slow
def test_pass_clear_steal_dribble_rates_of_issue_5():
    assert sb.rate(sb.pass_trial, 30, "completed")["rate"] >= 0.8
    assert sb.rate(sb.clear_trial, 30, "cleared")["rate"] >= 0.9
    assert sb.rate(sb.steal_trial, 30, "stolen")["rate"] >= 0.6
    assert sb.rate(sb.dribble_trial, 30, "carried")["rate"] >= 0.8
    assert sb.rate(sb.dribble_trial, 30, "carried", shoot=True)["rate"] >= 0.8


def test_one_frame_of_tactic_evaluation_for_five_robots_is_timed_and_fast():
    from experiments.bench_tactics import frame_time_us

    t = frame_time_us(repeats=40)
    assert 0 < t["median_us"] < 5000  # the target (1 ms) is checked by the benchmark on a quiet machine


@pytest.mark.slow
def test_bench_tactics_prints_every_check():
    from experiments.bench_tactics import bench_tactics

    record = bench_tactics(trials=3)
    names = [c["name"] for c in record["checks"]]
    assert any("empty goal" in n for n in names) and any("saves" in n for n in names)
    assert any("along our goal line" in n for n in names)
    assert all(set(c) == {"name", "value", "unit", "target", "met"} for c in record["checks"])


def test_a_robot_playing_the_ball_may_enter_our_defense_area_only_when_allowed():
    """ctx.ball_areas: a loose ball inside our defense area is played from inside it with "none"; with "own" (the
    league's rule for field robots) the lining-up point stays out of the area."""
    import dataclasses

    half, depth = FIELD.half_length, FIELD.defense_depth
    ball = (-half + 0.12, 0.15)  # inside our defense area, slow: active_def clears it
    for areas, inside_ok in (("none", True), ("own", False)):
        me = robot(1, -half + 0.6, 0.6)
        tactic = make_tactic("active_def")
        ctx = dataclasses.replace(ctx_for(world([robot(0, -half + 0.1, -0.2), me], ball=ball)), ball_areas=areas)
        request = tactic.tick(ctx, 1)
        assert request.defense_areas == ("none" if inside_ok else "own")
        t = request.target
        in_area = t.x < -half + depth + 0.09 and abs(t.y) < FIELD.defense_width / 2 + 0.09
        assert in_area == inside_ok, (areas, t)


def test_with_strict_areas_a_kicker_with_no_legal_lining_up_point_waits_outside_instead_of_pushing_from_inside():
    """The league's defender-in-area penalty: a ball just outside our defense area, where every point behind it
    up to 90° off the aim is inside the area's margin, is the goalie's — a field robot lining up from up-field to
    push it back toward our goal line was shoved in and touched it (penalty kicks given away under
    ``--fouls``)."""
    from playbook_agent.skills.ball import KickSkill
    from playbook_agent.team import grown_defense_areas

    spec = omnibot()
    plan = grown_defense_areas(FIELD, 0.10)  # the field the team plans on under the league fouls
    ball = (-FIELD.half_length + 0.30, 0.05)  # outside the real area (0.225 deep), inside the grown one
    aim = (FIELD.half_length, 0.0)
    me = robot(1, ball[0] + 0.05, ball[1] + 0.2)
    lenient = KickSkill(spec, plan)(world([me], ball=ball), me, aim, 4.0)
    assert lenient.label == "line up" and lenient.target.x > ball[0]  # the old way: from up-field, kicking back
    skill = KickSkill(spec, plan)
    q = skill(world([me], ball=ball), me, aim, 4.0, hold_when_no_room=True)
    assert skill.no_room and q.label == "wait: no room out of the area"
    assert q.kick == 0.0 and not q.dribble and q.avoid_ball
    assert skill._free(q.target.x, q.target.y, "own")  # out of the (grown) area, by the robot's radius
    assert q.target.theta == pytest.approx(math.atan2(ball[1] - q.target.y, ball[0] - q.target.x))
    # a ball with room behind it, and a ball in a corner (no room only because of the walls): play as before
    for b in ((-0.3, 0.0), (-FIELD.half_length + 0.025, FIELD.half_width - 0.025)):
        s = KickSkill(spec, plan)
        q = s(world([me], ball=b), me, aim, 4.0, hold_when_no_room=True)
        assert not s.no_room and q.label != "wait: no room out of the area"
