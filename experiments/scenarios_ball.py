"""Ball-tactic scenarios (issue 5): shots, passes, clears, steals and dribbles in the environment.

Every trial is seeded and runs at ``cmdragons2002`` realism by default (100 ms latency, noise, dropouts);
blue defends −x. Each returns a small dict: its outcome and the figures the tests and ``ssl-soccer bench
tactics`` report. ``*_rate`` functions run many trials and return rates.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from experiments.scenarios import run_scenario
from playbook_agent.tactics import TacticStatus, make_tactic
from sslenv.field import get_field
from sslenv.policies.control import go_to

__all__ = [
    "active_def_trial",
    "clear_trial",
    "corner_shot_trial",
    "deflection_trial",
    "dribble_trial",
    "pass_trial",
    "rate",
    "rolling_shot_trial",
    "shoot_trial",
    "steal_trial",
]

FIELD = get_field("cmdragons2002")
HX, HY = FIELD.half_length, FIELD.half_width


def _inside(x: float, y: float, margin: float = 0.1) -> tuple[float, float]:
    """A point clamped onto the field, ``margin`` from the walls (m)."""
    return (min(max(x, -HX + margin), HX - margin), min(max(y, -HY + margin), HY - margin))


def _near_ball_pose(rng: np.random.Generator, bx: float, by: float, dist: float = 0.5) -> tuple[float, float, float]:
    a = rng.uniform(-math.pi, math.pi)
    x = min(max(bx + dist * math.cos(a), -HX + 0.1), HX - 0.1)
    y = min(max(by + dist * math.sin(a), -HY + 0.1), HY - 0.1)
    return (x, y, float(rng.uniform(-math.pi, math.pi)))


def _goal_until(env: Any, info: dict) -> str | None:
    events = info.get("events", ())
    if "goal_blue" in events:
        return "goal"
    if "goal_yellow" in events:
        return "own_goal"
    if "ball_out" in events:
        return "out"
    return None


def shoot_trial(
    seed: int, mode: str = "A", goalie: bool = False, drive: str = "omni", realism: str = "cmdragons2002"
) -> dict:
    """One shot from a random ball position in the attacking half, the shooter 0.5 m from the ball.

    With ``goalie`` the shipped scripted team's goalie (yellow robot 0) stands in the goal, alone.
    ``mode`` is the shoot parameter: ``"A"`` aims at the widest open angle, ``"N"`` kicks at the goal centre.
    """
    rng = np.random.default_rng(seed)
    bx, by = rng.uniform(0.1, HX - 0.4), rng.uniform(-HY + 0.2, HY - 0.2)
    robots = {"blue_1": _near_ball_pose(rng, bx, by)}
    kwargs: dict[str, Any] = {}
    if goalie:
        robots["yellow_0"] = (HX - 0.12, 0.0, math.pi)
        kwargs = {"yellow": "scripted", "yellow_agents": {"yellow_0"}}
    r = run_scenario(
        {1: make_tactic("shoot", mode)},
        robots,
        (bx, by),
        until=_goal_until,
        seconds=5.0,
        seed=seed,
        blue_robots=drive,
        realism=realism,
        **kwargs,
    )
    return {"outcome": r.outcome, "goal": r.outcome == "goal", "time": r.time, "contacts": r.contacts}


def rolling_shot_trial(seed: int, speed: float = 1.3, meet: bool = True, realism: str = "cmdragons2002") -> dict:
    """A shot at a ball rolling at the shooter: the robot (at rest, random heading) stands in their half, the
    ball starts 0.8 m away at ``speed`` (m/s) on a path through the robot's centre, coming from 60–150° off
    the direction of their goal (so the robot is not behind it for the shot); ``shoot A``, the goal empty, 4 s.

    With ``meet`` the kick skill meets the ball on its dribbler (``KickConfig(meet_coming=True)``), else it
    lines up round it as by default. Returns the outcome, whether the ball was ever on the shooter's dribbler,
    and the time.
    """
    from playbook_agent.skills import KickConfig

    rng = np.random.default_rng(seed)
    rx, ry = rng.uniform(-0.3, 0.6), rng.uniform(-0.3, 0.3)
    a = float(rng.uniform(math.radians(60.0), math.radians(150.0)) * rng.choice([-1.0, 1.0]))
    bx, by = rx + 0.8 * math.cos(a), ry + 0.8 * math.sin(a)
    r = run_scenario(
        {1: make_tactic("shoot", "A")},
        {"blue_1": (rx, ry, float(rng.uniform(-math.pi, math.pi)))},
        (bx, by, -math.cos(a) * speed, -math.sin(a) * speed),
        until=_goal_until,
        seconds=4.0,
        seed=seed,
        realism=realism,
        sample=lambda env, team: int(env.match.world.holder),
        kick=KickConfig(meet_coming=meet),
    )
    return {"outcome": r.outcome, "goal": r.outcome == "goal", "held": 1 in r.samples, "time": r.time}


def corner_shot_trial(seed: int, realism: str = "cmdragons2002") -> dict:
    """A shot at a ball pinned in a corner of their end (its centre within 0.06 m of both walls), the shooter
    0.3–0.7 m away on the field side, the scripted goalie alone in its goal; 6 s.

    No lining-up point on the field lets the robot kick the ball toward the goal from there: it must take the
    ball on its dribbler, pull it out and turn. Returns the outcome, the kicks and how many of them met a wall
    within 0.3 m (not in the goal mouth), and when the ball first left the 0.2 m corner square (None: never).
    """
    rng = np.random.default_rng(seed)
    side = float(rng.choice([-1.0, 1.0]))
    r_ball = 0.0215
    bx = HX - r_ball - rng.uniform(0.0, 0.06)
    by = side * (HY - r_ball - rng.uniform(0.0, 0.06))
    a = rng.uniform(-math.pi, -math.pi / 2) if side > 0 else rng.uniform(math.pi / 2, math.pi)
    d = rng.uniform(0.3, 0.7)
    rx, ry = _inside(bx + d * math.cos(a), by + d * math.sin(a))
    robots = {"blue_1": (rx, ry, float(rng.uniform(-math.pi, math.pi))), "yellow_0": (HX - 0.12, 0.0, math.pi)}
    # the other yellow robots stand in our half, not parked in their corners next to the ball
    robots.update({f"yellow_{i}": (-0.4 - 0.2 * i, 0.5 * (-1) ** i, 0.0) for i in range(1, 5)})
    state: dict[str, Any] = {"kicks": 0, "wall_kicks": 0, "out_at": None}

    def until(env: Any, info: dict) -> str | None:
        w = env.match.world
        events = info.get("events", ())
        if "goal_blue" in events:
            return "goal"
        if "ball_out" in events:
            return "out"
        x, y, vx, vy = (float(v) for v in w.ball[:4])
        if w.kicks > state["kicks"]:
            state["kicks"] = w.kicks
            speed = math.hypot(vx, vy) or 1.0
            ux, uy = vx / speed, vy / speed
            to_x = ((HX if ux > 0 else -HX) - x) / ux if abs(ux) > 1e-6 else math.inf
            to_y = ((HY if uy > 0 else -HY) - y) / uy if abs(uy) > 1e-6 else math.inf
            into_goal = to_x <= to_y and abs(y + uy * to_x) < FIELD.goal_width / 2
            if min(to_x, to_y) < 0.3 and not into_goal:
                state["wall_kicks"] += 1
        if state["out_at"] is None and not (x > HX - 0.2 and abs(y) > HY - 0.2):
            state["out_at"] = env.match.time
        return None

    r = run_scenario(
        {1: make_tactic("shoot")},
        robots,
        (bx, by),
        until=until,
        seconds=6.0,
        seed=seed,
        realism=realism,
        yellow="scripted",
        yellow_agents={"yellow_0"},
    )
    return {"outcome": r.outcome, "goal": r.outcome == "goal", **state}


def pass_trial(seed: int, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """A pass between two robots 1–2.5 m apart, a passive opponent standing 0.2–0.35 m off the pass line.

    Completed when the receiver holds the ball (its receive tactic succeeds) before an opponent touches
    it, within 6 s.
    """
    rng = np.random.default_rng(seed)
    for _ in range(100):
        bx, by = rng.uniform(-HX + 0.4, HX - 0.4), rng.uniform(-HY + 0.3, HY - 0.3)
        d = rng.uniform(1.0, 2.5)
        a = rng.uniform(-math.pi, math.pi)
        rx, ry = bx + d * math.cos(a), by + d * math.sin(a)
        if abs(rx) < HX - 0.35 and abs(ry) < HY - 0.2 and not (abs(rx) > HX - 0.5 and abs(ry) < 0.6):
            break
    s = rng.uniform(0.3, 0.7)
    off = rng.uniform(0.2, 0.35) * rng.choice([-1.0, 1.0])
    ox = bx + (rx - bx) * s - math.sin(a) * off
    oy = by + (ry - by) * s + math.cos(a) * off
    passer = make_tactic("pass", 2)
    receiver = make_tactic("receive_pass")
    robots = {
        "blue_1": _near_ball_pose(rng, bx, by, 0.35),
        "blue_2": (rx, ry, math.atan2(by - ry, bx - rx)),
        "yellow_1": (ox, oy, 0.0),
    }
    touched = {"yellow": False}

    def until(env: Any, info: dict) -> str | None:
        w = env.match.world
        if w.last_touch >= env.n_blue:
            touched["yellow"] = True
            return "intercepted"
        if receiver.status is TacticStatus.SUCCEEDED:
            return "completed"
        if receiver.status is TacticStatus.FAILED:
            return "missed"
        if "ball_out" in info.get("events", ()):
            return "out"
        return None

    r = run_scenario(
        {1: passer, 2: receiver},
        robots,
        (bx, by),
        until=until,
        seconds=6.0,
        seed=seed,
        roles={2: 2},
        blue_robots=drive,
        realism=realism,
    )
    return {
        "outcome": r.outcome,
        "completed": r.outcome == "completed",
        "distance": d,
        "contacts": r.contacts,
        "ball_out": r.ball_left_field,
    }


def clear_trial(seed: int, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """Clear from a random ball position in our half (outside our defense area), with two passive opponents
    in front. Success: the ball crosses into the other half within 5 s."""
    rng = np.random.default_rng(seed)
    bx, by = rng.uniform(-HX + 0.4, -0.3), rng.uniform(-HY + 0.2, HY - 0.2)
    robots = {
        "blue_1": _near_ball_pose(rng, bx, by),
        "yellow_1": (*_inside(bx + rng.uniform(0.4, 0.8), by + rng.uniform(-0.3, 0.3)), math.pi),
        "yellow_2": (*_inside(bx + rng.uniform(0.4, 0.8), by + rng.uniform(-0.6, 0.6)), math.pi),
    }
    if math.dist(robots["yellow_1"][:2], robots["yellow_2"][:2]) < 0.2:
        robots.pop("yellow_2")

    def until(env: Any, info: dict) -> str | None:
        if float(env.match.world.ball[0]) > 0.0:
            return "cleared"
        return None

    r = run_scenario(
        {1: make_tactic("clear")}, robots, (bx, by), until=until, seconds=5.0, seed=seed, blue_robots=drive,
        realism=realism,
    )  # fmt: skip
    return {"outcome": r.outcome, "cleared": r.outcome == "cleared", "contacts": r.contacts}


def _dribbling_opponent(start: tuple[float, float], goal: tuple[float, float], speed: float):
    """A yellow policy: robot 1 keeps the ball on its dribbler and carries it slowly toward ``goal``."""

    def policy(env: Any, obs: dict) -> dict:
        layout = env.layout("yellow")
        view = layout.decode(obs["yellow_1"], 1)
        me, ball = view.ego, view.ball
        spec = env.specs[env.n_blue + 1]
        # yellow's frame is turned by pi: league (x, y) is (-x, -y) there
        gx, gy = -goal[0], -goal[1]
        d_ball = math.hypot(ball.x - me.x, ball.y - me.y)
        if d_ball > 0.14:
            heading = math.atan2(ball.y - me.y, ball.x - me.x)
            target = (ball.x - math.cos(heading) * 0.1, ball.y - math.sin(heading) * 0.1)
            motion = go_to(me, spec, target, heading, speed_limit=0.5)
        else:
            heading = math.atan2(gy - me.y, gx - me.x)
            motion = go_to(me, spec, (gx, gy), heading, speed_limit=speed)
        return {"yellow_1": np.array([*motion, 0.0, 1.0])}

    return policy


def steal_trial(seed: int, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """An opponent dribbles the ball slowly (0.3 m/s) toward our goal; our robot starts 0.8–1.2 m away.
    Success: the steal tactic succeeds (ball on our dribbler, no opponent at it) within 8 s."""
    rng = np.random.default_rng(seed)
    ox, oy = rng.uniform(0.0, 0.6), rng.uniform(-0.6, 0.6)
    goal = (-HX + 0.4, rng.uniform(-0.3, 0.3))
    heading = math.atan2(goal[1] - oy, goal[0] - ox)
    bx, by = ox + math.cos(heading) * 0.115, oy + math.sin(heading) * 0.115
    d = rng.uniform(0.8, 1.2)
    a = heading + rng.uniform(-0.6, 0.6)
    robots = {
        "yellow_1": (ox, oy, heading),
        "blue_1": (*_inside(ox + d * math.cos(a), oy + d * math.sin(a), 0.3), heading + math.pi),
    }
    steal = make_tactic("steal")

    def until(env: Any, info: dict) -> str | None:
        if steal.status is TacticStatus.SUCCEEDED:
            w = env.match.world  # the tactic's belief checked against the truth: our robot has the ball
            ours = math.dist(w.robots[1, 0:2], w.ball[0:2])
            theirs = min(math.dist(w.robots[k, 0:2], w.ball[0:2]) for k in range(env.n_blue, len(env.specs)))
            return "stolen" if w.holder == 1 or ours < 0.13 < theirs else "believed"
        if "ball_out" in info.get("events", ()) or "goal_yellow" in info.get("events", ()):
            return "lost"
        return None

    r = run_scenario(
        {1: steal}, robots, (bx, by), until=until, seconds=8.0, seed=seed, blue_robots=drive, realism=realism,
        yellow=_dribbling_opponent((ox, oy), goal, 0.3),
    )  # fmt: skip
    return {"outcome": r.outcome, "stolen": r.outcome == "stolen", "ball_out": r.ball_left_field}


def dribble_trial(seed: int, shoot: bool = False, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """Our robot starts with the ball at its front and carries it into a 0.3 m circle region 0.8–1.4 m away
    (then shoots, with ``shoot``). ``carried``: the ball arrived in the region without being off the
    dribbler for longer than 0.3 s once caught; ``goal``: the shot that follows scored (empty goal)."""
    from playbook_agent.evaluation import Circle

    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-0.8, 0.3), rng.uniform(-HY + 0.4, HY - 0.4)
    d = rng.uniform(0.8, 1.4)
    a = rng.uniform(-1.0, 1.0) if shoot else rng.uniform(-math.pi, math.pi)
    cx = min(max(x + d * math.cos(a), -HX + 0.5), HX - 0.45)
    cy = min(max(y + d * math.sin(a), -HY + 0.35), HY - 0.35)
    region = Circle((cx, cy), 0.3)
    heading = rng.uniform(-math.pi, math.pi)
    bx, by = x + math.cos(heading) * 0.113, y + math.sin(heading) * 0.113
    tactic = make_tactic("dribble_to_shoot" if shoot else "dribble_to_pass", region)
    state = {"off": 0.0, "longest_off": 0.0, "in_region": False, "held": False}
    dt = 1 / 60

    def sample(env: Any, team: Any) -> None:
        w = env.match.world
        if state["in_region"]:
            return  # carried in: what happens next (the shot) is not dribbling
        if w.holder == 1:
            state["off"] = 0.0
            state["held"] = True
        elif state["held"]:
            state["off"] += dt
            state["longest_off"] = max(state["longest_off"], state["off"])
        if region.contains((float(w.ball[0]), float(w.ball[1]))):
            state["in_region"] = True

    def until(env: Any, info: dict) -> str | None:
        if shoot:
            g = _goal_until(env, info)
            if g is not None:
                return g
        elif tactic.status is TacticStatus.SUCCEEDED:
            return "arrived"
        if tactic.status is TacticStatus.FAILED:
            return "failed"
        return None

    r = run_scenario(
        {1: tactic}, {"blue_1": (x, y, heading)}, (bx, by), until=until, seconds=10.0, seed=seed, blue_robots=drive,
        realism=realism, sample=sample,
    )  # fmt: skip
    carried = state["in_region"] and state["longest_off"] <= 0.3
    goal = r.outcome == "goal"
    return {
        "outcome": r.outcome,
        "carried": carried,
        "goal": goal,
        "longest_off_s": state["longest_off"],
        "contacts": r.contacts,
        "ball_out": r.ball_left_field,
    }


def rate(trial, n: int, key: str, seed: int = 0, **kwargs: Any) -> dict:
    """Run ``trial`` for seeds ``seed..seed+n-1``; the share of trials whose ``key`` is true."""
    results = [trial(seed + k, **kwargs) for k in range(n)]
    hits = sum(bool(r[key]) for r in results)
    outcomes: dict[str, int] = {}
    for r in results:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    return {"n": n, "rate": hits / n if n else 0.0, "outcomes": outcomes}


def deflection_trial(seed: int, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """``shoot D 2`` passes to role 2's robot standing 0.4–0.7 m from their goal, whose ``receive_deflection``
    redirects the ball at the (empty) goal in one touch: a cross from the near side, so that the ball is
    turned by 25–50° at the deflector. Success: a goal within 6 s."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        side = rng.choice([-1.0, 1.0])
        rx, ry = HX - rng.uniform(0.4, 0.7), side * rng.uniform(0.25, 0.5)
        to_goal = math.atan2(-ry, HX - rx)
        back = to_goal - side * math.radians(rng.uniform(25.0, 50.0))
        d = rng.uniform(0.8, 1.3)
        bx, by = rx + d * math.cos(back), ry + d * math.sin(back)
        if abs(bx) < HX - 0.35 and abs(by) < HY - 0.3 and not (bx > HX - 0.5 and abs(by) < 0.6):
            break
    robots = {"blue_1": _near_ball_pose(rng, bx, by, 0.35), "blue_2": (rx, ry, math.atan2(by - ry, bx - rx))}
    r = run_scenario(
        {1: make_tactic("shoot", "D", 2), 2: make_tactic("receive_deflection")}, robots, (bx, by), until=_goal_until,
        seconds=6.0, seed=seed, roles={2: 2}, blue_robots=drive, realism=realism,
    )  # fmt: skip
    return {"outcome": r.outcome, "goal": r.outcome == "goal", "contacts": r.contacts}


def active_def_trial(seed: int, drive: str = "omni", realism: str = "cmdragons2002") -> dict:
    """An opponent dribbles toward our goal from midfield; ``active_def`` (with our goalie behind it) must
    take the ball off it and clear it. Success: our robot 1 sends the ball 0.25 m past the half-way line
    within 8 s, no goal against."""
    rng = np.random.default_rng(seed)
    ox, oy = rng.uniform(0.0, 0.5), rng.uniform(-0.5, 0.5)
    goal = (-HX + 0.3, rng.uniform(-0.25, 0.25))
    heading = math.atan2(goal[1] - oy, goal[0] - ox)
    bx, by = ox + math.cos(heading) * 0.115, oy + math.sin(heading) * 0.115
    robots = {
        "yellow_1": (ox, oy, heading),
        "blue_1": (-HX + 0.45, rng.uniform(-0.4, 0.4), 0.0),
        "blue_0": (-HX + 0.15, 0.0, 0.0),
    }
    tactic = make_tactic("active_def")

    def until(env: Any, info: dict) -> str | None:
        events = info.get("events", ())
        if "goal_yellow" in events:
            return "conceded"
        if float(env.match.world.ball[0]) > 0.25 and env.match.world.last_touch == 1:
            return "cleared"
        return None

    r = run_scenario(
        {0: make_tactic("goalie"), 1: tactic}, robots, (bx, by), until=until, seconds=8.0, seed=seed,
        blue_robots=drive, realism=realism, yellow=_dribbling_opponent((ox, oy), goal, 0.3),
    )  # fmt: skip
    return {"outcome": r.outcome, "defended": r.outcome == "cleared"}
