"""The variant of the thirty-first session's pilot (docs/benchmarks.md), as run:
``ssl-soccer tournament --blue docs/results/variants_s31.py:NAME --yellow scripted ...``.
A scratch subclass of :class:`~playbook_agent.team.PlaybookTeam`, not part of the package.
"""

from __future__ import annotations

import types

from playbook_agent.tactics.controller import RobotController
from playbook_agent.team import PlaybookTeam


def _point_but_not_direct(self, request, me):
    """The shipped rule, except a direct defence request — the goalie's and a blocker's answer to a shot (the
    ball's path), the goalie sealing its post or sweeping a line ball — goes straight under Go2Point, with its
    time-optimal move, as before the thirtieth session, not under the point controller's soft arrival."""
    if request.defends and request.direct:
        return False
    return RobotController._by_point(self, request, me)


class DirectShots(PlaybookTeam):
    """The shipped team (defenders under the point controller) with the defenders' shot answers under Go2Point."""

    def _make_controllers(self, seed):
        controllers = super()._make_controllers(seed)
        for c in controllers:
            c._by_point = types.MethodType(_point_but_not_direct, c)
        return controllers
