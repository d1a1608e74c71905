"""``train(config) -> Path``: the entry point of the three learners (SPEC §16, issue 8).

Every run writes into ``config.run_dir`` (``runs/<name>/`` by default):

==========================  ======================================================================================
``config.json``             the :class:`~learners.config.TrainConfig`
``progress.csv``            the training log (kind a: SB3's CSV logger — rollout reward, episode length,
                            ``curriculum/stage``, ``curriculum/goal_rate``, losses; b: one row per CEM generation;
                            c: one row per game and selector)
``events.out.tfevents.*``   kind a: TensorBoard event files, when ``tensorboard`` is installed; ``log.txt``
``checkpoints/``            every ``checkpoint_every`` (a: steps → ``model_<steps>.zip``; b: generations →
                            ``params_<g>.json``; c: games → ``selector_<games>.json``)
``pool/``                   kind a with ``opponent="self"``: the self-play snapshots
``model.zip``               the result (returned; a: ``model.zip``, b: ``params.json``, c: ``selector.json``),
                            usable as a team: ``rl:``, ``tuned:``, ``bandit:`` + its path
``results.json``            the final evaluation (a: goal rates per scenario and full games against the
                            opponent; b: learned parameters against the defaults on held-out seeds; c: the bandit
                            against the paper's weights over the same seeded games)
==========================  ======================================================================================
"""

from __future__ import annotations

import csv
import functools
import importlib.util
import json
import math
import os
import statistics
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from learners.config import TrainConfig
from learners.games import GameJob, register_default_teams
from sslenv.policies.base import TeamContext, team_observation

__all__ = ["check_opponent", "compare_selectors", "evaluate_scenarios", "train", "wilson_interval"]

Setup = Callable[[], Any] | None


def check_opponent(spec: str, allow_self: bool = False) -> Any:
    """The opponent's team spec for envs and games: the name itself, or an ``rl:`` path's factory.

    Raises:
        ValueError: for an unknown team name (naming what is known).
        FileNotFoundError: for an ``rl:`` model that does not exist.
    """
    from learners.policy import RL_PREFIX, rl_factory

    if spec == "self":
        if allow_self:
            return spec
        raise ValueError("opponent 'self' (self-play) is for kind 'a' only")
    if spec.startswith(RL_PREFIX):
        return rl_factory(spec)
    register_default_teams()
    try:
        team_observation(spec)
    except ValueError as error:
        raise ValueError(
            f"unknown opponent {spec!r}: {error}; also accepted: rl:path/to/model.zip"
            + (", self (self-play)" if allow_self else "")
        ) from None
    return spec


def train(config: TrainConfig, setup: Setup = None) -> Path:
    """Train what ``config`` says and return the path of the result (module docstring).

    Args:
        config: The run.
        setup: Called in every worker process (vectorised envs, Ray tasks) before it builds teams, e.g. to
            register teams of upper layers by name; must be picklable by reference.

    Raises:
        ValueError: for an unknown opponent or a bad config.
        FileNotFoundError: for a missing ``rl:`` model.
    """
    if setup is not None:
        setup()
    check_opponent(config.opponent, allow_self=config.kind == "a")
    run_dir = config.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    config.save(run_dir / "config.json")
    try:
        if config.kind == "a":
            return _train_rl(config, setup)
        if config.kind == "b":
            return _train_params(config, setup)
        return _train_selection(config, setup)
    finally:
        if config.ray_address is not None:
            from learners.ray_eval import shutdown_ray

            shutdown_ray()  # only if this run started it


# ============================================================================================== kind a: RL


def _learner_context(config: TrainConfig) -> TeamContext:
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv(field=config.field, realism=config.realism, n_robots=config.n_robots)
    return TeamContext.from_env(env, config.team)


def _opponent_map(config: TrainConfig, pool_dir: Path, rank: int) -> dict[str, Any]:
    from learners.policy import PoolTeam

    out: dict[str, Any] = {}
    for stage in config.curriculum:
        name = stage.opponent or config.opponent
        spec: Any
        if name == "self":
            spec = functools.partial(PoolTeam, pool_dir=str(pool_dir), seed=config.seed + 7919 * rank)
        else:
            spec = check_opponent(name)
        if stage.scenario in out and repr(out[stage.scenario]) != repr(spec):
            raise ValueError(f"scenario {stage.scenario!r} appears in two stages with different opponents")
        out[stage.scenario] = spec
    return out


def _make_env(config: TrainConfig, rank: int, pool_dir: str, setup: Setup) -> Any:
    """One training env (module level: SubprocVecEnv pickles it)."""
    from stable_baselines3.common.monitor import Monitor

    from learners.scenarios import ScenarioEnv

    if setup is not None:
        setup()
    register_default_teams()
    env = ScenarioEnv(
        _opponent_map(config, Path(pool_dir), rank),
        scenarios=[s.scenario for s in config.curriculum],
        max_seconds=[s.max_seconds for s in config.curriculum],
        team=config.team,
        field=config.field,
        realism=config.realism,
        n_robots=config.n_robots,
        reward_shaping=config.reward_shaping,
        seed=config.seed + 1009 * rank,
        control=config.control,
        action_repeat=config.action_repeat,
        features=config.features,
        support=config.support,
    )
    return Monitor(env, info_keywords=("goal", "scenario"))


def make_vec_env(config: TrainConfig, pool_dir: Path, setup: Setup = None) -> Any:
    """``config.n_envs`` training envs: a DummyVecEnv for one (or ``vec_env="dummy"``), else a SubprocVecEnv."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [functools.partial(_make_env, config, k, str(pool_dir), setup) for k in range(config.n_envs)]
    kind = config.vec_env
    if kind == "auto":
        kind = "dummy" if config.n_envs == 1 else "subproc"
    return DummyVecEnv(fns) if kind == "dummy" else SubprocVecEnv(fns)


def _ppo_kwargs(config: TrainConfig) -> dict[str, Any]:
    n_steps = max(64, 2048 // config.n_envs)
    kwargs: dict[str, Any] = {
        "n_steps": n_steps,
        "batch_size": 256,
        "n_epochs": 10,
        "gamma": 0.99,
        "gae_lambda": 0.95,
        "learning_rate": 3e-4,
        "ent_coef": 0.0,
        "clip_range": 0.2,
        "policy_kwargs": {"net_arch": [256, 256]},
    }
    kwargs.update(dict(config.ppo))
    return kwargs


def _callbacks(config: TrainConfig, run_dir: Path, pool_dir: Path, meta: dict[str, Any]) -> list[Any]:
    from stable_baselines3.common.callbacks import BaseCallback

    from learners.policy import save_model

    bounds = []
    total = 0
    for n in config.stage_steps():
        total += n
        bounds.append(total)
    repeat = config.action_repeat

    def env_steps(callback: BaseCallback) -> int:
        """Control periods so far (PPO counts decisions: ``action_repeat`` periods each)."""
        return int(callback.num_timesteps) * repeat

    class Curriculum(BaseCallback):
        """Moves the envs to the next stage at its step bound; logs goal rates of finished episodes."""

        def __init__(self) -> None:
            super().__init__()
            self.stage = 0
            self.goals: list[int] = []
            self.per_stage: dict[str, list[int]] = {}

        def _on_training_start(self) -> None:
            self.training_env.env_method("set_stage", 0)

        def _on_step(self) -> bool:
            while self.stage < len(bounds) - 1 and env_steps(self) >= bounds[self.stage]:
                self.stage += 1
                self.training_env.env_method("set_stage", self.stage)
            for info in self.locals.get("infos", ()):
                if "episode" in info and "goal" in info:
                    self.goals.append(int(info["goal"]))
                    self.per_stage.setdefault(str(info.get("scenario")), []).append(int(info["goal"]))
            return True

        def _on_rollout_end(self) -> None:
            self.logger.record("curriculum/stage", self.stage)
            self.logger.record("curriculum/scenario", config.curriculum[self.stage].scenario)
            if self.goals:
                self.logger.record("curriculum/goal_rate", sum(g > 0 for g in self.goals) / len(self.goals))
                self.logger.record("curriculum/concede_rate", sum(g < 0 for g in self.goals) / len(self.goals))
                self.logger.record("curriculum/episodes", len(self.goals))
            self.goals = []

    class Snapshots(BaseCallback):
        """Self-play pool: a snapshot at the start and every ``self_play_every`` steps (``pool_size`` kept)."""

        def __init__(self) -> None:
            super().__init__()
            self.last = 0

        def _save(self) -> None:
            # written aside, then moved in: env workers never see a half-written snapshot
            name = f"snapshot_{env_steps(self)}.zip"
            staged = save_model(self.model, pool_dir / ".incoming" / name, dict(meta, steps=env_steps(self)))
            os.replace(staged, pool_dir / name)
            pool = sorted(pool_dir.glob("snapshot_*.zip"), key=lambda p: int(p.stem.split("_")[1]))
            for old in pool[: -config.pool_size]:
                old.unlink(missing_ok=True)

        def _on_training_start(self) -> None:
            self._save()

        def _on_step(self) -> bool:
            if config.self_play_every and env_steps(self) - self.last >= config.self_play_every:
                self.last = env_steps(self)
                self._save()
            return True

    class Checkpoints(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.last = 0

        def _on_step(self) -> bool:
            if env_steps(self) - self.last >= config.checkpoint_every:
                self.last = env_steps(self)
                path = run_dir / "checkpoints" / f"model_{env_steps(self)}.zip"
                save_model(self.model, path, dict(meta, steps=env_steps(self)))
            return True

    class Progress(BaseCallback):
        """A plain tqdm bar (SB3's own needs rich)."""

        def _on_training_start(self) -> None:
            from tqdm import tqdm

            self.bar = tqdm(total=config.steps, unit="step", desc=f"PPO {config.name}", mininterval=1.0)

        def _on_step(self) -> bool:
            self.bar.update(self.training_env.num_envs * repeat)
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    out: list[Any] = [Curriculum()]
    if any((s.opponent or config.opponent) == "self" for s in config.curriculum):
        out.append(Snapshots())
    if config.checkpoint_every:
        out.append(Checkpoints())
    if config.progress:
        out.append(Progress())
    return out


def _logger(run_dir: Path) -> Any:
    from stable_baselines3.common.logger import configure

    formats = ["csv", "log"]
    if importlib.util.find_spec("tensorboard") is not None:
        formats.append("tensorboard")
    return configure(str(run_dir), formats)


def _init_weights(config: TrainConfig, context: Any) -> dict[str, Any]:
    """The policy weights of ``config.init_model``, checked against the run (same control, features, action
    repeat, field and team size).

    Raises:
        FileNotFoundError, ValueError: a missing file, not a model, or one trained another way.
    """
    from learners.policy import load_model

    model, meta = load_model(config.init_model, context)
    want = {"control": config.control, "features": config.features, "action_repeat": config.action_repeat}
    have = {"control": meta.get("control", "team"), "features": meta.get("features", "raw"),
            "action_repeat": int(meta.get("action_repeat", 1))}  # fmt: skip
    if have != want:
        diff = ", ".join(f"{k}={have[k]!r} (this run {want[k]!r})" for k in want if have[k] != want[k])
        raise ValueError(f"init_model {config.init_model!r} was trained with {diff}; expected the same settings")
    return model.policy.state_dict()


def _train_rl(config: TrainConfig, setup: Setup) -> Path:
    from stable_baselines3 import PPO

    from learners.policy import model_meta, save_model

    started = time.perf_counter()
    run_dir = config.run_dir
    pool_dir = run_dir / "pool"
    pool_dir.mkdir(parents=True, exist_ok=True)
    context = _learner_context(config)
    meta = model_meta(
        context,
        algo="PPO",
        realism=config.realism,
        trained_as=config.team,
        opponent=config.opponent,
        curriculum=[s.scenario for s in config.curriculum],
        control=config.control,
        action_repeat=config.action_repeat,
        features=config.features,
        **({"support": config.support} if config.support is not None else {}),
    )
    init = _init_weights(config, context) if config.init_model is not None else None
    vec = make_vec_env(config, pool_dir, setup)
    import torch

    torch.set_num_threads(config.torch_threads)
    try:
        try:
            model = PPO("MlpPolicy", vec, seed=config.seed, device="cpu", verbose=0, **_ppo_kwargs(config))
        except TypeError as error:
            raise ValueError(f"bad PPO option in config.ppo {dict(config.ppo)}: {error}") from None
        if init is not None:
            try:
                model.policy.load_state_dict(init)
            except RuntimeError as error:
                shape = f"another network shape than this run's PPO policy ({error.__class__.__name__})"
                raise ValueError(f"init_model {config.init_model!r} has {shape}; use the same net_arch") from None
        model.set_logger(_logger(run_dir))
        decisions = -(-config.steps // config.action_repeat)
        model.learn(total_timesteps=decisions, callback=_callbacks(config, run_dir, pool_dir, meta))
        steps = int(model.num_timesteps) * config.action_repeat
        path = save_model(model, run_dir / "model.zip", dict(meta, steps=steps, decisions=int(model.num_timesteps)))
    finally:
        vec.close()
    results: dict[str, Any] = {"steps": steps, "decisions": int(model.num_timesteps),
                               "train_wall_s": round(time.perf_counter() - started, 1)}  # fmt: skip
    if config.eval_games:
        results["scenarios"] = evaluate_scenarios(path, config, episodes=config.eval_games, setup=setup)
        if config.reference:
            results["reference"] = {
                "team": config.reference,
                "scenarios": evaluate_scenarios(config.reference, config, episodes=config.eval_games, setup=setup),
            }
        opponent = "scripted" if config.opponent == "self" else config.opponent
        results["games"] = _rl_games(path, config, opponent, setup)
    (run_dir / "results.json").write_text(json.dumps(results, indent=2, default=str))
    return path


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a proportion (default 95 %; as ``experiments.tournament.wilson_interval``).

    >>> tuple(round(v, 3) for v in wilson_interval(48, 50))
    (0.865, 0.989)
    """
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def evaluate_scenarios(
    model_path: str | Path, config: TrainConfig, episodes: int = 10, setup: Setup = None
) -> dict[str, dict[str, Any]]:
    """Goal and concede rates (with Wilson 95 % intervals) over ``episodes`` episodes of each curriculum
    scenario (seeds ``config.seed + 10**6 + k``), in this process.

    ``model_path``: a model file (deterministic policy, with its metadata's ``control`` and ``action_repeat``),
    or a registered team name (e.g. ``ballchaser``): that team acts at 60 Hz on the same episodes, with
    ``config.control="attacker"`` only for the attacker (the one robot in play; the others stay parked).
    """
    from learners.policy import load_model

    model = None
    team: Any = None
    if Path(str(model_path)).suffix == ".zip" or Path(str(model_path)).is_file():
        model, meta = load_model(model_path)
        config = config.replace(control=meta.get("control", "team"), action_repeat=int(meta.get("action_repeat", 1)),
                                features=meta.get("features", "raw"), support=meta.get("support"))  # fmt: skip
    else:
        config = config.replace(action_repeat=1)
    pool_dir = Path(config.run_dir) / "pool"
    env = _make_env(config, 0, str(pool_dir), setup)
    inner = env.unwrapped
    if model is None:
        from sslenv.policies import make_team

        spec = check_opponent(str(model_path))
        context = TeamContext.from_env(inner._env_for(inner.scenarios[0])[0].env, config.team)
        team = make_team(spec, context) if isinstance(spec, str) else spec(context)
    out: dict[str, dict[str, Any]] = {}
    try:
        for stage in dict.fromkeys(s.scenario for s in config.curriculum):
            goals = []
            lengths = []
            for k in range(episodes):
                seed = config.seed + 10**6 + k
                obs, _ = env.reset(seed=seed, options={"scenario": stage})
                if team is not None:
                    team.reset(seed)
                done = False
                info: dict[str, Any] = {}
                while not done:
                    if team is None:
                        action, _ = model.predict(obs, deterministic=True)
                    else:
                        action = inner.team_action(team.act(inner.team_observations()))
                    obs, _, term, trunc, info = env.step(action)
                    done = term or trunc
                goals.append(int(info.get("goal", 0)))
                lengths.append(inner._steps)
            scored = sum(g > 0 for g in goals)
            conceded = sum(g < 0 for g in goals)
            out[stage] = {
                "episodes": episodes,
                "goals": scored,
                "goal_rate": scored / episodes,
                "goal_rate_95": [round(v, 4) for v in wilson_interval(scored, episodes)],
                "concede_rate": conceded / episodes,
                "mean_steps": statistics.fmean(lengths),
            }
    finally:
        env.close()
    return out


def _rl_games(path: Path, config: TrainConfig, opponent: str, setup: Setup) -> dict[str, Any]:
    from learners.policy import rl_factory
    from learners.ray_eval import run_games, summarize

    jobs = [
        GameJob(
            rl_factory(path),
            check_opponent(opponent),
            config.game_seconds,
            config.seed + 10**6 + k,
            config.field,
            config.realism,
        )  # fmt: skip
        for k in range(config.eval_games)
    ]
    results = run_games(jobs, address=config.ray_address, setup=setup, progress=config.progress)
    return {"opponent": opponent, "seconds": config.game_seconds, **summarize(results),
            "results": [{k: v for k, v in r.items() if k != "play_statistics"} for r in results]}  # fmt: skip


# ============================================================================================== kind b: parameters


def _train_params(config: TrainConfig, setup: Setup) -> Path:
    from learners.ray_eval import run_games, summarize
    from learners.tuning import cem, default_params, save_params, tuned_team

    run_dir = config.run_dir
    generations = max(1, config.steps // (config.population * config.games_per_candidate))
    opponent = check_opponent(config.opponent)

    def checkpoint(g: int, params: Mapping[str, float]) -> None:
        save_params(params, run_dir / "checkpoints" / f"params_{g}.json", generation=g)

    result = cem(
        opponent,
        generations,
        population=config.population,
        games_per_candidate=config.games_per_candidate,
        elite_fraction=config.elite_fraction,
        seconds=config.game_seconds,
        seed=config.seed,
        field=config.field,
        realism=config.realism,
        address=config.ray_address,
        setup=setup,
        log_csv=run_dir / "progress.csv",
        checkpoint=checkpoint,
        checkpoint_every=config.checkpoint_every,
        progress=config.progress,
    )
    path = save_params(result["params"], run_dir / "params.json", opponent=config.opponent, generations=generations)
    save_params(result["best"], run_dir / "best.json", score=result["best_score"])
    results: dict[str, Any] = {"generations": generations, "history": result["history"], "params": result["params"]}
    if config.eval_games:
        seeds = [config.seed + 10**6 + k for k in range(config.eval_games)]
        arms = {"default": default_params(), "learned": result["params"]}
        jobs = [
            GameJob(tuned_team(p), opponent, config.game_seconds, s, config.field, config.realism, tag=name)
            for name, p in arms.items()
            for s in seeds
        ]
        games = run_games(jobs, address=config.ray_address, setup=setup, progress=config.progress)
        for name in arms:
            mine = [g for g in games if g["tag"] == name]
            results[name] = {**summarize(mine), "goal_differences": [g["goal_difference"] for g in mine]}
        paired = [b - a for a, b in zip(results["default"]["goal_differences"], results["learned"]["goal_differences"])]
        results["paired_difference"] = _mean_interval(paired)
    (run_dir / "results.json").write_text(json.dumps(results, indent=2, default=str))
    return path


def _mean_interval(values: list[float]) -> dict[str, Any]:
    mean = statistics.fmean(values) if values else 0.0
    if len(values) < 2:
        return {"mean": mean, "95": None, "n": len(values)}
    half = 1.96 * statistics.stdev(values) / math.sqrt(len(values))
    return {"mean": mean, "95": [mean - half, mean + half], "n": len(values)}


# ============================================================================================== kind c: selection


def _selector_series(
    arm: str,
    opponent: Any,
    games: int,
    seconds: float,
    seed: int,
    field: str,
    realism: str,
    checkpoint_dir: str | None = None,
    checkpoint_every: int = 0,
    setup: Setup = None,
    opponent_name: str = "default",
    progress: bool = False,
) -> dict[str, Any]:
    """One team playing ``games`` seeded games in a row against ``opponent``, its selector carried from game to
    game: ``arm`` is ``"bandit"`` (LinUCB), ``"thompson"``, ``"weights"`` (the paper's rule) or ``"frozen"``
    (fixed weights)."""
    from learners.games import play_game
    from learners.selection import BanditSelector
    from playbook_agent.plays.selector import SelectorConfig
    from playbook_agent.team import PlaybookTeam
    from sslenv.soccer.env import SSLSoccerEnv

    if setup is not None:
        setup()
    register_default_teams()
    context = TeamContext.from_env(SSLSoccerEnv(field=field, realism=realism, half_duration_s=seconds / 2), "blue")
    if arm == "frozen":
        team = PlaybookTeam(context, seed=seed, selector=SelectorConfig(success_factor=1.0, completed_factor=1.0))
    else:
        team = PlaybookTeam(context, seed=seed)
    if arm in ("bandit", "thompson"):
        team.selector = BanditSelector.for_team(team, method="linucb" if arm == "bandit" else "thompson", seed=seed)
    elif arm not in ("weights", "frozen"):
        raise ValueError(f"unknown selector arm {arm!r}; expected 'bandit', 'thompson', 'weights' or 'frozen'")
    rows = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=games, unit="game", desc=f"selector {arm}", mininterval=0.5)
    for g in range(games):
        r = play_game(team, opponent, seconds, seed + g, field, realism)
        rows.append({"game": g, "seed": seed + g, "score_for": r["score_blue"], "score_against": r["score_yellow"],
                     "goal_difference": r["goal_difference"]})  # fmt: skip
        if checkpoint_dir and checkpoint_every and (g + 1) % checkpoint_every == 0:
            Path(checkpoint_dir).mkdir(parents=True, exist_ok=True)
            team.selector.save(Path(checkpoint_dir) / f"selector_{arm}_{g + 1}.json", opponent_name)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return {
        "arm": arm,
        "games": rows,
        "state": team.selector.to_dict(opponent_name),
        "weights": dict(team.selector.weights),
        "play_statistics": team.play_statistics(),
    }


def compare_selectors(
    opponent: str,
    games: int,
    seconds: float = 60.0,
    seed: int = 0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    arms: tuple[str, ...] = ("bandit", "weights"),
    address: str | None = None,
    setup: Setup = None,
    checkpoint_dir: str | None = None,
    checkpoint_every: int = 0,
    progress: bool = False,
) -> dict[str, dict[str, Any]]:
    """Each arm's series over the same seeded games (see :func:`_selector_series`), serially or one Ray task
    per arm."""
    spec = check_opponent(opponent)
    calls = [
        (
            arm,
            spec,
            games,
            seconds,
            seed,
            field,
            realism,
            checkpoint_dir,
            checkpoint_every,
            setup,
            opponent,
            progress and address is None,
        )  # fmt: skip
        for arm in arms
    ]
    if address is None:
        series = [_selector_series(*c) for c in calls]
    else:
        import ray

        from learners.ray_eval import init_ray

        init_ray(address)
        remote = ray.remote(num_cpus=1, max_retries=0)(_selector_series)
        series = ray.get([remote.remote(*c) for c in calls])
    return {s["arm"]: s for s in series}


def _train_selection(config: TrainConfig, setup: Setup) -> Path:
    run_dir = config.run_dir
    series = compare_selectors(
        config.opponent,
        config.steps,
        seconds=config.game_seconds,
        seed=config.seed,
        field=config.field,
        realism=config.realism,
        address=config.ray_address,
        setup=setup,
        checkpoint_dir=str(run_dir / "checkpoints") if config.checkpoint_every else None,
        checkpoint_every=config.checkpoint_every,
        progress=config.progress,
    )
    with open(run_dir / "progress.csv", "w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["arm", "game", "seed", "score_for", "score_against", "goal_difference"])
        for arm, s in series.items():
            for row in s["games"]:
                w.writerow([arm, row["game"], row["seed"], row["score_for"], row["score_against"],
                            row["goal_difference"]])  # fmt: skip
    path = run_dir / "selector.json"
    path.write_text(json.dumps({config.opponent: series["bandit"]["state"]}, indent=2))
    results: dict[str, Any] = {"opponent": config.opponent, "games": config.steps, "seconds": config.game_seconds}
    for arm, s in series.items():
        diffs = [float(r["goal_difference"]) for r in s["games"]]
        results[arm] = {
            "goal_difference": _mean_interval(diffs),
            "goal_differences": diffs,
            "final_weights": s["weights"],
            "play_statistics": s["play_statistics"],
        }
    if "weights" in series:
        paired = [float(a["goal_difference"] - b["goal_difference"])
                  for a, b in zip(series["bandit"]["games"], series["weights"]["games"])]  # fmt: skip
        results["bandit_minus_weights"] = _mean_interval(paired)
    (run_dir / "results.json").write_text(json.dumps(results, indent=2, default=str))
    return path
