"""Simulated global vision: ground truth → delayed, noisy detection frames (SPEC §4).

Frames are captured at the preset's rate, carry Gaussian noise, dropouts, optional false ball detections
and occlusion of the ball by robots, and are delivered through a :class:`~sslenv.latency.DelayLine` after
the preset's latency. Internally a frame is a few NumPy arrays (:class:`VisionFrame`); it becomes the
structured :class:`~sslenv.types.DetectionFrame` on demand.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from sslenv.config import RealismConfig
from sslenv.field import FieldGeometry
from sslenv.latency import DelayLine
from sslenv.types import BallDetection, DetectionFrame, RobotDetection

__all__ = ["VisionFrame", "VisionSystem"]

_NO_BALLS = np.zeros((0, 2))
_NO_CONFIDENCE = np.zeros(0)
_NO_BALLS.flags.writeable = False
_NO_CONFIDENCE.flags.writeable = False


class VisionFrame:
    """One captured frame as arrays (league frame). Treat as immutable.

    Attributes:
        frame_number: Frame counter.
        t_capture: Capture time (s).
        t_sent: Delivery time (s).
        camera_id: Camera that saw the ball (or 0).
        robot_pose: shape (N, 3) — detected x, y, orientation of every robot (blue first); rows of robots
            not seen hold their true pose and must be ignored. Orientations are continuous, not wrapped.
        robot_seen: shape (N,) — which robots were detected.
        balls: shape (K, 2) — ball candidates, K ≥ 0; the true ball (if seen) first, false ones after.
        ball_confidence: shape (K,).
    """

    __slots__ = (
        "frame_number",
        "t_capture",
        "t_sent",
        "camera_id",
        "robot_pose",
        "robot_seen",
        "balls",
        "ball_confidence",
        "all_seen",
    )

    def __init__(
        self,
        frame_number: int,
        t_capture: float,
        t_sent: float,
        camera_id: int,
        robot_pose: np.ndarray,
        robot_seen: np.ndarray,
        balls: np.ndarray,
        ball_confidence: np.ndarray,
        all_seen: bool | None = None,
    ) -> None:
        self.frame_number = frame_number
        self.t_capture = t_capture
        self.t_sent = t_sent
        self.camera_id = camera_id
        self.robot_pose = robot_pose
        self.robot_seen = robot_seen
        self.balls = balls
        self.ball_confidence = ball_confidence
        self.all_seen = bool(robot_seen.all()) if all_seen is None else all_seen

    def to_detection_frame(self, n_blue: int) -> DetectionFrame:
        """The structured frame, with blue robots ``0..n_blue-1`` and yellow robots after them."""
        blue: list[RobotDetection] = []
        yellow: list[RobotDetection] = []
        poses = self.robot_pose.tolist()
        two_pi = 2 * math.pi
        for i, seen in enumerate(self.robot_seen.tolist()):
            if seen:
                x, y, th = poses[i]
                th = (th + math.pi) % two_pi - math.pi
                if i < n_blue:
                    blue.append(RobotDetection(i, x, y, th, 1.0))
                else:
                    yellow.append(RobotDetection(i - n_blue, x, y, th, 1.0))
        balls = tuple(
            BallDetection(x, y, c)
            for (x, y), c in zip(self.balls.reshape(-1, 2).tolist(), self.ball_confidence.tolist())
        )
        return DetectionFrame(
            self.frame_number, self.t_capture, self.t_sent, self.camera_id, balls, tuple(blue), tuple(yellow)
        )


class VisionSystem:
    """Cameras over the field.

    Args:
        field: Field geometry (extent for false detections, camera positions for occlusion).
        realism: Vision parameters.
        robot_radius: shape (N,) robot radii (m), for occlusion.
        robot_height: shape (N,) robot heights (m), for occlusion.
        ball_radius: Ball radius (m).
        control_dt: Control period (s): frames are captured on control steps.
    """

    def __init__(
        self,
        field: FieldGeometry,
        realism: RealismConfig,
        robot_radius: np.ndarray,
        robot_height: np.ndarray,
        ball_radius: float,
        control_dt: float,
    ) -> None:
        self.field = field
        self.realism = realism
        self.robot_radius = np.asarray(robot_radius, dtype=float)
        self.robot_height = np.asarray(robot_height, dtype=float)
        self.ball_radius = ball_radius
        self.control_dt = control_dt
        self.period = None if realism.vision_rate_hz is None else 1.0 / realism.vision_rate_hz
        self.cameras = np.array(field.camera_positions())
        self.line: DelayLine[VisionFrame] = DelayLine()
        self.frame_number = 0
        self.next_capture = 0.0
        self.rng = np.random.default_rng(0)
        self._block_rows = 256
        self._block_row = self._block_rows
        self._camera_xy = [tuple(map(float, c)) for c in self.cameras]
        self._camera_x = [c[0] for c in self._camera_xy]
        self._camera_bounds = [(a + b) / 2 for a, b in zip(self._camera_x, self._camera_x[1:])]
        self._heights = self.robot_height.tolist()
        self._radii = self.robot_radius.tolist()
        self._max_radius = float(self.robot_radius.max()) if self.robot_radius.size else 0.0
        h = field.camera_height
        self._max_height_ratio = (
            (float(self.robot_height.max()) - ball_radius) / max(h - ball_radius, 1e-6)
            if self.robot_height.size
            else 0.0
        )

    def reset(self, rng: np.random.Generator, time: float = 0.0) -> None:
        """Clear the latency queue and restart the camera clock at ``time``."""
        self.rng = rng
        self._block_row = self._block_rows
        self.line.clear()
        self.frame_number = 0
        self.next_capture = time

    def capture_due(self, time: float) -> bool:
        """True when a frame is captured at this control step."""
        return self.period is None or time >= self.next_capture - 1e-9

    def capture(
        self, time: float, robots: np.ndarray, ball: np.ndarray, ball_distance: np.ndarray | None = None
    ) -> VisionFrame | None:
        """Capture a frame of the truth if one is due, and queue it for delivery.

        Args:
            time: Simulation time (s).
            robots: shape (N, ≥3) true robot states (x, y, orientation first).
            ball: shape (≥2,) true ball state (x, y first).
            ball_distance: shape (N,) distance of each robot to the ball (m), if known (speeds up occlusion).

        Returns:
            The frame captured, or None when no frame was due.
        """
        if not self.capture_due(time):
            return None
        if self.period is not None:
            # keep the camera clock on its own grid, even if control steps do not divide it
            while self.next_capture <= time + 1e-9:
                self.next_capture += self.period
        r = self.realism
        k = self._block_row
        if k >= self._block_rows:
            self._draw_block(robots.shape[0])
            k = 0
        self._block_row = k + 1
        pose = robots[:, 0:3] + self._pose_noise[k]
        seen = self._seen[k]
        all_seen = self._all_seen[k]
        bx, by = float(ball[0]), float(ball[1])
        u = self._uniforms[k]
        camera_id = self._camera_of(bx)
        ball_seen = not (u[0] < r.ball_dropout)
        if ball_seen and r.ball_occlusion:
            ball_seen = not self._occluded(bx, by, robots, camera_id, ball_distance)
        if ball_seen:
            nx, ny = self._ball_noise[k]
            true_ball = (bx + nx, by + ny)
        if u[1] < r.false_ball_rate:
            fx = (2.0 * u[2] - 1.0) * self.field.half_length
            fy = (2.0 * u[3] - 1.0) * self.field.half_width
            fc = 0.3 + 0.6 * u[4]
            if ball_seen:
                balls = np.array([true_ball, (fx, fy)])
                conf = np.array([0.9 + 0.1 * u[5], fc])
            else:
                balls = np.array([(fx, fy)])
                conf = np.array([fc])
        elif ball_seen:
            balls = np.array([true_ball])
            conf = np.array([0.9 + 0.1 * u[5]])
        else:
            balls = _NO_BALLS
            conf = _NO_CONFIDENCE
        delay = r.vision_latency_s + self._jitter[k]
        self.frame_number += 1
        frame = VisionFrame(self.frame_number, time, time + delay, camera_id, pose, seen, balls, conf, all_seen)
        self.line.push(time + delay, frame)
        return frame

    def _draw_block(self, n: int) -> None:
        """Draw the noise of the next frames in one go (cheaper than many small draws; same stream)."""
        r = self.realism
        rows = self._block_rows
        rng = self.rng
        normals = rng.standard_normal((rows, 3 * n + 3))
        uniforms = rng.random((rows, n + 6))
        sigma = np.tile([r.position_noise_m, r.position_noise_m, r.orientation_noise_rad], n)
        self._pose_noise = (normals[:, : 3 * n] * sigma).reshape(rows, n, 3)
        self._ball_noise = (normals[:, 3 * n : 3 * n + 2] * r.position_noise_m).tolist()
        self._jitter = (np.abs(normals[:, 3 * n + 2]) * r.vision_jitter_s).tolist()
        self._seen = uniforms[:, :n] >= r.robot_dropout
        self._all_seen = self._seen.all(axis=1).tolist()
        self._uniforms = uniforms[:, n:].tolist()

    def _camera_of(self, x: float) -> int:
        """The camera whose strip (along x) holds ``x``."""
        return bisect.bisect(self._camera_bounds, x)

    def deliver(self, time: float) -> list[VisionFrame]:
        """Frames whose latency has passed by ``time``, oldest first."""
        return self.line.pop_ready(time)

    def _occluded(
        self, bx: float, by: float, robots: np.ndarray, camera_id: int, ball_distance: np.ndarray | None = None
    ) -> bool:
        """True when a robot stands between the camera and the ball's centre."""
        cx, cy = self._camera_xy[camera_id]
        h = self.field.camera_height
        rb = self.ball_radius
        # Seen from above, the camera ray through the ball centre, between the ball's height and a robot's
        # top, is a segment from the ball toward the camera of length (h_robot − rb)/(h − rb) × distance.
        # Only robots within their radius of that segment can hide the ball.
        reach = self._max_height_ratio * math.hypot(cx - bx, cy - by) + self._max_radius
        if ball_distance is None:
            ball_distance = np.hypot(robots[:, 0] - bx, robots[:, 1] - by)
        if ball_distance.min() >= reach:
            return False
        for i in np.flatnonzero(ball_distance < reach).tolist():
            qx, qy = float(robots[i, 0]) - bx, float(robots[i, 1]) - by
            k = (self._heights[i] - rb) / max(h - rb, 1e-6)
            sx, sy = (cx - bx) * k, (cy - by) * k
            seg2 = max(sx * sx + sy * sy, 1e-12)
            t = min(max((qx * sx + qy * sy) / seg2, 0.0), 1.0)
            if math.hypot(qx - t * sx, qy - t * sy) < self._radii[i]:
                return True
        return False
