"""Imports every tactic module, so that each registers its tactics."""

from __future__ import annotations

import playbook_agent.tactics.ball  # noqa: F401
import playbook_agent.tactics.defense  # noqa: F401
import playbook_agent.tactics.modelled  # noqa: F401
import playbook_agent.tactics.positioning  # noqa: F401
