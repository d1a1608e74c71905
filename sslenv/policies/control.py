"""Small motion helpers for the shipped baseline teams: point-to-point control from decoded observations.

These are deliberately simple (a latency-compensated proportional controller with a braking-distance speed
limit); the real controller is the playbook agent's Go2Point.
"""

from __future__ import annotations

import math

import numpy as np

from sslenv.robots import RobotSpec
from sslenv.soccer.observation import ObjectView

__all__ = ["wrap_angle", "predict", "go_to", "drive_and_kick_point"]


def wrap_angle(a: float) -> float:
    """Angle wrapped to [−π, π)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def predict(obj: ObjectView, horizon: float | None = None) -> tuple[float, float]:
    """Where an object is now, extrapolating its last sighting over its age (or ``horizon``) (m)."""
    t = obj.age if horizon is None else horizon
    t = min(t, 0.5)
    return obj.x + obj.vx * t, obj.y + obj.vy * t


def go_to(
    ego: ObjectView,
    spec: RobotSpec,
    target: tuple[float, float],
    heading: float | None = None,
    speed_limit: float | None = None,
    lookahead: float = 0.0,
) -> np.ndarray:
    """Normalised (vx, vy, ω) taking a robot toward ``target`` (team frame) and turning it to ``heading``.

    Args:
        ego: The robot as observed.
        spec: Its spec (limits, drive type).
        target: Target point (m).
        heading: Target orientation (rad); None keeps the current one.
        speed_limit: Cap (m/s); default 0.8 × the robot's max speed.
        lookahead: Extra prediction horizon on top of the observation age (s), e.g. the command latency.

    Returns:
        shape (3,) in [−1, 1].
    """
    t = min(ego.age + lookahead, 0.5)
    x, y = ego.x + ego.vx * t, ego.y + ego.vy * t
    th = ego.orientation + ego.omega * t
    dx, dy = target[0] - x, target[1] - y
    d = math.hypot(dx, dy)
    vmax = spec.max_speed * 0.8 if speed_limit is None else min(speed_limit, spec.max_speed)
    accel = spec.max_accel * 0.7
    speed = min(vmax, math.sqrt(2 * accel * max(d - 0.005, 0.0)), 3.0 * d)
    want_heading = th if heading is None else heading
    if spec.is_diff and d > 0.08:
        travel = math.atan2(dy, dx)
        err = wrap_angle(travel - th)
        # drive backwards when the target is behind
        if abs(err) > math.pi / 2:
            err = wrap_angle(err + math.pi)
            speed = -speed
        forward = speed * max(math.cos(err), 0.0)
        omega = 5.0 * err
        vx, vy = forward, 0.0
    else:
        c, s = math.cos(th), math.sin(th)
        wx, wy = (dx / d * speed, dy / d * speed) if d > 1e-9 else (0.0, 0.0)
        vx, vy = c * wx + s * wy, -s * wx + c * wy
        omega = 5.0 * wrap_angle(want_heading - th)
    w_lim = spec.peak_angular_speed
    return np.array(
        [
            max(-1.0, min(1.0, vx / spec.max_speed)),
            max(-1.0, min(1.0, vy / spec.max_speed)),
            max(-1.0, min(1.0, omega / w_lim)),
        ]
    )


def drive_and_kick_point(
    ego: ObjectView,
    ball: ObjectView,
    spec: RobotSpec,
    aim: tuple[float, float],
    ball_radius: float = 0.0215,
    bounds: tuple[float, float] | None = None,
) -> tuple[np.ndarray, bool]:
    """Get behind the ball on the ball→``aim`` line and push through it; say when to kick.

    Args:
        bounds: (half-length, half-width) the robot's centre must stay within (m). When the point behind the
            ball toward ``aim`` lies outside (a ball against a wall or in a corner), the robot aims at the
            field centre instead, which it can get behind.

    Returns:
        (normalised (vx, vy, ω), kick now).
    """
    bx, by = predict(ball)
    ex, ey = predict(ego)

    def unit_toward(p: tuple[float, float]) -> tuple[float, float]:
        dx, dy = p[0] - bx, p[1] - by
        n = math.hypot(dx, dy) or 1.0
        return dx / n, dy / n

    ux, uy = unit_toward(aim)
    if bounds is not None:
        reach = spec.radius + ball_radius + 0.08
        hx, hy = bounds[0] - spec.radius, bounds[1] - spec.radius
        if abs(bx - ux * reach) > hx or abs(by - uy * reach) > hy:
            ux, uy = unit_toward((0.0, 0.0))
    rx, ry = ex - bx, ey - by
    along = rx * ux + ry * uy  # < 0: behind the ball
    lateral = -rx * uy + ry * ux
    heading = math.atan2(uy, ux)
    contact = spec.radius + ball_radius
    dist = math.hypot(rx, ry)
    if along > -contact * 0.5 or abs(lateral) > 0.08:
        # not lined up: go round to a point behind the ball, passing it on the side we are on
        back = 0.22 if along > -0.1 else contact + 0.06
        side = 0.0 if along < -0.1 else math.copysign(0.25, lateral if abs(lateral) > 1e-3 else 1.0)
        tx = bx - ux * back - uy * side
        ty = by - uy * back + ux * side
        return go_to(ego, spec, (tx, ty), heading), False
    # lined up: drive through the ball
    tx, ty = bx + ux * 0.1, by + uy * 0.1
    cmd = go_to(ego, spec, (tx, ty), heading, speed_limit=1.2)
    aligned = abs(wrap_angle(heading - ego.orientation)) < 0.2
    return cmd, aligned and dist < contact + 0.08
