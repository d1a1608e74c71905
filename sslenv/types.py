"""Value types shared by every layer: teams, detections, frames, commands, referee state.

All are frozen dataclasses or enums. Units are SI and the frame is the league frame unless a name says
otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, IntEnum

from sslenv._fast import fast_init

__all__ = [
    "Team",
    "RefereeCommand",
    "Stage",
    "RefereeState",
    "RobotDetection",
    "BallDetection",
    "DetectionFrame",
    "RobotCommand",
]


class Team(str, Enum):
    """A team colour."""

    BLUE = "blue"
    YELLOW = "yellow"

    @property
    def opponent(self) -> Team:
        """The other team."""
        return Team.YELLOW if self is Team.BLUE else Team.BLUE

    @classmethod
    def parse(cls, value: str | Team) -> Team:
        """``Team`` from ``"blue"``/``"yellow"`` (any case).

        Raises:
            ValueError: for anything else.
        """
        if isinstance(value, Team):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            raise ValueError(f"unknown team {value!r}; expected 'blue' or 'yellow'") from None


class RefereeCommand(IntEnum):
    """Referee commands, numbered as in the league's referee protocol."""

    HALT = 0
    STOP = 1
    NORMAL_START = 2
    FORCE_START = 3
    PREPARE_KICKOFF_YELLOW = 4
    PREPARE_KICKOFF_BLUE = 5
    PREPARE_PENALTY_YELLOW = 6
    PREPARE_PENALTY_BLUE = 7
    DIRECT_FREE_YELLOW = 8
    DIRECT_FREE_BLUE = 9
    TIMEOUT_YELLOW = 12
    TIMEOUT_BLUE = 13

    @property
    def team(self) -> Team | None:
        """The team a team-specific command is for, else None."""
        return _COMMAND_TEAM[self]

    @property
    def kind(self) -> str:
        """The command without its team: ``"PREPARE_KICKOFF"``, ``"DIRECT_FREE"``, ``"STOP"``, ..."""
        return _COMMAND_KIND[self]

    @classmethod
    def for_team(cls, kind: str, team: Team) -> RefereeCommand:
        """The team-specific command ``kind`` (e.g. ``"DIRECT_FREE"``) for ``team``."""
        return cls[f"{kind}_{team.name}"]


def _command_team(command: RefereeCommand) -> Team | None:
    if command.name.endswith("_BLUE"):
        return Team.BLUE
    if command.name.endswith("_YELLOW"):
        return Team.YELLOW
    return None


_COMMAND_TEAM = {c: _command_team(c) for c in RefereeCommand}
_COMMAND_KIND = {c: (c.name.rsplit("_", 1)[0] if _COMMAND_TEAM[c] is not None else c.name) for c in RefereeCommand}


class Stage(IntEnum):
    """Match stages, numbered as in the league's referee protocol."""

    NORMAL_FIRST_HALF_PRE = 0
    NORMAL_FIRST_HALF = 1
    NORMAL_HALF_TIME = 2
    NORMAL_SECOND_HALF_PRE = 3
    NORMAL_SECOND_HALF = 4
    POST_GAME = 13


@fast_init
@dataclass(frozen=True)
class RefereeState:
    """What the referee box broadcasts, plus the auto-referee's game state.

    Attributes:
        command: Current referee command.
        stage: Current match stage.
        stage_time_left: Seconds left in the current stage (0 when it has no duration).
        score_blue: Goals scored by blue.
        score_yellow: Goals scored by yellow.
        command_counter: Increments with every new command.
        command_time: Simulation time at which the command was issued (s).
        ball_in_play: True once a kickoff or free kick has been taken (the ball moved 0.05 m) or after a
            force start; False during stoppages and before the kick.
        blue_on_positive_half: True when blue defends the goal at +x.
        blue_goalie: Robot id of blue's goalie.
        yellow_goalie: Robot id of yellow's goalie.
        designated_position: Ball placement position for the current restart (league frame, m), if any.
        last_event: Short name of the last event (``"goal_blue"``, ``"ball_out"``, ``"no_progress"``, ...).
    """

    command: RefereeCommand = RefereeCommand.HALT
    stage: Stage = Stage.NORMAL_FIRST_HALF_PRE
    stage_time_left: float = 0.0
    score_blue: int = 0
    score_yellow: int = 0
    command_counter: int = 0
    command_time: float = 0.0
    ball_in_play: bool = False
    blue_on_positive_half: bool = False
    blue_goalie: int = 0
    yellow_goalie: int = 0
    designated_position: tuple[float, float] | None = None
    last_event: str = ""

    def score(self, team: Team) -> int:
        """Goals of ``team``."""
        return self.score_blue if team is Team.BLUE else self.score_yellow

    def defends_positive_x(self, team: Team) -> bool:
        """True when ``team`` defends the goal at +x."""
        return self.blue_on_positive_half == (team is Team.BLUE)


@fast_init
@dataclass(frozen=True)
class RobotDetection:
    """One robot seen by a camera (league frame)."""

    robot_id: int
    x: float
    y: float
    orientation: float
    confidence: float = 1.0


@fast_init
@dataclass(frozen=True)
class BallDetection:
    """One ball candidate seen by a camera (league frame); may be a false detection."""

    x: float
    y: float
    confidence: float = 1.0


@fast_init
@dataclass(frozen=True)
class DetectionFrame:
    """One camera frame as delivered to the AI.

    Attributes:
        frame_number: Frame counter of the camera.
        t_capture: Simulation time the image was taken (s).
        t_sent: Simulation time the frame left the vision system (s).
        camera_id: Camera that took it.
        balls: Ball candidates.
        robots_blue: Blue robots seen.
        robots_yellow: Yellow robots seen.
    """

    frame_number: int
    t_capture: float
    t_sent: float
    camera_id: int
    balls: tuple[BallDetection, ...]
    robots_blue: tuple[RobotDetection, ...]
    robots_yellow: tuple[RobotDetection, ...]

    def robots(self, team: Team) -> tuple[RobotDetection, ...]:
        """Detections of ``team``'s robots."""
        return self.robots_blue if team is Team.BLUE else self.robots_yellow


@dataclass(frozen=True)
class RobotCommand:
    """A command for one robot, as sent over the radio (robot frame, SI).

    Attributes:
        robot_id: Robot id within its team.
        vx: Forward speed, toward the kicker (m/s).
        vy: Leftward speed (m/s); ignored by diffbots.
        omega: Counter-clockwise rotation speed (rad/s).
        kick_speed: Flat kick speed when the ball is on the kicker (m/s); 0 for no kick.
        dribble: Dribbler power in [0, 1].
    """

    robot_id: int
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    kick_speed: float = 0.0
    dribble: float = 0.0
