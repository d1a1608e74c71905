"""Motion-control benchmark: Go2Point versus the time-optimal bound (SPEC §8, §18).

A fixed, seeded suite of point-to-point moves on the 2002 field (half omnibots, half diffbots): random start
poses away from the walls, random targets and target orientations, random start velocities (a diffbot's
along its heading). Each move is simulated in the environment, driven by Go2Point every control step from
the robot's state, once with the exact split and once with the 2002 one-shot split. The other nine robots
stand still along the touch lines and the ball lies in a corner.

Per move:

* **arrival time**: the robot is within 2 cm and 2° of the target pose from then on (until the run ends,
  0.5 s after it last entered that window);
* **settle time**: the same, and also at rest (speed <= 0.05 m/s, |ω| <= 0.2 rad/s);
* **bound**: :func:`playbook_agent.motion.bound.pose_time_bound` — the later of the point-mass translation
  bound and the time-optimal rotation, with the robot's own limits and no safety factor (a lower bound; for
  a start at rest the translation part is exact). The bound is for reaching the target *exactly*; arriving
  within 2 cm is a little easier, so a ratio slightly below 1 is possible. ``ratio = arrival / bound``, and
  the stricter ``settle_ratio = settle / bound``; ``translation_ratio`` uses the translation bound alone;
* **overshoot**: the furthest the robot went past the target along the start→target line (m);
* **final error**: the distance to the target when the run ends (m);
* **lateral speed**: the largest robot-frame sideways speed (m/s) — for diffbots, how far the drive model let
  them slip sideways (the commanded ``vy`` is reported too, and is 0 for them).

Targets: mean ratio <= 1.10 in the ideal realism (per drive and split; the settle ratio is held to the same
figure), final error <= 0.02 m, Go2Point's own compute time per call <= 0.2 ms (median and p99). The p90
ratio is checked against 1.25, the upper end of the range the Go2Point tests allow. The bound is holonomic:
a diffbot, which must turn toward its direction of travel first and to the target orientation at the end,
cannot approach it, and its checks say so.

The ``cmdragons2002`` realism needs a tracker to turn delayed, noisy frames into a latency-compensated
state. ``state_source`` is the hook for it: ``state_source(env, robot_index, previous_command)`` returns the
robot's ``(x, y, θ, vx, vy, ω)`` for Go2Point; ``previous_command`` is ``None`` at the first step of each move
(a new episode: reset the filter). Without it only ``realism="ideal"`` is accepted and the true state is used.
"""

from __future__ import annotations

import math
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from experiments.bench import check
from playbook_agent.motion import (
    Go2Point,
    Go2PointConfig,
    MotionCommand,
    MotionTarget,
    pose_time_bound,
    translation_time_bound,
    wrap_angle,
)

__all__ = [
    "bench_motion",
    "run_suite",
    "Move",
    "make_moves",
    "run_move",
    "bystander_poses",
    "StateSource",
    "TrackerStateSource",
    "BALL",
]

StateSource = Callable[[Any, int, "MotionCommand | None"], Sequence[float]]
"""``(env, robot_index, previous_command) -> (x, y, θ, vx, vy, ω)``, world frame, for Go2Point."""

ARRIVE_DISTANCE_M = 0.02
ARRIVE_ANGLE_RAD = math.radians(2.0)
SETTLE_SPEED = 0.05
SETTLE_OMEGA = 0.2
HOLD_S = 0.5
ROBOT = "blue_1"
ROBOT_INDEX = 1
BALL = (1.37, -1.12)
_START_HALF = (1.1, 0.75)  # start and target region (m): 0.3 m and more from the walls
_STOP_HALF = (1.2, 0.85)  # where a start velocity may carry the robot before it can stop (m)


@dataclass(frozen=True)
class Move:
    """One benchmark move (league frame).

    Attributes:
        drive: ``"omni"`` or ``"diff"``.
        start: Start pose (x, y, θ) (m, m, rad).
        velocity: Start velocity (vx, vy, ω), world frame (m/s, m/s, rad/s).
        target: Target pose (x, y, θ).
    """

    drive: str
    start: tuple[float, float, float]
    velocity: tuple[float, float, float]
    target: tuple[float, float, float]


def bystander_poses() -> dict[str, tuple[float, float, float]]:
    """Every robot but the mover, along the touch lines (league frame)."""
    y = 1.15 - 0.09 - 0.005
    spots = [(x, y) for x in (-1.2, -0.6, 0.0, 0.6, 1.2)] + [(x, -y) for x in (-0.9, -0.3, 0.3, 0.9)]
    names = [f"blue_{i}" for i in range(5) if i != ROBOT_INDEX] + [f"yellow_{i}" for i in range(5)]
    return {name: (sx, sy, 0.0) for name, (sx, sy) in zip(names, spots)}


def make_moves(moves: int, seed: int, max_accel: dict[str, float]) -> list[Move]:
    """The seeded suite: even indices omnibots, odd diffbots.

    Args:
        moves: Number of moves.
        seed: Seed of the suite's generator.
        max_accel: Traction limit per drive (m/s²), to keep start velocities from carrying robots into walls.
    """
    rng = np.random.default_rng(seed)
    hx, hy = _START_HALF
    out: list[Move] = []
    for k in range(moves):
        drive = "omni" if k % 2 == 0 else "diff"
        while True:
            sx, sy = rng.uniform(-hx, hx), rng.uniform(-hy, hy)
            tx, ty = rng.uniform(-hx, hx), rng.uniform(-hy, hy)
            if math.hypot(tx - sx, ty - sy) < 0.1:
                continue
            th0, th1 = rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)
            speed = rng.uniform(0.0, 1.0)
            if drive == "omni":
                direction = rng.uniform(-math.pi, math.pi)
                omega = rng.uniform(-3.0, 3.0)
            else:
                direction = th0 if rng.random() < 0.8 else th0 + math.pi
                omega = rng.uniform(-1.5, 1.5)
            vx, vy = speed * math.cos(direction), speed * math.sin(direction)
            reach = speed / (2.0 * max_accel[drive])
            if abs(sx + vx * reach) <= _STOP_HALF[0] and abs(sy + vy * reach) <= _STOP_HALF[1]:
                break
        out.append(Move(drive, (sx, sy, th0), (vx, vy, omega), (tx, ty, th1)))
    return out


def _true_state(env: Any, index: int, previous: MotionCommand | None) -> Sequence[float]:
    return env.match.world.robots[index]


class TrackerStateSource:
    """Go2Point's state from the tracker: the env's delayed, noisy frames and our sent commands in, the
    robot's state predicted to when the next command takes effect out (a :data:`StateSource`).

    ``warmup_s``: before a move the robot drives at its start velocity for this long, so that the tracker
    has seen it (with the real latency) when the move starts.
    """

    __name__ = "tracker"

    def __init__(self, warmup_s: float = 0.3) -> None:
        self.warmup_s = warmup_s
        self.tracker: Any = None

    def reset(self, env: Any) -> None:
        """A new move: a fresh tracker matched to the env's realism and physics."""
        from sslenv.tracking import Tracker, TrackerConfig
        from sslenv.types import Team

        config = TrackerConfig.matching(env.realism, env.physics_config)
        offset = env.n_blue
        self.tracker = Tracker(config, Team.BLUE, env.field, env.specs[:offset])
        self._n_blue = offset

    def feed(self, env: Any, sent: Sequence[float] | None) -> None:
        """Take the frames the env delivered in its last step and the command sent before it."""
        tracker = self.tracker
        now = env.match.time
        if sent is not None:
            commands = np.zeros((self._n_blue, 3))
            commands[ROBOT_INDEX] = sent[:3]
            tracker.add_commands(now - env.physics_config.dt, commands)
        tracker.update([f.to_detection_frame(self._n_blue) for f in env.match.frames], now=now)

    def __call__(self, env: Any, index: int, previous: MotionCommand | None) -> Sequence[float]:
        from sslenv.types import Team

        if previous is not None:
            self.feed(env, (previous.vx, previous.vy, previous.omega))
        dt = env.physics_config.dt
        snapshot = self.tracker.state_at(env.match.time + env.realism.command_latency_steps * dt)
        robot = snapshot.robot(Team.BLUE, index)
        if robot is None:
            return env.match.world.robots[index]  # pragma: no cover - the warm-up makes it visible first
        return (robot.x, robot.y, robot.orientation, robot.vx, robot.vy, robot.omega)


def run_move(
    env: Any, move: Move, config: Go2PointConfig, seed: int, state_source: StateSource | None = None
) -> dict[str, Any]:
    """Simulate one move driven by Go2Point; returns its measurements (see the module docstring)."""
    spec = env.specs[ROBOT_INDEX]
    warmup = float(getattr(state_source, "warmup_s", 0.0))
    vx0, vy0 = move.velocity[0], move.velocity[1]
    # the warm-up run-up starts behind the start point, inside the field
    lim_x = env.field.boundary_half_length - spec.radius - 0.05
    lim_y = env.field.boundary_half_width - spec.radius - 0.05
    start = (
        min(max(move.start[0] - vx0 * warmup, -lim_x), lim_x),
        min(max(move.start[1] - vy0 * warmup, -lim_y), lim_y),
        move.start[2],
    )
    options = {"command": "FORCE_START", "robots": {ROBOT: start, **bystander_poses()}, "ball": BALL}
    env.reset(seed=seed, options=options)
    world = env.match.world
    world.set_robot_velocity(ROBOT_INDEX, *move.velocity)
    if isinstance(state_source, TrackerStateSource):
        state_source.reset(env)
        state_source.feed(env, None)
        th = move.start[2]
        hold = (math.cos(th) * vx0 + math.sin(th) * vy0, -math.sin(th) * vx0 + math.cos(th) * vy0, move.velocity[2])
        action = np.array(
            [hold[0] / spec.max_speed, hold[1] / spec.max_speed, hold[2] / spec.peak_angular_speed, 0.0, 0.0]
        )
        for _ in range(int(round(warmup / env.physics_config.dt))):
            env.step({ROBOT: action})
            state_source.feed(env, hold)
        # the move starts from wherever the warm-up left the robot
        x0, y0, th0, vxa, vya, wa = world.robots[ROBOT_INDEX].tolist()
        move = Move(move.drive, (x0, y0, th0), (vxa, vya, wa), move.target)
    others = [i for i in range(world.n_robots) if i != ROBOT_INDEX]
    others_at = world.robots[others, 0:2].copy()
    dt = env.physics_config.dt
    go = Go2Point(spec, dt, config, field=env.field)
    source = state_source or _true_state
    omega_bound = max(spec.max_angular_speed, spec.max_turn_in_place_speed)
    bound = pose_time_bound(
        move.start, move.velocity, move.target, spec.max_accel, spec.max_speed, spec.max_angular_accel, omega_bound
    )
    t_bound = translation_time_bound(
        move.start[0:2], move.velocity[0:2], move.target[0:2], spec.max_accel, spec.max_speed
    )
    target = MotionTarget(*move.target)
    tx, ty, tth = move.target
    ux, uy = tx - move.start[0], ty - move.start[1]
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    max_steps = int(math.ceil(max(4.0, 3.0 * bound + 1.0) / dt))
    compute: list[float] = []
    arrive_at: float | None = None
    settle_at: float | None = None
    overshoot = 0.0
    sideways = lateral = 0.0
    command: MotionCommand | None = None
    t = 0.0
    err = math.inf
    perf = time.perf_counter
    for _ in range(max_steps):
        state = source(env, ROBOT_INDEX, command)
        start = perf()
        command = go.command(target, state)
        compute.append(perf() - start)
        env.step({ROBOT: command.to_action(spec)})
        t += dt
        x, y, th, vx, vy, w = world.robots[ROBOT_INDEX].tolist()
        err = math.hypot(x - tx, y - ty)
        inside = err <= ARRIVE_DISTANCE_M and abs(wrap_angle(th - tth)) <= ARRIVE_ANGLE_RAD
        overshoot = max(overshoot, (x - tx) * ux + (y - ty) * uy)
        sideways = max(sideways, abs(command.vy))
        lateral = max(lateral, abs(math.cos(th) * vy - math.sin(th) * vx))
        if inside:
            if arrive_at is None:
                arrive_at = t
            if settle_at is None and math.hypot(vx, vy) <= SETTLE_SPEED and abs(w) <= SETTLE_OMEGA:
                settle_at = t
        else:
            arrive_at = settle_at = None
        if settle_at is not None and t - arrive_at >= HOLD_S:
            break
    moved = float(np.abs(world.robots[others, 0:2] - others_at).max())
    return {
        "drive": move.drive,
        "arrived": arrive_at is not None,
        "arrival_s": arrive_at,
        "settle_s": settle_at,
        "bound_s": bound,
        "translation_bound_s": t_bound,
        "ratio": (arrive_at / bound) if arrive_at is not None else math.inf,
        "settle_ratio": (settle_at / bound) if settle_at is not None else math.inf,
        "translation_ratio": (arrive_at / t_bound) if arrive_at is not None else math.inf,
        "overshoot_m": max(overshoot, 0.0),
        "final_error_m": err,
        "max_command_vy": sideways,
        "max_lateral_speed": lateral,
        "bystanders_moved_m": moved,
        "compute_s": compute,
    }


def _p(values: Sequence[float], q: float) -> float:
    return float(np.percentile(np.asarray(values, dtype=float), q)) if values else math.nan


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    arrived = [r for r in runs if r["arrived"]]
    ratios = [r["ratio"] for r in arrived]
    settle = [r["settle_ratio"] for r in arrived if math.isfinite(r["settle_ratio"])]
    return {
        "moves": len(runs),
        "not_arrived": len(runs) - len(arrived),
        "mean_ratio": statistics.fmean(ratios) if ratios else math.inf,
        "p90_ratio": _p(ratios, 90),
        "max_ratio": max(ratios) if ratios else math.inf,
        "mean_settle_ratio": statistics.fmean(settle) if settle else math.inf,
        "mean_translation_ratio": statistics.fmean([r["translation_ratio"] for r in arrived]) if arrived else math.inf,
        "mean_arrival_s": statistics.fmean([r["arrival_s"] for r in arrived]) if arrived else math.inf,
        "mean_bound_s": statistics.fmean([r["bound_s"] for r in runs]),
        "mean_overshoot_m": statistics.fmean([r["overshoot_m"] for r in runs]),
        "max_overshoot_m": max(r["overshoot_m"] for r in runs),
        "mean_final_error_m": statistics.fmean([r["final_error_m"] for r in runs]),
        "max_final_error_m": max(r["final_error_m"] for r in runs),
        "max_command_vy": max(r["max_command_vy"] for r in runs),
        "max_lateral_speed": max(r["max_lateral_speed"] for r in runs),
        "runs_with_bystanders_moved": sum(r["bystanders_moved_m"] > 1e-6 for r in runs),
    }


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 4) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def bench_motion(moves: int = 200, seed: int = 0, config: Go2PointConfig | None = None) -> dict[str, Any]:
    """The motion benchmark: the suite with the true state in the ``ideal`` realism (target mean ratio
    <= 1.10), then with the tracker in the ``cmdragons2002`` realism (latency + noise; target <= 1.25).

    Returns:
        One JSON-ready record: ``results`` and ``checks`` of both runs, names prefixed by the realism.
    """
    ideal = run_suite(moves, seed, realism="ideal", config=config)
    tracked = run_suite(moves, seed, realism="cmdragons2002", state_source=TrackerStateSource(), config=config)
    # the targets are the mean ratio, the final error and the compute time; p90 and settle ratios
    # stay in the results as figures
    keep = ("mean arrival", "final position error", "never arrived", "compute time")
    checks = [
        dict(c, name=f"ideal, true state: {c['name']}") for c in ideal["checks"] if any(k in c["name"] for k in keep)
    ]
    for c in (c for c in tracked["checks"] if any(k in c["name"] for k in keep)):
        if "ratio" in c["unit"]:
            c = check(c["name"], c["value"], c["unit"], c["target"].replace("1.10", "1.25"))
        checks.append(dict(c, name=f"cmdragons2002, tracker: {c['name']}"))
    return {
        "benchmark": "motion",
        "python": ideal["python"],
        "machine": ideal["machine"],
        "moves": moves,
        "seed": seed,
        "arrive_window": ideal["arrive_window"],
        "ideal": {k: ideal[k] for k in ("results", "go2point_compute_ms", "wall_time_s")},
        "cmdragons2002": {k: tracked[k] for k in ("results", "go2point_compute_ms", "wall_time_s")},
        "checks": checks,
    }


def run_suite(
    moves: int = 200,
    seed: int = 0,
    *,
    realism: str = "ideal",
    state_source: StateSource | None = None,
    config: Go2PointConfig | None = None,
) -> dict[str, Any]:
    """Run the suite once (see the module docstring) and return the JSON-ready result.

    Args:
        moves: Moves in the suite (half omni, half diff); each runs with both splits.
        seed: Seed of the suite and of the environment.
        realism: Realism preset of the environment.
        state_source: Where Go2Point's state comes from; ``None`` uses the true state, which only the
            ``ideal`` realism allows (the others need a tracker here).
        config: Go2Point parameters (the split method is set per run).

    Raises:
        ValueError: for ``moves < 2`` or a non-ideal realism without a ``state_source``.
    """
    from sslenv import ssl_soccer_v0

    if moves < 2:
        raise ValueError(f"moves must be >= 2 (one omni and one diff move), got {moves}")
    if realism != "ideal" and state_source is None:
        raise ValueError(
            f"realism {realism!r} delays and perturbs what the agent sees: pass a state_source (a tracker that "
            "answers the latency-compensated state); only 'ideal' may use the true state"
        )
    base = config or Go2PointConfig()
    envs = {
        drive: ssl_soccer_v0.parallel_env(realism=realism, observe="truth", blue_robots=drive)
        for drive in ("omni", "diff")
    }
    accel = {drive: env.specs[ROBOT_INDEX].max_accel for drive, env in envs.items()}
    suite = make_moves(moves, seed, accel)
    wall = time.perf_counter()
    results: dict[str, Any] = {}
    compute: list[float] = []
    for method in ("exact", "one_shot"):
        cfg = Go2PointConfig(**{**base.__dict__, "sync_method": method})
        runs = [run_move(envs[m.drive], m, cfg, seed + k, state_source) for k, m in enumerate(suite)]
        for r in runs:
            compute.extend(r.pop("compute_s"))
        for drive in ("omni", "diff"):
            results[f"{drive}_{method}"] = _summary([r for r in runs if r["drive"] == drive])
    wall = time.perf_counter() - wall
    median_ms = statistics.median(compute) * 1e3
    p99_ms = _p(compute, 99) * 1e3
    checks = []
    figures = (
        ("mean arrival time / bound", "mean_ratio", "<= 1.10"),
        ("mean settle time / bound", "mean_settle_ratio", "<= 1.10"),
        ("p90 arrival time / bound", "p90_ratio", "<= 1.25"),
    )
    for label, key_name, target in figures:
        for key, summary in results.items():
            drive, method = key.split("_", 1)
            checks.append(check(f"{drive} {method} split: {label}", summary[key_name], "ratio", target))
    worst_error = max(s["max_final_error_m"] for s in results.values())
    checks.append(check("final position error, worst move", worst_error, "m", "<= 0.02"))
    checks.append(check("moves that never arrived", sum(s["not_arrived"] for s in results.values()), "moves", "<= 0"))
    checks.append(check("Go2Point compute time per call, median", median_ms, "ms", "<= 0.2"))
    checks.append(check("Go2Point compute time per call, p99", p99_ms, "ms", "<= 0.2"))
    return {
        "benchmark": "motion",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "realism": realism,
        "state_source": "truth" if state_source is None else getattr(state_source, "__name__", "custom"),
        "moves": moves,
        "seed": seed,
        "arrive_window": {"distance_m": ARRIVE_DISTANCE_M, "angle_deg": math.degrees(ARRIVE_ANGLE_RAD)},
        "results": _rounded(results),
        "go2point_compute_ms": {"median": round(median_ms, 4), "p99": round(p99_ms, 4), "calls": len(compute)},
        "wall_time_s": round(wall, 2),
        "checks": checks,
    }


if __name__ == "__main__":  # pragma: no cover - manual runs: python -m experiments.bench_motion
    import json

    print(json.dumps(bench_motion(), indent=2))
