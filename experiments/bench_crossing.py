"""Navigation in the environment: five robots cross the field through five moving opponents (issue 4).

Each run (``cmdragons2002`` realism: 100 ms latency, noise, dropouts, lost commands) starts blue's five
robots on their own half and gives each a target on the other half, in a shuffled order, so their paths
cross each other and the middle of the field. Yellow's five robots patrol between random points in the middle
third at up to 1.2 m/s (they do not avoid anyone: they are the hostile traffic). Blue sees raw frames,
tracks through the latency (:class:`~playbook_agent.world.WorldModelBuilder`) and drives every robot with
:class:`~playbook_agent.navigation.Nav2Point` (ERRT, then Go2Point, then the velocity check). The ball lies in
a corner.

Reported: runs, robots that arrived (within 5 cm of the target before the time limit), collisions (a blue
robot's centre closer than two robot radii to another robot's, counted once per contact): blue–blue, and
blue–yellow where the blue robot was moving toward the other (ours to blame) — contacts where a yellow robot
drove into a standing or receding blue one are counted apart —, time to the last arrival, and the planning
time per robot per frame.
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np

from playbook_agent.motion import MotionTarget
from playbook_agent.navigation import Nav2Point
from playbook_agent.world import WorldModelBuilder
from sslenv.policies.control import go_to
from sslenv.tracking import TrackerConfig
from sslenv.types import Team

__all__ = ["run_crossing"]

ARRIVE_M = 0.05
TIME_LIMIT_S = 8.0
OPPONENT_SPEED = 1.2


def _one_run(seed: int, realism: str) -> dict[str, Any]:
    from sslenv import ssl_soccer_v0

    rng = np.random.default_rng(seed)
    env = ssl_soccer_v0.parallel_env(realism=realism, observe={"blue": "frames", "yellow": "vector"})
    f = env.field
    hx, hy = f.half_length, f.half_width
    ys = np.linspace(-hy + 0.3, hy - 0.3, 5)
    starts = {f"blue_{k}": (-hx + 0.3, float(ys[k]), 0.0) for k in range(5)}
    order = rng.permutation(5)
    targets = [MotionTarget(hx - 0.3, float(ys[order[k]]), 0.0) for k in range(5)]
    mid = [(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-hy + 0.25, hy - 0.25))) for _ in range(5)]
    robots = {**starts, **{f"yellow_{k}": (mid[k][0], mid[k][1], 0.0) for k in range(5)}}
    obs, _ = env.reset(seed=seed, options={"command": "FORCE_START", "robots": robots, "ball": (hx - 0.1, hy - 0.1)})
    dt = env.physics_config.dt
    config = TrackerConfig.matching(env.realism, env.physics_config, latency_s=dt)
    builder = WorldModelBuilder(Team.BLUE, f, 5, 5, config, env.specs[:5])
    navs = [Nav2Point(env.specs[k], dt, f, seed=seed * 10 + k) for k in range(5)]
    patrol = [(float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-hy + 0.25, hy - 0.25))) for _ in range(5)]
    layout = env.layout("yellow")
    world_state = env.match.world
    radius = env.specs[0].radius
    touching = np.zeros((5, 10), dtype=bool)
    collisions = {"blue_yellow": 0, "blue_blue": 0, "yellow_into_blue": 0}
    arrived_at: list[float | None] = [None] * 5
    plan_times: list[float] = []
    sent = None
    for step in range(int(TIME_LIMIT_S / dt)):
        view = obs["blue_0"]
        world = builder.update(view.frames, sent, view.time, defends_positive_x=False)
        actions: dict[str, np.ndarray] = {}
        sent = np.zeros((5, 3))
        for k in range(5):
            me = world.our_robot(k)
            if me is None or arrived_at[k] is not None and math.hypot(me.x - targets[k].x, me.y - targets[k].y) < 0.02:
                actions[f"blue_{k}"] = np.zeros(5)
                continue
            start = time.perf_counter()
            cmd = navs[k](world, k, targets[k])
            plan_times.append(time.perf_counter() - start)
            sent[k] = (cmd.motion.vx, cmd.motion.vy, cmd.motion.omega)
            actions[f"blue_{k}"] = cmd.motion.to_action(env.specs[k])
        for k in range(5):  # yellow: patrol, switching to a new random point on arrival
            me = layout.decode(obs[f"yellow_{k}"], k).ego
            tx, ty = patrol[k]
            if math.hypot(me.x - tx, me.y - ty) < 0.1:
                patrol[k] = (float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-hy + 0.25, hy - 0.25)))
            motion = go_to(me, env.specs[5 + k], patrol[k], speed_limit=OPPONENT_SPEED)
            actions[f"yellow_{k}"] = np.array([*motion, 0.0, 0.0])
        obs, *_ = env.step(actions)
        pos = world_state.robots[:, 0:2]
        gap = np.hypot(pos[:5, None, 0] - pos[None, :, 0], pos[:5, None, 1] - pos[None, :, 1])
        now_touching = gap < 2 * radius - 0.002
        for k in range(5):
            now_touching[k, k] = False
        onsets = now_touching & ~touching
        touching = now_touching
        if onsets.any():
            vel = world_state.robots[:, 3:5]
            for k, j in zip(*np.nonzero(onsets)):
                # ours to blame: our robot was moving toward the other one at the contact
                toward = (pos[j] - pos[k]) @ vel[k] > 0.05 * gap[k, j]
                if j >= 5:
                    collisions["blue_yellow" if toward else "yellow_into_blue"] += 1
                elif j > k:
                    collisions["blue_blue"] += 1
        t = (step + 1) * dt
        for k in range(5):
            if arrived_at[k] is None and math.hypot(pos[k, 0] - targets[k].x, pos[k, 1] - targets[k].y) < ARRIVE_M:
                arrived_at[k] = t
        if all(a is not None for a in arrived_at):
            break
    return {
        "arrived": sum(a is not None for a in arrived_at),
        "collisions": collisions,
        "last_arrival_s": max(a for a in arrived_at if a is not None) if any(arrived_at) else None,
        "plan_times": plan_times,
    }


def run_crossing(runs: int = 100, seed: int = 0, realism: str = "cmdragons2002") -> dict[str, Any]:
    """Run the crossing suite; returns counts and timings (see the module docstring)."""
    results = [_one_run(seed + r, realism) for r in range(runs)]
    times = [t for r in results for t in r["plan_times"]]
    arrivals = [r["last_arrival_s"] for r in results if r["arrived"] == 5 and r["last_arrival_s"] is not None]
    return {
        "runs": runs,
        "realism": realism,
        "robots": 5 * runs,
        "arrived": sum(r["arrived"] for r in results),
        "runs_all_arrived": sum(r["arrived"] == 5 for r in results),
        "collisions_blue_yellow": sum(r["collisions"]["blue_yellow"] for r in results),
        "collisions_blue_blue": sum(r["collisions"]["blue_blue"] for r in results),
        "contacts_yellow_into_standing_or_receding_blue": sum(r["collisions"]["yellow_into_blue"] for r in results),
        "runs_with_collisions": sum(r["collisions"]["blue_yellow"] + r["collisions"]["blue_blue"] > 0 for r in results),
        "last_arrival_s_median": statistics.median(arrivals) if arrivals else None,
        "nav2point_ms_median": statistics.median(times) * 1e3 if times else None,
        "nav2point_ms_p99": float(np.percentile(times, 99)) * 1e3 if times else None,
    }
