"""Team policies: the protocol, the registry, loading from a file, and baselines that play from
observations only."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from experiments.match import play_match
from sslenv import ssl_soccer_v0
from sslenv.policies import TeamContext, TeamPolicy, make_team, registered_teams
from sslenv.types import Team


def test_registry_lists_the_shipped_teams():
    assert {"idle", "random", "ballchaser", "scripted"} <= set(registered_teams())


@pytest.mark.parametrize("name", ["idle", "random", "ballchaser", "scripted"])
def test_baselines_return_valid_actions_for_their_own_agents(name):
    env = ssl_soccer_v0.parallel_env(field="division_b")
    obs, _ = env.reset(seed=0)
    team = make_team(name, TeamContext.from_env(env, "yellow"))
    assert isinstance(team, TeamPolicy)
    team.reset(1)
    mine = {a: o for a, o in obs.items() if a.startswith("yellow")}
    actions = team.act(mine)
    assert set(actions) == set(mine)
    for a, act in actions.items():
        assert env.action_space(a).contains(np.asarray(act, dtype=np.float32))


def test_random_team_is_seeded():
    env = ssl_soccer_v0.parallel_env()
    obs, _ = env.reset(seed=0)
    ctx = TeamContext.from_env(env, "blue")
    a, b = make_team("random", ctx), make_team("random", ctx)
    a.reset(5)
    b.reset(5)
    mine = {k: v for k, v in obs.items() if k.startswith("blue")}
    assert all(np.array_equal(a.act(mine)[k], b.act(mine)[k]) for k in mine)


def test_user_team_from_a_file(tmp_path):
    path = tmp_path / "my_team.py"
    path.write_text(
        textwrap.dedent("""
        import numpy as np

        class Spinner:
            def __init__(self, context):
                self.context = context

            def reset(self, seed=None):
                pass

            def act(self, observations):
                return {a: np.array([0.0, 0.0, 1.0, 0.0, 0.0], dtype=np.float32) for a in observations}
    """)
    )
    result = play_match(blue=f"{path}:Spinner", yellow="idle", minutes=0.05, progress=False, realism="ideal")
    assert result.steps > 100
    with pytest.raises(ValueError, match="no class"):
        play_match(blue=f"{path}:Nope", yellow="idle", minutes=0.05, progress=False)
    with pytest.raises(ValueError, match="not found"):
        play_match(blue=f"{tmp_path / 'missing.py'}:X", yellow="idle", minutes=0.05, progress=False)
    with pytest.raises(ValueError, match="unknown team"):
        play_match(blue="world_champion", yellow="idle", minutes=0.05, progress=False)


def test_scripted_team_beats_idle_and_random():
    for opponent in ("idle", "random"):
        result = play_match(blue="scripted", yellow=opponent, minutes=1.0, seed=3, progress=False)
        assert result.score_blue > result.score_yellow, (opponent, result.score_blue, result.score_yellow)
        assert result.score_blue >= 2


def test_ballchaser_scores_against_idle_on_every_field():
    for field in ("cmdragons2002", "division_b"):
        result = play_match(blue="idle", yellow="ballchaser", field=field, minutes=1.0, seed=1, progress=False)
        assert result.score_yellow >= 1, field


def test_teams_keep_the_stop_distance_at_the_opponents_kickoff():
    env = ssl_soccer_v0.parallel_env(realism="cmdragons2002")
    obs, _ = env.reset(seed=0, options={"kickoff": "yellow"})
    team = make_team("scripted", TeamContext.from_env(env, Team.BLUE))
    team.reset(0)
    for _ in range(30):  # PREPARE_KICKOFF_YELLOW (0.5 s)
        actions = team.act({a: o for a, o in obs.items() if a.startswith("blue")})
        obs, *_ = env.step(actions)
    w = env.match.world
    d = np.hypot(w.robots[: env.n_blue, 0] - w.ball[0], w.robots[: env.n_blue, 1] - w.ball[1])
    assert d.min() > 0.45
