"""Who had the ball: a match's possession from the simulator's true state, in seconds and spells.

Part of the goal anatomy (``ssl-soccer match ... --anatomy``, ``ssl-soccer tournament ... --anatomy``): every
control step while the ball is in play, the possession rule of the play language (SPEC §12,
:class:`~playbook_agent.evaluation.possession.PossessionTracker`: a team is at the ball when its nearest robot's
centre is within 0.18 m of the ball's; it has the ball once it has been alone there for 0.2 s; a contest keeps
the holder; nobody at the ball is a loose ball) is applied to the true positions, the same for both teams — the
playbook's own tracker waits 0.3 s before it gives the ball to the opponent, a referee's statistic does not
take sides. Stoppages (the ball not in play) are not counted; the tracker starts over at each restart.

Reported: seconds and shares of ``blue``, ``loose`` and ``yellow``; each team's spells of possession (how many,
and their median length). Against the shipped ``scripted`` team the playbook's games are mostly a loose ball
(ten games of the thirty-fifth session, docs/benchmarks.md: blue 15 %, loose 64 %, yellow 21 %; our spells
0.28 s median, theirs 0.43 s).

Example (one second at 60 Hz: blue alone at the ball for half of it, then nobody):
    >>> share = PossessionShare()
    >>> for k in range(60):
    ...     blue = [(0.1, 0.0)] if k < 30 else [(1.0, 0.0)]
    ...     share.record(k / 60, (0.0, 0.0), blue, [(2.0, 0.0)])
    >>> s = share.summary()
    >>> s["seconds"], s["spells"]["blue"], s["median_spell_s"]["blue"]
    ({'blue': 0.3, 'loose': 0.683, 'yellow': 0.0}, 1, 0.3)
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from typing import Any

from playbook_agent.evaluation.possession import AT_BALL_DISTANCE, OURS_AFTER_S, Possession, PossessionTracker

__all__ = ["PossessionShare", "summarise_possession", "STATES"]

STATES = ("blue", "loose", "yellow")
"""The states a step can be in, in the order the summaries list them."""

_STATE = {Possession.OURS: "blue", Possession.LOOSE: "loose", Possession.THEIRS: "yellow"}


class PossessionShare:
    """Integrates the possession of a match step by step (module docstring).

    Args:
        at_ball_distance: A team is at the ball within this (m, > 0; SPEC §12: 0.18).
        alone_s: Time alone at the ball after which a team has it, the same for both (s, >= 0).
    """

    def __init__(self, at_ball_distance: float = AT_BALL_DISTANCE, alone_s: float = OURS_AFTER_S) -> None:
        self._tracker = PossessionTracker(at_ball_distance, alone_s, alone_s)
        self.seconds = {s: 0.0 for s in STATES}
        self.spells: dict[str, list[float]] = {"blue": [], "yellow": []}
        self._last: tuple[float, str] | None = None  # (time, state) of the last in-play step
        self._spell: tuple[str, float] | None = None  # (team, start) of the running spell

    def record(
        self,
        time: float,
        ball_xy: Sequence[float],
        blue_xy: Iterable[Sequence[float]],
        yellow_xy: Iterable[Sequence[float]],
        in_play: bool = True,
    ) -> None:
        """One step: the time (s), the ball's and each team's robot centres (m), and whether the ball is in
        play. The time since the last in-play step goes to the state that step was in.

        Raises:
            ValueError: for a non-finite time or ball position, or time running backwards.
        """
        if not math.isfinite(time):
            raise ValueError(f"time must be finite, got {time!r}")
        if self._last is not None and time < self._last[0]:
            raise ValueError(f"time ran backwards: {time!r} after {self._last[0]!r} (one PossessionShare per match)")
        if not in_play:
            self._close(time)
            self._tracker.reset()
            self._last = None
            return
        state = _STATE[self._tracker.update_from(time, ball_xy, blue_xy, yellow_xy)]
        if self._last is not None:
            t0, s0 = self._last
            self.seconds[s0] += time - t0
        running = self._spell[0] if self._spell is not None else None
        if state != running:
            self._close(time)
            if state != "loose":
                self._spell = (state, time)
        self._last = (time, state)

    def _close(self, time: float) -> None:
        if self._spell is not None:
            team, start = self._spell
            self.spells[team].append(time - start)
            self._spell = None

    def summary(self) -> dict[str, Any]:
        """Seconds and shares per state, and each team's spells (count, median length in s); a spell still
        running counts up to the last step."""
        spells = {team: list(lengths) for team, lengths in self.spells.items()}
        if self._spell is not None and self._last is not None:
            team, start = self._spell
            spells[team].append(self._last[0] - start)
        return _summary(dict(self.seconds), spells)


def _summary(seconds: dict[str, float], spells: dict[str, list[float]]) -> dict[str, Any]:
    total = sum(seconds.values())
    return {
        "seconds": {s: round(seconds[s], 3) for s in STATES},
        "share": {s: (round(seconds[s] / total, 4) if total > 0 else None) for s in STATES},
        "spells": {team: len(spells[team]) for team in ("blue", "yellow")},
        "median_spell_s": {
            team: (round(statistics.median(spells[team]), 3) if spells[team] else None) for team in ("blue", "yellow")
        },
        "spell_lengths_s": {team: [round(x, 3) for x in spells[team]] for team in ("blue", "yellow")},
    }


def summarise_possession(records: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Several games' :meth:`PossessionShare.summary` records pooled: seconds summed, shares of the total,
    spells counted and their median over every spell of every game.

    Raises:
        ValueError: for a record without its ``seconds`` or ``spell_lengths_s``.
    """
    seconds = {s: 0.0 for s in STATES}
    spells: dict[str, list[float]] = {"blue": [], "yellow": []}
    games = 0
    for r in records:
        games += 1
        try:
            for s in STATES:
                seconds[s] += float(r["seconds"][s])
            for team in spells:
                spells[team].extend(float(x) for x in r["spell_lengths_s"][team])
        except (KeyError, TypeError) as e:
            raise ValueError(f"a possession record needs 'seconds' and 'spell_lengths_s' per side ({e})") from None
    out = _summary(seconds, spells)
    del out["spell_lengths_s"]
    return {"games": games, **out}
