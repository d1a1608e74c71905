"""The PettingZoo soccer environment: env card, observation layout and decoder."""

from sslenv.soccer.env import SHAPING_TERMS, SSLSoccerEnv, agent_name, parse_agent
from sslenv.soccer.observation import DecodedObservation, ObjectView, ObservationLayout, TeamCommand

__all__ = [
    "SSLSoccerEnv",
    "SHAPING_TERMS",
    "agent_name",
    "parse_agent",
    "DecodedObservation",
    "ObjectView",
    "ObservationLayout",
    "TeamCommand",
]
