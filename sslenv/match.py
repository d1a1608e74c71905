"""Match: the engine every front end wraps — physics world, radio, referee, vision and the clock.

One :meth:`Match.step` is one control period: commands go through the radio (loss and latency), the
referee's motion rules (HALT, STOP), the physics, then the referee judges the result and the cameras take
their frame of it.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence

import numpy as np

from sslenv.config import PhysicsConfig, RealismConfig, RefereeConfig
from sslenv.field import FieldGeometry
from sslenv.physics.world import PhysicsWorld
from sslenv.referee import Referee
from sslenv.robots import RobotSpec
from sslenv.types import RefereeCommand, Team
from sslenv.vision import VisionFrame, VisionSystem

__all__ = ["Match", "COMMAND_COLUMNS"]

COMMAND_COLUMNS = ("vx", "vy", "omega", "kick_speed", "dribble")
"""Columns of a command row: robot-frame m/s, m/s, rad/s, kick speed m/s (0 = none), dribbler 0–1."""


class Match:
    """A simulated match between two teams.

    Args:
        field: Field geometry and rules.
        blue: Robot specs of the blue team.
        yellow: Robot specs of the yellow team.
        realism: Vision and radio realism.
        physics: Physics parameters.
        referee: Referee parameters.
    """

    def __init__(
        self,
        field: FieldGeometry,
        blue: Sequence[RobotSpec],
        yellow: Sequence[RobotSpec],
        realism: RealismConfig,
        physics: PhysicsConfig,
        referee: RefereeConfig,
    ) -> None:
        self.field = field
        self.blue_specs = tuple(blue)
        self.yellow_specs = tuple(yellow)
        self.specs = self.blue_specs + self.yellow_specs
        self.n_blue = len(self.blue_specs)
        self.n_robots = len(self.specs)
        self.realism = realism
        self.physics_config = physics
        self.referee_config = referee
        self.dt = physics.dt
        self.world = PhysicsWorld(field, self.specs, physics, self.n_blue)
        self.referee = Referee(field, referee, self.n_blue)
        self.vision = VisionSystem(
            field,
            realism,
            np.array([s.radius for s in self.specs]),
            np.array([s.height for s in self.specs]),
            physics.ball_radius,
            physics.dt,
        )
        self.frames: list[VisionFrame] = []
        self.events: list[str] = []
        self.steps = 0
        self._received = np.zeros((self.n_robots, 5))
        self._radio: deque[np.ndarray] = deque()
        self._rng_physics = np.random.default_rng(0)
        self._rng_radio = np.random.default_rng(0)
        self._loss = np.zeros((0, self.n_robots), dtype=bool)
        self._loss_any: list[bool] = []
        self._loss_row = 0

    @property
    def time(self) -> float:
        """Simulation time (s)."""
        return self.world.time

    # ----------------------------------------------------------------------------------------- reset
    def reset(
        self,
        seed_sequence: np.random.SeedSequence,
        kickoff_team: Team = Team.BLUE,
        robots: Mapping[int, tuple[float, float, float]] | None = None,
        ball: tuple[float, ...] | None = None,
        command: RefereeCommand | None = None,
        blue_on_positive_half: bool = False,
    ) -> None:
        """Start a new match: a fresh physics world, empty latency queues, a kickoff formation.

        Args:
            seed_sequence: Source of every generator of the match.
            kickoff_team: Team taking the first kickoff.
            robots: Poses (x, y, orientation) by world robot index overriding the formation (league frame).
            ball: Ball (x, y) or (x, y, vx, vy) overriding the centre spot.
            command: Start with this referee command instead of PREPARE_KICKOFF.
            blue_on_positive_half: Blue defends +x in the first half.

        Raises:
            ValueError: for positions outside the field's boundary or robot indices out of range.
        """
        physics_seq, radio_seq, vision_seq = seed_sequence.spawn(3)
        self._rng_physics = np.random.default_rng(physics_seq)
        self._rng_radio = np.random.default_rng(radio_seq)
        self.world.dispose()
        self.world = PhysicsWorld(self.field, self.specs, self.physics_config, self.n_blue)
        self.referee.reset(self.world, kickoff_team, blue_on_positive_half, place=True, command=command)
        if robots:
            for index, pose in robots.items():
                self._check_robot_pose(index, pose)
                self.world.place_robot(index, *pose)
        if ball is not None:
            self._check_ball(ball)
            self.world.place_ball(*ball)
        if ball is not None or robots:
            self.referee.note_ball_placed(self.world)
        self._draw_loss_block()
        self._received = np.zeros((self.n_robots, 5))
        self._radio = deque(np.zeros((self.n_robots, 5)) for _ in range(self.realism.command_latency_steps))
        self.vision.reset(np.random.default_rng(vision_seq), self.world.time)
        self.steps = 0
        self.events = []
        self.frames = []
        self._observe()

    def _draw_loss_block(self, rows: int = 512) -> None:
        """Radio losses of the next ``rows`` steps in one draw (the same stream as step-by-step draws)."""
        self._loss = self._rng_radio.random((rows, self.n_robots)) < self.realism.command_loss
        self._loss_any = self._loss.any(axis=1).tolist()
        self._loss_row = 0

    def _check_robot_pose(self, index: int, pose: tuple[float, ...]) -> None:
        if not 0 <= index < self.n_robots:
            raise ValueError(f"robot index {index} out of range 0..{self.n_robots - 1}")
        if len(pose) != 3 or not all(math.isfinite(float(v)) for v in pose):
            raise ValueError(f"a robot pose is (x, y, orientation) with finite numbers, got {pose!r}")
        self._check_inside("robot", float(pose[0]), float(pose[1]), self.specs[index].radius)

    def _check_ball(self, ball: tuple[float, ...]) -> None:
        if len(ball) not in (2, 4) or not all(math.isfinite(float(v)) for v in ball):
            raise ValueError(f"a ball state is (x, y) or (x, y, vx, vy) with finite numbers, got {ball!r}")
        self._check_inside("ball", float(ball[0]), float(ball[1]), self.physics_config.ball_radius)

    def _check_inside(self, what: str, x: float, y: float, radius: float) -> None:
        lim_x, lim_y = self.field.boundary_half_length - radius, self.field.boundary_half_width - radius
        if abs(x) > lim_x or abs(y) > lim_y:
            raise ValueError(
                f"{what} position ({x:.3f}, {y:.3f}) m is outside the field: expected |x| <= {lim_x:.3f} and "
                f"|y| <= {lim_y:.3f} m on the {self.field.name} field"
            )

    # ----------------------------------------------------------------------------------------- step
    def step(self, commands: np.ndarray) -> list[str]:
        """Advance one control period.

        Args:
            commands: shape (N, 5), columns :data:`COMMAND_COLUMNS`, finite; robot-frame SI units.

        Returns:
            The referee's events of this step (``"goal_blue"``, ``"ball_out"``, ``"half_time"``, ...).
        """
        # the caller may reuse its buffer: what goes over the radio is a copy
        sent = commands.copy()
        r = self.realism
        if r.command_loss > 0:
            k = self._loss_row
            if k >= len(self._loss_any):
                self._draw_loss_block()
                k = 0
            self._loss_row = k + 1
            if self._loss_any[k]:
                sent = np.where(self._loss[k][:, None], self._received, sent)
        self._received = sent
        if r.command_latency_steps > 0:
            self._radio.append(sent)
            executed = self._radio.popleft()
        else:
            executed = sent
        cap, kicks_allowed = self.referee.motion_limits()
        if cap is not None or not kicks_allowed:
            executed = executed.copy()
            if cap is not None:
                speed = np.hypot(executed[:, 0], executed[:, 1])
                k = np.where(speed > cap, cap / np.maximum(speed, 1e-12), 1.0)
                executed[:, 0:2] *= k[:, None]
                if cap == 0.0:
                    executed[:, 2] = 0.0
            if not kicks_allowed:
                executed[:, 3] = 0.0
        self.world.step(executed, self._rng_physics)
        self.events = self.referee.update(self.world)
        self.steps += 1
        self._observe()
        return self.events

    def _observe(self) -> None:
        w = self.world
        self.vision.capture(w.time, w.robots, w.ball, w.ball_distance)
        self.frames = self.vision.deliver(w.time)

    @property
    def match_over(self) -> bool:
        """True once the second half has ended."""
        return self.referee.match_over
