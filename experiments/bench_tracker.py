"""Tracker benchmark: prediction accuracy through the latency, against the raw latest detection, and speed.

A 5 v 5 match of omnibots on the 2002 field runs for ``seconds`` under the ``cmdragons2002`` and
``realistic`` presets (the referee neither moves robots nor caps their speed; restarts still put the ball
back). Every robot follows smooth random commands: a velocity target re-drawn every 0.3–1.2 s (up to
1.5 m/s) and reached at 3 m/s², a turn rate up to 4 rad/s reached at 12 rad/s², steering away from the
walls and from robots closer than 0.32 m (as a team's navigation would). Robot 1 of each team instead gets
behind the ball and kicks it toward the field centre at 3 m/s, so the ball is kicked and deflected around.
Blue is "our" team: the tracker is told blue's sent commands; yellow's are unknown to it.

At every control step the tracker is asked for the state at the time the command sent now takes effect,
``now + one control step`` — the newest frame is then the vision latency (0.100 s in ``cmdragons2002``,
0.035 s in ``realistic``) plus the radio's step plus up to one camera period old: the whole latency the
controller must see through — and the answer is compared with the truth at that time (stored and compared
after the run). The baseline ("raw") is the latest detection: each object's last detected
position, with a velocity by finite difference of its last two detections, no filter and no prediction.
Samples up to 0.5 s after the referee put the ball back (a teleport) are left out of the ball figures for
both. ``ball_no_event`` also leaves out samples with a kick, bounce or deflection after the newest frame's
capture (nothing could have seen it yet). The same figures for a look-ahead of one more vision latency
(``now + latency``, twice the latency past the newest frame) are under ``horizons``.

The update time is that of :meth:`Tracker.update` on a single full frame (10 robots and the ball), timed
inside the run (so with the caches the simulator leaves).
"""

from __future__ import annotations

import math
import platform
import statistics
import time
from typing import Any

import numpy as np

from experiments.bench import check
from sslenv.config import REALISM_PRESETS, PhysicsConfig, RefereeConfig
from sslenv.field import get_field
from sslenv.match import Match
from sslenv.robots import team_specs
from sslenv.tracking import Tracker, TrackerConfig
from sslenv.types import RefereeCommand, Team

__all__ = ["SmoothRandomDriver", "bench_tracker", "run_tracking"]


class SmoothRandomDriver:
    """Commands for every robot of a :class:`~sslenv.match.Match`: smooth random motion and a ball chaser.

    Each robot has a world-frame velocity target, re-drawn at random times, and a target turn rate; the
    commanded velocity ramps toward the target at ``accel`` and the turn rate at ``alpha``. Targets that
    point into a nearby wall are turned around. Chasers drive at the ball, face it and kick.

    Args:
        match: The match whose robots are driven (it is read, never changed).
        rng: Generator for the random targets.
        accel: Acceleration of the commanded velocity (m/s²).
        max_speed: Largest target speed (m/s).
        max_omega: Largest target turn rate (rad/s).
        alpha: Angular acceleration of the commanded turn rate (rad/s²).
        chasers: Robot ids (within each team) that chase the ball.
        kick_speed: Kick speed of the chasers (m/s).
        wall_margin: Distance from the boundary within which targets steer away from it (m).
    """

    def __init__(
        self,
        match: Match,
        rng: np.random.Generator,
        accel: float = 3.0,
        max_speed: float = 1.5,
        max_omega: float = 4.0,
        alpha: float = 12.0,
        chasers: tuple[int, ...] = (1,),
        kick_speed: float = 3.0,
        wall_margin: float = 0.35,
    ) -> None:
        self.match = match
        self.rng = rng
        self.accel, self.max_speed, self.max_omega, self.alpha = accel, max_speed, max_omega, alpha
        self.kick_speed = kick_speed
        self.wall_margin = wall_margin
        n = match.n_robots
        self.chaser = np.zeros(n, dtype=bool)
        for rid in chasers:
            if rid < match.n_blue:
                self.chaser[rid] = True
            if rid < n - match.n_blue:
                self.chaser[match.n_blue + rid] = True
        self.velocity = np.zeros((n, 2))
        self.omega = np.zeros(n)
        self.target = np.zeros((n, 2))
        self.target_omega = np.zeros(n)
        self.next_change = np.zeros(n)

    def commands(self) -> np.ndarray:
        """The commands of this control step, shape (N, 5), robot frame."""
        m = self.match
        t, dt = m.time, m.dt
        robots = m.world.robots
        n = m.n_robots
        due = t >= self.next_change
        k = int(due.sum())
        if k:
            speed = self.rng.uniform(0.0, self.max_speed, k)
            heading = self.rng.uniform(-math.pi, math.pi, k)
            self.target[due] = np.stack([speed * np.cos(heading), speed * np.sin(heading)], 1)
            self.target_omega[due] = self.rng.uniform(-self.max_omega, self.max_omega, k)
            self.next_change[due] = t + self.rng.uniform(0.3, 1.2, k)
        target = self.target.copy()
        target_omega = self.target_omega.copy()
        kick = np.zeros(n)
        if self.chaser.any():
            target[self.chaser], target_omega[self.chaser] = self._chase(robots[self.chaser], m.world.ball)
            kick[self.chaser] = self.kick_speed
        target = self._avoid(robots, target)
        f = m.field
        lim_x, lim_y = f.boundary_half_length - self.wall_margin, f.boundary_half_width - self.wall_margin
        x, y = robots[:, 0], robots[:, 1]
        out_x = (np.abs(x) > lim_x) & (target[:, 0] * x > 0)
        out_y = (np.abs(y) > lim_y) & (target[:, 1] * y > 0)
        target[out_x, 0] *= -1.0
        target[out_y, 1] *= -1.0
        self.target[out_x & ~self.chaser, 0] *= -1.0
        self.target[out_y & ~self.chaser, 1] *= -1.0
        step = target - self.velocity
        need = np.hypot(step[:, 0], step[:, 1])
        cap = self.accel * dt
        scale = np.where(need > cap, cap / np.maximum(need, 1e-12), 1.0)
        self.velocity += step * scale[:, None]
        self.omega += np.clip(target_omega - self.omega, -self.alpha * dt, self.alpha * dt)
        th = robots[:, 2]
        c, s = np.cos(th), np.sin(th)
        out = np.zeros((n, 5))
        out[:, 0] = c * self.velocity[:, 0] + s * self.velocity[:, 1]
        out[:, 1] = -s * self.velocity[:, 0] + c * self.velocity[:, 1]
        out[:, 2] = self.omega
        out[:, 3] = kick
        return out

    def _chase(self, robots: np.ndarray, ball: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Velocity and turn-rate targets of chasers: get behind the ball (seen from the aim point, the
        field centre), face the aim point and drive through the ball."""
        aim = -ball[0:2] if float(np.hypot(*ball[0:2])) > 0.3 else np.array([1.0, 0.3])
        aim_unit = aim / float(np.hypot(*aim))
        rel = ball[0:2] - robots[:, 0:2]
        along = rel @ aim_unit
        across = np.abs(rel[:, 0] * aim_unit[1] - rel[:, 1] * aim_unit[0])
        lined_up = (along > 0.0) & (across < 0.04)
        goal = np.where(lined_up[:, None], ball[0:2] + 0.1 * aim_unit, ball[0:2] - 0.2 * aim_unit)
        to_goal = goal - robots[:, 0:2]
        dist = np.hypot(to_goal[:, 0], to_goal[:, 1])
        speed = np.minimum(1.2, 2.5 * dist)
        velocity = to_goal / np.maximum(dist, 1e-9)[:, None] * speed[:, None]
        facing = math.atan2(aim_unit[1], aim_unit[0])
        turn = np.clip(5.0 * ((facing - robots[:, 2] + math.pi) % (2 * math.pi) - math.pi), -4.0, 4.0)
        return velocity, turn

    @staticmethod
    def _avoid(robots: np.ndarray, target: np.ndarray, radius: float = 0.32) -> np.ndarray:
        """Remove the part of each velocity target that points at a robot closer than ``radius`` (a team's
        navigation avoids collisions; the chasers still meet near the ball now and then)."""
        rel = robots[None, :, 0:2] - robots[:, None, 0:2]  # [i, j]: from i to j
        dist = np.hypot(rel[..., 0], rel[..., 1])
        np.fill_diagonal(dist, np.inf)
        out = target.copy()
        for i, j in zip(*np.nonzero(dist < radius)):
            u = rel[i, j] / dist[i, j]
            toward = float(out[i] @ u)
            if toward > 0.0:
                out[i] -= toward * u
        return out


def _make_match(preset: str, seed: int, field_name: str = "cmdragons2002") -> tuple[Match, PhysicsConfig]:
    field = get_field(field_name)
    physics = PhysicsConfig()
    n = field.robots_per_team
    referee = RefereeConfig(place_robots=False, enforce_stop=False, half_duration_s=10_000.0)
    match = Match(field, team_specs("omni", n), team_specs("omni", n), REALISM_PRESETS[preset], physics, referee)
    match.reset(np.random.SeedSequence(seed), command=RefereeCommand.FORCE_START)
    return match, physics


def run_tracking(
    preset: str,
    seconds: float,
    seed: int,
    latency: float | None = None,
    extra_horizons: tuple[float, ...] = (),
    **config_changes: float,
) -> dict[str, Any]:
    """Run one match under ``preset`` and score tracker and raw detections at ``now + latency``.

    Args:
        preset: Realism preset name.
        seconds: Simulated duration (s).
        seed: Seed of the match and the driver.
        latency: Look-ahead (s); default the preset's vision latency.
        extra_horizons: Further look-aheads (s) scored the same way, reported under ``"horizons"``.
        **config_changes: :class:`TrackerConfig` fields to override (for tuning).

    Returns:
        Metrics (RMSEs in m, m/s and degrees; timings in µs) and the sample counts.
    """
    match, physics = _make_match(preset, seed)
    config = TrackerConfig.matching(match.realism, physics, **config_changes)
    if latency is None:
        latency = config.latency_s
    horizons = (latency, *extra_horizons)
    n_blue, n = match.n_blue, match.n_robots
    tracker = Tracker(config, Team.BLUE, match.field, match.blue_specs)
    driver = SmoothRandomDriver(match, np.random.default_rng(seed + 1))
    steps = int(round(seconds / match.dt))
    truth_t = np.zeros(steps + 1)
    truth_robots = np.zeros((steps + 1, n, 6))
    truth_ball = np.zeros((steps + 1, 4))
    truth_t[0], truth_robots[0], truth_ball[0] = match.time, match.world.robots, match.world.ball
    now_t = np.zeros(steps)
    vision_t = np.zeros(steps)
    est_robots = np.full((len(horizons), steps, n, 6), np.nan)
    est_ball = np.full((len(horizons), steps, 4), np.nan)
    raw_robots = np.full((steps, n, 6), np.nan)
    raw_ball = np.full((steps, 4), np.nan)
    # raw baseline: the last and the previous detection (t, x, y, θ) of each robot; of the ball (t, x, y)
    last = np.full((n, 4), np.nan)
    prev = np.full((n, 4), np.nan)
    ball_last = np.full(3, np.nan)
    ball_prev = np.full(3, np.nan)
    update_us: list[float] = []
    query_us: list[float] = []
    perf = time.perf_counter
    for k in range(steps):
        commands = driver.commands()
        tracker.add_commands(match.time, commands[:n_blue])
        match.step(commands)
        frames = [f.to_detection_frame(n_blue) for f in match.frames]
        start = perf()
        tracker.update(frames, now=match.time)
        spent = perf() - start
        if len(frames) == 1 and len(frames[0].robots_blue) + len(frames[0].robots_yellow) == n and frames[0].balls:
            update_us.append(spent * 1e6)
        now_t[k] = match.time
        vision_t[k] = tracker.vision_time
        for h, horizon in enumerate(horizons):
            start = perf()
            snap = tracker.state_at(match.time + horizon)
            if h == 0:
                query_us.append((perf() - start) * 1e6)
            for team, offset in ((Team.BLUE, 0), (Team.YELLOW, n_blue)):
                for r in snap.robots(team):
                    est_robots[h, k, offset + r.robot_id] = (r.x, r.y, r.orientation, r.vx, r.vy, r.omega)
            if snap.ball is not None:
                b = snap.ball
                est_ball[h, k] = (b.x, b.y, b.vx, b.vy)
        truth_t[k + 1], truth_robots[k + 1], truth_ball[k + 1] = match.time, match.world.robots, match.world.ball
        for frame in frames:
            for team, offset in ((Team.BLUE, 0), (Team.YELLOW, n_blue)):
                for d in frame.robots(team):
                    i = offset + d.robot_id
                    prev[i] = last[i]
                    last[i] = (frame.t_capture, d.x, d.y, d.orientation)
            if frame.balls:
                best = max(frame.balls, key=lambda b: b.confidence)
                ball_prev[:] = ball_last
                ball_last[:] = (frame.t_capture, best.x, best.y)
        gap = np.maximum(last[:, 0] - prev[:, 0], 1e-9)
        raw_robots[k, :, 0:3] = last[:, 1:4]
        raw_robots[k, :, 3] = (last[:, 1] - prev[:, 1]) / gap
        raw_robots[k, :, 4] = (last[:, 2] - prev[:, 2]) / gap
        raw_robots[k, :, 5] = wrap_angle_array(last[:, 3] - prev[:, 3]) / gap
        ball_gap = max(ball_last[0] - ball_prev[0], 1e-9)
        raw_ball[k] = (ball_last[1], ball_last[2], (ball_last[1] - ball_prev[1]) / ball_gap, 0.0)
        raw_ball[k, 3] = (ball_last[2] - ball_prev[2]) / ball_gap

    truth = (truth_t, truth_robots, truth_ball)
    scores = [
        _score(now_t + horizon, vision_t, est_robots[h], est_ball[h], raw_robots, raw_ball, truth, n_blue, physics)
        for h, horizon in enumerate(horizons)
    ]
    stats = tracker.stats
    result = {
        "preset": preset,
        "latency_s": latency,
        "seconds": seconds,
        "kicks": match.world.kicks,
        **scores[0],
        "update_us_median": statistics.median(update_us) if update_us else math.nan,
        "update_us_p99": float(np.percentile(update_us, 99)) if update_us else math.nan,
        "update_samples": len(update_us),
        "query_us_median": statistics.median(query_us) if query_us else math.nan,
        "tracker_stats": {f: getattr(stats, f) for f in stats.__dataclass_fields__},
    }
    if extra_horizons:
        result["horizons"] = {f"{horizon:.4f}": score for horizon, score in zip(extra_horizons, scores[1:])}
    return result


def _score(
    query_t: np.ndarray,
    vision_t: np.ndarray,
    est_robots: np.ndarray,
    est_ball: np.ndarray,
    raw_robots: np.ndarray,
    raw_ball: np.ndarray,
    truth: tuple[np.ndarray, np.ndarray, np.ndarray],
    n_blue: int,
    physics: PhysicsConfig,
) -> dict[str, Any]:
    """RMSEs of tracker and raw detections against the truth at the query times.

    ``vision_t`` is the capture time of the newest frame at each query: a ball kicked or bounced after it
    (and before the query time) could not have been seen; ``ball_no_event`` leaves those samples out."""
    dt = physics.dt
    truth_t, truth_robots, truth_ball = truth
    valid = (query_t <= truth_t[-1] + 1e-9) & (query_t >= 0.5)  # inside the run, after a warm-up
    # the truth at a query time: positions interpolated, velocities those of the control step holding it
    idx = np.clip(np.searchsorted(truth_t, query_t - 1e-9), 1, len(truth_t) - 1)
    w = ((query_t - truth_t[idx - 1]) / (truth_t[idx] - truth_t[idx - 1]))[:, None]
    true_robots = truth_robots[idx].copy()
    true_robots[:, :, 0:3] = (
        truth_robots[idx - 1, :, 0:3] * (1 - w[:, :, None]) + truth_robots[idx, :, 0:3] * w[:, :, None]
    )
    true_ball = truth_ball[idx].copy()
    true_ball[:, 0:2] = truth_ball[idx - 1, 0:2] * (1 - w) + truth_ball[idx, 0:2] * w
    # ball teleports (referee restarts): leave out queries up to 0.5 s after one
    jump = np.hypot(*(truth_ball[1:, 0:2] - truth_ball[:-1, 0:2]).T)
    allowed = np.hypot(*truth_ball[1:, 2:4].T) * dt + 0.05
    ball_ok = valid.copy()
    for j in np.flatnonzero(jump > allowed):
        tp = truth_t[j + 1]
        ball_ok &= ~((query_t >= tp - 1e-9) & (query_t <= tp + 0.5))

    def rmse(est: np.ndarray, true: np.ndarray, cols: slice) -> float:
        e = (est[..., cols] - true[..., cols]).reshape(-1, cols.stop - cols.start)
        e = e[np.isfinite(e).all(axis=1)]
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if len(e) else math.nan

    def angle_rmse_deg(est: np.ndarray, true: np.ndarray) -> float:
        e = wrap_angle_array(est[..., 2] - true[..., 2]).reshape(-1)
        e = e[np.isfinite(e)]
        return float(np.degrees(np.sqrt(np.mean(e * e)))) if len(e) else math.nan

    # ball events (kicks, bounces, pushes): velocity changes beyond rolling friction between control steps
    dv = np.hypot(*(truth_ball[1:, 2:4] - truth_ball[:-1, 2:4]).T)
    event_t = truth_t[1:][dv > physics.ball_rolling_decel * dt + 0.05]
    first_after = np.searchsorted(event_t, vision_t, side="right")
    unseen_event = (first_after < len(event_t)) & (event_t[np.minimum(first_after, len(event_t) - 1)] <= query_t)
    both = np.isfinite(est_robots[..., 0]) & np.isfinite(raw_robots[..., 0]) & valid[:, None]
    n = both.shape[1]
    groups: dict[str, Any] = {}
    for name, sel in (("ours", slice(0, n_blue)), ("theirs", slice(n_blue, n)), ("all_robots", slice(0, n))):
        mask = np.zeros_like(both)
        mask[:, sel] = both[:, sel]
        est_m = np.where(mask[..., None], est_robots, np.nan)
        raw_m = np.where(mask[..., None], raw_robots, np.nan)
        groups[name] = {
            "tracker_position_rmse_m": rmse(est_m, true_robots, slice(0, 2)),
            "raw_position_rmse_m": rmse(raw_m, true_robots, slice(0, 2)),
            "tracker_velocity_rmse_m_s": rmse(est_m, true_robots, slice(3, 5)),
            "raw_velocity_rmse_m_s": rmse(raw_m, true_robots, slice(3, 5)),
            "tracker_orientation_rmse_deg": angle_rmse_deg(est_m, true_robots),
            "raw_orientation_rmse_deg": angle_rmse_deg(raw_m, true_robots),
            "samples": int(mask.sum()),
        }
    for name, keep in (("ball", ball_ok), ("ball_no_event", ball_ok & ~unseen_event)):
        ball_mask = (keep & np.isfinite(est_ball[:, 0]) & np.isfinite(raw_ball[:, 0]))[:, None]
        est_b = np.where(ball_mask, est_ball, np.nan)
        raw_b = np.where(ball_mask, raw_ball, np.nan)
        groups[name] = {
            "tracker_position_rmse_m": rmse(est_b, true_ball, slice(0, 2)),
            "raw_position_rmse_m": rmse(raw_b, true_ball, slice(0, 2)),
            "tracker_velocity_rmse_m_s": rmse(est_b, true_ball, slice(2, 4)),
            "raw_velocity_rmse_m_s": rmse(raw_b, true_ball, slice(2, 4)),
            "samples": int(ball_mask.sum()),
            "teleports_left_out": int((jump > allowed).sum()),
        }
    for g in groups.values():
        g["position_ratio_raw_over_tracker"] = g["raw_position_rmse_m"] / max(g["tracker_position_rmse_m"], 1e-12)
    return {"groups": groups}


def wrap_angle_array(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [−π, π) (rad), elementwise."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 5) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def bench_tracker(seconds: float = 60.0, seed: int = 0) -> dict[str, Any]:
    """The tracker benchmark (see the module docstring). Returns the JSON-ready result."""
    results = {}
    for preset in ("cmdragons2002", "realistic"):
        # scored when the next command takes effect (now + one control step): the horizon control needs;
        # also one vision latency further ahead, for reference
        command_delay = REALISM_PRESETS[preset].command_latency_steps * PhysicsConfig().dt
        far = REALISM_PRESETS[preset].vision_latency_s
        results[preset] = run_tracking(preset, seconds, seed, latency=command_delay, extra_horizons=(far,))
    old = results["cmdragons2002"]
    labels = {"cmdragons2002": "cmdragons2002 (100 ms + 1 step)", "realistic": "realistic (35 ms + 1 step)"}
    scored = [("cmdragons2002", g) for g in ("ours", "theirs", "all_robots", "ball")]
    scored += [("realistic", g) for g in ("all_robots", "ball")]
    names = {"ours": "our robots", "theirs": "their robots", "all_robots": "all robots", "ball": "ball"}
    checks = [
        check(
            f"{labels[preset]}: {names[group]}, raw / tracker position RMSE",
            results[preset]["groups"][group]["position_ratio_raw_over_tracker"],
            "ratio",
            ">= 3.0",
        )
        for preset, group in scored
    ]
    checks += [
        check("tracker update, full 5v5 frame, median", old["update_us_median"] / 1000.0, "ms", "<= 0.2"),
    ]
    return {
        "benchmark": "tracker",
        "python": platform.python_version(),
        "machine": platform.machine(),
        "seconds": seconds,
        "seed": seed,
        "field": "cmdragons2002",
        "robots": "5 v 5 omnibots; blue's commands known to the tracker",
        "results": _rounded(results),
        "checks": checks,
    }


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(bench_tracker(), indent=2))
