"""Goal anatomy: how each goal of a match came about, from the simulator's true state, in numbers.

Where :mod:`experiments.goal_replay` draws the seconds before a goal, this module classifies them, so that
tens of games can be read at once (``ssl-soccer tournament ... --anatomy``, ``ssl-soccer match ... --anatomy``
or ``play_match(goal_anatomy=True)``). For every goal it keeps the chain of touches in the last seconds — which
robot touched the ball (the physics world's contact flags and kicks; a change of the ball's velocity with no
robot in contact is a bounce off a wall or a goal), with the touching team's request label and play when the
team exposes them (:class:`~playbook_agent.PlaybookTeam` does) — and derives:

* ``category``: ``"shot"`` (the scorer's kick went in untouched: ``long`` from 1 m or more from the goal centre,
  else ``close``), ``"push"`` (the scorer's last touch was not a kick: dribbled or pushed in), ``"deflection"``
  (the conceding team touched last, within 1 s of a scorer's kick that was moving fast at it), ``"own touch"``
  (the conceding team touched last otherwise: a scramble, a clear gone wrong) — these two split by whether the
  conceding goalie (its robot nearest its goal centre) or a field robot touched — and ``"no touch"`` (nobody
  touched the ball in the window, e.g. a ball rolling in from a restart);
* ``goalie_in_path``: whether the conceding goalie (its robot nearest its goal centre) stood in the straight
  path of the scorer's last kick when it was taken — a shot the goalie had covered;
* the last touch's robot, label, play and distance from the goal, and the scorer's last kick's distance, speed
  and time before the goal.

Positions are in the conceding team's frame (its goal at ``x = -half_length``). :func:`summarise` counts goals
by category, by the conceding team's play and by the label of its robot that touched last.
"""

from __future__ import annotations

import collections
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

from sslenv.field import FieldGeometry
from sslenv.types import Team

__all__ = ["GoalAnatomy", "Touch", "summarise", "CATEGORIES"]

CATEGORIES = (
    "shot (long)",
    "shot (close)",
    "push",
    "deflection (goalie)",
    "deflection (field robot)",
    "own touch (goalie)",
    "own touch (field robot)",
    "no touch",
)
"""Every ``category`` a goal record can have, in the order :func:`summarise` lists them."""

LONG_SHOT_M = 1.0
"""A scorer's kick from this far from the goal centre or farther is a long shot (m)."""

_BOUNCE_DV = 0.5  # a change of the ball's velocity in one step this large (m/s), with no contact, is a bounce
_MERGE_S = 0.15  # touches of one robot closer together than this are one touch (a push, a dribble)
_DEFLECT_S = 1.0  # a conceding touch this soon after a scorer's kick can be a deflection (s)
_DEFLECT_SPEED = 1.5  # ... if the ball came at it at least this fast (m/s)


@dataclass(frozen=True)
class Touch:
    """One touch of the ball.

    Attributes:
        time: Match time (s).
        team: ``"blue"``, ``"yellow"``, or ``""`` for a bounce off a wall or a goal.
        robot_id: The robot's id in its team (-1 for a bounce).
        kick: True when the robot kicked.
        label: The touching team's request label for that robot ("" when the team exposes none).
        play: The play the touching team ran ("" when it exposes none).
        x: Ball x where it was touched, in the conceding team's frame (m).
        y: Ball y, likewise (m).
        speed: Ball speed after the touch (m/s).
    """

    time: float
    team: str
    robot_id: int
    kick: bool
    label: str
    play: str
    x: float
    y: float
    speed: float


@dataclass
class _Step:
    time: float
    ball: tuple[float, float, float, float]
    robots: list[tuple[float, float]]
    touching: tuple[int, ...]
    kicker: int
    labels: dict[int, str]
    plays: dict[str, str]


class GoalAnatomy:
    """Keeps the last ``seconds`` of a match and classifies each goal (module docstring).

    Args:
        field: The field played on.
        n_blue: Blue robots (the first rows of the world's robot array).
        seconds: How far back a goal's chain of touches reaches (s, > 0).
        reach: A robot's radius plus the ball's (m): a goalie whose centre is this close to a kicked ball's
            path stands in it.

    Raises:
        ValueError: for a non-positive ``seconds`` or ``reach``, or a negative ``n_blue``.
    """

    def __init__(self, field: FieldGeometry, n_blue: int, seconds: float = 3.0, reach: float = 0.09 + 0.0215) -> None:
        if not (isinstance(seconds, (int, float)) and seconds > 0 and math.isfinite(seconds)):
            raise ValueError(f"seconds must be a finite number > 0, got {seconds!r}")
        if not (isinstance(reach, (int, float)) and reach > 0 and math.isfinite(reach)):
            raise ValueError(f"reach must be a finite number > 0 (m), got {reach!r}")
        self.reach = float(reach)
        if isinstance(n_blue, bool) or not isinstance(n_blue, int) or n_blue < 0:
            raise ValueError(f"n_blue must be an int >= 0, got {n_blue!r}")
        self.field = field
        self.n_blue = n_blue
        self.seconds = float(seconds)
        self._history: collections.deque[_Step] = collections.deque()
        self._kicks = 0
        self.goals: list[dict[str, Any]] = []

    # ---------------------------------------------------------------------------------------------- input
    def record(self, time: float, world: Any, teams: dict[Team, Any]) -> None:
        """Keep one step: the world's true ball and robots, its contacts and kicks, and — on a step with a
        contact — what the teams say their robots are doing."""
        kicks = int(getattr(world, "kicks", 0))
        kicker = int(getattr(world, "kicker", -1)) if kicks > self._kicks else -1
        self._kicks = kicks
        touching_flags = getattr(world, "touching", None)
        touching = () if touching_flags is None else tuple(int(i) for i in touching_flags.nonzero()[0])
        b = world.ball
        ball = (float(b[0]), float(b[1]), float(b[2]), float(b[3]))
        robots = [(float(r[0]), float(r[1])) for r in world.robots[:, 0:2].tolist()]
        labels: dict[int, str] = {}
        plays: dict[str, str] = {}
        if touching or kicker >= 0 or self._velocity_jump(ball):
            for team, policy in teams.items():
                offset = 0 if team is Team.BLUE else self.n_blue
                requests = getattr(policy, "requests", None)
                if isinstance(requests, dict):
                    for rid, request in requests.items():
                        labels[offset + int(rid)] = str(getattr(request, "label", "") or "")
                play = getattr(getattr(getattr(policy, "executor", None), "play", None), "name", None)
                if play is not None:
                    plays[team.value] = str(play)
        self._history.append(_Step(float(time), ball, robots, touching, kicker, labels, plays))
        while self._history and self._history[0].time < time - self.seconds:
            self._history.popleft()

    def _velocity_jump(self, ball: tuple[float, float, float, float]) -> bool:
        if not self._history:
            return False
        prev = self._history[-1].ball
        return math.hypot(ball[2] - prev[2], ball[3] - prev[3]) > _BOUNCE_DV

    def goal(self, scorer: str, conceder_sign: float) -> dict[str, Any]:
        """Classify the goal just scored by ``scorer`` (``"blue"`` or ``"yellow"``); ``conceder_sign`` is the
        conceding team's frame sign (+1: it defends −x). Returns the record (also kept in :attr:`goals`)."""
        if scorer not in ("blue", "yellow"):
            raise ValueError(f"scorer must be 'blue' or 'yellow', got {scorer!r}")
        if conceder_sign not in (1.0, -1.0):
            raise ValueError(f"conceder_sign must be +1.0 or -1.0, got {conceder_sign!r}")
        conceder = "yellow" if scorer == "blue" else "blue"
        touches = self._touches(conceder_sign)
        record = _classify(touches, self._history, scorer, conceder, conceder_sign, self.field, self.n_blue, self.reach)
        self.goals.append(record)
        return record

    # ---------------------------------------------------------------------------------------------- touches
    def _team_of(self, index: int) -> tuple[str, int]:
        return ("blue", index) if index < self.n_blue else ("yellow", index - self.n_blue)

    def _touches(self, sign: float) -> list[Touch]:
        """The touches in the window, oldest first, a robot's repeated contacts merged into one."""
        out: list[Touch] = []
        previous: tuple[int, ...] = ()
        prev_ball = None
        for step in self._history:
            x, y, vx, vy = step.ball
            speed = math.hypot(vx, vy)
            new: list[tuple[int, bool]] = []
            if step.kicker >= 0:
                new.append((step.kicker, True))
            new.extend((i, False) for i in step.touching if i not in previous and i != step.kicker)
            if not new and prev_ball is not None and math.hypot(vx - prev_ball[2], vy - prev_ball[3]) > _BOUNCE_DV:
                new.append((-1, False))
            bx, by = (prev_ball[0], prev_ball[1]) if prev_ball is not None else (x, y)
            for index, kick in new:
                if index < 0:
                    team, rid, label, play = "", -1, "", ""
                else:
                    team, rid = self._team_of(index)
                    label, play = step.labels.get(index, ""), step.plays.get(team, "")
                touch = Touch(step.time, team, rid, kick, label, play, sign * bx, sign * by, speed)
                last = out[-1] if out else None
                if (
                    last is not None
                    and index >= 0
                    and (last.team, last.robot_id) == (team, rid)
                    and touch.time - last.time < _MERGE_S
                ):
                    # one push or dribble: keep its start; a kick ending it is the touch that counts
                    out[-1] = (
                        touch
                        if kick
                        else Touch(last.time, team, rid, last.kick, last.label, last.play, last.x, last.y, speed)
                    )
                else:
                    out.append(touch)
            previous = step.touching
            prev_ball = step.ball
        return out


def _classify(
    touches: list[Touch],
    history: Iterable[_Step],
    scorer: str,
    conceder: str,
    sign: float,
    field: FieldGeometry,
    n_blue: int,
    reach: float,
) -> dict[str, Any]:
    steps = list(history)
    end = steps[-1].time if steps else 0.0
    gx = -field.half_length

    def from_goal(t: Touch) -> float:
        return math.hypot(t.x - gx, t.y)

    robot_touches = [t for t in touches if t.team]
    last = robot_touches[-1] if robot_touches else None
    scorer_kicks = [t for t in robot_touches if t.team == scorer and t.kick]
    kick = scorer_kicks[-1] if scorer_kicks else None
    in_path = None
    if kick is not None:
        in_path = _goalie_in_path(kick, steps, conceder, sign, field, n_blue, reach)
    if last is None:
        category = "no touch"
    elif last.team == scorer:
        if last.kick:
            category = "shot (long)" if from_goal(last) >= LONG_SHOT_M else "shot (close)"
        else:
            category = "push"
    else:
        deflected = (
            kick is not None
            and touches.index(last) > touches.index(kick)
            and last.time - kick.time <= _DEFLECT_S
            and kick.speed >= _DEFLECT_SPEED
        )
        who = "goalie" if _is_goalie(last, steps, sign, field, n_blue) else "field robot"
        category = f"{'deflection' if deflected else 'own touch'} ({who})"
    return {
        "time": round(end, 3),
        "scorer": scorer,
        "category": category,
        "conceder_play": _last_play(steps, conceder),
        "last_touch": None if last is None else _touch_dict(last),
        "last_touch_distance": None if last is None else round(from_goal(last), 3),
        "scorer_kick": None
        if kick is None
        else {
            **_touch_dict(kick),
            "distance": round(from_goal(kick), 3),
            "before_goal_s": round(end - kick.time, 3),
            "goalie_in_path": in_path,
        },
        "goalie_in_path": in_path,
        "chain": [_touch_dict(t) for t in touches[-6:]],
    }


def _last_play(steps: list[_Step], team: str) -> str:
    for step in reversed(steps):
        if team in step.plays:
            return step.plays[team]
    return ""


def _touch_dict(t: Touch) -> dict[str, Any]:
    d = asdict(t)
    for k in ("time", "x", "y", "speed"):
        d[k] = round(d[k], 3)
    return d


def _conceder_goalie(step: _Step, conceder: str, sign: float, field: FieldGeometry, n_blue: int) -> int | None:
    """Index (world row) of the conceding team's robot nearest its goal centre at ``step``."""
    idx = range(0, n_blue) if conceder == "blue" else range(n_blue, len(step.robots))
    if not idx:
        return None
    gx = -field.half_length
    return min(idx, key=lambda i: math.hypot(sign * step.robots[i][0] - gx, sign * step.robots[i][1]))


def _is_goalie(touch: Touch, steps: list[_Step], sign: float, field: FieldGeometry, n_blue: int) -> bool:
    step = next((s for s in steps if s.time >= touch.time), None)
    if step is None:
        return False
    keeper = _conceder_goalie(step, touch.team, sign, field, n_blue)
    index = touch.robot_id if touch.team == "blue" else n_blue + touch.robot_id
    return keeper == index


def _goalie_in_path(
    kick: Touch, steps: list[_Step], conceder: str, sign: float, field: FieldGeometry, n_blue: int, reach: float
) -> bool | None:
    """Did the conceding team's robot nearest its goal centre stand in the kicked ball's straight path?"""
    step = next((s for s in steps if s.time >= kick.time), None)
    if step is None:
        return None
    keeper = _conceder_goalie(step, conceder, sign, field, n_blue)
    if keeper is None:
        return None
    goalie = (sign * step.robots[keeper][0], sign * step.robots[keeper][1])
    x, y, vx, vy = step.ball
    x, y, vx, vy = sign * x, sign * y, sign * vx, sign * vy
    if vx >= -1e-6 or goalie[0] > x:
        return False  # not moving toward the goal, or the goalie is behind the ball
    cross = y + vy * (goalie[0] - x) / vx
    return abs(cross - goalie[1]) < reach


def summarise(goals: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Counts of goal records: by category (every one of :data:`CATEGORIES`), by the conceding team's play,
    by the label of its robot that touched last (goals it touched last), and shots the goalie had covered."""
    rows = list(goals)
    by_category = {c: 0 for c in CATEGORIES}
    by_play: dict[str, int] = {}
    by_label: dict[str, int] = {}
    covered = 0
    for g in rows:
        by_category[g["category"]] = by_category.get(g["category"], 0) + 1
        play = g.get("conceder_play") or "?"
        by_play[play] = by_play.get(play, 0) + 1
        last = g.get("last_touch")
        if last is not None and last["team"] != g["scorer"]:
            label = (last.get("label") or "?").split(" (")[0]
            by_label[label] = by_label.get(label, 0) + 1
        if g.get("goalie_in_path"):
            covered += 1
    order = sorted(by_play.items(), key=lambda kv: -kv[1])
    return {
        "goals": len(rows),
        "by_category": by_category,
        "goalie_in_path": covered,
        "by_conceder_play": dict(order),
        "by_own_last_touch_label": dict(sorted(by_label.items(), key=lambda kv: -kv[1])),
    }
