"""Receivers, publishers and what the network backends build on: multicast and unicast on loopback, frame
merging, timestamps, drop counting, fuzzing. Nothing here leaves the machine."""

from __future__ import annotations

import math
import socket
import time

import numpy as np
import pytest

pytest.importorskip("google.protobuf", reason="the protobuf runtime (hardware extra) is not installed")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from sslenv.backends import net  # noqa: E402
from sslenv.backends.base import RefereeTracker, VisionAssembler  # noqa: E402
from sslenv.field import get_field  # noqa: E402
from sslenv.protocols import league  # noqa: E402
from sslenv.types import (  # noqa: E402
    BallDetection,
    DetectionFrame,
    RefereeCommand,
    RefereeState,
    RobotDetection,
    Stage,
    Team,
)


def _frame(number: int = 1, t: float = 10.0, camera: int = 0, x: float = 0.5, robots: int = 2) -> DetectionFrame:
    blue = tuple(RobotDetection(i, x + 0.3 * i, 0.1, 0.2, 0.9) for i in range(robots))
    return DetectionFrame(number, t, t + 0.01, camera, (BallDetection(x, -0.2, 0.95),), blue, ())


def _multicast_works() -> bool:
    try:
        with net.UdpReceiver(0, net.VISION_GROUP) as rx, net.UdpSender(net.VISION_GROUP, rx.port) as tx:
            tx.send(b"ping")
            return rx.wait(1.0) and bool(rx.receive())
    except OSError:
        return False


MULTICAST = _multicast_works()


def _wait_poll(receiver: net.VisionReceiver | net.RefereeReceiver, n: int = 1, timeout: float = 2.0) -> list:
    got: list = []
    end = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < end:
        receiver.wait(0.05)
        got.extend(receiver.poll())
    return got


# --------------------------------------------------------------------------------------------- sockets
@pytest.mark.skipif(not MULTICAST, reason="multicast on the loopback interface does not work here")
def test_vision_multicast_on_loopback() -> None:
    with net.VisionReceiver(0, net.VISION_GROUP, timestamps="sender") as rx:
        pub = net.VisionPublisher(net.VISION_GROUP, rx.port)
        try:
            pub.publish(_frame(3), get_field("division_b"))
            (got,) = _wait_poll(rx)
        finally:
            pub.close()
        assert got.frame_number == 3 and got.robots_blue[1].x == pytest.approx(0.8)
        assert rx.geometry == get_field("division_b")
        assert rx.stats.accepted == 1 and rx.stats.dropped_total == 0


@pytest.mark.skipif(not MULTICAST, reason="multicast on the loopback interface does not work here")
def test_referee_multicast_on_loopback() -> None:
    state = RefereeState(command=RefereeCommand.NORMAL_START, stage=Stage.NORMAL_SECOND_HALF, score_yellow=2)
    with net.RefereeReceiver(0, net.REFEREE_GROUP, timestamps="sender") as rx:
        pub = net.RefereePublisher(net.REFEREE_GROUP, rx.port)
        try:
            pub.publish(state, 5.0)
            (got,) = _wait_poll(rx)
        finally:
            pub.close()
        assert got.state == state and got.packet_time == 5.0
        assert rx.state == state


def test_unicast_mode() -> None:
    with net.VisionReceiver(0, None, timestamps="sender") as rx:
        pub = net.VisionPublisher(net.LOOPBACK, rx.port)
        try:
            pub.publish(_frame(1))
            pub.publish(_frame(2))
            got = _wait_poll(rx, 2)
        finally:
            pub.close()
        assert [f.frame_number for f in got] == [1, 2]


def test_receiver_binds_loopback_by_default() -> None:
    with net.VisionReceiver(0, None) as rx:
        assert rx.socket is not None and rx.socket.sock.getsockname()[0] == "127.0.0.1"


def test_oversized_and_disallowed_datagrams_are_dropped() -> None:
    with net.VisionReceiver(0, None, max_datagram_bytes=1000) as rx:
        with net.UdpSender(net.LOOPBACK, rx.port) as tx:
            tx.send(b"\x00" * 5000)
            tx.send(league.encode_detection(_frame()))
        got = _wait_poll(rx, 1)
        assert len(got) == 1 and rx.stats.dropped["oversized"] == 1
    with net.VisionReceiver(0, None, allowed_sources=["10.0.0.0/8"]) as rx:
        with net.UdpSender(net.LOOPBACK, rx.port) as tx:
            tx.send(league.encode_detection(_frame()))
        rx.wait(0.5)
        assert rx.poll() == [] and rx.stats.dropped["source"] == 1


def test_multicast_publisher_stays_on_this_machine() -> None:
    pub = net.VisionPublisher()
    try:
        sock = pub.sender.sock
        assert sock.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL) == 0
        assert socket.inet_ntoa(sock.getsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, 4)) == "127.0.0.1"
    finally:
        pub.close()


# --------------------------------------------------------------------------------------------- vision logic
def test_stale_frames_are_dropped_per_camera_and_restarts_accepted() -> None:
    rx = net.VisionReceiver(None, timestamps="sender")
    assert rx.feed(league.encode_detection(_frame(10, 10.0))) is not None
    assert rx.feed(league.encode_detection(_frame(10, 10.0))) is None  # duplicate
    assert rx.feed(league.encode_detection(_frame(9, 9.9))) is None  # late
    assert rx.feed(league.encode_detection(_frame(9, 9.9, camera=1))) is not None  # its own camera
    assert rx.feed(league.encode_detection(_frame(11, 10.1))) is not None
    assert rx.feed(league.encode_detection(_frame(1, 0.0))) is not None  # the sender restarted (clock back)
    assert rx.stats.dropped["stale"] == 2
    assert rx.feed(league.encode_detection(_frame(100_000, 1.0))) is not None
    assert rx.feed(league.encode_detection(_frame(5, 1.1))) is not None  # far back: the sender restarted
    wrap = net.VisionReceiver(None, timestamps="sender")
    assert wrap.feed(league.encode_detection(_frame(2**32 - 1, 1.0))) is not None
    assert wrap.feed(league.encode_detection(_frame(0, 1.1))) is not None  # frame numbers wrap around
    assert wrap.feed(league.encode_detection(_frame(2**32 - 1, 1.2))) is None


def test_receipt_timestamps_move_frames_onto_the_receiver_clock() -> None:
    rx = net.VisionReceiver(None, timestamps="receipt")
    frame = _frame(1, t=1_700_000_000.0)  # a UNIX-time sender; processing 10 ms
    got = rx.feed(league.encode_detection(frame), t_receipt=42.0)
    assert got is not None and got.t_sent == 42.0 and got.t_capture == pytest.approx(41.99)


def test_merged_frame_of_several_cameras() -> None:
    rx = net.VisionReceiver(None, timestamps="sender")
    left = DetectionFrame(
        5, 1.000, 1.01, 0, (BallDetection(-1.0, 0.0, 0.9),), (RobotDetection(0, -1.0, 0, 0, 0.8),), ()
    )
    right = DetectionFrame(
        7,
        1.002,
        1.012,
        1,
        (),
        (RobotDetection(0, -0.99, 0, 0, 0.5), RobotDetection(1, 1.0, 0, 0, 0.9)),
        (RobotDetection(2, 2.0, 0, 0, 0.9),),
    )
    old = DetectionFrame(3, 0.5, 0.51, 2, (BallDetection(3.0, 0.0, 0.9),), (RobotDetection(4, 3.0, 0, 0, 0.9),), ())
    for f in (left, right, old):
        rx.feed(league.encode_detection(f))
    merged = rx.merged(max_age_s=0.1)
    assert merged is not None and merged.camera_id == 1 and merged.frame_number == 7
    assert [r.robot_id for r in merged.robots_blue] == [0, 1]  # robot 4 of the old camera frame is left out
    assert merged.robots_blue[0].x == pytest.approx(-0.99)  # the newest camera frame that saw robot 0
    assert [r.robot_id for r in merged.robots_yellow] == [2]
    assert [b.x for b in merged.balls] == [-1.0]


def test_assembler_merges_one_instant_maps_ids_and_unwraps_orientations() -> None:
    asm = VisionAssembler(2, 1, robot_ids={Team.BLUE: (7, 3)})
    cam0 = DetectionFrame(1, 1.000, 1.01, 0, (), (RobotDetection(7, 0.1, 0.0, 3.1, 0.9),), ())
    cam1 = DetectionFrame(1, 1.003, 1.01, 1, (BallDetection(0.5, 0.5, 0.7),), (RobotDetection(3, 1.0, 0, 0, 1.0),), ())
    later = DetectionFrame(2, 1.050, 1.06, 0, (), (RobotDetection(7, 0.1, 0.0, -3.1, 0.9),), ())
    unknown = DetectionFrame(3, 1.1, 1.11, 0, (), (RobotDetection(5, 0, 0, 0, 1.0),), ())
    frames = [asm.rename(f) for f in (cam0, cam1, later, unknown)]
    assert frames[0].robots_blue[0].robot_id == 0 and frames[1].robots_blue[0].robot_id == 1
    assert frames[3].robots_blue == ()
    vision = asm.assemble(frames[:3])
    assert len(vision) == 2  # cam0 and cam1 are one instant
    assert vision[0].robot_seen.tolist() == [True, True, False]
    assert vision[0].balls.shape == (1, 2)
    assert vision[1].robot_pose[0, 2] == pytest.approx(2 * math.pi - 3.1)  # continuous through ±π


def test_referee_tracker_ball_in_play_and_goals() -> None:
    tr = RefereeTracker(in_play_distance=0.05, in_play_timeout_s=10.0)
    start = RefereeState(command=RefereeCommand.NORMAL_START, command_counter=2, command_time=1.0)
    state, events = tr.update(start, (0.0, 0.0), 1.0)
    assert not state.ball_in_play and events == []
    assert not tr.update(start, (0.03, 0.0), 1.5)[0].ball_in_play
    assert tr.update(start, (0.06, 0.0), 1.6)[0].ball_in_play
    free = RefereeState(command=RefereeCommand.DIRECT_FREE_BLUE, command_counter=3, command_time=5.0)
    assert not tr.update(free, (1.0, 1.0), 5.0)[0].ball_in_play
    assert tr.update(free, (1.0, 1.0), 15.1)[0].ball_in_play  # timeout
    stop = RefereeState(command=RefereeCommand.STOP, command_counter=4, score_blue=1)
    state, events = tr.update(stop, (1.0, 1.0), 16.0)
    assert not state.ball_in_play and events == ["goal_blue"] and state.last_event == "goal_blue"
    force = RefereeState(command=RefereeCommand.FORCE_START, command_counter=5, score_blue=1)
    assert tr.update(force, None, 17.0)[0].ball_in_play


def test_referee_receiver_drops_stale_and_foreign_packets() -> None:
    rx = net.RefereeReceiver(None, timestamps="sender", source_identifier="gc")
    state = RefereeState(command=RefereeCommand.STOP)
    assert rx.feed(league.encode_referee(state, 10.0, source_identifier="gc")) is not None
    assert rx.feed(league.encode_referee(state, 9.0, source_identifier="gc")) is None
    assert rx.feed(league.encode_referee(state, 11.0, source_identifier="other")) is None
    assert rx.stats.dropped == {"stale": 1, "source": 1}


# --------------------------------------------------------------------------------------------- fuzzing
_VALID_VISION = league.encode_vision(_frame(4, robots=6), get_field("division_b"))
_VALID_REFEREE = league.encode_referee(
    RefereeState(command=RefereeCommand.DIRECT_FREE_BLUE, designated_position=(1.0, 1.0)), 3.0
)


def _accounted(stats: net.ReceiverStats) -> bool:
    return stats.received == stats.accepted + stats.dropped_total


@given(st.binary(max_size=3000))
@settings(max_examples=300)
def test_random_datagrams_never_crash_the_receivers(data: bytes) -> None:
    vision = net.VisionReceiver(None)
    referee = net.RefereeReceiver(None)
    frame = vision.feed(data)
    packet = referee.feed(data)
    assert _accounted(vision.stats) and _accounted(referee.stats)
    if frame is not None:  # only if the bytes happen to be a valid frame
        assert all(math.isfinite(r.x) and abs(r.x) <= 20 for r in frame.robots_blue + frame.robots_yellow)
    if packet is not None:
        assert packet.state.command in RefereeCommand


def _field_ends(data: bytes) -> set[int]:
    """Offsets where a top-level protobuf field ends (a cut there leaves a shorter valid message)."""
    ends, i = {0}, 0

    def varint(i: int) -> tuple[int, int]:
        value, shift = 0, 0
        while True:
            byte = data[i]
            value |= (byte & 0x7F) << shift
            i += 1
            shift += 7
            if not byte & 0x80:
                return value, i

    while i < len(data):
        key, i = varint(i)
        wire = key & 7
        if wire == 0:
            _, i = varint(i)
        elif wire == 1:
            i += 8
        elif wire == 5:
            i += 4
        else:
            size, i = varint(i)
            i += size
        ends.add(i)
    return ends


@given(st.integers(0, len(_VALID_VISION) - 1), st.integers(0, len(_VALID_REFEREE) - 1))
@settings(max_examples=300)
def test_truncated_datagrams_are_dropped(cut_vision: int, cut_referee: int) -> None:
    vision = net.VisionReceiver(None)
    referee = net.RefereeReceiver(None)
    frame = vision.feed(_VALID_VISION[:cut_vision])
    packet = referee.feed(_VALID_REFEREE[:cut_referee])
    assert _accounted(vision.stats) and _accounted(referee.stats)
    # a cut inside a field is always dropped; a cut between fields may leave a valid, shorter message
    if cut_vision not in _field_ends(_VALID_VISION):
        assert frame is None and vision.stats.dropped_total == 1
    if cut_referee not in _field_ends(_VALID_REFEREE):
        assert packet is None and referee.stats.dropped_total == 1


@given(st.binary(min_size=1, max_size=64), st.integers(0, 40))
@settings(max_examples=200)
def test_corrupted_and_oversized_datagrams_are_counted(noise: bytes, at: int) -> None:
    vision = net.VisionReceiver(None, max_datagram_bytes=len(_VALID_VISION) + 8)
    corrupted = _VALID_VISION[:at] + noise + _VALID_VISION[at + len(noise) :]
    vision.feed(corrupted)
    vision.feed(_VALID_VISION + b"\x00" * 64)  # oversized
    assert vision.stats.dropped["oversized"] == 1
    assert _accounted(vision.stats)


def test_fuzzed_socket_datagrams_are_counted() -> None:
    rng = np.random.default_rng(0)
    with net.VisionReceiver(0, None, max_datagram_bytes=2000) as rx, net.UdpSender(net.LOOPBACK, rx.port) as tx:
        sent = 0
        for k in range(200):
            size = int(rng.integers(0, 4000))
            data = rng.bytes(size) if k % 3 else _VALID_VISION[: int(rng.integers(0, len(_VALID_VISION)))]
            sent += tx.send(data)
        tx.send(league.encode_detection(_frame(99)))
        sent += 1
        frames = []
        end = time.monotonic() + 2.0
        while rx.stats.received < sent and time.monotonic() < end:
            rx.wait(0.05)
            frames += rx.poll()
        assert rx.stats.received == sent
        assert _accounted(rx.stats)
        assert [f.frame_number for f in frames][-1:] == [99]
