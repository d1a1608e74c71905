"""The motion variant of the thirtieth session's pilot (docs/benchmarks.md), as run:
``ssl-soccer tournament --blue docs/results/variants_s30.py:NAME --yellow scripted ...``.
A scratch subclass of :class:`~playbook_agent.team.PlaybookTeam`, not part of the package.
"""

from __future__ import annotations

import types

from playbook_agent.tactics import controller as ctl
from playbook_agent.team import PlaybookTeam


def _non_ball_guarded(self, request, me):
    """Every request that does not play the ball, unless its straight line crosses a defense area it avoids."""
    return not ctl._plays_ball(request) and not self._crosses_forbidden_area(me, request)


class NonBallPointGuarded(PlaybookTeam):
    """The shipped team (defenders under the point controller) with every other non-ball request too — the
    positions, the screens, the supports — under the point controller, with the same area guard."""

    def _make_controllers(self, seed):
        controllers = super()._make_controllers(seed)
        for c in controllers:
            c._by_point = types.MethodType(_non_ball_guarded, c)
        return controllers
