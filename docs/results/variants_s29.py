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


def _point_for(prefixes: tuple[str, ...]):
    """A team whose requests labelled with one of ``prefixes`` (the tactic's name: ``goalie``, ``block``, ...)
    are driven by the point controller straight at their target, every other as shipped."""
    import types

    class _Team(PlaybookTeam):
        def _make_controllers(self, seed):
            controllers = super()._make_controllers(seed)
            for c in controllers:
                c._by_point = types.MethodType(lambda self, request, *_: request.label.startswith(prefixes), c)
            return controllers

    return _Team


GoaliePoint = _point_for(("goalie",))
GoaliePoint.__doc__ = "The goalie's requests under the point controller."
DefendersPoint = _point_for(("goalie", "block", "mark", "defend"))
DefendersPoint.__doc__ = "The defensive tactics' requests (goalie, block, mark, defend_*) under the point controller."


class DriveLimited(PlaybookTeam):
    """Held commands ask for no more velocity change than the drive gets without slipping at the end
    (``PlaybookTeam(drive_limited=True)``)."""

    def __init__(self, context, **kwargs):
        kwargs.setdefault("drive_limited", True)
        super().__init__(context, **kwargs)


def _direct_for(prefixes: tuple[str, ...]):
    """A team whose requests labelled with one of ``prefixes`` go straight at their target under Go2Point (no
    ERRT, no velocity check: ``MotionRequest.direct``), every other as shipped."""
    from dataclasses import replace

    class _Controller:
        def __init__(self, inner) -> None:
            self._inner = inner

        def __getattr__(self, name):
            return getattr(self._inner, name)

        def __call__(self, world, robot_id, request):
            if request.label.startswith(prefixes) and not request.direct:
                request = replace(request, direct=True)
            return self._inner(world, robot_id, request)

    class _Team(PlaybookTeam):
        def _make_controllers(self, seed):
            return [_Controller(c) for c in super()._make_controllers(seed)]

    return _Team


DefendersDirect = _direct_for(("goalie", "block", "mark", "defend"))
DefendersDirect.__doc__ = "The defensive tactics' requests straight at their target under Go2Point."
MarkersDirect = _direct_for(("mark",))
MarkersDirect.__doc__ = "The mark tactic's requests straight at their target under Go2Point."
