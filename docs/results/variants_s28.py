"""The motion variants of the twenty-eighth session's pilots (docs/benchmarks.md), as run:
``ssl-soccer tournament --blue docs/results/variants_s28.py:NAME --yellow scripted ...``.

Scratch subclasses of :class:`~playbook_agent.team.PlaybookTeam`, not part of the package: each changes how its
robots' motion requests are driven, nothing else. "Non-ball" requests are those that do not play the ball (no
kick, no dribbler, keeping out of the ball's circle: ``playbook_agent.tactics.controller._plays_ball``).
"""

from __future__ import annotations

import types
from dataclasses import replace

from playbook_agent.tactics import controller as ctl
from playbook_agent.team import PlaybookTeam
from sslenv.policies.control import go_to
from sslenv.soccer.observation import ObjectView


class NonBallPoint(PlaybookTeam):
    """Every non-ball request under the point controller (the complement of ``playbook-ballpoint``)."""

    def _make_controllers(self, seed):
        controllers = super()._make_controllers(seed)
        for c in controllers:
            c._by_point = types.MethodType(lambda self, request, *_: not ctl._plays_ball(request), c)
        return controllers


class _Wrapped:
    """A robot controller whose non-ball requests (or all, with ``every``) are driven straight at their target,
    the translation and the turning each by Go2Point or by the point controller."""

    def __init__(self, inner, every: bool, trans: str, rot: str) -> None:
        self._inner, self._every, self._trans, self._rot = inner, every, trans, rot

    def __getattr__(self, name):
        return getattr(self._inner, name)

    def __call__(self, world, robot_id, request):
        inner = self._inner
        if not self._every and ctl._plays_ball(request):
            return inner(world, robot_id, request)
        out = inner(world, robot_id, request if request.direct else replace(request, direct=True))
        if self._trans == "go2point" and self._rot == "go2point":
            return out
        me, spec, t = world.our_robot(robot_id), inner.spec, request.target
        ego = ObjectView(me.x, me.y, me.theta, me.vx, me.vy, me.omega, True, 0.0)
        fx, fy, fw = go_to(ego, spec, (t.x, t.y), t.theta, speed_limit=request.max_speed)
        m = out.motion
        vx, vy = (m.vx, m.vy) if self._trans == "go2point" else (float(fx) * spec.max_speed, float(fy) * spec.max_speed)
        w = m.omega if self._rot == "go2point" else float(fw) * spec.peak_angular_speed
        wheels = tuple(float(x) for x in spec.wheel_speeds(vx, vy, w))
        return inner._output(replace(m, vx=vx, vy=vy, omega=w, wheel_speeds=wheels), request, out.waypoint_final)


class AllDirect(PlaybookTeam):
    """Every request straight at its target under Go2Point (no ERRT, no velocity check)."""

    def _make_controllers(self, seed):
        return [_Wrapped(c, True, "go2point", "go2point") for c in super()._make_controllers(seed)]


class NonBallDirect(PlaybookTeam):
    """Non-ball requests straight at their target under Go2Point."""

    def _make_controllers(self, seed):
        return [_Wrapped(c, False, "go2point", "go2point") for c in super()._make_controllers(seed)]


class NonBallDirectTurn(PlaybookTeam):
    """Non-ball requests straight: Go2Point's translation, the point controller's turning."""

    def _make_controllers(self, seed):
        return [_Wrapped(c, False, "go2point", "point") for c in super()._make_controllers(seed)]


class NonBallPointGoRot(PlaybookTeam):
    """Non-ball requests straight: the point controller's translation, Go2Point's turning."""

    def _make_controllers(self, seed):
        return [_Wrapped(c, False, "point", "go2point") for c in super()._make_controllers(seed)]


class FastTurn(PlaybookTeam):
    """The shipped team with Go2Point's time-optimal turns (``PlaybookTeam(turn="fastest")``)."""

    def __init__(self, context, **kwargs):
        kwargs.setdefault("turn", "fastest")
        super().__init__(context, **kwargs)
