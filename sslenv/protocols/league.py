"""Codecs between the project's types and the league's protobuf messages.

Units: the league's vision and referee messages measure positions in **millimetres** (SSL-Vision frame:
origin at the centre spot, x along the field's length) and angles in radians; their times are seconds
(vision, a double) or microseconds (referee, integers) on the sender's clock. The project's types are SI
(metres, radians, seconds) in the same league frame, so a codec only scales by 1000 and converts times. The
grSim and simulation-protocol commands are SI already (m/s, rad/s; grSim's teleport heading is in degrees,
the simulation protocol's kick angle too, its dribbler speed in rpm).

Every ``decode_*`` function raises :class:`ProtocolError` (a ``ValueError``) for a datagram that does not
parse, lacks a field it needs, or carries a value outside :class:`VisionLimits` / :class:`RefereeLimits`;
receivers count those as dropped. Needs the protobuf runtime (``pip install 'ssl-soccer[hardware]'``).

=============================  ===========================================================================
message                        functions
=============================  ===========================================================================
``SSL_WrapperPacket``          :func:`encode_vision`, :func:`encode_detection`, :func:`encode_geometry`,
                               :func:`decode_vision` → :class:`VisionPacket`
``Referee``                    :func:`encode_referee`, :func:`decode_referee` → :class:`RefereePacket`
``grSim_Packet``               :func:`encode_grsim_commands`, :func:`encode_grsim_replacement`,
                               :func:`decode_grsim_packet` → :class:`GrSimPacket`
``RobotControl``               :func:`encode_robot_control`, :func:`decode_robot_control` →
                               list of :class:`SimRobotCommand`
``SimulatorCommand``           :func:`encode_simulator_command`, :func:`decode_simulator_command` →
                               :class:`Teleport`
``RobotControlResponse`` /     :func:`encode_robot_control_response`, :func:`decode_robot_control_response`,
``SimulatorResponse``          :func:`encode_simulator_response`
=============================  ===========================================================================
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

try:
    from google.protobuf.message import DecodeError, EncodeError
except ImportError as e:  # pragma: no cover - the hardware extra is missing
    raise ImportError("the league protocols need the protobuf runtime: pip install 'ssl-soccer[hardware]'") from e

from sslenv.field import FIELD_PRESETS, FieldGeometry
from sslenv.protocols.gen import (
    grSim_Packet_pb2,
    ssl_gc_common_pb2,
    ssl_gc_referee_message_pb2,
    ssl_simulation_control_pb2,
    ssl_simulation_robot_control_pb2,
    ssl_simulation_robot_feedback_pb2,
    ssl_vision_geometry_pb2,
    ssl_vision_wrapper_pb2,
)
from sslenv.types import BallDetection, DetectionFrame, RefereeCommand, RefereeState, RobotDetection, Stage, Team

__all__ = [
    "MM_PER_M",
    "DRIBBLER_MAX_RPM",
    "ProtocolError",
    "VisionLimits",
    "RefereeLimits",
    "VisionPacket",
    "RefereePacket",
    "Teleport",
    "GrSimPacket",
    "SimRobotCommand",
    "encode_detection",
    "encode_geometry",
    "encode_vision",
    "decode_vision",
    "geometry_from_sizes",
    "encode_referee",
    "decode_referee",
    "encode_grsim_commands",
    "encode_grsim_replacement",
    "decode_grsim_packet",
    "encode_robot_control",
    "decode_robot_control",
    "robot_control_rows",
    "encode_simulator_command",
    "decode_simulator_command",
    "encode_robot_control_response",
    "decode_robot_control_response",
    "encode_simulator_response",
]

MM_PER_M = 1000.0
DRIBBLER_MAX_RPM = 10000.0
"""Dribbler speed (rpm) that a command row's dribble = 1 maps to in the simulation protocol."""

_US = 1_000_000
_WRAPPER = ssl_vision_wrapper_pb2.SSL_WrapperPacket
_REFEREE = ssl_gc_referee_message_pb2.Referee
_SOURCE_OTHER = ssl_vision_wrapper_pb2.SSL_SOURCE_OTHER

# league referee commands the project does not model, mapped to what a team must do (league rules)
_COMMAND_FALLBACK = {
    10: RefereeCommand.DIRECT_FREE_YELLOW,  # INDIRECT_FREE_YELLOW (deprecated): a free kick
    11: RefereeCommand.DIRECT_FREE_BLUE,
    14: RefereeCommand.STOP,  # GOAL_YELLOW (deprecated): treat as STOP
    15: RefereeCommand.STOP,
    16: RefereeCommand.STOP,  # BALL_PLACEMENT_YELLOW: STOP for the project's teams (no placement skill)
    17: RefereeCommand.STOP,
}
# league stages the project does not model (extra time, shoot-out), mapped onto the nearest normal stage
_STAGE_FALLBACK = {
    5: Stage.NORMAL_HALF_TIME,
    6: Stage.NORMAL_FIRST_HALF_PRE,
    7: Stage.NORMAL_FIRST_HALF,
    8: Stage.NORMAL_HALF_TIME,
    9: Stage.NORMAL_SECOND_HALF_PRE,
    10: Stage.NORMAL_SECOND_HALF,
    11: Stage.NORMAL_HALF_TIME,
    12: Stage.NORMAL_SECOND_HALF,
}
_COMMANDS = {int(c): c for c in RefereeCommand}
_STAGES = {int(s): s for s in Stage}


class ProtocolError(ValueError):
    """A datagram that is not a valid league message, or whose values are out of range.

    Attributes:
        reason: ``"parse"`` (not the message), ``"missing"`` (a needed field is absent) or ``"range"``.
    """

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason = reason


@dataclass(frozen=True)
class VisionLimits:
    """What a vision datagram may carry; anything beyond is rejected as ``"range"``.

    Attributes:
        max_abs_position_m: Largest |x| or |y| of a detection (m); the largest field with run-off is
            about 6.9 × 5.1 m.
        max_robot_id: Largest robot id (the league's patterns go to 15).
        max_camera_id: Largest camera id.
        max_objects: Most balls, and most robots of one colour, in one frame.
        max_processing_s: Largest ``t_sent - t_capture`` (s).
        min_confidence: Detections below this confidence are left out (not an error).
    """

    max_abs_position_m: float = 20.0
    max_robot_id: int = 15
    max_camera_id: int = 31
    max_objects: int = 64
    max_processing_s: float = 10.0
    min_confidence: float = 0.0


@dataclass(frozen=True)
class RefereeLimits:
    """What a referee datagram may carry; anything beyond is rejected as ``"range"``.

    Attributes:
        max_score: Largest score of a team.
        max_robot_id: Largest goalkeeper id.
        max_abs_position_m: Largest |x| or |y| of the designated position (m).
        max_abs_stage_time_s: Largest |stage_time_left| (s).
    """

    max_score: int = 1000
    max_robot_id: int = 15
    max_abs_position_m: float = 20.0
    max_abs_stage_time_s: float = 24 * 3600.0


@dataclass(frozen=True)
class VisionPacket:
    """A decoded SSL-Vision datagram.

    Attributes:
        detection: The camera frame, if the packet had one (times as sent: the sender's clock, s).
        geometry: The field, if the packet had geometry.
        ball_radius: Ball radius from the geometry (m), if given.
        max_robot_radius: Largest robot radius from the geometry (m), if given.
        source: The ``SSL_Source`` value (0 when not set).
    """

    detection: DetectionFrame | None = None
    geometry: FieldGeometry | None = None
    ball_radius: float | None = None
    max_robot_radius: float | None = None
    source: int = 0


@dataclass(frozen=True)
class RefereePacket:
    """A decoded referee datagram.

    Attributes:
        state: The referee state (``command_time`` on the sender's clock, s; ``ball_in_play`` is False:
            it is not on the wire, a backend derives it from the ball).
        packet_time: When the packet was sent (s, the sender's clock).
        command: The league command number (may be one the project maps onto another, e.g.
            ``BALL_PLACEMENT_BLUE`` → ``STOP``).
        stage: The league stage number.
        next_command: The command announced to follow, if any.
        source_identifier: The sender's id (empty if not set).
        blue_name: Blue team's name.
        yellow_name: Yellow team's name.
    """

    state: RefereeState
    packet_time: float
    command: int
    stage: int
    next_command: RefereeCommand | None = None
    source_identifier: str = ""
    blue_name: str = ""
    yellow_name: str = ""


@dataclass(frozen=True)
class Teleport:
    """Robots and ball to place (league frame).

    Attributes:
        robots: (team, robot id) → (x m, y m, orientation rad).
        ball: (x, y, vx, vy) in m and m/s, or None to leave the ball.
        unsupported: What a decoded command asked for that is not applied (e.g. ``"present"``).
    """

    robots: Mapping[tuple[Team, int], tuple[float, float, float]] = field(default_factory=dict)
    ball: tuple[float, float, float, float] | None = None
    unsupported: tuple[str, ...] = ()


@dataclass(frozen=True)
class GrSimPacket:
    """A decoded ``grSim_Packet``.

    Attributes:
        team: Team of the commands (None when the packet had none).
        commands: Robot id → command row (vx, vy, ω, kick speed, dribble), robot frame, SI.
        teleport: Replacements, if any.
    """

    team: Team | None
    commands: Mapping[int, np.ndarray]
    teleport: Teleport | None = None


@dataclass(frozen=True)
class SimRobotCommand:
    """One robot's command from a ``RobotControl`` message.

    Attributes:
        robot_id: Robot id.
        move: ``"local"`` (vx forward, vy left: robot frame), ``"global"`` (vx, vy along the field's x and y),
            ``"wheel"`` (not supported by the embedded simulator) or ``"none"`` (no move command: keep moving).
        vx: m/s (frame per ``move``).
        vy: m/s.
        omega: Counter-clockwise rotation speed (rad/s).
        kick_speed: m/s, 0 for no kick.
        kick_angle: degrees above the ground (0 = flat).
        dribbler_rpm: Dribbler speed (rpm).
    """

    robot_id: int
    move: str
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    kick_speed: float = 0.0
    kick_angle: float = 0.0
    dribbler_rpm: float = 0.0


# ============================================================================================== helpers
def _parse(cls: Any, data: bytes) -> Any:
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise ProtocolError("parse", f"expected bytes, got {type(data).__name__}")
    msg = cls()
    try:
        msg.ParseFromString(bytes(data))
    except (DecodeError, RuntimeError, ValueError, NotImplementedError) as exc:
        raise ProtocolError("parse", f"not a {cls.DESCRIPTOR.name}: {exc}") from None
    return msg


def _need(msg: Any, *names: str) -> None:
    for name in names:
        if not msg.HasField(name):
            raise ProtocolError("missing", f"{msg.DESCRIPTOR.name}.{name} is not set")


def _finite(value: float, what: str) -> float:
    if not math.isfinite(value):
        raise ProtocolError("range", f"{what} is not finite ({value!r})")
    return value


def _position(x_mm: float, y_mm: float, limit_m: float, what: str) -> tuple[float, float]:
    x, y = _finite(x_mm, what + ".x") / MM_PER_M, _finite(y_mm, what + ".y") / MM_PER_M
    if abs(x) > limit_m or abs(y) > limit_m:
        raise ProtocolError("range", f"{what} at ({x:.3f}, {y:.3f}) m is beyond {limit_m} m")
    return x, y


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _serialize(msg: Any) -> bytes:
    try:
        return msg.SerializeToString()
    except EncodeError as exc:  # a required field left unset: a bug in the encoder, not in the data
        raise ValueError(f"cannot encode {msg.DESCRIPTOR.name}: {exc}") from None


# ============================================================================================== vision
def _fill_detection(msg: Any, frame: DetectionFrame) -> None:
    msg.frame_number = int(frame.frame_number) & 0xFFFFFFFF
    msg.t_capture = float(frame.t_capture)
    msg.t_sent = float(frame.t_sent)
    msg.camera_id = int(frame.camera_id)
    for b in frame.balls:
        mb = msg.balls.add()
        mb.confidence = float(b.confidence)
        mb.x = b.x * MM_PER_M
        mb.y = b.y * MM_PER_M
        mb.pixel_x = 0.0
        mb.pixel_y = 0.0
    for robots, target in ((frame.robots_yellow, msg.robots_yellow), (frame.robots_blue, msg.robots_blue)):
        for r in robots:
            mr = target.add()
            mr.confidence = float(r.confidence)
            mr.robot_id = int(r.robot_id)
            mr.x = r.x * MM_PER_M
            mr.y = r.y * MM_PER_M
            mr.orientation = float(r.orientation)
            mr.pixel_x = 0.0
            mr.pixel_y = 0.0


def _line(msg: Any, name: str, kind: int, x1: float, y1: float, x2: float, y2: float, thickness: float) -> None:
    line = msg.field_lines.add()
    line.name = name
    line.p1.x, line.p1.y = x1, y1
    line.p2.x, line.p2.y = x2, y2
    line.thickness = thickness
    line.type = kind


def _fill_geometry(msg: Any, f: FieldGeometry, ball_radius_m: float, max_robot_radius_m: float) -> None:
    geo = ssl_vision_geometry_pb2
    size = msg.field
    mm = MM_PER_M
    size.field_length = round(f.length * mm)
    size.field_width = round(f.width * mm)
    size.goal_width = round(f.goal_width * mm)
    size.goal_depth = round(f.goal_depth * mm)
    size.boundary_width = round(f.touch_runoff * mm)
    size.boundary_width_goal_line = round(f.goal_runoff * mm)
    size.penalty_area_depth = round(f.defense_depth * mm)
    size.penalty_area_width = round(f.defense_width * mm)
    size.center_circle_radius = round(f.center_circle_radius * mm)
    size.line_thickness = 10
    size.goal_height = 155
    size.ball_radius = ball_radius_m * mm
    size.max_robot_radius = max_robot_radius_m * mm
    hl, hw = size.field_length / 2, size.field_width / 2
    dd, dw = size.penalty_area_depth, size.penalty_area_width / 2
    t = float(size.line_thickness)
    _line(size, "TopTouchLine", geo.TopTouchLine, -hl, hw, hl, hw, t)
    _line(size, "BottomTouchLine", geo.BottomTouchLine, -hl, -hw, hl, -hw, t)
    _line(size, "LeftGoalLine", geo.LeftGoalLine, -hl, -hw, -hl, hw, t)
    _line(size, "RightGoalLine", geo.RightGoalLine, hl, -hw, hl, hw, t)
    _line(size, "HalfwayLine", geo.HalfwayLine, 0, -hw, 0, hw, t)
    _line(size, "CenterLine", geo.CenterLine, -hl, 0, hl, 0, t)
    _line(size, "LeftPenaltyStretch", geo.LeftPenaltyStretch, -hl + dd, -dw, -hl + dd, dw, t)
    _line(size, "RightPenaltyStretch", geo.RightPenaltyStretch, hl - dd, -dw, hl - dd, dw, t)
    _line(size, "LeftFieldLeftPenaltyStretch", geo.LeftFieldLeftPenaltyStretch, -hl, -dw, -hl + dd, -dw, t)
    _line(size, "LeftFieldRightPenaltyStretch", geo.LeftFieldRightPenaltyStretch, -hl, dw, -hl + dd, dw, t)
    _line(size, "RightFieldLeftPenaltyStretch", geo.RightFieldLeftPenaltyStretch, hl, dw, hl - dd, dw, t)
    _line(size, "RightFieldRightPenaltyStretch", geo.RightFieldRightPenaltyStretch, hl, -dw, hl - dd, -dw, t)
    arc = size.field_arcs.add()
    arc.name = "CenterCircle"
    arc.center.x, arc.center.y = 0.0, 0.0
    arc.radius = float(size.center_circle_radius)
    arc.a1, arc.a2 = 0.0, 2 * math.pi
    arc.thickness = t
    arc.type = geo.CenterCircle
    for i, (cx, cy) in enumerate(f.camera_positions()):
        cal = msg.calib.add()
        cal.camera_id = i
        cal.focal_length = 500.0
        cal.principal_point_x, cal.principal_point_y = 390.0, 290.0
        cal.distortion = 0.0
        cal.q0, cal.q1, cal.q2, cal.q3 = 1.0, 0.0, 0.0, 0.0
        cal.tx, cal.ty, cal.tz = 0.0, 0.0, f.camera_height * mm
        cal.derived_camera_world_tx = cx * mm
        cal.derived_camera_world_ty = cy * mm
        cal.derived_camera_world_tz = f.camera_height * mm


def encode_vision(
    frame: DetectionFrame | None = None,
    geometry: FieldGeometry | None = None,
    *,
    ball_radius_m: float = 0.0215,
    max_robot_radius_m: float = 0.09,
    source: int = _SOURCE_OTHER,
) -> bytes:
    """An ``SSL_WrapperPacket`` with a detection frame and/or the field geometry.

    Args:
        frame: Detections (league frame, m, rad; times in s on the sender's clock).
        geometry: The field (sizes rounded to whole mm; one camera calibration per camera strip).
        ball_radius_m: Ball radius for the geometry (m).
        max_robot_radius_m: Largest robot radius for the geometry (m).
        source: ``SSL_Source`` value.
    """
    msg = _WRAPPER()
    if frame is not None:
        _fill_detection(msg.detection, frame)
    if geometry is not None:
        _fill_geometry(msg.geometry, geometry, ball_radius_m, max_robot_radius_m)
    msg.source = source
    return _serialize(msg)


def encode_detection(frame: DetectionFrame) -> bytes:
    """An ``SSL_WrapperPacket`` with this detection frame only."""
    return encode_vision(frame)


def encode_geometry(field: FieldGeometry, **kwargs: float) -> bytes:
    """An ``SSL_WrapperPacket`` with this field's geometry only (see :func:`encode_vision`)."""
    return encode_vision(None, field, **kwargs)  # type: ignore[arg-type]


def _decode_robots(robots: Any, limits: VisionLimits, what: str) -> tuple[RobotDetection, ...]:
    if len(robots) > limits.max_objects:
        raise ProtocolError("range", f"{len(robots)} {what} robots in one frame (at most {limits.max_objects})")
    out = []
    for r in robots:
        if not (r.HasField("x") and r.HasField("y")):
            raise ProtocolError("missing", f"a {what} robot lacks x or y")
        if not r.HasField("robot_id"):
            continue  # an unidentified pattern: nothing to track it as
        rid = r.robot_id
        if rid > limits.max_robot_id:
            raise ProtocolError("range", f"{what} robot id {rid} > {limits.max_robot_id}")
        conf = _finite(r.confidence, "robot confidence")
        if not 0.0 <= conf <= 1.0:
            raise ProtocolError("range", f"robot confidence {conf} outside [0, 1]")
        if conf < limits.min_confidence:
            continue
        x, y = _position(r.x, r.y, limits.max_abs_position_m, f"{what} robot {rid}")
        th = _finite(r.orientation, "robot orientation") if r.HasField("orientation") else 0.0
        if abs(th) > 1000.0:
            raise ProtocolError("range", f"robot orientation {th} rad")
        out.append(RobotDetection(int(rid), x, y, _wrap(th), conf))
    return tuple(out)


def _decode_detection(d: Any, limits: VisionLimits) -> DetectionFrame:
    _need(d, "frame_number", "t_capture", "t_sent", "camera_id")
    if d.camera_id > limits.max_camera_id:
        raise ProtocolError("range", f"camera id {d.camera_id} > {limits.max_camera_id}")
    t_capture = _finite(d.t_capture, "t_capture")
    t_sent = _finite(d.t_sent, "t_sent")
    if t_capture < 0 or t_sent < 0 or not -1e-3 <= t_sent - t_capture <= limits.max_processing_s:
        raise ProtocolError("range", f"times t_capture={t_capture} t_sent={t_sent} s are inconsistent")
    if len(d.balls) > limits.max_objects:
        raise ProtocolError("range", f"{len(d.balls)} balls in one frame (at most {limits.max_objects})")
    balls = []
    for b in d.balls:
        if not (b.HasField("x") and b.HasField("y")):
            raise ProtocolError("missing", "a ball lacks x or y")
        conf = _finite(b.confidence, "ball confidence")
        if not 0.0 <= conf <= 1.0:
            raise ProtocolError("range", f"ball confidence {conf} outside [0, 1]")
        if conf < limits.min_confidence:
            continue
        x, y = _position(b.x, b.y, limits.max_abs_position_m, "ball")
        balls.append(BallDetection(x, y, conf))
    blue = _decode_robots(d.robots_blue, limits, "blue")
    yellow = _decode_robots(d.robots_yellow, limits, "yellow")
    return DetectionFrame(int(d.frame_number), t_capture, t_sent, int(d.camera_id), tuple(balls), blue, yellow)


def geometry_from_sizes(
    length: float,
    width: float,
    goal_width: float,
    goal_depth: float,
    defense_depth: float,
    defense_width: float,
    center_circle_radius: float,
    touch_runoff: float,
    goal_runoff: float,
    cameras: int | None = None,
    camera_height: float | None = None,
    template: FieldGeometry | None = None,
) -> FieldGeometry:
    """A :class:`FieldGeometry` from league sizes (m). What the league does not send (name, walls, team
    size, kick limit) comes from ``template`` when it has the same length and width, else from the preset of
    that length and width, else from division B's rules (walls when there is no run-off).

    Raises:
        ProtocolError: for sizes a field cannot have.
    """
    if template is not None and not (abs(template.length - length) < 0.01 and abs(template.width - width) < 0.01):
        template = None  # another field: its rules need not apply
    if template is None:
        for preset in FIELD_PRESETS.values():
            if abs(preset.length - length) < 0.01 and abs(preset.width - width) < 0.01:
                template = preset
                break
    walls = touch_runoff == 0 and goal_runoff == 0
    if template is not None:
        name, robots, kick = template.name, template.robots_per_team, template.kick_max_speed
        walls = template.walls and walls
        cameras = template.cameras if cameras is None else cameras
        camera_height = template.camera_height if camera_height is None else camera_height
    else:
        name, robots, kick = "vision", 11 if length >= 10.5 else 6, 6.5
    try:
        return FieldGeometry(
            name=name,
            length=length,
            width=width,
            goal_width=goal_width,
            goal_depth=goal_depth,
            defense_width=defense_width,
            defense_depth=defense_depth,
            center_circle_radius=center_circle_radius,
            touch_runoff=touch_runoff,
            goal_runoff=goal_runoff,
            walls=walls,
            robots_per_team=robots,
            kick_max_speed=kick,
            cameras=max(1, cameras or 1),
            camera_height=camera_height if camera_height and camera_height > 0 else 4.0,
        )
    except (ValueError, TypeError) as exc:
        raise ProtocolError("range", f"not a field: {exc}") from None


def _decode_geometry(g: Any, template: FieldGeometry | None) -> tuple[FieldGeometry, float | None, float | None]:
    s = g.field
    _need(s, "field_length", "field_width", "goal_width", "goal_depth", "boundary_width")
    mm = MM_PER_M
    for name in ("field_length", "field_width", "goal_width", "goal_depth"):
        value = getattr(s, name)
        if not 0 < value <= 100_000:
            raise ProtocolError("range", f"{name} = {value} mm")
    for name in ("boundary_width", "boundary_width_goal_line", "penalty_area_depth", "penalty_area_width"):
        if not 0 <= getattr(s, name) <= 100_000:
            raise ProtocolError("range", f"{name} = {getattr(s, name)} mm")
    touch = s.boundary_width / mm
    goal_runoff = s.boundary_width_goal_line / mm if s.HasField("boundary_width_goal_line") else touch
    base = template
    length, width = s.field_length / mm, s.field_width / mm
    defense_depth = s.penalty_area_depth / mm if s.penalty_area_depth > 0 else (base.defense_depth if base else 1.0)
    defense_width = s.penalty_area_width / mm if s.penalty_area_width > 0 else (base.defense_width if base else 2.0)
    circle = s.center_circle_radius / mm if s.center_circle_radius > 0 else 0.5
    heights = [c.derived_camera_world_tz for c in g.calib if c.HasField("derived_camera_world_tz")]
    height = float(np.mean(heights)) / mm if heights and all(math.isfinite(h) for h in heights) else None
    field_ = geometry_from_sizes(
        length,
        width,
        s.goal_width / mm,
        s.goal_depth / mm,
        defense_depth,
        defense_width,
        circle,
        touch,
        goal_runoff,
        cameras=len(g.calib) or None,
        camera_height=height,
        template=template,
    )
    ball_r = s.ball_radius / mm if s.HasField("ball_radius") and math.isfinite(s.ball_radius) else None
    robot_r = s.max_robot_radius / mm if s.HasField("max_robot_radius") and math.isfinite(s.max_robot_radius) else None
    return field_, ball_r, robot_r


def decode_vision(
    data: bytes, limits: VisionLimits | None = None, template: FieldGeometry | None = None
) -> VisionPacket:
    """Decode an ``SSL_WrapperPacket`` (times as sent, positions in m).

    Args:
        data: The datagram.
        limits: Accepted ranges (default :class:`VisionLimits`).
        template: Where the geometry's missing rules come from (see :func:`geometry_from_sizes`).

    Raises:
        ProtocolError: see the module docstring.
    """
    limits = limits or VisionLimits()
    msg = _parse(_WRAPPER, data)
    detection = _decode_detection(msg.detection, limits) if msg.HasField("detection") else None
    geometry = ball_r = robot_r = None
    if msg.HasField("geometry"):
        geometry, ball_r, robot_r = _decode_geometry(msg.geometry, template)
    if detection is None and geometry is None:
        raise ProtocolError("missing", "SSL_WrapperPacket has neither detection nor geometry")
    return VisionPacket(detection, geometry, ball_r, robot_r, int(msg.source))


# ============================================================================================== referee
def _team_info(info: Any, name: str, score: int, goalie: int) -> None:
    info.name = name
    info.score = int(score)
    info.red_cards = 0
    info.yellow_cards = 0
    info.timeouts = 4
    info.timeout_time = 300 * _US
    info.goalkeeper = int(goalie)


def encode_referee(
    state: RefereeState,
    packet_time: float,
    *,
    time_offset: float = 0.0,
    source_identifier: str = "ssl-soccer",
    blue_name: str = "blue",
    yellow_name: str = "yellow",
    next_command: RefereeCommand | None = None,
) -> bytes:
    """A ``Referee`` datagram of ``state``.

    Args:
        state: The referee state (``command_time`` and ``packet_time`` in s; designated position in m).
        packet_time: When it is sent (s).
        time_offset: Added to both times before they become microseconds (e.g. to send UNIX times).
        source_identifier: Sender id.
        blue_name: Blue team's name.
        yellow_name: Yellow team's name.
        next_command: The command announced to follow, if any.
    """
    msg = _REFEREE()
    msg.source_identifier = source_identifier
    msg.packet_timestamp = max(0, round((packet_time + time_offset) * _US))
    msg.stage = int(state.stage)
    msg.stage_time_left = round(state.stage_time_left * _US)
    msg.command = int(state.command)
    msg.command_counter = int(state.command_counter) & 0xFFFFFFFF
    msg.command_timestamp = max(0, round((state.command_time + time_offset) * _US))
    _team_info(msg.yellow, yellow_name, state.score_yellow, state.yellow_goalie)
    _team_info(msg.blue, blue_name, state.score_blue, state.blue_goalie)
    if state.designated_position is not None:
        msg.designated_position.x = state.designated_position[0] * MM_PER_M
        msg.designated_position.y = state.designated_position[1] * MM_PER_M
    msg.blue_team_on_positive_half = bool(state.blue_on_positive_half)
    if next_command is not None:
        msg.next_command = int(next_command)
    return _serialize(msg)


def decode_referee(data: bytes, limits: RefereeLimits | None = None, *, time_offset: float = 0.0) -> RefereePacket:
    """Decode a ``Referee`` datagram.

    League commands the project does not model are mapped: indirect free kicks → direct free kicks, the
    deprecated GOAL_* and BALL_PLACEMENT_* → STOP; extra-time and shoot-out stages → the matching normal
    stage. :attr:`RefereePacket.command` and :attr:`RefereePacket.stage` keep the league's numbers.

    Args:
        data: The datagram.
        limits: Accepted ranges (default :class:`RefereeLimits`).
        time_offset: Subtracted from the times (s) after they become seconds.

    Raises:
        ProtocolError: see the module docstring.
    """
    limits = limits or RefereeLimits()
    msg = _parse(_REFEREE, data)
    _need(msg, "packet_timestamp", "stage", "command", "command_counter", "command_timestamp", "yellow", "blue")
    for team in (msg.yellow, msg.blue):
        _need(team, "score", "goalkeeper")
        if team.score > limits.max_score:
            raise ProtocolError("range", f"score {team.score} > {limits.max_score}")
        if team.goalkeeper > limits.max_robot_id:
            raise ProtocolError("range", f"goalkeeper {team.goalkeeper} > {limits.max_robot_id}")
    raw_command, raw_stage = int(msg.command), int(msg.stage)
    command = _COMMANDS.get(raw_command, _COMMAND_FALLBACK.get(raw_command))
    stage = _STAGES.get(raw_stage, _STAGE_FALLBACK.get(raw_stage))
    if command is None or stage is None:
        raise ProtocolError("range", f"unknown command {raw_command} or stage {raw_stage}")
    stage_left = msg.stage_time_left / _US
    if abs(stage_left) > limits.max_abs_stage_time_s:
        raise ProtocolError("range", f"stage_time_left {stage_left} s")
    designated = None
    if msg.HasField("designated_position"):
        p = msg.designated_position
        designated = _position(p.x, p.y, limits.max_abs_position_m, "designated_position")
    next_command = None
    if msg.HasField("next_command"):
        raw = int(msg.next_command)
        next_command = _COMMANDS.get(raw, _COMMAND_FALLBACK.get(raw))
    state = RefereeState(
        command=command,
        stage=stage,
        stage_time_left=stage_left,
        score_blue=int(msg.blue.score),
        score_yellow=int(msg.yellow.score),
        command_counter=int(msg.command_counter),
        command_time=msg.command_timestamp / _US - time_offset,
        ball_in_play=False,
        blue_on_positive_half=bool(msg.blue_team_on_positive_half),
        blue_goalie=int(msg.blue.goalkeeper),
        yellow_goalie=int(msg.yellow.goalkeeper),
        designated_position=designated,
    )
    return RefereePacket(
        state,
        msg.packet_timestamp / _US - time_offset,
        raw_command,
        raw_stage,
        next_command,
        msg.source_identifier,
        msg.blue.name,
        msg.yellow.name,
    )


# ============================================================================================== grSim
def _rows(rows: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    arr = np.asarray(rows, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 5:
        raise ValueError(f"command rows have shape (n, 5) (vx, vy, omega, kick_speed, dribble), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("command rows must be finite")
    return arr


def _ids(robot_ids: Sequence[int] | None, n: int) -> list[int]:
    ids = list(range(n)) if robot_ids is None else [int(i) for i in robot_ids]
    if len(ids) != n:
        raise ValueError(f"{len(ids)} robot ids for {n} command rows")
    return ids


def encode_grsim_commands(
    team: Team | str,
    rows: np.ndarray | Sequence[Sequence[float]],
    robot_ids: Sequence[int] | None = None,
    timestamp: float = 0.0,
) -> bytes:
    """A ``grSim_Packet`` commanding ``team``'s robots.

    Args:
        team: The team.
        rows: shape (n, 5): vx (forward), vy (left), ω (m/s, m/s, rad/s, robot frame), kick speed (m/s, flat;
            0 = none), dribble (> 0 turns grSim's spinner on).
        robot_ids: Id of each row (default 0..n-1).
        timestamp: The packet's timestamp (s).
    """
    arr = _rows(rows)
    team = Team.parse(team)
    pkt = grSim_Packet_pb2.grSim_Packet()
    cmds = pkt.commands
    cmds.timestamp = float(timestamp)
    cmds.isteamyellow = team is Team.YELLOW
    for rid, (vx, vy, w, kick, dribble) in zip(_ids(robot_ids, len(arr)), arr.tolist()):
        c = cmds.robot_commands.add()
        c.id = rid
        c.kickspeedx = kick
        c.kickspeedz = 0.0
        c.veltangent = vx
        c.velnormal = vy
        c.velangular = w
        c.spinner = dribble > 0.0
        c.wheelsspeed = False
    return _serialize(pkt)


def encode_grsim_replacement(teleport: Teleport) -> bytes:
    """A ``grSim_Packet`` placing robots and/or the ball (grSim's robot heading is in degrees)."""
    pkt = grSim_Packet_pb2.grSim_Packet()
    rep = pkt.replacement
    rep.SetInParent()
    for (team, rid), (x, y, th) in teleport.robots.items():
        r = rep.robots.add()
        r.x, r.y, r.dir = float(x), float(y), math.degrees(float(th))
        r.id = int(rid)
        r.yellowteam = Team.parse(team) is Team.YELLOW
        r.turnon = True
    if teleport.ball is not None:
        bx, by, bvx, bvy = (float(v) for v in teleport.ball)
        rep.ball.x, rep.ball.y, rep.ball.vx, rep.ball.vy = bx, by, bvx, bvy
    return _serialize(pkt)


def decode_grsim_packet(data: bytes, limits: VisionLimits | None = None) -> GrSimPacket:
    """Decode a ``grSim_Packet`` (what grSim accepts): velocity commands and replacements.

    Raises:
        ProtocolError: see the module docstring (wheel-speed commands are ``"range"``: not supported).
    """
    limits = limits or VisionLimits()
    pkt = _parse(grSim_Packet_pb2.grSim_Packet, data)
    team: Team | None = None
    commands: dict[int, np.ndarray] = {}
    if pkt.HasField("commands"):
        c = pkt.commands
        _need(c, "isteamyellow")
        team = Team.YELLOW if c.isteamyellow else Team.BLUE
        if len(c.robot_commands) > limits.max_objects:
            raise ProtocolError("range", f"{len(c.robot_commands)} robot commands")
        for r in c.robot_commands:
            _need(r, "id", "veltangent", "velnormal", "velangular")
            if r.id > limits.max_robot_id:
                raise ProtocolError("range", f"robot id {r.id} > {limits.max_robot_id}")
            if r.wheelsspeed:
                raise ProtocolError("range", "wheel-speed commands are not supported")
            row = np.array([r.veltangent, r.velnormal, r.velangular, max(r.kickspeedx, 0.0), float(r.spinner)])
            if not np.isfinite(row).all():
                raise ProtocolError("range", f"robot {r.id}'s command is not finite")
            commands[int(r.id)] = row
    teleport = None
    if pkt.HasField("replacement"):
        rep = pkt.replacement
        robots = {}
        for r in rep.robots:
            _need(r, "x", "y", "dir", "id", "yellowteam")
            x, y = _position(r.x * MM_PER_M, r.y * MM_PER_M, limits.max_abs_position_m, "replaced robot")
            robots[(Team.YELLOW if r.yellowteam else Team.BLUE, int(r.id))] = (
                x,
                y,
                _wrap(math.radians(_finite(r.dir, "dir"))),
            )
        ball = None
        if rep.HasField("ball"):
            b = rep.ball
            x, y = _position(b.x * MM_PER_M, b.y * MM_PER_M, limits.max_abs_position_m, "replaced ball")
            ball = (x, y, _finite(b.vx, "ball vx"), _finite(b.vy, "ball vy"))
        teleport = Teleport(robots, ball)
    return GrSimPacket(team, commands, teleport)


# ============================================================================================== simulation protocol
def encode_robot_control(
    rows: np.ndarray | Sequence[Sequence[float]],
    robot_ids: Sequence[int] | None = None,
    *,
    dribbler_max_rpm: float = DRIBBLER_MAX_RPM,
    orientations: Sequence[float] | None = None,
) -> bytes:
    """A ``RobotControl`` message (for a team's robot-control port).

    Args:
        rows: shape (n, 5): vx, vy, ω (robot frame, SI), kick speed (m/s, flat), dribble (0–1).
        robot_ids: Id of each row (default 0..n-1).
        dribbler_max_rpm: The rpm that dribble = 1 maps to.
        orientations: If given (rad, one per row), send ``MoveGlobalVelocity`` in the field frame instead of
            ``MoveLocalVelocity``.
    """
    arr = _rows(rows)
    msg = ssl_simulation_robot_control_pb2.RobotControl()
    ids = _ids(robot_ids, len(arr))
    if orientations is not None and len(orientations) != len(arr):
        raise ValueError(f"{len(orientations)} orientations for {len(arr)} command rows")
    for k, (rid, (vx, vy, w, kick, dribble)) in enumerate(zip(ids, arr.tolist())):
        c = msg.robot_commands.add()
        c.id = rid
        if orientations is None:
            move = c.move_command.local_velocity
            move.forward, move.left, move.angular = vx, vy, w
        else:
            th = float(orientations[k])
            cs, sn = math.cos(th), math.sin(th)
            move = c.move_command.global_velocity
            move.vel_x, move.vel_y, move.vel_angular = cs * vx - sn * vy, sn * vx + cs * vy, w
        c.kick_speed = kick
        c.kick_angle = 0.0
        c.dribbler_speed = dribble * dribbler_max_rpm
    return _serialize(msg)


def decode_robot_control(data: bytes, limits: VisionLimits | None = None) -> list[SimRobotCommand]:
    """Decode a ``RobotControl`` message.

    Raises:
        ProtocolError: see the module docstring.
    """
    limits = limits or VisionLimits()
    msg = _parse(ssl_simulation_robot_control_pb2.RobotControl, data)
    if len(msg.robot_commands) > limits.max_objects:
        raise ProtocolError("range", f"{len(msg.robot_commands)} robot commands")
    out = []
    for c in msg.robot_commands:
        _need(c, "id")
        if c.id > limits.max_robot_id:
            raise ProtocolError("range", f"robot id {c.id} > {limits.max_robot_id}")
        move, vx, vy, w = "none", 0.0, 0.0, 0.0
        if c.HasField("move_command"):
            kind = c.move_command.WhichOneof("command")
            if kind == "local_velocity":
                m = c.move_command.local_velocity
                move, vx, vy, w = "local", m.forward, m.left, m.angular
            elif kind == "global_velocity":
                m = c.move_command.global_velocity
                move, vx, vy, w = "global", m.vel_x, m.vel_y, m.vel_angular
            elif kind == "wheel_velocity":
                move = "wheel"
        values = (vx, vy, w, c.kick_speed, c.kick_angle, c.dribbler_speed)
        if not all(math.isfinite(v) for v in values):
            raise ProtocolError("range", f"robot {c.id}'s command is not finite")
        out.append(SimRobotCommand(int(c.id), move, vx, vy, w, max(c.kick_speed, 0.0), c.kick_angle, c.dribbler_speed))
    return out


def robot_control_rows(
    commands: Sequence[SimRobotCommand],
    orientations: np.ndarray,
    *,
    dribbler_max_rpm: float = DRIBBLER_MAX_RPM,
    previous: np.ndarray | None = None,
) -> tuple[dict[int, np.ndarray], list[str]]:
    """Command rows (robot frame) from decoded simulation-protocol commands.

    Args:
        commands: Decoded commands.
        orientations: shape (n,) true orientation of each robot id (rad), for global velocities.
        dribbler_max_rpm: The rpm that dribble = 1 maps to.
        previous: shape (n, 5) last rows, kept for robots with no move command.

    Returns:
        (robot id → row for ids < n, error codes for what was not applied). A chip (kick angle ≠ 0) kicks
        flat with the horizontal part of the speed.
    """
    rows: dict[int, np.ndarray] = {}
    errors: list[str] = []
    n = len(orientations)
    for c in commands:
        if c.robot_id >= n:
            errors.append(f"UNKNOWN_ROBOT_{c.robot_id}")
            continue
        if c.move == "local":
            vx, vy = c.vx, c.vy
        elif c.move == "global":
            th = float(orientations[c.robot_id])
            cs, sn = math.cos(th), math.sin(th)
            vx, vy = cs * c.vx + sn * c.vy, -sn * c.vx + cs * c.vy
        omega = c.omega
        if c.move not in ("local", "global"):
            if c.move == "wheel":
                errors.append("WHEEL_VELOCITY_UNSUPPORTED")
            keep = previous[c.robot_id] if previous is not None else np.zeros(5)
            vx, vy, omega = float(keep[0]), float(keep[1]), float(keep[2])
        kick = c.kick_speed * math.cos(math.radians(c.kick_angle)) if c.kick_speed > 0 else 0.0
        dribble = min(abs(c.dribbler_rpm) / dribbler_max_rpm, 1.0) if dribbler_max_rpm > 0 else 0.0
        rows[c.robot_id] = np.array([vx, vy, omega, max(kick, 0.0), dribble])
    return rows, errors


def encode_simulator_command(teleport: Teleport) -> bytes:
    """A ``SimulatorCommand`` teleporting robots and/or the ball (m, rad)."""
    msg = ssl_simulation_control_pb2.SimulatorCommand()
    ctl = msg.control
    for (team, rid), (x, y, th) in teleport.robots.items():
        t = ctl.teleport_robot.add()
        t.id.id = int(rid)
        t.id.team = ssl_gc_common_pb2.YELLOW if Team.parse(team) is Team.YELLOW else ssl_gc_common_pb2.BLUE
        t.x, t.y, t.orientation = float(x), float(y), float(th)
        t.v_x = t.v_y = t.v_angular = 0.0
        t.present = True
    if teleport.ball is not None:
        bx, by, bvx, bvy = (float(v) for v in teleport.ball)
        b = ctl.teleport_ball
        b.x, b.y, b.z, b.vx, b.vy, b.vz = bx, by, 0.0, bvx, bvy, 0.0
    if not teleport.robots and teleport.ball is None:
        msg.control.SetInParent()
    return _serialize(msg)


def decode_simulator_command(data: bytes, limits: VisionLimits | None = None) -> Teleport:
    """Decode a ``SimulatorCommand``: its teleports (a robot or ball without x or y is left where it is).

    ``Teleport.unsupported`` lists what is not applied: removing robots (``present = false``), moving by force,
    simulation speed and configuration.

    Raises:
        ProtocolError: see the module docstring.
    """
    limits = limits or VisionLimits()
    msg = _parse(ssl_simulation_control_pb2.SimulatorCommand, data)
    robots: dict[tuple[Team, int], tuple[float, float, float]] = {}
    ball = None
    unsupported: list[str] = []
    if msg.HasField("config"):
        unsupported.append("config")
    if msg.HasField("control"):
        ctl = msg.control
        if ctl.HasField("simulation_speed"):
            unsupported.append("simulation_speed")
        if len(ctl.teleport_robot) > 2 * limits.max_objects:
            raise ProtocolError("range", f"{len(ctl.teleport_robot)} robot teleports")
        for t in ctl.teleport_robot:
            _need(t, "id")
            if not t.id.HasField("id") or t.id.team not in (ssl_gc_common_pb2.YELLOW, ssl_gc_common_pb2.BLUE):
                raise ProtocolError("missing", "a robot teleport lacks its id or team")
            if t.id.id > limits.max_robot_id:
                raise ProtocolError("range", f"robot id {t.id.id} > {limits.max_robot_id}")
            if t.HasField("present") and not t.present:
                unsupported.append("present")
                continue
            if t.by_force:
                unsupported.append("by_force")
            if not (t.HasField("x") and t.HasField("y")):
                continue
            x, y = _position(t.x * MM_PER_M, t.y * MM_PER_M, limits.max_abs_position_m, "teleported robot")
            th = _wrap(_finite(t.orientation, "orientation")) if t.HasField("orientation") else math.nan
            team = Team.YELLOW if t.id.team == ssl_gc_common_pb2.YELLOW else Team.BLUE
            robots[(team, int(t.id.id))] = (x, y, th)
        if ctl.HasField("teleport_ball"):
            b = ctl.teleport_ball
            if b.by_force:
                unsupported.append("by_force")
            if b.HasField("x") and b.HasField("y"):
                x, y = _position(b.x * MM_PER_M, b.y * MM_PER_M, limits.max_abs_position_m, "teleported ball")
                ball = (x, y, _finite(b.vx, "ball vx"), _finite(b.vy, "ball vy"))
    return Teleport(robots, ball, tuple(dict.fromkeys(unsupported)))


def _errors(target: Any, errors: Sequence[str]) -> None:
    for code in errors:
        e = target.add()
        e.code = code
        e.message = code.replace("_", " ").lower()


def encode_robot_control_response(errors: Sequence[str] = (), contacts: Mapping[int, bool] | None = None) -> bytes:
    """A ``RobotControlResponse``: error codes and each robot's dribbler-contact feedback."""
    msg = ssl_simulation_robot_feedback_pb2.RobotControlResponse()
    _errors(msg.errors, errors)
    for rid, contact in (contacts or {}).items():
        fb = msg.feedback.add()
        fb.id = int(rid)
        fb.dribbler_ball_contact = bool(contact)
    return _serialize(msg)


def decode_robot_control_response(data: bytes) -> tuple[list[str], dict[int, bool]]:
    """(error codes, robot id → dribbler contact) of a ``RobotControlResponse``.

    Raises:
        ProtocolError: for a datagram that does not parse.
    """
    msg = _parse(ssl_simulation_robot_feedback_pb2.RobotControlResponse, data)
    return [e.code for e in msg.errors], {int(f.id): bool(f.dribbler_ball_contact) for f in msg.feedback}


def encode_simulator_response(errors: Sequence[str] = ()) -> bytes:
    """A ``SimulatorResponse`` with these error codes."""
    msg = ssl_simulation_control_pb2.SimulatorResponse()
    _errors(msg.errors, errors)
    return _serialize(msg)
