"""Extra observation features for RL teams (kind ``a``, ``TrainConfig.features``).

``features="raw"``: the env's observation vectors as they are. ``features="egocentric"``: every robot's vector
gets :data:`EGO_FEATURES` appended — the ball and their goal as the robot sees them, in its own frame (the
frame its velocity actions are in) — all computed from the vector itself, so a model plays from observations
alone. The policy would otherwise have to learn the rotation from the field frame into the robot frame before
it can even drive to the ball.

==================  =============================================================================
feature             value (robot frame: x forward, y left; lengths in m, speeds in m/s)
==================  =============================================================================
``ball_fx/fy``      ball position relative to the robot
``ball_dist``       distance to the ball
``ball_bcos/bsin``  bearing of the ball (cos, sin)
``ball_rvx/rvy``    ball velocity relative to the robot / 4
``goal_fx/fy``      their goal centre relative to the robot / 2
``aim_fx/fy``       unit vector from the ball to their goal centre
``ego_fvx/fvy``     the robot's velocity / 2
``line_up``         cos of the angle robot → ball → goal (1: the robot is behind the ball)
==================  =============================================================================
"""

from __future__ import annotations

import numpy as np

from sslenv.soccer.observation import BALL_SPEED_SCALE, ROBOT_SPEED_SCALE

__all__ = ["EGO_FEATURES", "FEATURES", "augment", "egocentric"]

FEATURES = ("raw", "egocentric")
EGO_FEATURES = ("ball_fx", "ball_fy", "ball_dist", "ball_bcos", "ball_bsin", "ball_rvx", "ball_rvy", "goal_fx",
                "goal_fy", "aim_fx", "aim_fy", "ego_fvx", "ego_fvy", "line_up")  # fmt: skip
_CLIP = 5.0


def egocentric(
    obs: np.ndarray, x_scale: float, y_scale: float, half_length: float, out: np.ndarray | None = None
) -> np.ndarray:
    """:data:`EGO_FEATURES` of one robot's observation vector (ego block at 0..9, ball at 10..15).

    Args:
        obs: The vector (normalised as :mod:`sslenv.soccer.observation` says).
        x_scale, y_scale: The layout's position scales (m).
        half_length: Half the field length (their goal centre is at (half_length, 0) in the team frame).
    """
    o = obs
    ex, ey = float(o[0]) * x_scale, float(o[1]) * y_scale
    evx, evy = float(o[2]) * ROBOT_SPEED_SCALE, float(o[3]) * ROBOT_SPEED_SCALE
    c, s = float(o[5]), float(o[6])
    n = (c * c + s * s) ** 0.5
    if n > 1e-6:
        c, s = c / n, s / n
    else:
        c, s = 1.0, 0.0
    bx, by = float(o[10]) * x_scale, float(o[11]) * y_scale
    bvx, bvy = float(o[12]) * BALL_SPEED_SCALE, float(o[13]) * BALL_SPEED_SCALE

    def rot(wx: float, wy: float) -> tuple[float, float]:
        return c * wx + s * wy, -s * wx + c * wy

    dx, dy = rot(bx - ex, by - ey)
    dist = (dx * dx + dy * dy) ** 0.5
    bcos, bsin = (dx / dist, dy / dist) if dist > 1e-6 else (1.0, 0.0)
    rvx, rvy = rot(bvx - evx, bvy - evy)
    gx, gy = rot(half_length - ex, -ey)
    ax, ay = half_length - bx, -by
    an = (ax * ax + ay * ay) ** 0.5 or 1.0
    ax, ay = rot(ax / an, ay / an)
    fvx, fvy = rot(evx, evy)
    # robot → ball direction against ball → goal direction (both field frame)
    ux, uy = bx - ex, by - ey
    un = (ux * ux + uy * uy) ** 0.5 or 1.0
    line_up = (ux / un) * ((half_length - bx) / an) + (uy / un) * (-by / an)
    values = (dx, dy, dist, bcos, bsin, rvx / 4.0, rvy / 4.0, gx / 2.0, gy / 2.0, ax, ay, fvx / 2.0, fvy / 2.0,
              line_up)  # fmt: skip
    if out is None:
        out = np.empty(len(EGO_FEATURES), dtype=np.float32)
    out[:] = values
    np.clip(out, -_CLIP, _CLIP, out=out)
    return out


def augment(flat: np.ndarray, n_robots: int, x_scale: float, y_scale: float, half_length: float) -> np.ndarray:
    """``flat`` (``n_robots`` vectors concatenated) followed by each robot's :data:`EGO_FEATURES`, in id order."""
    size = flat.shape[0] // n_robots
    k = len(EGO_FEATURES)
    out = np.empty(flat.shape[0] + k * n_robots, dtype=np.float32)
    out[: flat.shape[0]] = flat
    for i in range(n_robots):
        egocentric(flat[i * size : (i + 1) * size], x_scale, y_scale, half_length,
                   out[flat.shape[0] + i * k : flat.shape[0] + (i + 1) * k])  # fmt: skip
    return out
