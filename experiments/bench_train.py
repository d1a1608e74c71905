"""``bench_train``: the learners' throughput (issue 8) — PPO training steps per second with one and two env
processes, and tournament games per minute serially and as Ray tasks on the same machine.

* **Training**: PPO (``MlpPolicy`` 256×256, ``n_epochs`` 4) on the ``full`` scenario against ``scripted``
  (5 v 5, 2002 field and realism) for ``steps`` environment steps after a warm-up rollout: with one env in this
  process (DummyVecEnv) and with two env worker processes (SubprocVecEnv); torch on one thread in the learner
  (``TrainConfig.torch_threads``). Steps per second include the gradient updates. Target: the two-process
  figure at least 1.2× the one-env figure (a 2-core machine).
* **Tournament**: ``games`` seeded games of ``seconds`` (``blue`` against ``yellow``), serially in this process
  and as Ray tasks on a local cluster of ``ray_cpus`` CPUs. Ray's start-up (``ray.init``) is reported
  separately; the check is that Ray's wall time without it is at most the serial time (Ray must not be slower
  than serial by more than its start-up). The results must be the same game for game.
"""

from __future__ import annotations

import time
from typing import Any

from experiments.bench import check

__all__ = ["bench_train"]


def _ppo_rate(n_envs: int, steps: int, seed: int) -> dict[str, float]:
    from stable_baselines3 import PPO

    from learners.config import TrainConfig, parse_curriculum
    from learners.train import make_vec_env

    config = TrainConfig(
        kind="a",
        opponent="scripted",
        steps=steps,
        n_envs=n_envs,
        seed=seed,
        curriculum=parse_curriculum("full:1"),
        vec_env="dummy" if n_envs == 1 else "subproc",
        progress=False,
    )
    n_steps = max(64, 512 // n_envs)
    import torch

    torch.set_num_threads(config.torch_threads)
    start = time.perf_counter()
    vec = make_vec_env(config, config.run_dir / "pool")
    try:
        model = PPO("MlpPolicy", vec, n_steps=n_steps, batch_size=128, n_epochs=4, seed=seed, device="cpu",
                    policy_kwargs={"net_arch": [256, 256]}, verbose=0)  # fmt: skip
        setup_s = time.perf_counter() - start
        model.learn(total_timesteps=n_steps * n_envs)  # warm-up: one rollout and update
        t = time.perf_counter()
        model.learn(total_timesteps=steps, reset_num_timesteps=False)
        wall = time.perf_counter() - t
        done = model.num_timesteps - n_steps * n_envs
    finally:
        vec.close()
    return {"steps": float(done), "wall_s": wall, "steps_per_s": done / wall, "setup_s": setup_s}


def bench_train(
    steps: int = 4096,
    games: int = 8,
    seconds: float = 20.0,
    blue: str = "playbook",
    yellow: str = "scripted",
    ray_cpus: int = 2,
    seed: int = 0,
    ray: bool = True,
) -> dict[str, Any]:
    """Run the benchmark (module docstring); returns the record with its ``checks``.

    Args:
        steps: PPO environment steps timed per configuration.
        games: Tournament games.
        seconds: Length of each game (simulated s).
        blue: Blue team of the tournament.
        yellow: Yellow team.
        ray_cpus: CPUs of the local Ray cluster.
        seed: Seed.
        ray: Include the Ray half (needs ``ray``).
    """
    import experiments  # noqa: F401  (team names)
    from experiments.train_cli import worker_setup
    from learners.games import GameJob
    from learners.ray_eval import ray_available, run_games, shutdown_ray

    results: dict[str, Any] = {}
    checks = []
    one = _ppo_rate(1, steps, seed)
    two = _ppo_rate(2, steps, seed)
    results["ppo_1_env"] = {k: round(v, 3) for k, v in one.items()}
    results["ppo_2_env_processes"] = {k: round(v, 3) for k, v in two.items()}
    checks.append(check("PPO steps per second, 1 env", one["steps_per_s"], "steps/s", ">= 100"))
    checks.append(check("PPO steps per second, 2 env processes", two["steps_per_s"], "steps/s", ">= 100"))
    checks.append(check("2 env processes / 1 env", two["steps_per_s"] / one["steps_per_s"], "x", ">= 1.2"))

    jobs = [GameJob(blue, yellow, seconds, seed + k) for k in range(games)]
    t = time.perf_counter()
    serial = run_games(jobs, setup=worker_setup)
    serial_s = time.perf_counter() - t
    results["tournament_serial"] = {"games": games, "seconds": seconds, "wall_s": round(serial_s, 3),
                                    "games_per_min": round(60 * games / serial_s, 3)}  # fmt: skip
    checks.append(check("tournament games per minute, serial", 60 * games / serial_s, "games/min", ">= 1"))
    if ray and ray_available():
        from learners.ray_eval import init_ray

        try:
            startup = init_ray("local", num_cpus=ray_cpus)
            t = time.perf_counter()
            remote = run_games(jobs, address="local", setup=worker_setup)
            ray_s = time.perf_counter() - t
        finally:
            shutdown_ray()
        same = all(
            (a["score_blue"], a["score_yellow"], a["steps"]) == (b["score_blue"], b["score_yellow"], b["steps"])
            for a, b in zip(serial, remote)
        )
        results["tournament_ray"] = {"games": games, "cpus": ray_cpus, "startup_s": round(startup, 3),
                                     "wall_s": round(ray_s, 3), "games_per_min": round(60 * games / ray_s, 3),
                                     "games_per_min_with_startup": round(60 * games / (ray_s + startup), 3),
                                     "same_results": same}  # fmt: skip
        checks.append(check("Ray start-up (local cluster)", startup, "s", "<= 30"))
        checks.append(check("tournament games per minute, Ray", 60 * games / ray_s, "games/min", ">= 1"))
        checks.append(check("Ray wall without start-up / serial wall", ray_s / serial_s, "x", "<= 1.0"))
        checks.append(check("Ray results equal serial results", float(same), "bool", ">= 1"))
    return {"benchmark": "train", "steps": steps, "games": games, "seed": seed, "results": results, "checks": checks}
