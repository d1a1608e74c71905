"""The soccer environment's own behaviour: determinism, observations and their decoder, team frames,
actions, rewards, episodes, reset options and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslenv import ssl_soccer_v0
from sslenv.policies import TeamContext, make_team
from sslenv.soccer.observation import TeamCommand
from sslenv.types import Team


def _rollout(seed: int, steps: int = 300, **kwargs):
    env = ssl_soccer_v0.parallel_env(**kwargs)
    obs, _ = env.reset(seed=seed)
    teams = {t: make_team("scripted", TeamContext.from_env(env, t)) for t in Team}
    for p in teams.values():
        p.reset(seed)
    trace = []
    for _ in range(steps):
        actions = {}
        for t, p in teams.items():
            actions.update(p.act({a: o for a, o in obs.items() if a.startswith(t.value)}))
        obs, rewards, terms, truncs, _ = env.step({a: actions[a] for a in env.agents})
        trace.append((np.stack([obs[a] for a in env.possible_agents]), tuple(rewards.values())))
        if not env.agents:
            break
    return trace


@pytest.mark.parametrize("realism", ["cmdragons2002", "realistic"])
def test_same_seed_gives_identical_episode(realism):
    a = _rollout(7, realism=realism)
    b = _rollout(7, realism=realism)
    assert len(a) == len(b)
    for (oa, ra), (ob, rb) in zip(a, b):
        assert np.array_equal(oa, ob)
        assert ra == rb
    c = _rollout(8, realism=realism)
    assert any(not np.array_equal(x[0], y[0]) for x, y in zip(a, c)), "a different seed must change the noise"


def test_reset_without_seed_continues_the_stream():
    env = ssl_soccer_v0.parallel_env()
    first, _ = env.reset(seed=3)
    second, _ = env.reset()
    env2 = ssl_soccer_v0.parallel_env()
    again, _ = env2.reset(seed=3)
    assert np.array_equal(first["blue_0"], again["blue_0"])
    # the second episode draws fresh noise from the seeded stream: still reproducible
    again2, _ = env2.reset()
    assert np.array_equal(second["blue_1"], again2["blue_1"])


def test_observations_are_finite_and_inside_their_space_under_random_play():
    env = ssl_soccer_v0.parallel_env(field="division_b", realism="realistic", max_cycles=600)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    while env.agents:
        for a, o in obs.items():
            assert o.dtype == np.float32 and np.isfinite(o).all()
            assert env.observation_space(a).contains(o)
        obs, *_ = env.step({a: rng.uniform(-1, 1, 5) for a in env.agents})


def test_truth_observation_decodes_to_the_true_state_in_the_team_frame():
    env = ssl_soccer_v0.parallel_env(observe="truth")
    env.reset(
        seed=0, options={"robots": {"blue_2": (0.5, -0.3, 0.4), "yellow_1": (-0.6, 0.2, 2.0)}, "ball": (0.3, 0.25)}
    )
    obs, *_ = env.step({})
    w = env.match.world
    blue = env.decode("blue_2", obs["blue_2"])
    assert blue.ego.x == pytest.approx(w.robots[2, 0], abs=1e-5)
    assert blue.ego.y == pytest.approx(w.robots[2, 1], abs=1e-5)
    assert blue.ball.x == pytest.approx(w.ball[0], abs=1e-5)
    assert blue.own[2] == blue.ego
    assert blue.game.command is TeamCommand.OUR_KICKOFF
    # yellow defends +x: it sees the world rotated by pi, its own robot 1 included
    yellow = env.decode("yellow_1", obs["yellow_1"])
    y1 = w.robots[env.n_blue + 1]
    assert yellow.ego.x == pytest.approx(-y1[0], abs=1e-5)
    assert yellow.ego.y == pytest.approx(-y1[1], abs=1e-5)
    heading = math.atan2(math.sin(y1[2] + math.pi), math.cos(y1[2] + math.pi))
    assert math.isclose(math.cos(yellow.ego.orientation - heading), 1.0, abs_tol=1e-5)
    assert yellow.ball.x == pytest.approx(-w.ball[0], abs=1e-5)
    assert yellow.game.command is TeamCommand.THEIR_KICKOFF
    assert yellow.opponents[2].x == pytest.approx(-w.robots[2, 0], abs=1e-5)


def test_decoder_rejects_wrong_sizes_and_ids():
    env = ssl_soccer_v0.parallel_env()
    obs, _ = env.reset(seed=0)
    layout = env.layout("blue")
    with pytest.raises(ValueError, match="shape"):
        layout.decode(obs["blue_0"][:-1], 0)
    with pytest.raises(ValueError, match="robot_index"):
        layout.decode(obs["blue_0"], 9)


def test_goal_reward_and_end_on_goal():
    env = ssl_soccer_v0.parallel_env(end_on_goal=True, observe="truth")
    env.reset(
        seed=0,
        options={"ball": (1.2, 0.0, 3.0, 0.0), "command": "FORCE_START", "robots": {"yellow_0": (0.0, 1.0, 0.0)}},
    )
    for _ in range(120):
        _, rewards, terms, _, infos = env.step({})
        if any(terms.values()):
            break
    assert all(terms.values())
    assert rewards["blue_0"] == 1.0 and rewards["yellow_3"] == -1.0
    assert "goal_blue" in infos["blue_0"]["events"]
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_max_cycles_truncates():
    env = ssl_soccer_v0.parallel_env(max_cycles=5)
    env.reset(seed=0)
    for _ in range(5):
        _, _, terms, truncs, _ = env.step({})
    assert all(truncs.values()) and not any(terms.values())


def test_shaping_terms_reported_and_weighted():
    env = ssl_soccer_v0.parallel_env(observe="truth", reward_shaping={"ball_progress": 10.0})
    env.reset(seed=0, options={"ball": (0.0, 0.5, 1.0, 0.0), "command": "FORCE_START"})
    _, rewards, _, _, infos = env.step({})
    progress = infos["blue_0"]["shaping"]["ball_progress"]
    assert progress > 0  # the ball rolls toward yellow's goal (+x)
    assert infos["yellow_0"]["shaping"]["ball_progress"] == pytest.approx(-progress)
    assert rewards["blue_0"] == pytest.approx(10.0 * progress)
    assert set(infos["blue_0"]["shaping"]) == {"ball_progress", "ball_approach", "kicks"}


def test_missing_agents_stand_still_and_velocity_action_scales():
    env = ssl_soccer_v0.parallel_env(realism="ideal")
    env.reset(seed=0, options={"command": "FORCE_START"})
    start = env.match.world.robots.copy()
    for _ in range(60):
        env.step({"blue_1": np.array([1.0, 0.0, 0.0, 0.0, 0.0])})
    w = env.match.world
    moved = np.hypot(*(w.robots[:, 0:2] - start[:, 0:2]).T)
    assert moved[1] > 0.5  # 1 s at up to 2 m/s, accelerating at 3.5 m/s²
    assert np.delete(moved, 1).max() < 1e-6
    speed = math.hypot(w.robots[1, 3], w.robots[1, 4])
    assert speed == pytest.approx(env.specs[1].max_speed, rel=0.02)


def test_wheel_action_mode_drives_the_robot():
    env = ssl_soccer_v0.parallel_env(realism="ideal", action_mode="wheels", blue_robots="diff")
    env.reset(seed=0, options={"command": "FORCE_START", "robots": {"blue_1": (0.0, -0.8, 0.0)}})
    for _ in range(30):
        obs, *_ = env.step({"blue_1": np.array([0.5, 0.5, 0.0, 0.0, 0.0, 0.0])})  # both wheels forward
    w = env.match.world
    assert w.robots[1, 0] > 0.1 and abs(w.robots[1, 1] + 0.8) < 0.01
    for _ in range(30):
        env.step({"blue_1": np.array([-0.5, 0.5, 0.0, 0.0, 0.0, 0.0])})  # spin in place
    assert abs(w.robots[1, 5]) > 1.0
    assert env.action_space("blue_1").shape == (6,)


@pytest.mark.parametrize(
    "action, message",
    [
        (np.array([0.0, 0.0, np.nan, 0.0, 0.0]), "not finite"),
        (np.array([0.0, np.inf, 0.0, 0.0, 0.0]), "not finite"),
        (np.zeros(4), "shape"),
        (np.zeros((1, 5)), "shape"),
        ([0.0, 0.0], "shape"),
    ],
)
def test_bad_actions_raise_clear_errors(action, message):
    env = ssl_soccer_v0.parallel_env()
    env.reset(seed=0)
    actions = {a: np.zeros(5) for a in env.agents}
    actions["blue_2"] = action
    with pytest.raises(ValueError, match=message) as info:
        env.step(actions)
    assert "blue_2" in str(info.value)


def test_out_of_range_actions_are_clipped():
    env = ssl_soccer_v0.parallel_env(realism="ideal")
    env.reset(seed=0, options={"command": "FORCE_START"})
    for _ in range(90):
        env.step({"blue_1": np.array([50.0, 0.0, 0.0, 0.0, 0.0])})
    v = math.hypot(*env.match.world.robots[1, 3:5])
    assert v <= env.specs[1].max_speed + 1e-9


def test_unknown_and_finished_agents_rejected():
    env = ssl_soccer_v0.parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="unknown agent"):
        env.step({"red_0": np.zeros(5)})
    with pytest.raises(ValueError, match="unknown agent"):
        env.action_space("blue_9")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"field": "division_c"}, "unknown field preset"),
        ({"realism": "perfect"}, "unknown realism preset"),
        ({"observe": "frames!"}, "unknown observe mode"),
        ({"action_mode": "torque"}, "unknown action_mode"),
        ({"render_mode": "ascii"}, "unknown render_mode"),
        ({"blue_robots": "hover"}, "unknown team preset"),
        ({"max_cycles": 0}, "max_cycles"),
        ({"reward_shaping": {"possession": 1.0}}, "unknown reward_shaping"),
    ],
)
def test_bad_constructor_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ssl_soccer_v0.parallel_env(**kwargs)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"robots": {"blue_0": (5.0, 0.0, 0.0)}}, "outside the field"),
        ({"ball": (0.0, 3.0)}, "outside the field"),
        ({"ball": (0.0, float("nan"))}, "finite"),
        ({"robots": {"blue_7": (0.0, 0.0, 0.0)}}, "unknown agent"),
        ({"robots": {"blue_0": (0.0, 0.0)}}, "pose"),
        ({"command": "KICK_NOW"}, "unknown referee command"),
        ({"kickoff": "green"}, "unknown team"),
        ({"formation": "diamond"}, "unknown formation"),
    ],
)
def test_bad_reset_options(options, message):
    env = ssl_soccer_v0.parallel_env()
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


def test_random_formation_places_everyone_legally():
    env = ssl_soccer_v0.parallel_env(field="division_b")
    env.reset(seed=4, options={"formation": "random"})
    w = env.match.world
    pos = w.robots[:, 0:2]
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() > 0.18
    assert (np.abs(pos[:, 0]) < env.field.half_length).all() and (np.abs(pos[:, 1]) < env.field.half_width).all()
    assert env.match.referee.state.command.name == "FORCE_START"


def test_diffbots_ignore_lateral_commands_in_the_env():
    env = ssl_soccer_v0.parallel_env(realism="ideal", blue_robots="mixed")
    env.reset(seed=0, options={"command": "FORCE_START", "robots": {"blue_1": (0.0, -0.8, 0.0)}})
    assert env.specs[1].is_diff
    for _ in range(60):
        env.step({"blue_1": np.array([0.0, 1.0, 0.0, 0.0, 0.0])})
    assert np.hypot(env.match.world.robots[1, 0], env.match.world.robots[1, 1] + 0.8) < 0.01


def test_state_is_the_global_truth():
    env = ssl_soccer_v0.parallel_env()
    env.reset(seed=0)
    s = env.state()
    assert s.shape == env.state_space.shape
    assert s[-4] == pytest.approx(env.match.world.ball[0])


def test_same_seed_same_match_across_processes_and_hash_seeds():
    """Determinism must not hang on the interpreter's string-hash seed or on memory layout."""
    import os
    import subprocess
    import sys

    code = (
        "from experiments.match import play_match; "
        "r = play_match(blue='scripted', yellow='ballchaser', minutes=0.5, seed=11, progress=False); "
        "print(r.score_blue, r.score_yellow, r.kicks, r.events)"
    )
    outputs = set()
    for hash_seed in ("1", "2", "3"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
        outputs.add(result.stdout)
    assert len(outputs) == 1, outputs


def test_frame_observations_carry_delayed_detections_and_the_referee_state():
    env = ssl_soccer_v0.parallel_env(observe={"blue": "frames"}, realism="cmdragons2002")
    obs, _ = env.reset(seed=5, options={"command": "FORCE_START"})
    history = {}
    seen_frames = 0
    for _ in range(60):
        obs, *_ = env.step({"yellow_1": np.array([0.8, 0.0, 0.0, 0.0, 0.0])})
        history[round(env.match.time, 6)] = env.match.world.robots[env.n_blue + 1, 0:2].copy()
        view = obs["blue_0"]
        assert view is obs["blue_4"] and view.team is Team.BLUE
        assert view.referee.command.name == "FORCE_START"
        assert obs["yellow_0"].shape == env.observation_space("yellow_0").shape
        for frame in view.frames:
            seen_frames += 1
            assert frame.t_sent - frame.t_capture == pytest.approx(0.100, abs=1e-9)
            truth = history.get(round(frame.t_capture, 6))
            det = {r.robot_id: r for r in frame.robots_yellow}
            if truth is not None and 1 in det:
                assert math.hypot(det[1].x - truth[0], det[1].y - truth[1]) < 0.02
    assert 20 <= seen_frames <= 31  # 30 Hz for 1 s, minus the first 0.1 s of latency


def test_vector_and_truth_cannot_be_mixed():
    with pytest.raises(ValueError, match="cannot be mixed"):
        ssl_soccer_v0.parallel_env(observe={"blue": "vector", "yellow": "truth"})
    from sslenv.wrappers import SingleTeamEnv

    with pytest.raises(ValueError, match="vector observations"):
        SingleTeamEnv(team="blue", observe="frames")


def test_tracked_observations_are_closer_to_the_truth_than_raw_finite_differences():
    """observe="tracked": the tracker's velocities beat the raw vector's finite differences, and its positions
    are predicted through the latency instead of being 100 ms old."""
    errors = {}
    for mode in ("vector", "tracked"):
        env = ssl_soccer_v0.parallel_env(observe=mode, realism="cmdragons2002")
        obs, _ = env.reset(seed=9, options={"command": "FORCE_START"})
        rng = np.random.default_rng(1)
        pos, vel = [], []
        action = np.zeros(5)
        for k in range(360):
            if k % 30 == 0:
                action = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3), 0, 0])
            obs, *_ = env.step({"blue_2": action})
            if k < 60:
                continue
            d = env.decode("blue_2", obs["blue_2"]).ego
            x, y, _, vx, vy, _ = env.match.world.robots[2]
            pos.append(math.hypot(d.x - x, d.y - y))
            vel.append(math.hypot(d.vx - vx, d.vy - vy))
        errors[mode] = (float(np.sqrt(np.mean(np.square(pos)))), float(np.sqrt(np.mean(np.square(vel)))))
    assert errors["tracked"][0] < errors["vector"][0] / 2, errors
    assert errors["tracked"][1] < errors["vector"][1], errors
