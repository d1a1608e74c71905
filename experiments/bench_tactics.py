"""``ssl-soccer bench tactics``: every rate issue 5 asks of the tactic library, in one table.

All scenario figures come from seeded trials in the environment at ``cmdragons2002`` realism (see
:mod:`experiments.scenarios_ball`, :mod:`experiments.scenarios_defense`,
:mod:`experiments.scenarios_positioning`); the frame time is the median of one frame of ``tick()`` for a
5-robot team on a synthetic 5v5 world.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["bench_tactics", "frame_time_us"]


def _world_5v5(seed: int = 0):
    from playbook_agent.world import BallState, RobotState, WorldModel
    from sslenv.field import get_field
    from sslenv.types import Team

    f = get_field("cmdragons2002")
    rng = np.random.default_rng(seed)

    def robots(xlo: float, xhi: float, first_at_goal: float | None) -> tuple:
        out = []
        for i in range(5):
            if i == 0 and first_at_goal is not None:
                x, y = first_at_goal, 0.0
            else:
                x, y = rng.uniform(xlo, xhi), rng.uniform(-f.half_width + 0.2, f.half_width - 0.2)
            out.append(RobotState(x, y, rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0, True, 0.0, i))
        return tuple(out)

    ours = robots(-1.1, 0.6, -f.half_length + 0.1)
    theirs = robots(-0.6, 1.1, f.half_length - 0.1)
    ball = BallState(0.3, -0.2, -0.6, 0.2, True, 0.0)
    return WorldModel(1.0, ours, theirs, ball, Team.BLUE, f)


def frame_time_us(repeats: int = 300, seed: int = 0) -> dict[str, Any]:
    """Median time of one frame of tactic evaluation (``tick`` for every robot) for a 5-robot team: goalie,
    shoot, block, mark and position for pass, on a synthetic 5v5 world (µs)."""
    from playbook_agent.evaluation import Circle
    from playbook_agent.tactics import TacticContext, make_tactic
    from sslenv.robots import omnibot

    world = _world_5v5(seed)
    specs = {i: omnibot() for i in range(5)}
    team = [
        (0, make_tactic("goalie")),
        (1, make_tactic("shoot")),
        (2, make_tactic("block", 0.4, 0.8, 0)),
        (3, make_tactic("mark", 1)),
        (4, make_tactic("position_for_pass", Circle((0.6, 0.5), 0.4))),
    ]
    rng = np.random.default_rng(seed)
    times = []
    for _ in range(repeats):
        ctx = TacticContext(world, world.field, specs, roles={1: 1, 2: 4}, rng=rng)
        t0 = time.perf_counter()
        for rid, tactic in team:
            tactic.tick(ctx, rid)
        times.append(time.perf_counter() - t0)
    return {"median_us": statistics.median(times) * 1e6, "p90_us": float(np.percentile(times, 90)) * 1e6}


def _rate(fn: Callable, n: int, key: str, **kw: Any) -> float:
    from experiments.scenarios_ball import rate

    return rate(fn, n, key, **kw)["rate"]


def bench_tactics(trials: int = 30, seed: int = 0) -> dict[str, Any]:
    """Run every scenario suite; returns the record with its ``checks``."""
    from experiments import scenarios_ball as sb
    from experiments.bench import check

    t0 = time.perf_counter()
    record: dict[str, Any] = {"trials": trials, "realism": "cmdragons2002", "seed": seed}
    checks: list[dict[str, Any]] = []
    shoot_empty = _rate(sb.shoot_trial, trials, "goal", seed=seed)
    aimed = _rate(sb.shoot_trial, trials, "goal", seed=seed, goalie=True)
    naive = _rate(sb.shoot_trial, trials, "goal", seed=seed, goalie=True, mode="N")
    record.update(shoot_empty_goal=shoot_empty, shoot_vs_goalie=aimed, naive_vs_goalie=naive)
    checks.append(check("shoot on an empty goal: goals", shoot_empty, "rate", ">= 0.9"))
    checks.append(check("shoot vs the scripted goalie: goals", aimed, "rate", "> 0"))
    ratio = aimed / naive if naive > 0 else math.inf
    checks.append(check("shoot vs goalie: aimed / kick at the centre", min(ratio, 1e9), "ratio", ">= 2.0"))
    for name, fn, key, target, kw in (
        ("pass + receive past a passive opponent: completed", sb.pass_trial, "completed", ">= 0.8", {}),
        ("clear: ball into the other half", sb.clear_trial, "cleared", ">= 0.9", {}),
        ("steal from a slowly dribbling opponent", sb.steal_trial, "stolen", ">= 0.6", {}),
        ("dribble to pass: carried into the region", sb.dribble_trial, "carried", ">= 0.8", {}),
        ("dribble to shoot: carried into the region", sb.dribble_trial, "carried", ">= 0.8", {"shoot": True}),
    ):
        value = _rate(fn, trials, key, seed=seed, **kw)
        record[name] = value
        checks.append(check(name, value, "rate", target))
    for name, fn, key, target, kw in (
        ("diffbot: shoot on an empty goal", sb.shoot_trial, "goal", ">= 0.9", {"drive": "diff"}),
        ("diffbot: pass + receive completed", sb.pass_trial, "completed", ">= 0.8", {"drive": "diff"}),
        ("diffbot: steal", sb.steal_trial, "stolen", ">= 0.6", {"drive": "diff"}),
    ):
        value = _rate(fn, trials, key, seed=seed, **kw)
        record[name] = value
        checks.append(check(name, value, "rate", target))
    # a ball pinned in their corner (no lining-up point on the field aims at the goal): our own targets
    corner = [sb.corner_shot_trial(seed + k) for k in range(trials)]
    out_rate = sum(c["out_at"] is not None for c in corner) / trials
    wall_kicks = sum(c["wall_kicks"] for c in corner) / trials
    record["corner_shot"] = {
        "goals": sum(c["goal"] for c in corner) / trials,
        "out_of_the_corner": out_rate,
        "wall_kicks_per_trial": wall_kicks,
        "kicks_per_trial": sum(c["kicks"] for c in corner) / trials,
    }
    checks.append(check("ball pinned in their corner: out of the corner within 6 s", out_rate, "rate", ">= 0.9"))
    checks.append(check("ball pinned in their corner: kicks into a wall", wall_kicks, "per trial", "<= 0.1"))
    from experiments import scenarios_defense as sd
    from experiments import scenarios_positioning as sp

    saves = sd.save_rate(n_shots=trials, seed=seed)
    record["goalie_and_block"] = {k: v for k, v in saves.items() if k != "results"}
    name = "block + goalie vs a shooter from 1-1.9 m: saves of shots on target"
    checks.append(check(name, saves["save_rate"], "rate", ">= 0.7"))
    from dataclasses import replace

    from playbook_agent.tactics.defense import DEFAULT_CONFIG

    # the line-ball rule is an option, off by default (it wins this scenario, not games: DefenseConfig)
    line = sd.line_ball_goals(n_cases=trials, seed=seed + 1, config=replace(DEFAULT_CONFIG, line_ball_depth=0.13))
    record["line_ball"] = {k: v for k, v in line.items() if k != "results"}
    default = sd.line_ball_goals(n_cases=trials, seed=seed + 1)
    record["line_ball_default_goalie"] = {k: v for k, v in default.items() if k != "results"}
    name = (
        "goalie with the line-ball option (line_ball_depth 0.13; off by default) vs a ball pushed along our "
        "goal line from beside the goal: goals"
    )
    checks.append(check(name, line["goals"] / line["cases"], "rate", "<= 0.25"))
    seeds = range(seed, seed + 4)
    marks = [sd.mark_screen_distances(seed=s) for s in seeds]
    record["mark_screen"] = marks
    for case in marks[0]:
        worst = max(m[case]["worst"] for m in marks)
        checks.append(check(f"{case}: worst distance from its spot as the opponent moves", worst, "m", "<= 0.35"))
    geometry = [sd.defend_geometry_errors(seed=s) for s in seeds]
    record["defend_geometry"] = geometry
    for case in geometry[0]:
        worst = max(g[case]["worst"] for g in geometry)
        checks.append(check(f"{case}: worst distance from its geometry while the ball rolls", worst, "m", "<= 0.05"))
    percentiles = sp.choice_percentiles(10, seed=seed)
    record["positioning_percentiles"] = percentiles
    for kind, p in percentiles.items():
        checks.append(check(f"{kind}: chosen point's percentile among random points (worst world)", p["min_percentile"],
                            "percentile", ">= 75"))  # fmt: skip
    arrivals = sp.arrival_rates(5, seed=seed)
    record["positioning_arrivals"] = {k: {q: w for q, w in v.items() if q != "runs"} for k, v in arrivals.items()}
    frame = frame_time_us(seed=seed)
    record["frame_us"] = frame
    checks.append(check("one frame of tactic evaluation, 5 robots (median)", frame["median_us"] / 1e3, "ms", "<= 1.0"))
    record["seconds"] = time.perf_counter() - t0
    record["checks"] = checks
    return record
