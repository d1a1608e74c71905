"""The motion variants of the twenty-ninth session's pilots (docs/benchmarks.md), as run:
``ssl-soccer tournament --blue docs/results/variants_s29.py:NAME --yellow scripted ...``.

Scratch subclasses of :class:`~playbook_agent.team.PlaybookTeam`, not part of the package: each sets the
motion options of the shipped team (ERRT, the velocity check, everything else as shipped).
"""

from __future__ import annotations

from playbook_agent.team import PlaybookTeam


class Approach3(PlaybookTeam):
    """Go2Point's proportional final approach at gain 3 /s (``PlaybookTeam(approach_gain=3.0)``)."""

    def __init__(self, context, **kwargs):
        kwargs.setdefault("approach_gain", 3.0)
        super().__init__(context, **kwargs)


class Approach3Fast(PlaybookTeam):
    """The proportional final approach and the time-optimal turn together."""

    def __init__(self, context, **kwargs):
        kwargs.setdefault("approach_gain", 3.0)
        kwargs.setdefault("turn", "fastest")
        super().__init__(context, **kwargs)
