"""Measured figures of the positioning tactics (``playbook_agent.tactics.positioning``), for
``ssl-soccer bench tactics`` and the tests.

* :func:`choice_percentiles` — how good the chosen points are: on fixed seeded synthetic worlds, the
  percentile of the chosen point's exact criterion (:func:`~playbook_agent.tactics.positioning.reference_score`)
  among 200 random allowed points of the region, per region tactic.
* :func:`arrival_rates` — in the environment (``realism="cmdragons2002"``): the share of seeded runs in which
  the robot reaches its chosen point (within 5 cm, slow) without contacts and the point stays in the region.
* :func:`tick_timing` — the median time of one frame of ``tick()`` for a 5-robot team all running
  positioning tactics (µs).
* :func:`positioning_report` — all three.

Synthetic worlds are team frame (own goal at −x) on the ``cmdragons2002`` field: our goalie and theirs on
their goal lines, eight field robots at random places at least 0.3 m apart, the ball at rest in the middle
two thirds of the field (or rolling, for the loose ball), and a region per tactic where plays put them.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from playbook_agent.evaluation import Circle, Rect
from playbook_agent.tactics import Tactic, TacticContext, make_tactic
from playbook_agent.tactics.positioning import allowed_points, reference_score, scoring_frame
from playbook_agent.world import BallState, RobotState, WorldModel
from sslenv.field import get_field
from sslenv.robots import RobotSpec
from sslenv.types import Team

__all__ = [
    "FIELD",
    "REGION_TACTICS",
    "ArrivalRun",
    "arrival_run",
    "env_case",
    "five_robot_team",
    "SyntheticCase",
    "arrival_rates",
    "choice_percentiles",
    "percentile_of_choice",
    "positioning_report",
    "synthetic_case",
    "synthetic_context",
    "tick_timing",
]

FIELD = F = get_field("cmdragons2002")
REGION_TACTICS = {
    "pass": "position_for_pass",
    "loose_ball": "position_for_loose_ball",
    "deflection": "position_for_deflection",
    "rebound": "position_for_rebound",
}
"""Score kind → tactic name."""


def _robot(robot_id: int, x: float, y: float, theta: float = 0.0) -> RobotState:
    return RobotState(x, y, theta, 0.0, 0.0, 0.0, True, 0.0, robot_id)


@dataclass(frozen=True)
class SyntheticCase:
    """A fixed world and the region a tactic is given in it.

    Attributes:
        world: The world model (team frame).
        region: The region (a Circle or a Rect).
        robot_id: Our robot that runs the tactic.
        kind: The score kind (``"pass"``, ``"loose_ball"``, ``"deflection"``, ``"rebound"``).
    """

    world: WorldModel
    region: Any
    robot_id: int
    kind: str


def _spread(rng: np.random.Generator, n: int, taken: list[tuple[float, float]], box, gap: float = 0.3):
    out = []
    while len(out) < n:
        x = rng.uniform(box[0], box[2])
        y = rng.uniform(box[1], box[3])
        if all(math.hypot(x - a, y - b) >= gap for a, b in taken + out):
            out.append((x, y))
    return out


def synthetic_case(kind: str, seed: int) -> SyntheticCase:
    """A fixed seeded world and region for the region tactic ``kind`` (see the module docstring)."""
    if kind not in REGION_TACTICS:
        raise ValueError(f"kind must be one of {sorted(REGION_TACTICS)}, got {kind!r}")
    rng = np.random.default_rng(10_000 + seed * 7 + list(REGION_TACTICS).index(kind))
    hl, hw = FIELD.half_length, FIELD.half_width
    ball = (rng.uniform(-0.7, 0.7), rng.uniform(-0.8, 0.8))
    if kind == "pass":
        centre = (rng.uniform(0.0, 0.9), rng.uniform(-0.7, 0.7))
        region: Any = Circle(centre, 0.3)
    elif kind == "deflection":
        centre = (rng.uniform(0.4, 0.9), math.copysign(rng.uniform(0.2, 0.6), -ball[1]))
        region = Circle(centre, 0.3)
    elif kind == "rebound":
        x0 = rng.uniform(0.3, 0.7)
        region = Rect.from_corners((x0, -0.6), (x0 + 0.5, 0.6))
    else:
        centre = (rng.uniform(-0.5, 0.8), rng.uniform(-0.6, 0.6))
        region = Circle(centre, 0.4)
    taken = [ball, (-hl + 0.1, 0.0), (hl - 0.1, rng.uniform(-0.15, 0.15))]
    ours = _spread(rng, 4, taken, (-hl + 0.4, -hw + 0.15, hl - 0.3, hw - 0.15))
    theirs = _spread(rng, 4, taken + ours, (-hl + 0.4, -hw + 0.15, hl - 0.3, hw - 0.15))
    # our robot 1 is the passer, just behind the ball
    ours[0] = (ball[0] - 0.12, ball[1])
    bv = (0.0, 0.0)
    if kind == "loose_ball":
        speed = rng.uniform(0.5, 2.0)
        heading = rng.uniform(-math.pi, math.pi)
        bv = (speed * math.cos(heading), speed * math.sin(heading))
    world = WorldModel(
        0.0,
        tuple(_robot(i, x, y) for i, (x, y) in enumerate([taken[1], *ours])),
        tuple(_robot(i, x, y) for i, (x, y) in enumerate([taken[2], *theirs])),
        BallState(ball[0], ball[1], bv[0], bv[1], True, 0.0),
        Team.BLUE,
        FIELD,
    )
    return SyntheticCase(world, region, 4, kind)


def synthetic_context(world: WorldModel, rng: np.random.Generator, **changes: Any) -> TacticContext:
    """A fresh frame's context on ``world`` (default specs, our goalie 0)."""
    return TacticContext(world, FIELD, {i: RobotSpec() for i in range(5)}, rng=rng, **changes)


def percentile_of_choice(case: SyntheticCase, frames: int = 5, n_random: int = 200, seed: int = 0) -> float:
    """The percentile (0–100) of the chosen point's exact criterion among ``n_random`` random allowed points
    of the region, after ``frames`` frames of the tactic on the (static) world."""
    rng = np.random.default_rng(seed)
    tactic = make_tactic(REGION_TACTICS[case.kind], case.region)
    point = None
    for _ in range(frames):
        ctx = synthetic_context(case.world, rng)
        tactic.tick(ctx, case.robot_id)
        point = tactic.point
    ctx = synthetic_context(case.world, rng)
    assert point is not None
    chosen = reference_score(case.kind, ctx, point, case.robot_id)
    sample = case.region.sample(np.random.default_rng(seed + 1), 4 * n_random)
    sample = sample[allowed_points(sample, scoring_frame(ctx), case.robot_id)][:n_random]
    scores = np.array([reference_score(case.kind, ctx, p, case.robot_id) for p in sample.tolist()])
    return 100.0 * float(np.mean(scores <= chosen + 1e-12))


def choice_percentiles(n_worlds: int = 10, frames: int = 5, n_random: int = 200, seed: int = 0) -> dict[str, dict]:
    """Per region tactic, the percentiles of the chosen points over ``n_worlds`` fixed worlds: mean, min and
    the share at or above the 75th."""
    out: dict[str, dict] = {}
    for kind in REGION_TACTICS:
        values = [percentile_of_choice(synthetic_case(kind, seed + k), frames, n_random, seed) for k in range(n_worlds)]
        out[REGION_TACTICS[kind]] = {
            "mean_percentile": float(np.mean(values)),
            "min_percentile": float(np.min(values)),
            "share_at_least_75": float(np.mean(np.array(values) >= 75.0)),
            "percentiles": values,
        }
    return out


# --------------------------------------------------------------------------------------------- timing


def five_robot_team(region_offset: float = 0.0) -> dict[int, Tactic]:
    """Five robots, every one running a positioning tactic (the timing's team)."""
    return {
        0: make_tactic("position", (-1.25, 0.0)),
        1: make_tactic("position_for_pass", Circle((0.9, 0.45 + region_offset), 0.3)),
        2: make_tactic("position_for_deflection", Circle((0.9, -0.45), 0.3)),
        3: make_tactic("position_for_rebound", Rect.from_corners((0.5, -0.6), (1.0, 0.6))),
        4: make_tactic("position_for_loose_ball", Circle((0.2, 0.0), 0.5)),
    }


def tick_timing(frames: int = 300, seed: int = 0, team: Callable[[], dict[int, Tactic]] = five_robot_team) -> dict:
    """Median and quantiles of one frame of ``tick()`` for five robots on positioning tactics (µs), on a
    fixed synthetic world (a fresh context each frame, as the team builds one)."""
    case = synthetic_case("pass", seed)
    tactics = team()
    rng = np.random.default_rng(seed)
    times = []
    for _ in range(frames):
        ctx = synthetic_context(case.world, rng)
        t0 = time.perf_counter()
        for rid, tactic in tactics.items():
            tactic.tick(ctx, rid)
        times.append(time.perf_counter() - t0)
    us = np.array(times) * 1e6
    return {
        "median_us": float(np.median(us)),
        "p10_us": float(np.percentile(us, 10)),
        "p90_us": float(np.percentile(us, 90)),
        "per_robot_median_us": float(np.median(us) / len(tactics)),
    }


# --------------------------------------------------------------------------------------------- in the env


@dataclass(frozen=True)
class ArrivalRun:
    """One env run of a region tactic: did the robot reach its point?

    Attributes:
        tactic: Tactic name.
        seed: Run seed.
        arrived: Ended within 5 cm of the chosen point and slower than 0.1 m/s.
        error: Final distance to the chosen point (m).
        time: Seconds until arrival (or the limit).
        contacts: Contacts with other robots.
        stayed_in_region: Every chosen point lay in the region.
    """

    tactic: str
    seed: int
    arrived: bool
    error: float
    time: float
    contacts: int
    stayed_in_region: bool


def env_case(kind: str, seed: int) -> tuple[dict[int, Tactic], dict, tuple, Any]:
    """Tactics, robot placements (league frame = blue's team frame), ball and region of an env run."""
    rng = np.random.default_rng(20_000 + 13 * seed + list(REGION_TACTICS).index(kind))
    case = synthetic_case(kind, seed)
    region = case.region
    robots: dict[str, tuple[float, float, float]] = {}
    for r in case.world.ours:
        robots[f"blue_{r.id}"] = (r.x, r.y, 0.0)
    for r in case.world.theirs:
        robots[f"yellow_{r.id}"] = (r.x, r.y, math.pi)
    # our positioning robot starts 1-2 m from its region
    cx, cy = region.center
    for _ in range(100):
        x, y = rng.uniform(-1.0, 0.6), rng.uniform(-0.9, 0.9)
        others = [p[:2] for k, p in robots.items() if k != "blue_4"]
        if 0.8 <= math.hypot(x - cx, y - cy) <= 2.0 and all(math.hypot(x - a, y - b) > 0.35 for a, b in others):
            break
    robots["blue_4"] = (x, y, 0.0)
    b = case.world.ball
    ball = (b.x, b.y, b.vx * 0.5, b.vy * 0.5)
    return {4: make_tactic(REGION_TACTICS[kind], region)}, robots, ball, region


def arrival_run(kind: str, seed: int, seconds: float = 6.0) -> ArrivalRun:
    """Run one region tactic in the env (``realism="cmdragons2002"``) until its robot is on its point."""
    from experiments.scenarios import run_scenario

    tactics, robots, ball, region = env_case(kind, seed)
    tactic = tactics[4]
    state: dict[str, Any] = {"in_region": True, "error": math.inf, "arrived_at": None}

    def sample(env: Any, team: Any) -> None:
        if tactic.point is not None and tactic.in_region and not region.contains(tactic.point):
            state["in_region"] = False

    def until(env: Any, info: dict) -> str | None:
        if tactic.point is None:
            return None
        x, y, vx, vy = (float(v) for v in env.match.world.robots[4, [0, 1, 3, 4]])
        state["error"] = math.hypot(x - tactic.point[0], y - tactic.point[1])
        if state["error"] <= 0.05 and math.hypot(vx, vy) <= 0.1:
            return "arrived"
        return None

    result = run_scenario(tactics, robots, ball, until=until, seconds=seconds, seed=seed, sample=sample)
    return ArrivalRun(
        REGION_TACTICS[kind],
        seed,
        result.outcome == "arrived",
        float(state["error"]),
        result.time,
        result.contacts,
        bool(state["in_region"]),
    )


def arrival_rates(n_runs: int = 5, seed: int = 0, kinds: tuple[str, ...] = tuple(REGION_TACTICS)) -> dict[str, dict]:
    """Per region tactic over ``n_runs`` seeded env runs: arrival rate, median arrival time (s), contacts, and
    the share of runs whose chosen points all stayed in the region."""
    out: dict[str, dict] = {}
    for kind in kinds:
        runs = [arrival_run(kind, seed + k) for k in range(n_runs)]
        arrived = [r for r in runs if r.arrived]
        out[REGION_TACTICS[kind]] = {
            "arrival_rate": len(arrived) / len(runs),
            "median_time_s": statistics.median(r.time for r in arrived) if arrived else math.inf,
            "contacts": sum(r.contacts for r in runs),
            "in_region_rate": float(np.mean([r.stayed_in_region for r in runs])),
            "runs": runs,
        }
    return out


def positioning_report(n_worlds: int = 10, n_runs: int = 5, seed: int = 0) -> dict[str, Any]:
    """Everything above, for ``ssl-soccer bench tactics``."""
    return {
        "choice_percentiles": choice_percentiles(n_worlds, seed=seed),
        "tick_timing": tick_timing(seed=seed),
        "arrival_rates": arrival_rates(n_runs, seed=seed),
    }
