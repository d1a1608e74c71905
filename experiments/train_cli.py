"""``ssl-soccer train``: the command line of the learners (issue 8; wired into :mod:`experiments.cli`).

Examples::

    ssl-soccer train a --opponent scripted --steps 2000000 --n-envs 2 \\
        --curriculum empty_goal:0.3,goalie:0.3,small_sided:0.2,full:0.2 --checkpoint-every 100000
    ssl-soccer train a --opponent self --steps 5000000 --curriculum full:1 --self-play-every 50000
    ssl-soccer train b --opponent scripted --steps 400 --population 8 --games-per-candidate 5 --game-seconds 60 \\
        --ray-address local
    ssl-soccer train c --opponent pass-denier --steps 50 --game-seconds 120 --ray-address local

The result is printed (and is a team name: ``rl:``, ``tuned:`` or ``bandit:`` + its path). ``pass-denier`` is
the adaptation experiment's opponent (:class:`experiments.adaptation.PassDenier`), registered here.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from sslenv.policies import register_team, registered_teams

__all__ = ["add_train_parser", "cmd_train", "config_from_args", "worker_setup"]

if "pass-denier" not in registered_teams():
    register_team("pass-denier", "experiments.adaptation:PassDenier")


def worker_setup() -> None:
    """Run in every worker process (vectorised envs, Ray tasks): registers the teams this layer names."""
    import experiments  # noqa: F401  (registers the playbook teams and the fixed-strategy opponents)
    import experiments.train_cli  # noqa: F401  (registers pass-denier)
    from learners.policy import register_rl_teams

    register_rl_teams()


def _pairs(text: str | None, what: str) -> dict[str, Any]:
    """``k=v,k2=v2`` (numbers parsed) or a JSON object."""
    if not text:
        return {}
    text = text.strip()
    if text.startswith("{"):
        try:
            value = json.loads(text)
        except json.JSONDecodeError as error:
            raise ValueError(f"--{what}: not a JSON object ({error})") from None
        if not isinstance(value, dict):
            raise ValueError(f"--{what}: expected a JSON object or k=v,k2=v2")
        return value
    out: dict[str, Any] = {}
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        key, sep, raw = part.partition("=")
        if not sep:
            raise ValueError(f"--{what}: {part!r} is not key=value")
        try:
            out[key.strip()] = json.loads(raw)
        except json.JSONDecodeError:
            out[key.strip()] = raw
    return out


def add_train_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``train`` subcommand to ``subparsers`` (what ``ArgumentParser.add_subparsers`` returned)."""
    from sslenv.config import REALISM_PRESETS
    from sslenv.field import FIELD_PRESETS

    t = subparsers.add_parser(
        "train",
        help="train a learner: a: RL team (PPO), b: tactic parameters (CEM), c: play selection (bandit)",
        description=__doc__.split("\n\n")[0],
    )
    t.add_argument("kind", choices=["a", "b", "c", "rl", "params", "selection"], help="what to train")
    t.add_argument("--opponent", help="a registered team (default scripted), rl:path/model.zip, or self (kind a)")
    t.add_argument("--steps", type=int, help="budget: a env steps (100000), b games (64), c games per arm (20)")
    t.add_argument("--n-envs", type=int, help="kind a: parallel envs (default 1; >1: worker processes)")
    t.add_argument("--vec-env", choices=["auto", "dummy", "subproc"], help="kind a (default auto)")
    t.add_argument("--seed", type=int, help="seed (default 0)")
    t.add_argument("--run-name", help="run directory name (default KIND-OPPONENT-sSEED)")
    t.add_argument("--log-dir", help="where runs are written (default runs/)")
    t.add_argument("--checkpoint-every", type=int, help="a: steps, b: generations, c: games; 0 (default) none")
    t.add_argument("--curriculum", help="kind a: scenario[:fraction[:seconds]],... (default "
                   "empty_goal:0.3,goalie:0.3,small_sided:0.2,full:0.2)")  # fmt: skip
    t.add_argument("--ray-address", help="evaluate games on Ray: local (a local cluster), auto, ray://host:port")
    t.add_argument("--field", choices=sorted(FIELD_PRESETS), help="default cmdragons2002")
    t.add_argument("--realism", choices=sorted(REALISM_PRESETS), help="default cmdragons2002")
    t.add_argument("--team", choices=["blue", "yellow"], help="kind a: the learner's colour (default blue)")
    t.add_argument("--shaping", help="kind a: reward shaping weights, e.g. ball_progress=0.2,ball_approach=0.05")
    t.add_argument("--ppo", help="kind a: PPO options, e.g. n_steps=1024,batch_size=256,learning_rate=0.0003")
    t.add_argument("--control", choices=["team", "attacker"],
                   help="kind a: the policy drives every robot (team, default) or one attacker from its own "
                        "observation (the robot nearest the ball; teammates parked in the scenarios)")  # fmt: skip
    t.add_argument(
        "--action-repeat",
        type=int,
        help="kind a: control periods (1/60 s) each action is held for (default 1; 4: 15 Hz decisions)",
    )
    t.add_argument(
        "--features",
        choices=["raw", "egocentric"],
        help="kind a: observation features (default raw; egocentric: + ball and goal in the robot's frame)",
    )
    t.add_argument("--reference", help="kind a: a team (e.g. ballchaser) evaluated on the same scenario episodes")
    t.add_argument(
        "--support",
        help="kind a, --control attacker: a team (e.g. scripted) playing our other robots in full games",
    )
    t.add_argument("--init-model", help="kind a: start from this model's weights (same control/features)")
    t.add_argument("--self-play-every", type=int, help="kind a: steps between pool snapshots (default 20000)")
    t.add_argument("--pool-size", type=int, help="kind a: snapshots kept in the self-play pool (default 8)")
    t.add_argument("--game-seconds", type=float, help="b, c and evaluation: game length (s, default 60)")
    t.add_argument("--population", type=int, help="kind b: CEM candidates per generation (default 8)")
    t.add_argument("--games-per-candidate", type=int, help="kind b: games per candidate (default 2)")
    t.add_argument("--eval-games", type=int, help="games of the final evaluation (default 4; 0: none)")
    t.add_argument("--config", help="a TrainConfig JSON file (flags given on the command line override it)")
    t.add_argument("--no-progress", action="store_true", help="no progress bars")
    t.add_argument("--json", action="store_true", help="print results.json at the end")
    return t


_DEFAULT_STEPS = {"a": 100_000, "b": 64, "c": 20}


def config_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~learners.config.TrainConfig` of parsed ``train`` arguments."""
    from learners.config import TrainConfig, parse_curriculum

    base: dict[str, Any] = {}
    if args.config:
        path = Path(args.config)
        if not path.is_file():
            raise FileNotFoundError(f"--config {args.config!r} not found; expected a TrainConfig JSON file")
        base = json.loads(path.read_text())
    base["kind"] = args.kind
    kind = TrainConfig(kind=args.kind).kind
    fields = {
        "opponent": args.opponent,
        "n_envs": args.n_envs,
        "vec_env": args.vec_env,
        "seed": args.seed,
        "run_name": args.run_name,
        "log_dir": args.log_dir,
        "checkpoint_every": args.checkpoint_every,
        "ray_address": args.ray_address,
        "field": args.field,
        "realism": args.realism,
        "team": args.team,
        "self_play_every": args.self_play_every,
        "pool_size": args.pool_size,
        "game_seconds": args.game_seconds,
        "population": args.population,
        "games_per_candidate": args.games_per_candidate,
        "eval_games": args.eval_games,
        "control": args.control,
        "action_repeat": args.action_repeat,
        "features": args.features,
        "reference": args.reference,
        "support": args.support,
        "init_model": args.init_model,
    }
    base.update({k: v for k, v in fields.items() if v is not None})
    if args.no_progress:
        base["progress"] = False
    base["steps"] = args.steps if args.steps is not None else base.get("steps", _DEFAULT_STEPS[kind])
    if args.curriculum:
        base["curriculum"] = parse_curriculum(args.curriculum)
    if args.shaping is not None:
        base["reward_shaping"] = _pairs(args.shaping, "shaping")
    if args.ppo:
        base["ppo"] = _pairs(args.ppo, "ppo")
    return TrainConfig.from_dict(base)


def _summary(kind: str, results: dict[str, Any]) -> list[str]:
    lines = []
    if kind == "a":
        rows = [("model", results.get("scenarios", {}))]
        if "reference" in results:
            rows.append((results["reference"]["team"], results["reference"]["scenarios"]))
        for who, scenarios in rows:
            for name, r in scenarios.items():
                ci = r.get("goal_rate_95")
                ci_text = f" (95%: {ci[0]:.2f}-{ci[1]:.2f})" if ci else ""
                lines.append(f"  {who:10s} {name:12s} goal rate {r['goal_rate']:.2f}{ci_text}, "
                             f"conceded {r['concede_rate']:.2f} over {r['episodes']} episodes")  # fmt: skip
        g = results.get("games")
        if g:
            lines.append(f"  games vs {g['opponent']}: {g['wins']} won, {g['draws']} drawn, {g['losses']} lost, "
                         f"goals {g['goals_for']} : {g['goals_against']}")  # fmt: skip
    elif kind == "b":
        for arm in ("default", "learned"):
            if arm in results:
                r = results[arm]
                lines.append(f"  {arm:8s} goal difference per game {r['goal_difference_mean']:+.2f} "
                             f"over {r['games']} games")  # fmt: skip
    else:
        for arm in ("bandit", "weights"):
            if arm in results:
                r = results[arm]["goal_difference"]
                lines.append(f"  {arm:8s} goal difference per game {r['mean']:+.2f} (95%: {r['95']}) over {r['n']}")
    return lines


def cmd_train(args: argparse.Namespace) -> int:
    """Run ``ssl-soccer train``; 0 on success, 2 on bad input (the message names what was wrong)."""
    from learners.train import train

    try:
        config = config_from_args(args)
        path = train(config, setup=worker_setup)
    except (ValueError, FileNotFoundError, ImportError) as error:
        print(f"ssl-soccer train: error: {error}", file=sys.stderr)
        return 2
    prefix = {"a": "rl", "b": "tuned", "c": "bandit"}[config.kind]
    print(f"trained: {path}  (use it as the team {prefix}:{path})")
    results_path = path.parent / "results.json"
    if results_path.is_file():
        results = json.loads(results_path.read_text())
        if args.json:
            print(json.dumps(results, indent=2))
        else:
            for line in _summary(config.kind, results):
                print(line)
    return 0
