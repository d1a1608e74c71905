"""Benchmarks, each printing a JSON object with a ``checks`` list (see ``ssl-soccer bench NAME --json``).

``env``: control steps per second of the full environment (5 v 5 on the 2002 field with the
``cmdragons2002`` realism, 6 v 6 on the division B field with ``realistic``) under random actions, and —
interleaved in the same run — the same scene stepped as bare physics: the same ``PhysicsWorld`` (pymunk
bodies, drive model, substeps, kicker and dribbler) fed the same commands, with no observations, vision
noise, radio or referee. The ratio of the medians is the env's overhead factor.
"""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["BENCHMARKS", "bench_env", "check"]


def check(name: str, value: float, unit: str, target: str) -> dict[str, Any]:
    """One check record; ``target`` is ``"<= X"`` or ``">= X"``."""
    op, _, bound_text = target.partition(" ")
    bound = float(bound_text)
    met = value <= bound if op == "<=" else value >= bound
    return {"name": name, "value": round(float(value), 4), "unit": unit, "target": target, "met": bool(met)}


def _scene(field: str, realism: str, seed: int, steps: int) -> dict[str, Any]:
    from sslenv.physics.world import PhysicsWorld
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv(field=field, realism=realism)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    agents = list(env.possible_agents)
    raw = rng.uniform(-1.0, 1.0, (steps, len(agents), 5)).astype(np.float32)
    actions = [{a: raw[k, i] for i, a in enumerate(agents)} for k in range(steps)]
    # the bare-physics twin: the same world type, same specs, fed the same (scaled) commands
    world = PhysicsWorld(env.field, env.specs, env.physics_config, env.n_blue)
    for i in range(world.n_robots):
        world.place_robot(i, *env.match.world.robots[i, 0:3])
    scale = np.array([[s.max_speed, s.max_speed, s.peak_angular_speed, world.kick_max_speed, 1.0] for s in env.specs])
    commands = [
        np.maximum(np.clip(raw[k].astype(np.float64), -1, 1) * scale, [-np.inf, -np.inf, -np.inf, 0, 0])
        for k in range(steps)
    ]
    return {
        "env": env,
        "actions": actions,
        "world": world,
        "commands": commands,
        "physics_rng": np.random.default_rng(seed + 1),
    }


def _time_env(scene: dict[str, Any]) -> float:
    env = scene["env"]
    step = env.step
    actions = scene["actions"]
    if not env.agents:
        env.reset()
    start = time.perf_counter()
    for a in actions:
        step(a)
        if not env.agents:  # pragma: no cover - a match does not end within a benchmark block
            env.reset()
    return time.perf_counter() - start


def _time_floor(scene: dict[str, Any]) -> float:
    world = scene["world"]
    rng = scene["physics_rng"]
    step = world.step
    start = time.perf_counter()
    for c in scene["commands"]:
        step(c, rng)
    return time.perf_counter() - start


def _physics_share(scene: dict[str, Any]) -> float:
    """Seconds the env's own physics step takes inside one env block (timed from inside; not a target).

    Interleaved with the rest of the env's work, the same physics step runs slower than in the bare
    tight loop (colder caches); this figure shows how much."""
    world = scene["env"].match.world
    inner = world.step
    spent = [0.0]

    def timed(commands: np.ndarray, rng: np.random.Generator) -> None:
        t = time.perf_counter()
        inner(commands, rng)
        spent[0] += time.perf_counter() - t

    world.step = timed  # type: ignore[method-assign]
    try:
        _time_env(scene)
    finally:
        del world.step
    return spent[0]


def bench_env(repeats: int = 7, steps: int = 1500, seed: int = 0) -> dict[str, Any]:
    """The env benchmark (see the module docstring). Returns the JSON-ready result."""
    cases = {
        "5v5_cmdragons2002": ("cmdragons2002", "cmdragons2002"),
        "6v6_division_b": ("division_b", "realistic"),
    }
    results: dict[str, Any] = {}
    for name, (field, realism) in cases.items():
        scene = _scene(field, realism, seed, steps)
        _time_env(scene)  # warm-up
        _time_floor(scene)
        env_times, floor_times = [], []
        for _ in range(repeats):
            env_times.append(_time_env(scene))
            floor_times.append(_time_floor(scene))
        physics_in_env = _physics_share(scene)
        env_t = statistics.median(env_times)
        floor_t = statistics.median(floor_times)
        dt = scene["env"].physics_config.dt
        results[name] = {
            "field": field,
            "realism": realism,
            "robots": len(scene["env"].possible_agents),
            "env_steps_per_s": steps / env_t,
            "env_sim_s_per_wall_s": steps * dt / env_t,
            "bare_physics_steps_per_s": steps / floor_t,
            "bare_physics_sim_s_per_wall_s": steps * dt / floor_t,
            "env_over_bare_physics": env_t / floor_t,
            "env_us_per_step": env_t / steps * 1e6,
            "bare_physics_us_per_step": floor_t / steps * 1e6,
            "physics_inside_env_us_per_step": physics_in_env / steps * 1e6,
        }
    checks = [
        check(
            "6v6 division_b env control steps per second",
            results["6v6_division_b"]["env_steps_per_s"],
            "steps/s",
            ">= 3000",
        ),
        check(
            "6v6 division_b env time / bare-physics time",
            results["6v6_division_b"]["env_over_bare_physics"],
            "ratio",
            "<= 3.0",
        ),
        check(
            "5v5 cmdragons2002 env time / bare-physics time",
            results["5v5_cmdragons2002"]["env_over_bare_physics"],
            "ratio",
            "<= 3.0",
        ),
    ]
    return {
        "benchmark": "env",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "repeats": repeats,
        "steps_per_repeat": steps,
        "statistic": "median over repeats, env and bare physics interleaved in one process",
        "results": {
            k: {m: (round(v, 3) if isinstance(v, float) else v) for m, v in r.items()} for k, r in results.items()
        },
        "checks": checks,
    }


def _bench_tracker(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_tracker import bench_tracker

    return bench_tracker(**kwargs)


def _bench_motion(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_motion import bench_motion

    return bench_motion(**kwargs)


def _bench_errt(crossing_runs: int = 100, **kwargs: Any) -> dict[str, Any]:
    """The planner suite (``experiments.bench_errt``) and, in the same record, the in-env crossing runs
    (``experiments.bench_crossing``)."""
    from experiments.bench_crossing import run_crossing
    from experiments.bench_errt import bench_errt

    record = bench_errt(**kwargs)
    if crossing_runs > 0:
        crossing = run_crossing(runs=crossing_runs, seed=kwargs.get("seed", 0))
        record["crossing"] = crossing
        record["checks"] += [
            check(
                "crossing runs: collisions of ours (blue into yellow, blue with blue)",
                crossing["collisions_blue_yellow"] + crossing["collisions_blue_blue"],
                "collisions",
                "<= 0",
            ),
            check(
                "crossing runs: robots that did not arrive", crossing["robots"] - crossing["arrived"], "robots", "<= 0"
            ),
        ]
    return record


def _bench_tactics(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_tactics import bench_tactics

    return bench_tactics(**kwargs)


def _bench_agent(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_agent import bench_agent

    return bench_agent(**kwargs)


def _bench_opponent_model(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_opponent_model import bench_opponent_model, pool_opponent_model

    if "pool" in kwargs:
        paths = kwargs.pop("pool")
        if kwargs:
            given = ", ".join("--" + k.replace("_", "-") for k in sorted(kwargs))
            raise ValueError(f"--pool recomputes stored records and plays no games: it takes no {given}")
        return pool_opponent_model([load_record(p) for p in paths])
    if "opponents" in kwargs:
        kwargs["opponents"] = tuple(o.strip() for o in str(kwargs["opponents"]).split(",") if o.strip())
    if "arms" in kwargs:
        kwargs["arms"] = tuple(a.strip() for a in str(kwargs["arms"]).split(","))
    return bench_opponent_model(**kwargs)


def load_record(path: str, what: str = "benchmark record") -> dict[str, Any]:
    """A JSON record (a benchmark's or a tournament's) from a file, with an error that names the file."""
    import json
    from pathlib import Path

    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ValueError(f"no {what} at {path!r}") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{path!r} is not a JSON {what}: {e}") from None


def _bench_hardware(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_hardware import bench_hardware

    return bench_hardware(**kwargs)


def _bench_train(**kwargs: Any) -> dict[str, Any]:
    from experiments.bench_train import bench_train

    return bench_train(**kwargs)


BENCHMARKS: dict[str, Callable[..., dict[str, Any]]] = {
    "env": bench_env,
    "tracker": _bench_tracker,
    "motion": _bench_motion,
    "errt": _bench_errt,
    "tactics": _bench_tactics,
    "agent": _bench_agent,
    "opponent-model": _bench_opponent_model,
    "hardware": _bench_hardware,
    "train": _bench_train,
}
"""Benchmark name → function returning the JSON record (keyword arguments: see each benchmark)."""
