"""Team scenarios: short full-team trials from sampled starts, a cheaper and less noisy measure of a team's
defense and attack than whole matches.

``defend``: the ball somewhere in blue's half; ``attack``: somewhere in yellow's. Both goalies start in their
goals, every other robot at a random spot at least 0.3 m from the ball and from each other, and the game runs
from FORCE_START for ``seconds`` or until the first goal. ``penalty`` / ``their_penalty``: the same start,
then the referee awards blue / yellow a penalty kick (:meth:`~sslenv.referee.Referee.award`: STOP, the
referee's penalty placement, PREPARE_PENALTY, NORMAL_START) and the game runs on from the kick. A trial's
outcome is −1 (blue conceded), +1 (blue scored) or 0. Each trial builds both teams afresh, so trials are
independent (a playbook team's adapted weights do not carry over) and trial ``k`` is the same start whatever
else is run.

Why: a 2-minute match against the ``scripted`` team has about 2.5 goals, and with its chaos the difference of
two versions of the playbook over 12 paired games resolves only ±1 goal per game. Rates are small, so mind
the sampling error: the scripted team playing itself concedes in 3, 8 and 7 of 60 defend trials on seeds
0–59, 60–119 and 120–179 (measured 2026-12-13) — 60 trials (about 2 CPU-minutes) give a rate to about ±7 %,
and only differences well beyond that mean anything.

Run: ``python -m experiments.team_scenarios defend --trials 60 --json`` (``--blue``, ``--yellow``,
``--seconds``, ``--seed``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["KINDS", "sample_start", "run_trial", "run_trials"]

KINDS = ("defend", "attack", "penalty", "their_penalty")

_SPACING = 0.3  # m between the ball and robots at the start


def sample_start(kind: str, seed: int, field: Any, n_robots: int) -> dict[str, Any]:
    """The reset options of trial ``seed`` (league frame: blue defends −x): robots, ball, FORCE_START.

    Raises:
        ValueError: for an unknown kind.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown team scenario {kind!r}; expected one of {KINDS}")
    rng = np.random.default_rng(10_000 + int(seed))
    hl, hw = field.half_length, field.half_width
    lo, hi = (-hl + 0.3, 0.0) if kind == "defend" else (0.0, hl - 0.3)  # (penalties: the referee places all)
    ball = (float(rng.uniform(lo, hi)), float(rng.uniform(-0.9 * hw, 0.9 * hw)))
    robots: dict[str, tuple[float, float, float]] = {
        "blue_0": (-hl + 0.15, 0.0, 0.0),
        "yellow_0": (hl - 0.15, 0.0, math.pi),
    }
    placed = [ball, (-hl + 0.15, 0.0), (hl - 0.15, 0.0)]
    for team in ("blue", "yellow"):
        for i in range(1, n_robots):
            x = y = 0.0
            for _ in range(500):
                x, y = rng.uniform(-hl + 0.35, hl - 0.35), rng.uniform(-hw + 0.15, hw - 0.15)
                if all(math.hypot(x - px, y - py) > _SPACING for px, py in placed):
                    break
            placed.append((x, y))
            robots[f"{team}_{i}"] = (float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
    return {"robots": robots, "ball": ball, "command": "FORCE_START"}


def run_trial(
    kind: str,
    seed: int,
    blue: str = "playbook",
    yellow: str = "scripted",
    seconds: float = 8.0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
) -> int:
    """One trial: −1 blue conceded, +1 blue scored, 0 neither within ``seconds``.

    Raises:
        ValueError: for an unknown kind or team, or a non-positive length.
    """
    import experiments  # noqa: F401  (registers the teams of the layers above sslenv)
    from sslenv.policies.base import TeamContext, make_team, team_observation
    from sslenv.soccer.env import SSLSoccerEnv
    from sslenv.types import Team

    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"seconds must be > 0, got {seconds!r}")
    env = SSLSoccerEnv(
        field=field,
        realism=realism,
        half_duration_s=max(60.0, seconds + 1.0),
        observe={"blue": team_observation(blue), "yellow": team_observation(yellow)},
    )
    try:
        teams = {
            Team.BLUE: make_team(blue, TeamContext.from_env(env, Team.BLUE)),
            Team.YELLOW: make_team(yellow, TeamContext.from_env(env, Team.YELLOW)),
        }
        agents = {t: [a for a in env.possible_agents if a.startswith(t.value + "_")] for t in Team}
        options = sample_start(kind, seed, env.field, len(agents[Team.BLUE]))
        obs, _ = env.reset(seed=seed, options=options)
        if kind in ("penalty", "their_penalty"):
            env.match.referee.award(env.match.world, "penalty", Team.BLUE if kind == "penalty" else Team.YELLOW)
        teams[Team.BLUE].reset(seed + 1)
        teams[Team.YELLOW].reset(seed + 2)
        for _ in range(int(round(seconds / env.physics_config.dt))):
            actions: dict[str, np.ndarray] = {}
            for team, policy in teams.items():
                actions.update(policy.act({a: obs[a] for a in agents[team] if a in obs}))
            obs, _, _, _, infos = env.step({a: actions[a] for a in env.agents if a in actions})
            events = next(iter(infos.values()), {}).get("events", ())
            if "goal_yellow" in events:
                return -1
            if "goal_blue" in events:
                return 1
            if not env.agents:
                break
        return 0
    finally:
        env.close()


def run_trials(
    kind: str,
    trials: int = 60,
    seed: int = 0,
    blue: str = "playbook",
    yellow: str = "scripted",
    seconds: float = 8.0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
) -> dict[str, Any]:
    """``trials`` trials from seed ``seed`` on: counts, rates with Wilson 95 % intervals, and the outcomes."""
    from experiments.tournament import wilson_interval

    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be a positive int, got {trials!r}")
    outcomes = [run_trial(kind, seed + k, blue, yellow, seconds, field, realism) for k in range(trials)]
    against, scored = outcomes.count(-1), outcomes.count(1)
    return {
        "kind": kind,
        "blue": blue,
        "yellow": yellow,
        "trials": trials,
        "seconds": seconds,
        "seed": seed,
        "conceded": against,
        "scored": scored,
        "conceded_rate": against / trials,
        "conceded_wilson95": list(wilson_interval(against, trials)),
        "scored_rate": scored / trials,
        "scored_wilson95": list(wilson_interval(scored, trials)),
        "outcomes": outcomes,
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m experiments.team_scenarios", description=__doc__.split("\n")[0])
    parser.add_argument("kind", choices=KINDS)
    parser.add_argument("--trials", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seconds", type=float, default=8.0)
    parser.add_argument("--blue", default="playbook")
    parser.add_argument("--yellow", default="scripted")
    parser.add_argument("--json", action="store_true", help="print the whole record as JSON")
    args = parser.parse_args(argv)
    try:
        r = run_trials(args.kind, args.trials, args.seed, args.blue, args.yellow, args.seconds)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(r))
    else:
        lo, hi = r["conceded_wilson95"]
        slo, shi = r["scored_wilson95"]
        print(
            f"{r['kind']}: {r['blue']} vs {r['yellow']}, {r['trials']} trials of {r['seconds']:g} s: conceded "
            f"{r['conceded']} ({r['conceded_rate']:.2f}, 95 % {lo:.2f}-{hi:.2f}), scored {r['scored']} "
            f"({r['scored_rate']:.2f}, 95 % {slo:.2f}-{shi:.2f})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
