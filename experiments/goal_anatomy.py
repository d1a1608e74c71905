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

Goals alone do not say what a defender is worth — a blocker that deflects one shot in may have stopped ten —
so the recorder also follows every **shot**: a kick whose straight path crosses the other team's goal line
within the posts (plus 5 cm). Each shot records whether the defending goalie and whether a defending field
robot stood in its path when it was taken (and how far the goalie's centre was from the path,
``goalie_offset``), the first robot to touch it after the kick, and its ``outcome``:
``"goal"`` (with ``via``: ``clean``, or the first toucher — ``goalie``, ``field robot``, ``team-mate``, ``post or
wall`` — when the goal came within 1 s of that touch), ``"saved by goalie"``, ``"blocked by field robot"``,
``"played on by team-mate"`` (no goal within 1 s of the touch), or ``"off target"`` (it stopped, or bounced off
a post or a wall and no goal followed within 1 s, or 3 s passed). :func:`summarise_shots` counts them, with
the goals per shot by who stood in the path.
"""

from __future__ import annotations

import collections
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

from experiments.goal_replay import _team_view  # what a team says it is doing, as the replays draw it
from sslenv.field import FieldGeometry
from sslenv.types import Team

__all__ = ["GoalAnatomy", "Touch", "summarise", "summarise_shots", "CATEGORIES", "SHOT_OUTCOMES"]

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

SHOT_OUTCOMES = ("goal", "saved by goalie", "blocked by field robot", "played on by team-mate", "off target")
"""Every ``outcome`` a shot record can have."""

LONG_SHOT_M = 1.0
"""A scorer's kick from this far from the goal centre or farther is a long shot (m)."""

_BOUNCE_DV = 0.5  # a change of the ball's velocity in one step this large (m/s), with no contact, is a bounce
_MERGE_S = 0.15  # touches of one robot closer together than this are one touch (a push, a dribble)
_DEFLECT_S = 1.0  # a conceding touch this soon after a scorer's kick can be a deflection (s)
_DEFLECT_SPEED = 1.5  # ... if the ball came at it at least this fast (m/s)
_SHOT_MOUTH_MARGIN = 0.05  # a kick is a shot when its path crosses the goal line this close to the posts (m)
_SHOT_MIN_SPEED = 1.0  # ... and the ball leaves the kicker at least this fast (m/s)
_SHOT_SETTLE_S = 1.0  # a shot's outcome is its first touch's once this long has passed without a goal (s)
_SHOT_MAX_S = 3.0  # an untouched shot still out after this long is off target (s)
_KICKER_CONTACT_S = 0.1  # the kicker's own contact this soon after its kick is not a touch of the shot (s)
_SETTLED = {
    "goalie": "saved by goalie",
    "field robot": "blocked by field robot",
    "team-mate": "played on by team-mate",
    "post or wall": "off target",
}


@dataclass
class _Shot:
    time: float
    team: str
    shooter: int  # world row
    x: float  # where it was taken, in the defending team's frame (m)
    y: float
    speed: float
    distance: float
    goalie_in_path: bool
    field_in_path: bool
    sign: float  # the defending team's frame sign
    first: str | None = None  # "goalie", "field robot" or "team-mate": the first robot to touch it
    first_time: float | None = None
    goalie_offset: float | None = None  # the goalie's centre from the path's line (m; None: behind the ball)

    def record(self, outcome: str, via: str | None = None) -> dict[str, Any]:
        return {
            "time": round(self.time, 3),
            "team": self.team,
            "distance": round(self.distance, 3),
            "speed": round(self.speed, 3),
            "x": round(self.x, 3),
            "y": round(self.y, 3),
            "goalie_in_path": self.goalie_in_path,
            "field_in_path": self.field_in_path,
            "goalie_offset": None if self.goalie_offset is None else round(self.goalie_offset, 3),
            "first_touch": self.first,
            "outcome": outcome,
            "via": via,
        }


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
        self.shots: list[dict[str, Any]] = []
        self._shot: _Shot | None = None

    # ---------------------------------------------------------------------------------------------- input
    def record(self, time: float, world: Any, teams: dict[Team, Any], signs: dict[Team, float] | None = None) -> None:
        """Keep one step: the world's true ball and robots, its contacts and kicks, and — on a step with a
        contact — what the teams say their robots are doing. With ``signs`` (each team's frame sign, +1: it
        defends −x) the shots are followed too."""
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
                team_labels, play = _team_view(policy, 1.0, 0 if team is Team.BLUE else self.n_blue)
                labels.update((index, label) for index, (label, _) in team_labels.items())
                if play is not None:
                    plays[team.value] = str(play)
        previous = self._history[-1].touching if self._history else ()
        step = _Step(float(time), ball, robots, touching, kicker, labels, plays)
        self._history.append(step)
        while self._history and self._history[0].time < time - self.seconds:
            self._history.popleft()
        if signs is not None:
            self._follow_shot(step, previous, signs)

    # ---------------------------------------------------------------------------------------------- shots
    def _follow_shot(self, step: _Step, previous: tuple[int, ...], signs: dict[Team, float]) -> None:
        shot = self._shot
        if shot is not None:
            new = [i for i in step.touching if i not in previous]
            if step.kicker >= 0 and step.kicker not in new:
                new.append(step.kicker)
            before = self._history[-2] if len(self._history) >= 2 else None
            if not new and before is not None:
                prev_ball = before.ball
                if math.hypot(step.ball[2] - prev_ball[2], step.ball[3] - prev_ball[3]) > _BOUNCE_DV:
                    bouncer = self._bouncer(step, prev_ball, step.time - before.time)
                    if bouncer >= 0:
                        new.append(bouncer)
                    elif shot.first is None:  # off a post or a wall: a goal may still follow
                        shot.first, shot.first_time = "post or wall", step.time
            new = [i for i in new if not (i == shot.shooter and step.time - shot.time <= _KICKER_CONTACT_S)]
            if shot.first in (None, "post or wall") and new:
                toucher = new[0]
                team, _ = self._team_of(toucher)
                if team == shot.team:
                    shot.first = "team-mate"
                else:
                    keeper = _conceder_goalie(step, team, shot.sign, self.field, self.n_blue)
                    shot.first = "goalie" if keeper == toucher else "field robot"
                shot.first_time = step.time
            if shot.first is not None:
                if step.time - shot.first_time > _SHOT_SETTLE_S:  # type: ignore[operator]
                    self._end_shot(shot.record(_SETTLED[shot.first]))
            else:
                vx = shot.sign * step.ball[2]
                speed = math.hypot(step.ball[2], step.ball[3])
                if vx > -0.2 or speed < 0.3 or step.time - shot.time > _SHOT_MAX_S:
                    self._end_shot(shot.record("off target"))
        if step.kicker >= 0:
            if self._shot is not None:  # a kick by anyone settles the shot before it (it was its first touch)
                self._end_shot(self._shot.record(_SETTLED.get(self._shot.first or "", "off target")))
            self._shot = self._new_shot(step, signs)

    def _end_shot(self, record: dict[str, Any]) -> None:
        self.shots.append(record)
        self._shot = None

    def _new_shot(self, step: _Step, signs: dict[Team, float]) -> _Shot | None:
        """The kick of ``step`` as a shot, or None when its path misses the other team's goal mouth."""
        team, _ = self._team_of(step.kicker)
        defender = Team.YELLOW if team == "blue" else Team.BLUE
        sign = float(signs[defender])
        _, _, vx, vy = (sign * v for v in step.ball)
        # where it was kicked from: the ball before the kick (the kick step's ball has already moved)
        origin = self._history[-2].ball if len(self._history) >= 2 else step.ball
        x, y = sign * origin[0], sign * origin[1]
        speed = math.hypot(vx, vy)
        f = self.field
        gx = -f.half_length
        if vx >= -1e-6 or speed < _SHOT_MIN_SPEED:
            return None
        cross = y + vy * (gx - x) / vx
        if abs(cross) > f.goal_width / 2 + _SHOT_MOUTH_MARGIN:
            return None
        keeper = _conceder_goalie(step, defender.value, sign, f, self.n_blue)
        rows = range(0, self.n_blue) if defender is Team.BLUE else range(self.n_blue, len(step.robots))
        goalie_in, field_in = False, False
        goalie_offset = None
        for i in rows:
            px, py = sign * step.robots[i][0], sign * step.robots[i][1]
            if px > x:
                continue  # behind the ball
            # distance of the robot's centre from the path's line (the path runs from the ball to the goal line)
            off = abs((px - x) * vy - (py - y) * vx) / speed
            if i == keeper:
                goalie_offset = off
            if off < self.reach and px >= gx - 0.1:
                if i == keeper:
                    goalie_in = True
                else:
                    field_in = True
        return _Shot(
            step.time,
            team,
            step.kicker,
            x,
            y,
            speed,
            math.hypot(x - gx, y),
            goalie_in,
            field_in,
            sign,
            goalie_offset=goalie_offset,
        )

    def _bouncer(self, step: _Step, prev_ball: tuple[float, float, float, float], dt: float) -> int:
        """The robot a ball whose velocity jumped with no contact flag bounced off (a fast ball can hit and
        leave a robot between two control steps ``dt`` apart): the robot nearest the way the ball was going
        over the step, if that came within a robot's reach of it; else -1 (a wall, a goal, a post)."""
        ax, ay = prev_ball[0], prev_ball[1]
        cx, cy = ax + prev_ball[2] * dt, ay + prev_ball[3] * dt
        best, best_d = -1, self.reach + 0.01
        for i, (px, py) in enumerate(step.robots):
            d = _segment_distance(px, py, ax, ay, cx, cy)
            if d < best_d:
                best, best_d = i, d
        return best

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
        shot = self._shot
        if shot is not None:
            if shot.team == scorer:
                self._end_shot(shot.record("goal", shot.first or "clean"))
            else:  # an own goal after the other team's shot: the shot itself ended at its first touch
                self._end_shot(shot.record("played on by team-mate" if shot.first == "team-mate" else "off target"))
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
        prev_time = 0.0
        for step in self._history:
            x, y, vx, vy = step.ball
            speed = math.hypot(vx, vy)
            new: list[tuple[int, bool]] = []
            if step.kicker >= 0:
                new.append((step.kicker, True))
            new.extend((i, False) for i in step.touching if i not in previous and i != step.kicker)
            if not new and prev_ball is not None and math.hypot(vx - prev_ball[2], vy - prev_ball[3]) > _BOUNCE_DV:
                new.append((self._bouncer(step, prev_ball, step.time - prev_time), False))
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
            prev_time = step.time
        return out


def _segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from point p to the segment a–b."""
    dx, dy = bx - ax, by - ay
    n2 = dx * dx + dy * dy
    u = 0.0 if n2 < 1e-18 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / n2))
    return math.hypot(px - (ax + u * dx), py - (ay + u * dy))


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


def summarise_shots(shots: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Counts of shot records: by outcome (every one of :data:`SHOT_OUTCOMES`), goals by ``via``, and shots and
    goals by who stood in the path when the shot was taken (``goalie``, ``field robot``, ``both``, ``neither``)."""
    rows = list(shots)
    by_outcome = {o: 0 for o in SHOT_OUTCOMES}
    via: dict[str, int] = {}
    by_path: dict[str, dict[str, int]] = {
        k: {"shots": 0, "goals": 0} for k in ("goalie", "field robot", "both", "neither")
    }
    for r in rows:
        by_outcome[r["outcome"]] = by_outcome.get(r["outcome"], 0) + 1
        g, f = r["goalie_in_path"], r["field_in_path"]
        key = "both" if g and f else "goalie" if g else "field robot" if f else "neither"
        by_path[key]["shots"] += 1
        if r["outcome"] == "goal":
            by_path[key]["goals"] += 1
            via[r["via"] or "clean"] = via.get(r["via"] or "clean", 0) + 1
    return {"shots": len(rows), "by_outcome": by_outcome, "goals_via": via, "by_path": by_path}
