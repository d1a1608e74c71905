"""PettingZoo's and Gymnasium's own API checks, for every field and realism preset."""

from __future__ import annotations

import os
import warnings

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import gymnasium  # noqa: E402
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, parallel_seed_test, render_test  # noqa: E402

import sslenv  # noqa: E402,F401  (registers the envs)
from sslenv import ssl_soccer_v0  # noqa: E402
from sslenv.config import REALISM_PRESETS  # noqa: E402
from sslenv.field import FIELD_PRESETS  # noqa: E402

FIELDS = sorted(FIELD_PRESETS)
REALISMS = sorted(REALISM_PRESETS)
CYCLES = 40


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("realism", REALISMS)
def test_parallel_api(field, realism):
    parallel_api_test(ssl_soccer_v0.parallel_env(field=field, realism=realism, max_cycles=CYCLES), num_cycles=CYCLES)


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("realism", REALISMS)
def test_parallel_seed(field, realism):
    parallel_seed_test(
        lambda: ssl_soccer_v0.parallel_env(field=field, realism=realism, max_cycles=CYCLES), num_cycles=CYCLES
    )


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("realism", REALISMS)
def test_aec_api(field, realism):
    api_test(ssl_soccer_v0.env(field=field, realism=realism, max_cycles=CYCLES), num_cycles=CYCLES)


class _Module:
    """A stand-in module whose env builders carry a preset (max_cycles_test calls mod.parallel_env/mod.env)."""

    def __init__(self, **kwargs):
        self.kwargs = kwargs

    def parallel_env(self, **kw):
        return ssl_soccer_v0.parallel_env(**self.kwargs, **kw)

    def env(self, **kw):
        return ssl_soccer_v0.env(**self.kwargs, **kw)


@pytest.mark.parametrize(
    "observe", ["frames", "tracked", {"blue": "frames"}, {"yellow": "truth", "blue": "frames"}, {"blue": "tracked"}]
)
def test_api_with_frame_observations(observe):
    parallel_api_test(
        ssl_soccer_v0.parallel_env(observe=observe, realism="realistic", max_cycles=CYCLES), num_cycles=CYCLES
    )
    if isinstance(observe, str):
        # (the AEC checker compares every agent's observation with the first agent's as arrays, so it
        # only applies when all agents observe the same kind of thing)
        api_test(ssl_soccer_v0.env(observe=observe, max_cycles=CYCLES), num_cycles=CYCLES)
    parallel_seed_test(lambda: ssl_soccer_v0.parallel_env(observe=observe, max_cycles=CYCLES), num_cycles=CYCLES)


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("realism", REALISMS)
def test_max_cycles(field, realism):
    max_cycles_test(_Module(field=field, realism=realism))


@pytest.mark.parametrize("field", FIELDS)
def test_render(field):
    render_test(
        lambda render_mode=None: ssl_soccer_v0.env(field=field, render_mode=render_mode, max_cycles=5, render_width=240)
    )


def test_registered_with_pettingzoo_and_gymnasium():
    import pettingzoo

    par = pettingzoo.make("parallel", "sslenv/SSLSoccer-v0", max_cycles=3, field="division_b")
    assert len(par.possible_agents) == 12
    aec = pettingzoo.make("aec", "sslenv/SSLSoccer-v0", max_cycles=3)
    aec.reset(seed=0)
    assert aec.agent_selection == "blue_0"
    single = gymnasium.make("sslenv/SingleTeam-v0", opponent="idle")
    obs, _ = single.reset(seed=0)
    assert obs.shape == single.observation_space.shape


@pytest.mark.parametrize("realism", REALISMS)
def test_single_team_gymnasium_check_env(realism):
    from gymnasium.utils.env_checker import check_env

    from sslenv.wrappers import SingleTeamEnv

    check_env(SingleTeamEnv(opponent="scripted", realism=realism), skip_render_check=True)


def test_single_team_sb3_check_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    from sslenv.wrappers import SingleTeamEnv

    check_env(SingleTeamEnv(opponent="ballchaser", field="division_b"), warn=True)
