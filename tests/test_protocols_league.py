"""League protocol codecs: hand-built expected bytes for small messages, and round trips (hypothesis)."""

from __future__ import annotations

import math
import struct
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("google.protobuf", reason="the protobuf runtime (hardware extra) is not installed")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from sslenv.field import FIELD_PRESETS, get_field  # noqa: E402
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

# --------------------------------------------------------------------------------------------- wire helpers
# The protobuf wire format, written out by hand: tag = field number << 3 | wire type (0 varint, 1 fixed64,
# 2 length-delimited, 5 fixed32); fields go out in field-number order.


def varint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def tag(field: int, wire: int) -> bytes:
    return varint(field << 3 | wire)


def f32(field: int, value: float) -> bytes:
    return tag(field, 5) + struct.pack("<f", value)


def f64(field: int, value: float) -> bytes:
    return tag(field, 1) + struct.pack("<d", value)


def uint(field: int, value: int) -> bytes:
    return tag(field, 0) + varint(value)


def sint(field: int, value: int) -> bytes:
    return tag(field, 0) + varint((value << 1) ^ (value >> 63))


def sub(field: int, payload: bytes) -> bytes:
    return tag(field, 2) + varint(len(payload)) + payload


# --------------------------------------------------------------------------------------------- golden bytes
def test_detection_packet_bytes() -> None:
    frame = DetectionFrame(
        frame_number=7,
        t_capture=1.5,
        t_sent=1.75,
        camera_id=2,
        balls=(BallDetection(0.125, -0.25, 1.0),),
        robots_blue=(RobotDetection(3, 0.5, 0.25, 0.5, 1.0),),
        robots_yellow=(),
    )
    ball = f32(1, 1.0) + f32(3, 125.0) + f32(4, -250.0) + f32(6, 0.0) + f32(7, 0.0)
    robot = f32(1, 1.0) + uint(2, 3) + f32(3, 500.0) + f32(4, 250.0) + f32(5, 0.5) + f32(6, 0.0) + f32(7, 0.0)
    detection = uint(1, 7) + f64(2, 1.5) + f64(3, 1.75) + uint(4, 2) + sub(5, ball) + sub(7, robot)
    expected = sub(1, detection) + uint(3, 1)  # source = SSL_SOURCE_OTHER
    assert league.encode_detection(frame) == expected
    assert league.decode_vision(expected).detection == frame


def test_geometry_decoded_from_minimal_hand_built_packet() -> None:
    size = uint(1, 9000) + uint(2, 6000) + uint(3, 1000) + uint(4, 180) + uint(5, 300)
    size += uint(8, 1000) + uint(9, 2000) + uint(10, 500) + uint(16, 300)
    packet = league.decode_vision(sub(2, sub(1, size)))
    assert packet.detection is None
    assert packet.geometry == get_field("division_b")  # the preset of this size supplies the rules


def _team(name: str, score: int, goalie: int) -> bytes:
    return (
        sub(1, name.encode())
        + uint(2, score)
        + uint(3, 0)
        + uint(5, 0)
        + uint(6, 4)
        + uint(7, 300_000_000)
        + uint(8, goalie)
    )


def test_referee_packet_bytes() -> None:
    state = RefereeState(
        command=RefereeCommand.STOP,
        stage=Stage.NORMAL_FIRST_HALF,
        stage_time_left=2.0,
        score_blue=1,
        score_yellow=0,
        command_counter=3,
        command_time=1.0,
        blue_on_positive_half=True,
        blue_goalie=0,
        yellow_goalie=4,
        designated_position=(0.5, -0.25),
    )
    expected = (
        uint(1, 1_500_000)
        + uint(2, 1)
        + sint(3, 2_000_000)
        + uint(4, 1)
        + uint(5, 3)
        + uint(6, 1_000_000)
        + sub(7, _team("y", 0, 4))
        + sub(8, _team("b", 1, 0))
        + sub(9, f32(1, 500.0) + f32(2, -250.0))
        + uint(10, 1)
        + sub(18, b"gc")
    )
    data = league.encode_referee(state, 1.5, source_identifier="gc", blue_name="b", yellow_name="y")
    assert data == expected
    packet = league.decode_referee(expected)
    assert packet.state == state
    assert (packet.packet_time, packet.source_identifier, packet.blue_name, packet.yellow_name) == (1.5, "gc", "b", "y")


def test_referee_commands_and_stages_the_project_does_not_model_are_mapped() -> None:
    base = uint(1, 0) + uint(5, 0) + uint(6, 0) + sub(7, _team("", 0, 0)) + sub(8, _team("", 0, 0))
    placement = league.decode_referee(base + uint(2, 7) + uint(4, 17))  # EXTRA_FIRST_HALF, BALL_PLACEMENT_BLUE
    assert placement.state.command is RefereeCommand.STOP and placement.command == 17
    assert placement.state.stage is Stage.NORMAL_FIRST_HALF and placement.stage == 7
    indirect = league.decode_referee(base + uint(2, 1) + uint(4, 10))
    assert indirect.state.command is RefereeCommand.DIRECT_FREE_YELLOW
    with pytest.raises(league.ProtocolError) as err:
        league.decode_referee(base + uint(2, 1))  # no command
    assert err.value.reason == "missing"


def test_grsim_commands_bytes() -> None:
    robot = uint(1, 3) + f32(2, 4.0) + f32(3, 0.0) + f32(4, 1.0) + f32(5, 0.5) + f32(6, 2.0) + uint(7, 1) + uint(8, 0)
    expected = sub(1, f64(1, 0.25) + uint(2, 1) + sub(3, robot))
    assert league.encode_grsim_commands("yellow", [[1.0, 0.5, 2.0, 4.0, 0.5]], [3], timestamp=0.25) == expected
    packet = league.decode_grsim_packet(expected)
    assert packet.team is Team.YELLOW
    np.testing.assert_array_equal(packet.commands[3], [1.0, 0.5, 2.0, 4.0, 1.0])


def test_grsim_replacement_bytes() -> None:
    teleport = league.Teleport({(Team.BLUE, 1): (1.0, -0.5, math.pi / 2)}, (0.5, 0.25, 0.0, 0.0))
    robot = f64(1, 1.0) + f64(2, -0.5) + f64(3, 90.0) + uint(4, 1) + uint(5, 0) + uint(6, 1)
    ball = f64(1, 0.5) + f64(2, 0.25) + f64(3, 0.0) + f64(4, 0.0)
    expected = sub(2, sub(1, ball) + sub(2, robot))
    assert league.encode_grsim_replacement(teleport) == expected
    decoded = league.decode_grsim_packet(expected).teleport
    assert decoded is not None and decoded.ball == (0.5, 0.25, 0.0, 0.0)
    assert decoded.robots[(Team.BLUE, 1)] == pytest.approx((1.0, -0.5, math.pi / 2))


def test_robot_control_bytes() -> None:
    local = f32(1, 1.0) + f32(2, -0.5) + f32(3, 0.25)
    command = uint(1, 1) + sub(2, sub(2, local)) + f32(3, 2.0) + f32(4, 0.0) + f32(5, 5000.0)
    expected = sub(1, command)
    assert league.encode_robot_control([[1.0, -0.5, 0.25, 2.0, 0.5]], [1]) == expected
    (decoded,) = league.decode_robot_control(expected)
    assert decoded == league.SimRobotCommand(1, "local", 1.0, -0.5, 0.25, 2.0, 0.0, 5000.0)


def test_simulator_command_bytes() -> None:
    teleport = league.Teleport({(Team.BLUE, 2): (1.0, -0.5, 0.25)}, (0.5, 0.25, 1.0, 0.0))
    ball = f32(1, 0.5) + f32(2, 0.25) + f32(3, 0.0) + f32(4, 1.0) + f32(5, 0.0) + f32(6, 0.0)
    robot_id = uint(1, 2) + uint(2, 2)  # team BLUE = 2
    robot = sub(1, robot_id) + f32(2, 1.0) + f32(3, -0.5) + f32(4, 0.25) + f32(5, 0.0) + f32(6, 0.0) + f32(7, 0.0)
    robot += uint(8, 1)
    expected = sub(1, sub(1, ball) + sub(2, robot))
    assert league.encode_simulator_command(teleport) == expected
    assert league.decode_simulator_command(expected) == teleport


def test_responses_round_trip() -> None:
    errors, contacts = league.decode_robot_control_response(
        league.encode_robot_control_response(["WHEEL_VELOCITY_UNSUPPORTED"], {0: True, 1: False})
    )
    assert errors == ["WHEEL_VELOCITY_UNSUPPORTED"] and contacts == {0: True, 1: False}
    assert league.encode_simulator_response([]) == b""


# --------------------------------------------------------------------------------------------- range checks
def test_out_of_range_values_are_rejected() -> None:
    good = league.encode_detection(DetectionFrame(1, 1.0, 1.1, 0, (), (RobotDetection(1, 0.0, 0.0, 0.0),), ()))
    league.decode_vision(good)
    far = league.encode_detection(DetectionFrame(1, 1.0, 1.1, 0, (BallDetection(50.0, 0.0),), (), ()))
    bad_id = league.encode_detection(DetectionFrame(1, 1.0, 1.1, 0, (), (RobotDetection(99, 0.0, 0.0, 0.0),), ()))
    nan = league.encode_detection(DetectionFrame(1, 1.0, 1.1, 0, (BallDetection(math.nan, 0.0),), (), ()))
    back_in_time = league.encode_detection(DetectionFrame(1, 2.0, 1.0, 0, (), (), ()))
    for data in (far, bad_id, nan, back_in_time):
        with pytest.raises(league.ProtocolError) as err:
            league.decode_vision(data)
        assert err.value.reason == "range"
    with pytest.raises(league.ProtocolError) as err:
        league.decode_vision(b"\xff\xff\xff")
    assert err.value.reason == "parse"
    with pytest.raises(league.ProtocolError):
        league.decode_vision(b"")


# --------------------------------------------------------------------------------------------- round trips
_coord = st.floats(-10.0, 10.0, allow_nan=False)
_conf = st.floats(0.0, 1.0, allow_nan=False)


def _robots(draw: st.DrawFn) -> tuple[RobotDetection, ...]:
    ids = draw(st.lists(st.integers(0, 15), max_size=8, unique=True))
    return tuple(
        RobotDetection(i, draw(_coord), draw(_coord), draw(st.floats(-math.pi, math.pi)), draw(_conf)) for i in ids
    )


@st.composite
def detection_frames(draw: st.DrawFn) -> DetectionFrame:
    t = draw(st.floats(0.0, 1e6, allow_nan=False))
    balls = tuple(BallDetection(draw(_coord), draw(_coord), draw(_conf)) for _ in range(draw(st.integers(0, 3))))
    return DetectionFrame(
        draw(st.integers(0, 2**32 - 1)),
        t,
        t + draw(st.floats(0.0, 1.0)),
        draw(st.integers(0, 7)),
        balls,
        _robots(draw),
        _robots(draw),
    )


def _close_angle(a: float, b: float) -> bool:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi) < 1e-6


@given(detection_frames())
@settings(max_examples=150)
def test_detection_round_trip(frame: DetectionFrame) -> None:
    got = league.decode_vision(league.encode_detection(frame)).detection
    assert got is not None
    assert (got.frame_number, got.t_capture, got.t_sent, got.camera_id) == (
        frame.frame_number,
        frame.t_capture,
        frame.t_sent,
        frame.camera_id,
    )
    assert len(got.balls) == len(frame.balls)
    for a, b in zip(got.balls, frame.balls):
        assert a.x == pytest.approx(b.x, abs=2e-6) and a.y == pytest.approx(b.y, abs=2e-6)
        assert a.confidence == pytest.approx(b.confidence, abs=1e-7)
    for got_robots, robots in ((got.robots_blue, frame.robots_blue), (got.robots_yellow, frame.robots_yellow)):
        assert [r.robot_id for r in got_robots] == [r.robot_id for r in robots]
        for a, b in zip(got_robots, robots):
            assert a.x == pytest.approx(b.x, abs=2e-6) and a.y == pytest.approx(b.y, abs=2e-6)
            assert _close_angle(a.orientation, b.orientation)
            assert -math.pi <= a.orientation < math.pi


@st.composite
def referee_states(draw: st.DrawFn) -> RefereeState:
    us = st.integers(0, 10**12)
    designated = draw(st.none() | st.tuples(_coord, _coord))
    return RefereeState(
        command=draw(st.sampled_from(list(RefereeCommand))),
        stage=draw(st.sampled_from(list(Stage))),
        stage_time_left=draw(st.integers(-(10**9), 10**10)) / 1e6,
        score_blue=draw(st.integers(0, 100)),
        score_yellow=draw(st.integers(0, 100)),
        command_counter=draw(st.integers(0, 2**32 - 1)),
        command_time=draw(us) / 1e6,
        blue_on_positive_half=draw(st.booleans()),
        blue_goalie=draw(st.integers(0, 15)),
        yellow_goalie=draw(st.integers(0, 15)),
        designated_position=designated,
    )


@given(referee_states(), st.integers(0, 10**12))
@settings(max_examples=150)
def test_referee_round_trip(state: RefereeState, packet_us: int) -> None:
    packet = league.decode_referee(league.encode_referee(state, packet_us / 1e6))
    got = packet.state
    assert packet.packet_time == pytest.approx(packet_us / 1e6, abs=1e-6)
    assert got.stage_time_left == pytest.approx(state.stage_time_left, abs=1e-6)
    assert got.command_time == pytest.approx(state.command_time, abs=1e-6)
    if state.designated_position is None:
        assert got.designated_position is None
    else:
        assert got.designated_position == pytest.approx(state.designated_position, abs=2e-6)
    rest = dict(stage_time_left=0.0, command_time=0.0, designated_position=None)
    assert replace(got, **rest) == replace(state, **rest)


_speed = st.floats(-50.0, 50.0, allow_nan=False)
_rows = st.lists(st.tuples(_speed, _speed, _speed, st.floats(0.0, 10.0), st.floats(0.0, 1.0)), min_size=1, max_size=11)


def _f32(x: float) -> float:
    return float(np.float32(x))


@given(_rows, st.booleans())
@settings(max_examples=100)
def test_robot_control_round_trip(rows: list[tuple[float, ...]], global_frame: bool) -> None:
    arr = np.array(rows)
    th = np.linspace(-3.0, 3.0, len(arr))
    data = league.encode_robot_control(arr, orientations=th if global_frame else None)
    decoded = league.decode_robot_control(data)
    assert [c.move for c in decoded] == ["global" if global_frame else "local"] * len(arr)
    got, errors = league.robot_control_rows(decoded, th)
    assert errors == []
    out = np.array([got[i] for i in range(len(arr))])
    np.testing.assert_allclose(out[:, :3], arr[:, :3], atol=1e-4 * max(1.0, np.abs(arr[:, :3]).max()))
    np.testing.assert_allclose(out[:, 3], [_f32(k) for k in arr[:, 3]], atol=1e-6)
    np.testing.assert_allclose(out[:, 4], arr[:, 4], atol=1e-6)


@given(_rows, st.sampled_from(list(Team)))
@settings(max_examples=100)
def test_grsim_round_trip(rows: list[tuple[float, ...]], team: Team) -> None:
    arr = np.array(rows)
    packet = league.decode_grsim_packet(league.encode_grsim_commands(team, arr))
    assert packet.team is team
    for i, row in enumerate(arr):
        got = packet.commands[i]
        np.testing.assert_allclose(got[:4], [_f32(v) for v in row[:4]])
        assert got[4] == (1.0 if row[4] > 0 else 0.0)


_teleports = st.builds(
    league.Teleport,
    st.dictionaries(
        st.tuples(st.sampled_from(list(Team)), st.integers(0, 15)),
        st.tuples(_coord, _coord, st.floats(-3.14, 3.14)),
        max_size=6,
    ),
    st.none() | st.tuples(_coord, _coord, _speed, _speed),
)


@given(_teleports)
@settings(max_examples=100)
def test_teleport_round_trips(teleport: league.Teleport) -> None:
    for got in (
        league.decode_simulator_command(league.encode_simulator_command(teleport)),
        league.decode_grsim_packet(league.encode_grsim_replacement(teleport)).teleport,
    ):
        assert got is not None
        assert set(got.robots) == set(teleport.robots)
        for key, pose in teleport.robots.items():
            assert got.robots[key] == pytest.approx(pose, abs=1e-5)
        if teleport.ball is None:
            assert got.ball is None
        else:
            assert got.ball == pytest.approx(teleport.ball, abs=1e-5 * max(1.0, max(map(abs, teleport.ball))))


@pytest.mark.parametrize("name", sorted(FIELD_PRESETS))
def test_geometry_round_trip_presets(name: str) -> None:
    field = get_field(name)
    packet = league.decode_vision(league.encode_geometry(field, ball_radius_m=0.0215, max_robot_radius_m=0.09))
    assert packet.geometry == field
    assert packet.ball_radius == pytest.approx(0.0215) and packet.max_robot_radius == pytest.approx(0.09)


@given(
    st.integers(2000, 15000),
    st.integers(1500, 10000),
    st.integers(0, 700),
    st.integers(1, 12),
)
@settings(max_examples=60)
def test_geometry_round_trip_sizes(length_mm: int, width_mm: int, runoff_mm: int, cameras: int) -> None:
    template = get_field("division_b")
    field = template.scaled(
        name="custom",
        length=length_mm / 1000,
        width=width_mm / 1000,
        goal_width=min(1000, width_mm // 2) / 1000,
        touch_runoff=runoff_mm / 1000,
        goal_runoff=runoff_mm / 1000,
        defense_width=min(2000, width_mm * 2 // 3) / 1000,
        defense_depth=min(1000, length_mm // 5) / 1000,
        cameras=cameras,
    )
    got = league.decode_vision(league.encode_geometry(field)).geometry
    assert got is not None
    # what the league does not send comes from the matching preset (or division B's rules)
    rules = {"name": got.name, "walls": got.walls, "robots_per_team": got.robots_per_team}
    assert got == field.scaled(kick_max_speed=got.kick_max_speed, **rules)


def test_geometry_template_applies_only_to_its_own_field() -> None:
    data = league.encode_geometry(get_field("division_b"))
    assert league.decode_vision(data, template=get_field("cmdragons2002")).geometry == get_field("division_b")
    custom = get_field("division_b").scaled(name="lab", robots_per_team=3)
    assert league.decode_vision(data, template=custom).geometry == custom
