"""Configuration dataclasses and presets: realism (SPEC §4), physics (§2–3) and referee (§5).

Every default of the simulated world is a field here, with its unit in the docstring; presets are data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = [
    "RealismConfig",
    "REALISM_PRESETS",
    "get_realism",
    "PhysicsConfig",
    "RefereeConfig",
]


def _check_fraction(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):
            raise ValueError(f"{type(obj).__name__}.{name} must be a probability in [0, 1], got {value!r}")


def _check_non_negative(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{type(obj).__name__}.{name} must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class RealismConfig:
    """How far the world a policy sees departs from the truth.

    Attributes:
        name: Preset name.
        vision_rate_hz: Camera frame rate (Hz); ``None`` captures a frame every control step.
        vision_latency_s: Capture-to-delivery latency of a frame (s).
        vision_jitter_s: Standard deviation of extra processing delay per frame (s, never negative).
        position_noise_m: Standard deviation of detected x and y (m).
        orientation_noise_rad: Standard deviation of detected robot orientation (rad).
        robot_dropout: Probability a robot is missing from a frame.
        ball_dropout: Probability the ball is missing from a frame.
        false_ball_rate: Probability a frame carries one false ball detection somewhere on the field.
        ball_occlusion: Hide the ball when a robot stands between it and the camera.
        command_loss: Probability a robot's radio command is lost (the robot keeps the previous one).
        command_latency_steps: Control steps between a command being sent and being executed.
    """

    name: str = "custom"
    vision_rate_hz: float | None = 30.0
    vision_latency_s: float = 0.100
    vision_jitter_s: float = 0.0
    position_noise_m: float = 0.002
    orientation_noise_rad: float = math.radians(0.5)
    robot_dropout: float = 0.02
    ball_dropout: float = 0.05
    false_ball_rate: float = 0.0
    ball_occlusion: bool = False
    command_loss: float = 0.02
    command_latency_steps: int = 1

    def __post_init__(self) -> None:
        if self.vision_rate_hz is not None and not (self.vision_rate_hz > 0 and math.isfinite(self.vision_rate_hz)):
            raise ValueError(f"RealismConfig.vision_rate_hz must be > 0 or None, got {self.vision_rate_hz!r}")
        _check_non_negative(self, "vision_latency_s", "vision_jitter_s", "position_noise_m", "orientation_noise_rad")
        _check_fraction(self, "robot_dropout", "ball_dropout", "false_ball_rate", "command_loss")
        if not (isinstance(self.command_latency_steps, int) and self.command_latency_steps >= 0):
            raise ValueError(
                f"RealismConfig.command_latency_steps must be an int >= 0, got {self.command_latency_steps!r}"
            )

    @property
    def is_ideal(self) -> bool:
        """True when what a policy sees is exactly the truth of this control step."""
        return (
            self.vision_rate_hz is None
            and self.vision_latency_s == 0
            and self.vision_jitter_s == 0
            and self.position_noise_m == 0
            and self.orientation_noise_rad == 0
            and self.robot_dropout == 0
            and self.ball_dropout == 0
            and self.false_ball_rate == 0
            and not self.ball_occlusion
        )


REALISM_PRESETS: dict[str, RealismConfig] = {
    "ideal": RealismConfig(
        name="ideal",
        vision_rate_hz=None,
        vision_latency_s=0.0,
        position_noise_m=0.0,
        orientation_noise_rad=0.0,
        robot_dropout=0.0,
        ball_dropout=0.0,
        false_ball_rate=0.0,
        ball_occlusion=False,
        command_loss=0.0,
        command_latency_steps=0,
    ),
    "cmdragons2002": RealismConfig(name="cmdragons2002"),
    "realistic": RealismConfig(
        name="realistic",
        vision_rate_hz=60.0,
        vision_latency_s=0.035,
        vision_jitter_s=0.004,
        position_noise_m=0.0013,
        orientation_noise_rad=math.radians(1.0),
        robot_dropout=0.03,
        ball_dropout=0.05,
        false_ball_rate=0.005,
        ball_occlusion=True,
        command_loss=0.03,
        command_latency_steps=1,
    ),
}


def get_realism(realism: str | RealismConfig) -> RealismConfig:
    """A realism preset by name, or the config itself.

    Raises:
        ValueError: for an unknown preset name (the message lists the known ones).
    """
    if isinstance(realism, RealismConfig):
        return realism
    if not isinstance(realism, str):
        raise TypeError(f"realism must be a preset name or a RealismConfig, got {type(realism).__name__}")
    try:
        return REALISM_PRESETS[realism]
    except KeyError:
        known = ", ".join(sorted(REALISM_PRESETS))
        raise ValueError(f"unknown realism preset {realism!r}; expected one of: {known}") from None


@dataclass(frozen=True)
class PhysicsConfig:
    """Physics of the embedded simulator.

    Attributes:
        control_hz: Control (agent step) rate (Hz).
        substeps: Physics substeps per control step.
        ball_radius: Ball radius (m).
        ball_mass: Ball mass (kg).
        ball_rolling_decel: Rolling deceleration of a free ball (m/s²).
        ball_wall_restitution: Coefficient of restitution between ball and walls/goals.
        ball_robot_restitution: Coefficient of restitution between ball and robots.
        robot_restitution: Coefficient of restitution between two robots (robot–wall contacts get
            ``robot_restitution · ball_wall_restitution / ball_robot_restitution``).
        kick_max_speed: Largest kick speed (m/s); ``None`` takes the field preset's rule.
        kick_cooldown_s: Recharge time of the kicker after a kick (s).
        kick_reach: How far past contact the kicker reaches (m).
        kick_half_angle_rad: Half-width of the kicker's front face seen from the robot centre (rad).
        kick_speed_noise: Relative standard deviation of the kick speed.
        dribbler_capture_speed: Largest ball speed relative to the robot the dribbler can catch (m/s).
        dribbler_max_accel: Largest acceleration of the dribbler contact the ball follows, beyond which it
            is lost (m/s²; pushing the ball forward does not count).
    """

    control_hz: float = 60.0
    substeps: int = 2
    ball_radius: float = 0.0215
    ball_mass: float = 0.046
    ball_rolling_decel: float = 0.3
    ball_wall_restitution: float = 0.6
    ball_robot_restitution: float = 0.5
    robot_restitution: float = 0.3
    kick_max_speed: float | None = None
    kick_cooldown_s: float = 0.1
    kick_reach: float = 0.02
    kick_half_angle_rad: float = math.radians(35.0)
    kick_speed_noise: float = 0.02
    dribbler_capture_speed: float = 1.5
    dribbler_max_accel: float = 2.2

    def __post_init__(self) -> None:
        if not (self.control_hz > 0 and math.isfinite(self.control_hz)):
            raise ValueError(f"PhysicsConfig.control_hz must be > 0, got {self.control_hz!r}")
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            raise ValueError(f"PhysicsConfig.substeps must be an int >= 1, got {self.substeps!r}")
        _check_non_negative(
            self, "ball_rolling_decel", "kick_cooldown_s", "kick_reach", "kick_speed_noise", "dribbler_max_accel"
        )
        _check_fraction(self, "ball_wall_restitution", "ball_robot_restitution", "robot_restitution")

    @property
    def dt(self) -> float:
        """Control period (s)."""
        return 1.0 / self.control_hz


@dataclass(frozen=True)
class RefereeConfig:
    """The automatic referee's timing and rules.

    Attributes:
        half_duration_s: Length of a half (s); 300 in the league.
        half_time_s: Break between the halves (s); the world is halted for its length.
        swap_sides_at_half: Teams change ends for the second half.
        stop_after_goal_s: STOP between a goal and the following kickoff (s).
        stop_before_restart_s: STOP between the ball leaving play and the free kick (s).
        prepare_kickoff_s: PREPARE_KICKOFF before NORMAL_START (s).
        place_robots: The referee moves robots into a legal formation for kickoffs, and out of the
            stop distance for free kicks, instead of waiting for the teams to do it.
        in_play_distance: A kickoff or free kick is taken once the ball moved this far (m).
        in_play_timeout_s: ... or once this long passed (s).
        no_progress_s: Seconds the ball may stay within ``no_progress_radius`` before a forced restart;
            ``None`` turns the rule off.
        no_progress_radius: See ``no_progress_s`` (m).
        stop_distance: Robots keep this far from the ball during STOP (m).
        stop_speed: Robots are capped at this speed during STOP (m/s).
        placement_line_margin: Restart positions are at least this far inside the field lines (m).
        placement_defense_margin: ... and this far from either defense area (m).
        enforce_stop: Cap robot speed during STOP and halt them during HALT.
        prepare_penalty_s: PREPARE_PENALTY before NORMAL_START (s).
        penalty_mark_distance: Distance of the penalty mark from the goal centre (m); ``None``: the defense
            area's depth plus 0.25 m (0.475 m on the 2002 field, 1.25 m on division B).
        penalty_behind: At a penalty the referee's placement puts every robot but the kicker and the
            defending goalie at least this far behind the ball (m, along the field's length).

    Optional fouls (SPEC §5), all off by default; :meth:`with_league_fouls` switches them all on with the
    league's numbers. A foul stops play (STOP) and restarts it after ``stop_before_restart_s``:

        foul_defender_in_area: A robot other than its team's goalie touches the ball while partly or wholly
            inside its own defense area → penalty kick for the other team (event
            ``defender_in_defense_area_<offender>``).
        foul_attacker_in_area: A robot touches the ball while partly or wholly inside the other team's defense
            area → free kick for the defending team (``attacker_in_defense_area_<offender>``). Also, during a
            stoppage and a free kick not yet in play, a robot closer than 0.2 m to the other team's defense
            area after 2 s is reported once per stoppage (``attacker_too_close_to_defense_area_<offender>``;
            play goes on).
        max_dribble_distance: A robot keeps contact with the ball while it moves farther than this from where
            the contact began (m; league 1.0) → free kick for the other team where the contact began
            (``dribbled_too_far_<offender>``). ``None``: off.
        max_ball_speed: A kick faster than this (m/s; league 6.5) → free kick for the other team where it was
            kicked (``kicked_too_fast_<offender>``). ``None``: off.
        crash_speed: Two robots of different teams collide with their velocity difference, projected on the
            line between them, above this (m/s; league 1.5) → the faster robot fouls, free kick for the other
            team at the collision (``crash_<offender>``); when their speeds differ by less than 0.3 m/s both
            foul and play goes on (``crash_drawn``). ``None``: off.

    The league's attacker-in-defense-area offence gives an indirect free kick; the referee protocol here has
    direct free kicks only, so it is a direct one.
    """

    half_duration_s: float = 300.0
    half_time_s: float = 0.0
    swap_sides_at_half: bool = True
    stop_after_goal_s: float = 1.0
    stop_before_restart_s: float = 1.0
    prepare_kickoff_s: float = 0.5
    place_robots: bool = True
    in_play_distance: float = 0.05
    in_play_timeout_s: float = 10.0
    no_progress_s: float | None = 10.0
    no_progress_radius: float = 0.10
    stop_distance: float = 0.5
    stop_speed: float = 1.5
    placement_line_margin: float = 0.2
    placement_defense_margin: float = 1.0
    enforce_stop: bool = True
    prepare_penalty_s: float = 0.5
    penalty_mark_distance: float | None = None
    penalty_behind: float = 1.0
    foul_defender_in_area: bool = False
    foul_attacker_in_area: bool = False
    max_dribble_distance: float | None = None
    max_ball_speed: float | None = None
    crash_speed: float | None = None

    @classmethod
    def with_league_fouls(cls, **changes: object) -> RefereeConfig:
        """This config with every optional foul on at the league's numbers (dribbling 1 m, ball speed
        6.5 m/s, crashes 1.5 m/s); keyword arguments override any field."""
        league: dict[str, object] = {
            "foul_defender_in_area": True,
            "foul_attacker_in_area": True,
            "max_dribble_distance": 1.0,
            "max_ball_speed": 6.5,
            "crash_speed": 1.5,
        }
        league.update(changes)
        return cls(**league)  # type: ignore[arg-type]

    @property
    def fouls_enabled(self) -> bool:
        """True when any optional foul is on."""
        return (
            self.foul_defender_in_area
            or self.foul_attacker_in_area
            or self.max_dribble_distance is not None
            or self.max_ball_speed is not None
            or self.crash_speed is not None
        )

    def __post_init__(self) -> None:
        if not (self.half_duration_s > 0 and math.isfinite(self.half_duration_s)):
            raise ValueError(f"RefereeConfig.half_duration_s must be > 0, got {self.half_duration_s!r}")
        names = [f.name for f in fields(self) if f.name.endswith("_s") and f.name not in ("no_progress_s",)]
        _check_non_negative(self, *names)
        if self.no_progress_s is not None:
            _check_non_negative(self, "no_progress_s")
        _check_non_negative(self, "penalty_behind")
        for name in ("penalty_mark_distance", "max_dribble_distance", "max_ball_speed", "crash_speed"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"RefereeConfig.{name} must be None (off) or a finite number > 0, got {value!r}")
        for name in ("foul_defender_in_area", "foul_attacker_in_area"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"RefereeConfig.{name} must be True or False, got {getattr(self, name)!r}")
