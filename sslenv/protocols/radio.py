"""The radio base station serial protocol, version 1 (pure Python, no I/O).

The byte-level specification is ``docs/radio_protocol.md``; this module is its reference implementation and
the two must agree. In short, every message travels as one *frame*::

    COBS( header(5) | payload(0..255) | CRC-16(2) ) 0x00

- header: ``0xA1`` (magic ``0xA`` in the high nibble, protocol version ``1`` in the low nibble), message type
  (uint8), sequence number (uint16, wraps 65535 → 0), payload length (uint8);
- CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor; check value of ``b"123456789"``
  is 0x29B1) over header and payload;
- all multi-byte fields, the CRC included, are little-endian;
- COBS (Consistent Overhead Byte Stuffing) removes every 0x00 from the packet, so 0x00 delimits frames and a
  receiver resynchronises on the next 0x00 after loss or garbage.

Message types: :class:`CommandBatch` (host → base station → robots: up to :data:`MAX_RECORDS` 9-byte
:class:`RadioCommand` records), :class:`Feedback` (base station → host: 6-byte :class:`RobotFeedback` records),
:class:`Ping` and :class:`Pong` (link check and round-trip time).

Encoders take SI floats and reject values outside the wire range with :class:`RadioRangeError` (naming the
field, its value and the range; nothing wraps around). Decoders check length, CRC, version, type, record
counts and field ranges and raise only :class:`RadioDecodeError` subclasses. :class:`FrameReader` turns an
arbitrary byte stream into messages and never raises on bad input: it counts what it drops.
"""

from __future__ import annotations

import math
import operator
import struct
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Union

from sslenv.types import Team

__all__ = [
    "PROTOCOL_VERSION",
    "MAGIC",
    "VERSION_BYTE",
    "MSG_COMMAND",
    "MSG_FEEDBACK",
    "MSG_PING",
    "MSG_PONG",
    "HEADER_SIZE",
    "CRC_SIZE",
    "COMMAND_RECORD_SIZE",
    "FEEDBACK_RECORD_SIZE",
    "MAX_RECORDS",
    "MAX_PAYLOAD",
    "MAX_PACKET",
    "MAX_ENCODED_FRAME",
    "RadioProtocolError",
    "RadioRangeError",
    "RadioDecodeError",
    "FrameTooShortError",
    "CobsDecodeError",
    "CrcMismatchError",
    "VersionMismatchError",
    "UnknownMessageTypeError",
    "PayloadLengthError",
    "FieldDecodeError",
    "RadioCommand",
    "CommandBatch",
    "RobotFeedback",
    "Feedback",
    "Ping",
    "Pong",
    "Message",
    "crc16_ccitt_false",
    "cobs_encode",
    "cobs_decode",
    "encode_packet",
    "decode_packet",
    "encode_frame",
    "decode_frame",
    "frame_size",
    "seq_next",
    "seq_newer",
    "FrameStats",
    "FrameReader",
]

# ---------------------------------------------------------------------------------------------------- constants

PROTOCOL_VERSION = 1
"""Version of the layout below; any incompatible change increments it (see the spec's versioning rules)."""
MAGIC = 0xA0
"""High nibble of header byte 0."""
VERSION_BYTE = MAGIC | PROTOCOL_VERSION
"""Header byte 0 of every version-1 packet: ``0xA1``."""

MSG_COMMAND = 0x01
MSG_FEEDBACK = 0x02
MSG_PING = 0x03
MSG_PONG = 0x04

HEADER_SIZE = 5
"""version (1) + type (1) + seq (2) + payload length (1) bytes."""
CRC_SIZE = 2
COMMAND_RECORD_SIZE = 9
FEEDBACK_RECORD_SIZE = 6
MAX_RECORDS = 16
"""Most records in one command batch or feedback message (a whole team of ids 0–15)."""
MAX_PAYLOAD = 255
MAX_PACKET = HEADER_SIZE + MAX_PAYLOAD + CRC_SIZE
"""262 bytes: the largest packet the header can describe."""
MAX_ENCODED_FRAME = MAX_PACKET + 1 + MAX_PACKET // 254
"""264 bytes: the largest COBS-encoded packet, delimiter excluded (COBS adds at most 1 byte per 254)."""

COMMAND_FLAG_HALT_ALL = 0x01
"""Batch flag: every robot that receives the batch stops (referee HALT or all-stop), listed or not."""
COMMAND_FLAG_WATCHDOG = 0x02
"""Batch flag: the all-stop was sent by the host watchdog (informative; always together with HALT_ALL)."""
_COMMAND_FLAGS_KNOWN = COMMAND_FLAG_HALT_ALL | COMMAND_FLAG_WATCHDOG

# command record byte 0
_ID_MASK = 0x0F
_TEAM_BIT = 0x10
_CHIP_BIT = 0x20
_HALT_BIT = 0x40
_CMD_RESERVED_BIT = 0x80
# feedback record byte 0
_BALL_BIT = 0x20
_CHARGED_BIT = 0x40
_ACK_VALID_BIT = 0x80

# wire ranges (raw integers) and scales (raw units per SI unit)
_VEL_RAW = 32767  # int16, -32768 reserved (invalid)
_VEL_SCALE = 1000.0  # mm/s per m/s, mrad/s per rad/s
_KICK_RAW = 255  # uint8
_KICK_SCALE = 10.0  # 0.1 m/s units
_DRIBBLE_RAW = 100  # percent
_DRIBBLE_SCALE = 100.0
_BATTERY_RAW = 65535  # mV
_BATTERY_SCALE = 1000.0
_QUALITY_RAW = 100  # percent
_QUALITY_SCALE = 100.0

_HEADER = struct.Struct("<BBHB")
_CMD_RECORD = struct.Struct("<BhhhBB")
_FB_RECORD = struct.Struct("<BHBH")
_PING = struct.Struct("<I")
_PONG = struct.Struct("<HI")
assert _HEADER.size == HEADER_SIZE and _CMD_RECORD.size == COMMAND_RECORD_SIZE
assert _FB_RECORD.size == FEEDBACK_RECORD_SIZE

# ------------------------------------------------------------------------------------------------------- errors


class RadioProtocolError(ValueError):
    """A message cannot be encoded (or, for the :class:`RadioDecodeError` subclasses, decoded)."""


class RadioRangeError(RadioProtocolError):
    """A field is outside its wire range (or not finite).

    Attributes:
        field: Field name (``"vx"``, ``"robot_id"``, ...).
        value: The rejected value, as given.
        low: Smallest accepted value, in ``unit``.
        high: Largest accepted value, in ``unit``.
        unit: Unit of ``value``, ``low`` and ``high`` (``"m/s"``, ``""`` for plain integers).
    """

    def __init__(self, field: str, value: object, low: float, high: float, unit: str = "") -> None:
        self.field = field
        self.value = value
        self.low = low
        self.high = high
        self.unit = unit
        u = f" {unit}" if unit else ""
        super().__init__(f"{field}={value!r}{u} is out of range [{low:g}, {high:g}]{u}")


class RadioDecodeError(RadioProtocolError):
    """Received bytes are not a valid version-1 message; the subclass says why."""


class FrameTooShortError(RadioDecodeError):
    """Fewer bytes than a header and a CRC."""


class CobsDecodeError(RadioDecodeError):
    """The frame is not valid COBS (a zero byte inside, or a code byte pointing past the end)."""


class CrcMismatchError(RadioDecodeError):
    """The CRC-16 does not match the header and payload."""


class VersionMismatchError(RadioDecodeError):
    """Header byte 0 is not ``0xA1`` (wrong magic or an unsupported protocol version)."""


class UnknownMessageTypeError(RadioDecodeError):
    """The message type byte is not one this version knows."""


class PayloadLengthError(RadioDecodeError):
    """The payload length does not match the header, the record count or the message type."""


class FieldDecodeError(RadioDecodeError):
    """A decoded field is outside its range, a reserved bit is set, or a record is duplicated."""


# ----------------------------------------------------------------------------------------------------- messages


@dataclass(frozen=True)
class RadioCommand:
    """One robot's command as carried by a :class:`CommandBatch` record (robot frame, SI units).

    On the wire the values are quantised: ``vx``/``vy`` to 1 mm/s, ``omega`` to 1 mrad/s, ``kick_speed`` to
    0.1 m/s and ``dribble`` to 1 %; decoded commands hold the quantised values.

    Attributes:
        robot_id: Robot id within its team, 0–15.
        team: Team colour of the robot (one bit on the wire: 0 blue, 1 yellow).
        vx: Forward speed, toward the kicker (m/s), within ±32.767.
        vy: Leftward speed (m/s), within ±32.767.
        omega: Counter-clockwise rotation speed (rad/s), within ±32.767.
        kick_speed: Kick speed when the ball is on the kicker (m/s), 0–25.5; 0 for no kick.
        chip: True to chip (kick up) instead of a flat kick.
        dribble: Dribbler power in [0, 1].
        halt: Stop now: zero speed, no kick, dribbler off. A halted command must have every other field 0.
    """

    robot_id: int
    team: Team = Team.BLUE
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    kick_speed: float = 0.0
    chip: bool = False
    dribble: float = 0.0
    halt: bool = False

    @classmethod
    def stop(cls, robot_id: int, team: Team = Team.BLUE) -> RadioCommand:
        """The halted command for one robot (everything zero, halt flag set)."""
        return cls(robot_id=robot_id, team=team, halt=True)

    @classmethod
    def from_robot_command(cls, command: object, team: Team = Team.BLUE, *, chip: bool = False) -> RadioCommand:
        """From a :class:`sslenv.types.RobotCommand` (or anything with its attributes)."""
        return cls(
            robot_id=command.robot_id,  # type: ignore[attr-defined]
            team=team,
            vx=command.vx,  # type: ignore[attr-defined]
            vy=command.vy,  # type: ignore[attr-defined]
            omega=command.omega,  # type: ignore[attr-defined]
            kick_speed=command.kick_speed,  # type: ignore[attr-defined]
            chip=chip,
            dribble=command.dribble,  # type: ignore[attr-defined]
        )


@dataclass(frozen=True)
class CommandBatch:
    """Host → base station: commands for up to :data:`MAX_RECORDS` robots, at most one per (team, id).

    Attributes:
        seq: Sequence number of the packet (uint16).
        commands: The records.
        halt_all: Every robot that receives this batch stops, whether it has a record or not.
        watchdog: Set by the host watchdog's all-stop (informative; implies ``halt_all``).
    """

    seq: int
    commands: tuple[RadioCommand, ...] = ()
    halt_all: bool = False
    watchdog: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "commands", tuple(self.commands))

    def command_for(self, robot_id: int, team: Team = Team.BLUE) -> RadioCommand | None:
        """The record for one robot, or None when the batch has none."""
        for c in self.commands:
            if c.robot_id == robot_id and c.team == team:
                return c
        return None


@dataclass(frozen=True)
class RobotFeedback:
    """One robot's status as carried by a :class:`Feedback` record.

    Attributes:
        robot_id: Robot id within its team, 0–15.
        team: Team colour of the robot.
        battery_v: Battery voltage (V), 0–65.535, 1 mV on the wire.
        ball_in_dribbler: The ball sensor sees the ball.
        kicker_charged: The kicker capacitor is charged.
        link_quality: Fraction of radio frames received intact recently, in [0, 1], 1 % on the wire.
        last_seq: Sequence number of the last command batch the robot accepted, None before the first.
    """

    robot_id: int
    team: Team = Team.BLUE
    battery_v: float = 0.0
    ball_in_dribbler: bool = False
    kicker_charged: bool = False
    link_quality: float = 0.0
    last_seq: int | None = None


@dataclass(frozen=True)
class Feedback:
    """Base station → host: the latest status of up to :data:`MAX_RECORDS` robots.

    Attributes:
        seq: Sequence number of the packet (uint16, the sender's own counter).
        robots: The records, at most one per (team, id).
    """

    seq: int
    robots: tuple[RobotFeedback, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "robots", tuple(self.robots))


@dataclass(frozen=True)
class Ping:
    """Either direction: please answer with a :class:`Pong`.

    Attributes:
        seq: Sequence number of the packet (uint16).
        token: Opaque uint32 echoed in the answer (the host puts its clock in µs, mod 2**32).
    """

    seq: int
    token: int = 0


@dataclass(frozen=True)
class Pong:
    """The answer to a :class:`Ping`.

    Attributes:
        seq: Sequence number of the packet (uint16, the answerer's own counter).
        ping_seq: ``seq`` of the ping answered.
        token: ``token`` of the ping answered.
    """

    seq: int
    ping_seq: int = 0
    token: int = 0


Message = Union[CommandBatch, Feedback, Ping, Pong]
"""Any decoded message."""

# ------------------------------------------------------------------------------------------------- CRC and COBS


def _crc_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return tuple(table)


_CRC_TABLE = _crc_table()


def crc16_ccitt_false(data: bytes | bytearray | memoryview, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, MSB first, no final xor (``b"123456789"`` → 0x29B1).

    Args:
        data: Bytes to checksum.
        crc: Running value, to checksum in pieces (``crc16(b, crc16(a)) == crc16(a + b)``).
    """
    table = _CRC_TABLE
    for b in bytes(data):
        crc = ((crc << 8) & 0xFFFF) ^ table[((crc >> 8) ^ b) & 0xFF]
    return crc


def cobs_encode(data: bytes | bytearray | memoryview) -> bytes:
    """COBS-encode ``data`` (canonical form; the result has no 0x00 byte and no delimiter).

    The output is at most ``len(data) + 1 + len(data) // 254`` bytes.
    """
    data = bytes(data)
    out = bytearray(b"\x00")
    code_at = 0
    code = 1
    n = len(data)
    for i, b in enumerate(data):
        if b == 0:
            out[code_at] = code
            code_at = len(out)
            out.append(0)
            code = 1
        else:
            out.append(b)
            code += 1
            if code == 0xFF and i + 1 < n:
                out[code_at] = code
                code_at = len(out)
                out.append(0)
                code = 1
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes | bytearray | memoryview) -> bytes:
    """Decode one COBS-encoded block (delimiter already removed).

    Raises:
        CobsDecodeError: if ``data`` is empty, holds a 0x00, or a code byte points past its end.
    """
    data = bytes(data)
    n = len(data)
    if n == 0:
        raise CobsDecodeError("empty COBS block")
    out = bytearray()
    i = 0
    while i < n:
        code = data[i]
        if code == 0:
            raise CobsDecodeError(f"zero byte inside a COBS block at offset {i}")
        end = i + code
        if end > n:
            raise CobsDecodeError(f"COBS code 0x{code:02X} at offset {i} points past the end ({n} bytes)")
        block = data[i + 1 : end]
        if 0 in block:
            raise CobsDecodeError(f"zero byte inside a COBS block at offset {i + 1 + block.index(0)}")
        out += block
        i = end
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)


# ---------------------------------------------------------------------------------------------- field encoding


def _number(field_name: str, value: object) -> float:
    if isinstance(value, bool):
        return float(value)
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RadioProtocolError(f"{field_name}={value!r} is not a number") from None


def _quantize(field_name: str, value: object, scale: float, low_raw: int, high_raw: int, unit: str) -> int:
    """``value`` (SI) → wire integer, or :class:`RadioRangeError` naming the field and the SI range."""
    number = _number(field_name, value)
    scaled = number * scale
    if math.isfinite(scaled):
        raw = round(scaled)
        if low_raw <= raw <= high_raw:
            return raw
    raise RadioRangeError(field_name, number, low_raw / scale, high_raw / scale, unit)


def _integer(field_name: str, value: object, low: int, high: int) -> int:
    try:
        v = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        if isinstance(value, float) and value.is_integer():
            v = int(value)
        else:
            raise RadioProtocolError(f"{field_name}={value!r} is not an integer") from None
    if not low <= v <= high:
        raise RadioRangeError(field_name, v, low, high)
    return v


def _team_bit(field_name: str, team: object) -> int:
    try:
        return _TEAM_BIT if Team.parse(team) is Team.YELLOW else 0  # type: ignore[arg-type]
    except ValueError:
        raise RadioProtocolError(f"{field_name}={team!r} is not a team ('blue' or 'yellow')") from None


def _check_unique(kind: str, keys: list[tuple[Team, int]], error: type[RadioProtocolError]) -> None:
    seen: set[tuple[Team, int]] = set()
    for key in keys:
        if key in seen:
            raise error(f"{kind}: two records for {key[0].value} robot {key[1]}")
        seen.add(key)


def _pack_command(c: RadioCommand) -> bytes:
    rid = _integer("robot_id", c.robot_id, 0, _ID_MASK)
    b0 = rid | _team_bit("team", c.team) | (_CHIP_BIT if c.chip else 0) | (_HALT_BIT if c.halt else 0)
    vx = _quantize("vx", c.vx, _VEL_SCALE, -_VEL_RAW, _VEL_RAW, "m/s")
    vy = _quantize("vy", c.vy, _VEL_SCALE, -_VEL_RAW, _VEL_RAW, "m/s")
    omega = _quantize("omega", c.omega, _VEL_SCALE, -_VEL_RAW, _VEL_RAW, "rad/s")
    kick = _quantize("kick_speed", c.kick_speed, _KICK_SCALE, 0, _KICK_RAW, "m/s")
    dribble = _quantize("dribble", c.dribble, _DRIBBLE_SCALE, 0, _DRIBBLE_RAW, "")
    if c.halt and (vx or vy or omega or kick or dribble or c.chip):
        raise RadioProtocolError(
            f"robot {rid}: a halted command must have vx, vy, omega, kick_speed, dribble 0 and chip False "
            f"(got vx={c.vx!r}, vy={c.vy!r}, omega={c.omega!r}, kick_speed={c.kick_speed!r}, "
            f"dribble={c.dribble!r}, chip={c.chip!r})"
        )
    return _CMD_RECORD.pack(b0, vx, vy, omega, kick, dribble)


def _unpack_command(buf: bytes, offset: int, index: int) -> RadioCommand:
    b0, vx, vy, omega, kick, dribble = _CMD_RECORD.unpack_from(buf, offset)
    where = f"command record {index}"
    if b0 & _CMD_RESERVED_BIT:
        raise FieldDecodeError(f"{where}: reserved bit 7 of byte 0 is set (0x{b0:02X})")
    for name, raw in (("vx", vx), ("vy", vy), ("omega", omega)):
        if raw < -_VEL_RAW:
            raise FieldDecodeError(f"{where}: {name}={raw} is the reserved value -32768")
    if dribble > _DRIBBLE_RAW:
        raise FieldDecodeError(f"{where}: dribble={dribble} % is out of range [0, 100]")
    halt = bool(b0 & _HALT_BIT)
    chip = bool(b0 & _CHIP_BIT)
    if halt and (vx or vy or omega or kick or dribble or chip):
        raise FieldDecodeError(f"{where}: halt is set but the other fields are not all zero")
    return RadioCommand(
        robot_id=b0 & _ID_MASK,
        team=Team.YELLOW if b0 & _TEAM_BIT else Team.BLUE,
        vx=vx / _VEL_SCALE,
        vy=vy / _VEL_SCALE,
        omega=omega / _VEL_SCALE,
        kick_speed=kick / _KICK_SCALE,
        chip=chip,
        dribble=dribble / _DRIBBLE_SCALE,
        halt=halt,
    )


def _pack_feedback(r: RobotFeedback) -> bytes:
    rid = _integer("robot_id", r.robot_id, 0, _ID_MASK)
    b0 = rid | _team_bit("team", r.team) | (_BALL_BIT if r.ball_in_dribbler else 0)
    b0 |= _CHARGED_BIT if r.kicker_charged else 0
    battery = _quantize("battery_v", r.battery_v, _BATTERY_SCALE, 0, _BATTERY_RAW, "V")
    quality = _quantize("link_quality", r.link_quality, _QUALITY_SCALE, 0, _QUALITY_RAW, "")
    last_seq = 0
    if r.last_seq is not None:
        b0 |= _ACK_VALID_BIT
        last_seq = _integer("last_seq", r.last_seq, 0, 0xFFFF)
    return _FB_RECORD.pack(b0, battery, quality, last_seq)


def _unpack_feedback(buf: bytes, offset: int, index: int) -> RobotFeedback:
    b0, battery, quality, last_seq = _FB_RECORD.unpack_from(buf, offset)
    where = f"feedback record {index}"
    if quality > _QUALITY_RAW:
        raise FieldDecodeError(f"{where}: link_quality={quality} % is out of range [0, 100]")
    ack_valid = bool(b0 & _ACK_VALID_BIT)
    if not ack_valid and last_seq != 0:
        raise FieldDecodeError(f"{where}: last_seq={last_seq} without the ack-valid bit (must be 0)")
    return RobotFeedback(
        robot_id=b0 & _ID_MASK,
        team=Team.YELLOW if b0 & _TEAM_BIT else Team.BLUE,
        battery_v=battery / _BATTERY_SCALE,
        ball_in_dribbler=bool(b0 & _BALL_BIT),
        kicker_charged=bool(b0 & _CHARGED_BIT),
        link_quality=quality / _QUALITY_SCALE,
        last_seq=last_seq if ack_valid else None,
    )


# --------------------------------------------------------------------------------------------- packets, frames


def _payload(message: Message) -> tuple[int, bytes]:
    if isinstance(message, CommandBatch):
        if len(message.commands) > MAX_RECORDS:
            raise RadioRangeError("commands (record count)", len(message.commands), 0, MAX_RECORDS)
        records = [_pack_command(c) for c in message.commands]
        _check_unique("command batch", [(Team.parse(c.team), c.robot_id) for c in message.commands], RadioProtocolError)
        flags = (COMMAND_FLAG_HALT_ALL if message.halt_all or message.watchdog else 0) | (
            COMMAND_FLAG_WATCHDOG if message.watchdog else 0
        )
        return MSG_COMMAND, bytes([len(records), flags]) + b"".join(records)
    if isinstance(message, Feedback):
        if len(message.robots) > MAX_RECORDS:
            raise RadioRangeError("robots (record count)", len(message.robots), 0, MAX_RECORDS)
        records = [_pack_feedback(r) for r in message.robots]
        _check_unique("feedback", [(Team.parse(r.team), r.robot_id) for r in message.robots], RadioProtocolError)
        return MSG_FEEDBACK, bytes([len(records)]) + b"".join(records)
    if isinstance(message, Ping):
        return MSG_PING, _PING.pack(_integer("token", message.token, 0, 0xFFFFFFFF))
    if isinstance(message, Pong):
        ping_seq = _integer("ping_seq", message.ping_seq, 0, 0xFFFF)
        return MSG_PONG, _PONG.pack(ping_seq, _integer("token", message.token, 0, 0xFFFFFFFF))
    raise RadioProtocolError(f"not a radio message: {message!r}")


def encode_packet(message: Message) -> bytes:
    """Header, payload and CRC of ``message`` (before COBS).

    Raises:
        RadioProtocolError: a field is out of range (:class:`RadioRangeError`), not a number, two records are
            for the same robot, or ``message`` is not a message.
    """
    msg_type, payload = _payload(message)
    seq = _integer("seq", message.seq, 0, 0xFFFF)
    body = _HEADER.pack(VERSION_BYTE, msg_type, seq, len(payload)) + payload
    return body + struct.pack("<H", crc16_ccitt_false(body))


def _decode_payload(msg_type: int, seq: int, payload: bytes) -> Message:
    n = len(payload)
    if msg_type == MSG_COMMAND:
        if n < 2:
            raise PayloadLengthError(f"command payload of {n} bytes; needs at least 2 (count, flags)")
        count, flags = payload[0], payload[1]
        if count > MAX_RECORDS:
            raise FieldDecodeError(f"command batch with {count} records; at most {MAX_RECORDS}")
        if n != 2 + count * COMMAND_RECORD_SIZE:
            raise PayloadLengthError(
                f"command payload of {n} bytes for {count} records; expected {2 + count * COMMAND_RECORD_SIZE}"
            )
        if flags & ~_COMMAND_FLAGS_KNOWN:
            raise FieldDecodeError(f"command batch flags 0x{flags:02X} have reserved bits set")
        if flags & COMMAND_FLAG_WATCHDOG and not flags & COMMAND_FLAG_HALT_ALL:
            raise FieldDecodeError("command batch flag WATCHDOG without HALT_ALL")
        commands = [_unpack_command(payload, 2 + i * COMMAND_RECORD_SIZE, i) for i in range(count)]
        _check_unique("command batch", [(c.team, c.robot_id) for c in commands], FieldDecodeError)
        return CommandBatch(
            seq=seq,
            commands=tuple(commands),
            halt_all=bool(flags & COMMAND_FLAG_HALT_ALL),
            watchdog=bool(flags & COMMAND_FLAG_WATCHDOG),
        )
    if msg_type == MSG_FEEDBACK:
        if n < 1:
            raise PayloadLengthError("feedback payload of 0 bytes; needs at least 1 (count)")
        count = payload[0]
        if count > MAX_RECORDS:
            raise FieldDecodeError(f"feedback with {count} records; at most {MAX_RECORDS}")
        if n != 1 + count * FEEDBACK_RECORD_SIZE:
            raise PayloadLengthError(
                f"feedback payload of {n} bytes for {count} records; expected {1 + count * FEEDBACK_RECORD_SIZE}"
            )
        robots = [_unpack_feedback(payload, 1 + i * FEEDBACK_RECORD_SIZE, i) for i in range(count)]
        _check_unique("feedback", [(r.team, r.robot_id) for r in robots], FieldDecodeError)
        return Feedback(seq=seq, robots=tuple(robots))
    if msg_type == MSG_PING:
        if n != _PING.size:
            raise PayloadLengthError(f"ping payload of {n} bytes; expected {_PING.size}")
        return Ping(seq=seq, token=_PING.unpack(payload)[0])
    if msg_type == MSG_PONG:
        if n != _PONG.size:
            raise PayloadLengthError(f"pong payload of {n} bytes; expected {_PONG.size}")
        ping_seq, token = _PONG.unpack(payload)
        return Pong(seq=seq, ping_seq=ping_seq, token=token)
    raise UnknownMessageTypeError(f"unknown message type 0x{msg_type:02X}")


def decode_packet(packet: bytes | bytearray | memoryview) -> Message:
    """Decode one packet (after COBS decoding): header, CRC, payload.

    Checks, in this order: length ≥ 7, CRC, header byte 0 (magic and version), payload length against the
    header, message type, record count, payload length against the record count, field ranges, reserved bits,
    duplicate records.

    Raises:
        RadioDecodeError: a subclass naming what is wrong; no other exception for any input bytes.
    """
    try:
        packet = bytes(packet)
    except TypeError:
        raise RadioDecodeError(f"not bytes: {type(packet).__name__}") from None
    n = len(packet)
    if n < HEADER_SIZE + CRC_SIZE:
        raise FrameTooShortError(f"packet of {n} bytes; a header and a CRC take {HEADER_SIZE + CRC_SIZE}")
    body, (crc,) = packet[:-CRC_SIZE], struct.unpack("<H", packet[-CRC_SIZE:])
    computed = crc16_ccitt_false(body)
    if crc != computed:
        raise CrcMismatchError(f"CRC 0x{crc:04X} received, 0x{computed:04X} computed over {len(body)} bytes")
    version, msg_type, seq, length = _HEADER.unpack_from(body)
    if version != VERSION_BYTE:
        if version & 0xF0 != MAGIC:
            raise VersionMismatchError(f"header byte 0x{version:02X} lacks the magic nibble 0xA")
        raise VersionMismatchError(
            f"protocol version {version & 0x0F} received; this implementation speaks {PROTOCOL_VERSION}"
        )
    payload = body[HEADER_SIZE:]
    if length != len(payload):
        raise PayloadLengthError(f"header says {length} payload bytes, the packet holds {len(payload)}")
    try:
        return _decode_payload(msg_type, seq, payload)
    except RadioDecodeError:
        raise
    except (struct.error, ValueError, IndexError) as e:  # defensive: the checks above should make these impossible
        raise FieldDecodeError(f"malformed payload: {e}") from None


def encode_frame(message: Message) -> bytes:
    """``message`` ready for the wire: COBS-encoded packet followed by the 0x00 delimiter."""
    return cobs_encode(encode_packet(message)) + b"\x00"


def decode_frame(frame: bytes | bytearray | memoryview) -> Message:
    """Decode one frame (with or without its trailing 0x00 delimiter).

    Raises:
        RadioDecodeError: a subclass naming what is wrong; no other exception for any input bytes.
    """
    try:
        frame = bytes(frame)
    except TypeError:
        raise RadioDecodeError(f"not bytes: {type(frame).__name__}") from None
    if frame.endswith(b"\x00"):
        frame = frame[:-1]
    if len(frame) > MAX_ENCODED_FRAME:
        raise PayloadLengthError(f"frame of {len(frame)} bytes; at most {MAX_ENCODED_FRAME}")
    return decode_packet(cobs_decode(frame))


def frame_size(n_commands: int) -> int:
    """Bytes on the wire (delimiter included) of a command batch of ``n_commands`` records (0–16)."""
    packet = HEADER_SIZE + 2 + n_commands * COMMAND_RECORD_SIZE + CRC_SIZE
    return packet + 1 + packet // 254 + 1


def seq_next(seq: int) -> int:
    """The sequence number after ``seq`` (uint16, 65535 → 0)."""
    return (seq + 1) & 0xFFFF


def seq_newer(a: int, b: int) -> bool:
    """True when sequence number ``a`` is newer than ``b`` (serial-number arithmetic, RFC 1982, 16 bits)."""
    d = (a - b) & 0xFFFF
    return 0 < d < 0x8000


# ------------------------------------------------------------------------------------------------ stream reader


@dataclass
class FrameStats:
    """What a :class:`FrameReader` has seen.

    Attributes:
        frames: Frames decoded into messages.
        corrupt: Frames dropped because they failed to decode (COBS, CRC, version, type, length, fields).
        oversized: Runs of bytes longer than the maximum frame size, discarded up to the next delimiter.
        bytes_discarded: Bytes thrown away by drops (corrupt frames, oversized runs, resets).
        errors: Drops per error class name (``"CrcMismatchError"``, ``"Oversized"``, ...).
    """

    frames: int = 0
    corrupt: int = 0
    oversized: int = 0
    bytes_discarded: int = 0
    errors: Counter[str] = field(default_factory=Counter)

    @property
    def dropped(self) -> int:
        """Every frame (or run of bytes between delimiters) that did not yield a message."""
        return self.corrupt + self.oversized


class FrameReader:
    """Streaming decoder: feed byte chunks split anywhere, get messages; never raises on bad bytes.

    Bytes are collected up to each 0x00 delimiter and the block is decoded. A block that fails to decode is
    dropped and counted (so garbage, byte loss and a stream joined mid-frame each cost the frames they touch,
    and decoding resumes after the next 0x00). A block that grows beyond ``max_frame`` bytes is discarded up
    to the next delimiter and counted as oversized. Empty blocks (two delimiters in a row) are ignored.

    Args:
        max_frame: Largest encoded frame accepted, delimiter excluded (bytes).
    """

    def __init__(self, max_frame: int = MAX_ENCODED_FRAME) -> None:
        if max_frame < 1:
            raise ValueError(f"max_frame={max_frame} must be at least 1")
        self.max_frame = max_frame
        self.stats = FrameStats()
        self.last_error: RadioDecodeError | None = None
        self._buf = bytearray()
        self._skipping = False

    @property
    def pending(self) -> int:
        """Bytes buffered for a frame not yet delimited."""
        return len(self._buf)

    def reset(self) -> None:
        """Forget a partial frame (after a reconnect); a non-empty one counts as corrupt."""
        if self._buf:
            self._drop("Truncated", len(self._buf))
        self._buf.clear()
        self._skipping = False

    def _drop(self, reason: str, nbytes: int, *, oversized: bool = False) -> None:
        if oversized:
            self.stats.oversized += 1
        else:
            self.stats.corrupt += 1
        self.stats.errors[reason] += 1
        self.stats.bytes_discarded += nbytes

    def _append(self, chunk: bytes) -> None:
        if self._skipping:
            self.stats.bytes_discarded += len(chunk)
            return
        self._buf += chunk
        if len(self._buf) > self.max_frame:
            self._drop("Oversized", len(self._buf), oversized=True)
            self._buf.clear()
            self._skipping = True

    def feed(self, data: bytes | bytearray | memoryview) -> list[Message]:
        """Take the next chunk of the stream; return the messages completed by it, oldest first."""
        data = bytes(data)
        out: list[Message] = []
        start = 0
        while True:
            end = data.find(0, start)
            if end < 0:
                self._append(data[start:])
                return out
            self._append(data[start:end])
            start = end + 1
            if self._skipping:
                self._skipping = False
                continue
            if not self._buf:
                continue
            frame = bytes(self._buf)
            self._buf.clear()
            try:
                out.append(decode_frame(frame))
            except RadioDecodeError as e:
                self.last_error = e
                self._drop(type(e).__name__, len(frame))
            else:
                self.stats.frames += 1

    def feed_all(self, chunks: Iterable[bytes]) -> list[Message]:
        """:meth:`feed` each chunk; all messages, oldest first."""
        out: list[Message] = []
        for chunk in chunks:
            out.extend(self.feed(chunk))
        return out
