"""Tactic scenarios in the environment: the scenario tests' and ``ssl-soccer bench tactics``' runner.

A scenario places robots and ball, gives blue robots tactics (a :class:`~playbook_agent.tactics.TacticTeam`,
observing raw frames through the tracker), drives yellow robots with a team policy or a per-step function,
and runs until an *eventually* condition decides the outcome or time runs out, checking *always*
invariants every step: contacts of our robots with any other robot (counted once per contact) and the ball
staying on the field.

All positions are league frame at reset; blue defends −x (so the team frame of blue is the league frame).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from playbook_agent.tactics import Tactic, TacticTeam
from sslenv.policies.base import TeamContext, make_team
from sslenv.tracking import TrackerConfig

__all__ = ["ScenarioResult", "run_scenario", "park_positions"]


@dataclass
class ScenarioResult:
    """What happened.

    Attributes:
        outcome: What the ``until`` function returned, or ``"timeout"``.
        time: Seconds simulated.
        contacts: Contacts of our robots with other robots (onsets).
        ball_left_field: The ball went out of the field (out of play, not into a goal).
        events: Referee events seen.
        samples: What ``sample`` returned each step (for "always" checks such as staying on a line).
    """

    outcome: str
    time: float
    contacts: int
    ball_left_field: bool
    events: list[str] = field(default_factory=list)
    samples: list[Any] = field(default_factory=list)


def park_positions(
    team: str,
    ids: list[int],
    field_half_length: float,
    field_half_width: float,
    keep_clear: list[tuple[float, float]] | None = None,
) -> dict:
    """Out-of-the-way places for unused robots (league frame): the corners at the team's own goal line, then
    along that goal line toward the goal, then along the touch lines of its own half — skipping any spot
    within 0.3 m of a point of ``keep_clear`` (placed robots, the ball)."""
    sign = -1.0 if team == "blue" else 1.0
    x = sign * (field_half_length - 0.1)
    spots = []
    for row in range(3):
        for side in (1.0, -1.0):
            spots.append((x, side * (field_half_width - 0.1 - 0.22 * row)))
    for k in range(1, 5):
        for side in (1.0, -1.0):
            spots.append((x - sign * 0.25 * k, side * (field_half_width - 0.1)))
    clear = keep_clear or []
    free = [p for p in spots if all(math.dist(p, q) > 0.3 for q in clear)]
    if len(free) < len(ids):
        raise ValueError(f"no room to park {len(ids)} {team} robots clear of {clear}")
    return {f"{team}_{i}": (sx, sy, 0.0) for i, (sx, sy) in zip(ids, free)}


def run_scenario(
    tactics: dict[int, Tactic],
    robots: dict[str, tuple[float, float, float]],
    ball: tuple[float, ...],
    *,
    until: Callable[[Any, dict], str | None],
    seconds: float = 6.0,
    seed: int = 0,
    realism: str = "cmdragons2002",
    yellow: str | Callable[[Any, dict], dict] | None = None,
    yellow_agents: set[str] | None = None,
    roles: dict[int, int] | None = None,
    blue_robots: str = "omni",
    sample: Callable[[Any, TacticTeam], Any] | None = None,
    field_name: str = "cmdragons2002",
    kick: Any = None,
) -> ScenarioResult:
    """Run one scenario (see the module docstring).

    Args:
        tactics: Blue robot id → tactic.
        robots: Reset positions ``{"blue_0": (x, y, θ), ...}`` (league frame); robots not listed are parked
            (:func:`park_positions`).
        ball: ``(x, y[, vx, vy])``.
        until: ``until(env, infos)`` after every step: an outcome string ends the run, None goes on.
        seconds: Time limit.
        seed: Env and team seed.
        realism: Realism preset.
        yellow: A registered team name for yellow (``"scripted"``), or ``f(env, obs) -> actions``, or None
            (yellow stands still).
        yellow_agents: Only these yellow agents act (the others stand still), e.g. ``{"yellow_0"}`` for a lone
            scripted goalie.
        roles: Play role → blue robot id (``pass 2``).
        blue_robots: Blue robot preset.
        sample: ``sample(env, team)`` after every step; results are kept in ``samples``.
        field_name: Field preset.
        kick: Blue's kick-skill parameters (:class:`~playbook_agent.skills.KickConfig`); None: the defaults.
    """
    from sslenv import ssl_soccer_v0

    observe = {"blue": "frames", "yellow": "vector"}
    env = ssl_soccer_v0.parallel_env(realism=realism, observe=observe, blue_robots=blue_robots, field=field_name)
    f = env.field
    placed = dict(robots)
    n = env.n_blue
    for team in ("blue", "yellow"):
        free = [i for i in range(n) if f"{team}_{i}" not in placed]
        clear = [(float(p[0]), float(p[1])) for p in placed.values()] + [(float(ball[0]), float(ball[1]))]
        placed.update(park_positions(team, free, f.half_length, f.half_width, clear))
    obs, _ = env.reset(seed=seed, options={"command": "FORCE_START", "robots": placed, "ball": tuple(ball)})
    ctx = TeamContext.from_env(env, "blue")
    tracker = TrackerConfig.matching(env.realism, env.physics_config, latency_s=env.physics_config.dt)
    team = TacticTeam(ctx, tactics, tracker_config=tracker, roles=roles, seed=seed, kick=kick)
    yellow_policy = None
    if isinstance(yellow, str):
        yellow_policy = make_team(yellow, TeamContext.from_env(env, "yellow"))
        yellow_policy.reset(seed)
    world = env.match.world
    radius = env.specs[0].radius
    touching = np.zeros((n, len(env.specs)), dtype=bool)
    contacts = 0
    left = False
    events: list[str] = []
    samples: list[Any] = []
    outcome = "timeout"
    steps = int(round(seconds / env.physics_config.dt))
    done_steps = 0
    for _ in range(steps):
        done_steps += 1
        blue_obs = {a: o for a, o in obs.items() if a.startswith("blue")}
        actions = team.act(blue_obs)
        if yellow_policy is not None:
            y_obs = {a: o for a, o in obs.items() if a.startswith("yellow")}
            y_act = yellow_policy.act(y_obs)
        elif callable(yellow):
            y_act = yellow(env, obs)
        else:
            y_act = {}
        if yellow_agents is not None:
            y_act = {a: v for a, v in y_act.items() if a in yellow_agents}
        actions.update(y_act)
        obs, _, terms, truncs, infos = env.step(actions)
        pos = world.robots[:, 0:2]
        gap = np.hypot(pos[:n, None, 0] - pos[None, :, 0], pos[:n, None, 1] - pos[None, :, 1])
        now = gap < 2 * radius - 0.002
        np.fill_diagonal(now[:, :n], False)
        onsets = now & ~touching
        touching = now
        # a blue–blue contact shows twice (i,j and j,i)
        contacts += int(onsets[:, n:].sum()) + int(np.triu(onsets[:, :n], 1).sum())
        info = next(iter(infos.values()), {}) if infos else {}
        for e in info.get("events", ()):
            events.append(e)
            if e == "ball_out":
                left = True
        if sample is not None:
            samples.append(sample(env, team))
        verdict = until(env, info)
        if verdict is not None:
            outcome = verdict
            break
        if any(terms.values()) or any(truncs.values()):
            break
    time = done_steps * env.physics_config.dt
    env.close()
    return ScenarioResult(outcome, time, contacts, left, events, samples)


def goal_or_stop(env: Any, info: dict) -> str | None:
    """``until`` for shots: "goal" when blue scores, "saved" when yellow touched the ball last and it is
    slow or the ball is out, "missed" when it is out otherwise or stops without a goal."""
    events = info.get("events", ())
    if "goal_blue" in events:
        return "goal"
    if "goal_yellow" in events:
        return "own_goal"
    if "ball_out" in events:
        return "missed"
    return None


def ball_speed(env: Any) -> float:
    """The true ball speed (m/s)."""
    b = env.match.world.ball
    return math.hypot(float(b[2]), float(b[3]))
