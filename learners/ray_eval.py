"""Games as Ray tasks: scale-out of tournament-style evaluation on an existing engine (SPEC §16).

:func:`run_games` plays a list of :class:`~learners.games.GameJob` either in this process (``address=None``) or
as Ray remote tasks (one CPU each) on ``ray.init(address=...)`` — ``"local"`` starts a local cluster on this
machine, ``"auto"`` joins the running one, ``"ray://head:10001"`` a remote one. Results come back in job
order, so a seeded list of jobs gives the same numbers serially and on Ray.

Remote clusters need the code on their nodes: by default (a non-local address) the project's root directory is
shipped as the job's ``working_dir`` (the playbook's ``plays/`` is outside the packages), minus runs and VCS
files; give ``runtime_env`` to override.

Example (a local cluster of 2 CPUs)::

    from learners.games import GameJob
    from learners.ray_eval import ray_session, run_games

    jobs = [GameJob("scripted", "ballchaser", seconds=20, seed=s) for s in range(8)]
    with ray_session("local", num_cpus=2) as info:
        results = run_games(jobs, address="local")
    print(info["startup_s"], [r["goal_difference"] for r in results])
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from learners.games import GameJob, run_job

__all__ = ["init_ray", "ray_available", "ray_session", "run_games", "shutdown_ray", "summarize"]

_ROOT = Path(__file__).resolve().parents[1]
_OWNED = {"owned": False}


def ray_available() -> bool:
    """True when ``ray`` imports."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ImportError('Ray is not installed: pip install "ray>=2.40" (or run without --ray-address)') from None
    return ray


def init_ray(
    address: str | None = "local",
    num_cpus: int | None = None,
    runtime_env: dict[str, Any] | None = None,
) -> float:
    """Connect to (or start) Ray unless it is up; returns the seconds it took (0 when it was up).

    Args:
        address: ``"local"`` (or None): start a local cluster; otherwise ``ray.init(address=address)``.
        num_cpus: CPUs of a local cluster (default: all).
        runtime_env: Ray runtime environment; default for a remote address: this project's root as
            ``working_dir``.
    """
    ray = _import_ray()
    if ray.is_initialized():
        return 0.0
    start = time.perf_counter()
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
    if address in (None, "local"):
        kwargs["num_cpus"] = num_cpus
    else:
        kwargs["address"] = address
        kwargs["runtime_env"] = runtime_env if runtime_env is not None else _default_runtime_env()
    if runtime_env is not None:
        kwargs["runtime_env"] = runtime_env
    ray.init(**kwargs)
    _OWNED["owned"] = True
    return time.perf_counter() - start


def _default_runtime_env() -> dict[str, Any]:
    return {
        "working_dir": str(_ROOT),
        "excludes": [".git", "runs", "*.zip", "*.gif", "*.mp4", "__pycache__", ".pytest_cache", "docs"],
    }


def shutdown_ray() -> None:
    """Shut Ray down if this module started it."""
    if _OWNED["owned"]:
        import ray

        ray.shutdown()
        _OWNED["owned"] = False


@contextlib.contextmanager
def ray_session(
    address: str | None = "local", num_cpus: int | None = None, runtime_env: dict[str, Any] | None = None
) -> Iterator[dict[str, float]]:
    """``with ray_session(...) as info``: Ray up for the block (``info["startup_s"]``), shut down after if
    this block started it."""
    ray = _import_ray()
    was_up = ray.is_initialized()
    info = {"startup_s": init_ray(address, num_cpus, runtime_env)}
    try:
        yield info
    finally:
        if not was_up:
            shutdown_ray()


def _remote_game(job: GameJob, setup: Callable[[], Any] | None) -> dict[str, Any]:
    return run_job(job, setup)


def run_games(
    jobs: Sequence[GameJob],
    address: str | None = None,
    num_cpus: int | None = None,
    setup: Callable[[], Any] | None = None,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """Play ``jobs``; results in job order.

    Args:
        jobs: The games.
        address: None: serially in this process; else on Ray at this address (see :func:`init_ray`; Ray is
            started if it is not up, and left up for the next call — :func:`shutdown_ray` ends it).
        num_cpus: CPUs of a local cluster.
        setup: Called in every worker before its games (e.g. to register teams of upper layers); must be
            picklable by reference (a module-level function).
        progress: A tqdm bar over finished games.
    """
    jobs = list(jobs)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="game", desc="games", mininterval=0.5)
    try:
        if address is None:
            out = []
            for job in jobs:
                out.append(run_job(job, setup))
                if bar is not None:
                    bar.update(1)
            return out
        ray = _import_ray()
        init_ray(address, num_cpus)
        remote = ray.remote(num_cpus=1, max_retries=0)(_remote_game)
        pending = {remote.remote(job, setup): k for k, job in enumerate(jobs)}
        results: list[dict[str, Any] | None] = [None] * len(jobs)
        waiting = list(pending)
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            for ref in done:
                results[pending[ref]] = ray.get(ref)
                if bar is not None:
                    bar.update(1)
        return [r for r in results if r is not None]
    finally:
        if bar is not None:
            bar.close()


def summarize(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Wins, draws, losses of blue, goal difference mean with a 95 % normal interval (None under 2 games),
    summed game wall time (s)."""
    import math
    import statistics

    n = len(results)
    diffs = [float(r["goal_difference"]) for r in results]
    mean = statistics.fmean(diffs) if diffs else 0.0
    half = 1.96 * statistics.stdev(diffs) / math.sqrt(n) if n > 1 else None
    return {
        "games": n,
        "wins": sum(r["winner"] == "blue" for r in results),
        "draws": sum(r["winner"] == "draw" for r in results),
        "losses": sum(r["winner"] == "yellow" for r in results),
        "goals_for": sum(r["score_blue"] for r in results),
        "goals_against": sum(r["score_yellow"] for r in results),
        "goal_difference_mean": mean,
        "goal_difference_95": None if half is None else [mean - half, mean + half],
        "game_wall_s": sum(r["wall_s"] for r in results),
    }
