"""The play executor (paper §3.1, SPEC §13): runs one play — assigns its roles to robots, sequences its steps
on the active player's results, watches its DONE conditions and timeout, and takes shots and clears that
present themselves.

* **Role assignment** in priority order, every frame: role 1 takes the field robot whose cost for role 1's
  current tactic (its estimated time) is lowest, role 2 the cheapest of the rest, and so on; the robot already
  in a role gets a bias of ``switch_bias_s`` (0.3 s). ``assignment="hungarian"`` instead minimises the sum of
  priority-weighted costs (scipy). Roles beyond the robots are dropped (lowest priority first); robots beyond
  the roles get ``extra`` tactics. With ``dynamic=False`` the play's ``FIXEDROLES`` order is used.
* **Sequencing**: the active player is the highest-priority role whose current tactic is a ball tactic. When
  its tactic succeeds every role moves one step on (a role without a tactic at the new step keeps its
  current one); when it fails, or is aborted, the play ends ``aborted``; after the last step it ends
  ``completed``.
* **Ends**: a DONE line that holds (its outcome), the timeout (no credit: ``timeout``).
* **Opportunism**: every frame, for each field robot not the active player, the time it needs to get behind
  the ball; when that is under ``opportunism_s`` (0.5 s) and the shot is open (offense; on our half, a clear),
  the robot shoots (clears) instead of its role's tactic, kept with a 0.2 s hysteresis.

The goalie is not part of the play: the caller runs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from playbook_agent.evaluation import shot_aim
from playbook_agent.plays.model import Play, Role
from playbook_agent.plays.predicates import GameState, PredicateState
from playbook_agent.skills import MotionRequest
from playbook_agent.tactics import Tactic, TacticContext, TacticStatus, make_tactic

__all__ = ["ExecutorConfig", "PlayExecutor", "PlayEnd"]

_OUTCOME = {"succeeded": "success", "failed": "failure", "success": "success", "failure": "failure",
            "completed": "completed", "aborted": "aborted"}  # fmt: skip


_PROBES: dict[str, Tactic] = {}
"""The shoot and clear tactics :meth:`PlayExecutor._opportunism` asks for costs (never ticked; their cost keeps no
state, so every executor can share them)."""


@dataclass(frozen=True)
class ExecutorConfig:
    """Parameters of the executor.

    Attributes:
        switch_bias_s: Cost bonus of the robot already in a role (s).
        assignment: ``"greedy"`` (the paper's priority order) or ``"hungarian"``.
        dynamic: Assign roles by cost every frame; False uses the play's FIXEDROLES order.
        opportunism_s: A robot that can be behind the ball within this time takes an open shot or a clear (s).
        opportunism_hold_s: Hysteresis of the opportunistic switch (s).
        open_shot_rad: Open angle a shot needs to count as one.
        done_hold_s: A DONE line must hold this long before it ends the play (0 ends it at once). Not in
            the paper: possession flickers for a few frames whenever robots of both teams are near the ball,
            and every flicker would otherwise end the play and restart every tactic (measured against the
            scripted team: a two-play book restarted its attack play 205 times in 8 minutes).
    """

    switch_bias_s: float = 0.3
    assignment: str = "greedy"
    dynamic: bool = True
    opportunism_s: float = 0.5
    opportunism_hold_s: float = 0.2
    open_shot_rad: float = math.radians(4.0)
    done_hold_s: float = 0.3

    def __post_init__(self) -> None:
        if self.assignment not in ("greedy", "hungarian"):
            raise ValueError(f"assignment must be 'greedy' or 'hungarian', got {self.assignment!r}")


@dataclass(frozen=True)
class PlayEnd:
    """How a play ended: ``outcome`` (success / failure / completed / aborted, or None for no credit) and why."""

    outcome: str | None
    reason: str
    time: float


@dataclass
class _RoleState:
    role: Role
    step: int = -1
    tactic: Tactic | None = None
    robot: int | None = None


@dataclass
class _Opportunist:
    robot: int
    tactic: Tactic
    since: float
    last_good: float
    kind: str


@dataclass
class PlayExecutor:
    """Runs one play (see the module docstring).

    Args:
        play: The play.
        field: The field in use (the play's lengths are scaled to it).
        config: Parameters.
    """

    play: Play
    field: Any
    config: ExecutorConfig = field(default_factory=ExecutorConfig)
    started: float | None = None
    step: int = 0
    ended: PlayEnd | None = None
    roles: list[_RoleState] = field(default_factory=list)
    extras: dict[int, Tactic] = field(default_factory=dict)
    opportunist: _Opportunist | None = None
    steps_taken: int = 0
    _active: _RoleState | None = None
    _done_since: tuple[str, float] | None = None

    def __post_init__(self) -> None:
        self.roles = [_RoleState(r) for r in self.play.roles]

    # ---------------------------------------------------------------------------------------------- helpers

    def _tactic_for(self, rs: _RoleState) -> Tactic:
        if rs.tactic is None or (rs.step != self.step and rs.role.changes_at(self.step)):
            rs.tactic = rs.role.call_at(self.step).instantiate(self.field)
            rs.step = self.step
        return rs.tactic

    def assignment(self) -> dict[int, int]:
        """Role number → robot id as of the last frame."""
        return {rs.role.number: rs.robot for rs in self.roles if rs.robot is not None}

    def active_role(self) -> _RoleState | None:
        """The highest-priority role whose current tactic is a ball tactic (the active player)."""
        for rs in self.roles:
            if rs.robot is None or rs.tactic is None or not rs.tactic.ball:
                continue
            if rs.tactic.status is TacticStatus.SUCCEEDED:
                continue  # done (a role whose sequence ended on a ball tactic keeps it, but is not active)
            return rs
        return None

    def _assign(self, ctx: TacticContext, live: list[_RoleState], robots: list[int]) -> None:
        cfg = self.config
        if not cfg.dynamic and self.play.fixed_roles:
            order = [r for r in self.play.fixed_roles]
            by_number = {rs.role.number: rs for rs in live}
            for robot, number in zip(robots, order):
                if number in by_number:
                    by_number[number].robot = robot
            return
        bias = cfg.switch_bias_s

        def cost(rs: _RoleState, tactic: Any, r: int) -> float:
            c = tactic.cost(ctx, r)
            if rs.robot == r:
                c -= bias
            return c if math.isfinite(c) else 1e6

        if cfg.assignment != "hungarian" or len(live) <= 1:
            # the paper's priority order: each role takes the cheapest robot still free (its costs for the
            # robots taken before it are never needed, so they are not computed)
            free = list(range(len(robots)))
            for rs in live:
                tactic = self._tactic_for(rs)
                row = [cost(rs, tactic, robots[k]) for k in free]
                best = min(range(len(free)), key=row.__getitem__)
                rs.robot = robots[free.pop(best)]
            return
        from scipy.optimize import linear_sum_assignment

        costs = np.array([[cost(rs, self._tactic_for(rs), r) for r in robots] for rs in live])
        weights = np.array([2.0 ** (len(live) - i) for i in range(len(live))])[:, None]
        rows, cols = linear_sum_assignment(costs * weights)
        for i, j in zip(rows, cols):
            live[i].robot = robots[j]

    def _opportunism(self, ctx: TacticContext, robots: list[int], active: int | None) -> int | None:
        """The robot taking an opportunistic shot or clear this frame, if any."""
        cfg = self.config
        now = ctx.time
        b = ctx.world.ball
        kind = "shoot" if b.x > -0.25 * ctx.field.half_length else "clear"
        best, best_t = None, math.inf
        probe = _PROBES.get(kind)
        if probe is None:  # a tactic whose cost is a pure function of the frame and the robot: one per kind
            probe = _PROBES[kind] = make_tactic(kind)
        for r in robots:
            if r == active:
                continue
            t = probe.cost(ctx, r)
            if t < best_t:
                best, best_t = r, t
        good = False
        if best is not None and best_t < cfg.opportunism_s:
            if kind == "clear":
                good = True
            else:
                aim = shot_aim(ctx.world, (b.x, b.y), ctx.field, exclude_ours=(best,))
                good = aim.width >= cfg.open_shot_rad
        op = self.opportunist
        if op is not None:
            if (best == op.robot and good) or now - op.last_good < cfg.opportunism_hold_s:
                if best == op.robot and good:
                    op.last_good = now
                if op.tactic.status in (TacticStatus.SUCCEEDED, TacticStatus.FAILED):
                    self.opportunist = None
                    return None
                return op.robot
            self.opportunist = None
        if good and best is not None:
            self.opportunist = _Opportunist(best, make_tactic(kind), now, now, kind)
            return best
        return None

    def _sequence(self, now: float) -> None:
        """Step on (or abort) on the result of the role that was active last frame."""
        active, self._active = self._active, None
        if active is None or active.tactic is None or self.ended is not None:
            return
        status = active.tactic.status
        if status is TacticStatus.SUCCEEDED:
            self.step += 1
            self.steps_taken += 1
            if self.step >= self.play.n_steps:
                self.ended = PlayEnd("completed", "last step done", now)
        elif status in (TacticStatus.FAILED, TacticStatus.ABORTED):
            self.ended = PlayEnd("aborted", f"{active.tactic.name} {status.value}", now)

    # ---------------------------------------------------------------------------------------------- frame

    def tick(
        self,
        ctx: TacticContext,
        robots: list[int],
        game: GameState | None = None,
        predicates: PredicateState | None = None,
    ) -> dict[int, MotionRequest]:
        """One frame: requests for the field robots ``robots`` (the goalie excluded). Sets :attr:`ended`."""
        now = ctx.time
        if self.started is None:
            self.started = now
        self._sequence(now)
        live = self.roles[: len(robots)]
        for rs in self.roles[len(robots) :]:
            rs.robot = None
        if live:
            self._assign(ctx, live, robots)
        assigned = {rs.robot for rs in live}
        ctx.roles = {rs.role.number: rs.robot for rs in live if rs.robot is not None}
        ctx.opponent_roles = self.play.opponent_roles
        requests: dict[int, MotionRequest] = {}
        active = self.active_role()
        opportunist = self._opportunism(ctx, robots, active.robot if active is not None else None)
        for rs in live:
            tactic = self._tactic_for(rs)
            if rs.robot == opportunist and self.opportunist is not None:
                requests[rs.robot] = self.opportunist.tactic.tick(ctx, rs.robot)
            else:
                requests[rs.robot] = tactic.tick(ctx, rs.robot)
        for r in robots:
            if r in assigned:
                continue
            extra = self.extras.get(r)
            if extra is None:
                extra = self.extras[r] = make_tactic("block", 0.6, 1.1, 0)
            requests[r] = extra.tick(ctx, r)
        self._active = active
        if self.ended is None:
            outcome = self.play.done_outcome(ctx, game, predicates)
            if outcome is None:
                self._done_since = None
            elif self._done_since is None or self._done_since[0] != outcome:
                self._done_since = (outcome, now)
            if outcome is not None and now - self._done_since[1] >= self.config.done_hold_s - 1e-9:
                self.ended = PlayEnd(_OUTCOME.get(outcome, outcome), "DONE", now)
            elif now - self.started > self.play.timeout:
                self.ended = PlayEnd(None, "timeout", now)
        return requests
