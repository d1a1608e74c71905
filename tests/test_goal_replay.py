"""Goal replays (experiments.goal_replay): team-frame labels turned into the league frame, the pictures
written at goals, and play_match's goal_frames option."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from experiments.goal_replay import GoalReplay
from playbook_agent.motion import MotionTarget
from playbook_agent.skills import MotionRequest
from sslenv.field import get_field
from sslenv.types import Team


def _world(t: float) -> SimpleNamespace:
    robots = np.array([[-1.0 + 0.1 * t, 0.2, 0.0, 0, 0, 0], [1.0, -0.3, np.pi, 0, 0, 0]], dtype=float)
    return SimpleNamespace(ball=np.array([0.1 * t, 0.0, 0.0, 0.0]), robots=robots)


def test_labels_are_turned_into_the_league_frame_and_history_is_bounded(tmp_path):
    field = get_field("cmdragons2002")
    replay = GoalReplay(tmp_path / "frames", field, n_blue=1, seconds=2.0, panels=4)
    blue = SimpleNamespace(
        requests={0: MotionRequest(MotionTarget(0.5, 0.25, 0.0), label="block")},
        executor=SimpleNamespace(play=SimpleNamespace(name="Two Blockers")),
    )
    yellow = SimpleNamespace()  # a team that tells nothing
    teams = {Team.BLUE: blue, Team.YELLOW: yellow}
    signs = {Team.BLUE: -1.0, Team.YELLOW: 1.0}  # blue defends +x: its frame is turned by 180°
    for k in range(600):  # 10 s at 60 Hz
        replay.record(k / 60.0, _world(k / 60.0), teams, signs)
    history = list(replay._history)
    assert history[-1].time == pytest.approx(599 / 60.0)
    assert history[0].time >= 599 / 60.0 - 3.0 - 1e-9, "only the replay's seconds plus one are kept"
    label, target = history[-1].labels[0]
    assert label == "block" and target == pytest.approx((-0.5, -0.25))
    assert 1 not in history[-1].labels and history[-1].plays == {"blue": "Two Blockers"}
    path = replay.goal("yellow", signs)
    assert path is not None and path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.name.startswith("goal_01_yellow_") and replay.written == [path]
    assert replay.goal("blue", signs).name.startswith("goal_02_blue_")


def test_bad_arguments_are_rejected(tmp_path):
    field = get_field("cmdragons2002")
    with pytest.raises(ValueError, match="seconds must be > 0"):
        GoalReplay(tmp_path, field, 5, seconds=0.0)
    with pytest.raises(ValueError, match="panels must be an int in 1..12"):
        GoalReplay(tmp_path, field, 5, panels=0)
    assert GoalReplay(tmp_path, field, 5).goal("blue", {}) is None  # nothing recorded yet: no picture


def test_play_match_writes_one_replay_per_goal(tmp_path):
    from experiments.match import play_match

    result = play_match("ballchaser", "idle", minutes=0.5, seed=2, progress=False, goal_frames=tmp_path / "g")
    goals = [e for _, e in result.events if e.startswith("goal_")]
    assert goals, "the ball-chaser scores on the idle team in 30 s"
    assert len(result.goal_frames) == len(goals)
    assert all(p.endswith(".png") and (tmp_path / "g").joinpath(p.split("/")[-1]).is_file() for p in result.goal_frames)
    assert [p.split("_")[2] for p in (x.split("/")[-1] for x in result.goal_frames)] == [g[5:] for g in goals]
