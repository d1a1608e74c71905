"""Imports every tactic module, so that each registers its tactics."""

from __future__ import annotations

import playbook_agent.tactics.ball  # noqa: F401
