"""The adaptive play selector (paper §3.2, SPEC §14).

Among the plays whose applicability holds, one is picked at random in proportion to its weight (a single
applicable play is picked outright; none applicable → the caller's safe default). Weights adapt from outcomes
multiplicatively: ``w = w0 · 4^(successes − failures) · (4/3)^(completed − aborted)`` by default, floored so
that no play dies forever. Credit follows SPEC §14:

* a play is credited only if it ran at least ``min_run_s`` (1 s);
* a goal or a penalty for us is a *success* of the responsible play, one against us a *failure*; the
  responsible play is the running one if it has run more than ``responsible_run_s`` (2 s), else the previous
  one if it ended less than ``previous_window_s`` (4 s) before;
* a free kick for us is *completed*, one against us *aborted*, with the same responsibility rule;
* the play's own DONE outcome (success / failure / completed / aborted) credits it when it ends.

Weights are saved and loaded as JSON per opponent, and every change is logged (``history``) for plots.

Example:
    >>> sel = PlaySelector({"a": 1.0, "b": 1.0}, seed=0)
    >>> sel.select(["a", "b"], now=0.0) in ("a", "b")
    True
    >>> sel.credit("a", "success", now=5.0, ran_s=5.0)
    >>> round(sel.weights["a"], 3)
    4.0
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["OUTCOMES", "PlaySelector", "SelectorConfig", "WeightChange"]

OUTCOMES = ("success", "failure", "completed", "aborted")


@dataclass(frozen=True)
class SelectorConfig:
    """Parameters of the weight rule and the credit rules.

    Attributes:
        success_factor: Weight factor per success (its inverse per failure).
        completed_factor: Weight factor per completed (its inverse per aborted).
        floor: Smallest weight, as a fraction of the play's initial weight.
        ceiling: Largest weight, as a multiple of the initial weight (keeps one play from owning the game).
        min_run_s: A play that ran less than this is not credited.
        responsible_run_s: The running play is responsible for an event once it has run this long.
        previous_window_s: Otherwise the previous play is, if it ended within this window.
    """

    success_factor: float = 4.0
    completed_factor: float = 4.0 / 3.0
    floor: float = 0.01
    ceiling: float = 1000.0
    min_run_s: float = 1.0
    responsible_run_s: float = 2.0
    previous_window_s: float = 4.0

    def __post_init__(self) -> None:
        for name in ("success_factor", "completed_factor"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 1.0):
                raise ValueError(f"{name} must be a finite factor >= 1, got {v!r}")
        if not (0 < self.floor <= 1):
            raise ValueError(f"floor must be in (0, 1], got {self.floor!r}")
        if not self.ceiling >= 1:
            raise ValueError(f"ceiling must be >= 1, got {self.ceiling!r}")
        for name in ("min_run_s", "responsible_run_s", "previous_window_s"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 s, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class WeightChange:
    """One logged weight change."""

    time: float
    play: str
    outcome: str
    weight: float


@dataclass
class _Running:
    play: str
    started: float


class PlaySelector:
    """Weighted random play choice with multiplicative adaptation (see the module docstring).

    Args:
        weights: Initial weight of every play by name (> 0).
        config: Parameters.
        seed: Seed of the choice.
    """

    def __init__(self, weights: Mapping[str, float], config: SelectorConfig | None = None, seed: int | None = None):
        if not weights:
            raise ValueError("a play selector needs at least one play")
        for name, w in weights.items():
            if not (isinstance(w, (int, float)) and math.isfinite(w) and w > 0):
                raise ValueError(f"play {name!r}: weight must be a finite number > 0, got {w!r}")
        self.config = config if config is not None else SelectorConfig()
        self.initial = {k: float(v) for k, v in weights.items()}
        self.weights = dict(self.initial)
        self.counts = {k: dict.fromkeys(OUTCOMES, 0) for k in self.initial}
        self.history: list[WeightChange] = []
        self.rng = np.random.default_rng(seed)
        self.running: _Running | None = None
        self.previous: tuple[str, float, float] | None = None  # play, started, ended

    def restart(self, weights: Mapping[str, float] | None = None, seed: int | None = None) -> None:
        """Start over: every weight back to ``weights`` (default: the initial ones), no running or previous
        play, and the choice reseeded with ``seed`` when given. Counts and history are kept."""
        start = self.initial if weights is None else weights
        self.weights = {k: float(start.get(k, self.initial[k])) for k in self.initial}
        self.running = None
        self.previous = None
        if seed is not None:
            self.rng = np.random.default_rng(seed)

    # ---------------------------------------------------------------------------------------------- choice

    def select(self, applicable: Iterable[str], now: float) -> str | None:
        """Pick among the applicable plays by weight and mark it running; None when none applies."""
        names = [n for n in applicable]
        unknown = [n for n in names if n not in self.weights]
        if unknown:
            raise ValueError(f"unknown play(s) {unknown}; the selector knows {sorted(self.weights)}")
        if not names:
            return None
        if len(names) == 1:
            choice = names[0]
        else:
            w = np.array([self.weights[n] for n in names])
            choice = names[int(self.rng.choice(len(names), p=w / w.sum()))]
        self.start(choice, now)
        return choice

    def start(self, play: str, now: float) -> None:
        """Mark ``play`` as running from ``now`` (the previous running play ends, uncredited)."""
        if self.running is not None:
            self.previous = (self.running.play, self.running.started, now)
        self.running = _Running(play, now)

    def end(self, now: float, outcome: str | None = None) -> None:
        """The running play ends at ``now``; credit it with its DONE ``outcome`` if given."""
        if self.running is None:
            return
        play, started = self.running.play, self.running.started
        if outcome is not None:
            self.credit(play, outcome, now, now - started)
        self.previous = (play, started, now)
        self.running = None

    # ---------------------------------------------------------------------------------------------- credit

    def credit(self, play: str, outcome: str, now: float, ran_s: float) -> None:
        """Apply ``outcome`` to ``play``'s weight if it ran long enough."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
        if play not in self.weights:
            raise ValueError(f"unknown play {play!r}")
        if ran_s < self.config.min_run_s:
            return
        cfg = self.config
        self.counts[play][outcome] += 1
        factor = {
            "success": cfg.success_factor,
            "failure": 1.0 / cfg.success_factor,
            "completed": cfg.completed_factor,
            "aborted": 1.0 / cfg.completed_factor,
        }[outcome]
        w0 = self.initial[play]
        self.weights[play] = min(max(self.weights[play] * factor, w0 * cfg.floor), w0 * cfg.ceiling)
        self.history.append(WeightChange(now, play, outcome, self.weights[play]))

    def responsible(self, now: float) -> tuple[str, float] | None:
        """The play an event at ``now`` is credited to, with how long it ran (SPEC §14), or None."""
        cfg = self.config
        if self.running is not None and now - self.running.started > cfg.responsible_run_s:
            return self.running.play, now - self.running.started
        if self.previous is not None and now - self.previous[2] < cfg.previous_window_s:
            return self.previous[0], self.previous[2] - self.previous[1]
        if self.running is not None:
            return self.running.play, now - self.running.started
        return None

    def event(self, kind: str, ours: bool, now: float) -> str | None:
        """Credit a game event: ``kind`` is ``"goal"``, ``"penalty"`` or ``"free_kick"``; ``ours`` is True
        when it is for us. Returns the credited play (None if none)."""
        outcome = {
            ("goal", True): "success",
            ("goal", False): "failure",
            ("penalty", True): "success",
            ("penalty", False): "failure",
            ("free_kick", True): "completed",
            ("free_kick", False): "aborted",
        }.get((kind, bool(ours)))
        if outcome is None:
            raise ValueError(f"event kind must be 'goal', 'penalty' or 'free_kick', got {kind!r}")
        who = self.responsible(now)
        if who is None:
            return None
        self.credit(who[0], outcome, now, who[1])
        return who[0]

    # ---------------------------------------------------------------------------------------------- storage

    def to_dict(self, opponent: str = "default") -> dict[str, Any]:
        """The weights, counts and history as a JSON-ready dict."""
        return {
            "opponent": opponent,
            "weights": self.weights,
            "initial": self.initial,
            "counts": self.counts,
            "history": [vars(h) for h in self.history],
        }

    def save(self, path: str | Path, opponent: str = "default") -> None:
        """Write the weights for ``opponent`` into the JSON file at ``path`` (other opponents kept)."""
        path = Path(path)
        data = json.loads(path.read_text()) if path.exists() else {}
        data[opponent] = self.to_dict(opponent)
        path.write_text(json.dumps(data, indent=2))

    def load(self, path: str | Path, opponent: str = "default") -> bool:
        """Take the saved weights for ``opponent`` (plays unknown to this selector are ignored, plays missing
        from the file keep their initial weight). Returns False when the file has none for it."""
        entry = read_saved_entry(path, opponent, "weights file")
        if entry is None:
            return False
        for name, w in entry.get("weights", {}).items():
            if name in self.weights and isinstance(w, (int, float)) and math.isfinite(w) and w > 0:
                self.weights[name] = float(w)
        return True


def read_saved_entry(
    path: str | Path, opponent: str, what: str = "selector file", single_as_default: bool = False
) -> dict[str, Any] | None:
    """The entry for ``opponent`` in a JSON file of per-opponent selector state (None when the file or the
    entry is missing; with ``single_as_default`` a file holding exactly one entry also serves as
    ``"default"``).

    Raises:
        ValueError: for a file that is not JSON (``what`` names the kind of file expected).
    """
    path = Path(path)
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not a {what} ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a {what} (expected a JSON object of opponents)")
    entry = data.get(opponent)
    if entry is None and single_as_default and opponent == "default" and len(data) == 1:
        entry = next(iter(data.values()))
    return entry
