"""The tracking + Go2Point team end to end: latency, noise and lost commands in, a held formation out."""

from __future__ import annotations

import math

import numpy as np
import pytest

import experiments  # noqa: F401  (registers the teams above sslenv)
from playbook_agent.formation import FormationTeam
from sslenv import ssl_soccer_v0
from sslenv.policies import TeamContext, make_team, team_observation
from sslenv.types import Team


def _run(realism: str, seconds: float, options: dict, yellow: str = "idle", seed: int = 0):
    env = ssl_soccer_v0.parallel_env(realism=realism, observe={"blue": "frames"}, blue_robots="mixed")
    obs, _ = env.reset(seed=seed, options=options)
    team = make_team("formation", TeamContext.from_env(env, Team.BLUE))
    other = make_team(yellow, TeamContext.from_env(env, Team.YELLOW))
    team.reset(seed)
    other.reset(seed)
    for _ in range(int(seconds * 60)):
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        actions.update(other.act({a: o for a, o in obs.items() if a.startswith("yellow")}))
        obs, *_ = env.step(actions)
    return env, team


@pytest.mark.parametrize("realism", ["ideal", "cmdragons2002", "realistic"])
def test_formation_reached_and_held_facing_the_ball(realism):
    env, team = _run(realism, 4.0, {"command": "FORCE_START", "ball": (0.4, 0.3)})
    w = env.match.world
    assert isinstance(team, FormationTeam) and team_observation("formation") == "frames"
    targets = team.targets(team.world, keep_away=False)  # team frame = league frame for blue in half 1
    for i, (x, y, th) in enumerate(targets):
        rx, ry, rth = w.robots[i, 0:3]
        assert math.hypot(rx - x, ry - y) < 0.03, (realism, i, (rx, ry), (x, y))
        assert abs(math.remainder(rth - th, 2 * math.pi)) < math.radians(5), (realism, i)
    # diffbots (robots 1 and 3 of the mixed team) got there without sideways motion
    assert env.specs[1].is_diff and env.specs[3].is_diff


def test_formation_team_keeps_away_from_the_ball_at_a_stop():
    env, team = _run("cmdragons2002", 3.0, {"command": "STOP", "ball": (-0.9, -0.55)})
    w = env.match.world
    d = np.hypot(w.robots[:5, 0] - w.ball[0], w.robots[:5, 1] - w.ball[1])
    assert d.min() > 0.5
    assert np.hypot(w.robots[:5, 3], w.robots[:5, 4]).max() <= 1.5 + 1e-6


def test_formation_team_survives_a_robot_missing_from_vision():
    env = ssl_soccer_v0.parallel_env(realism="cmdragons2002", observe={"blue": "frames"})
    obs, _ = env.reset(seed=3, options={"command": "FORCE_START"})
    team = make_team("formation", TeamContext.from_env(env, Team.BLUE))
    team.reset(3)
    for k in range(240):
        view = obs["blue_0"]
        if 60 <= k < 200:  # robot 2 vanishes from every frame for over 2 s
            frames = tuple(
                type(f)(
                    f.frame_number,
                    f.t_capture,
                    f.t_sent,
                    f.camera_id,
                    f.balls,
                    tuple(r for r in f.robots_blue if r.robot_id != 2),
                    f.robots_yellow,
                )
                for f in view.frames
            )
            view = type(view)(view.team, view.time, frames, view.referee)
        actions = team.act({a: view for a in obs if a.startswith("blue")})
        assert all(np.isfinite(a).all() for a in actions.values())
        if k == 199:
            assert not team.world.our_robot(2).visible
            assert np.array_equal(actions["blue_2"], np.zeros(5, dtype=np.float32))
        obs, *_ = env.step(actions)
    assert team.world.our_robot(2).visible  # tracked again once it is seen again


def test_formation_in_a_match_from_the_command_line(capsys):
    from experiments.cli import main

    assert main(["match", "--blue", "formation", "--yellow", "scripted", "--minutes", "0.2", "--no-progress"]) == 0
    assert "final score" in capsys.readouterr().out
