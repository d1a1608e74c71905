"""End to end over loopback: the embedded simulator publishes SSL-Vision and referee packets and takes
SSL simulation-protocol (or grSim) commands; teams play it through ExternalSimBackend.

The simulator is stepped in lockstep with the team (the backend's pacer steps it), on one clock (the
simulator's), so a run is deterministic; loopback delivery is immediate, and the tests check that no
datagram was lost. Nothing leaves the machine: multicast goes out on the loopback interface with TTL 0
(unicast when multicast on loopback does not work here).
"""

from __future__ import annotations

import errno
import socket
import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("google.protobuf", reason="the protobuf runtime (hardware extra) is not installed")

import experiments  # noqa: E402, F401  (registers the "playbook" team)
from sslenv.backends import net  # noqa: E402
from sslenv.backends.external import ExternalSimBackend  # noqa: E402
from sslenv.backends.runner import TeamRunner  # noqa: E402
from sslenv.backends.sim import SimBackend, SimulationProtocolServer  # noqa: E402
from sslenv.types import Team  # noqa: E402


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((net.LOOPBACK, 0))
        return s.getsockname()[1]


def _multicast_works() -> bool:
    try:
        with net.UdpReceiver(0, net.VISION_GROUP) as rx, net.UdpSender(net.VISION_GROUP, rx.port) as tx:
            tx.send(b"ping")
            return rx.wait(1.0) and bool(rx.receive())
    except OSError:
        return False


MULTICAST = _multicast_works()


class Loop:
    """An embedded simulator behind the league ports, and an ExternalSimBackend talking to it."""

    def __init__(
        self,
        protocol: str = "simproto",
        multicast: bool = MULTICAST,
        lockstep: bool = True,
        lockstep_wait_s: float = 0.5,
        publish: dict | None = None,
        **sim_kw,
    ):
        # the ports picked here are free when picked, but another socket (the server's own ephemeral ports) may
        # take one before the backend binds it: pick again then (a race of the test, not of the code under test)
        for attempt in range(5):
            try:
                self._open(protocol, multicast, lockstep, lockstep_wait_s, publish, sim_kw)
                return
            except OSError as error:
                if error.errno != errno.EADDRINUSE or attempt == 4:
                    raise

    def _open(self, protocol, multicast, lockstep, lockstep_wait_s, publish, sim_kw) -> None:
        vport, rport = _free_port(), _free_port()
        vgroup = net.VISION_GROUP if multicast else None
        rgroup = net.REFEREE_GROUP if multicast else None
        self.sim = SimBackend(**sim_kw)
        grsim_port = _free_port() if protocol == "grsim" else None
        self.server = SimulationProtocolServer(
            self.sim,
            control_port=0,
            blue_port=0,
            yellow_port=0,
            grsim_port=grsim_port,
            vision=(vgroup or net.LOOPBACK, vport),
            referee=(rgroup or net.LOOPBACK, rport),
            lockstep_wait_s=lockstep_wait_s if lockstep else 0.0,
            **(publish or {}),
        )
        # one clock (the simulator's), the simulator stepped by the team's advance(), and each step's packets
        # awaited (a late loopback delivery must not make a step miss them)
        lock = {
            "clock": lambda: self.server.time,
            "timestamps": "sender",
            "pacer": self.server.step,
            "sync_referee": True,
            "wait_s": 0.5,
        }
        try:
            self.backend = self._backend(protocol, grsim_port, vport, vgroup, rport, rgroup, lockstep, lock)
        except OSError:
            self.server.close()
            raise

    def _backend(self, protocol, grsim_port, vport, vgroup, rport, rgroup, lockstep, lock) -> ExternalSimBackend:
        return ExternalSimBackend(
            protocol,
            control_port=self.server.control_port,
            blue_port=self.server.port("blue"),
            yellow_port=self.server.port("yellow"),
            grsim_port=grsim_port or net.GRSIM_COMMAND_PORT,
            vision_port=vport,
            vision_group=vgroup,
            referee_port=rport,
            referee_group=rgroup,
            field=self.sim.field,
            half_duration_s=self.sim.half_duration_s,
            **(lock if lockstep else {"control_dt": self.sim.control_dt}),
        )

    def close(self) -> None:
        self.backend.close()
        self.server.close()


def _lossless(loop: Loop) -> None:
    assert loop.backend.vision.stats.dropped_total == 0
    assert loop.backend.referee.stats.dropped_total == 0
    assert loop.server.errors == [] and loop.backend.sim_errors == []


# --------------------------------------------------------------------------------------------- the game
def _in_process(seed: int, duration_s: float):
    backend = SimBackend(half_duration_s=300.0)
    return TeamRunner(backend, {"blue": "playbook", "yellow": "idle"}).run(duration_s, seed=seed)


def _over_the_network(seed: int, duration_s: float):
    loop = Loop(half_duration_s=300.0)
    try:
        loop.server.reset(seed)
        runner = TeamRunner(loop.backend, {"blue": "playbook"})  # yellow: no commands (idle)
        result = runner.run(duration_s, seed=seed)
        assert loop.server.received[Team.BLUE] == result.steps  # every command arrived in its step
        assert loop.server.received[Team.YELLOW] == 0
        _lossless(loop)
        return result
    finally:
        loop.close()


def test_playbook_scores_over_the_league_protocols_like_in_process() -> None:
    # two short games: one 30 s game scores 0-2 goals against the idle team, and the float32 packets alone can
    # turn its one goal into none (seed 1 did, after a change to the goalie)
    duration, net_goals = 30.0, 0
    for seed in (1, 2):
        net_result = _over_the_network(seed, duration)
        local = _in_process(seed, duration)
        assert net_result.sim_time_s == pytest.approx(duration, abs=0.02)
        net_goals += net_result.score_blue
        # the same team in the same world: only float32 packets and the ball-in-play detection differ
        assert abs(net_result.score_blue - local.score_blue) <= 2, (net_result.goals, local.goals)
    assert net_goals >= 1


@pytest.mark.slow
def test_playbook_long_game_over_the_league_protocols() -> None:
    duration = 120.0
    totals_net = totals_local = 0
    for seed in (0, 1, 2):
        totals_net += _over_the_network(seed, duration).score_blue
        totals_local += _in_process(seed, duration).score_blue
    assert totals_net >= 6
    assert abs(totals_net - totals_local) <= max(3, 0.35 * totals_local), (totals_net, totals_local)


# --------------------------------------------------------------------------------------------- equivalence
class FramesProbe:
    """A frames team that stands still and keeps what it saw."""

    observation = "frames"

    def __init__(self, context) -> None:
        self.views = []

    def reset(self, seed=None) -> None:
        self.views = []

    def act(self, observations):
        self.views.append(next(iter(observations.values())))
        return {a: np.zeros(5, dtype=np.float32) for a in observations}


def test_observations_over_the_wire_equal_the_environments() -> None:
    """Vector observations and raw frames received over UDP are the embedded simulator's own (float32)."""
    loop = Loop(realism="realistic")  # 60 Hz, jitter, several frames per step at times
    try:
        loop.server.reset(3)
        runner = TeamRunner(loop.backend, {"blue": "ballchaser", "yellow": FramesProbe})
        runner.reset(3, reset_backend=False)
        from sslenv.soccer.observation import ObservationBuilder

        sim = loop.sim
        specs = sim.blue_specs + sim.yellow_specs
        local = ObservationBuilder(sim.field, sim.n_blue, sim.n_yellow, np.array([s.is_diff for s in specs]), 300.0)
        layout = local.layouts[Team.BLUE]
        block = slice(0, layout.slices["game"].start)  # robots and ball (the game block has ball_in_play)
        frames_seen = 0
        for _ in range(300):
            for vf in sim.match.frames:
                local.update_frame(vf)
            expected = local.build(sim.time, sim.match.referee.raw_state, sim.match.referee.time_left)
            got = runner.observations(Team.BLUE)
            for i, agent in enumerate(runner.contexts[Team.BLUE].agents):
                np.testing.assert_allclose(got[agent][block], expected[i][block], atol=2e-5, err_msg=agent)
            view = runner.policies[Team.YELLOW].views[-1] if runner.policies[Team.YELLOW].views else None
            if view is not None:
                assert view.time == pytest.approx(sim.time - sim.control_dt)
            truth = [f.to_detection_frame(sim.n_blue) for f in sim.match.frames]
            received = runner.observation.frames
            assert [f.frame_number for f in received] == [f.frame_number for f in truth]
            for a, b in zip(received, truth):
                assert a.t_capture == b.t_capture and a.camera_id == b.camera_id
                for ra, rb in zip(a.robots_blue + a.robots_yellow, b.robots_blue + b.robots_yellow):
                    assert ra.robot_id == rb.robot_id
                    assert (ra.x, ra.y) == pytest.approx((rb.x, rb.y), abs=2e-6)
            frames_seen += len(received)
            runner.step()
        assert frames_seen > 250
        _lossless(loop)
    finally:
        loop.close()


# --------------------------------------------------------------------------------------------- protocols
def test_grsim_protocol_commands_and_replacements() -> None:
    loop = Loop("grsim")
    try:
        loop.server.reset(0, command="FORCE_START")
        runner = TeamRunner(loop.backend, {"blue": "ballchaser"})
        runner.reset(0, reset_backend=False)
        loop.backend.teleport({(Team.BLUE, 0): (-0.8, 0.4, 0.0)}, (0.6, -0.3, 0.0, 0.0))
        runner.step()
        w = loop.sim.match.world
        assert w.robots[0, :2] == pytest.approx((-0.8, 0.4), abs=0.02)
        closest = np.inf
        for _ in range(120):
            runner.step()
            closest = min(closest, w.ball_distance[: loop.sim.n_blue].min())
        assert loop.server.received[Team.BLUE] >= 120
        assert closest < 0.15  # the chasers (1.5 m away at the start) reached the ball
        _lossless(loop)
    finally:
        loop.close()


def test_simulation_protocol_teleport_and_responses() -> None:
    loop = Loop(lockstep_wait_s=0.0)
    try:
        loop.server.reset(0)
        loop.backend.reset(robots={(Team.YELLOW, 2): (1.0, -0.5, 1.5)}, ball=(0.3, 0.2, 0.0, 0.0))
        loop.server.step()
        w = loop.sim.match.world
        i = loop.sim.n_blue + 2
        assert w.robots[i, :3] == pytest.approx((1.0, -0.5, 1.5), abs=0.02)
        assert w.ball[:2] == pytest.approx((0.3, 0.2), abs=0.02)
        loop.backend.send("yellow", np.tile([0.5, 0.0, 0.0, 0.0, 0.0], (5, 1)))
        loop.server.step()
        loop.backend.frames()
        assert loop.backend.responses == 2  # one SimulatorResponse, one RobotControlResponse
        # a robot keeps its command until the timeout, then stops
        for _ in range(int(loop.server.command_timeout_s / loop.sim.control_dt) + 5):
            loop.server.step()
        assert not loop.server._held[Team.YELLOW].any()
    finally:
        loop.close()


@given(st.lists(st.binary(max_size=600), min_size=1, max_size=20))
@settings(max_examples=25, deadline=None)
def test_fuzzed_command_datagrams_never_break_the_server(datagrams: list[bytes]) -> None:
    loop = Loop(multicast=False, lockstep_wait_s=0.0)
    try:
        loop.server.reset(0)
        targets = [loop.server.control_port, loop.server.port("blue"), loop.server.port("yellow")]
        with net.UdpSender(net.LOOPBACK, targets[0]) as a, net.UdpSender(net.LOOPBACK, targets[1]) as b:
            for k, data in enumerate(datagrams):
                (a if k % 2 else b).send(data)
        loop.server.wait(0.2)
        loop.server.step()
        loop.server.step()
        stats = [loop.server.control.stats, loop.server.ports[Team.BLUE].stats]
        assert sum(s.received for s in stats) == len(datagrams)
        assert sum(s.accepted + s.dropped_total for s in stats) == len(datagrams)
    finally:
        loop.close()


def test_real_time_server_and_client() -> None:
    """Not lockstep: the server runs in real time in a thread, the team on its own clock."""
    loop = Loop(lockstep=False)
    try:
        loop.server.reset(0, command="FORCE_START")
        thread = threading.Thread(target=loop.server.run, kwargs={"duration_s": 1.5}, daemon=True)
        thread.start()
        runner = TeamRunner(loop.backend, {"blue": "ballchaser"})
        runner.reset(0)
        wall = time.monotonic()
        frames = 0
        while time.monotonic() - wall < 1.0:
            frames += len(runner.step().frames)
        thread.join(5.0)
        assert not thread.is_alive()
        assert frames >= 10 and loop.server.received[Team.BLUE] >= 10
        assert loop.backend.vision.stats.dropped["parse"] == 0
    finally:
        loop.close()


def test_several_cameras_are_merged_into_one_frame_per_instant() -> None:
    """Division B's two cameras: one packet per camera strip (robots in the overlap seen twice), merged."""
    loop = Loop(field="division_b", realism="ideal", publish={"split_cameras": True})
    try:
        loop.server.reset(0)
        runner = TeamRunner(loop.backend, {"blue": "ballchaser"})
        runner.reset(0, reset_backend=False)
        n = loop.sim.n_blue + loop.sim.n_yellow
        for _ in range(30):
            obs = runner.step()
            assert sorted({f.camera_id for f in obs.frames}) == [0, 1]
            assert len(obs.vision) == 1 and obs.vision[0].robot_seen.sum() == n
            truth = loop.sim.match.world.robots
            np.testing.assert_allclose(obs.vision[0].robot_pose[:, :2], truth[:, :2], atol=1e-5)
        _lossless(loop)
    finally:
        loop.close()
