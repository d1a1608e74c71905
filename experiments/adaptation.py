"""Play-selection adaptation (paper §3.2, issue 6): does the weight rule move the playbook toward the plays
that work against a given opponent, and does that pay in goals?

The opponent, :class:`PassDenier`, is the shipped scripted team with one change built to make some plays
fail: its two support robots stand on the pass lines from the ball to the two blue robots nearest to it
(the likely receivers), 40 % of the way out from the ball. Plays built on passes (pass and shoot, wing
switch, build-up, cut-back, the pass free kick, table 1's corner cross) then lose the ball more often than
plays that shoot or dribble.

:func:`run_adaptation` plays the same seeded games twice with one ``PlaybookTeam`` each, carried from game to
game: once with the paper's weight rule, once with frozen weights (all factors 1). It reports the goal
difference of each with a 95 % interval (normal approximation over games), the weights at the end, and the
weight history for :func:`plot_weights`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from sslenv.policies.base import TeamContext
from sslenv.policies.baselines import ScriptedTeam
from sslenv.policies.control import go_to

__all__ = ["PassDenier", "plot_weights", "run_adaptation"]


class PassDenier(ScriptedTeam):
    """The scripted team whose supports stand in the pass lanes to the two opponents nearest the ball."""

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The scripted actions, with robots 3 and 4 (when alive) moved into the pass lanes."""
        out = super().act(observations)
        view = self._view(observations)
        if view is None or not view.ball.seen:
            return out
        bx, by = view.ball.x, view.ball.y
        seen = [o for o in view.opponents if o.seen]
        seen.sort(key=lambda o: math.hypot(o.x - bx, o.y - by))
        receivers = seen[1:3]  # the nearest has the ball; the next two are the receivers
        for k, agent in enumerate(a for a in observations if self._index[a] in (3, 4)):
            if k >= len(receivers):
                break
            r = receivers[k]
            tx, ty = bx + 0.4 * (r.x - bx), by + 0.4 * (r.y - by)
            i = self._index[agent]
            motion = go_to(view.own[i], self.context.specs[i], (tx, ty), math.atan2(by - ty, bx - tx))
            out[agent] = self._action(motion)
        return out


def _games(team_factory, games: int, seconds: float, seed: int, field: str, realism: str) -> dict[str, Any]:
    from sslenv import ssl_soccer_v0

    env = ssl_soccer_v0.parallel_env(
        observe={"blue": "frames", "yellow": "vector"}, half_duration_s=seconds / 2, field=field, realism=realism
    )
    team = None
    diffs = []
    history = []
    for g in range(games):
        obs, _ = env.reset(seed=seed + g)
        if team is None:
            team = team_factory(TeamContext.from_env(env, "blue"))
        team.reset(seed + g)  # the weights are kept: that is what adapts
        opp = PassDenier(TeamContext.from_env(env, "yellow"))
        opp.reset(seed + g)
        while env.agents:
            actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
            actions.update(opp.act({a: o for a, o in obs.items() if a.startswith("yellow")}))
            obs, *_ = env.step(actions)
        ref = env.match.referee.raw_state
        diffs.append(ref.score_blue - ref.score_yellow)
        history.append(dict(team.selector.weights))
    assert team is not None
    return {"goal_differences": diffs, "weights_after_each_game": history, "selector": team.selector}


def run_adaptation(
    games: int = 50,
    seconds: float = 120.0,
    seed: int = 0,
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
) -> dict[str, Any]:
    """Adaptive against frozen weights over the same seeded games (see the module docstring)."""
    from experiments.tournament import mean_interval
    from playbook_agent.plays.selector import SelectorConfig
    from playbook_agent.team import PlaybookTeam

    adaptive = _games(lambda ctx: PlaybookTeam(ctx, seed=seed), games, seconds, seed, field, realism)
    frozen_config = SelectorConfig(success_factor=1.0, completed_factor=1.0)
    frozen = _games(
        lambda ctx: PlaybookTeam(ctx, seed=seed, selector=frozen_config), games, seconds, seed, field, realism
    )
    out: dict[str, Any] = {"games": games, "seconds": seconds, "seed": seed, "field": field, "realism": realism}
    for name, run in (("adaptive", adaptive), ("frozen", frozen)):
        mean, lo, hi = mean_interval(run["goal_differences"])
        out[name] = {
            "goal_difference_mean": mean,
            "goal_difference_95": [lo, hi],
            "goal_differences": run["goal_differences"],
            "final_weights": run["weights_after_each_game"][-1],
        }
    out["weight_history"] = [vars(h) for h in adaptive["selector"].history]
    out["weights_after_each_game"] = adaptive["weights_after_each_game"]
    return out


def plot_weights(result: dict[str, Any], path: str | Path, top: int = 8) -> Path:
    """Plot the adaptive run's weights after each game (the ``top`` plays that moved most), log scale."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    per_game = result["weights_after_each_game"]
    names = list(per_game[0])
    moved = sorted(names, key=lambda n: -abs(math.log(per_game[-1][n])))[:top]
    fig, ax = plt.subplots(figsize=(7, 4))
    for n in moved:
        ax.plot(range(1, len(per_game) + 1), [w[n] for w in per_game], label=n)
    ax.set_yscale("log")
    ax.set_xlabel("game")
    ax.set_ylabel("play weight")
    ax.set_title("Play weights against the pass-denying opponent")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
