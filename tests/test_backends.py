"""The backend interface: the embedded simulator and the team runner reproduce the environment exactly; the
real-world backend commands a radio link; pacing and argument checks."""

from __future__ import annotations

import numpy as np
import pytest

from sslenv.backends.base import check_rows
from sslenv.backends.runner import TeamRunner
from sslenv.backends.sim import SimBackend
from sslenv.policies import TeamContext, make_team
from sslenv.soccer.env import SSLSoccerEnv, TeamFrames
from sslenv.types import BallDetection, DetectionFrame, RefereeCommand, RefereeState, RobotDetection, Team


class RecordingFramesTeam:
    """A frames team that stands still and keeps what it saw."""

    observation = "frames"

    def __init__(self, context: TeamContext) -> None:
        self.context = context
        self.views: list[TeamFrames] = []

    def reset(self, seed: int | None = None) -> None:
        self.views = []

    def act(self, observations: dict) -> dict:
        self.views.append(next(iter(observations.values())))
        return {a: np.zeros(5, dtype=np.float32) for a in observations}


def _env_states(blue: str, yellow_factory, steps: int, seed: int) -> tuple[list[np.ndarray], object]:
    env = SSLSoccerEnv(observe={"blue": "vector", "yellow": "frames"})
    teams = {
        Team.BLUE: make_team(blue, TeamContext.from_env(env, Team.BLUE)),
        Team.YELLOW: yellow_factory(TeamContext.from_env(env, Team.YELLOW)),
    }
    teams[Team.BLUE].reset(seed + 1)
    teams[Team.YELLOW].reset(seed + 2)
    obs, _ = env.reset(seed=seed)
    states = []
    for _ in range(steps):
        actions = {}
        for team, policy in teams.items():
            actions.update(policy.act({a: o for a, o in obs.items() if a.startswith(team.value)}))
        obs, *_ = env.step(actions)
        states.append(env.state())
    return states, teams[Team.YELLOW]


def test_sim_backend_and_runner_reproduce_the_environment() -> None:
    steps, seed = 240, 5
    env_states, env_yellow = _env_states("ballchaser", RecordingFramesTeam, steps, seed)
    backend = SimBackend()
    runner = TeamRunner(backend, {"blue": "ballchaser", "yellow": RecordingFramesTeam})
    runner.reset(seed)
    for k in range(steps):
        runner.step()
        w = backend.match.world
        state = np.concatenate([w.robots.ravel(), w.ball]).astype(np.float32)
        np.testing.assert_array_equal(state, env_states[k], err_msg=f"step {k}")
    views = runner.policies[Team.YELLOW].views
    assert len(views) == len(env_yellow.views) == steps
    for a, b in zip(views, env_yellow.views):
        assert a.frames == b.frames and a.referee == b.referee and a.time == b.time


def test_runner_checks_actions() -> None:
    runner = TeamRunner(SimBackend(), {"blue": "idle"})
    runner.reset(0)
    with pytest.raises(ValueError, match="unknown agent"):
        runner.command_rows(Team.BLUE, {"yellow_0": np.zeros(5)})
    with pytest.raises(ValueError, match="shape"):
        runner.command_rows(Team.BLUE, {"blue_0": np.zeros(4)})
    with pytest.raises(ValueError, match="finite"):
        runner.command_rows(Team.BLUE, {"blue_0": np.full(5, np.nan)})
    rows = runner.command_rows(Team.BLUE, {"blue_1": np.array([2.0, -2.0, 0.5, -1.0, 0.5])})
    spec = runner.backend.blue_specs[1]
    np.testing.assert_allclose(rows[1], [spec.max_speed, -spec.max_speed, 0.5 * spec.peak_angular_speed, 0.0, 0.5])
    assert not rows[0].any()


def test_sim_backend_teleport_and_checks() -> None:
    sim = SimBackend()
    sim.reset(0)
    assert sim.teleport({(Team.YELLOW, 1): (0.5, 0.5, 1.0)}, (0.1, 0.2)) == []
    w = sim.match.world
    np.testing.assert_allclose(w.robots[sim.n_blue + 1, :3], [0.5, 0.5, 1.0])
    np.testing.assert_allclose(w.ball[:2], [0.1, 0.2])
    assert sim.teleport({(Team.BLUE, 0): (50.0, 0.0, 0.0)}, (99.0, 0.0)) == [
        "TELEPORT_ROBOT_REJECTED",
        "TELEPORT_BALL_REJECTED",
    ]
    with pytest.raises(ValueError, match="shape"):
        sim.send("blue", np.zeros((2, 5)))
    with pytest.raises(ValueError):
        check_rows([[0, 0, 0, np.inf, 0]], 1)


def test_real_time_pacer_keeps_the_period() -> None:
    pytest.importorskip("google.protobuf")
    from sslenv.backends.external import RealTimePacer

    now = [0.0]
    slept = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    pacer = RealTimePacer(0.01, clock=lambda: now[0], sleep=sleep)
    pacer()
    now[0] += 0.004  # the work of a period
    pacer()
    assert slept == pytest.approx([0.01, 0.006])
    now[0] += 0.05  # late: no burst of catch-up ticks
    pacer()
    assert pacer.late == 1


class FakeRadio:
    def __init__(self) -> None:
        self.sent: list[tuple[np.ndarray, list[int]]] = []
        self.referee: list[RefereeCommand] = []
        self.closed = False

    def send(self, rows: np.ndarray, robot_ids: list[int] | None = None) -> bool:
        self.sent.append((np.array(rows), list(robot_ids or [])))
        return True

    def follow_referee(self, state: RefereeState) -> bool:
        self.referee.append(state.command)
        return False

    def close(self) -> None:
        self.closed = True


def test_real_world_backend_drives_the_radio() -> None:
    pytest.importorskip("google.protobuf")
    from sslenv.backends import net
    from sslenv.backends.external import RealWorldBackend

    radio = FakeRadio()
    backend = RealWorldBackend(
        radio,
        team="yellow",
        vision_port=0,
        vision_group=None,
        referee_port=0,
        referee_group=None,
        robot_ids={Team.YELLOW: (4, 5, 6, 7, 8)},
        pacer=lambda: None,
        wait_s=0.2,
    )
    vision = net.VisionPublisher(net.LOOPBACK, backend.vision.port)
    referee = net.RefereePublisher(net.LOOPBACK, backend.referee.port)
    try:
        runner = TeamRunner(backend, {"yellow": "ballchaser"})
        runner.reset(0)
        yellow = tuple(RobotDetection(4 + k, 0.2 * k, -0.5, 0.0) for k in range(5))
        vision.publish(DetectionFrame(1, 0.0, 0.0, 0, (BallDetection(0.5, 0.5),), (), yellow))
        referee.publish(RefereeState(command=RefereeCommand.HALT), 0.0)
        obs = runner.step()
        assert [r.robot_id for r in obs.frames[0].robots_yellow] == [0, 1, 2, 3, 4]  # league ids → indices
        assert obs.referee.command is RefereeCommand.HALT and radio.referee[-1] is RefereeCommand.HALT
        runner.step()
        rows, ids = radio.sent[-1]
        assert rows.shape == (5, 5) and ids == [4, 5, 6, 7, 8]
        with pytest.raises(ValueError, match="commands the yellow robots"):
            backend.send("blue", np.zeros((5, 5)))
    finally:
        vision.close()
        referee.close()
        backend.close()
    assert radio.closed


def test_real_world_backend_opens_a_radio_link_on_a_serial_port() -> None:
    pytest.importorskip("google.protobuf")
    pytest.importorskip("serial")
    from sslenv.backends.external import RealWorldBackend

    backend = RealWorldBackend(serial="loop://", vision_port=0, vision_group=None, referee_port=None)
    try:
        assert type(backend.radio).__name__ == "RadioLink"
        backend.send("blue", np.zeros((5, 5)))
    finally:
        backend.close()
