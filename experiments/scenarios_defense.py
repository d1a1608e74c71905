"""Scenario benchmarks of the defensive tactics (``ssl-soccer bench tactics``): measured rates, not pass/fail.

Every function runs :func:`experiments.scenarios.run_scenario` episodes in the environment (blue defends −x,
so blue's team frame is the league frame; yellow acts in its own team frame, turned by π) and returns a dict
of measured figures:

* :func:`save_rate` — a goalie and a blocker against a yellow shooter that kicks at the widest open angle of
  blue's goal mouth from random places more than 1 m from blue's goal centre. A shot is *saved* when no goal
  follows within ``after_kick_s`` seconds of the kick; shots whose kick line misses the mouth are counted
  apart (``on_target``), and the save rate is over on-target shots (also given over all kicks).
* :func:`line_ball_goals` — a ball lying by blue's goal-line wall beside its goal (where no robot gets behind
  it), the goalie alone, and a yellow robot that drives through the ball along the line toward the goal
  centre (as a dribbling attacker does from the corner): how often the ball ends in the goal.
* :func:`mark_screen_distances` — a yellow robot drives around blue's half; a blue robot marks or screens it;
  the worst and mean distance from the tactic's ideal spot (computed from the true positions) after a
  settling time.
* :func:`defend_geometry_errors` — defend point / line / lane with the ball rolling slowly; the worst and mean
  distance from the ideal spot after a settling time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from experiments.scenarios import run_scenario
from playbook_agent.evaluation import shot_aim
from playbook_agent.tactics import make_tactic
from playbook_agent.tactics.defense import (
    defend_lane_spot,
    defend_line_spot,
    defend_point_spot,
    legal_field_point,
    mark_spot,
    screen_spot,
)
from sslenv.field import get_field
from sslenv.policies.control import go_to, predict, wrap_angle

__all__ = [
    "MovingOpponent",
    "Shooter",
    "defend_geometry_errors",
    "line_ball_goals",
    "mark_screen_distances",
    "save_rate",
]


def _action(motion: np.ndarray, kick: float = 0.0) -> np.ndarray:
    return np.array([motion[0], motion[1], motion[2], kick if kick > 0 else -1.0, -1.0], dtype=np.float32)


class Shooter:
    """A yellow robot that lines up behind the ball on the line to the widest open angle of blue's goal mouth
    (yellow's frame: blue's goal at +x; hysteresis 1°), then drives through the ball with the kicker armed.

    Args:
        index: Yellow robot id.
        aim_tolerance: Heading error within which it starts the push (rad).
        give_up_s: Kick anyway (at the current aim) after this long (s).
    """

    def __init__(self, index: int = 0, aim_tolerance: float = 0.025, give_up_s: float = 5.0) -> None:
        self.index = index
        self.agent = f"yellow_{index}"
        self.aim_tolerance = aim_tolerance
        self.give_up_s = give_up_s
        self.aim = None
        self.pushing = False
        self.push_since = 0.0
        self.kick_time: float | None = None
        self.kick_velocity: tuple[float, float] | None = None
        self.kick_position: tuple[float, float] | None = None
        self._kicks0: int | None = None

    def __call__(self, env: Any, obs: dict) -> dict:
        world = env.match.world
        if self._kicks0 is None:
            self._kicks0 = world.kicks
        if self.kick_time is None and world.kicks > self._kicks0:
            self.kick_time = world.time
            b = world.ball
            self.kick_velocity = (float(b[2]), float(b[3]))
            self.kick_position = (float(b[0]), float(b[1]))
        if self.kick_time is not None:
            return {self.agent: _action(np.zeros(3))}
        view = env.layout("yellow").decode(obs[self.agent], self.index)
        ego, ball = view.ego, view.ball
        spec = env.specs[env.n_blue + self.index]
        f = env.field
        bx, by = predict(ball)
        blockers = [(o.x, o.y) for o in view.opponents if o.seen]
        self.aim = shot_aim(blockers, (bx, by), f, post_margin=0.03, previous=self.aim)
        ax, ay = self.aim.target
        ux, uy = ax - bx, ay - by
        n = math.hypot(ux, uy) or 1.0
        ux, uy = ux / n, uy / n
        heading = math.atan2(uy, ux)
        ex, ey = predict(ego)
        rx, ry = ex - bx, ey - by
        along = rx * ux + ry * uy
        lateral = -rx * uy + ry * ux
        err = abs(wrap_angle(heading - ego.orientation))
        late = world.time > self.give_up_s
        if self.pushing:
            if abs(lateral) > 0.04 or along > 0.0 or world.time - self.push_since > 1.5:
                self.pushing = False
        elif (abs(lateral) < 0.012 and -0.24 < along < -0.13 and err < self.aim_tolerance) or (
            late and abs(lateral) < 0.03 and err < 0.08 and along < -0.1
        ):
            self.pushing, self.push_since = True, world.time
        if self.pushing:
            motion = go_to(ego, spec, (bx + ux * 0.15, by + uy * 0.15), heading, speed_limit=0.8)
            return {self.agent: _action(motion, 1.0)}
        motion = go_to(ego, spec, (bx - ux * 0.2, by - uy * 0.2), heading, speed_limit=1.2)
        return {self.agent: _action(motion)}


def _on_target(position: tuple[float, float], velocity: tuple[float, float], field: Any, decel: float) -> bool:
    """The kick's straight rolling line reaches blue's goal mouth (league x = −half_length)."""
    vx, vy = velocity
    s = math.hypot(vx, vy)
    if s < 1e-6 or vx >= 0:
        return False
    gx = -field.half_length
    dist = (position[0] - gx) / (-vx / s)
    y = position[1] + vy / s * dist
    return abs(y) < field.goal_width / 2 and s * s / (2 * decel) >= dist


def save_rate(
    n_shots: int = 30,
    seed: int = 0,
    block: Sequence[Any] = ("block", 0.3, 0.7, 1),
    min_distance: float = 1.0,
    max_distance: float = 1.9,
    after_kick_s: float = 3.0,
    realism: str = "cmdragons2002",
    goalie: bool = True,
    field: str = "cmdragons2002",
) -> dict:
    """Goalie (blue 0, unless ``goalie`` is False) and a blocker (blue 1, ``block`` its tactic, None for the
    goalie alone) against a shooter (yellow 0) from random places ``min_distance``–``max_distance`` m from
    blue's goal centre, within ±65°, on the field preset ``field``.

    Returns:
        ``{"shots", "kicked", "on_target", "goals", "goals_on_target", "saves_on_target", "save_rate"
        (over on-target shots), "save_rate_all" (over all kicks), "contacts", "results"}``.
    """
    rng = np.random.default_rng(seed)
    field_name = field
    field = get_field(field_name)
    gx = -field.half_length
    goals = goals_on = on_target = kicked = contacts = 0
    results = []
    for shot in range(n_shots):
        while True:  # a ball place with room for the shooter behind it (0.3 m further from our goal)
            dist = rng.uniform(min_distance, max_distance)
            angle = rng.uniform(-math.radians(65), math.radians(65))
            bx, by = gx + dist * math.cos(angle), dist * math.sin(angle)
            ux, uy = gx - bx, -by
            n = math.hypot(ux, uy)
            ux, uy = ux / n, uy / n
            sx, sy = bx - ux * 0.3, by - uy * 0.3  # the shooter, behind the ball
            if abs(by) <= field.half_width - 0.3 and abs(sy) <= field.half_width - 0.12:
                if abs(sx) <= field.half_length - 0.12 and abs(bx) <= field.half_length - 0.3:
                    break
        robots = {
            "yellow_0": (bx - ux * 0.3, by - uy * 0.3, math.atan2(uy, ux)),
            "blue_0": (gx + 0.15, 0.0, 0.0),
            "blue_1": (gx + 0.5, 0.3 * (1 if by > 0 else -1), 0.0),
        }
        tactics = {0: make_tactic("goalie")} if goalie else {}
        if block is not None:
            tactics[1] = make_tactic(*block)
        shooter = Shooter(0)

        def until(env: Any, info: dict, shooter: Shooter = shooter) -> str | None:
            events = info.get("events", ())
            if "goal_yellow" in events:
                return "goal"
            if "goal_blue" in events:
                return "own_goal_yellow"
            if shooter.kick_time is not None and env.match.world.time - shooter.kick_time > after_kick_s:
                return "saved"
            return None

        r = run_scenario(
            tactics,
            robots,
            (bx, by),
            until=until,
            seconds=shooter.give_up_s + 1.5 + after_kick_s,
            seed=seed * 1000 + shot,
            realism=realism,
            field_name=field_name,
            yellow=shooter,
            yellow_agents={"yellow_0"},
        )
        contacts += r.contacts
        was_kicked = shooter.kick_time is not None
        on = was_kicked and _on_target(shooter.kick_position, shooter.kick_velocity, field, 0.3)
        kicked += was_kicked
        on_target += on
        goal = r.outcome == "goal"
        goals += goal
        goals_on += goal and on
        results.append({"ball": (bx, by), "outcome": r.outcome, "kicked": was_kicked, "on_target": on, "time": r.time})
    saves_on = on_target - goals_on
    return {
        "shots": n_shots,
        "kicked": kicked,
        "on_target": on_target,
        "goals": goals,
        "goals_on_target": goals_on,
        "saves_on_target": saves_on,
        "save_rate": saves_on / on_target if on_target else math.nan,
        "save_rate_all": (kicked - goals) / kicked if kicked else math.nan,
        "contacts": contacts,
        "results": results,
    }


class MovingOpponent:
    """A yellow robot driving a loop of waypoints given in the *league* frame (converted to yellow's frame).

    Args:
        waypoints: League-frame points visited in order, forever.
        index: Yellow robot id.
        speed: Speed cap (m/s).
    """

    def __init__(self, waypoints: Sequence[tuple[float, float]], index: int = 0, speed: float = 0.8) -> None:
        self.waypoints = [(-x, -y) for x, y in waypoints]  # yellow's team frame
        self.index = index
        self.agent = f"yellow_{index}"
        self.speed = speed
        self.k = 0

    def __call__(self, env: Any, obs: dict) -> dict:
        view = env.layout("yellow").decode(obs[self.agent], self.index)
        ego = view.ego
        tx, ty = self.waypoints[self.k]
        if math.hypot(ego.x - tx, ego.y - ty) < 0.08:
            self.k = (self.k + 1) % len(self.waypoints)
            tx, ty = self.waypoints[self.k]
        spec = env.specs[env.n_blue + self.index]
        motion = go_to(ego, spec, (tx, ty), math.atan2(ty - ego.y, tx - ego.x), speed_limit=self.speed)
        return {self.agent: _action(motion)}


def line_ball_goals(
    n_cases: int = 24,
    seed: int = 1,
    push: bool = True,
    config: Any = None,
    seconds: float = 5.0,
    realism: str = "cmdragons2002",
) -> dict:
    """The goalie (blue 0, alone) against a ball by our goal-line wall beside the goal: ``n_cases`` places
    0.03–0.12 m in front of the line and 0.33–0.55 m out (alternating sides, drawn from ``seed``), with a yellow
    robot 0.25 m further out along the line that drives through the ball toward our goal centre at 0.8 m/s
    (``push``; without it the ball lies still). ``config`` replaces the goalie's
    :class:`~playbook_agent.tactics.defense.DefenseConfig`.

    Returns:
        ``{"cases", "goals", "safe" (no goal, and at the end the ball beyond |y| 0.5 m or more than 0.3 m in
        front of the line), "results"}``.
    """
    field = get_field("cmdragons2002")
    gx = -field.half_length
    rng = np.random.default_rng(seed)
    goals = safe = 0

    def until(env: Any, info: dict) -> str | None:
        events = info.get("events", ())
        return "goal" if "goal_yellow" in events else "other" if "goal_blue" in events else None

    results = []
    for k in range(n_cases):
        side = 1.0 if k % 2 else -1.0
        y = side * rng.uniform(0.33, 0.55)
        x = gx + rng.uniform(0.03, 0.12)
        robots = {"blue_0": (gx + 0.15, 0.0, 0.0)}
        yellow = None
        if push:
            robots["yellow_0"] = (max(x + 0.05, gx + 0.1), y + side * 0.25, math.atan2(-side, 0.0))
            yellow = MovingOpponent([(x, 0.0), (x, 0.0)], 0, speed=0.8)
        goalie = make_tactic("goalie")
        if config is not None:
            goalie.config = config
        r = run_scenario(
            {0: goalie},
            robots,
            (x, y),
            until=until,
            seconds=seconds,
            seed=seed * 1000 + k,
            realism=realism,
            yellow=yellow,
            yellow_agents={"yellow_0"} if push else None,
            sample=lambda env, team: (float(env.match.world.ball[0]), float(env.match.world.ball[1])),
        )
        bx, by = r.samples[-1] if r.samples else (math.nan, math.nan)
        goal = r.outcome == "goal"
        goals += goal
        out = not goal and (abs(by) > 0.5 or bx > gx + 0.3)
        safe += out
        results.append({"ball": (x, y), "outcome": r.outcome, "time": r.time, "end": (bx, by)})
    return {"cases": n_cases, "goals": goals, "safe": safe, "results": results}


_LOOP = ((-0.35, 0.65), (-0.6, 0.0), (-0.35, -0.65), (-0.1, 0.0))
_SCREEN_LOOP = ((-0.35, 0.65), (-0.6, 0.2), (-0.35, -0.2), (-0.1, 0.2))

MARK_SCREEN_CASES: tuple[tuple[tuple[Any, ...], tuple[float, float], tuple[tuple[float, float], ...]], ...] = (
    (("mark", 3, "ball"), (-1.0, 0.75), _LOOP),
    (("mark", 3, "our_goal"), (-1.0, 0.75), _LOOP),
    (("mark", 3, "their_goal"), (-1.0, 0.75), _LOOP),
    (("screen", 3), (-1.0, -0.9), _SCREEN_LOOP),
)
"""``(tactic, ball, opponent loop)``: the screen's loop stays more than 0.27 m from the ball → their-goal
line (where an opponent crosses that line the screen spot flips to the other side)."""


def mark_screen_distances(
    seed: int = 0,
    seconds: float = 8.0,
    settle_s: float = 1.5,
    speed: float = 0.8,
    cases: Sequence[tuple[tuple[Any, ...], tuple[float, float], Sequence[tuple[float, float]]]] = MARK_SCREEN_CASES,
) -> dict:
    """Yellow robot 1 drives a loop of waypoints in blue's half at ``speed`` (it is the most downfield
    opponent: opponent role 3 by default); blue 1 runs each case's tactic. Returns ``{case: {"worst",
    "mean", "contacts"}}``: the distance from blue 1 to the ideal spot (true positions, made legal) after
    ``settle_s`` (m), and blue's contacts."""
    out = {}
    for case, ball, loop in cases:
        tactic = make_tactic(*case)

        def sample(env: Any, team: Any, case: tuple = case) -> float | None:
            w = env.match.world
            if w.time < settle_s:
                return None
            me = w.robots[1, 0:2]
            opp = w.robots[env.n_blue + 1, 0:2]
            b = w.ball
            if case[0] == "screen":
                spot = screen_spot((opp[0], opp[1]), (b[0], b[1]), (1.4, 0.0))
            else:
                toward = {"ball": (b[0], b[1]), "our_goal": (-1.4, 0.0), "their_goal": (1.4, 0.0)}[case[2]]
                spot = mark_spot((opp[0], opp[1]), toward)
            spot = legal_field_point(spot[0], spot[1], env.field)
            return math.hypot(me[0] - spot[0], me[1] - spot[1])

        mover = MovingOpponent(loop, 1, speed)  # yellow 0 is their goalie for the referee
        opp0 = loop[-1]
        robots = {"yellow_1": (opp0[0], opp0[1], 0.0), "blue_1": (-0.6, 0.0, 0.0)}
        r = run_scenario(
            {1: tactic},
            robots,
            ball,
            until=lambda env, info: None,
            seconds=seconds,
            seed=seed,
            yellow=mover,
            yellow_agents={"yellow_1"},
            sample=sample,
        )
        d = [s for s in r.samples if s is not None]
        out[" ".join(str(c) for c in case)] = {"worst": max(d), "mean": float(np.mean(d)), "contacts": r.contacts}
    return out


def defend_geometry_errors(
    seed: int = 0,
    seconds: float = 3.5,
    settle_s: float = 1.0,
    ball: tuple[float, float, float, float] = (0.2, -0.7, -0.15, 0.75),
) -> dict:
    """defend point / line / lane (blue 1) while the ball rolls slowly; returns ``{case: {"worst", "mean",
    "contacts"}}`` (m): the distance from the ideal spot (true ball, made legal) after ``settle_s``."""
    gx = -1.4
    cases = {
        "defend_point": (("defend_point", (gx, 0.0), 0.5, 0.8), (gx + 0.6, -0.2)),
        "defend_line": (("defend_line", (-0.8, -0.8), (-0.8, 0.8), 0.1, 0.4), (-0.6, -0.5)),
        "defend_lane": (("defend_lane", (-0.9, -0.7), (-0.6, 0.7)), (-0.85, -0.3)),
    }
    out = {}
    for name, (args, start) in cases.items():
        tactic = make_tactic(*args)

        def sample(env: Any, team: Any, args: tuple = args) -> float | None:
            w = env.match.world
            if w.time < settle_s:
                return None
            me = w.robots[1, 0:2]
            b = (float(w.ball[0]), float(w.ball[1]))
            if args[0] == "defend_point":
                spot = defend_point_spot(args[1], b, args[2], args[3])
            elif args[0] == "defend_line":
                spot = defend_line_spot(args[1], args[2], b, args[3], args[4])
            else:
                spot = defend_lane_spot(args[1], args[2], b, (gx, 0.0))
            spot = legal_field_point(spot[0], spot[1], env.field)
            return math.hypot(me[0] - spot[0], me[1] - spot[1])

        r = run_scenario(
            {1: tactic},
            {"blue_1": (start[0], start[1], 0.0)},
            ball,
            until=lambda env, info: None,
            seconds=seconds,
            seed=seed,
            sample=sample,
        )
        d = [s for s in r.samples if s is not None]
        out[name] = {"worst": max(d), "mean": float(np.mean(d)), "contacts": r.contacts}
    return out
