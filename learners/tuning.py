"""Learned tactic and play parameters (kind ``b``): the playbook executes, a learner sets a small parameter
vector, compared with the hand-set defaults.

:class:`TunedPlaybookTeam` is :class:`~playbook_agent.team.PlaybookTeam` whose tactics take their parameters
from a :class:`TacticParams` mapping (no change to the playbook files or to ``playbook_agent``): at every play
run it asks its ``params`` — a fixed mapping, or a callable ``params(team) -> mapping`` for a learner that
chooses per play run from the situation — and builds that run's executor and tactics with them.

=========================  ============  =======  ============================================================
parameter                  range         default  effect
=========================  ============  =======  ============================================================
``shot_aim_offset``        −0.8 … 0.8    0        aim a shot off the open interval's centre toward the post
                                                  farther from the ball (+) or nearer (−), as a fraction of
                                                  the interval's half width
``shot_tolerance_scale``   0.5 … 2       1        scales the aim tolerance a shot kicks within
``block_offset``           −0.1 … 0.3    0        m added to ``block``'s dmin and dmax (+: farther from our goal)
``mark_distance``          0.18 … 0.5    0.27     m that ``mark`` and ``screen`` stand from their opponent
``opportunism_s``          0.1 … 1.2     0.5      a robot this close in time to the ball shoots/clears (s)
``open_shot_deg``          1 … 12        4        open angle an opportunistic shot needs (degrees)
``goalie_min_x``           0.09 … 0.25   0.12     how far in front of the goal line the goalie stands (m)
=========================  ============  =======  ============================================================

:func:`cem` is the learner: the cross-entropy method over the normalised vector, every candidate of a
generation evaluated on the same seeded games (common random numbers) by goal difference, serially or as Ray
tasks (:func:`learners.ray_eval.run_games`).
"""

from __future__ import annotations

import csv
import functools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from learners.games import GameJob
from playbook_agent.plays.executor import PlayExecutor
from playbook_agent.tactics.ball import _NO_SHOT_WIDTH, Shoot
from playbook_agent.tactics.defense import DEFAULT_CONFIG, Block, _DefenseTactic
from playbook_agent.team import PlaybookTeam
from playbook_agent.world import RobotState
from sslenv.policies.base import TeamContext

__all__ = [
    "PARAM_SPACE",
    "ParamSpec",
    "TacticParams",
    "TunedExecutor",
    "TunedPlaybookTeam",
    "TunedShoot",
    "cem",
    "default_params",
    "tuned_team",
]


@dataclass(frozen=True)
class ParamSpec:
    """One tunable parameter: its name, range, hand-set default and one line of doc."""

    name: str
    low: float
    high: float
    default: float
    doc: str = ""


PARAM_SPACE: tuple[ParamSpec, ...] = (
    ParamSpec("shot_aim_offset", -0.8, 0.8, 0.0, "shot aim off the open interval's centre, + toward the far post"),
    ParamSpec("shot_tolerance_scale", 0.5, 2.0, 1.0, "scale of a shot's aim tolerance"),
    ParamSpec("block_offset", -0.1, 0.3, 0.0, "m added to block's dmin and dmax"),
    ParamSpec("mark_distance", 0.18, 0.5, DEFAULT_CONFIG.mark_distance, "m from a marked opponent"),
    ParamSpec("opportunism_s", 0.1, 1.2, 0.5, "s to the ball within which a robot takes an open shot or a clear"),
    ParamSpec("open_shot_deg", 1.0, 12.0, 4.0, "degrees of open angle an opportunistic shot needs"),
    ParamSpec("goalie_min_x", 0.09, 0.25, DEFAULT_CONFIG.goalie_min_x, "m, the goalie in front of the goal line"),
)
_BY_NAME = {p.name: p for p in PARAM_SPACE}

TacticParams = dict[str, float]


def default_params() -> TacticParams:
    """The hand-set defaults (what the playbook does without a learner)."""
    return {p.name: p.default for p in PARAM_SPACE}


def check_params(params: Mapping[str, float]) -> TacticParams:
    """Defaults filled in, values checked against :data:`PARAM_SPACE`.

    Raises:
        ValueError: for unknown names, non-finite values or values outside a range.
    """
    unknown = set(params) - set(_BY_NAME)
    if unknown:
        raise ValueError(f"unknown tactic parameter(s) {sorted(unknown)}; expected some of {sorted(_BY_NAME)}")
    out = default_params()
    for k, v in params.items():
        spec = _BY_NAME[k]
        v = float(v)
        if not math.isfinite(v) or not spec.low - 1e-9 <= v <= spec.high + 1e-9:
            raise ValueError(f"tactic parameter {k!r} must be in [{spec.low}, {spec.high}], got {v!r}")
        out[k] = v
    return out


def to_unit(params: Mapping[str, float]) -> np.ndarray:
    """Parameters → the normalised vector in [0, 1]^d (the CEM's space)."""
    p = check_params(params)
    return np.array([(p[s.name] - s.low) / (s.high - s.low) for s in PARAM_SPACE])


def from_unit(u: Sequence[float]) -> TacticParams:
    """The normalised vector (clipped to [0, 1]) → parameters."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return {s.name: float(s.low + x * (s.high - s.low)) for s, x in zip(PARAM_SPACE, u)}


class TunedShoot(Shoot):
    """``shoot`` with its aim moved inside the open interval and its tolerance scaled (see the module table)."""

    offset: float = 0.0
    tolerance_scale: float = 1.0

    def aim_point(self, ctx: Any, me: RobotState) -> tuple[tuple[float, float], float]:
        """The parent's aim, shifted by ``offset`` of the half width toward the far post; tolerance scaled."""
        target, tol = super().aim_point(ctx, me)
        aim = self.aim
        if self.mode != "A" or aim is None or aim.width < _NO_SHOT_WIDTH or target != aim.target:
            return target, tol
        b = ctx.world.ball
        far = -1.0 if b.y > 0 else 1.0  # increasing angle turns toward +y
        half = 0.5 * aim.width
        angle = aim.angle + far * self.offset * half
        gx = ctx.field.half_length
        if gx - b.x > 1e-3 and abs(math.cos(angle)) > 1e-3:
            target = (gx, b.y + math.tan(angle) * (gx - b.x))
        room = max(0.02, (1.0 - abs(self.offset)) * half)
        return target, max(0.02, min(tol * self.tolerance_scale, room, 0.2))


def _tune_tactic(tactic: Any, params: TacticParams) -> Any:
    if isinstance(tactic, Block):
        off = params["block_offset"]
        tactic.dmin = max(0.0, tactic.dmin + off)
        tactic.dmax = max(tactic.dmin, tactic.dmax + off)
    if isinstance(tactic, _DefenseTactic):
        tactic.config = replace(
            tactic.config, mark_distance=params["mark_distance"], goalie_min_x=params["goalie_min_x"]
        )
    return tactic


def _shoot_like(tactic: Shoot, params: TacticParams) -> TunedShoot:
    tuned = TunedShoot.__new__(TunedShoot)  # the same fresh tactic (not ticked yet), as the tuned class
    tuned.__dict__.update(tactic.__dict__)
    tuned.offset = params["shot_aim_offset"]
    tuned.tolerance_scale = params["shot_tolerance_scale"]
    return tuned


class TunedExecutor(PlayExecutor):
    """A play executor whose new tactics (role steps and opportunistic shots) take the run's parameters."""

    params: TacticParams

    @classmethod
    def create(cls, play: Any, field: Any, config: Any, params: TacticParams) -> TunedExecutor:
        """An executor of ``play`` with ``params``."""
        ex = cls(play, field, config)
        ex.params = params
        return ex

    def _tactic_for(self, rs: Any) -> Any:
        before = rs.tactic
        tactic = super()._tactic_for(rs)
        if tactic is not before:
            if type(tactic) is Shoot:
                tactic = rs.tactic = _shoot_like(tactic, self.params)
            _tune_tactic(tactic, self.params)
        return tactic

    def _opportunism(self, ctx: Any, robots: list[int], active: int | None) -> int | None:
        before = self.opportunist
        out = super()._opportunism(ctx, robots, active)
        op = self.opportunist
        if op is not None and op is not before and type(op.tactic) is Shoot:
            op.tactic = _shoot_like(op.tactic, self.params)
        return out


ParamSource = Mapping[str, float] | Callable[["TunedPlaybookTeam"], Mapping[str, float]]


class TunedPlaybookTeam(PlaybookTeam):
    """The playbook team with learned tactic parameters (see the module docstring).

    Args:
        context: The team's context.
        params: A parameter mapping (missing names: defaults), or a callable ``params(team)`` asked at every
            play run (it may look at ``team.ctx`` and ``team.game``).
        **kwargs: :class:`PlaybookTeam` arguments.
    """

    def __init__(self, context: TeamContext, params: ParamSource | None = None, **kwargs: Any) -> None:
        self.param_source: ParamSource = {} if params is None else params
        self.current_params = check_params({} if callable(self.param_source) else self.param_source)
        super().__init__(context, **kwargs)
        self._tune_goalie()

    def _tune_goalie(self) -> None:
        _tune_tactic(self.goalie, self.current_params)

    def reset(self, seed: int | None = None) -> None:
        """As :meth:`PlaybookTeam.reset`, with the goalie tuned."""
        super().reset(seed)
        self._tune_goalie()

    def _choose_play(self, ctx: Any, game: Any, names: list[str]) -> None:
        source = self.param_source
        self.current_params = check_params(source(self) if callable(source) else source)
        super()._choose_play(ctx, game, names)
        ex = self.executor
        if ex is not None and not isinstance(ex, TunedExecutor):
            p = self.current_params
            config = replace(
                self.executor_config, opportunism_s=p["opportunism_s"], open_shot_rad=math.radians(p["open_shot_deg"])
            )
            self.executor = TunedExecutor.create(ex.play, ctx.field, config, p)
        self._tune_goalie()


def tuned_team(params: Mapping[str, float]) -> functools.partial:
    """A picklable team factory of :class:`TunedPlaybookTeam` with fixed ``params`` (for games and Ray tasks)."""
    return functools.partial(TunedPlaybookTeam, params=dict(check_params(params)))


# --------------------------------------------------------------------------------------------- the learner


def _evaluate(
    candidates: Sequence[TacticParams],
    opponent: str,
    seeds: Sequence[int],
    seconds: float,
    field: str,
    realism: str,
    address: str | None,
    setup: Callable[[], Any] | None,
    progress: bool,
) -> list[list[dict[str, Any]]]:
    from learners.ray_eval import run_games

    jobs = [
        GameJob(tuned_team(c), opponent, seconds, int(s), field, realism, tag=(k, int(s)))
        for k, c in enumerate(candidates)
        for s in seeds
    ]
    results = run_games(jobs, address=address, setup=setup, progress=progress)
    out: list[list[dict[str, Any]]] = [[] for _ in candidates]
    for r in results:
        out[r["tag"][0]].append(r)
    return out


def _score(games: Sequence[dict[str, Any]]) -> float:
    """Mean goal difference, with goals for as a small tie-break (goals)."""
    if not games:
        return -math.inf
    return float(np.mean([g["goal_difference"] + 0.01 * g["score_blue"] for g in games]))


def cem(
    opponent: str,
    generations: int,
    population: int = 8,
    games_per_candidate: int = 2,
    elite_fraction: float = 0.25,
    seconds: float = 60.0,
    seed: int = 0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    init_std: float = 0.25,
    min_std: float = 0.05,
    smoothing: float = 0.7,
    address: str | None = None,
    setup: Callable[[], Any] | None = None,
    log_csv: str | Path | None = None,
    checkpoint: Callable[[int, TacticParams], Any] | None = None,
    checkpoint_every: int = 0,
    progress: bool = False,
) -> dict[str, Any]:
    """The cross-entropy method over :data:`PARAM_SPACE` against ``opponent`` (module docstring).

    The sampling distribution starts at the defaults (normalised space, std ``init_std``); each generation's
    candidates play the same ``games_per_candidate`` seeded games (new seeds every generation; the defaults
    are candidate 0 of the first generation), the elite refits mean and std (mixed ``smoothing`` : 1 − smoothing
    with the old ones, std floored at ``min_std``).

    Returns:
        ``{"params": the final mean, "best": the best candidate seen (by its games), "history": per generation}``.
    """
    if generations < 1:
        raise ValueError(f"generations must be >= 1, got {generations}")
    rng = np.random.default_rng(seed)
    d = len(PARAM_SPACE)
    mean = to_unit(default_params())
    std = np.full(d, init_std)
    n_elite = max(1, int(round(elite_fraction * population)))
    history: list[dict[str, Any]] = []
    best: tuple[float, TacticParams] = (-math.inf, default_params())
    writer = None
    handle = None
    if log_csv is not None:
        handle = open(log_csv, "w", newline="")  # noqa: SIM115  (closed below)
        writer = csv.writer(handle)
        writer.writerow(["generation", "score_mean", "score_best", "score_elite", *[s.name for s in PARAM_SPACE]])
    try:
        for g in range(generations):
            units = [np.clip(mean + std * rng.standard_normal(d), 0.0, 1.0) for _ in range(population)]
            if g == 0:
                units[0] = mean.copy()
            candidates = [from_unit(u) for u in units]
            seeds = [seed + 1000 * (g + 1) + k for k in range(games_per_candidate)]
            games = _evaluate(candidates, opponent, seeds, seconds, field, realism, address, setup, progress)
            scores = np.array([_score(x) for x in games])
            order = np.argsort(-scores, kind="stable")
            elite = np.array([units[i] for i in order[:n_elite]])
            mean = smoothing * elite.mean(axis=0) + (1 - smoothing) * mean
            std = np.maximum(smoothing * elite.std(axis=0) + (1 - smoothing) * std, min_std)
            if scores[order[0]] > best[0]:
                best = (float(scores[order[0]]), candidates[int(order[0])])
            row = {
                "generation": g,
                "score_mean": float(scores.mean()),
                "score_best": float(scores[order[0]]),
                "score_elite": float(scores[order[:n_elite]].mean()),
                "mean_params": from_unit(mean),
            }
            history.append(row)
            if writer is not None and handle is not None:
                writer.writerow([g, row["score_mean"], row["score_best"], row["score_elite"],
                                 *row["mean_params"].values()])  # fmt: skip
                handle.flush()
            if checkpoint is not None and checkpoint_every and (g + 1) % checkpoint_every == 0:
                checkpoint(g + 1, from_unit(mean))
    finally:
        if handle is not None:
            handle.close()
    return {"params": from_unit(mean), "best": best[1], "best_score": best[0], "history": history}


def save_params(params: Mapping[str, float], path: str | Path, **extra: Any) -> Path:
    """Write parameters (and ``extra`` fields) as JSON."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"params": dict(params), **extra}, indent=2, default=str))
    return path


def load_params(path: str | Path) -> TacticParams:
    """Parameters saved by :func:`save_params` (checked).

    Raises:
        FileNotFoundError: for a missing file. ValueError: for a file without valid parameters.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"tactic parameters {str(path)!r} not found; expected a params.json from kind 'b'")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not a parameters file ({error})") from None
    if not isinstance(data, dict) or not isinstance(data.get("params"), dict):
        raise ValueError(f"{path}: expected {{'params': {{name: value}}}}")
    return check_params(data["params"])
