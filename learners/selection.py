"""Learned play selection (kind ``c``): a contextual bandit over the applicable plays, a drop-in alternative to
the paper's multiplicative weights (:class:`~playbook_agent.plays.selector.PlaySelector`).

:class:`BanditSelector` keeps the selector's interface and its credit rules (SPEC §14: who is responsible for
a goal or a free kick, the 1 s minimum run) and changes only the choice: each play has a ridge-regression model
of its reward from world features (:func:`world_features`: ball position, possession, ball speed, opponents in
our half, score), and the choice among the applicable plays is LinUCB (the largest upper confidence bound,
``θ·x + α √(xᵀ A⁻¹ x)``) or Thompson sampling (the largest draw of ``θ ~ N(θ̂, v² A⁻¹)``).

Rewards of outcomes: success +1, failure −1, completed +0.3, aborted −0.3 (a timeout is not credited, as for
the weights). ``weights`` reports, for each play, ``exp`` of its expected reward at the mean context seen —
positive numbers for the per-play statistics, not used for the choice.

Injected into a team (no change to ``playbook_agent``)::

    team = PlaybookTeam(context)
    team.selector = BanditSelector.for_team(team, method="linucb", alpha=0.5, seed=0)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from playbook_agent.plays.selector import OUTCOMES, PlaySelector, SelectorConfig, WeightChange, read_saved_entry
from sslenv.policies.base import TeamContext

__all__ = ["BanditSelector", "FEATURES", "REWARDS", "bandit_team", "world_features"]

FEATURES = (
    "bias",
    "ball_x",
    "ball_abs_y",
    "possession_ours",
    "possession_theirs",
    "ball_speed",
    "opponents_in_our_half",
    "score_difference",
)
"""Names of :func:`world_features` (all scaled to about [−1, 1])."""

REWARDS = {"success": 1.0, "failure": -1.0, "completed": 0.3, "aborted": -0.3}
"""Reward of each credited outcome."""


def world_features(team: Any) -> np.ndarray:
    """The context of a play choice from a PlaybookTeam's current frame (``team.ctx``; zeros but the bias when
    there is none): ball x / half length, |ball y| / half width, possession ours / theirs, ball speed / 2 m/s
    (≤ 1), share of opponents in our half, score difference / 3 (clipped)."""
    x = np.zeros(len(FEATURES))
    x[0] = 1.0
    ctx = getattr(team, "ctx", None)
    if ctx is None:
        return x
    f = ctx.field
    b = ctx.world.ball
    x[1] = max(-1.0, min(1.0, b.x / f.half_length))
    x[2] = min(1.0, abs(b.y) / f.half_width)
    x[3] = 1.0 if ctx.possession == "ours" else 0.0
    x[4] = 1.0 if ctx.possession == "theirs" else 0.0
    x[5] = min(1.0, math.hypot(b.vx, b.vy) / 2.0)
    theirs = [r for r in ctx.world.theirs if getattr(r, "visible", True)]
    x[6] = sum(r.x < 0 for r in theirs) / len(theirs) if theirs else 0.0
    score = getattr(team, "_score", None)
    if score is not None:
        x[7] = max(-1.0, min(1.0, (score[0] - score[1]) / 3.0))
    return x


class BanditSelector(PlaySelector):
    """Contextual-bandit play choice with the selector's interface (see the module docstring).

    Args:
        weights: Initial weight of every play (only the names are used, and ``weights`` for reporting).
        team: The team whose frame gives the features (``team.ctx``); None: bias only (a plain bandit).
        method: ``"linucb"`` or ``"thompson"``.
        alpha: LinUCB's exploration width (or Thompson's scale ``v``).
        ridge: Ridge prior (``A = ridge · I`` at the start).
        config: Credit rules (the weight factors are not used).
        seed: Seed of ties and Thompson draws.
        timeout_reward: If a number, a play that times out is credited with it (default: not credited, as
            for the weights).
    """

    def __init__(
        self,
        weights: Mapping[str, float],
        team: Any = None,
        method: str = "linucb",
        alpha: float = 0.5,
        ridge: float = 1.0,
        config: SelectorConfig | None = None,
        seed: int | None = None,
        timeout_reward: float | None = None,
    ) -> None:
        super().__init__(weights, config, seed)
        if method not in ("linucb", "thompson"):
            raise ValueError(f"method must be 'linucb' or 'thompson', got {method!r}")
        if not (math.isfinite(alpha) and alpha >= 0):
            raise ValueError(f"alpha must be a finite number >= 0, got {alpha!r}")
        if not (math.isfinite(ridge) and ridge > 0):
            raise ValueError(f"ridge must be > 0, got {ridge!r}")
        self.team = team
        self.method = method
        self.alpha = float(alpha)
        self.ridge = float(ridge)
        self.timeout_reward = timeout_reward
        d = len(FEATURES)
        self.A = {k: np.eye(d) * self.ridge for k in self.initial}
        self.b = {k: np.zeros(d) for k in self.initial}
        self.last_context: dict[str, np.ndarray] = {}
        self._x_sum = np.zeros(d)
        self._x_n = 0
        self.updates = 0

    @classmethod
    def for_team(cls, team: Any, **kwargs: Any) -> BanditSelector:
        """A selector over ``team``'s plays reading ``team``'s frames (to assign as ``team.selector``)."""
        return cls(team.selector.initial, team=team, **kwargs)

    # ---------------------------------------------------------------------------------------------- choice

    def features(self) -> np.ndarray:
        """The current context."""
        return world_features(self.team)

    def _theta(self, play: str) -> tuple[np.ndarray, np.ndarray]:
        a_inv = np.linalg.inv(self.A[play])
        return a_inv @ self.b[play], a_inv

    def scores(self, names: Iterable[str], x: np.ndarray) -> dict[str, float]:
        """Each play's choice score at context ``x`` (UCB, or a Thompson draw)."""
        out = {}
        for n in names:
            theta, a_inv = self._theta(n)
            if self.method == "linucb":
                out[n] = float(theta @ x + self.alpha * math.sqrt(max(float(x @ a_inv @ x), 0.0)))
            else:
                cov = (self.alpha**2) * a_inv
                draw = self.rng.multivariate_normal(theta, (cov + cov.T) / 2.0)
                out[n] = float(draw @ x)
        return out

    def select(self, applicable: Iterable[str], now: float) -> str | None:
        """The applicable play with the best score at the current context; marks it running."""
        names = list(applicable)
        unknown = [n for n in names if n not in self.weights]
        if unknown:
            raise ValueError(f"unknown play(s) {unknown}; the selector knows {sorted(self.weights)}")
        if not names:
            return None
        x = self.features()
        self._x_sum += x
        self._x_n += 1
        if len(names) == 1:
            choice = names[0]
        else:
            s = self.scores(names, x)
            top = max(s.values())
            best = [n for n in names if s[n] >= top - 1e-12]
            choice = best[int(self.rng.integers(len(best)))] if len(best) > 1 else best[0]
        self.last_context[choice] = x
        self.start(choice, now)
        return choice

    def end(self, now: float, outcome: str | None = None) -> None:
        """The running play ends; credited with its outcome (or ``timeout_reward`` for none)."""
        if self.running is not None and outcome is None and self.timeout_reward is not None:
            ran = now - self.running.started
            if ran >= self.config.min_run_s:
                self._update(self.running.play, float(self.timeout_reward), now, "timeout")
        super().end(now, outcome)

    # ---------------------------------------------------------------------------------------------- credit

    def credit(self, play: str, outcome: str, now: float, ran_s: float) -> None:
        """Update ``play``'s reward model with ``outcome`` at the context it was chosen in (if it ran long
        enough)."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
        if play not in self.weights:
            raise ValueError(f"unknown play {play!r}")
        if ran_s < self.config.min_run_s:
            return
        self.counts[play][outcome] += 1
        self._update(play, REWARDS[outcome], now, outcome)

    def _update(self, play: str, reward: float, now: float, outcome: str) -> None:
        x = self.last_context.get(play)
        if x is None:
            x = self.features()
        self.A[play] += np.outer(x, x)
        self.b[play] += reward * x
        self.updates += 1
        self._refresh_weights()
        self.history.append(WeightChange(now, play, outcome, self.weights[play]))

    def _refresh_weights(self) -> None:
        mean_x = self._x_sum / self._x_n if self._x_n else np.eye(len(FEATURES))[0]
        for k in self.weights:
            theta, _ = self._theta(k)
            self.weights[k] = float(math.exp(max(-5.0, min(5.0, float(theta @ mean_x)))))

    # ---------------------------------------------------------------------------------------------- storage

    def to_dict(self, opponent: str = "default") -> dict[str, Any]:
        """The models (A, b per play), counts and history as a JSON-ready dict."""
        d = super().to_dict(opponent)
        d.update(
            method=self.method,
            alpha=self.alpha,
            ridge=self.ridge,
            features=list(FEATURES),
            A={k: v.tolist() for k, v in self.A.items()},
            b={k: v.tolist() for k, v in self.b.items()},
            context_sum=self._x_sum.tolist(),
            context_n=self._x_n,
        )
        return d

    def load(self, path: str | Path, opponent: str = "default") -> bool:
        """Take the saved models for ``opponent`` (plays unknown here ignored). False when the file has none.

        Raises:
            ValueError: for a file that is not a selector file, or one with other features.
        """
        entry = read_saved_entry(path, opponent, "selector file", single_as_default=True)
        if entry is None:
            return False
        if entry.get("features") != list(FEATURES) or "A" not in entry:
            raise ValueError(
                f"{path}: entry {opponent!r} is not a bandit selector with features {list(FEATURES)} "
                f"(got {entry.get('features')!r}); train one with kind 'c'"
            )
        for k, a in entry["A"].items():
            if k in self.A:
                self.A[k] = np.array(a, dtype=float)
                self.b[k] = np.array(entry["b"][k], dtype=float)
        self._x_sum = np.array(entry.get("context_sum", self._x_sum), dtype=float)
        self._x_n = int(entry.get("context_n", 0))
        self._refresh_weights()
        return True


def bandit_team(
    context: TeamContext,
    state: str | Path | None = None,
    opponent: str = "default",
    method: str = "linucb",
    alpha: float = 0.5,
    seed: int = 0,
    **kwargs: Any,
) -> Any:
    """A :class:`~playbook_agent.team.PlaybookTeam` with a :class:`BanditSelector` (loaded from ``state`` if
    given). ``observation = "frames"`` like the playbook."""
    from playbook_agent.team import PlaybookTeam

    team = PlaybookTeam(context, seed=seed, **kwargs)
    team.selector = BanditSelector.for_team(team, method=method, alpha=alpha, seed=seed)
    if state is not None:
        if not Path(state).is_file():
            raise FileNotFoundError(f"selector state {str(state)!r} not found; expected a selector.json from kind 'c'")
        if not team.selector.load(state, opponent):
            raise ValueError(f"{state}: no selector state for opponent {opponent!r}")
    return team


bandit_team.observation = "frames"  # type: ignore[attr-defined]


def bandit_factory(**kwargs: Any) -> functools.partial:
    """A picklable factory of :func:`bandit_team` with ``kwargs``."""
    return functools.partial(bandit_team, **kwargs)
