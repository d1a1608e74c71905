"""sslenv — the simulated small-size league world (field, physics, vision, referee) as PettingZoo and
Gymnasium environments.

Importing the package registers ``sslenv/SSLSoccer-v0`` with PettingZoo (``"parallel"`` and ``"aec"``)
and ``sslenv/SingleTeam-v0`` with Gymnasium.
"""

from __future__ import annotations

import gymnasium
import pettingzoo

from sslenv.config import REALISM_PRESETS, PhysicsConfig, RealismConfig, RefereeConfig, get_realism
from sslenv.field import FIELD_PRESETS, FieldGeometry, get_field
from sslenv.robots import RobotSpec, diffbot, omnibot
from sslenv.types import RefereeCommand, RefereeState, Stage, Team

__version__ = "0.1.0"

__all__ = [
    "FIELD_PRESETS",
    "REALISM_PRESETS",
    "FieldGeometry",
    "PhysicsConfig",
    "RealismConfig",
    "RefereeCommand",
    "RefereeConfig",
    "RefereeState",
    "RobotSpec",
    "Stage",
    "Team",
    "diffbot",
    "get_field",
    "get_realism",
    "omnibot",
]

pettingzoo.register("parallel", "sslenv/SSLSoccer-v0", entry_point="sslenv.ssl_soccer_v0:parallel_env")
pettingzoo.register("aec", "sslenv/SSLSoccer-v0", entry_point="sslenv.ssl_soccer_v0:env")
if "sslenv/SingleTeam-v0" not in gymnasium.registry:
    gymnasium.register("sslenv/SingleTeam-v0", entry_point="sslenv.wrappers.single_team:SingleTeamEnv")
