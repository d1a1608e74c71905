"""Defensive tactics (paper table 2, SPEC §11): defend point, defend line, defend lane, block, mark, screen and
the goalie.

All geometry is in the team frame (our goal centre ``G = (−half_length, 0)``, their goal at +x), metres and
radians. ``B`` is the ball (the world model's, predicted through the latency), ``r`` the robot radius.

* ``defend_point c dmin dmax`` — on the ray from ``c`` toward ``B``, at distance
  ``clamp(|B − c| − stand_off, dmin, dmax)`` from ``c`` (``stand_off`` = 0.14 m: the robot never stands on
  the ball), facing the ball. Defaults: ``c`` = G, 0.45, 0.7 m.
* ``defend_line c1 c2 dmin dmax`` — ``P`` = the point of segment ``c1–c2`` nearest the ball; the robot stands
  on the segment ``P → B`` at distance ``clamp(|B − P| − stand_off, dmin, dmax)`` from ``P`` (when the ball
  is on the segment: along the segment's normal that points away from our goal). Defaults: the segment
  ``x = −half_length + 0.5``, ``|y| <= defense_width / 2``; 0, 0.3 m.
* ``defend_lane c1 c2`` — on the segment ``c1–c2``: where the ball's line to our goal centre (segment
  ``B → G``) crosses it, and when it does not cross, the segment's point nearest the ball. Default: the
  segment ``x = −half_length + 0.55``, ``|y| <= defense_width / 2 + 0.1``.
* ``block dmin dmax side`` — on the line from the ball to an aim point ``M`` on our goal mouth, where that
  line is at distance ``d = clamp(|B − G| − 0.25, dmin, dmax)`` from ``G`` (its first crossing of that circle
  from the ball). ``M`` comes from the open-angle sweep of our goal mouth from the ball
  (:func:`~playbook_agent.evaluation.our_goal_threat`'s intervals) with our other robots blocking — so with a
  goalie present the blocker covers what the goalie leaves open — and the opponents left out (they do not
  block their own shots): ``side = 0`` aims at the centre of the widest open interval; ``side = 1`` covers
  the open interval nearest the post on the ball's side (``y`` sign of the ball, kept until the ball is
  5 cm across), from that interval's post end inward by the robot's own blocking cone (centred when the
  interval is narrower), ``side = −1`` the same at the far post. When the ball is shot at the mouth
  (faster than 0.5 m/s, it reaches the goal line within 0.1 m of the posts) the blocker goes to the point
  of the ball's path nearest to it. Defaults: 0.3, 0.7 m, side 0.
* ``mark k [ball|our_goal|their_goal|shot]`` — 0.27 m from opponent role ``k`` (see
  :mod:`~playbook_agent.tactics.oroles`) toward the chosen point: the ball (default; denies the pass), our
  goal centre, their goal centre, or ``shot``: the centre of the opponent's widest open shot at our goal
  from where it stands.
* ``screen k`` — 0.27 m from opponent role ``k`` toward ``Q``, the point of the ball → their-goal-centre
  segment nearest the opponent (toward the ball when the opponent stands on it): between the opponent and
  our shooting lane.
* ``goalie`` — 0.12 m in front of our goal line (``goalie_style="line"``, the default), where the line from
  the ball to the aim point crosses it, ``|y|`` clamped to 0.25 m; the aim point is the centre of the widest
  open interval of our mouth that our other (settled) robots leave, else the mouth centre
  (``goalie_aim="threat"``; ``"centre"`` always aims at the mouth centre). ``goalie_style="arc"`` puts it on
  a short arc instead (a circle of radius 0.55 m around ``(−half_length − 0.36, 0)``: 0.19 m in front of the
  goal line at the centre, 0.13 m at ``|y|`` = 0.25 m). Measured against the ``scripted`` team, 12 games of
  2 min (seeds 0–11): line goalie 8 : 21 goals, arc goalie 6 : 27; most goals against the arc goalie came
  from close range, where a goalie further out deflects the ball in or leaves the post. Against a shooter
  that aims at the widest opening (``experiments.scenarios_defense.save_rate``, 40 shots from 1.0–1.9 m)
  the aim is what matters: line/threat saves 52 % alone and 97 % with ``block 300 700 1``, arc/threat 55 % and
  92 %, either style aimed at the centre 30–33 % and 40 %. A shot (as for block) sends it to the
  point of the ball's predicted path nearest to it, no nearer the goal line than 0.12 m (the goal walls);
  with the ball beside the goal (``|y|`` beyond the post) less than 0.3 m in front of the goal line, the goalie
  seals the near post instead: 0.105 m from the line, 3 cm inside the post (``goalie_post_*``), driving
  straight there (the planner's margin off the goal box would move the spot out); a ball slower than 0.4 m/s
  inside our defense area is cleared: a :class:`~playbook_agent.skills.KickSkill`
  kick at full speed toward ``(0, ±0.6 half_width)`` on the ball's side. Everything stays inside our
  defense area (it plans with ``defense_areas="none"``).

Field robots (every tactic but the goalie) keep their targets out of our defense area grown by ``r`` plus a
0.04 m margin (block moves back along its shot line, the others to the nearest legal point) and plan with
``defense_areas="own"``. During STOP and the opponents' restarts (``ctx.keep_away``) a target is pushed
0.6 m away from the ball. Statuses: ``completed`` when the robot is within 3 cm of its target and slower than
0.15 m/s, else ``running``; mark and screen report ``aborted`` while their opponent is gone (not tracked or
unseen for 0.5 s) and hold their position; every tactic holds position when the ball has been lost for
a second (the goalie goes to its arc's centre). The cost is the travel time to the target
(:func:`~playbook_agent.tactics.travel_time`).

A mark or screen switches to a different opponent for its role only after the new choice has held for
0.25 s (no flicker between two nearly equal candidates).

Measured (CPython 3.11, development machine): one frame of five tactics (goalie, block, mark shot, screen,
defend lane) on a 5 v 5 world, 236 µs. In the environment (``experiments/scenarios_defense.py``): goalie with
``block 0.3 0.7 1`` saved 28 of 29 on-target shots from 1.0–1.9 m (goalie alone: 19 of 30); defend point /
line / lane stayed within 1.4 cm of their spot with the ball rolling at 0.77 m/s; mark toward the ball / our
goal within 0.19 / 0.13 m of its spot with the opponent driving at 0.8 m/s (toward their goal and screen:
worst 0.45 / 0.42 m in one seed of four, mean 0.08–0.14 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

from playbook_agent.evaluation import our_goal_threat
from playbook_agent.motion import MotionTarget
from playbook_agent.skills import KickSkill, MotionRequest, SkillStatus, follow_kick_config
from playbook_agent.skills.base import hold
from playbook_agent.tactics.base import (
    Param,
    Tactic,
    TacticContext,
    TacticError,
    TacticStatus,
    register_tactic,
    resolve_point,
)
from playbook_agent.tactics.oroles import opponent_for_role, present_opponents
from playbook_agent.world import RobotState
from sslenv.field import FieldGeometry

__all__ = [
    "Block",
    "DefendLane",
    "DefendLine",
    "DefendPoint",
    "DefenseConfig",
    "Goalie",
    "Mark",
    "Screen",
    "block_spot",
    "defend_lane_spot",
    "defend_line_spot",
    "defend_point_spot",
    "goalie_arc_spot",
    "goalie_line_spot",
    "goalie_seals_post",
    "goalie_spot",
    "kick_line_crossing",
    "legal_field_point",
    "mark_spot",
    "reflex_kick_safe",
    "screen_spot",
    "shot_crossing",
]

Point = tuple[float, float]


@dataclass(frozen=True)
class DefenseConfig:
    """Parameters of the defensive tactics (see the module docstring).

    Attributes:
        stand_off: defend point / line keep their distance this much short of the ball (m).
        block_stand_off: block's distance from our goal is at most the ball's minus this (m).
        mark_distance: mark and screen stand this far from their opponent (m).
        area_margin: Field robots' targets stay this far outside our defense area grown by the robot radius (m).
        keep_away_distance: Target distance from the ball during STOP and their restarts (m, centre to centre).
        done_distance: Within this of the target ... (m)
        done_speed: ... and slower than this, a tactic is ``completed`` (m/s).
        shot_speed: A ball faster than this (m/s) ...
        shot_mouth_margin: ... whose path reaches our goal line within this of the mouth (m) is a shot.
        switch_delay: A new opponent for a mark/screen role must hold this long before the switch (s).
        opponent_lead_s: mark and screen place themselves from the opponent's position extrapolated this far
            ahead at its velocity (s): a controller that stops at its target trails a moving one by about
            ``v² / (2 a)``.
        ball_lead_s: defend point / line / lane place themselves from the ball extrapolated this far ahead (s).
        direct_distance: mark and screen go straight to a spot nearer than this (m) ...
        direct_clearance: ... when the straight way passes every robot's centre at least this far (m).
        goalie_arc_back: The goalie's arc centre is this far behind our goal line (m).
        goalie_arc_radius: Radius of the goalie's arc (m).
        goalie_max_y: Largest ``|y|`` of the goalie's position (m); None (the default): 5 cm inside the posts
            (half the goal width less 0.05 m: 0.25 m on the 2002 field, 0.45 m on division B).
        goalie_min_x: The goalie stays at least this far in front of the goal line (m), but when sealing the post.
        goalie_post_depth: The line goalie seals the near post when the ball is beside the goal (``|y|`` beyond
            the post) and less than this in front of the goal line (m; 0: off). Against ``scripted`` a shot from
            there squeezed between a goalie 0.12 m out at ``|y|`` 0.25 m and the post.
        goalie_post_x: Its distance from the goal line then (m): 1.5 cm of gap behind a 0.09 m robot.
        goalie_post_inset: Its ``|y|`` then: this far inside the post (m).
        line_ball_depth: A ball less than this in front of our goal line (m; 0.13 is a robot's radius plus the
            ball's plus 2 cm) and within our defense area's width (+5 cm) is a *line ball*: no robot gets behind it
            to kick it out, so the goalie does not try (its kick approach would leave the goal while the ball is
            pushed along the line into it). It gets to the ball's goal-centre side with its back on the line
            (sealing the post when the ball is beside the goal) and sweeps the ball out along the line toward
            the corner. None (the default): off. The rule wins its scenario (``line_ball_goals``: 4 goals of 24 at
            0.13 against 12 without) but not games: 50 games each of ``playbook-model`` (seeds 200–249) with it at
            0.13 against without, paired goals per game: against ``left-attack`` −0.72 (−1.36 to −0.08; the
            sweep leaves the ball in our corner where the clear started counter-attacks: 140 goals for against
            176), against ``swarm`` −0.64 (−1.17 to −0.11) for any number of pressers and −0.08 with one;
            ``playbook`` against ``scripted`` −0.04 and the ball-chaser +0.30 (seeds 0–49, both ±0.4–0.6).
        line_ball_sweep: The sweep drives for a point this far past the ball along the line (m).
        line_ball_press: The rule holds only while an opponent is within this of the ball (m; 0.15 m more once
            on), pushing it along the line; an unpressed line ball is cleared as any other. None: always.
        line_ball_max_pressers: ... and only while at most this many opponents are that near (default 1: the
            lone pusher the sweep answers). Two or three robots cramming the ball in at once (``swarm``) push the
            sweeping goalie and the ball into the goal; the kick clear does better there: 50 games of
            ``playbook-model`` against ``swarm`` (seeds 200–249) conceded 88 goals with the rule for any number
            of pressers, 67 with this limit, 61 without the rule. None: any number.
        clear_speed: The goalie clears balls slower than this inside our defense area (m/s).
        clear_y_fraction: The clearing kick goes to ``(0, ±clear_y_fraction · half_width)`` (ball side).
        goalie_settled_speed: The goalie leaves to teammates only the parts of the goal they block while moving
            slower than this (m/s); faster ones are on their way and cover nothing yet.
        goalie_style: ``"line"``: the goalie stands ``goalie_min_x`` in front of the goal line where the line
            from the ball to the aim point crosses it; ``"arc"``: on the arc of ``goalie_arc_back`` /
            ``goalie_arc_radius`` (further out, nearer the ball, at the centre).
        goalie_aim: ``"centre"``: the goalie's line runs from the ball to our goal centre; ``"threat"``: to the
            centre of the widest part of our goal the settled teammates leave open.
        kick_line_margin: When an opponent at the ball faces our goal (:func:`kick_line_crossing`, its heading
            crossing our goal line within the mouth plus this, m), the goalie's line runs along that heading
            instead: the ball it sees leaves 0.1 s (the latency) plus a frame after the kick, too late to move
            across the goal. None: off.
        goalie_reflex_kick: The goalie's kicker is armed at this speed (m/s) while the ball is within 0.35 m and
            a kick along its heading would go away from our goal mouth (:func:`reflex_kick_safe`): a shot or a
            ball pushed at it is kicked back out the moment it touches the kicker, instead of stopping at the
            goalie for the pushers behind it. None (the default): off — it wins its scenarios but not games.
            At 3 m/s (2026-12-23): ``line_ball_goals`` (24 cases, seed 2) 12 goals against 17 without, the ball
            safe in 12 against 7; ``save_rate`` (40 shots, seed 3, with a blocker) 92.5 % against 80 %. But
            50 games of ``playbook`` against ``scripted`` (seeds 0–49) went 11 / 20 / 19, 32 : 47 against
            16 / 14 / 20, 47 : 47 without (paired −0.30 goals per game, −0.84 to +0.24), and against ``swarm``
            (seeds 350–399) 42 : 62 against 42 : 57 (−0.10, −0.58 to +0.38): the ball kicked straight back the
            way it came goes to the opponent that sent it, where the clear it replaces aims for the wing.
        field_reflex_kick: The same for the field robots' positioning tactics (block, mark, defend ...); None
            (the default): off. At 6.5 m/s (capped at 4 on the 2002 field; docs/benchmarks.md, thirty-eighth
            session), paired by seed with the shipped team: against the ball-chaser (80 games) +0.34 goals per
            game (−0.25 to +0.92), 117 goals against instead of 151 and 15 games lost instead of 24; against
            ``scripted`` (100 games) +0.05 (−0.32 to +0.42). Neither significant.
    """

    stand_off: float = 0.14
    block_stand_off: float = 0.25
    mark_distance: float = 0.27
    area_margin: float = 0.04
    keep_away_distance: float = 0.6
    done_distance: float = 0.03
    done_speed: float = 0.15
    shot_speed: float = 0.5
    shot_mouth_margin: float = 0.1
    switch_delay: float = 0.25
    opponent_lead_s: float = 0.15
    ball_lead_s: float = 0.1
    direct_distance: float = 0.6
    direct_clearance: float = 0.21
    goalie_arc_back: float = 0.36
    goalie_arc_radius: float = 0.55
    goalie_max_y: float | None = None
    goalie_min_x: float = 0.12
    goalie_post_depth: float = 0.3
    goalie_post_x: float = 0.105
    goalie_post_inset: float = 0.03
    line_ball_depth: float | None = None
    line_ball_sweep: float = 0.25
    line_ball_press: float | None = 0.3
    line_ball_max_pressers: int | None = 1
    clear_speed: float = 0.4
    clear_y_fraction: float = 0.6
    goalie_settled_speed: float = 0.3
    goalie_style: str = "line"
    goalie_aim: str = "threat"
    kick_line_margin: float | None = 0.1
    goalie_reflex_kick: float | None = None
    field_reflex_kick: float | None = None

    def __post_init__(self) -> None:
        if self.goalie_style not in ("line", "arc"):
            raise ValueError(f"goalie_style must be 'line' or 'arc', got {self.goalie_style!r}")
        if self.goalie_aim not in ("centre", "threat"):
            raise ValueError(f"goalie_aim must be 'centre' or 'threat', got {self.goalie_aim!r}")
        for name in ("line_ball_depth", "line_ball_press"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be None or a finite distance >= 0 m, got {value!r}")
        n = self.line_ball_max_pressers
        if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
            raise ValueError(f"line_ball_max_pressers must be None or an int >= 1, got {n!r}")
        for name in ("goalie_reflex_kick", "field_reflex_kick"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be None or a finite kick speed > 0 m/s, got {value!r}")
        for name in ("goalie_post_depth", "goalie_post_x", "goalie_post_inset", "line_ball_sweep"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite distance >= 0 m, got {value!r}")


DEFAULT_CONFIG = DefenseConfig()
_ROBOT_RADIUS = 0.09
_BALL_RADIUS = 0.0215


# ---------------------------------------------------------------------------------------------- geometry


def _unit(dx: float, dy: float, fallback: Point = (1.0, 0.0)) -> Point:
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return fallback
    return dx / n, dy / n


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def _nearest_on_segment(p: Point, a: Point, b: Point) -> Point:
    sx, sy = b[0] - a[0], b[1] - a[1]
    n2 = sx * sx + sy * sy
    t = 0.0 if n2 <= 0.0 else _clamp(((p[0] - a[0]) * sx + (p[1] - a[1]) * sy) / n2, 0.0, 1.0)
    return a[0] + t * sx, a[1] + t * sy


def _segment_crossing(p1: Point, p2: Point, q1: Point, q2: Point) -> Point | None:
    """Where segments ``p1–p2`` and ``q1–q2`` cross (None when they do not, or are parallel)."""
    rx, ry = p2[0] - p1[0], p2[1] - p1[1]
    sx, sy = q2[0] - q1[0], q2[1] - q1[1]
    den = rx * sy - ry * sx
    if abs(den) < 1e-12:
        return None
    qpx, qpy = q1[0] - p1[0], q1[1] - p1[1]
    t = (qpx * sy - qpy * sx) / den
    u = (qpx * ry - qpy * rx) / den
    if -1e-9 <= t <= 1 + 1e-9 and -1e-9 <= u <= 1 + 1e-9:
        return p1[0] + t * rx, p1[1] + t * ry
    return None


def defend_point_spot(c: Point, ball: Point, dmin: float, dmax: float, stand_off: float = 0.14) -> Point:
    """defend point: on the ray ``c → ball`` at ``clamp(|ball − c| − stand_off, dmin, dmax)`` from ``c``."""
    ux, uy = _unit(ball[0] - c[0], ball[1] - c[1])
    d = _clamp(math.hypot(ball[0] - c[0], ball[1] - c[1]) - stand_off, dmin, dmax)
    return c[0] + ux * d, c[1] + uy * d


def defend_line_spot(
    c1: Point, c2: Point, ball: Point, dmin: float, dmax: float, stand_off: float = 0.14, toward: Point = (1.0, 0.0)
) -> Point:
    """defend line: ``P`` = the segment's point nearest the ball, then toward the ball by
    ``clamp(|ball − P| − stand_off, dmin, dmax)``; with the ball on the segment, along the normal nearest
    ``toward`` (a direction)."""
    p = _nearest_on_segment(ball, c1, c2)
    sx, sy = _unit(c2[0] - c1[0], c2[1] - c1[1])
    nx, ny = -sy, sx
    if nx * toward[0] + ny * toward[1] < 0:
        nx, ny = -nx, -ny
    ux, uy = _unit(ball[0] - p[0], ball[1] - p[1], (nx, ny))
    d = _clamp(math.hypot(ball[0] - p[0], ball[1] - p[1]) - stand_off, dmin, dmax)
    return p[0] + ux * d, p[1] + uy * d


def defend_lane_spot(c1: Point, c2: Point, ball: Point, goal: Point) -> Point:
    """defend lane: where segment ``ball → goal`` crosses ``c1–c2``, else the segment point nearest the ball."""
    x = _segment_crossing(ball, goal, c1, c2)
    if x is not None:
        return x
    return _nearest_on_segment(ball, c1, c2)


def mark_spot(opponent: Point, toward: Point, distance: float = 0.27) -> Point:
    """mark: ``distance`` from the opponent toward ``toward`` (toward −x when the two coincide)."""
    ux, uy = _unit(toward[0] - opponent[0], toward[1] - opponent[1], (-1.0, 0.0))
    return opponent[0] + ux * distance, opponent[1] + uy * distance


def screen_spot(opponent: Point, ball: Point, their_goal: Point, distance: float = 0.27) -> Point:
    """screen: ``distance`` from the opponent toward its nearest point of segment ``ball → their_goal``
    (toward the ball when the opponent stands on that segment)."""
    q = _nearest_on_segment(opponent, ball, their_goal)
    ux, uy = _unit(q[0] - opponent[0], q[1] - opponent[1], _unit(ball[0] - opponent[0], ball[1] - opponent[1]))
    return opponent[0] + ux * distance, opponent[1] + uy * distance


def shot_crossing(
    ball: Any, field: FieldGeometry, decel: float, min_speed: float = 0.5, mouth_margin: float = 0.1
) -> Point | None:
    """Where a ball shot at our goal mouth crosses our goal line (``ball`` has ``x, y, vx, vy``), or None
    when it is slower than ``min_speed``, moves away, stops short, or passes wide by more than
    ``mouth_margin``."""
    speed = math.hypot(ball.vx, ball.vy)
    if speed < min_speed or ball.vx >= 0.0:
        return None
    gx = -field.half_length
    ux, uy = ball.vx / speed, ball.vy / speed
    dist = (ball.x - gx) / -ux
    if dist < 0.0 or speed * speed / (2.0 * decel) < dist:
        return None
    y = ball.y + uy * dist
    if abs(y) > field.goal_width / 2 + mouth_margin:
        return None
    return gx, y


def _in_own_area(x: float, y: float, field: FieldGeometry, grow: float) -> bool:
    return x < -field.half_length + field.defense_depth + grow and abs(y) < field.defense_width / 2 + grow


def legal_field_point(
    x: float, y: float, field: FieldGeometry, grow: float = _ROBOT_RADIUS + 0.04, along: Point | None = None
) -> Point:
    """A field robot's target moved out of our defense area grown by ``grow`` (m): along the ray from the
    point toward ``along`` when given (the box exit on that ray), else to the nearest edge of the box."""
    if not _in_own_area(x, y, field, grow):
        return x, y
    x_front = -field.half_length + field.defense_depth + grow
    y_side = field.defense_width / 2 + grow
    if along is not None:
        dx, dy = along[0] - x, along[1] - y
        ts = []
        if dx > 1e-9:
            ts.append((x_front - x) / dx)
        if abs(dy) > 1e-9:
            ts.append((math.copysign(y_side, dy) - y) / dy)
        t = min([t for t in ts if t >= 0.0], default=math.inf)
        if t <= 1.0:
            return x + dx * t + 1e-6 * dx, y + dy * t + 1e-6 * dy
    options = [(x_front, y), (x, math.copysign(y_side, y if y != 0.0 else 1.0))]
    return min(options, key=lambda p: math.hypot(p[0] - x, p[1] - y))


def _field_clamp(x: float, y: float, field: FieldGeometry, radius: float = _ROBOT_RADIUS) -> Point:
    hx = field.boundary_half_length - radius - 0.01
    hy = field.boundary_half_width - radius - 0.01
    return _clamp(x, -hx, hx), _clamp(y, -hy, hy)


def _keep_away(x: float, y: float, ball: Point, distance: float) -> Point:
    dx, dy = x - ball[0], y - ball[1]
    d = math.hypot(dx, dy)
    if d >= distance:
        return x, y
    ux, uy = _unit(dx, dy, (-1.0, 0.0))
    return ball[0] + ux * distance, ball[1] + uy * distance


def _goal_line_y(ball: Point, angle: float, gx: float) -> float:
    """y where the ray from the ball at ``angle`` meets the line ``x = gx``."""
    c = math.cos(angle)
    if abs(c) < 1e-9:
        return ball[1] + math.copysign(10.0, math.sin(angle))
    return ball[1] + math.tan(angle) * (gx - ball[0])


def _on_circle_from(ball: Point, aim: Point, centre: Point, radius: float) -> Point | None:
    """First point of the ray ``ball → aim`` at ``radius`` from ``centre`` (None when it misses)."""
    dx, dy = aim[0] - ball[0], aim[1] - ball[1]
    n = math.hypot(dx, dy)
    if n < 1e-9:
        return None
    ux, uy = dx / n, dy / n
    fx, fy = ball[0] - centre[0], ball[1] - centre[1]
    b = fx * ux + fy * uy
    c = fx * fx + fy * fy - radius * radius
    disc = b * b - c
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    for t in (-b - root, -b + root):
        if t >= 0.0:
            return ball[0] + ux * t, ball[1] + uy * t
    return None


def block_spot(
    ball: Point,
    field: FieldGeometry,
    dmin: float,
    dmax: float,
    side: int,
    intervals: tuple[tuple[float, float], ...],
    ball_side: float = 1.0,
    stand_off: float = 0.25,
    blocker_reach: float = _ROBOT_RADIUS + _BALL_RADIUS,
) -> tuple[Point, Point]:
    """block: ``(spot, aim point M on the goal line)`` for the open intervals ``intervals`` (absolute
    directions from the ball, as :func:`~playbook_agent.evaluation.open_angles` gives them) of our goal mouth
    (see the module docstring). The spot is not yet moved out of the defense area."""
    gx = -field.half_length
    half = field.goal_width / 2
    goal = (gx, 0.0)
    dist_goal = math.hypot(ball[0] - gx, ball[1])
    d = _clamp(dist_goal - stand_off, dmin, dmax)
    sigma = side * (1.0 if ball_side >= 0 else -1.0)
    if not intervals:
        m_y = 0.0 if side == 0 else sigma * half / 2
    elif side == 0:
        lo, hi = max(intervals, key=lambda iv: iv[1] - iv[0])
        m_y = _goal_line_y(ball, 0.5 * (lo + hi), gx)
    else:
        ends = [(_goal_line_y(ball, lo, gx), _goal_line_y(ball, hi, gx), lo, hi) for lo, hi in intervals]
        y_lo, y_hi, lo, hi = max(ends, key=lambda e: max(sigma * e[0], sigma * e[1]))
        # the interval's end at the sigma post, and the robot's own blocking cone from the ball
        end, other = (lo, hi) if sigma * y_lo >= sigma * y_hi else (hi, lo)
        reach = max(dist_goal - d, blocker_reach + 1e-6)
        cone = 2.0 * math.asin(min(1.0, blocker_reach / reach))
        if hi - lo <= cone:
            angle = 0.5 * (lo + hi)
        else:
            angle = end + math.copysign(0.45 * cone, other - end)
        m_y = _goal_line_y(ball, angle, gx)
    m_y = _clamp(m_y, -half, half)
    aim = (gx, m_y)
    spot = _on_circle_from(ball, aim, goal, d)
    if spot is None:  # the ball is inside the circle: stand on the goal side of it, toward the ball
        ux, uy = _unit(ball[0] - gx, ball[1])
        spot = (gx + ux * d, uy * d)
    return spot, aim


def goalie_max_y(config: DefenseConfig, field: FieldGeometry) -> float:
    """The largest ``|y|`` of the goalie's spot: ``config.goalie_max_y``, or 5 cm inside the posts of ``field``."""
    if config.goalie_max_y is not None:
        return config.goalie_max_y
    return max(round(0.5 * field.goal_width - 0.05, 6), 0.0)


def goalie_arc_spot(ball: Point, aim: Point, field: FieldGeometry, config: DefenseConfig = DEFAULT_CONFIG) -> Point:
    """The goalie's spot on its arc, on the line ``ball → aim`` (see the module docstring)."""
    gx = -field.half_length
    centre = (gx - config.goalie_arc_back, 0.0)
    spot = _on_circle_from(ball, aim, centre, config.goalie_arc_radius)
    if spot is None:  # the ball is inside the arc: between the ball and the aim point
        spot = (0.5 * (ball[0] + aim[0]), 0.5 * (ball[1] + aim[1]))
    x, y = spot
    max_y = goalie_max_y(config, field)
    y = _clamp(y, -max_y, max_y)
    x = _clamp(x, gx + config.goalie_min_x, gx + field.defense_depth)
    return x, y


def goalie_seals_post(ball: Point, field: FieldGeometry, config: DefenseConfig = DEFAULT_CONFIG) -> bool:
    """The line goalie seals the near post: the ball beside the goal (``|y|`` beyond the post) and less than
    ``goalie_post_depth`` in front of our goal line."""
    depth = config.goalie_post_depth
    return depth > 0.0 and abs(ball[1]) > field.goal_width / 2 and ball[0] + field.half_length < depth


def goalie_line_spot(ball: Point, aim: Point, field: FieldGeometry, config: DefenseConfig = DEFAULT_CONFIG) -> Point:
    """The goalie's spot ``goalie_min_x`` in front of our goal line, on the line ``ball → aim``, ``|y|`` at most
    ``goalie_max_y``. With the ball beside the goal (``|y|`` beyond the post) and within ``goalie_post_depth``
    of the goal line, the goalie seals the near post instead: back to ``goalie_post_x`` from the line and out
    to ``goalie_post_inset`` inside the post, so no shot squeezes between its back and the post."""
    gl = -field.half_length
    bx, by = ball
    ax, ay = aim
    max_y = goalie_max_y(config, field)
    gx = gl + config.goalie_min_x
    if goalie_seals_post(ball, field, config):
        gx = gl + config.goalie_post_x
        max_y = max(max_y, field.goal_width / 2 - config.goalie_post_inset)
    if bx - ax > 0.05:
        y = ay + (by - ay) * (gx - ax) / (bx - ax)
    else:  # the ball level with the goal line or behind it: stand at its side of the goal
        y = by
    return gx, _clamp(y, -max_y, max_y)


def kick_line_crossing(ctx: TacticContext, margin: float = 0.1) -> Point | None:
    """Where the kick of an opponent at the ball would cross our goal line, if it faces our goal.

    An opponent whose centre is within 0.17 m of the ball, with the ball within 35° of its heading, kicks along
    that heading: the point of our goal line (``(−half_length, y)``) the ray from the ball along it reaches,
    when ``|y|`` is within the mouth plus ``margin``. None otherwise (the nearest such opponent counts)."""
    b = ctx.world.ball
    f = ctx.field
    best, best_d = None, 0.17
    for r in ctx.world.theirs:
        d = math.hypot(b.x - r.x, b.y - r.y)
        if d < best_d and (r.visible or r.age < 0.2):
            best, best_d = r, d
    if best is None:
        return None
    cx, cy = math.cos(best.theta), math.sin(best.theta)
    if best_d > 1e-6 and ((b.x - best.x) * cx + (b.y - best.y) * cy) / best_d < math.cos(math.radians(35.0)):
        return None  # the ball is not on its kicker
    if cx > -0.1:
        return None  # not facing our goal line
    y = b.y + (-f.half_length - b.x) / cx * cy
    if abs(y) > f.goal_width / 2 + margin:
        return None
    return (-f.half_length, _clamp(y, -f.goal_width / 2, f.goal_width / 2))


def goalie_spot(ball: Point, aim: Point, field: FieldGeometry, config: DefenseConfig = DEFAULT_CONFIG) -> Point:
    """The goalie's spot for ``config.goalie_style`` (:func:`goalie_line_spot` or :func:`goalie_arc_spot`)."""
    if config.goalie_style == "line":
        return goalie_line_spot(ball, aim, field, config)
    return goalie_arc_spot(ball, aim, field, config)


def reflex_kick_safe(ctx: TacticContext, me: RobotState, near: float = 0.35) -> bool:
    """A ball reaching ``me``'s kicker now would go out away from our goal mouth: the ball is within ``near``
    and the robot's heading points up-field, or sideways away from the goal's centre line, crossing our goal
    line (if at all) more than 0.2 m outside the mouth."""
    b = ctx.world.ball
    if math.hypot(b.x - me.x, b.y - me.y) > near:
        return False
    cx, cy = math.cos(me.theta), math.sin(me.theta)
    if cx > 0.15:
        return True
    if cy * me.y <= 0.0:  # sideways or back toward the goal's centre line: across the mouth
        return False
    if cx > -1e-6:
        return True
    f = ctx.field
    y = me.y + (-f.half_length - me.x) / cx * cy
    return abs(y) > f.goal_width / 2 + 0.2


# ---------------------------------------------------------------------------------------------- tactics


class _DefenseTactic(Tactic):
    """A positioning tactic: compute a spot each frame, keep it legal, go there facing the ball."""

    ball = False
    config: ClassVar[DefenseConfig] = DEFAULT_CONFIG
    field_robot: ClassVar[bool] = True  # stay out of our defense area
    avoid_ball: ClassVar[bool] = True
    defends: ClassVar[bool] = True  # its requests hold a defensive spot (``MotionRequest.defends``)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._validate()
        self.spot: Point | None = None
        self.reason = ""

    def _validate(self) -> None:
        dmin, dmax = getattr(self, "dmin", None), getattr(self, "dmax", None)
        if dmin is not None and dmax is not None and not (0.0 <= dmin <= dmax):
            raise TacticError(f"tactic {self.name!r} needs 0 <= dmin <= dmax ({self.signature()}), got {dmin}, {dmax}")

    def _error(self, text: str) -> TacticError:
        return TacticError(f"tactic {self.name!r} ({self.signature()}): {text}")

    # subclasses: the raw spot (None: no target this frame, see ``reason``) and how to face
    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        raise NotImplementedError

    def _update(self, ctx: TacticContext, me: RobotState) -> None:
        """Per-frame state (only in ``tick``, not in ``cost``)."""

    def _legal(self, ctx: TacticContext, spot: Point, along: Point | None = None) -> Point:
        x, y = spot
        if ctx.keep_away:
            b = ctx.world.ball
            x, y = _keep_away(x, y, (b.x, b.y), self.config.keep_away_distance)
        if self.field_robot:
            x, y = legal_field_point(x, y, ctx.field, _ROBOT_RADIUS + self.config.area_margin, along)
        return _field_clamp(x, y, ctx.field)

    def _follow(self, ctx: TacticContext) -> None:
        """Take the team's defence parameters (``ctx.defense``) when it gives them."""
        config = ctx.defense
        if config is not None and config is not self.config:
            if not isinstance(config, DefenseConfig):
                raise TypeError(f"TacticContext.defense must be a DefenseConfig (or None), got {type(config).__name__}")
            self.config = config

    def tick(self, ctx: TacticContext, robot_id: int) -> MotionRequest:
        self._follow(ctx)
        return super().tick(ctx, robot_id)

    def target_point(self, ctx: TacticContext, robot_id: int) -> Point | None:
        """The spot of the robot that holds the role (``robot_id``'s when none does or it is not tracked), once
        per frame: every candidate's cost is its travel time there, as for the positioning tactics. (Computed
        for each candidate in turn, the spot also left the tactic's state — its aim, whether a shot is on —
        to the last candidate asked.)"""
        self._follow(ctx)
        me = ctx.robot(self.robot_id) if self.robot_id is not None else None
        if me is None:
            me = ctx.robot(robot_id)
            if me is None:
                return None
        return ctx.memo(("defense", "target", id(self), me.id), lambda: self._target_for(ctx, me))

    def _target_for(self, ctx: TacticContext, me: RobotState) -> Point | None:
        spot = self._spot(ctx, me)
        return None if spot is None else self._legal(ctx, spot)

    def _request(self, ctx: TacticContext, me: RobotState, x: float, y: float, label: str, direct: bool = False):
        b = ctx.world.ball
        theta = math.atan2(b.y - y, b.x - x) if math.hypot(b.x - x, b.y - y) > 1e-6 else me.theta
        return MotionRequest(
            MotionTarget(x, y, theta),
            avoid_ball=self.avoid_ball,
            direct=direct,
            defense_areas="own" if self.field_robot else "none",
            label=label,
            mind_teammates=self.field_robot,
            defends=self.defends,
        )

    def _hold(self, ctx: TacticContext, me: RobotState, label: str) -> MotionRequest:
        x, y = self._legal(ctx, (me.x, me.y)) if self.field_robot else (me.x, me.y)
        request = hold(x, y, me.theta, label, defense_areas="own" if self.field_robot else "none")
        request = replace(request, defends=self.defends)
        return request if self.field_robot else replace(request, mind_teammates=False)

    def _set_status(self, me: RobotState, x: float, y: float) -> None:
        c = self.config
        near = math.hypot(me.x - x, me.y - y) < c.done_distance and me.speed < c.done_speed
        self.status = TacticStatus.COMPLETED if near else TacticStatus.RUNNING

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        self._update(ctx, me)
        spot = self._spot(ctx, me)
        if spot is None:
            self.status = TacticStatus.ABORTED
            self.spot = None
            return self._hold(ctx, me, f"{self.name}: {self.reason or 'no target'}, holding")
        x, y = self._legal(ctx, spot, self._along(ctx))
        self.spot = (x, y)
        self._set_status(me, x, y)
        request = self._request(ctx, me, x, y, self.name, direct=self._direct(ctx, me, x, y))
        reflex = self.config.field_reflex_kick
        if reflex is not None and self.field_robot and not ctx.keep_away and reflex_kick_safe(ctx, me):
            request = replace(request, kick=min(reflex, ctx.kick_max_speed))
        return request

    def _along(self, ctx: TacticContext) -> Point | None:
        """Move an illegal spot toward this point (None: to the nearest legal point)."""
        return None

    def _direct(self, ctx: TacticContext, me: RobotState, x: float, y: float) -> bool:
        return False

    def _straight_clear(
        self,
        ctx: TacticContext,
        me: RobotState,
        x: float,
        y: float,
        skip: int | None = None,
        clearance: float | None = None,
    ) -> bool:
        """The straight way to ``(x, y)`` passes every other robot's centre (but ``skip``'s) at least ``clearance``
        (default ``direct_clearance``) and keeps the robot off the ball."""
        c = self.config
        clear = c.direct_clearance if clearance is None else clearance
        a, b = (me.x, me.y), (x, y)
        others = [r for r in ctx.world.ours if r.id != me.id]
        others += [r for r in ctx.world.theirs if r.id != skip]
        for r in others:
            q = _nearest_on_segment((r.x, r.y), a, b)
            if math.hypot(r.x - q[0], r.y - q[1]) < clear:
                return False
        if skip is not None:
            opp = next((r for r in ctx.world.theirs if r.id == skip), None)
            if opp is not None and math.hypot(opp.x - x, opp.y - y) < c.direct_clearance:
                return False
        ball = ctx.world.ball
        q = _nearest_on_segment((ball.x, ball.y), a, b)
        return math.hypot(ball.x - q[0], ball.y - q[1]) >= _ROBOT_RADIUS + _BALL_RADIUS + 0.03


def _led_ball(ctx: TacticContext, lead: float) -> Point:
    b = ctx.world.ball
    return (b.x + b.vx * lead, b.y + b.vy * lead) if lead > 0.0 else (b.x, b.y)


def _point_or(ctx: TacticContext, value: Any, default: Point) -> Point:
    return default if value is None else resolve_point(value, ctx)


@register_tactic
class DefendPoint(_DefenseTactic):
    """Stand on the circle around ``c`` between it and the ball (see the module docstring)."""

    name = "defend_point"
    params = (
        Param("c", "point", None, doc="the point defended (default our goal centre)"),
        Param("dmin", "number", 0.45, doc="least distance from c (m)"),
        Param("dmax", "number", 0.7, doc="largest distance from c (m)"),
    )
    doc = "stand on the circle around c between it and the ball"

    def centre(self, ctx: TacticContext) -> Point:
        return _point_or(ctx, self.c, (-ctx.field.half_length, 0.0))

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        b = _led_ball(ctx, self.config.ball_lead_s)
        return defend_point_spot(self.centre(ctx), b, self.dmin, self.dmax, self.config.stand_off)


@register_tactic
class DefendLine(_DefenseTactic):
    """Stand between the ball and the segment ``c1–c2`` (see the module docstring)."""

    name = "defend_line"
    params = (
        Param("c1", "point", None, doc="one end of the line (default: across the front of our defense area)"),
        Param("c2", "point", None, doc="the other end"),
        Param("dmin", "number", 0.0, doc="least distance from the line toward the ball (m)"),
        Param("dmax", "number", 0.3, doc="largest distance from the line toward the ball (m)"),
    )
    doc = "stand between the ball and the line c1-c2"

    def ends(self, ctx: TacticContext) -> tuple[Point, Point]:
        f = ctx.field
        x = -f.half_length + 0.5
        c1 = _point_or(ctx, self.c1, (x, -f.defense_width / 2))
        c2 = _point_or(ctx, self.c2, (x, f.defense_width / 2))
        if math.hypot(c2[0] - c1[0], c2[1] - c1[1]) < 1e-6:
            raise self._error(f"c1 and c2 must differ, both are {c1}")
        return c1, c2

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        b = _led_ball(ctx, self.config.ball_lead_s)
        c1, c2 = self.ends(ctx)
        return defend_line_spot(c1, c2, b, self.dmin, self.dmax, self.config.stand_off)


@register_tactic
class DefendLane(_DefenseTactic):
    """Stay on segment ``c1–c2``: where the ball's line to our goal crosses it, else nearest the ball."""

    name = "defend_lane"
    params = (
        Param("c1", "point", None, doc="one end of the lane (default: across the front of our defense area)"),
        Param("c2", "point", None, doc="the other end"),
    )
    doc = "stay on segment c1-c2 nearest the ball (on the ball's line to our goal when it crosses)"

    def ends(self, ctx: TacticContext) -> tuple[Point, Point]:
        f = ctx.field
        x = -f.half_length + 0.55
        c1 = _point_or(ctx, self.c1, (x, -f.defense_width / 2 - 0.1))
        c2 = _point_or(ctx, self.c2, (x, f.defense_width / 2 + 0.1))
        if math.hypot(c2[0] - c1[0], c2[1] - c1[1]) < 1e-6:
            raise self._error(f"c1 and c2 must differ, both are {c1}")
        return c1, c2

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        b = _led_ball(ctx, self.config.ball_lead_s)
        c1, c2 = self.ends(ctx)
        return defend_lane_spot(c1, c2, b, (-ctx.field.half_length, 0.0))


class _ShotAware(_DefenseTactic):
    """Block and goalie: go to the ball's path when it is shot at our goal."""

    avoid_ball = False

    def _shot_spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        b = ctx.world.ball
        c = self.config
        cross = shot_crossing(b, ctx.field, ctx.ball_decel, c.shot_speed, c.shot_mouth_margin)
        if cross is None:
            return None
        return _nearest_on_segment((me.x, me.y), (b.x, b.y), cross)


@register_tactic
class Block(_ShotAware):
    """Block shots on our goal mouth from ``dmin`` to ``dmax`` from its centre (see the module docstring)."""

    name = "block"
    params = (
        Param("dmin", "number", 0.3, doc="least distance from our goal centre (m)"),
        Param("dmax", "number", 0.7, doc="largest distance from our goal centre (m)"),
        Param("side", "int", 0, doc="-1 the far side of the mouth, 0 the widest gap, 1 the ball's side"),
    )
    doc = "block shots on our goal mouth at distance dmin-dmax; side -1/0/1 relative to the ball side"

    def _validate(self) -> None:
        super()._validate()
        if self.side not in (-1, 0, 1):
            raise self._error(f"side must be -1, 0 or 1, got {self.side}")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._ball_side = 1.0
        self.aim: Point | None = None

    def reset(self) -> None:
        super().reset()
        self._ball_side = 1.0

    def _update(self, ctx: TacticContext, me: RobotState) -> None:
        by = ctx.world.ball.y
        if abs(by) > 0.05:
            self._ball_side = 1.0 if by > 0 else -1.0

    def _along(self, ctx: TacticContext) -> Point | None:
        b = ctx.world.ball
        return (b.x, b.y)

    def _direct(self, ctx: TacticContext, me: RobotState, x: float, y: float) -> bool:
        return self._shooting

    _shooting = False

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        shot = self._shot_spot(ctx, me)
        self._shooting = shot is not None
        if shot is not None:
            return shot
        b = ctx.world.ball
        theirs = tuple(r.id for r in ctx.world.theirs)
        threat = ctx.memo(
            ("our_goal_threat", me.id, "no_theirs"),
            lambda: our_goal_threat(ctx.world, field=ctx.field, exclude_ours=(me.id,), exclude_theirs=theirs),
        )
        spot, self.aim = block_spot(
            (b.x, b.y),
            ctx.field,
            self.dmin,
            self.dmax,
            self.side,
            threat.intervals,
            self._ball_side,
            self.config.block_stand_off,
        )
        return spot


class _OpponentTactic(_DefenseTactic):
    """mark and screen: follow one opponent role, with a switching delay."""

    threats_only = False  # leave out the robots the opponent model found holding a post (oroles)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.target_id: int | None = None
        self._pending: tuple[int, float] | None = None

    def reset(self) -> None:
        super().reset()
        self.target_id = None
        self._pending = None

    def _update(self, ctx: TacticContext, me: RobotState) -> None:
        choice = opponent_for_role(ctx, self.role, self.threats_only)
        present = {r.id for r in present_opponents(ctx)}
        if choice is None:
            self._pending = None
            if self.target_id not in present:
                self.target_id = None
            return
        if self.target_id is None or self.target_id not in present:
            self.target_id, self._pending = choice.id, None
        elif choice.id == self.target_id:
            self._pending = None
        elif self._pending is None or self._pending[0] != choice.id:
            self._pending = (choice.id, ctx.time)
        elif ctx.time - self._pending[1] >= self.config.switch_delay:
            self.target_id, self._pending = choice.id, None

    def opponent(self, ctx: TacticContext) -> RobotState | None:
        """The opponent followed this frame (None: gone)."""
        tid = self.target_id
        if tid is None:  # not ticked yet (a cost query): the role's current choice
            return opponent_for_role(ctx, self.role, self.threats_only)
        for r in present_opponents(ctx):
            if r.id == tid:
                return r
        return None

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        opp = self.opponent(ctx)
        if opp is None:
            self.reason = f"opponent role {self.role} not present"
            return None
        self.reason = ""
        lead = self.config.opponent_lead_s
        if lead > 0.0:  # aim at where the opponent will be: a stopping controller trails a moving target
            opp = replace(opp, x=opp.x + opp.vx * lead, y=opp.y + opp.vy * lead)
        return self._spot_for(ctx, me, opp)

    def _spot_for(self, ctx: TacticContext, me: RobotState, opp: RobotState) -> Point:
        raise NotImplementedError

    def _direct(self, ctx: TacticContext, me: RobotState, x: float, y: float) -> bool:
        """Go straight (no planner) when the spot is near and the straight way keeps clear of every robot and
        the ball: the planner treats the followed opponent as sweeping ahead along its velocity, and the spot
        in front of an opponent that moves toward it lies in that swept region."""
        if math.hypot(x - me.x, y - me.y) > self.config.direct_distance:
            return False
        return self._straight_clear(ctx, me, x, y)


@register_tactic
class Mark(_OpponentTactic):
    """Stand 0.27 m from opponent role ``k`` toward the ball, our goal, their goal, or its best shot."""

    name = "mark"
    params = (
        Param("role", "role", 1, doc="opponent role number (OROLE k)"),
        Param("toward", "choice", "ball", ("ball", "our_goal", "their_goal", "shot"), "where to stand toward"),
    )
    doc = "stand 0.27 m from opponent role k toward the ball, our goal, their goal or its shot"
    threats_only = True  # with the opponent model: never a robot that holds its post (oroles)

    def toward_point(self, ctx: TacticContext, me: RobotState, opp: RobotState) -> Point:
        f = ctx.field
        if self.toward == "our_goal":
            return (-f.half_length, 0.0)
        if self.toward == "their_goal":
            return (f.half_length, 0.0)
        if self.toward == "shot":
            aim = our_goal_threat(ctx.world, (opp.x, opp.y), f, exclude_ours=(me.id,), exclude_theirs=(opp.id,))
            return aim.target
        b = ctx.world.ball
        return (b.x, b.y)

    def _spot_for(self, ctx: TacticContext, me: RobotState, opp: RobotState) -> Point:
        return mark_spot((opp.x, opp.y), self.toward_point(ctx, me, opp), self.config.mark_distance)


@register_tactic
class Screen(_OpponentTactic):
    """Stand between opponent role ``k`` and the ball → their-goal line (see the module docstring)."""

    name = "screen"
    defends = False  # it screens for our attack
    params = (Param("role", "role", 1, doc="opponent role number (OROLE k)"),)
    doc = "stand between opponent role k and the ball-to-their-goal line"

    def _spot_for(self, ctx: TacticContext, me: RobotState, opp: RobotState) -> Point:
        b = ctx.world.ball
        return screen_spot((opp.x, opp.y), (b.x, b.y), (ctx.field.half_length, 0.0), self.config.mark_distance)


@register_tactic
class Goalie(_ShotAware):
    """Keep between ball and goal on a short arc; meet shots; clear slow balls in the defense area."""

    name = "goalie"
    field_robot = False
    needs_ball = False
    doc = "keep between ball and goal on a short arc; clear balls in the defense area"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._skill: KickSkill | None = None
        self._skill_robot: int | None = None
        self._aim = None
        self.mode = "arc"

    def reset(self) -> None:
        super().reset()
        if self._skill is not None:
            self._skill.reset()
        self._aim = None
        self.mode = "arc"

    def _ball_known(self, ctx: TacticContext) -> bool:
        b = ctx.world.ball
        return b.visible or b.age <= 1.0

    def _clear_wanted(self, ctx: TacticContext) -> bool:
        b = ctx.world.ball
        f = ctx.field
        if ctx.keep_away or not self._ball_known(ctx):
            return False
        grow = 0.03 if self.mode == "clear" else 0.0
        inside = _in_own_area(b.x, b.y, f, grow) and b.x > -f.half_length
        slow = b.speed < (self.config.clear_speed * (2.5 if self.mode == "clear" else 1.0))
        return inside and slow

    def _spot(self, ctx: TacticContext, me: RobotState) -> Point | None:
        f = ctx.field
        if not self._ball_known(ctx):
            return goalie_spot((0.0, 0.0), (-f.half_length, 0.0), f, self.config)
        shot = self._shot_spot(ctx, me)
        if shot is not None:
            return self._inside(ctx, shot, ctx.world.ball)
        b = ctx.world.ball
        c = self.config
        kick = kick_line_crossing(ctx, c.kick_line_margin) if c.kick_line_margin is not None else None
        if kick is not None:  # an opponent at the ball faces our goal: its kick will come along its heading
            return goalie_spot((b.x, b.y), kick, f, c)
        if c.goalie_aim == "centre":
            return goalie_spot((b.x, b.y), (-f.half_length, 0.0), f, c)
        theirs = tuple(r.id for r in ctx.world.theirs)
        # teammates still on their way (a kickoff formation, a play change) cover nothing yet: the goalie counts
        # only those standing, or it leaves the centre to a blocker that is not there when the shot comes; nor
        # does one at the ball (contesting it, it is pushed aside by the kick it seems to block)
        unsettled = tuple(
            r.id
            for r in ctx.world.ours
            if r.id == me.id or r.speed > c.goalie_settled_speed or math.hypot(r.x - b.x, r.y - b.y) < 0.3
        )
        aim = our_goal_threat(ctx.world, field=f, exclude_ours=unsettled, exclude_theirs=theirs, previous=self._aim)
        self._aim = aim
        target = aim.target if aim.width > 0 else (-f.half_length, 0.0)
        return goalie_spot((b.x, b.y), target, f, c)

    def _inside(self, ctx: TacticContext, p: Point, ball: Any) -> Point:
        """A shot spot kept in front of the goal walls and inside our defense area (moved along the path)."""
        f = ctx.field
        c = self.config
        x_min = -f.half_length + c.goalie_min_x
        x_max = -f.half_length + f.defense_depth
        x, y = p
        for bound in (x_min, x_max):
            if (x - bound) * (1.0 if bound == x_min else -1.0) < 0.0 and abs(ball.vx) > 1e-6:
                y = y + (bound - x) * ball.vy / ball.vx
                x = bound
        x = _clamp(x, x_min, x_max)
        y = _clamp(y, -f.goal_width / 2 - 0.05, f.goal_width / 2 + 0.05)
        return x, y

    def _line_ball(self, ctx: TacticContext) -> bool:
        """The ball lies (or rolls) along our goal line where no robot gets behind it (``line_ball_depth``),
        within our defense area's width, and is not flying into the goal; with ``line_ball_press``, only while an
        opponent is at it (and no more than ``line_ball_max_pressers`` of them)."""
        depth = self.config.line_ball_depth
        if depth is None or ctx.keep_away or not self._ball_known(ctx):
            return False
        b = ctx.world.ball
        f = ctx.field
        grow = 0.03 if self.mode == "line" else 0.0
        near_line = b.x + f.half_length < depth + grow
        if not (near_line and abs(b.y) < f.defense_width / 2 + 0.05 + grow and b.vx > -0.5):
            return False
        press = self.config.line_ball_press
        if press is None:
            return True
        reach = press + (0.15 if self.mode == "line" else 0.0)
        pressers = sum(
            1 for r in ctx.world.theirs if (r.visible or r.age < 0.3) and math.hypot(r.x - b.x, r.y - b.y) < reach
        )
        most = self.config.line_ball_max_pressers
        return pressers >= 1 and (most is None or pressers <= most)

    def _line_ball_request(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        """Get to the ball's goal-centre side with the back on the line, then sweep it out toward the corner."""
        b = ctx.world.ball
        f = ctx.field
        c = self.config
        if abs(b.y) > 0.1:
            side = 1.0 if b.y > 0 else -1.0
        else:  # near the centre: out on the side the goalie is not on
            side = 1.0 if b.y >= me.y else -1.0
        contact = _ROBOT_RADIUS + _BALL_RADIUS + 0.005
        x = -f.half_length + _ROBOT_RADIUS + 0.003  # its back on the line (the nearest a robot gets)
        on_inner_side = side * (me.y - b.y) < -0.5 * contact and abs(me.x - x) < 0.06
        if on_inner_side:
            # drive through the ball's place: the body pushes it out along the line, also against an opponent
            # pushing it in (holding still instead, the goalie is shoved off the line and the ball squeezes by)
            y = b.y + side * c.line_ball_sweep
            label = "goalie: sweep line ball"
        else:  # the ball's goal-centre side (with the ball beside the goal: sealing the post)
            y = side * min(side * b.y - contact, f.goal_width / 2 - c.goalie_post_inset)
            label = "goalie: line ball"
        y = _clamp(y, -f.defense_width / 2, f.defense_width / 2)
        self.spot = (x, y)
        self.status = TacticStatus.RUNNING
        # straight when on the inner side (the way runs along the line); else the planner, around the ball
        direct = on_inner_side or self._straight_clear(ctx, me, x, y, clearance=2 * _ROBOT_RADIUS + 0.01)
        request = self._request(ctx, me, x, y, label, direct=direct)
        # on the ball's inner side the goalie wants the contact (the planner's ball margin would step it off the
        # line and open the gap the ball is pushed through); from the outer side it goes around the ball
        inner_half = side * (me.y - b.y) < 0.0
        return replace(request, avoid_ball=not inner_half, mind_teammates=False)

    def _tick(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        if self._line_ball(ctx):
            self.mode = "line"
            return self._line_ball_request(ctx, me)
        if self._clear_wanted(ctx):
            if self.mode != "clear" and self._skill is not None:
                self._skill.reset()
            self.mode = "clear"
            return self._clear(ctx, me)
        self.mode = "arc"
        spot = self._spot(ctx, me)
        assert spot is not None
        shooting = self._ball_known(ctx) and self._shot_spot(ctx, me) is not None
        x, y = self._legal(ctx, spot)
        if ctx.keep_away:  # the area comes first
            x = _clamp(x, -ctx.field.half_length + self.config.goalie_min_x, -ctx.field.half_length + 0.2)
            y = _clamp(y, -ctx.field.defense_width / 2, ctx.field.defense_width / 2)
        self.spot = (x, y)
        self._set_status(me, x, y)
        label = "goalie: shot" if shooting else "goalie"
        # sealing the post (nearer the line than the planner's margin off the goal box allows: it would move the
        # goal away), the goalie drives straight to its spot when near and the way is clear
        direct = shooting
        b = ctx.world.ball
        c = self.config
        post = c.goalie_style == "line" and not ctx.keep_away and self._ball_known(ctx)
        if not direct and post and goalie_seals_post((b.x, b.y), ctx.field, c):
            near = math.hypot(x - me.x, y - me.y) <= c.direct_distance
            direct = near and self._straight_clear(ctx, me, x, y, clearance=2 * _ROBOT_RADIUS + 0.01)
        request = self._request(ctx, me, x, y, label, direct=direct)
        reflex = c.goalie_reflex_kick
        if reflex is not None and not ctx.keep_away and self._ball_known(ctx) and reflex_kick_safe(ctx, me):
            request = replace(request, kick=min(reflex, ctx.kick_max_speed))
        return request

    def _clear(self, ctx: TacticContext, me: RobotState) -> MotionRequest:
        if self._skill is None or self._skill_robot != me.id:
            self._skill = KickSkill(ctx.spec(me.id), ctx.field, ctx.kick)
            self._skill_robot = me.id
        else:
            follow_kick_config(self._skill, ctx.kick)
        b = ctx.world.ball
        f = ctx.field
        side = 1.0 if b.y >= 0 else -1.0
        aim = (0.0, side * self.config.clear_y_fraction * f.half_width)
        request = self._skill(ctx.world, me, aim, ctx.kick_max_speed, ctx.ball_decel, defense_areas="none")
        request = replace(request, mind_teammates=False)
        if self._skill.status is SkillStatus.SUCCEEDED:
            self._skill.reset()
        self.status = TacticStatus.RUNNING
        self.spot = (request.target.x, request.target.y)
        return request
