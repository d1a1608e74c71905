"""Field geometry and the league's field-and-rules presets (SPEC §1).

Coordinates are the league frame: origin at the centre spot, x along the length (from one goal to the
other), y along the width, metres. Which team defends which side is decided by the referee, not here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

__all__ = ["FieldGeometry", "FIELD_PRESETS", "get_field"]


@dataclass(frozen=True)
class FieldGeometry:
    """A playing field and the rules that come with it.

    Attributes:
        name: Preset name.
        length: Playing-area length along x between the goal lines (m).
        width: Playing-area width along y between the touch lines (m).
        goal_width: Inner distance between the goal posts (m).
        goal_depth: Inner depth of the goal behind the goal line (m).
        defense_width: Defense-area extent along y (m).
        defense_depth: Defense-area extent along x, from the goal line into the field (m).
        center_circle_radius: Radius of the centre circle (m).
        touch_runoff: Run-off beyond the touch lines to the boundary wall (m).
        goal_runoff: Run-off beyond the goal lines to the boundary wall (m).
        walls: True when walls stand on the field lines (2002 rules: the ball bounces back into play);
            False when the ball can leave the field, which is a restart.
        robots_per_team: Robots per team, goalie included.
        kick_max_speed: Largest legal kick speed of these rules (m/s).
        cameras: Number of overhead cameras (used for occlusion geometry and camera ids).
        camera_height: Height of the cameras above the field (m).
    """

    name: str
    length: float
    width: float
    goal_width: float
    goal_depth: float
    defense_width: float
    defense_depth: float
    center_circle_radius: float
    touch_runoff: float
    goal_runoff: float
    walls: bool
    robots_per_team: int
    kick_max_speed: float
    cameras: int = 1
    camera_height: float = 4.0

    def __post_init__(self) -> None:
        for attr in ("length", "width", "goal_width", "goal_depth", "defense_width", "defense_depth"):
            value = getattr(self, attr)
            if not value > 0:
                raise ValueError(f"FieldGeometry.{attr} must be > 0 m, got {value!r}")
        if self.goal_width >= self.width:
            raise ValueError("goal_width must be smaller than the field width")
        if self.robots_per_team < 1:
            raise ValueError(f"robots_per_team must be >= 1, got {self.robots_per_team}")
        if self.walls and (self.touch_runoff or self.goal_runoff):
            raise ValueError("a walled field has its walls on the lines: run-off must be 0")

    # The derived lengths are read hundreds of thousands of times a game: each is computed on first use and then
    # kept in the instance's dict (``cached_property`` writes there directly, past the frozen ``__setattr__``).

    @cached_property
    def half_length(self) -> float:
        """Distance from the centre to a goal line (m)."""
        return self.length / 2

    @cached_property
    def half_width(self) -> float:
        """Distance from the centre to a touch line (m)."""
        return self.width / 2

    @cached_property
    def boundary_half_length(self) -> float:
        """x of the boundary wall (m): the goal line plus the run-off."""
        return self.half_length + self.goal_runoff

    @cached_property
    def boundary_half_width(self) -> float:
        """y of the boundary wall (m): the touch line plus the run-off."""
        return self.half_width + self.touch_runoff

    def scaled(self, **changes: object) -> FieldGeometry:
        """A copy with some attributes changed (validated again)."""
        return replace(self, **changes)  # type: ignore[arg-type]

    def camera_positions(self) -> list[tuple[float, float]]:
        """Ground positions under the cameras: one per equal strip along x."""
        n = self.cameras
        strip = self.length / n
        return [(-self.half_length + strip * (i + 0.5), 0.0) for i in range(n)]


FIELD_PRESETS: dict[str, FieldGeometry] = {
    "cmdragons2002": FieldGeometry(
        name="cmdragons2002",
        length=2.8,
        width=2.3,
        goal_width=0.60,
        goal_depth=0.18,
        defense_width=1.00,
        defense_depth=0.225,
        center_circle_radius=0.23,
        touch_runoff=0.0,
        goal_runoff=0.0,
        walls=True,
        robots_per_team=5,
        kick_max_speed=4.0,
        cameras=1,
        camera_height=3.0,
    ),
    "division_b": FieldGeometry(
        name="division_b",
        length=9.0,
        width=6.0,
        goal_width=1.0,
        goal_depth=0.18,
        defense_width=2.0,
        defense_depth=1.0,
        center_circle_radius=0.5,
        touch_runoff=0.3,
        goal_runoff=0.3,
        walls=False,
        robots_per_team=6,
        kick_max_speed=6.5,
        cameras=2,
        camera_height=4.0,
    ),
    "division_a": FieldGeometry(
        name="division_a",
        length=12.0,
        width=9.0,
        goal_width=1.8,
        goal_depth=0.18,
        defense_width=3.6,
        defense_depth=1.8,
        center_circle_radius=0.5,
        touch_runoff=0.3,
        goal_runoff=0.6,
        walls=False,
        robots_per_team=11,
        kick_max_speed=6.5,
        cameras=4,
        camera_height=4.5,
    ),
}


def get_field(field: str | FieldGeometry) -> FieldGeometry:
    """Return a field preset by name, or the geometry itself if one is given.

    Raises:
        ValueError: for an unknown preset name (the message lists the known ones).
    """
    if isinstance(field, FieldGeometry):
        return field
    if not isinstance(field, str):
        raise TypeError(f"field must be a preset name or a FieldGeometry, got {type(field).__name__}")
    try:
        return FIELD_PRESETS[field]
    except KeyError:
        known = ", ".join(sorted(FIELD_PRESETS))
        raise ValueError(f"unknown field preset {field!r}; expected one of: {known}") from None
