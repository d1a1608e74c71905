"""Tournaments: many seeded games between two teams, with win rates and their Wilson 95 % intervals.

``ssl-soccer tournament --blue playbook --yellow scripted --games 50 --minutes 2 --json out.json`` plays
games with seeds ``seed, seed + 1, ...`` (each a full match of two halves, see
:func:`experiments.match.play_match`), optionally in worker processes, and reports wins / draws / losses of
blue, its win rate with a Wilson score interval, goals for and against, and — for a team that keeps them —
per-play selection counts and success rates summed over the games.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["mean_interval", "paired_comparison", "run_tournament", "wilson_interval"]


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (default 95 %).

    >>> tuple(round(v, 3) for v in wilson_interval(48, 50))
    (0.865, 0.989)
    """
    if n <= 0:
        return (0.0, 1.0)
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, n={n}], got {successes}")
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _game(args: tuple[str, str, str, str, float, int] | tuple[str, str, str, str, float, int, bool]) -> dict[str, Any]:
    import experiments  # noqa: F401  (registers the teams of the layers above sslenv)
    from experiments.match import play_match
    from sslenv.config import RefereeConfig
    from sslenv.referee import FOUL_EVENTS

    blue, yellow, field, realism, minutes, seed = args[:6]
    fouls = bool(args[6]) if len(args) > 6 else False
    anatomy = bool(args[7]) if len(args) > 7 else False
    extra: dict[str, Any] = {"referee": RefereeConfig.with_league_fouls()} if fouls else {}
    if anatomy:
        extra["goal_anatomy"] = True
    r = play_match(blue, yellow, field=field, realism=realism, minutes=minutes, seed=seed, progress=False, **extra)
    out = {
        "seed": seed,
        "score_blue": r.score_blue,
        "score_yellow": r.score_yellow,
        "winner": r.winner,
        "wall_s": r.wall_time_s,
        "play_statistics": r.play_statistics,
    }
    if fouls:
        counts: dict[str, int] = {}
        for _, event in r.events:
            if event.startswith(FOUL_EVENTS):
                counts[event] = counts.get(event, 0) + 1
        out["fouls"] = counts
    if anatomy:
        out["goals"] = [{k: v for k, v in g.items() if k != "chain"} for g in r.goals]
        out["shots"] = r.shots
        out["possession"] = r.possession
    return out


def _play(
    jobs: list[tuple[Any, ...]], workers: int, checkpoint: str | Path | None, progress: bool
) -> list[dict[str, Any]]:
    """The games of ``jobs`` in their order: those in the checkpoint (if any) from it, the others played (each
    added to it as it ends); with ``progress`` a bar on stderr with blue's record so far."""
    from tqdm import tqdm

    from experiments.checkpoint import Checkpoint, InMemory, run_missing

    blue, yellow, field, realism, minutes, _, fouls, anatomy = jobs[0]
    store: Checkpoint | InMemory = InMemory()
    if checkpoint is not None:
        key = {"run": "tournament", "blue": blue, "yellow": yellow, "field": field, "realism": realism}
        store = Checkpoint(checkpoint, {**key, "minutes": minutes, "fouls": fouls, "anatomy": anatomy})
    ids = [str(j[5]) for j in jobs]
    record = [0, 0, 0]
    bar = tqdm(total=len(jobs), unit="game", desc=f"{blue} vs {yellow}", disable=not progress, file=sys.stderr)

    def finished(job: Any, result: dict[str, Any]) -> None:
        record[{"blue": 0, "yellow": 2}.get(result["winner"], 1)] += 1
        bar.set_postfix_str(f"blue {record[0]} won, {record[1]} drawn, {record[2]} lost", refresh=False)
        bar.update(1)

    for i in ids:
        if i in store.done:
            finished(None, store.done[i])
    try:
        # with a checkpoint every result as it reads back from the file, the fresh ones too: a resumed run is the
        # same as a whole one
        return run_missing(store, jobs, ids, _game, workers, finished)
    finally:
        bar.close()


def _merge_plays(games: Sequence[dict[str, Any]], colour: str) -> list[dict[str, Any]]:
    total: dict[str, dict[str, float]] = {}
    for g in games:
        for row in g["play_statistics"].get(colour, []):
            t = total.setdefault(row["play"], {})
            for k, v in row.items():
                if k in ("play", "weight"):
                    continue
                t[k] = t.get(k, 0) + v
    out = []
    for name, t in total.items():
        credited = t.get("success", 0) + t.get("failure", 0)
        out.append({"play": name, **t, "success_rate": (t.get("success", 0) / credited) if credited else None})
    return sorted(out, key=lambda r: -r.get("runs", 0))


def run_tournament(
    blue: str = "playbook",
    yellow: str = "scripted",
    games: int = 50,
    minutes: float = 2.0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    seed: int = 0,
    workers: int = 1,
    fouls: bool = False,
    anatomy: bool = False,
    checkpoint: str | Path | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Play ``games`` seeded games; returns the summary (see the module docstring).

    Args:
        blue: Blue team (registered name or ``file.py:Class``).
        yellow: Yellow team.
        games: Number of games (> 0).
        minutes: Length of each game, both halves (min).
        field: Field preset.
        realism: Realism preset.
        seed: Seed of the first game.
        workers: Worker processes (1: in this process).
        fouls: Play with the league's optional fouls on (:meth:`RefereeConfig.with_league_fouls`); the
            summary then counts them (``fouls``, by event, over all games; per game in ``results``).
        anatomy: Classify every goal (:mod:`experiments.goal_anatomy`): per game in ``results`` (``goals``),
            and counted over all games in ``goal_anatomy`` (``against``: blue's goals against, ``for``: its
            goals; ``shots_against`` and ``shots_for``: the shots of each side, by outcome and by who stood in
            their path).
        checkpoint: A JSON-lines file that keeps every finished game (:mod:`experiments.checkpoint`): run again
            with it, the games already there are taken from it and only the others are played. Its games are
            keyed by seed, so the same file also serves a longer run or one on further seeds of the same
            teams, field, realism, length and options; a file of another such run, or written by other code,
            is refused before any game.
        progress: Show a progress bar on stderr (games done, blue's record so far).
    """
    if games <= 0:
        raise ValueError(f"games must be > 0, got {games}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    jobs = [(blue, yellow, field, realism, minutes, seed + k, fouls, anatomy) for k in range(games)]
    results = _play(jobs, workers, checkpoint, progress)
    wins = sum(r["winner"] == "blue" for r in results)
    losses = sum(r["winner"] == "yellow" for r in results)
    draws = games - wins - losses
    lo, hi = wilson_interval(wins, games)
    return {
        "blue": blue,
        "yellow": yellow,
        "field": field,
        "realism": realism,
        "games": games,
        "minutes": minutes,
        "seed": seed,
        "wins": wins,
        "draws": draws,
        "losses": losses,
        "win_rate": wins / games,
        "win_rate_wilson95": [lo, hi],
        "loss_rate_wilson95": list(wilson_interval(losses, games)),
        "goals_for": sum(r["score_blue"] for r in results),
        "goals_against": sum(r["score_yellow"] for r in results),
        "blue_plays": _merge_plays(results, "blue"),
        "yellow_plays": _merge_plays(results, "yellow"),
        "results": [{k: v for k, v in r.items() if k != "play_statistics"} for r in results],
        **({"fouls": _total_fouls(results)} if fouls else {}),
        **({"goal_anatomy": _anatomy(results)} if anatomy else {}),
    }


def _anatomy(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    from experiments.goal_anatomy import summarise, summarise_shots
    from experiments.possession_share import summarise_possession

    goals = [g for r in results for g in r.get("goals", ())]
    shots = [s for r in results for s in r.get("shots", ())]
    held = [r["possession"] for r in results if r.get("possession") is not None]
    return {
        "against": summarise(g for g in goals if g["scorer"] == "yellow"),
        "for": summarise(g for g in goals if g["scorer"] == "blue"),
        "shots_against": summarise_shots(s for s in shots if s["team"] == "yellow"),
        "shots_for": summarise_shots(s for s in shots if s["team"] == "blue"),
        **({"possession": summarise_possession(held)} if held else {}),
    }


def _total_fouls(results: Sequence[dict[str, Any]]) -> dict[str, int]:
    total: dict[str, int] = {}
    for r in results:
        for event, n in r.get("fouls", {}).items():
            total[event] = total.get(event, 0) + n
    return dict(sorted(total.items()))


def save(summary: dict[str, Any], path: str | Path) -> Path:
    """Write a tournament summary as JSON."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(summary, indent=2))
    return path


def mean_interval(values: Sequence[float]) -> tuple[float, float, float]:
    """Mean and its 95 % interval (normal approximation): ``(mean, low, high)``; ±inf below two values."""
    import math
    import statistics

    values = [float(v) for v in values]
    if not values:
        raise ValueError("mean_interval needs at least one value")
    mean = statistics.fmean(values)
    if len(values) < 2:
        return mean, -math.inf, math.inf
    half = 1.96 * statistics.stdev(values) / math.sqrt(len(values))
    return mean, mean - half, mean + half


def paired_comparison(before: dict[str, Any], after: dict[str, Any]) -> dict[str, Any]:
    """Compare two tournament summaries game by game over the seeds they share (the cheapest honest A/B of a
    change: the same seeded games, before and after).

    Returns both records over the shared seeds (won / drawn / lost, goals) and the per-game change of blue's
    goal difference (after − before) with its mean and a 95 % interval (normal approximation); when both ran
    with the goal anatomy (``anatomy=True``), its counts over the shared seeds too (``goal_anatomy``).

    Raises:
        ValueError: when the summaries share fewer than two seeds, or lack their per-game ``results``.
    """
    try:
        a = {int(r["seed"]): r for r in before["results"]}
        b = {int(r["seed"]): r for r in after["results"]}
    except (KeyError, TypeError) as e:
        raise ValueError(f"a tournament summary needs its 'results' list of games with 'seed' ({e})") from None
    seeds = sorted(set(a) & set(b))
    if len(seeds) < 2:
        raise ValueError(f"the two tournaments share {len(seeds)} seed(s); a paired comparison needs at least 2")

    def record(games: dict[int, dict[str, Any]]) -> dict[str, int]:
        d = [games[s]["score_blue"] - games[s]["score_yellow"] for s in seeds]
        return {
            "won": sum(x > 0 for x in d),
            "drawn": sum(x == 0 for x in d),
            "lost": sum(x < 0 for x in d),
            "goals_for": sum(games[s]["score_blue"] for s in seeds),
            "goals_against": sum(games[s]["score_yellow"] for s in seeds),
        }

    diff = [(b[s]["score_blue"] - b[s]["score_yellow"]) - (a[s]["score_blue"] - a[s]["score_yellow"]) for s in seeds]
    mean, lo, hi = mean_interval(diff)
    out = {
        "seeds": len(seeds),
        "before": record(a),
        "after": record(b),
        "difference_mean": mean,
        "difference_95": [lo, hi],
    }
    if all("goals" in a[s] and "goals" in b[s] for s in seeds):
        # both ran with the goal anatomy: its counts over the shared seeds, before and after
        out["goal_anatomy"] = {"before": _anatomy([a[s] for s in seeds]), "after": _anatomy([b[s] for s in seeds])}
    return out
