"""Learners (issue 8): smoke tests with tiny budgets — RL team (a), tactic parameters (b), play selection (c),
vectorised envs, Ray tasks on a local cluster, the CLI glue, and errors for bad input."""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from learners.config import CurriculumStage, TrainConfig, parse_curriculum
from learners.scenarios import SCENARIOS, ScenarioEnv, sample_start
from sslenv.field import get_field

ROOT = Path(__file__).resolve().parents[1]
TINY_PPO = {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [32, 32]}}


def _cfg(tmp: Path, **kw) -> TrainConfig:
    base = {"log_dir": tmp, "progress": False, "eval_games": 1, "game_seconds": 2.0}
    base.update(kw)
    return TrainConfig(**base)


@pytest.fixture(scope="module")
def rl_model(tmp_path_factory) -> Path:
    """A PPO team trained for 128 steps through a two-stage curriculum (with checkpoints)."""
    from learners.train import train

    tmp = tmp_path_factory.mktemp("rl")
    cfg = _cfg(tmp, kind="a", opponent="scripted", steps=128, checkpoint_every=64, ppo=TINY_PPO,
               curriculum=parse_curriculum("empty_goal:1,full:1"))  # fmt: skip
    return train(cfg)


# ------------------------------------------------------------------------------------------------ config, layering


def test_importing_learners_loads_no_learning_framework():
    code = (
        "import sys, learners, learners.config, learners.policy, learners.scenarios, learners.ray_eval; "
        "bad = [m for m in ('torch', 'stable_baselines3', 'ray', 'experiments') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr


def test_config_checks_and_round_trip(tmp_path):
    with pytest.raises(ValueError, match="unknown kind"):
        TrainConfig(kind="z")
    with pytest.raises(ValueError, match="steps must be a positive int"):
        TrainConfig(steps=0)
    with pytest.raises(ValueError, match="unknown curriculum scenario 'moon'"):
        parse_curriculum("moon:1")
    with pytest.raises(ValueError, match="self-play"):
        TrainConfig(kind="b", opponent="self")
    with pytest.raises(ValueError, match="unknown reward_shaping"):
        TrainConfig(reward_shaping={"style": 1.0})
    cfg = TrainConfig(kind="rl", steps=1000, curriculum=parse_curriculum("empty_goal:1,goalie:1,full:2"),
                      log_dir=tmp_path)  # fmt: skip
    assert cfg.kind == "a" and cfg.stage_steps() == [250, 250, 500]
    assert TrainConfig.from_dict(json.loads(cfg.save(tmp_path / "c.json").read_text())) == cfg
    with pytest.raises(ValueError, match="unknown TrainConfig keys"):
        TrainConfig.from_dict({"kind": "a", "colour": "red"})
    assert CurriculumStage("full").fraction == 1.0


# ------------------------------------------------------------------------------------------------ scenarios


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_scenario_starts_are_inside_and_apart(scenario):
    f = get_field("cmdragons2002")
    rng = np.random.default_rng(0)
    for _ in range(20):
        s = sample_start(scenario, rng, f, 5, 5)
        if scenario == "full":
            assert s["kickoff"] in ("us", "them")
            continue
        points = [p[:2] for p in s["ours"] + s["theirs"]]
        for x, y in [*points, s["ball"]]:
            assert abs(x) < f.half_length and abs(y) < f.half_width
        d = [math.dist(a, b) for i, a in enumerate(points) for b in points[i + 1 :]]
        assert min(d) >= 0.18
        assert min(math.dist(p, s["ball"]) for p in points) >= 0.1


def test_scenario_env_masks_parked_opponents_and_plays_both_colours():
    for team in ("blue", "yellow"):
        env = ScenarioEnv("scripted", scenarios=("goalie",), team=team, seed=1)
        obs, info = env.reset(seed=3)
        assert obs.shape == env.observation_space.shape and info["scenario"] == "goalie"
        inner = env._current
        start = inner.env.match.world.robots.copy()
        for _ in range(60):
            obs, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        moved = np.hypot(*(inner.env.match.world.robots[:, :2] - start[:, :2]).T)
        opp = slice(5, 10) if team == "blue" else slice(0, 5)
        assert np.all(moved[opp][1:] < 0.02), "parked opponents stay put"
        # their goalie stands in the goal mouth at the learner's attacking end
        gx = inner.env.match.world.robots[opp][0, 0]
        assert (gx > 1.0) if team == "blue" else (gx < -1.0)
        env.close()


# ------------------------------------------------------------------------------------------------ kind a


def test_rl_train_save_load_predict_and_play(rl_model):
    from learners.games import play_game, register_default_teams
    from learners.policy import read_meta, register_rl_teams
    from sslenv.policies import make_team, team_observation

    run = rl_model.parent
    meta = read_meta(rl_model)
    assert meta["field"] == "cmdragons2002" and meta["n_robots"] == 5 and meta["obs_size"] == 5 * 118
    assert meta["steps"] >= 128
    assert (run / "progress.csv").is_file() and "curriculum/stage" in (run / "progress.csv").read_text()
    assert sorted(p.name for p in (run / "checkpoints").glob("*.zip"))
    results = json.loads((run / "results.json").read_text())
    assert set(results["scenarios"]) == {"empty_goal", "full"} and results["games"]["games"] == 1

    register_default_teams()
    register_rl_teams([rl_model])
    name = f"rl:{rl_model}"
    assert team_observation(name) == "vector"
    r = play_game(name, "ballchaser", seconds=1.0, seed=2)
    assert r["steps"] == 60
    # the model also plays yellow, through make_team
    from sslenv.policies import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    env = SSLSoccerEnv()
    team = make_team(name, TeamContext.from_env(env, "yellow"))
    obs, _ = env.reset(seed=0)
    actions = team.act({a: o for a, o in obs.items() if a.startswith("yellow")})
    assert sorted(actions) == [f"yellow_{i}" for i in range(5)]
    assert all(a.shape == (5,) and np.all(np.abs(a) <= 1) for a in actions.values())


def test_rl_prefix_through_sslenv_hook_when_present(rl_model):
    from sslenv.policies import base

    if not hasattr(base, "register_team_prefix"):
        pytest.skip("sslenv has no register_team_prefix yet: rl: teams are registered path by path")
    from learners.policy import register_rl_teams

    register_rl_teams()
    assert base.team_observation(f"rl:{rl_model}") == "vector"


def test_rl_bad_inputs(rl_model, tmp_path):
    from learners.policy import load_model, read_meta
    from sslenv.policies import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    with pytest.raises(FileNotFoundError, match="not found"):
        read_meta(tmp_path / "missing.zip")
    (tmp_path / "junk.zip").write_text("not a zip")
    with pytest.raises(ValueError, match="not a zip"):
        read_meta(tmp_path / "junk.zip")
    with zipfile.ZipFile(tmp_path / "plain.zip", "w") as z:
        z.writestr("data", "{}")
    with pytest.raises(ValueError, match="sslenv_meta.json"):
        read_meta(tmp_path / "plain.zip")
    other_field = TeamContext.from_env(SSLSoccerEnv(field="division_b"), "blue")
    with pytest.raises(ValueError, match=r"field='cmdragons2002'.*field='division_b'"):
        load_model(rl_model, other_field)
    smaller = TeamContext.from_env(SSLSoccerEnv(n_robots=3), "blue")
    with pytest.raises(ValueError, match=r"n_robots=5.*n_robots=3"):
        load_model(rl_model, smaller)


def test_unknown_opponent_and_missing_model(tmp_path):
    from learners.train import train

    with pytest.raises(ValueError, match=r"unknown opponent 'nosuch'.*scripted"):
        train(_cfg(tmp_path, kind="a", opponent="nosuch", steps=64))
    with pytest.raises(FileNotFoundError, match="nowhere.zip"):
        train(_cfg(tmp_path, kind="a", opponent="rl:nowhere.zip", steps=64))


def test_self_play_pool_and_frozen_rl_opponent(rl_model, tmp_path):
    from learners.train import train

    cfg = _cfg(tmp_path, kind="a", opponent="self", steps=128, self_play_every=64, pool_size=2, eval_games=0,
               ppo=TINY_PPO, curriculum=parse_curriculum("full:1"))  # fmt: skip
    path = train(cfg)
    pool = sorted(p.name for p in (path.parent / "pool").glob("*.zip"))
    assert len(pool) == 2 and "snapshot_0.zip" not in pool  # the oldest dropped
    # a frozen RL snapshot as the opponent
    cfg2 = _cfg(tmp_path, kind="a", opponent=f"rl:{rl_model}", steps=64, eval_games=0, run_name="vs-rl",
                ppo=TINY_PPO, curriculum=parse_curriculum("small_sided:1"))  # fmt: skip
    assert train(cfg2).is_file()
    # a team-control model cannot play one role in the scripted team
    from learners.policy import PREFIXES

    with pytest.raises(ValueError, match="needs control=.attacker. \\(--control attacker\\)"):
        PREFIXES["rl+scripted"](f"rl+scripted:{rl_model}")
    with pytest.raises(FileNotFoundError, match="nowhere.zip"):
        PREFIXES["rl+scripted"]("rl+scripted:nowhere.zip")


def test_vectorised_envs_in_two_processes(tmp_path):
    from learners.train import make_vec_env

    cfg = _cfg(tmp_path, kind="a", opponent="scripted", steps=64, n_envs=2, curriculum=parse_curriculum("full:1"))
    vec = make_vec_env(cfg, tmp_path / "pool")
    try:
        assert type(vec).__name__ == "SubprocVecEnv"
        obs = vec.reset()
        assert obs.shape == (2, 5 * 118)
        vec.env_method("set_stage", 0)
        for _ in range(5):
            obs, rewards, dones, infos = vec.step(np.zeros((2, 25), dtype=np.float32))
        assert rewards.shape == (2,) and not np.array_equal(obs[0], obs[1])
    finally:
        vec.close()


# ------------------------------------------------------------------------------------------------ kind a: one attacker


def test_attacker_options_are_checked():
    with pytest.raises(ValueError, match="control must be one of"):
        TrainConfig(control="goalie")
    with pytest.raises(ValueError, match="action_repeat must be a positive int"):
        TrainConfig(action_repeat=0)
    with pytest.raises(ValueError, match="features must be one of"):
        TrainConfig(features="pixels")
    with pytest.raises(ValueError, match="reference must be a team name"):
        TrainConfig(reference="")
    with pytest.raises(ValueError, match="action_repeat must be a positive int"):
        ScenarioEnv("idle", scenarios=("empty_goal",), action_repeat=1.5)
    cfg = TrainConfig(control="attacker", action_repeat=4, features="egocentric", reference="ballchaser")
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg


def test_support_team_plays_the_other_robots_in_full_games():
    import experiments  # noqa: F401  (registers the playbook's team names)

    with pytest.raises(ValueError, match="needs control=.attacker."):
        ScenarioEnv("idle", scenarios=("full",), support="scripted")
    with pytest.raises(ValueError, match="needs control='attacker'"):
        TrainConfig(support="scripted")
    with pytest.raises(ValueError, match="expected a team acting from 'vector'"):
        ScenarioEnv("idle", scenarios=("full",), control="attacker", support="playbook")
    env = ScenarioEnv("idle", scenarios=("full", "empty_goal"), control="attacker", action_repeat=2,
                      support="scripted", seed=0)  # fmt: skip
    env.reset(seed=4)
    inner = env._current
    world = inner.env.match.world
    start = world.robots[:5, :2].copy()
    for _ in range(60):
        env.step(np.zeros(5, dtype=np.float32))
        assert env.attacker != 0, "the support team's goalie never attacks"
    moved = np.hypot(*(world.robots[:5, :2] - start).T)
    assert np.sum(np.delete(moved, env.attacker) > 0.05) >= 2, "the support team moves the other robots"
    # the support team's commands are what the others get: one step checked against the team itself
    obs = env.team_observations()
    expected = env.support.act(obs)
    full = env._with_support(np.zeros(25, dtype=np.float32))
    for i, agent in enumerate(inner.agents):
        row = full[i * 5 : (i + 1) * 5]
        if i == env.attacker:
            assert not np.any(row), "the attacker's row is the policy's action"
        else:
            assert np.array_equal(row, np.asarray(expected[agent], dtype=np.float32))
    # outside full games the others stay parked
    env.reset(seed=4, options={"scenario": "empty_goal"})
    assert not env._supported and len(env._eligible) == 1
    env.close()


def test_attacker_fine_tuned_inside_the_scripted_team(tmp_path):
    import torch

    from learners.policy import RLTeam, load_model, read_meta
    from learners.train import train
    from sslenv.policies import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    first = train(_cfg(tmp_path, kind="a", opponent="idle", steps=128, ppo=TINY_PPO, control="attacker",
                       features="egocentric", eval_games=0, run_name="alone",
                       curriculum=parse_curriculum("empty_goal:1")))  # fmt: skip
    frozen = dict(TINY_PPO, learning_rate=0.0)  # no update: the run must end with the weights it started from
    tuned = train(_cfg(tmp_path, kind="a", opponent="ballchaser", steps=128, ppo=frozen, control="attacker",
                       features="egocentric", support="scripted", init_model=str(first), eval_games=0,
                       run_name="in-team", curriculum=parse_curriculum("full:1")))  # fmt: skip
    assert read_meta(tuned)["support"] == "scripted"
    a, b = load_model(first)[0].policy.state_dict(), load_model(tuned)[0].policy.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a), "the run started from init_model's weights"
    team = RLTeam(TeamContext.from_env(SSLSoccerEnv(), "blue"), tuned)
    assert team.support_name == "scripted", "rl:PATH of a model trained in a team plays in that team"
    with pytest.raises(ValueError, match=r"trained with features='egocentric' \(this run 'raw'\)"):
        train(_cfg(tmp_path, kind="a", opponent="idle", steps=64, ppo=TINY_PPO, control="attacker",
                   init_model=str(first), eval_games=0, run_name="bad",
                   curriculum=parse_curriculum("empty_goal:1")))  # fmt: skip


def test_attacker_env_drives_one_robot_and_repeats_actions():
    from learners.features import EGO_FEATURES

    env = ScenarioEnv("idle", scenarios=("empty_goal",), control="attacker", action_repeat=3,
                      features="egocentric", reward_shaping={"ball_approach": 1.0}, seed=0)  # fmt: skip
    assert env.observation_space.shape == (118 + len(EGO_FEATURES),) and env.action_space.shape == (5,)
    obs, _ = env.reset(seed=5)
    inner = env._current
    learner = env.attacker
    world = inner.env.match.world
    start = world.robots[:5, :2].copy()
    forward = np.array([1.0, 0.0, 0.0, -1.0, -1.0], dtype=np.float32)
    obs, reward, term, trunc, info = env.step(forward)
    assert env._steps == 3 and obs.shape == env.observation_space.shape
    assert env.attacker == learner, "the one robot in play stays the attacker"
    n = 1
    for _ in range(9):
        obs, *_ = env.step(forward)
        n += 1
    moved = np.hypot(*(world.robots[:5, :2] - start).T)
    assert moved[learner] > 0.1 and np.all(np.delete(moved, learner) < 0.02), "only the attacker moves"
    # the egocentric features say where the ball is in the robot's frame
    ex, ey, th = world.robots[learner, :3]
    bx, by = world.ball[:2]
    fx = math.cos(th) * (bx - ex) + math.sin(th) * (by - ey)
    assert obs[118] == pytest.approx(fx, abs=0.15) and obs[120] == pytest.approx(math.hypot(bx - ex, by - ey), abs=0.15)
    # an 8 s episode is 480 control periods: 160 decisions of 3
    while True:
        _, _, term, trunc, info = env.step(np.zeros(5, dtype=np.float32))
        n += 1
        if term or trunc:
            break
    assert trunc and n == 160 and env._steps == 480 and info["goal"] == 0
    env.close()


def test_attacker_model_plays_as_it_was_trained(tmp_path):
    from learners.policy import RLTeam, read_meta
    from learners.train import evaluate_scenarios, train, wilson_interval
    from sslenv.policies import TeamContext
    from sslenv.soccer.env import SSLSoccerEnv

    assert tuple(round(v, 3) for v in wilson_interval(48, 50)) == (0.865, 0.989)
    cfg = _cfg(tmp_path, kind="a", opponent="idle", steps=384, ppo=TINY_PPO, control="attacker", action_repeat=3,
               features="egocentric", reference="ballchaser", eval_games=2, checkpoint_every=192,
               curriculum=parse_curriculum("empty_goal:1"))  # fmt: skip
    path = train(cfg)
    meta = read_meta(path)
    assert (meta["control"], meta["action_repeat"], meta["features"]) == ("attacker", 3, "egocentric")
    assert meta["steps"] == 384 and meta["decisions"] == 128
    assert sorted(p.name for p in (path.parent / "checkpoints").glob("*.zip")) == ["model_192.zip", "model_384.zip"]
    results = json.loads((path.parent / "results.json").read_text())
    ours, ref = results["scenarios"]["empty_goal"], results["reference"]["scenarios"]["empty_goal"]
    assert ours["episodes"] == ref["episodes"] == 2 and len(ours["goal_rate_95"]) == 2
    assert results["reference"]["team"] == "ballchaser" and ref["goal_rate"] > 0  # the ballchaser scores
    assert evaluate_scenarios("ballchaser", cfg, episodes=2) == results["reference"]["scenarios"]

    env = SSLSoccerEnv()
    team = RLTeam(TeamContext.from_env(env, "blue"), path)
    calls = []
    predict = team.model.policy.predict

    def counting(obs, deterministic=True):
        calls.append(np.asarray(obs).shape)
        return predict(obs, deterministic=deterministic)

    team.model.policy.predict = counting
    try:
        obs, _ = env.reset(seed=0)
        team.reset(0)
        held = []
        for _ in range(7):
            ours = {a: o for a, o in obs.items() if a.startswith("blue")}
            actions = team.act(ours)
            held.append((f"blue_{team.attacker}", actions))
            obs, *_ = env.step({**actions})
    finally:
        team.model.policy.predict = predict
    assert calls == [(118 + 14,)] * 3, "decisions at calls 1, 4 and 7 only, from one robot's vector + features"
    me, first = held[0]
    assert all(held[k][0] == me and np.array_equal(first[me], held[k][1][me]) for k in (1, 2))
    assert all(not np.any(a) for who, h in held for name, a in h.items() if name != who), "the others stand still"
    w = env.match.world
    d = np.hypot(*(w.robots[:5, :2] - w.ball[:2]).T)
    assert d[team.attacker] <= d.min() + 0.3  # the robot nearest the ball attacks

    # inside the scripted team (rl+scripted:PATH): the scripted team commands the others, the model the attacker
    from learners.policy import PREFIXES
    from sslenv.policies import make_team

    ctx = TeamContext.from_env(env, "blue")
    hybrid = PREFIXES["rl+scripted"](f"rl+scripted:{path}")(ctx)
    alone, scripted = RLTeam(ctx, path), make_team("scripted", ctx)
    obs, _ = env.reset(seed=3)
    for t in (hybrid, alone, scripted):
        t.reset(3)
    for _ in range(9):
        ours = {a: o for a, o in obs.items() if a.startswith("blue")}
        got, learned, script = hybrid.act(ours), alone.act(ours), scripted.act(ours)
        me = f"blue_{hybrid.attacker}"
        assert hybrid.attacker != 0, "the support team's goalie is never the attacker"
        assert np.array_equal(got[me], learned[me]) if alone.attacker == hybrid.attacker else True
        assert all(np.array_equal(got[a], script[a]) for a in ours if a != me)
        assert any(np.any(got[a]) for a in ours if a != me), "the others play (the scripted team), not parked"
        obs, *_ = env.step({**got})


# ------------------------------------------------------------------------------------------------ kind b


def test_tuned_executor_applies_parameters():
    from learners.tuning import TunedExecutor, TunedShoot, check_params
    from playbook_agent.plays import parse_plays
    from playbook_agent.plays.executor import ExecutorConfig

    play = parse_plays("PLAY T\nAPPLICABLE offense\nROLE 1 shoot\nROLE 2 block 300 700 1\nROLE 3 mark 1\n", "<t>")[0]
    params = check_params({"block_offset": 0.2, "shot_aim_offset": 0.5, "mark_distance": 0.4})
    ex = TunedExecutor.create(play, get_field("cmdragons2002"), ExecutorConfig(), params)
    shoot, block, mark = (ex._tactic_for(rs) for rs in ex.roles)
    assert isinstance(shoot, TunedShoot) and shoot.offset == 0.5
    assert block.dmin == pytest.approx(0.5) and block.dmax == pytest.approx(0.9)
    assert mark.config.mark_distance == 0.4
    # the goalie's parameter moves the default (line) goalie: its spot is goalie_min_x in front of the goal line
    from learners.tuning import _tune_tactic
    from playbook_agent.tactics import make_tactic
    from playbook_agent.tactics.defense import goalie_spot

    field = get_field("cmdragons2002")
    goalie = _tune_tactic(make_tactic("goalie"), check_params({"goalie_min_x": 0.2}))
    x, _ = goalie_spot((0.0, 0.3), (-field.half_length, 0.0), field, goalie.config)
    assert x == pytest.approx(-field.half_length + 0.2)
    with pytest.raises(ValueError, match="unknown tactic parameter"):
        check_params({"aim": 1})
    with pytest.raises(ValueError, match=r"block_offset.*\[-0.1, 0.3\]"):
        check_params({"block_offset": 2.0})


def test_train_params_smoke(tmp_path):
    from learners.games import play_game, register_default_teams
    from learners.policy import register_rl_teams
    from learners.train import train
    from learners.tuning import load_params

    cfg = _cfg(tmp_path, kind="b", opponent="ballchaser", steps=2, population=2, games_per_candidate=1,
               game_seconds=1.5, checkpoint_every=1)  # fmt: skip
    path = train(cfg)
    params = load_params(path)
    assert set(params) >= {"shot_aim_offset", "block_offset"}
    results = json.loads((path.parent / "results.json").read_text())
    assert results["generations"] == 1 and {"default", "learned", "paired_difference"} <= set(results)
    assert (path.parent / "checkpoints" / "params_1.json").is_file()
    assert "score_best" in (path.parent / "progress.csv").read_text()
    register_default_teams()
    register_rl_teams([f"tuned:{path}"])
    assert play_game(f"tuned:{path}", "idle", seconds=1.0, seed=0)["steps"] == 60
    with pytest.raises(FileNotFoundError, match="params.json"):
        load_params(tmp_path / "nope.json")


# ------------------------------------------------------------------------------------------------ kind c


class _FakeTeam:
    ctx = None


def test_bandit_selector_learns_and_keeps_the_interface(tmp_path):
    from learners.selection import BanditSelector

    sel = BanditSelector({"good": 1.0, "bad": 1.0}, team=_FakeTeam(), alpha=0.3, seed=0)
    now = 0.0
    for _ in range(30):
        play = sel.select(["good", "bad"], now)
        now += 3.0
        sel.end(now, "success" if play == "good" else "failure")
        now += 0.5
    picks = [sel.select(["good", "bad"], now + k) for k in range(10)]
    assert picks.count("good") >= 9
    assert sel.weights["good"] > sel.weights["bad"] and sel.history and sel.counts["good"]["success"] > 0
    assert sel.select([], now) is None
    with pytest.raises(ValueError, match="unknown play"):
        sel.select(["ugly"], now)
    # goals are credited by SPEC §14's responsibility rule, as for the weights
    sel.select(["bad"], 100.0)
    assert sel.event("goal", True, 103.0) == "bad"
    sel.save(tmp_path / "s.json", "x")
    other = BanditSelector({"good": 1.0, "bad": 1.0}, team=_FakeTeam())
    assert other.load(tmp_path / "s.json", "x") and np.allclose(other.A["good"], sel.A["good"])
    (tmp_path / "w.json").write_text(json.dumps({"x": {"weights": {"good": 2.0}}}))
    with pytest.raises(ValueError, match="not a bandit selector"):
        other.load(tmp_path / "w.json", "x")


def test_train_selection_smoke_and_team(tmp_path):
    from learners.games import play_game, register_default_teams
    from learners.policy import register_rl_teams
    from learners.train import train

    path = train(_cfg(tmp_path, kind="c", opponent="ballchaser", steps=1, game_seconds=2.0))
    results = json.loads((path.parent / "results.json").read_text())
    assert {"bandit", "weights", "bandit_minus_weights"} <= set(results)
    assert "goal_difference" in (path.parent / "progress.csv").read_text()
    register_default_teams()
    register_rl_teams([f"bandit:{path}"])
    out: dict = {}
    r = play_game(f"bandit:{path}", "ballchaser", seconds=1.0, seed=1, teams_out=out)
    assert r["steps"] == 60 and type(out["blue"].selector).__name__ == "BanditSelector"
    assert r["play_statistics"]["blue"]


# ------------------------------------------------------------------------------------------------ Ray, CLI


def test_ray_games_on_a_local_cluster_match_serial():
    pytest.importorskip("ray", reason="ray is not installed (pip install 'ray>=2.40')")
    import ray

    from learners.games import GameJob
    from learners.ray_eval import ray_session, run_games, summarize
    from learners.tuning import tuned_team

    jobs = [GameJob("scripted", "ballchaser", 2.0, seed=s) for s in range(3)]
    jobs.append(GameJob(tuned_team({"block_offset": 0.1}), "scripted", 1.0, seed=7, tag="tuned"))
    serial = run_games(jobs)
    with ray_session("local", num_cpus=2) as info:
        assert info["startup_s"] > 0
        remote = run_games(jobs, address="local")
    assert not ray.is_initialized()
    key = [(r["score_blue"], r["score_yellow"], r["steps"], r["tag"]) for r in serial]
    assert key == [(r["score_blue"], r["score_yellow"], r["steps"], r["tag"]) for r in remote]
    assert summarize(remote)["games"] == 4


def test_train_cli(tmp_path, capsys):
    from experiments.train_cli import add_train_parser, cmd_train, config_from_args

    parser = argparse.ArgumentParser()
    add_train_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["train", "a", "--steps", "64", "--curriculum", "goalie:1", "--ppo",
                              "n_steps=64,batch_size=64", "--shaping", "ball_progress=0.5", "--log-dir",
                              str(tmp_path), "--ray-address", "local"])  # fmt: skip
    cfg = config_from_args(args)
    assert cfg.kind == "a" and cfg.ppo == {"n_steps": 64, "batch_size": 64}
    assert (cfg.control, cfg.action_repeat, cfg.features, cfg.reference) == ("team", 1, "raw", None)
    more = config_from_args(parser.parse_args(["train", "a", "--control", "attacker", "--action-repeat", "4",
                                               "--features", "egocentric", "--reference", "ballchaser"]))  # fmt: skip
    assert (more.control, more.action_repeat, more.features, more.reference) == ("attacker", 4, "egocentric",
                                                                                 "ballchaser")  # fmt: skip
    assert cfg.reward_shaping == {"ball_progress": 0.5} and cfg.ray_address == "local"
    assert cmd_train(parser.parse_args(["train", "b", "--opponent", "nosuch"])) == 2
    assert "unknown opponent 'nosuch'" in capsys.readouterr().err
    code = cmd_train(parser.parse_args(["train", "c", "--opponent", "pass-denier", "--steps", "1", "--game-seconds",
                                        "1", "--log-dir", str(tmp_path), "--no-progress"]))  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0 and "bandit:" in out and "weights" in out
