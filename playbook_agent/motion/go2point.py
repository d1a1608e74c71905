"""Go2Point: the velocity command that drives a robot to a target pose as fast as its limits allow (SPEC §8).

After the paper's section 2.1. Every call replans from the robot's state (closed loop; the caller passes a
latency-compensated state): a synchronised 2D trapezoid (:mod:`playbook_agent.motion.sync_2d`) planned with
the traction limit divided by the safety factor (1.1), and the profile's velocity at ``t = dt`` — the
velocity the robot should have at the end of the next control period — is the command.

* **Omnibots** get that world velocity rotated into the robot frame, and the rotation that finishes with the
  translation using the least angular acceleration that does.
* **Diffbots** cannot move sideways. The plan is the same point-mass plan; the forward speed is its velocity
  along the heading, and the heading follows the planned path: toward where the plan will be a look-ahead
  (0.3 s) from now, by a time-optimal 1D correction of the heading error on top of the curvature feed-forward
  ``ω = a_lateral / v`` from the plan (blended in with speed: at low speed ``a_lateral / v`` is
  ill-conditioned and made the heading overshoot), all within the lateral share of the traction limit. When
  stopped and facing away from the direction of travel they turn in place first (at most
  ``spec.max_turn_in_place_speed``), then drive. They may drive backwards when that needs less turning in all,
  now and at the target (``Go2PointConfig.diff_reverse``). ``vy`` is always 0.
* Near the target (within ``arrive_distance``, slow enough to stop within one period) the robot holds its
  position and finishes the rotation.

Time estimates (``MotionCommand.eta``) are what higher layers use, never robot parameters.

The hot path is plain ``math`` on floats: for two-element vectors that is several times faster than NumPy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from playbook_agent.motion.sync_2d import (
    DEFAULT_SYNC_TOLERANCE_S,
    Profile2D,
    SyncMethod,
    _plan_2d,
    _plan_2d_velocity,
    _plan_rotation,
    _rotation_rate,
    wrap_angle,
)
from playbook_agent.motion.trapezoid import DEFAULT_SAFETY_FACTOR, Profile1D, _build, _time
from sslenv._fast import fast_init
from sslenv.field import FieldGeometry
from sslenv.robots import RobotSpec

__all__ = ["ROTATIONS", "Go2Point", "Go2PointConfig", "MotionCommand", "MotionTarget"]

_PI = math.pi
_TARGET_SPEED_SHARE = 0.99  # the target speed stays below the bound, leaving the lateral axis some speed


@fast_init
@dataclass(frozen=True, slots=True)
class MotionTarget:
    """Where Go2Point should take the robot (world frame).

    Attributes:
        x: Target x (m).
        y: Target y (m).
        theta: Target orientation (rad).
        speed: Desired speed at the target (m/s, >= 0), along the direction of travel; 0 stops there. It is
            held below 0.99 of the speed bound (at the bound, a start velocity across the line could not be
            cancelled).
    """

    x: float
    y: float
    theta: float
    speed: float = 0.0


@fast_init
@dataclass(frozen=True, slots=True)
class MotionCommand:
    """One control period's command.

    Attributes:
        vx: Robot-frame velocity toward the kicker (m/s).
        vy: Robot-frame velocity to the robot's left (m/s); always 0 for a diffbot.
        omega: Angular velocity, counter-clockwise (rad/s).
        wheel_speeds: Wheel rim speeds for (vx, vy, omega) (m/s), as ``RobotSpec.wheel_speeds`` gives them.
        eta: Estimated time to arrive at the target pose (s).
        target: The target actually used (after clamping into the field).
        clamped: True when the requested target was outside the field and was moved inside.
        turning_in_place: A diffbot turning toward its direction of travel before driving.
        holding: At the target: holding position and finishing the rotation.
    """

    vx: float
    vy: float
    omega: float
    wheel_speeds: tuple[float, ...]
    eta: float
    target: MotionTarget
    clamped: bool = False
    turning_in_place: bool = False
    holding: bool = False

    def to_action(self, spec: RobotSpec, kick: float = 0.0, dribble: float = 0.0) -> np.ndarray:
        """The command as an ``sslenv`` velocity action: fractions of ``spec``'s limits, clipped to [-1, 1].

        Args:
            spec: The robot's spec (the env scales actions by its ``max_speed`` and ``peak_angular_speed``).
            kick: Kick action (0 for none).
            dribble: Dribbler action (0 for off).
        """
        raw = (self.vx / spec.max_speed, self.vy / spec.max_speed, self.omega / spec.peak_angular_speed, kick, dribble)
        return np.array([min(max(v, -1.0), 1.0) for v in raw])  # np.clip's values, without its call overhead


ROTATIONS = ("with_translation", "fastest")
"""How an omnidirectional robot's turn is timed (:attr:`Go2PointConfig.rotation`)."""


@dataclass(frozen=True)
class Go2PointConfig:
    """Parameters of Go2Point.

    Attributes:
        safety_factor: Plans use the traction limit divided by this (the command may use the full limit).
        max_speed: Cap on the planned speed (m/s), e.g. 1.3 for cruising; ``None`` uses the spec's bound.
        sync_method: ``"exact"`` (binary search on the split) or ``"one_shot"`` (the 2002 split).
        sync_tolerance: The exact split's agreement of the axis times (s).
        angular_safety_factor: Rotations plan with the angular acceleration bound divided by this.
        rotation: ``"with_translation"`` (SPEC §8, the 2002 rule): the turn finishes with the translation, at the
            smallest angular acceleration that does so; ``"fastest"``: the time-optimal turn whatever the
            translation takes (a robot faces where it is asked to at once, e.g. toward the ball it guards).
        approach_gain: ``None`` (the 2002 rule): the plan is time-optimal to the end, braking at the traction limit
            onto the target; a gain ``k`` (1/s): a target to stop at is approached proportionally at the end —
            the commanded speed is held to ``k`` × the distance left, an exponential final approach with time
            constant ``1 / k`` (for a spot that moves every frame, e.g. a defender's, which a time-optimal stop
            keeps overshooting). 3 is the baseline teams' point controller's.
        drive_period: The period at which the robot's drive applies a command (s), when one command is held over
            several of them (a radio that sends one per camera frame); None: the command period itself. A
            drive reaches for the commanded velocity every period within the traction limit, and a larger
            change slips (the robot gets only ``spec.slip_factor`` of the limit that period). Held over ``n``
            drive periods, the command asks for at most ``1 + slip_factor · (n − 1)`` drive periods' worth of
            the traction limit: it slips in the first ``n − 1`` and reaches the command in the last — the most
            a held command gets, and the plans use no more than that acceleration either (``0.85`` of the limit
            for two periods, below the safety factor's ``1 / 1.1``). (The plan's own change over two 30 Hz
            periods, ``2 / 1.1`` of the limit's, slips in both and gets ``1.4``; this gets ``1.7``.)
        arrive_distance: Within this of the target, and slow, the robot holds position and turns (m).
        diff_stopped_speed: A diffbot slower than this counts as stopped: it may turn in place (m/s).
        diff_turn_first_angle: A stopped diffbot facing more than this away from its direction of travel
            turns in place before driving (rad).
        diff_reverse: Diffbots may drive backwards when that needs less turning (to the direction of travel
            now and to the target orientation at the end).
        diff_creep_distance: A stopped diffbot this close to the target (m) with the target within
            ``arrive_distance`` of its heading line drives along its heading instead of turning toward it.
        diff_lookahead_s: A diffbot heads for where the plan will be this far ahead (s).
        diff_feed_speed: The curvature feed-forward ``a_lateral / v`` is off below this planned speed and
            fully on from twice it (m/s): at low speed it is ill-conditioned.
    """

    safety_factor: float = DEFAULT_SAFETY_FACTOR
    max_speed: float | None = None
    sync_method: SyncMethod = "exact"
    sync_tolerance: float = DEFAULT_SYNC_TOLERANCE_S
    angular_safety_factor: float = 1.0
    rotation: str = "with_translation"
    approach_gain: float | None = None
    drive_period: float | None = None
    arrive_distance: float = 0.01
    diff_stopped_speed: float = 0.2
    diff_turn_first_angle: float = math.radians(45.0)
    diff_reverse: bool = True
    diff_creep_distance: float = 0.05
    diff_lookahead_s: float = 0.3
    diff_feed_speed: float = 0.3

    def __post_init__(self) -> None:
        for name in ("safety_factor", "angular_safety_factor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 1.0):
                raise ValueError(f"Go2PointConfig.{name} must be a finite number >= 1, got {value!r}")
        if self.max_speed is not None and not (math.isfinite(self.max_speed) and self.max_speed > 0):
            raise ValueError(f"Go2PointConfig.max_speed must be a finite speed > 0 m/s or None, got {self.max_speed!r}")
        gain = self.approach_gain
        if gain is not None and not (isinstance(gain, (int, float)) and math.isfinite(gain) and gain > 0):
            raise ValueError(
                f"Go2PointConfig.approach_gain must be a finite gain > 0 (1/s) or None, got {self.approach_gain!r}"
            )
        period = self.drive_period
        if period is not None and not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
            raise ValueError(f"Go2PointConfig.drive_period must be a finite period > 0 s or None, got {period!r}")
        if self.rotation not in ROTATIONS:
            raise ValueError(f"Go2PointConfig.rotation must be one of {ROTATIONS}, got {self.rotation!r}")
        if self.sync_method not in ("exact", "one_shot"):
            raise ValueError(f"Go2PointConfig.sync_method must be 'exact' or 'one_shot', got {self.sync_method!r}")
        for name in (
            "sync_tolerance",
            "arrive_distance",
            "diff_stopped_speed",
            "diff_creep_distance",
            "diff_lookahead_s",
            "diff_feed_speed",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"Go2PointConfig.{name} must be a finite number > 0, got {value!r}")
        if not 0 <= self.diff_turn_first_angle <= math.pi:
            raise ValueError(
                f"Go2PointConfig.diff_turn_first_angle must be in [0, π] rad, got {self.diff_turn_first_angle!r}"
            )


@dataclass(frozen=True)
class _Limits:
    """The limits Go2Point works with, derived once from the spec and the config (SI units)."""

    accel: float  # traction limit, for the command (m/s²)
    accel_plan: float  # traction limit / safety factor, for the plans (m/s²)
    step: float  # the largest change of velocity one command asks for (m/s)
    speed: float  # speed bound of the plans and the command (m/s)
    target_speed: float  # largest speed at the target (m/s)
    alpha: float  # angular acceleration of the rotation plans (rad/s²)
    omega: float  # angular speed bound while moving (rad/s)
    omega_in_place: float  # angular speed bound turning in place (rad/s)
    wheel_rows: tuple[tuple[float, ...], ...]  # rows of the spec's wheel matrix


class Go2Point:
    """Go2Point for one robot.

    Args:
        spec: The robot's spec (limits, drive type, wheel geometry).
        dt: Control period (s): the command is the planned velocity ``dt`` from now.
        config: Parameters; the defaults are the 2002 team's.
        field: When given, targets outside it are clamped inside (a robot radius from the boundary, which is
            on the lines of a walled field) and the command reports it.

    Example:
        >>> from sslenv.robots import omnibot
        >>> go = Go2Point(omnibot(), dt=1 / 60)
        >>> cmd = go(MotionTarget(1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        >>> round(cmd.vx, 4), cmd.vy, round(cmd.eta, 3)
        (0.053, 0.0, 1.121)
    """

    def __init__(
        self, spec: RobotSpec, dt: float, config: Go2PointConfig | None = None, field: FieldGeometry | None = None
    ) -> None:
        if not isinstance(spec, RobotSpec):
            raise TypeError(f"spec must be a RobotSpec, got {type(spec).__name__}")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite control period > 0 s, got {dt!r}")
        self.spec = spec
        self.dt = float(dt)
        self.config = config or Go2PointConfig()
        self.field = field
        cfg = self.config
        self._turn_with_move = cfg.rotation == "with_translation"
        self._gain = None if cfg.approach_gain is None else float(cfg.approach_gain)
        speed = spec.max_speed if cfg.max_speed is None else min(spec.max_speed, cfg.max_speed)
        rows = tuple(tuple(float(v) for v in row) for row in spec.wheel_matrix())
        step = spec.max_accel * self.dt
        if cfg.drive_period is not None and cfg.drive_period < self.dt:
            held = max(1, round(self.dt / cfg.drive_period))  # drive periods per command
            step = spec.max_accel * cfg.drive_period * (1.0 + spec.slip_factor * (held - 1))
        # the plans accelerate no harder than the held commands can make the robot (with the drive period)
        # (1 % below it: a change of exactly the step leaves the drive's last period on the edge of slipping)
        accel_plan = min(spec.max_accel / cfg.safety_factor, 0.99 * step / self.dt)
        self._limits = _Limits(
            accel=spec.max_accel,
            accel_plan=accel_plan,
            step=step,
            speed=speed,
            target_speed=_TARGET_SPEED_SHARE * speed,
            alpha=spec.max_angular_accel / cfg.angular_safety_factor,
            omega=spec.max_angular_speed,
            omega_in_place=max(spec.max_turn_in_place_speed, spec.max_angular_speed),
            wheel_rows=rows,
        )
        # the last omni command's profiles, for :meth:`follow` (built from ``_plan_args`` when first asked for):
        # (translation or None when holding, rotation, target, clamped, holding, eta)
        self._built: tuple[Profile2D | None, Profile1D, MotionTarget, bool, bool, float] | None = None
        self._plan_args: tuple | None = None
        if field is not None:
            self._bounds: tuple[float, float] | None = (
                field.boundary_half_length - spec.radius,
                field.boundary_half_width - spec.radius,
            )
        else:
            self._bounds = None

    # ------------------------------------------------------------------------------------------ input
    def _target(self, target: MotionTarget | Sequence[float]) -> tuple[MotionTarget, bool]:
        if isinstance(target, MotionTarget):
            tx, ty, tth, vt = target.x, target.y, target.theta, target.speed
        else:
            values = list(target)
            if len(values) not in (3, 4):
                raise ValueError(f"a target is (x, y, theta[, speed]), got {len(values)} values: {target!r}")
            tx, ty, tth = float(values[0]), float(values[1]), float(values[2])
            vt = float(values[3]) if len(values) == 4 else 0.0
        if not math.isfinite(tx + ty + tth + vt):
            raise ValueError(f"target must be finite (x, y, theta, speed), got {(tx, ty, tth, vt)!r}")
        if vt < 0:
            raise ValueError(f"target speed must be >= 0 m/s, got {vt!r}")
        clamped = False
        if self._bounds is not None:
            lim_x, lim_y = self._bounds
            cx = min(max(tx, -lim_x), lim_x)
            cy = min(max(ty, -lim_y), lim_y)
            if cx != tx or cy != ty:
                clamped = True
                tx, ty = cx, cy
        if clamped or not isinstance(target, MotionTarget):
            target = MotionTarget(tx, ty, tth, vt)
        return target, clamped

    @staticmethod
    def _state(state: Sequence[float] | np.ndarray) -> list[float]:
        values = state.tolist() if isinstance(state, np.ndarray) else [float(v) for v in state]
        if len(values) != 6:
            raise ValueError(f"a robot state is (x, y, theta, vx, vy, omega), got {len(values)} values")
        if not math.isfinite(sum(values)):
            raise ValueError(f"robot state must be finite (x, y, theta, vx, vy, omega), got {values!r}")
        return values

    def _wheels(self, vx: float, vy: float, omega: float) -> tuple[float, ...]:
        """``spec.wheel_speeds(vx, vy, omega)`` with the matrix rows cached as floats (a fifth of the cost)."""
        return tuple(r0 * vx + r1 * vy + r2 * omega for r0, r1, r2 in self._limits.wheel_rows)

    # ------------------------------------------------------------------------------------------ command
    def command(self, target: MotionTarget | Sequence[float], state: Sequence[float] | np.ndarray) -> MotionCommand:
        """The command for the next control period.

        Args:
            target: A :class:`MotionTarget` or ``(x, y, theta[, speed])`` (world frame; m, rad, m/s).
            state: ``(x, y, theta, vx, vy, omega)`` of the robot, world frame, latency-compensated by the
                caller (m, rad, m/s, rad/s).

        Raises:
            ValueError: for a NaN/infinite target or state, a negative target speed or wrong lengths.
        """
        goal, clamped = self._target(target)
        x, y, th, vx, vy, w = self._state(state)
        if self.spec.is_diff:
            return self._diff(goal, clamped, x, y, th, vx, vy, w)
        return self._omni(goal, clamped, x, y, th, vx, vy, w)

    __call__ = command

    def _capped(self, wx: float, wy: float, vx: float, vy: float) -> tuple[float, float]:
        """A planned velocity ``(wx, wy)`` held to the speed bound (the plan can exceed it for a moment when an
        axis starts above its share) and to what the traction limit reaches from ``(vx, vy)`` in one period."""
        lim = self._limits
        speed = math.hypot(wx, wy)
        if speed > lim.speed:
            wx, wy = wx * lim.speed / speed, wy * lim.speed / speed
        step = lim.step
        ex, ey = wx - vx, wy - vy
        need = math.hypot(ex, ey)
        if need > step:
            k = step * 0.999 / need
            wx, wy = vx + ex * k, vy + ey * k
        return wx, wy

    def _approach(self, wx: float, wy: float, dist: float) -> tuple[float, float]:
        """A planned velocity held to ``approach_gain`` × the distance left (the proportional final approach)."""
        cap = self._gain * dist
        speed = math.hypot(wx, wy)
        if speed > cap:
            k = cap / speed
            return wx * k, wy * k
        return wx, wy

    def _reachable_speed(self, vt: float, vx: float, vy: float, dx: float, dy: float, dist: float) -> float:
        """The target speed, capped at what accelerating all the way there gives: a pass-through speed the
        robot cannot reach in the distance left would make the plan back away for a run-up first (measured:
        a waypoint 2 cm ahead at 0.5 m/s sent the robot the other way, into a wall)."""
        if dist < 1e-9:
            return vt
        along = (vx * dx + vy * dy) / dist
        # 0.8: the synchronised split leaves an axis less than the whole acceleration
        reach = math.sqrt((along * along if along > 0.0 else 0.0) + 1.6 * self._limits.accel_plan * dist)
        return vt if vt < reach else reach

    def _omni(
        self, goal: MotionTarget, clamped: bool, x: float, y: float, th: float, vx: float, vy: float, w: float
    ) -> MotionCommand:
        lim, cfg, dt = self._limits, self.config, self.dt
        dx, dy = goal.x - x, goal.y - y
        dist = math.hypot(dx, dy)
        vt = goal.speed if goal.speed < lim.target_speed else lim.target_speed
        if vt > 0.0:
            vt = self._reachable_speed(vt, vx, vy, dx, dy, dist)
        step = lim.step
        holding = vt == 0.0 and dist <= cfg.arrive_distance and math.hypot(vx, vy) <= step
        translation: tuple | None = None
        if holding:
            wx = wy = 0.0
            t_move = 0.0
        else:
            ux, uy = (dx / dist, dy / dist) if dist > 1e-9 else (0.0, 0.0)
            translation = (
                x, y, vx, vy, goal.x, goal.y, vt * ux, vt * uy, lim.accel_plan, lim.speed,
                cfg.sync_method, cfg.sync_tolerance, 60,
            )  # fmt: skip
            # the profile's velocity at dt without building it (the objects only when follow() asks)
            wx, wy, t_move, ok = _plan_2d_velocity(
                x, y, vx, vy, goal.x, goal.y, vt * ux, vt * uy, dist, lim.accel_plan, lim.speed,
                cfg.sync_method == "exact", cfg.sync_tolerance, 60, dt,
            )  # fmt: skip
            if not ok:  # at the target, or an impossible target velocity (which _plan_2d reports)
                plan = _plan_2d(*translation)
                wx, wy = plan.state(dt)[2:4]
                t_move = plan.duration
            if self._gain is not None and vt == 0.0:
                wx, wy = self._approach(wx, wy, dist)
            wx, wy = self._capped(wx, wy, vx, vy)
        t_sync = t_move if self._turn_with_move else 0.0  # 0: nothing to finish with, the fastest turn
        rotation = (th, w, goal.theta, t_sync, lim.alpha, lim.omega, 1e-4)
        omega, t_turn = _rotation_rate(th, w, goal.theta, t_sync, lim.alpha, lim.omega, 1e-4, dt)
        c, s = math.cos(th), math.sin(th)
        cvx, cvy = c * wx + s * wy, c * wy - s * wx
        eta = t_move if t_move > t_turn else t_turn
        self._plan_args = (translation, rotation, goal, clamped, holding, eta)
        self._built = None
        return MotionCommand(cvx, cvy, omega, self._wheels(cvx, cvy, omega), eta, goal, clamped, False, holding)

    @property
    def _plans(self) -> tuple[Profile2D | None, Profile1D, MotionTarget, bool, bool, float] | None:
        """The last omni command's profiles (built on first use): (translation or None when holding, rotation,
        target, clamped, holding, eta)."""
        if self._built is None and self._plan_args is not None:
            translation, rotation, goal, clamped, holding, eta = self._plan_args
            plan = None if translation is None else _plan_2d(*translation)
            self._built = (plan, _plan_rotation(*rotation), goal, clamped, holding, eta)
        return self._built

    def follow(self, state: Sequence[float] | np.ndarray, elapsed: float) -> MotionCommand | None:
        """The command ``elapsed`` s after the last :meth:`command`, read off the profiles that call planned
        instead of planning again (omnidirectional robots; None for a diffbot or before any command).

        For control steps between two vision frames: the state then is the tracker's prediction along the
        commands already sent, so planning again from it would give the same profiles shifted by ``elapsed``.
        The command keeps the same bounds as :meth:`command`: the speed bound and what the traction limit
        reaches from ``state``'s velocity in one period.

        Args:
            state: ``(x, y, theta, vx, vy, omega)`` now (world frame).
            elapsed: Time since the state the last command was planned from (s, >= 0).
        """
        plans = self._plans
        if plans is None or self.spec.is_diff:
            return None
        if not (math.isfinite(elapsed) and elapsed >= 0.0):
            raise ValueError(f"elapsed must be a finite time >= 0 s, got {elapsed!r}")
        plan, rotation, goal, clamped, holding, eta = plans
        x, y, th, vx, vy, _ = self._state(state)
        t = elapsed + self.dt
        if plan is None:
            wx = wy = 0.0
        else:
            wx, wy = plan.state(t)[2:4]
            if self._gain is not None and goal.speed == 0.0:
                wx, wy = self._approach(wx, wy, math.hypot(goal.x - x, goal.y - y))
            wx, wy = self._capped(wx, wy, vx, vy)
        omega = rotation.state(t)[1]
        c, s = math.cos(th), math.sin(th)
        cvx, cvy = c * wx + s * wy, c * wy - s * wx
        left = eta - elapsed if eta > elapsed else 0.0
        return MotionCommand(cvx, cvy, omega, self._wheels(cvx, cvy, omega), left, goal, clamped, False, holding)

    def _diff(
        self, goal: MotionTarget, clamped: bool, x: float, y: float, th: float, vx: float, vy: float, w: float
    ) -> MotionCommand:
        lim, cfg, dt = self._limits, self.config, self.dt
        c, s = math.cos(th), math.sin(th)
        v_fwd = c * vx + s * vy
        speed = math.hypot(vx, vy)
        dx, dy = goal.x - x, goal.y - y
        dist = math.hypot(dx, dy)
        vt = goal.speed if goal.speed < lim.target_speed else lim.target_speed
        if vt > 0.0:
            vt = self._reachable_speed(vt, vx, vy, dx, dy, dist)
        step = lim.step * 0.999
        # forward speeds reachable within the traction limit in one period: |v_cmd·h − v| <= step
        lateral = c * vy - s * vx
        reach = math.sqrt(step * step - lateral * lateral) if abs(lateral) < step else 0.0
        v_lo, v_hi = v_fwd - reach, v_fwd + reach
        stopped = speed < cfg.diff_stopped_speed
        final_turn = 0.0

        if vt == 0.0 and dist <= cfg.arrive_distance and speed <= step:
            # at the target: stop and turn in place to the target orientation
            turn = _plan_rotation(th, w, goal.theta, 0.0, lim.alpha, lim.omega_in_place, 1e-4)
            omega = turn.state(dt)[1]
            wheels = self._wheels(0.0, 0.0, omega)
            return MotionCommand(0.0, 0.0, omega, wheels, turn.duration, goal, clamped, False, True)

        along = c * dx + s * dy
        across = c * dy - s * dx
        if stopped and dist <= cfg.diff_creep_distance and abs(across) < cfg.arrive_distance * 0.9 and vt == 0.0:
            # nearly there and the target on the heading line: drive straight to it, no turning
            creep = _build(0.0, v_fwd, along, 0.0, lim.accel_plan, lim.speed)
            v_cmd = creep.state(dt)[1]
            if self._gain is not None:
                cap = self._gain * abs(along)
                v_cmd = cap if v_cmd > cap else (-cap if v_cmd < -cap else v_cmd)
            v_cmd = min(max(v_cmd, v_lo), v_hi)
            turn = _build(0.0, w, 0.0, 0.0, lim.alpha, lim.omega_in_place)
            omega = turn.state(dt)[1]
            final_turn = _time(wrap_angle(goal.theta - th), 0.0, 0.0, lim.alpha, lim.omega_in_place)
            eta = creep.duration + final_turn
            return MotionCommand(v_cmd, 0.0, omega, self._wheels(v_cmd, 0.0, omega), eta, goal, clamped, False, False)

        ux, uy = (dx / dist, dy / dist) if dist > 1e-9 else (0.0, 0.0)
        plan = _plan_2d(
            x, y, vx, vy, goal.x, goal.y, vt * ux, vt * uy, lim.accel_plan, lim.speed,
            cfg.sync_method, cfg.sync_tolerance, 60,
        )  # fmt: skip
        _, _, pvx, pvy, pax, pay = plan.state(dt)
        p_speed = math.hypot(pvx, pvy)
        # the direction of travel: toward where the plan will be a look-ahead from now (at the end of the
        # plan, the target itself)
        if plan.duration > cfg.diff_lookahead_s:
            ax_, ay_ = plan.state(cfg.diff_lookahead_s)[0:2]
            aim_x, aim_y = ax_ - x, ay_ - y
        else:
            aim_x, aim_y = dx, dy
        if math.hypot(aim_x, aim_y) < 1e-6:
            aim_x, aim_y = (pvx, pvy) if p_speed > 1e-6 else (c, s)
        psi = math.atan2(aim_y, aim_x)

        # drive forwards or backwards: keep the way it moves; when stopped, the way that turns less in all
        if stopped:
            e_fwd = wrap_angle(psi - th)
            e_back = wrap_angle(psi + _PI - th)
            sign = 1.0
            if cfg.diff_reverse:
                cost_fwd = abs(e_fwd)
                cost_back = abs(e_back)
                if vt == 0.0:
                    cost_fwd += abs(wrap_angle(goal.theta - psi))
                    cost_back += abs(wrap_angle(goal.theta - psi - _PI))
                if cost_back < cost_fwd:
                    sign = -1.0
            error = e_fwd if sign > 0 else e_back
        else:
            sign = 1.0 if v_fwd >= 0.0 else -1.0
            error = wrap_angle(psi - th) if sign > 0 else wrap_angle(psi + _PI - th)
        heading_end = th + error  # the heading of travel
        if vt == 0.0:
            final_turn = _time(wrap_angle(goal.theta - heading_end), 0.0, 0.0, lim.alpha, lim.omega_in_place)

        if stopped and abs(error) > cfg.diff_turn_first_angle:
            # stopped and facing away: turn in place first
            turn = _build(0.0, w, error, 0.0, lim.alpha, lim.omega_in_place)
            omega = turn.state(dt)[1]
            v_cmd = min(max(0.0, v_lo), v_hi)
            eta = turn.duration + plan.duration + final_turn
            return MotionCommand(v_cmd, 0.0, omega, self._wheels(v_cmd, 0.0, omega), eta, goal, clamped, True, False)

        v_cmd = c * pvx + s * pvy  # the plan's velocity along the heading
        if self._gain is not None and vt == 0.0:
            cap = self._gain * dist
            v_cmd = cap if v_cmd > cap else (-cap if v_cmd < -cap else v_cmd)
        if abs(error) > 0.5 * _PI:
            # the plan points behind the way it moves: brake along the heading, stop turning
            error = 0.0
            feed = 0.0
        else:
            # steer by curvature: the plan's turn rate a_lateral / v (blended in with speed), plus a
            # time-optimal correction of the heading error
            feed = (pvx * pay - pvy * pax) / (p_speed * p_speed) if p_speed > 1e-3 else 0.0
            blend = (p_speed - cfg.diff_feed_speed) / cfg.diff_feed_speed
            feed *= 0.0 if blend <= 0.0 else (1.0 if blend >= 1.0 else blend)
        v_cmd = min(max(v_cmd, v_lo), v_hi)
        cap = lim.omega if abs(v_cmd) >= cfg.diff_stopped_speed else lim.omega_in_place
        moving = abs(v_cmd) if abs(v_cmd) > abs(v_fwd) else abs(v_fwd)
        if moving > 1e-3:
            tangential = (v_cmd - v_fwd) / dt
            spare = lim.accel * lim.accel - tangential * tangential
            lateral_cap = math.sqrt(spare) / moving if spare > 0.0 else 0.0
            if lateral_cap < cap:
                cap = lateral_cap
        if feed > cap:
            feed = cap
        elif feed < -cap:
            feed = -cap
        correction = _build(0.0, w - feed, error, 0.0, lim.alpha, cap if cap > 1e-6 else 1e-6)
        omega = feed + correction.state(dt)[1]
        if omega > cap:
            omega = cap
        elif omega < -cap:
            omega = -cap
        eta = plan.duration + final_turn
        return MotionCommand(v_cmd, 0.0, omega, self._wheels(v_cmd, 0.0, omega), eta, goal, clamped, False, False)
