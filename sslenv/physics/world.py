"""The pymunk world of one match.

Robots are dynamic circles with infinite moment (collisions push, never spin them); their velocities are
set once per control step by a traction-limited drive model, then pymunk integrates ``substeps`` physics
steps and resolves contacts. The ball is a dynamic circle with rolling deceleration; the kicker and the
dribbler act on it between control steps. Bulk state moves through ``pymunk.batch`` in one call each way.

State arrays (league frame, SI), refreshed after every step and teleport:

* ``robots``: shape (N, 6) — x, y, orientation, vx, vy, omega; blue robots first, then yellow. The
  orientation is continuous (not wrapped to ±π), so differences of consecutive values are turn angles.
* ``ball``: shape (4,) — x, y, vx, vy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pymunk
import pymunk.batch as pmb

from sslenv.config import PhysicsConfig
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = ["PhysicsWorld", "build_walls"]

_STATE_FIELDS = (
    pmb.BodyFields.ANGLE | pmb.BodyFields.POSITION | pmb.BodyFields.VELOCITY | pmb.BodyFields.ANGULAR_VELOCITY
)
try:  # chipmunk's setters, called directly: a third of the cost of pymunk's property setters
    from pymunk._chipmunk import lib as _cp

    _SET_VELOCITY = _cp.cpBodySetVelocity
    _SET_ANGULAR_VELOCITY = _cp.cpBodySetAngularVelocity
except (ImportError, AttributeError):  # pragma: no cover - a pymunk without the cffi module layout
    _SET_VELOCITY = _SET_ANGULAR_VELOCITY = None
_RECORD_TO_STATE = np.array([1, 2, 0, 3, 4, 5])
_WALL_RADIUS = 0.05  # thick enough that a 6.5 m/s ball cannot tunnel at 120 Hz
_CAT_WALL = 0b001
_CAT_ROBOT = 0b010
_CAT_BALL = 0b100


def build_walls(field: FieldGeometry) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Wall segments of a field (league frame, m): the boundary and both goals.

    On a walled field (2002 rules) the boundary stands on the field lines with openings for the goals;
    otherwise it stands at the run-off. Each goal is a box of ``goal_width`` × ``goal_depth`` behind its
    line. Segment centre lines lie one wall radius outside the surfaces they model.
    """
    r = _WALL_RADIUS
    hl, hw = field.boundary_half_length + r, field.boundary_half_width + r
    gl = field.half_length
    gw = field.goal_width / 2
    gd = field.goal_depth
    walls: list[tuple[tuple[float, float], tuple[float, float]]] = [((-hl, -hw), (hl, -hw)), ((-hl, hw), (hl, hw))]
    for sign in (-1.0, 1.0):
        if field.walls:
            walls.append(((sign * hl, gw + 2 * r), (sign * hl, hw)))
            walls.append(((sign * hl, -hw), (sign * hl, -gw - 2 * r)))
        else:
            walls.append(((sign * hl, -hw), (sign * hl, hw)))
        back = sign * (gl + gd + r)
        # posts: the rounded caps end exactly on the goal line
        walls.append(((sign * (gl + r), gw + r), (back, gw + r)))
        walls.append(((sign * (gl + r), -gw - r), (back, -gw - r)))
        walls.append(((back, -gw - r), (back, gw + r)))
    return walls


class PhysicsWorld:
    """The simulated field with both teams and the ball.

    Args:
        field: Field geometry.
        specs: Robot specs, blue robots first then yellow (N in all).
        config: Physics parameters.
        n_blue: How many of ``specs`` are blue.
    """

    def __init__(self, field: FieldGeometry, specs: Sequence[RobotSpec], config: PhysicsConfig, n_blue: int) -> None:
        self.field = field
        self.specs = tuple(specs)
        self.config = config
        self.n_blue = n_blue
        self.n_robots = len(self.specs)
        self.dt = config.dt
        self.kick_max_speed = field.kick_max_speed if config.kick_max_speed is None else config.kick_max_speed

        n = self.n_robots
        self.radius = np.array([s.radius for s in self.specs])
        self.max_speed = np.array([s.max_speed for s in self.specs])
        self.max_accel = np.array([s.max_accel for s in self.specs])
        self.max_omega = np.array([s.max_angular_speed for s in self.specs])
        self.max_omega_in_place = np.array([s.max_turn_in_place_speed for s in self.specs])
        self.max_alpha = np.array([s.max_angular_accel for s in self.specs])
        self.slip = np.array([s.slip_factor for s in self.specs])
        self.is_diff = np.array([s.is_diff for s in self.specs])
        self.kick_distance = self.radius + config.ball_radius + config.kick_reach
        self.hold_distance = self.radius + config.ball_radius + 0.002
        self.touch_distance = self.radius + config.ball_radius + 0.01

        self.robots = np.zeros((n, 6))
        self.ball = np.zeros(4)
        self.holder = -1
        self.last_touch = -1
        self.touching = np.zeros(n, dtype=bool)
        self._nobody = np.zeros(n, dtype=bool)
        self._nobody.flags.writeable = False
        self._rel = np.zeros((n, 2))
        self.ball_distance = np.zeros(n)
        """Distance from each robot's centre to the ball's (m), as of the last step."""
        self.kick_ready_time = np.zeros(n)
        self.time = 0.0
        self.kicks = 0
        self.kicker = -1
        self.wall_guard_hits = 0
        """Times the ball had to be put back inside a wall pymunk let it through (a diagnostic)."""
        self._front_velocity = (0.0, 0.0)
        self._rows_before: list[list[float]] = []
        self._cos_sin = np.zeros((2, n))
        self._decel_step = config.ball_rolling_decel * self.dt
        self._substep = self.dt / config.substeps
        rb = config.ball_radius
        self._ball_limits = (
            field.boundary_half_length - rb,
            field.boundary_half_width - rb,
            field.half_length + field.goal_depth - rb,
            field.goal_width / 2 - rb,
        )
        self._kick_tan = math.tan(config.kick_half_angle_rad)
        self._limits = [
            (
                s.max_speed,
                s.max_accel * self.dt,
                s.slip_factor * s.max_accel * self.dt,
                s.max_angular_speed,
                s.max_turn_in_place_speed,
                s.max_angular_accel * self.dt,
                not s.is_diff,
            )
            for s in self.specs
        ]
        self._get_buffer = pmb.Buffer()
        self._build_space()
        self.refresh()
        self._update_ball_distance()

    # ----------------------------------------------------------------------------------------- building
    def _build_space(self) -> None:
        cfg = self.config
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = 10
        # pymunk's default slop (0.1) is meant for pixels; in metres it would let bodies sink 10 cm deep
        space.collision_slop = 0.001
        # pymunk's restitution of a contact is the product of the two shapes' elasticities. Choose them so
        # robot×robot, ball×robot and ball×wall come out as configured (robot×wall follows from those).
        # Per-pair collision callbacks would do it exactly, but they made runs depend on the interpreter's
        # hash seed, so same seed → same match would not hold across processes.
        robot_e = math.sqrt(cfg.robot_restitution)
        ball_e = cfg.ball_robot_restitution / robot_e if robot_e > 0 else 1.0
        wall_e = cfg.ball_wall_restitution / ball_e if ball_e > 0 else 0.0
        self.robot_bodies: list[pymunk.Body] = []
        for i, spec in enumerate(self.specs):
            body = pymunk.Body(spec.mass, math.inf)
            body.position = (0.0, (i - self.n_robots / 2) * 0.25)
            shape = pymunk.Circle(body, spec.radius)
            shape.elasticity = robot_e
            shape.friction = 0.0
            shape.filter = pymunk.ShapeFilter(categories=_CAT_ROBOT)
            space.add(body, shape)
            self.robot_bodies.append(body)
        ball = pymunk.Body(cfg.ball_mass, math.inf)
        ball_shape = pymunk.Circle(ball, cfg.ball_radius)
        ball_shape.elasticity = ball_e
        ball_shape.friction = 0.0
        ball_shape.filter = pymunk.ShapeFilter(categories=_CAT_BALL)
        space.add(ball, ball_shape)
        self.ball_body = ball
        self.ball_shape = ball_shape
        for a, b in build_walls(self.field):
            seg = pymunk.Segment(space.static_body, a, b, _WALL_RADIUS)
            seg.elasticity = wall_e
            seg.friction = 0.0
            seg.filter = pymunk.ShapeFilter(categories=_CAT_WALL)
            space.add(seg)
        self.space = space
        bodies = self.robot_bodies + [ball]
        if _SET_VELOCITY is not None:
            self._handles = [b._body for b in bodies]
            self._set_velocity, self._set_angular_velocity = _SET_VELOCITY, _SET_ANGULAR_VELOCITY
        else:  # pragma: no cover
            self._handles = bodies
            self._set_velocity = lambda body, v: setattr(body, "velocity", v)
            self._set_angular_velocity = lambda body, w: setattr(body, "angular_velocity", w)

    # ----------------------------------------------------------------------------------------- state io
    def refresh(self) -> None:
        """Read every body's state into ``robots`` and ``ball`` (two NumPy calls)."""
        buf = self._get_buffer
        buf.clear()
        pmb.get_space_bodies(self.space, _STATE_FIELDS, buf)
        data = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 6)
        # batch record: angle, x, y, vx, vy, omega → robots: x, y, angle, vx, vy, omega
        np.take(data[: self.n_robots], _RECORD_TO_STATE, axis=1, out=self.robots)
        self.ball[:] = data[self.n_robots, 1:5]

    def _update_ball_distance(self) -> None:
        np.subtract(self.ball[0:2], self.robots[:, 0:2], out=self._rel)
        np.hypot(self._rel[:, 0], self._rel[:, 1], out=self.ball_distance)

    def place_robot(self, index: int, x: float, y: float, orientation: float) -> None:
        """Teleport a robot to a pose, at rest."""
        body = self.robot_bodies[index]
        body.position = (float(x), float(y))
        body.angle = float(orientation)
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(body)
        if self.holder == index:
            self.holder = -1
        self.refresh()
        self._update_ball_distance()

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Teleport the ball; it is released from any dribbler."""
        self.ball_body.position = (float(x), float(y))
        self.ball_body.velocity = (float(vx), float(vy))
        self.space.reindex_shapes_for_body(self.ball_body)
        self.holder = -1
        self.refresh()
        self._update_ball_distance()

    def set_robot_velocity(self, index: int, vx: float, vy: float, omega: float) -> None:
        """Set one robot's world-frame velocity directly (tests and scenario starts)."""
        body = self.robot_bodies[index]
        body.velocity = (float(vx), float(vy))
        body.angular_velocity = float(omega)
        self.refresh()
        self._update_ball_distance()

    # ----------------------------------------------------------------------------------------- stepping
    def step(self, commands: np.ndarray, rng: np.random.Generator) -> None:
        """Advance one control period.

        Args:
            commands: shape (N, 5) — robot-frame vx, vy (m/s), omega (rad/s), kick speed (m/s, 0 for none)
                and dribbler power (0–1), one row per robot. Rows must already be finite.
            rng: Generator for kick-speed noise.
        """
        n = self.n_robots
        self.kicker = -1
        # The drive model runs as plain Python over a dozen robots: for arrays this small it is several
        # times faster than NumPy's per-call overhead (measured: see the env benchmark).
        holder = self.holder
        held_velocity = (0.0, 0.0, 0.0)
        # Velocities go to chipmunk body by body. (pymunk.batch's bulk setter would be cheaper, but with it
        # the same seed gave different matches in different processes.)
        handles = self._handles
        set_v, set_w = self._set_velocity, self._set_angular_velocity
        limits = self._limits
        rows = self.robots.tolist()
        self._rows_before = rows
        cmds = commands.tolist()
        cos, sin, hypot = math.cos, math.sin, math.hypot
        for i in range(n):
            x, y, th, vx, vy, w = rows[i]
            cvx, cvy, cw = cmds[i][0], cmds[i][1], cmds[i][2]
            vmax, accel_step, slip_step, wmax, wmax_place, alpha_step, lateral_ok = limits[i]
            c, s = cos(th), sin(th)
            if not lateral_ok:
                cvy = 0.0
            # desired world-frame velocity, capped at the speed bound
            wx = c * cvx - s * cvy
            wy = s * cvx + c * cvy
            speed = hypot(wx, wy)
            if speed > vmax:
                k = vmax / speed
                wx *= k
                wy *= k
                speed = vmax
            # traction limit: within it the velocity is reached; beyond it the wheels slip and only the
            # slip fraction of the limit is achieved, in the commanded direction
            dvx, dvy = wx - vx, wy - vy
            need = hypot(dvx, dvy)
            if need > accel_step:
                k = slip_step / need
                dvx *= k
                dvy *= k
            cap = wmax_place if (not lateral_ok and speed < 0.1) else wmax
            if cw > cap:
                cw = cap
            elif cw < -cap:
                cw = -cap
            dw = cw - w
            if dw > alpha_step:
                dw = alpha_step
            elif dw < -alpha_step:
                dw = -alpha_step
            if i == holder:
                held_velocity = (vx + dvx, vy + dvy, w + dw)
            set_v(handles[i], (vx + dvx, vy + dvy))
            set_w(handles[i], w + dw)
        if holder >= 0:
            bx, by, bvx, bvy = self._held_ball_state(holder, held_velocity)
            self.ball_body.position = self.clamp_ball_position(bx, by)
        else:
            bvx, bvy = float(self.ball[2]), float(self.ball[3])
            bspeed = math.hypot(bvx, bvy)
            if bspeed > 0.0:
                k = max(0.0, bspeed - self._decel_step) / bspeed
                bvx, bvy = bvx * k, bvy * k
        set_v(handles[n], (bvx, bvy))
        set_w(handles[n], 0.0)
        sub = self._substep
        space = self.space
        for _ in range(self.config.substeps):
            space.step(sub)
        self.time += self.dt
        self.refresh()
        self._keep_ball_inside()
        self._ball_interactions(commands, rng)

    def _keep_ball_inside(self) -> None:
        """Bounce the ball off a wall that pymunk's contact solver missed.

        A fast ball normally ends a substep a little inside a wall (up to its travel per substep) and is
        pushed out over the next steps. Rarely, pymunk lets it carry on through. The walls are
        axis-aligned, so the repair is exact and cheap: a ball that is past a wall's surface and still
        moving into it (or more than 4 cm deep) is put back on the surface with its normal velocity
        reflected by the wall restitution."""
        x, y, vx, vy = self.ball.tolist()
        lim_x, lim_y, goal_x, goal_y = self._ball_limits
        e = self.config.ball_wall_restitution

        def missed(position: float, velocity: float, limit: float) -> bool:
            depth = abs(position) - limit
            return depth > 0.04 or (depth > 0.005 and velocity * position > 0)

        changed = False
        if missed(y, vy, lim_y):  # a touch-line (or boundary) wall
            y = math.copysign(lim_y, y)
            vy = -vy * e if vy * y > 0 else vy
            changed = True
        if abs(y) <= goal_y + 0.005:  # in front of or inside a goal
            x_lim = max(lim_x, goal_x)
            if missed(x, vx, x_lim):  # the goal's back wall (or the boundary)
                x = math.copysign(x_lim, x)
                vx = -vx * e if vx * x > 0 else vx
                changed = True
        elif abs(x) > lim_x + 0.005:
            if abs(x) <= goal_x + 0.005 and abs(x) - lim_x > abs(y) - goal_y:
                # inside a goal (walled field), against its side wall
                if missed(y, vy, goal_y):
                    y = math.copysign(goal_y, y)
                    vy = -vy * e if vy * y > 0 else vy
                    changed = True
            elif missed(x, vx, lim_x):  # a goal-line (or boundary) wall
                x = math.copysign(lim_x, x)
                vx = -vx * e if vx * x > 0 else vx
                changed = True
        if changed:
            self.wall_guard_hits += 1
            self.ball_body.position = (x, y)
            self.ball_body.velocity = (vx, vy)
            self.space.reindex_shapes_for_body(self.ball_body)
            self.ball[:] = (x, y, vx, vy)

    def dispose(self) -> None:
        """Take every body and shape out of the pymunk space (the world is not used after this): its
        chipmunk objects are then released at once instead of whenever the cycle collector gets to them."""
        space = self.space
        space.remove(*space.shapes, *space.bodies)

    def clamp_ball_position(self, x: float, y: float) -> tuple[float, float]:
        """The nearest point to (x, y) where the whole ball is inside the walls (the goals included), for
        teleports by the kicker and dribbler, which must never put the ball into or through a wall."""
        f = self.field
        rb = self.config.ball_radius
        lim_x, lim_y = f.boundary_half_length - rb, f.boundary_half_width - rb
        if abs(y) < f.goal_width / 2 - rb:
            lim_x = max(lim_x, f.half_length + f.goal_depth - rb)
        return min(max(x, -lim_x), lim_x), min(max(y, -lim_y), lim_y)

    def _held_ball_state(self, i: int, robot_velocity: Sequence[float]) -> tuple[float, float, float, float]:
        x, y, th = self.robots[i, 0], self.robots[i, 1], self.robots[i, 2]
        d = self.hold_distance[i]
        ox, oy = d * math.cos(th), d * math.sin(th)
        vx, vy, w = robot_velocity
        return float(x + ox), float(y + oy), float(vx - w * oy), float(vy + w * ox)

    def _ball_interactions(self, commands: np.ndarray, rng: np.random.Generator) -> None:
        rob = self.robots
        ball = self.ball
        rel = self._rel
        np.subtract(ball[0:2], rob[:, 0:2], out=rel)
        dist = self.ball_distance
        np.hypot(rel[:, 0], rel[:, 1], out=dist)
        near = dist < self.kick_distance
        if not near.any():
            # fast path: nobody can touch, kick or hold the ball
            self.touching = self._nobody
            self.holder = -1
            return
        rx, ry = rel[:, 0], rel[:, 1]
        self.touching = dist < self.touch_distance
        if self.touching.any():
            self.last_touch = int(np.argmin(dist))
        c, s = self._cos_sin
        np.cos(rob[:, 2], out=c)
        np.sin(rob[:, 2], out=s)
        forward = rx * c + ry * s
        lateral = ry * c - rx * s
        in_zone = near & (forward > 0) & (np.abs(lateral) <= forward * self._kick_tan)

        holder = self.holder
        lost_now = False
        if holder >= 0:
            front_v = self._held_ball_state(holder, rob[holder, 3:6])[2:]
            lost = self._front_accel(holder, front_v, self._front_velocity) > self.config.dribbler_max_accel
            self._front_velocity = front_v
            if lost or commands[holder, 4] <= 0.0 or not in_zone[holder]:
                self.holder = -1
                lost_now = True

        kicking = (commands[:, 3] > 0.0) & in_zone & (self.kick_ready_time <= self.time)
        if kicking.any():
            i = int(np.argmin(np.where(kicking, dist, np.inf)))
            speed = min(float(commands[i, 3]), self.kick_max_speed)
            speed *= 1.0 + self.config.kick_speed_noise * float(rng.standard_normal())
            hx, hy = float(c[i]), float(s[i])
            d = max(float(dist[i]), float(self.hold_distance[i]))
            ux, uy = rx[i] / max(dist[i], 1e-9), ry[i] / max(dist[i], 1e-9)
            bx, by = self.clamp_ball_position(float(rob[i, 0] + ux * d), float(rob[i, 1] + uy * d))
            bvx, bvy = float(rob[i, 3] + speed * hx), float(rob[i, 4] + speed * hy)
            self.ball_body.position = (bx, by)
            self.ball_body.velocity = (bvx, bvy)
            self.ball[:] = (bx, by, bvx, bvy)
            self.holder = -1
            self.kick_ready_time[i] = self.time + self.config.kick_cooldown_s
            self.kicks += 1
            self.kicker = i
            self.last_touch = i
            return

        if self.holder < 0 and not lost_now:
            dribbling = (commands[:, 4] > 0.0) & in_zone
            if dribbling.any():
                i = int(np.argmin(np.where(dribbling, dist, np.inf)))
                front_v = self._held_ball_state(i, rob[i, 3:6])[2:]
                slow = math.hypot(ball[2] - front_v[0], ball[3] - front_v[1]) <= self.config.dribbler_capture_speed
                # the dribbler cannot catch a ball while its contact point accelerates beyond what it holds
                _, _, th0, vx0, vy0, w0 = self._rows_before[i]
                d = float(self.hold_distance[i])
                front_before = (vx0 - w0 * d * math.sin(th0), vy0 + w0 * d * math.cos(th0))
                calm = self._front_accel(i, front_v, front_before) <= self.config.dribbler_max_accel
                if slow and calm:
                    self.holder = i
                    self._front_velocity = front_v
                    self.last_touch = i

    def _front_accel(self, i: int, front_now: Sequence[float], front_before: Sequence[float]) -> float:
        """Acceleration of robot ``i``'s dribbler contact that the ball would need the dribbler to supply:
        pulling and sideways components only (pushing the ball forward needs no grip) (m/s²)."""
        ax_w = (front_now[0] - front_before[0]) / self.dt
        ay_w = (front_now[1] - front_before[1]) / self.dt
        th = float(self.robots[i, 2])
        ch, sh = math.cos(th), math.sin(th)
        ax = ax_w * ch + ay_w * sh
        ay = ay_w * ch - ax_w * sh
        return math.hypot(min(ax, 0.0), ay)
