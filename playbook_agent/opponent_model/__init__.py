"""The opponent model (SPEC §15): histograms of the opponents collected online, and what is derived from them.

* :mod:`~playbook_agent.opponent_model.model` — :class:`OpponentModel` (``update(world)`` once per frame,
  save/load per opponent) and :func:`bench_update`;
* :mod:`~playbook_agent.opponent_model.estimates` — static positions, lanes, recurring paths, attack sides,
  speed and acceleration capabilities, robots sent to the ball, the role structure (goalie, circle defenders
  and their radii, ...), tactic targets and predicates;
* :mod:`~playbook_agent.opponent_model.histograms` — decay, the field grid, histogram quantiles.
"""

from playbook_agent.opponent_model.estimates import (
    AttackSides,
    BallEngagement,
    Capability,
    Lane,
    OpponentSummary,
    RecurringPath,
    RoleEstimate,
    RoleStructure,
    StaticPosition,
    attack_sides,
    busiest_lane_point,
    capabilities,
    lanes,
    most_occupied_cell,
    recurring_paths,
    robots_to_ball,
    role_structure,
    static_positions,
    summarize,
    team_capability,
)
from playbook_agent.opponent_model.histograms import DecayClock, FieldGrid, histogram_quantile
from playbook_agent.opponent_model.model import OpponentModel, OpponentModelConfig, bench_update

__all__ = [
    "OpponentModel",
    "OpponentModelConfig",
    "bench_update",
    "DecayClock",
    "FieldGrid",
    "histogram_quantile",
    "AttackSides",
    "BallEngagement",
    "Capability",
    "Lane",
    "OpponentSummary",
    "RecurringPath",
    "RoleEstimate",
    "RoleStructure",
    "StaticPosition",
    "attack_sides",
    "busiest_lane_point",
    "capabilities",
    "team_capability",
    "lanes",
    "most_occupied_cell",
    "recurring_paths",
    "robots_to_ball",
    "role_structure",
    "static_positions",
    "summarize",
]
