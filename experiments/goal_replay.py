"""Goal replays: a strip of pictures of the seconds before every goal of a match, to see how it was scored.

``ssl-soccer match ... --goal-frames DIR`` (or ``play_match(goal_frames=DIR)``) writes one PNG per goal,
``goal_<k>_<scorer>_<time>s.png``: ``panels`` snapshots spread over the last ``seconds`` before the ball crossed
the line, each with the last second of every robot's and the ball's path. A team that exposes what it is doing
— :class:`~playbook_agent.PlaybookTeam` does, through its ``requests`` (the motion request of each robot: a
label and a target) and its executor's play — has each robot labelled with its request and a dotted line to its
target, and the play's name in the panel's title. Everything is drawn in the league frame (blue robots blue,
yellow robots gold; the goal a team defends is drawn in its colour).

The recorder keeps ``seconds + 1`` s of snapshots (positions only, a few kB) and draws only when a goal is
scored, so it costs little beside the match; matplotlib is imported on the first goal.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sslenv.field import FieldGeometry
from sslenv.types import Team

__all__ = ["GoalReplay", "Snapshot"]


@dataclass(frozen=True)
class Snapshot:
    """One moment of the match for a replay.

    Attributes:
        time: Match time (s).
        ball: Ball x, y (league frame, m).
        robots: Shape (N, 3): x, y, orientation of every robot, blue first (league frame).
        labels: Robot index → (label, target in the league frame or None), for teams that expose requests.
        plays: Team colour → the play it is running, for teams that expose one.
    """

    time: float
    ball: tuple[float, float]
    robots: np.ndarray
    labels: dict[int, tuple[str, tuple[float, float] | None]]
    plays: dict[str, str]


def _team_view(policy: Any, sign: float, offset: int) -> tuple[dict[int, tuple[str, Any]], str | None]:
    """Labels and play of a team that exposes them (``requests`` and ``executor``), converted to the league
    frame (``sign`` −1: the team defends +x, its frame is the league frame turned by 180°)."""
    labels: dict[int, tuple[str, Any]] = {}
    requests = getattr(policy, "requests", None)
    if isinstance(requests, dict):
        for rid, request in requests.items():
            target = getattr(request, "target", None)
            point = None
            if target is not None:
                point = (sign * float(target.x), sign * float(target.y))
            labels[offset + int(rid)] = (str(getattr(request, "label", "") or ""), point)
    executor = getattr(policy, "executor", None)
    play = getattr(getattr(executor, "play", None), "name", None)
    return labels, play


class GoalReplay:
    """Keeps the last seconds of a match and draws them when a goal is scored (module docstring).

    Args:
        out_dir: Directory for the pictures (created).
        field: The field drawn.
        n_blue: Blue robots (the first rows of the world's robot array).
        seconds: How far back a replay reaches (s, > 0).
        panels: Snapshots per picture (1–12).

    Raises:
        ValueError: for a non-positive ``seconds`` or ``panels`` outside 1–12.
    """

    def __init__(
        self, out_dir: str | Path, field: FieldGeometry, n_blue: int, seconds: float = 3.0, panels: int = 6
    ) -> None:
        if not seconds > 0:
            raise ValueError(f"seconds must be > 0, got {seconds!r}")
        if isinstance(panels, bool) or not isinstance(panels, int) or not 1 <= panels <= 12:
            raise ValueError(f"panels must be an int in 1..12, got {panels!r}")
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.field = field
        self.n_blue = int(n_blue)
        self.seconds = float(seconds)
        self.panels = panels
        self._history: collections.deque[Snapshot] = collections.deque()
        self.written: list[Path] = []

    def record(self, time: float, world: Any, teams: dict[Team, Any], signs: dict[Team, float]) -> None:
        """Keep one snapshot: the world's true state and what the teams say they are doing."""
        labels: dict[int, tuple[str, Any]] = {}
        plays: dict[str, str] = {}
        for team, policy in teams.items():
            offset = 0 if team is Team.BLUE else self.n_blue
            team_labels, play = _team_view(policy, signs[team], offset)
            labels.update(team_labels)
            if play is not None:
                plays[team.value] = play
        ball = (float(world.ball[0]), float(world.ball[1]))
        self._history.append(Snapshot(float(time), ball, np.array(world.robots[:, :3], dtype=float), labels, plays))
        while self._history and self._history[0].time < time - self.seconds - 1.0:
            self._history.popleft()

    def goal(self, scorer: str, defender_signs: dict[Team, float]) -> Path | None:
        """Draw the replay of the goal just scored by ``scorer`` (``"blue"`` or ``"yellow"``); returns the file."""
        if not self._history:
            return None
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        end = self._history[-1].time
        times = [end - self.seconds * (1.0 - k / max(self.panels - 1, 1)) for k in range(self.panels)]
        if self.panels == 1:
            times = [end]
        cols = min(3, self.panels)
        rows = math.ceil(self.panels / cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), dpi=110, squeeze=False)
        for ax in axes.flat[self.panels :]:
            ax.axis("off")
        for ax, t in zip(axes.flat, times):
            snap = min(self._history, key=lambda s: abs(s.time - t))
            self._draw(ax, snap, defender_signs)
        k = len(self.written) + 1
        fig.suptitle(f"goal {k}: {scorer} scores at {end:.1f} s", fontsize=10)
        fig.tight_layout()
        path = self.out_dir / f"goal_{k:02d}_{scorer}_{end:06.1f}s.png"
        fig.savefig(path)
        plt.close(fig)
        self.written.append(path)
        return path

    def _draw(self, ax: Any, snap: Snapshot, defender_signs: dict[Team, float]) -> None:
        import matplotlib.pyplot as plt

        f = self.field
        length, width = f.half_length, f.half_width
        ax.plot([-length, length, length, -length, -length], [-width, -width, width, width, -width], "k-", lw=0.8)
        ax.plot([0, 0], [-width, width], "k-", lw=0.4)
        ax.add_patch(plt.Circle((0, 0), f.center_circle_radius, fill=False, lw=0.4))
        dw = f.defense_width / 2
        for team, sign in defender_signs.items():
            x = -sign * length  # the goal line this team defends
            inner = x + sign * f.defense_depth
            ax.plot([x, inner, inner, x], [-dw, -dw, dw, dw], "k-", lw=0.5)
            colour = "royalblue" if team is Team.BLUE else "gold"
            ax.plot([x, x], [-f.goal_width / 2, f.goal_width / 2], "-", color=colour, lw=4)
        past = [s for s in self._history if snap.time - 1.0 <= s.time <= snap.time]
        if len(past) > 1:
            trail = np.array([s.ball for s in past])
            ax.plot(trail[:, 0], trail[:, 1], "-", color="darkorange", lw=0.9)
            paths = np.array([s.robots[:, :2] for s in past])
            for i in range(snap.robots.shape[0]):
                colour = "navy" if i < self.n_blue else "olive"
                ax.plot(paths[:, i, 0], paths[:, i, 1], "-", color=colour, lw=0.5, alpha=0.7)
        radius = 0.09
        for i, (x, y, th) in enumerate(snap.robots):
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            blue = i < self.n_blue
            ax.add_patch(plt.Circle((x, y), radius, color="royalblue" if blue else "gold", ec="k", lw=0.5))
            ax.plot([x, x + 1.4 * radius * math.cos(th)], [y, y + 1.4 * radius * math.sin(th)], "k-", lw=0.7)
            ax.text(x, y, str(i if blue else i - self.n_blue), fontsize=5, ha="center", va="center")
            label = snap.labels.get(i)
            if label is not None:
                text, target = label
                colour = "navy" if blue else "saddlebrown"
                if text:
                    ax.text(x + radius, y + radius, text, fontsize=4.5, color=colour)
                if target is not None:
                    ax.plot([x, target[0]], [y, target[1]], ":", color=colour, lw=0.6)
                    ax.plot(target[0], target[1], "x", color=colour, ms=3)
        ax.add_patch(plt.Circle(snap.ball, 0.03, color="darkorange", ec="k", lw=0.5))
        title = f"{snap.time:.1f} s"
        if snap.plays:
            title += "  " + "  ".join(f"{team}: {play}" for team, play in sorted(snap.plays.items()))
        ax.set_title(title, fontsize=6)
        margin = 0.15
        ax.set_xlim(-length - f.goal_depth - margin, length + f.goal_depth + margin)
        ax.set_ylim(-width - margin, width + margin)
        ax.set_aspect("equal")
        ax.axis("off")
