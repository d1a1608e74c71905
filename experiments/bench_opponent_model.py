"""``ssl-soccer bench opponent-model``: does the opponent model pay (issue 7)?

In one run:

* the cost of :meth:`~playbook_agent.opponent_model.OpponentModel.update` per frame for 5 opponents
  (:func:`~playbook_agent.opponent_model.bench_update`), target ≤ 0.2 ms median;
* for each fixed-strategy opponent of :mod:`experiments.opponents` (default: ``circle-defenders``,
  ``static-wall``, ``left-attack``, ``swarm``), the same seeded series of games twice: the playbook with the
  model (``playbook-model``: predicates, the model's tactics, its speed estimate in intercepts) and without it
  (``playbook``). Each series is played by one team carried from game to game, as in a tournament against a
  known opponent: the model keeps what it learned, while the play weights start over every game in both arms
  (``keep_weights=True`` carries them too), so that a game depends on its seed alone. Reported per
  opponent: wins, draws, losses, the win rate with its Wilson 95 % interval, goals, the mean goal difference
  with a 95 % interval, and the paired difference of goal differences (same seeds) with its interval and a
  paired t-test p-value; the per-game scores of both arms and each arm's play statistics (runs, outcomes,
  goals while running, final weights) over the series, and in how many games each of the model's ``opp_*``
  predicates was true at the end.

:func:`pool_opponent_model` (``--pool A.json B.json``) pools the records of runs on disjoint seeds (e.g.
``--seed 0`` and ``--seed 50``) into one record over all their games.

Targets (issue 7): better against each opponent (mean paired difference > 0), significantly (p < 0.05)
against at least two.
"""

from __future__ import annotations

import statistics
import sys
from functools import partial
from pathlib import Path
from typing import Any

__all__ = ["bench_opponent_model", "pool_opponent_model", "play_series", "arm_games", "DEFAULT_OPPONENTS"]

DEFAULT_OPPONENTS = ("circle-defenders", "static-wall", "left-attack", "swarm")
ARMS = ("with_model", "without_model")
"""The two arms of a record, in the order of its ``arms`` (``playbook-model``, ``playbook``)."""


def play_series(
    blue: str,
    yellow: str,
    games: int,
    minutes: float,
    seed: int,
    field: str = "cmdragons2002",
    keep_weights: bool = False,
) -> dict[str, Any]:
    """``games`` seeded games of ``blue`` against ``yellow``, both teams carried from game to game (reset
    between games). A playbook team's play weights start over every game unless ``keep_weights``
    (``PlaybookTeam.keep_weights``); its opponent model is carried. Returns the per-game scores and the blue
    team's opponent-model seconds at the end."""
    import experiments  # noqa: F401  (registers the teams)
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext, make_team, team_observation

    observe = {"blue": team_observation(blue), "yellow": team_observation(yellow)}
    env = ssl_soccer_v0.parallel_env(observe=observe, half_duration_s=minutes * 30.0, field=field)
    teams: dict[str, Any] = {}
    scores = []
    concluded: list[list[str]] = []  # the model's true predicates at the end of each game
    for g in range(games):
        obs, _ = env.reset(seed=seed + g)
        if not teams:
            teams = {c: make_team(n, TeamContext.from_env(env, c)) for c, n in (("blue", blue), ("yellow", yellow))}
            for team in teams.values():
                if hasattr(team, "keep_weights"):
                    team.keep_weights = keep_weights
        teams["blue"].reset(seed + g)
        teams["yellow"].reset(seed + 1000 + g)
        while env.agents:
            actions: dict[str, Any] = {}
            for colour, team in teams.items():
                actions.update(team.act({a: o for a, o in obs.items() if a.startswith(colour)}))
            obs, *_ = env.step(actions)
        ref = env.match.referee.raw_state
        scores.append((int(ref.score_blue), int(ref.score_yellow)))
        summary = getattr(teams["blue"], "opponent_summary", None)
        concluded.append(sorted(k for k, v in summary.predicates().items() if v) if summary is not None else [])
    model = getattr(teams.get("blue"), "opponent_model", None)
    stats = getattr(teams.get("blue"), "play_statistics", None)
    return {
        "blue": blue,
        "yellow": yellow,
        "scores": scores,
        "model_seconds": model.observed_seconds() if model is not None else None,
        "plays": stats() if stats is not None else None,
        "model_predicates": concluded,
    }


def _run_series(
    jobs: list[tuple[str, str]],
    games: int,
    minutes: float,
    seed: int,
    keep_weights: bool,
    workers: int,
    checkpoint: str | Path | None,
) -> list[dict[str, Any]]:
    """The series of ``jobs`` in their order: those in the checkpoint (if any) from it, the others played, each
    reported on stderr and added to the checkpoint as it ends."""
    from experiments.checkpoint import Checkpoint, InMemory, run_missing

    store: Checkpoint | InMemory = InMemory()
    if checkpoint is not None:
        key = {"run": "opponent-model", "games": games, "minutes": minutes, "seed": seed}
        store = Checkpoint(checkpoint, {**key, "keep_weights": keep_weights})
    ids = [f"{arm} vs {opp}" for arm, opp in jobs]
    have = sum(i in store.done for i in ids)
    if have:
        print(f"opponent-model: {have} of {len(jobs)} series from {checkpoint}", file=sys.stderr)

    def finished(job: tuple[str, str], result: dict[str, Any]) -> None:
        done = sum(i in store.done for i in ids)
        print(f"opponent-model: {job[0]} vs {job[1]} done ({done} of {len(jobs)} series)", file=sys.stderr)

    series = partial(play_series, games=games, minutes=minutes, seed=seed, keep_weights=keep_weights)
    return run_missing(store, jobs, ids, partial(_series_job, series), workers, finished)


def _series_job(series: Any, job: tuple[str, str]) -> dict[str, Any]:
    """One job of :func:`_run_series` in a worker (picklable)."""
    return series(*job)


def _record(scores: list[tuple[int, int]]) -> dict[str, Any]:
    from experiments.tournament import mean_interval, wilson_interval

    wins = sum(a > b for a, b in scores)
    draws = sum(a == b for a, b in scores)
    diffs = [a - b for a, b in scores]
    mean, lo, hi = mean_interval([float(d) for d in diffs])
    return {
        "wins": wins,
        "draws": draws,
        "losses": len(scores) - wins - draws,
        "win_rate": wins / len(scores),
        "win_rate_wilson95": list(wilson_interval(wins, len(scores))),
        "goals_for": sum(a for a, _ in scores),
        "goals_against": sum(b for _, b in scores),
        "goal_difference_mean": mean,
        "goal_difference_95": [lo, hi],
    }


def _paired(with_model: list[tuple[int, int]], without: list[tuple[int, int]]) -> dict[str, Any]:
    d = [float((a - b) - (c - e)) for (a, b), (c, e) in zip(with_model, without)]
    from experiments.tournament import mean_interval

    mean, lo, hi = mean_interval(d)
    p = 1.0
    if len(d) > 1 and statistics.stdev(d) > 0:
        from scipy.stats import ttest_rel

        p = float(ttest_rel([a - b for a, b in with_model], [a - b for a, b in without]).pvalue)
    elif len(d) > 1 and mean != 0:
        p = 0.0  # every game moved the same way
    return {"difference_mean": mean, "difference_95": [lo, hi], "p_value": p}


def _predicate_counts(per_game: list[list[str]]) -> dict[str, int]:
    """In how many games each ``opp_*`` predicate was true at the end."""
    counts: dict[str, int] = {}
    for names in per_game:
        for name in names:
            counts[name] = counts.get(name, 0) + 1
    return dict(sorted(counts.items()))


def bench_opponent_model(
    games: int = 50,
    minutes: float = 2.0,
    seed: int = 0,
    opponents: tuple[str, ...] = DEFAULT_OPPONENTS,
    workers: int = 1,
    update_frames: int = 3000,
    arms: tuple[str, str] = ("playbook-model", "playbook"),
    keep_weights: bool = False,
    checkpoint: str | Path | None = None,
) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); returns the record with its ``checks``. ``arms``: the
    teams played with and without the model, any team names (to compare a variant of either, e.g.
    ``("playbook-model:my/book.plb", "playbook")`` for other plays written for the model's findings).
    ``checkpoint``: a JSON-lines file that keeps every finished series (one arm against one opponent;
    :mod:`experiments.checkpoint`): run again with it, only the series not there are played. A file of a run
    with other games, length, seed or weights, or written by other code, is refused before any game.

    Raises:
        ValueError: for fewer than two games, ``arms`` that are not two different team names, or an unknown
            team or opponent (before any game is played).
    """
    from playbook_agent.opponent_model import bench_update
    from sslenv.policies.base import team_observation

    if games < 2:
        raise ValueError(f"games must be >= 2 (an interval needs two games), got {games}")
    arms = tuple(arms)
    if len(arms) != 2 or not all(isinstance(a, str) and a for a in arms) or arms[0] == arms[1]:
        raise ValueError(f"arms must be two different team names, WITH,WITHOUT (the model's and the plain), got {arms}")
    import experiments  # noqa: F401  (registers the teams, so that the names below resolve)

    for name in (*arms, *opponents):
        team_observation(name)  # an unknown team or a broken playbook fails here, not in a worker
    cost = bench_update(update_frames, 5)
    with_arm, without_arm = arms
    jobs = [(arm, opp) for opp in opponents for arm in arms]
    runs = _run_series(jobs, games, minutes, seed, keep_weights, workers, checkpoint)
    by = {(r["blue"], r["yellow"]): r for r in runs}
    per_opponent = {}
    for opp in opponents:
        w, wo = by[(with_arm, opp)], by[(without_arm, opp)]
        per_opponent[opp] = {
            "with_model": _record(w["scores"]),
            "without_model": _record(wo["scores"]),
            "paired": _paired(w["scores"], wo["scores"]),
            "model_seconds": w["model_seconds"],
            "scores": {"with_model": w["scores"], "without_model": wo["scores"]},
            "plays": {"with_model": w["plays"], "without_model": wo["plays"]},
            "model_predicates": _predicate_counts(w["model_predicates"]),
        }
    return {
        "benchmark": "opponent-model",
        "games": games,
        "minutes": minutes,
        "seed": seed,
        "arms": list(arms),
        "keep_weights": keep_weights,
        "update": cost,
        "opponents": per_opponent,
        "checks": _checks(cost["median_ms"], per_opponent),
    }


def _checks(update_median_ms: float, per_opponent: dict[str, Any]) -> list[dict[str, Any]]:
    from experiments.bench import check

    better = sum(r["paired"]["difference_mean"] > 0 for r in per_opponent.values())
    significant = sum(
        r["paired"]["difference_mean"] > 0 and r["paired"]["p_value"] < 0.05 for r in per_opponent.values()
    )
    n = len(per_opponent)
    return [
        check("OpponentModel.update, 5 opponents (median)", update_median_ms, "ms", "<= 0.2"),
        check("opponents where the model improves the goal difference", better, "opponents", f">= {n}"),
        check("opponents where it does so significantly (paired t, p < 0.05)", significant, "opponents", ">= 2"),
    ]


def _sum_plays(tables: list[list[dict[str, Any]] | None]) -> list[dict[str, Any]] | None:
    """Per-play statistics of several series added up (counts and seconds; the adapted weights of separate
    series do not add, so they are left out)."""
    if any(t is None for t in tables):
        return None
    total: dict[str, dict[str, Any]] = {}
    for table in tables:
        for row in table or []:
            into = total.setdefault(row["play"], {"play": row["play"]})
            for key, value in row.items():
                if key not in ("play", "weight", "success_rate") and isinstance(value, (int, float)):
                    into[key] = into.get(key, 0) + value
    return list(total.values())


def _same_commit(records: list[dict[str, Any]]) -> bool | None:
    """True when every record names the same clean commit, False when two name different ones (or one was
    made from a dirty tree), None when some record does not say (records written before provenance)."""
    marks = [(r.get("provenance") or {}).get("commit") for r in records]
    if any(m is None for m in marks):
        return None
    dirty = any((r.get("provenance") or {}).get("dirty") for r in records)
    return len(set(marks)) == 1 and not dirty


def pool_opponent_model(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Several ``bench opponent-model`` records of the same protocol on disjoint seeds, pooled into one: every
    statistic and check recomputed over all their games (each series still started with an empty model and,
    unless ``keep_weights``, fresh weights every game — so pooling two 50-game series is not the same as one
    100-game series, in which the model of the later games has seen more). Each part's ``provenance`` is kept in
    ``pooled_from``; ``same_commit`` says whether they all came from one clean commit (records of different
    commits pool only if the teams played the same — check that before trusting the pooled figure).

    Raises:
        ValueError: for fewer than two records, records that are not opponent-model benchmarks, that differ in
            arms, game length, weight carrying or opponents, or whose seeds overlap.
    """
    if len(records) < 2:
        raise ValueError(f"pooling needs at least two benchmark records, got {len(records)}")
    for i, r in enumerate(records):
        if not isinstance(r, dict) or r.get("benchmark") != "opponent-model" or "opponents" not in r:
            raise ValueError(
                f"record {i} is not an opponent-model benchmark record (ssl-soccer bench opponent-model --json)"
            )
    first = records[0]
    for key in ("arms", "minutes", "keep_weights"):
        values = [r.get(key) for r in records]
        if any(v != values[0] for v in values):
            raise ValueError(f"the records differ in {key!r} ({values}): only runs of the same protocol pool")
    names = [sorted(r["opponents"]) for r in records]
    if any(n != names[0] for n in names):
        raise ValueError(f"the records played different opponents ({names}): only runs of the same protocol pool")
    spans = sorted((int(r["seed"]), int(r["seed"]) + int(r["games"])) for r in records)
    for (a0, a1), (b0, b1) in zip(spans, spans[1:]):
        if b0 < a1:
            raise ValueError(
                f"the records' seeds overlap ({a0}..{a1 - 1} and {b0}..{b1 - 1}): pooled games must be distinct"
            )
    ordered = sorted(records, key=lambda r: int(r["seed"]))
    per_opponent = {}
    for opp in first["opponents"]:
        parts = [r["opponents"][opp] for r in ordered]
        w = [tuple(g) for p in parts for g in p["scores"]["with_model"]]
        wo = [tuple(g) for p in parts for g in p["scores"]["without_model"]]
        counts: dict[str, int] = {}
        for p in parts:
            for name, n in p.get("model_predicates", {}).items():
                counts[name] = counts.get(name, 0) + n
        per_opponent[opp] = {
            "with_model": _record(w),
            "without_model": _record(wo),
            "paired": _paired(w, wo),
            "model_seconds": [p["model_seconds"] for p in parts],
            "scores": {"with_model": [list(g) for g in w], "without_model": [list(g) for g in wo]},
            "plays": {arm: _sum_plays([p["plays"][arm] for p in parts]) for arm in ARMS},
            "model_predicates": dict(sorted(counts.items())),
            "per_series_paired": [p["paired"] for p in parts],
        }
    update = max(r["update"]["median_ms"] for r in records)
    return {
        "benchmark": "opponent-model",
        "pooled_from": [{"seed": r["seed"], "games": r["games"], "provenance": r.get("provenance")} for r in ordered],
        "same_commit": _same_commit(ordered),
        "games": sum(int(r["games"]) for r in records),
        "minutes": first["minutes"],
        "seed": ordered[0]["seed"],
        "arms": first["arms"],
        "keep_weights": first["keep_weights"],
        "update": {"median_ms": update, "per_series_median_ms": [r["update"]["median_ms"] for r in ordered]},
        "opponents": per_opponent,
        "checks": _checks(update, per_opponent),
    }


def arm_games(record: dict[str, Any], opponent: str | None = None, arm: str = "with_model") -> dict[str, Any]:
    """One arm's games against one opponent of a ``bench opponent-model`` record (plain or pooled), as a
    tournament summary's ``results`` (seed, score_blue, score_yellow), for
    :func:`~experiments.tournament.paired_comparison` — e.g. the model arm before and after a change of the
    model's plays, over the seeds both runs played.

    Args:
        record: The benchmark record.
        opponent: The opponent; may be omitted when the record played only one.
        arm: ``"with_model"`` (the ``playbook-model`` team) or ``"without_model"``.

    Raises:
        ValueError: for a record that is not an opponent-model benchmark, an unknown arm, or an opponent the
            record did not play (or none named when it played several).
    """
    if not isinstance(record, dict) or record.get("benchmark") != "opponent-model" or "opponents" not in record:
        raise ValueError("not an opponent-model benchmark record (ssl-soccer bench opponent-model --json)")
    if arm not in ARMS:
        raise ValueError(f"arm must be one of {ARMS}, got {arm!r}")
    played = sorted(record["opponents"])
    if opponent is None:
        if len(played) != 1:
            raise ValueError(f"the record played {played}: name the opponent to compare (--opponent)")
        opponent = played[0]
    if opponent not in record["opponents"]:
        raise ValueError(f"the record did not play {opponent!r}; it played {played}")
    parts = record.get("pooled_from") or [{"seed": record["seed"], "games": record["games"]}]
    seeds = [int(p["seed"]) + g for p in sorted(parts, key=lambda p: int(p["seed"])) for g in range(int(p["games"]))]
    scores = record["opponents"][opponent]["scores"][arm]
    if len(scores) != len(seeds):
        raise ValueError(f"the record has {len(scores)} games of {opponent!r} for {len(seeds)} seeds")
    return {
        "blue": record.get("arms", ["playbook-model", "playbook"])[ARMS.index(arm)],
        "yellow": opponent,
        "results": [{"seed": s, "score_blue": int(b), "score_yellow": int(y)} for s, (b, y) in zip(seeds, scores)],
    }
