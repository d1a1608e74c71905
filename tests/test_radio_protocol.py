"""The radio protocol of docs/radio_protocol.md: CRC, COBS, golden frames, round trips, range checks, decoder
robustness and the streaming FrameReader."""

from __future__ import annotations

import binascii
import math
import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sslenv.protocols import radio
from sslenv.protocols.radio import (
    MAX_ENCODED_FRAME,
    CobsDecodeError,
    CommandBatch,
    CrcMismatchError,
    Feedback,
    FieldDecodeError,
    FrameReader,
    FrameTooShortError,
    PayloadLengthError,
    Ping,
    Pong,
    RadioCommand,
    RadioDecodeError,
    RadioProtocolError,
    RadioRangeError,
    RobotFeedback,
    UnknownMessageTypeError,
    VersionMismatchError,
    cobs_decode,
    cobs_encode,
    crc16_ccitt_false,
    decode_frame,
    decode_packet,
    encode_frame,
    encode_packet,
)
from sslenv.types import Team


def h(text: str) -> bytes:
    """Bytes from hexadecimal text with spaces and ``|`` separators (as written in the spec)."""
    return bytes.fromhex(text.replace("|", " "))


def with_crc(body: bytes) -> bytes:
    """Append the CRC the spec prescribes, computed with the standard library (independent of the module)."""
    return body + struct.pack("<H", binascii.crc_hqx(body, 0xFFFF))


# ------------------------------------------------------------------------------------------------------- CRC


def test_crc16_ccitt_false_check_value():
    assert crc16_ccitt_false(b"123456789") == 0x29B1


def test_crc16_of_nothing_is_the_initial_value():
    assert crc16_ccitt_false(b"") == 0xFFFF


@given(st.binary(max_size=300), st.binary(max_size=50))
def test_crc16_matches_stdlib_and_chains(a, b):
    assert crc16_ccitt_false(a) == binascii.crc_hqx(a, 0xFFFF)
    assert crc16_ccitt_false(b, crc16_ccitt_false(a)) == crc16_ccitt_false(a + b)


# ------------------------------------------------------------------------------------------------------ COBS

_SEQ_01_FE = bytes(range(1, 255))
COBS_VECTORS = [
    (b"", b"\x01"),
    (b"\x00", b"\x01\x01"),
    (b"\x00\x00", b"\x01\x01\x01"),
    (b"\x00\x11\x00", b"\x01\x02\x11\x01"),
    (b"\x11\x22\x00\x33", b"\x03\x11\x22\x02\x33"),
    (b"\x11\x22\x33\x44", b"\x05\x11\x22\x33\x44"),
    (b"\x11\x00\x00\x00", b"\x02\x11\x01\x01\x01"),
    (_SEQ_01_FE, b"\xff" + _SEQ_01_FE),
    (b"\x00" + _SEQ_01_FE, b"\x01\xff" + _SEQ_01_FE),
    (bytes(range(1, 256)), b"\xff" + _SEQ_01_FE + b"\x02\xff"),
    (bytes(range(2, 256)) + b"\x00", b"\xff" + bytes(range(2, 256)) + b"\x01\x01"),
    (bytes(range(3, 256)) + b"\x00\x01", b"\xfe" + bytes(range(3, 256)) + b"\x02\x01"),
]


@pytest.mark.parametrize(("raw", "encoded"), COBS_VECTORS)
def test_cobs_known_vectors(raw, encoded):
    assert cobs_encode(raw) == encoded
    assert cobs_decode(encoded) == raw


@given(st.binary(max_size=1200))
def test_cobs_round_trip_has_no_zero_and_bounded_overhead(data):
    encoded = cobs_encode(data)
    assert 0 not in encoded
    assert len(encoded) <= len(data) + 1 + len(data) // 254
    assert cobs_decode(encoded) == data


@pytest.mark.parametrize("bad", [b"", b"\x00", b"\x03\x11", b"\x02\x00", b"\x05\x11\x22\x00\x33", b"\xff\x01"])
def test_cobs_decode_rejects_malformed(bad):
    with pytest.raises(CobsDecodeError):
        cobs_decode(bad)


@given(st.binary(max_size=400))
def test_cobs_decode_of_garbage_raises_only_cobs_errors(data):
    try:
        cobs_decode(data)
    except CobsDecodeError:
        pass


# ------------------------------------------------------------------------------- golden frames (§8 of the spec)

GOLDEN = [
    (
        Ping(seq=1, token=0x12345678),
        "A1 03 01 00 04 | 78 56 34 12 | F7 C2",
        "04 A1 03 01 08 04 78 56 34 12 F7 C2 00",
    ),
    (
        CommandBatch(
            seq=5,
            commands=(RadioCommand(3, Team.BLUE, vx=1.0, vy=-0.5, omega=2.0, kick_speed=4.5, dribble=0.5),),
        ),
        "A1 01 05 00 0B | 01 00 | 03 E8 03 0C FE D0 07 2D 32 | 0D 49",
        "04 A1 01 05 03 0B 01 0C 03 E8 03 0C FE D0 07 2D 32 0D 49 00",
    ),
    (
        CommandBatch(
            seq=0xFFFF,
            commands=(RadioCommand.stop(0, Team.BLUE), RadioCommand.stop(15, Team.YELLOW)),
            halt_all=True,
            watchdog=True,
        ),
        "A1 01 FF FF 14 | 02 03 | 40 00 00 00 00 00 00 00 00 | 5F 00 00 00 00 00 00 00 00 | 74 44",
        "09 A1 01 FF FF 14 02 03 40 01 01 01 01 01 01 01 02 5F 01 01 01 01 01 01 01 03 74 44 00",
    ),
    (
        Feedback(
            seq=256,
            robots=(
                RobotFeedback(
                    2,
                    Team.YELLOW,
                    battery_v=16.8,
                    ball_in_dribbler=True,
                    kicker_charged=True,
                    link_quality=0.97,
                    last_seq=5,
                ),
            ),
        ),
        "A1 02 00 01 07 | 01 | F2 A0 41 61 05 00 | 7A 0C",
        "03 A1 02 09 01 07 01 F2 A0 41 61 05 03 7A 0C 00",
    ),
    (
        Pong(seq=0, ping_seq=1, token=0x12345678),
        "A1 04 00 00 06 | 01 00 78 56 34 12 | DC B6",
        "03 A1 04 01 03 06 01 07 78 56 34 12 DC B6 00",
    ),
]


@pytest.mark.parametrize(
    ("message", "packet", "frame"), GOLDEN, ids=["ping", "command", "all-stop", "feedback", "pong"]
)
def test_golden_bytes(message, packet, frame):
    packet, frame = h(packet), h(frame)
    assert with_crc(packet[:-2]) == packet, "the hand-written CRC disagrees with the standard library"
    assert encode_packet(message) == packet
    assert encode_frame(message) == frame
    assert decode_packet(packet) == message
    assert decode_frame(frame) == message
    assert decode_frame(frame[:-1]) == message


def test_golden_frames_through_the_stream_reader():
    stream = b"".join(h(f) for _, _, f in GOLDEN)
    reader = FrameReader()
    assert reader.feed(stream) == [m for m, _, _ in GOLDEN]
    assert reader.stats.frames == len(GOLDEN) and reader.stats.dropped == 0


def test_header_constants_and_sizes():
    assert radio.VERSION_BYTE == 0xA1
    assert (radio.MSG_COMMAND, radio.MSG_FEEDBACK, radio.MSG_PING, radio.MSG_PONG) == (1, 2, 3, 4)
    assert radio.MAX_PACKET == 262 and MAX_ENCODED_FRAME == 264
    assert radio.MAX_RECORDS >= 11
    for n in range(radio.MAX_RECORDS + 1):
        batch = CommandBatch(seq=0xABCD, commands=tuple(RadioCommand(i, vx=0.1) for i in range(n)))
        assert len(encode_frame(batch)) == radio.frame_size(n) == 11 + 9 * n
    assert radio.frame_size(6) == 65


def test_sequence_numbers_wrap():
    assert radio.seq_next(65535) == 0 and radio.seq_next(7) == 8
    assert radio.seq_newer(0, 65535) and radio.seq_newer(1, 0) and not radio.seq_newer(0, 1)
    assert not radio.seq_newer(5, 5) and radio.seq_newer(0x7FFF, 0) and not radio.seq_newer(0x8000, 0)


# ------------------------------------------------------------------------------------------------ round trips

teams = st.sampled_from([Team.BLUE, Team.YELLOW])
vel_raw = st.integers(-32767, 32767)


@st.composite
def quantised_commands(draw, robot_id=None, team=None):
    halt = draw(st.booleans()) if draw(st.integers(0, 5)) == 0 else False
    rid = draw(st.integers(0, 15)) if robot_id is None else robot_id
    tm = draw(teams) if team is None else team
    if halt:
        return RadioCommand.stop(rid, tm)
    return RadioCommand(
        robot_id=rid,
        team=tm,
        vx=draw(vel_raw) / 1000,
        vy=draw(vel_raw) / 1000,
        omega=draw(vel_raw) / 1000,
        kick_speed=draw(st.integers(0, 255)) / 10,
        chip=draw(st.booleans()),
        dribble=draw(st.integers(0, 100)) / 100,
    )


@st.composite
def batches(draw):
    keys = draw(st.lists(st.tuples(teams, st.integers(0, 15)), unique=True, max_size=radio.MAX_RECORDS))
    commands = tuple(draw(quantised_commands(robot_id=rid, team=tm)) for tm, rid in keys)
    watchdog = draw(st.booleans())
    return CommandBatch(
        seq=draw(st.integers(0, 0xFFFF)), commands=commands, halt_all=watchdog or draw(st.booleans()), watchdog=watchdog
    )


@st.composite
def feedbacks(draw):
    keys = draw(st.lists(st.tuples(teams, st.integers(0, 15)), unique=True, max_size=radio.MAX_RECORDS))
    robots = tuple(
        RobotFeedback(
            robot_id=rid,
            team=tm,
            battery_v=draw(st.integers(0, 65535)) / 1000,
            ball_in_dribbler=draw(st.booleans()),
            kicker_charged=draw(st.booleans()),
            link_quality=draw(st.integers(0, 100)) / 100,
            last_seq=draw(st.none() | st.integers(0, 0xFFFF)),
        )
        for tm, rid in keys
    )
    return Feedback(seq=draw(st.integers(0, 0xFFFF)), robots=robots)


u16 = st.integers(0, 0xFFFF)
u32 = st.integers(0, 0xFFFFFFFF)
messages = st.one_of(
    batches(),
    feedbacks(),
    st.builds(Ping, seq=u16, token=u32),
    st.builds(Pong, seq=u16, ping_seq=u16, token=u32),
)


@given(messages)
def test_message_round_trip_is_exact_for_wire_values(message):
    assert decode_packet(encode_packet(message)) == message
    frame = encode_frame(message)
    assert frame.endswith(b"\x00") and 0 not in frame[:-1]
    assert decode_frame(frame) == message


def _finite(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@given(
    rid=st.integers(0, 15),
    vx=_finite(-32.7674, 32.7674),
    vy=_finite(-32.7674, 32.7674),
    omega=_finite(-32.7674, 32.7674),
    kick=_finite(0.0, 25.54),
    dribble=_finite(0.0, 1.004),
)
def test_command_si_values_are_rounded_to_the_nearest_wire_unit(rid, vx, vy, omega, kick, dribble):
    cmd = RadioCommand(rid, Team.YELLOW, vx=vx, vy=vy, omega=omega, kick_speed=kick, dribble=dribble)
    (got,) = decode_packet(encode_packet(CommandBatch(seq=1, commands=(cmd,)))).commands
    assert abs(got.vx - vx) <= 0.0005 + 1e-9 and abs(got.vy - vy) <= 0.0005 + 1e-9
    assert abs(got.omega - omega) <= 0.0005 + 1e-9
    assert abs(got.kick_speed - kick) <= 0.05 + 1e-9 and abs(got.dribble - dribble) <= 0.005 + 1e-9
    assert (got.robot_id, got.team, got.chip, got.halt) == (rid, Team.YELLOW, False, False)


def test_robot_command_conversion_and_string_team():
    from sslenv.types import RobotCommand

    rc = RadioCommand.from_robot_command(RobotCommand(4, vx=0.5, omega=-1.0, kick_speed=3.0), "yellow", chip=True)
    batch = decode_frame(encode_frame(CommandBatch(seq=0, commands=(rc,))))
    assert batch.command_for(4, Team.YELLOW) == RadioCommand(4, Team.YELLOW, 0.5, 0.0, -1.0, 3.0, True, 0.0)
    assert batch.command_for(4, Team.BLUE) is None


# ---------------------------------------------------------------------------------------------- range checks

OUT_OF_RANGE = [
    ("robot_id", dict(robot_id=16), "[0, 15]"),
    ("robot_id", dict(robot_id=-1), "[0, 15]"),
    ("vx", dict(vx=32.768), "[-32.767, 32.767] m/s"),
    ("vx", dict(vx=-40.0), "[-32.767, 32.767] m/s"),
    ("vy", dict(vy=33.0), "m/s"),
    ("omega", dict(omega=-32.7676), "[-32.767, 32.767] rad/s"),
    ("kick_speed", dict(kick_speed=-0.1), "[0, 25.5] m/s"),
    ("kick_speed", dict(kick_speed=25.56), "[0, 25.5] m/s"),
    ("dribble", dict(dribble=1.01), "[0, 1]"),
    ("dribble", dict(dribble=-0.5), "[0, 1]"),
    ("vx", dict(vx=math.nan), "m/s"),
    ("omega", dict(omega=math.inf), "rad/s"),
]


@pytest.mark.parametrize(("field", "kwargs", "range_text"), OUT_OF_RANGE)
def test_out_of_range_command_fields_are_rejected_with_field_value_and_range(field, kwargs, range_text):
    cmd = RadioCommand(**{"robot_id": 1, **kwargs})
    with pytest.raises(RadioRangeError) as info:
        encode_packet(CommandBatch(seq=0, commands=(cmd,)))
    err = info.value
    assert err.field == field and isinstance(err, RadioProtocolError)
    message = str(err)
    assert message.startswith(f"{field}=") and repr(kwargs[field]) in message and range_text in message


@given(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(["vx", "vy", "omega", "kick_speed", "dribble"]))
def test_any_float_either_encodes_in_range_or_is_rejected(value, name):
    cmd = RadioCommand(**{"robot_id": 0, name: value})
    try:
        packet = encode_packet(CommandBatch(seq=0, commands=(cmd,)))
    except RadioRangeError as e:
        assert e.field == name
        assert not math.isfinite(value) or not (e.low <= value <= e.high)
    else:
        got = getattr(decode_packet(packet).commands[0], name)
        assert abs(got - value) <= 0.051  # never wrapped around


@pytest.mark.parametrize(
    ("message", "text"),
    [
        (CommandBatch(seq=0, commands=(RadioCommand(1, halt=True, vx=0.1),)), "halted command"),
        (CommandBatch(seq=0, commands=(RadioCommand(1, halt=True, chip=True),)), "halted command"),
        (CommandBatch(seq=0, commands=(RadioCommand(1), RadioCommand(1))), "two records"),
        (
            CommandBatch(
                seq=0, commands=tuple(RadioCommand(i % 16, Team.BLUE if i < 16 else Team.YELLOW) for i in range(17))
            ),
            "record count",
        ),
        (CommandBatch(seq=65536), "seq"),
        (CommandBatch(seq=0, commands=(RadioCommand(1, team="green"),)), "team"),
        (CommandBatch(seq=0, commands=(RadioCommand(1, vx="fast"),)), "not a number"),
        (Feedback(seq=0, robots=(RobotFeedback(1, battery_v=70.0),)), "battery_v"),
        (Feedback(seq=0, robots=(RobotFeedback(1, link_quality=1.2),)), "link_quality"),
        (Feedback(seq=0, robots=(RobotFeedback(1, last_seq=70000),)), "last_seq"),
        (Ping(seq=0, token=-1), "token"),
        (Pong(seq=0, ping_seq=65536), "ping_seq"),
        ("not a message", "not a radio message"),
    ],
)
def test_invalid_messages_are_rejected(message, text):
    with pytest.raises(RadioProtocolError, match=text):
        encode_packet(message)


# ---------------------------------------------------------------------------------------------------- decoding

_COMMAND_BODY = h("A1 01 05 00 0B | 01 00 | 03 E8 03 0C FE D0 07 2D 32")


def _body(msg_type: int, payload: bytes, *, version: int = 0xA1, length: int | None = None) -> bytes:
    n = len(payload) if length is None else length
    return with_crc(bytes([version, msg_type, 0x34, 0x12, n]) + payload)


def _record(b0=0x03, vx=0, vy=0, omega=0, kick=0, dribble=0) -> bytes:
    return struct.pack("<BhhhBB", b0, vx, vy, omega, kick, dribble)


@pytest.mark.parametrize(
    ("packet", "error"),
    [
        (b"", FrameTooShortError),
        (h("A1 01 05 00 00 FF"), FrameTooShortError),
        (with_crc(_COMMAND_BODY)[:-1] + b"\x00", CrcMismatchError),
        (_body(1, b"\x00\x00", version=0xA2), VersionMismatchError),
        (_body(1, b"\x00\x00", version=0x51), VersionMismatchError),
        (_body(9, b""), UnknownMessageTypeError),
        (_body(1, b"\x00\x00", length=3), PayloadLengthError),
        (_body(1, b"\x00"), PayloadLengthError),
        (_body(1, b"\x01\x00"), PayloadLengthError),
        (_body(1, b"\x01\x00" + _record() + b"\x00"), PayloadLengthError),
        (_body(1, bytes([17, 0]) + _record() * 17), FieldDecodeError),
        (_body(1, b"\x00\x04"), FieldDecodeError),
        (_body(1, b"\x00\x02"), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(b0=0x83)), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(vx=-32768)), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(omega=-32768)), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(dribble=101)), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(b0=0x43, kick=1)), FieldDecodeError),
        (_body(1, b"\x01\x00" + _record(b0=0x63)), FieldDecodeError),
        (_body(1, b"\x02\x00" + _record() + _record()), FieldDecodeError),
        (_body(2, b""), PayloadLengthError),
        (_body(2, b"\x01" + h("02 A0 41 65 00 00")), FieldDecodeError),
        (_body(2, b"\x01" + h("02 A0 41 61 05 00")), FieldDecodeError),
        (_body(2, b"\x02" + h("02 A0 41 61 00 00") * 2), FieldDecodeError),
        (_body(2, b"\x11" + h("02 A0 41 61 00 00") * 17), FieldDecodeError),
        (_body(3, b"\x00\x00\x00"), PayloadLengthError),
        (_body(4, b"\x00\x00\x00\x00"), PayloadLengthError),
    ],
)
def test_decoder_rejects_each_defect_with_its_error(packet, error):
    with pytest.raises(error):
        decode_packet(packet)
    with pytest.raises(error):
        decode_frame(cobs_encode(packet))


def test_decoder_accepts_the_hand_built_command():
    batch = decode_packet(with_crc(_COMMAND_BODY))
    assert batch == CommandBatch(
        seq=5, commands=(RadioCommand(3, vx=1.0, vy=-0.5, omega=2.0, kick_speed=4.5, dribble=0.5),)
    )


def test_every_truncation_and_single_bit_flip_of_a_frame_is_detected():
    frame = h(GOLDEN[1][2])[:-1]
    for n in range(len(frame)):
        with pytest.raises(RadioDecodeError):
            decode_frame(frame[:n])
    for i in range(len(frame)):
        for bit in range(8):
            corrupted = bytearray(frame)
            corrupted[i] ^= 1 << bit
            with pytest.raises(RadioDecodeError):
                decode_frame(bytes(corrupted))


def test_oversized_frame_is_rejected():
    with pytest.raises(PayloadLengthError):
        decode_frame(b"\x01" * (MAX_ENCODED_FRAME + 1))


@settings(max_examples=300)
@given(st.binary(max_size=300))
def test_decode_of_garbage_raises_only_decode_errors(data):
    for decode in (decode_frame, decode_packet):
        try:
            message = decode(data)
        except RadioDecodeError:
            continue
        assert isinstance(message, (CommandBatch, Feedback, Ping, Pong))


@given(st.binary(min_size=1, max_size=40))
def test_decode_of_valid_header_with_garbage_payload_raises_only_decode_errors(payload):
    for msg_type in (1, 2, 3, 4):
        try:
            decode_packet(_body(msg_type, payload))
        except RadioDecodeError:
            pass


def test_decoders_reject_non_bytes_with_a_decode_error():
    with pytest.raises(RadioDecodeError):
        decode_frame(12345)  # type: ignore[arg-type]
    with pytest.raises(RadioDecodeError):
        decode_packet(None)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------ FrameReader


def _chunked(data: bytes, cuts: list[int]) -> list[bytes]:
    points = sorted({c % (len(data) + 1) for c in cuts})
    pieces, last = [], 0
    for p in points:
        pieces.append(data[last:p])
        last = p
    pieces.append(data[last:])
    return pieces


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(messages, max_size=8), st.lists(st.integers(0, 10_000), max_size=30))
def test_reader_recovers_every_message_however_the_stream_is_split(msgs, cuts):
    stream = b"".join(encode_frame(m) for m in msgs)
    reader = FrameReader()
    assert reader.feed_all(_chunked(stream, cuts)) == msgs
    assert reader.stats.frames == len(msgs) and reader.stats.dropped == 0 and reader.pending == 0


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(messages, min_size=1, max_size=8),
    st.lists(st.binary(max_size=30), min_size=9, max_size=9),
    st.lists(st.integers(0, 10_000), max_size=20),
)
def test_reader_resynchronises_after_garbage_between_frames(msgs, garbage, cuts):
    stream = bytearray()
    expected = []
    for m, junk in zip(msgs, garbage):
        stream += junk
        if not junk or junk.endswith(b"\x00"):
            expected.append(m)  # otherwise the junk's tail merges with this frame, which is then lost
        stream += encode_frame(m)
    reader = FrameReader()
    assert reader.feed_all(_chunked(bytes(stream), cuts)) == expected
    assert reader.stats.dropped >= len(msgs) - len(expected)


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(messages, min_size=1, max_size=8), st.data())
def test_reader_loses_only_the_frames_that_lost_bytes(msgs, data):
    frames = [encode_frame(m) for m in msgs]
    stream = b"".join(frames)
    lost = set(data.draw(st.lists(st.integers(0, len(stream) - 1), max_size=6)))
    damaged = stream_pos = 0
    expected = []
    prev_delim_lost = False
    for m, f in zip(msgs, frames):
        span = set(range(stream_pos, stream_pos + len(f)))
        hit = bool(span & lost)
        if not hit and not prev_delim_lost:
            expected.append(m)
        damaged += hit
        prev_delim_lost = (stream_pos + len(f) - 1) in lost
        stream_pos += len(f)
    kept = bytes(b for i, b in enumerate(stream) if i not in lost)
    reader = FrameReader()
    assert reader.feed(kept) == expected
    assert reader.stats.frames == len(expected)


@settings(max_examples=200)
@given(st.binary(max_size=800), st.lists(st.integers(0, 10_000), max_size=20), st.integers(1, 300))
def test_reader_never_raises_and_counts_every_delimited_block(data, cuts, max_frame):
    reader = FrameReader(max_frame=max_frame)
    out = reader.feed_all(_chunked(data, cuts))
    blocks = data.split(b"\x00")
    complete, tail = blocks[:-1], blocks[-1]
    nonempty = [b for b in complete if b]
    assert reader.stats.frames == len(out)
    assert reader.stats.frames + reader.stats.dropped == len(nonempty) + (len(tail) > max_frame)
    assert reader.stats.oversized == sum(len(b) > max_frame for b in complete) + (len(tail) > max_frame)


def test_reader_discards_oversized_runs_and_keeps_going():
    good = encode_frame(Ping(seq=3, token=7))
    reader = FrameReader()
    out = reader.feed(b"\x55" * 1000)
    out += reader.feed(b"\x55" * 1000 + b"\x00" + good)
    assert out == [Ping(seq=3, token=7)]
    assert reader.stats.oversized == 1 and reader.stats.bytes_discarded == 2000
    assert reader.stats.errors["Oversized"] == 1


def test_reader_counts_corrupt_frames_by_reason_and_reset_drops_partial_frame():
    reader = FrameReader()
    bad_crc = bytearray(h(GOLDEN[0][2]))
    bad_crc[-2] ^= 0xFF
    assert reader.feed(bytes(bad_crc) + b"\x00\x00\x00" + h(GOLDEN[0][2])[:5]) == []
    assert reader.stats.errors["CrcMismatchError"] == 1 and reader.stats.corrupt == 1
    assert isinstance(reader.last_error, CrcMismatchError)
    assert reader.pending == 5
    reader.reset()
    assert reader.pending == 0 and reader.stats.errors["Truncated"] == 1
    assert reader.feed(h(GOLDEN[0][2])) == [GOLDEN[0][0]]
    with pytest.raises(ValueError):
        FrameReader(max_frame=0)
