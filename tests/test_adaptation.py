"""The adaptation experiment's pieces: the pass-denying opponent stands in the pass lanes, and a short run
moves the adaptive selector's weights while the frozen one keeps them."""

from __future__ import annotations

import math

from experiments.adaptation import PassDenier, plot_weights, run_adaptation
from sslenv import ssl_soccer_v0
from sslenv.policies.base import TeamContext


def _off_line(a, b, p) -> float:
    """Distance of point p from the line through a and b."""
    (ux, uy), (vx, vy) = b - a, p - a
    return abs(ux * vy - uy * vx) / (math.hypot(ux, uy) or 1.0)


def test_the_pass_denier_puts_two_robots_in_the_pass_lanes():
    env = ssl_soccer_v0.parallel_env()
    robots = {
        "blue_0": (-1.3, 0.0, 0.0),
        "blue_1": (0.0, 0.0, 0.0),
        "blue_2": (0.8, 0.6, 0.0),
        "blue_3": (0.8, -0.6, 0.0),
        "blue_4": (-1.2, 0.9, 0.0),
    }
    obs, _ = env.reset(seed=0, options={"command": "FORCE_START", "robots": robots, "ball": (0.1, 0.0)})
    team = PassDenier(TeamContext.from_env(env, "yellow"))
    for _ in range(150):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("yellow")})
        obs, *_ = env.step(actions)
    w = env.match.world
    ball = w.ball[0:2]
    lanes = [(ball, w.robots[k, 0:2]) for k in (2, 3)]
    for k in (8, 9):  # yellow 3 and 4
        p = w.robots[k, 0:2]
        near = min(_off_line(a, b, p) for a, b in lanes)  # distance from the nearer pass line
        assert near < 0.15, (k, p)


def test_a_short_adaptive_run_moves_weights_and_the_frozen_one_does_not(tmp_path):
    r = run_adaptation(games=1, seconds=16.0)
    assert any(abs(math.log(w)) > 1e-9 for w in r["adaptive"]["final_weights"].values())
    assert all(w == 1.0 for w in r["frozen"]["final_weights"].values())
    assert plot_weights(r, tmp_path / "w.png").stat().st_size > 1000
