"""``ssl-soccer bench agent``: the cost of the whole playbook stack (issue 6).

* A full ``PlaybookTeam`` frame — tracking, play selection and execution, tactics, ERRT, Go2Point, the
  velocity check — for 5 robots, timed around ``act()`` on the control steps that bring a camera frame (where
  the team decides) during a game against the scripted team (``cmdragons2002`` field and realism): median
  and p99; and the mean over every control step (the steps between frames resend the decision).
* Playbook-vs-playbook 5 v 5 games on one core: simulated seconds per wall-clock second, over ``games``
  seeded games (seeds ``seed``, ``seed + 1``, ...; default 3) and for each game. One game's figure depends on
  what happens in it: the same code ran seed 0's minute at 7.2–7.5× and six other seeds' half minutes at
  9.0–9.3× side by side (twenty-seventh session), and a change of any random stream picks another game.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

__all__ = ["bench_agent", "speed_variants"]


def _game(blue: str, yellow: str, seconds: float, seed: int, time_blue: bool) -> dict[str, Any]:
    import experiments  # noqa: F401  (registers the playbook team)
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team, team_observation

    observe = {"blue": team_observation(blue), "yellow": team_observation(yellow)}
    env = ssl_soccer_v0.parallel_env(observe=observe, half_duration_s=seconds / 2)
    obs, _ = env.reset(seed=seed)
    teams = {
        "blue": make_team(blue, TeamContext.from_env(env, "blue")),
        "yellow": make_team(yellow, TeamContext.from_env(env, "yellow")),
    }
    teams["blue"].reset(seed + 1)
    teams["yellow"].reset(seed + 2)
    frame_times: list[float] = []
    step_times: list[float] = []
    start = time.perf_counter()
    while env.agents:
        actions: dict[str, np.ndarray] = {}
        for colour, team in teams.items():
            mine = {a: o for a, o in obs.items() if a.startswith(colour)}
            t0 = time.perf_counter()
            actions.update(team.act(mine))
            if colour == "blue" and time_blue:
                took = time.perf_counter() - t0
                step_times.append(took)
                if mine and getattr(next(iter(mine.values())), "frames", None):
                    frame_times.append(took)  # a step with new vision: the team decides
        obs, *_ = env.step(actions)
    wall = time.perf_counter() - start
    return {"sim_s": env.match.time, "wall_s": wall, "frame_times": frame_times, "step_times": step_times}


def bench_agent(seconds: float = 60.0, seed: int = 0, variants: bool = False, games: int = 3) -> dict[str, Any]:
    """Time the playbook team; returns the record with its ``checks`` (and, with ``variants``, the real-time
    factors of :func:`speed_variants`). The real-time factor is the simulated time over the wall time of
    ``games`` playbook-vs-playbook games of ``seconds`` each (seeds from ``seed``)."""
    if not (isinstance(games, int) and games >= 1):
        raise ValueError(f"games must be an int >= 1, got {games!r}")
    from experiments.bench import check

    timed = _game("playbook", "scripted", seconds, seed, time_blue=True)
    ft = np.array(timed["frame_times"])
    median_ms = float(statistics.median(ft)) * 1e3
    p99_ms = float(np.percentile(ft, 99)) * 1e3
    step_mean_ms = float(np.mean(timed["step_times"])) * 1e3
    mirrors = [_game("playbook", "playbook", seconds, seed + k, time_blue=False) for k in range(games)]
    speed = sum(m["sim_s"] for m in mirrors) / sum(m["wall_s"] for m in mirrors)
    per_game = [m["sim_s"] / m["wall_s"] for m in mirrors]
    extra = {"speed_variants": speed_variants()} if variants else {}
    return {
        **extra,
        "benchmark": "agent",
        "seconds": seconds,
        "seed": seed,
        "frames": int(ft.size),
        "frame_ms_median": median_ms,
        "frame_ms_p99": p99_ms,
        "frame_ms_max": float(ft.max()) * 1e3,
        "control_steps": len(timed["step_times"]),
        "step_ms_mean": step_mean_ms,
        "playbook_vs_playbook_real_time_factor": speed,
        "playbook_vs_playbook_games": games,
        "playbook_vs_playbook_per_game": per_game,
        "checks": [
            check("PlaybookTeam frame, 5 robots (median)", median_ms, "ms", "<= 5.0"),
            check("PlaybookTeam frame, 5 robots (p99)", p99_ms, "ms", "<= 15.0"),
            check(
                f"playbook vs playbook 5v5 match, one core: simulated / wall time ({games} seeded games)",
                speed,
                "x",
                ">= 10.0",
            ),
        ],
    }


def speed_variants(seconds: float = 20.0, repeats: int = 3) -> dict[str, Any]:
    """Playbook-vs-playbook real-time factors side by side in one run, medians over ``repeats`` seeded games:
    deciding every control step without path reuse, deciding once per camera frame, once per frame with
    Nav2Point's path reuse and unreachable-goal budget, that with the robots in transit following their
    Go2Point plans between frames, and that with each command planned for the camera period and held
    between frames (the default)."""
    import experiments  # noqa: F401
    from playbook_agent.team import PlaybookTeam
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    def game(decide: str, reuse: bool, between: str, seed: int) -> float:
        env = ssl_soccer_v0.parallel_env(observe={"blue": "frames", "yellow": "frames"}, half_duration_s=seconds / 2)
        obs, _ = env.reset(seed=seed)
        navigation = None if reuse else {"reuse_path": 0, "unreachable_budget": None}
        teams = {
            c: PlaybookTeam(
                TeamContext.from_env(env, c),
                seed=seed + k,
                decide=decide,
                navigation=navigation,
                between_frames=between,
            )
            for k, c in enumerate(("blue", "yellow"))
        }
        start = time.perf_counter()
        while env.agents:
            actions: dict[str, np.ndarray] = {}
            for colour, team in teams.items():
                actions.update(team.act({a: o for a, o in obs.items() if a.startswith(colour)}))
            obs, *_ = env.step(actions)
        return env.match.time / (time.perf_counter() - start)

    variants = {
        "every_step": ("every_step", False, "replan"),
        "vision": ("vision", False, "replan"),
        "vision_reuse": ("vision", True, "replan"),
        "vision_reuse_follow": ("vision", True, "follow"),
        "vision_reuse_hold": ("vision", True, "hold"),
    }
    runs: dict[str, list[float]] = {k: [] for k in variants}
    for rep in range(repeats):
        for name, (decide, reuse, between) in variants.items():
            runs[name].append(game(decide, reuse, between, rep))
    return {name: {"median": float(statistics.median(v)), "runs": v} for name, v in runs.items()}
