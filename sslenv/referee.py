"""The automatic referee (SPEC §5): goals and score, kickoffs, ball out → STOP → free kick, no-progress
restarts, halves and time; a robot that comes too near a kickoff or free kick before it is in play is
reported (``defender_too_close_<team>`` events, the league's DEFENDER_TOO_CLOSE_TO_KICK_POINT foul). The
optional fouls of :class:`~sslenv.config.RefereeConfig` (off by default) stop play for a free kick or, for a
defender touching the ball in its own defense area, a penalty kick (PREPARE_PENALTY → NORMAL_START, the ball on
the penalty mark).

It reads the physics world after every control step and may move the ball (and, with
``RefereeConfig.place_robots``, the robots) for restarts. Everything it decides is in :attr:`Referee.state`,
a :class:`~sslenv.types.RefereeState`, which is part of every observation.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from sslenv.config import RefereeConfig
from sslenv.field import FieldGeometry
from sslenv.physics.world import PhysicsWorld
from sslenv.types import RefereeCommand, RefereeState, Stage, Team

__all__ = ["FOUL_EVENTS", "Referee", "kickoff_formation"]

FOUL_EVENTS = (
    "defender_in_defense_area",
    "attacker_in_defense_area",
    "attacker_too_close_to_defense_area",
    "dribbled_too_far",
    "kicked_too_fast",
    "crash",
)
"""Event-name prefixes of the optional fouls (each event ends in ``_<offending team>``; ``crash_drawn`` is
the crash both teams committed and ``attacker_too_close_to_defense_area`` a robot near the other team's
defense area during a stoppage — neither stops play)."""

_RUNNING = (
    RefereeCommand.NORMAL_START,
    RefereeCommand.FORCE_START,
    RefereeCommand.DIRECT_FREE_BLUE,
    RefereeCommand.DIRECT_FREE_YELLOW,
)


def kickoff_formation(
    field: FieldGeometry, n: int, kicking: bool, robot_radius: float = 0.09, ball_radius: float = 0.0215
) -> list[tuple[float, float, float]]:
    """Legal kickoff poses in the team frame (own goal at −x): robot 0 is the goalie; with ``kicking``,
    robot 1 is the kicker behind the ball; everyone else in the own half, outside the centre circle.

    Returns:
        ``n`` poses (x, y, orientation), metres and radians.
    """
    gl, hw = field.half_length, field.half_width
    poses: list[tuple[float, float, float]] = [(-gl + min(0.25, field.defense_depth * 0.6), 0.0, 0.0)]
    rest = n - 1
    if kicking and rest > 0:
        poses.append((-(robot_radius + ball_radius + 0.03), 0.0, 0.0))
        rest -= 1
    if rest > 0:
        lines = max(1, math.ceil(rest / 4))
        per_line = math.ceil(rest / lines)
        front = -max(field.center_circle_radius + robot_radius + 0.1, gl * 0.25)
        back = -gl * 0.6
        xs = [front] if lines == 1 else list(np.linspace(front, back, lines))
        placed = 0
        for li in range(lines):
            k = min(per_line, rest - placed)
            ys = np.linspace(-hw * 0.6, hw * 0.6, k) if k > 1 else np.array([hw * 0.3 * (1 if li % 2 else -1)])
            for y in ys:
                poses.append((float(xs[li]), float(y), 0.0))
            placed += k
    return poses[:n]


class Referee:
    """The automatic referee of one match.

    Args:
        field: Field geometry.
        config: Timing and rules.
        n_blue: Blue team size (robots ``0..n_blue-1`` of the world are blue, the rest yellow).
    """

    def __init__(self, field: FieldGeometry, config: RefereeConfig, n_blue: int) -> None:
        self.field = field
        self.config = config
        self.n_blue = n_blue
        self._state = RefereeState()
        self._time_left = 0.0
        self._cached: RefereeState | None = None
        self._cached_from: RefereeState | None = None
        self.match_over = False
        self.events: list[str] = []
        self._pending: tuple[float, str, Team | None, tuple[float, float]] | None = None
        self._command_start = 0.0
        self._restart_spot = (0.0, 0.0)
        self._anchor = (0.0, 0.0)
        self._anchor_time = 0.0
        self._first_kickoff = Team.BLUE
        self._break_until: float | None = None
        # the team taking the kickoff or free kick not yet in play, and the other team's robots already
        # reported too close to it (one report per robot and restart)
        self._kicking: Team | None = None
        self._too_close: set[int] = set()
        # optional fouls: where each robot's current contact with the ball began (NaN: no contact), the
        # kicks already judged, which pairs of robots were in contact, and last step's robot velocities
        self._contact_from = np.full((0, 2), np.nan)
        self._kicks_seen = 0
        # robots reported too close to the other team's defense area in the current stoppage
        self._stoppage_start = 0.0
        self._near_area: set[int] = set()
        self._pairs_touching = np.zeros((0, 0), dtype=bool)  # blue × yellow
        self._velocity_before = np.zeros((0, 2))

    @property
    def state(self) -> RefereeState:
        """The current referee state (a new frozen value whenever anything in it changed)."""
        cached = self._cached
        if cached is None or self._cached_from is not self._state or cached.stage_time_left != self._time_left:
            cached = replace(self._state, stage_time_left=self._time_left)
            self._cached = cached
            self._cached_from = self._state
        return cached

    @property
    def raw_state(self) -> RefereeState:
        """The state without building a new value: everything but ``stage_time_left`` is current (read
        :attr:`time_left` for that). For hot paths."""
        return self._state

    @property
    def command(self) -> RefereeCommand:
        """Current command (cheap: no state value is built)."""
        return self._state.command

    @property
    def time_left(self) -> float:
        """Seconds left in the current stage."""
        return self._time_left

    # ----------------------------------------------------------------------------------------- helpers
    def team_of(self, robot_index: int) -> Team:
        """Team of a world robot index."""
        return Team.BLUE if robot_index < self.n_blue else Team.YELLOW

    def team_sign(self, team: Team) -> float:
        """+1 when ``team`` defends −x (team frame = league frame), −1 when it defends +x."""
        return -1.0 if self._state.defends_positive_x(team) else 1.0

    def _set_command(self, command: RefereeCommand, time: float, **changes: object) -> None:
        s = self._state
        self._state = replace(s, command=command, command_counter=s.command_counter + 1, command_time=time, **changes)  # type: ignore[arg-type]
        self._command_start = time

    # ----------------------------------------------------------------------------------------- reset
    def reset(
        self,
        world: PhysicsWorld,
        kickoff_team: Team = Team.BLUE,
        blue_on_positive_half: bool = False,
        place: bool = True,
        command: RefereeCommand | None = None,
    ) -> None:
        """Start a match: first half, score 0–0, a kickoff for ``kickoff_team``.

        Args:
            world: The physics world (robots and ball are placed when ``place``).
            kickoff_team: Team taking the first kickoff.
            blue_on_positive_half: Blue defends +x in the first half.
            place: Put robots and ball into the kickoff formation.
            command: Start with this command instead of PREPARE_KICKOFF (e.g. FORCE_START for RL
                scenario starts).
        """
        self.match_over = False
        self.events = []
        self._pending = None
        self._break_until = None
        self._first_kickoff = kickoff_team
        self._kicking, self._too_close = None, set()
        self._reset_foul_state(world)
        self._state = RefereeState(
            command=RefereeCommand.HALT,
            stage=Stage.NORMAL_FIRST_HALF,
            stage_time_left=self.config.half_duration_s,
            blue_on_positive_half=blue_on_positive_half,
        )
        self._time_left = self.config.half_duration_s
        self._cached = None
        time = world.time
        if place:
            self._place_kickoff(world, kickoff_team)
        if command is None:
            self._announce_kickoff(kickoff_team, time)
        else:
            in_play = command in (RefereeCommand.FORCE_START, RefereeCommand.NORMAL_START)
            if command.kind == "DIRECT_FREE":
                self._kicking = command.team
            self._set_command(command, time, ball_in_play=in_play)
        self._restart_spot = (float(world.ball[0]), float(world.ball[1]))
        self._anchor = self._restart_spot
        self._anchor_time = time

    def note_ball_placed(self, world: PhysicsWorld) -> None:
        """Tell the referee the ball or robots were moved by hand (scenario starts): restart spot, progress
        anchor and the contacts the optional fouls follow."""
        self._restart_spot = (float(world.ball[0]), float(world.ball[1]))
        self._anchor, self._anchor_time = self._restart_spot, world.time
        self._reset_foul_state(world)

    def _place_kickoff(self, world: PhysicsWorld, kicking_team: Team) -> None:
        world.place_ball(0.0, 0.0)
        for team in (Team.BLUE, Team.YELLOW):
            offset = 0 if team is Team.BLUE else self.n_blue
            n = self.n_blue if team is Team.BLUE else world.n_robots - self.n_blue
            if n == 0:
                continue
            radius = float(world.radius[offset])
            poses = kickoff_formation(self.field, n, team is kicking_team, radius, world.config.ball_radius)
            sign = self.team_sign(team)
            for k, (x, y, th) in enumerate(poses):
                world.place_robot(offset + k, sign * x, sign * y, th if sign > 0 else th + math.pi)

    # ----------------------------------------------------------------------------------------- placement
    def restart_position(self, x: float, y: float) -> tuple[float, float]:
        """Where the ball goes for a free kick or forced restart near ``(x, y)``: at least the line margin
        inside the field lines and the defense margin from both defense areas."""
        f, c = self.field, self.config
        lim_x = f.half_length - c.placement_line_margin
        lim_y = f.half_width - c.placement_line_margin
        px = min(max(x, -lim_x), lim_x)
        py = min(max(y, -lim_y), lim_y)
        # defense areas: rectangles depth × width on each goal line; keep the margin from them
        dx_max = f.half_length - f.defense_depth - c.placement_defense_margin
        near_area_y = abs(py) < f.defense_width / 2 + c.placement_defense_margin
        if near_area_y and abs(px) > dx_max:
            px = math.copysign(max(dx_max, 0.0), px)
        return (px, py)

    def _clear_ball_surroundings(self, world: PhysicsWorld, bx: float, by: float) -> None:
        d_min = self.config.stop_distance
        bound_x = self.field.boundary_half_length - 0.1
        bound_y = self.field.boundary_half_width - 0.1
        for i in range(world.n_robots):
            x, y, th = world.robots[i, 0:3]
            dx, dy = x - bx, y - by
            d = math.hypot(dx, dy)
            need = d_min + float(world.radius[i]) + 0.02
            if d < need:
                if d < 1e-6:
                    dx, dy, d = 0.0, 1.0, 1.0
                # push out radially; if that leaves the field, go the other way along y
                nx, ny = bx + dx / d * need, by + dy / d * need
                if abs(nx) > bound_x or abs(ny) > bound_y:
                    nx, ny = bx - dx / d * need, by - dy / d * need
                world.place_robot(i, min(max(nx, -bound_x), bound_x), min(max(ny, -bound_y), bound_y), th)

    # ----------------------------------------------------------------------------------------- update
    def update(self, world: PhysicsWorld) -> list[str]:
        """Apply the rules after one control step. Returns the events of this step (e.g. ``"goal_blue"``)."""
        events: list[str] = []
        self.events = events
        if self.match_over:
            return events
        time = world.time
        cfg = self.config
        s = self._state
        dt = world.dt

        # ---- clock
        if self._break_until is not None:
            if time + 1e-9 >= self._break_until:
                self._break_until = None
                self._start_second_half(world, time)
                events.append("second_half")
            return events
        left = self._time_left - dt
        if left <= 1e-9:
            if s.stage is Stage.NORMAL_FIRST_HALF:
                events.append("half_time")
                swap = cfg.swap_sides_at_half
                self._time_left = cfg.half_time_s
                self._state = replace(
                    s,
                    stage=Stage.NORMAL_HALF_TIME,
                    stage_time_left=cfg.half_time_s,
                    blue_on_positive_half=(not s.blue_on_positive_half) if swap else s.blue_on_positive_half,
                )
                self._set_command(RefereeCommand.HALT, time, ball_in_play=False)
                self._pending = None
                if cfg.half_time_s > 0:
                    self._break_until = time + cfg.half_time_s
                else:
                    self._start_second_half(world, time)
                    events.append("second_half")
                return events
            self._time_left = 0.0
            self._state = replace(s, stage=Stage.POST_GAME, stage_time_left=0.0)
            self._set_command(RefereeCommand.HALT, time, ball_in_play=False, last_event="full_time")
            self.match_over = True
            events.append("full_time")
            return events
        self._time_left = left

        # ---- pending restart after STOP
        if self._pending is not None:
            at, kind, team, spot = self._pending
            if cfg.foul_attacker_in_area:
                self._check_area_distance(world, events, time)
            if time + 1e-9 >= at:
                self._pending = None
                self._do_restart(world, kind, team, spot, time)
            return events

        bx, by = float(world.ball[0]), float(world.ball[1])
        command = s.command

        # ---- kickoff preparation → normal start
        if command.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY"):
            wait = cfg.prepare_kickoff_s if command.kind == "PREPARE_KICKOFF" else cfg.prepare_penalty_s
            if time - self._command_start + 1e-9 >= wait:
                self._set_command(RefereeCommand.NORMAL_START, time, ball_in_play=False)
                self._restart_spot = (bx, by)
            return events

        if command not in _RUNNING:
            return events

        # ---- ball in play after a kickoff or free kick
        if not s.ball_in_play:
            moved = math.hypot(bx - self._restart_spot[0], by - self._restart_spot[1])
            if moved >= cfg.in_play_distance or time - self._command_start >= cfg.in_play_timeout_s:
                self._state = s = replace(s, ball_in_play=True, designated_position=None)
                self._anchor, self._anchor_time = (bx, by), time
                self._kicking = None
            elif self._kicking is not None:
                self._check_kick_distance(world, events, bx, by, command.kind == "NORMAL_START")
            if cfg.foul_attacker_in_area and command.kind == "DIRECT_FREE":
                self._check_area_distance(world, events, time)

        # ---- goals
        f = self.field
        rb = world.config.ball_radius
        if abs(bx) > f.half_length + rb and abs(by) < f.goal_width / 2:
            # the goal at +x is defended by the team on the positive half
            defender = Team.BLUE if (bx > 0) == s.blue_on_positive_half else Team.YELLOW
            scorer = defender.opponent
            if scorer is Team.BLUE:
                self._state = replace(s, score_blue=s.score_blue + 1, last_event="goal_blue")
            else:
                self._state = replace(s, score_yellow=s.score_yellow + 1, last_event="goal_yellow")
            events.append(f"goal_{scorer.value}")
            self._set_command(RefereeCommand.STOP, time, ball_in_play=False)
            self._stoppage_start, self._near_area = time, set()
            self._pending = (time + cfg.stop_after_goal_s, "kickoff", defender, (0.0, 0.0))
            return events

        # ---- ball beyond the boundary walls: cannot happen in play, but if the physics ever lets it
        # through, restart rather than leave the ball lost
        if abs(bx) > f.boundary_half_length + f.goal_depth + 0.1 or abs(by) > f.boundary_half_width + 0.1:
            self._stop_for_restart(events, "ball_escaped", "force_start", None, bx, by, time)
            return events

        # ---- ball out of the field (fields without walls)
        if not f.walls and (abs(bx) > f.half_length + rb or abs(by) > f.half_width + rb):
            toucher = world.last_touch
            if toucher >= 0:
                free_team = self.team_of(toucher).opponent
            else:
                # nobody touched it: the team defending that end gets the ball
                free_team = Team.BLUE if (bx > 0) == s.blue_on_positive_half else Team.YELLOW
            self._stop_for_restart(events, "ball_out", "free_kick", free_team, bx, by, time)
            return events

        # ---- optional fouls
        if cfg.fouls_enabled:
            foul = self._judge_fouls(world, events, s.ball_in_play)
            if foul is not None:
                event, kind, team, (fx, fy) = foul
                self._stop_for_restart(events, event, kind, team, fx, fy, time)
                return events

        # ---- no progress
        if cfg.no_progress_s is not None:
            if math.hypot(bx - self._anchor[0], by - self._anchor[1]) > cfg.no_progress_radius:
                self._anchor, self._anchor_time = (bx, by), time
            elif time - self._anchor_time >= cfg.no_progress_s:
                self._stop_for_restart(events, "no_progress", "force_start", None, bx, by, time)
        return events

    def _check_kick_distance(self, world: PhysicsWorld, events: list[str], bx: float, by: float, kickoff: bool) -> None:
        """Until a kickoff or free kick is in play the other team keeps off: at a kickoff in its own half and
        out of the centre circle, at a free kick ``stop_distance`` from the ball (its edge, with 5 cm of
        slack: the referee's own placement leaves 2 cm). A robot that breaks it is reported once per restart
        as ``defender_too_close_<its team>`` (the league's DEFENDER_TOO_CLOSE_TO_KICK_POINT foul); play goes
        on."""
        kicking = self._kicking
        assert kicking is not None
        other = kicking.opponent
        lo, hi = (self.n_blue, world.n_robots) if other is Team.YELLOW else (0, self.n_blue)
        sign = self.team_sign(other)  # +1: `other` defends −x, its half is x < 0
        for i in range(lo, hi):
            if i in self._too_close:
                continue
            x, y = float(world.robots[i, 0]), float(world.robots[i, 1])
            r = float(world.radius[i])
            d = math.hypot(x - bx, y - by)
            if kickoff:
                close = d < self.field.center_circle_radius + r - 0.01 or sign * x > r + 0.01
            else:
                close = d - r < self.config.stop_distance - 0.05
            if close:
                self._too_close.add(i)
                events.append(f"defender_too_close_{other.value}")

    def _check_area_distance(self, world: PhysicsWorld, events: list[str], time: float) -> None:
        """During a stoppage and a free kick not yet in play every robot keeps 0.2 m from the other team's
        defense area, after a grace of 2 s; a robot that does not is reported once per stoppage as
        ``attacker_too_close_to_defense_area_<its team>`` (the league's foul of that name; play goes on, as
        for the league's fouls of the team not taking the restart)."""
        if time - self._stoppage_start < 2.0 - 1e-9:
            return
        for i in range(world.n_robots):
            if i in self._near_area:
                continue
            team = self.team_of(i)
            r = float(world.radius[i]) + 0.2
            if self._area_overlap(float(world.robots[i, 0]), float(world.robots[i, 1]), r, team.opponent):
                self._near_area.add(i)
                events.append(f"attacker_too_close_to_defense_area_{team.value}")

    def _stop_for_restart(
        self, events: list[str], event: str, kind: str, team: Team | None, bx: float, by: float, time: float
    ) -> None:
        """STOP now; after ``stop_before_restart_s`` the restart ``kind`` near where the ball is."""
        self._stoppage_start, self._near_area = time, set()
        spot = self.restart_position(bx, by)
        if kind == "penalty":
            assert team is not None
            spot = self.penalty_mark(team.opponent)
        self._state = replace(self._state, last_event=event)
        events.append(event)
        self._set_command(RefereeCommand.STOP, time, ball_in_play=False, designated_position=spot)
        self._pending = (time + self.config.stop_before_restart_s, kind, team, spot)

    def _do_restart(
        self, world: PhysicsWorld, kind: str, team: Team | None, spot: tuple[float, float], time: float
    ) -> None:
        if kind == "kickoff":
            assert team is not None
            if self.config.place_robots:
                self._place_kickoff(world, team)
            else:
                world.place_ball(0.0, 0.0)
            self._announce_kickoff(team, time)
        elif kind == "penalty":
            assert team is not None
            mark = self.penalty_mark(team.opponent)
            world.place_ball(*mark)
            if self.config.place_robots:
                self._place_penalty(world, team, mark)
            self._kicking, self._too_close = None, set()
            self._set_command(
                RefereeCommand.for_team("PREPARE_PENALTY", team), time, ball_in_play=False, designated_position=mark
            )
        else:
            world.place_ball(*spot)
            if self.config.place_robots:
                self._clear_ball_surroundings(world, *spot)
            if kind == "free_kick":
                assert team is not None
                self._kicking, self._too_close = team, set()
                self._set_command(
                    RefereeCommand.for_team("DIRECT_FREE", team), time, ball_in_play=False, designated_position=spot
                )
            else:
                self._set_command(RefereeCommand.FORCE_START, time, ball_in_play=True, designated_position=None)
        self._restart_spot = (float(world.ball[0]), float(world.ball[1]))
        self._anchor, self._anchor_time = self._restart_spot, time
        self._reset_foul_state(world)

    def _announce_kickoff(self, team: Team, time: float) -> None:
        self._kicking, self._too_close = team, set()
        self._set_command(
            RefereeCommand.for_team("PREPARE_KICKOFF", team), time, ball_in_play=False, designated_position=(0.0, 0.0)
        )

    def _start_second_half(self, world: PhysicsWorld, time: float) -> None:
        self._time_left = self.config.half_duration_s
        self._state = replace(self._state, stage=Stage.NORMAL_SECOND_HALF, stage_time_left=self._time_left)
        second = self._first_kickoff.opponent
        self._do_restart(world, "kickoff", second, (0.0, 0.0), time)

    def award(self, world: PhysicsWorld, kind: str, team: Team, spot: tuple[float, float] | None = None) -> None:
        """Stop play now and restart it with ``kind`` for ``team`` after ``stop_before_restart_s`` of STOP, as
        if a foul had been called: ``"penalty"`` (the ball on the mark in front of the other team's goal) or
        ``"free_kick"`` (at ``spot``, default where the ball is, placed as for a ball out). For scenarios,
        tests and decisions a human referee would make; the state's ``last_event`` says
        ``awarded_<kind>_<team>`` (no step event: it happens between steps).

        Raises:
            ValueError: for another kind, or when the match is over.
        """
        if kind not in ("penalty", "free_kick"):
            raise ValueError(f"kind: expected 'penalty' or 'free_kick', got {kind!r}")
        if self.match_over:
            raise ValueError("the match is over: nothing to award")
        x, y = (float(world.ball[0]), float(world.ball[1])) if spot is None else (float(spot[0]), float(spot[1]))
        self._break_until = None
        self._stop_for_restart([], f"awarded_{kind}_{team.value}", kind, team, x, y, world.time)

    # ----------------------------------------------------------------------------------------- penalties
    def penalty_mark(self, defending: Team) -> tuple[float, float]:
        """The penalty mark in front of ``defending``'s goal (league frame, m)."""
        f = self.field
        d = self.config.penalty_mark_distance
        d = f.defense_depth + 0.25 if d is None else d
        d = min(d, f.length - 0.1)
        goal_x = f.half_length if self._state.defends_positive_x(defending) else -f.half_length
        return (goal_x - math.copysign(d, goal_x), 0.0)

    def _goalie_index(self, team: Team, world: PhysicsWorld) -> int:
        """World index of ``team``'s goalie (−1 when its id is not on the field)."""
        s = self._state
        if team is Team.BLUE:
            k, lo, n = s.blue_goalie, 0, self.n_blue
        else:
            k, lo, n = s.yellow_goalie, self.n_blue, world.n_robots - self.n_blue
        return lo + k if 0 <= k < n else -1

    def _place_penalty(self, world: PhysicsWorld, kicking: Team, mark: tuple[float, float]) -> None:
        """The kicker (the kicking team's robot nearest the mark, not its goalie) just behind the ball (1 cm
        from touching it) facing the goal, the defending goalie on its goal line, everyone else
        ``penalty_behind`` behind the ball (moved straight back, then along y until no robot overlaps)."""
        f, rb = self.field, world.config.ball_radius
        mx, my = mark
        toward = math.copysign(1.0, mx)  # the direction from the field into the defended goal
        defending = kicking.opponent
        kick_goalie, def_goalie = self._goalie_index(kicking, world), self._goalie_index(defending, world)
        lo, hi = (0, self.n_blue) if kicking is Team.BLUE else (self.n_blue, world.n_robots)
        field_players = [i for i in range(lo, hi) if i != kick_goalie] or list(range(lo, hi))
        placed: list[tuple[float, float, float]] = [(mx, my, rb)]
        bound_x = f.half_length - 0.1
        bound_y = f.half_width - 0.1

        def put(i: int, x: float, y: float, th: float) -> None:
            r = float(world.radius[i])
            x = min(max(x, -bound_x), bound_x)
            for k in range(200):  # y offsets 0, +s, -s, +2s, ... until free
                step = (k + 1) // 2 * (2 * r + 0.03) * (1 if k % 2 else -1)
                yy = y + step
                if abs(yy) > bound_y:
                    continue
                if all(math.hypot(x - px, yy - py) >= r + pr + 0.005 for px, py, pr in placed):
                    y = yy
                    break
            placed.append((x, y, r))
            world.place_robot(i, x, y, th)

        facing_goal = 0.0 if toward > 0 else math.pi
        kicker = -1
        if field_players:
            kicker = min(field_players, key=lambda i: math.hypot(world.robots[i, 0] - mx, world.robots[i, 1] - my))
            put(kicker, mx - toward * (float(world.radius[kicker]) + rb + 0.01), my, facing_goal)
        if def_goalie >= 0:
            put(
                def_goalie,
                toward * (f.half_length - float(world.radius[def_goalie]) - 0.02),
                0.0,
                facing_goal + math.pi,
            )
        limit = mx - toward * self.config.penalty_behind
        for i in range(world.n_robots):
            if i in (kicker, def_goalie):
                continue
            x, y, th = (float(v) for v in world.robots[i, 0:3])
            if toward * (x - limit) > 0:  # nearer the goal than the line behind the ball
                x = limit - toward * float(world.radius[i])
            put(i, x, y, th)

    # ----------------------------------------------------------------------------------------- fouls
    def _reset_foul_state(self, world: PhysicsWorld) -> None:
        n = world.n_robots
        self._contact_from = np.full((n, 2), np.nan)
        self._kicks_seen = world.kicks
        self._pairs_touching = self._robot_contacts(world)[0]
        self._velocity_before = world.robots[:, 3:5].copy()

    def _robot_contacts(self, world: PhysicsWorld) -> tuple[np.ndarray, np.ndarray]:
        """(blue × yellow matrix of robots in contact, their centre distances)."""
        nb, p = self.n_blue, world.robots[:, 0:2]
        gap = np.hypot(p[:nb, None, 0] - p[None, nb:, 0], p[:nb, None, 1] - p[None, nb:, 1])
        reach = world.radius[:nb, None] + world.radius[None, nb:] + 0.005
        return gap < reach, gap

    def _area_overlap(self, x: float, y: float, r: float, own_team: Team) -> bool:
        """True when a disc of radius ``r`` at (x, y) reaches into ``own_team``'s defense area."""
        f = self.field
        if self._state.defends_positive_x(own_team):
            x0, x1 = f.half_length - f.defense_depth, f.half_length
        else:
            x0, x1 = -f.half_length, -f.half_length + f.defense_depth
        hw = f.defense_width / 2
        dx = max(x0 - x, 0.0, x - x1)
        dy = max(-hw - y, 0.0, y - hw)
        return dx * dx + dy * dy < r * r

    def _judge_fouls(
        self, world: PhysicsWorld, events: list[str], in_play: bool
    ) -> tuple[str, str, Team, tuple[float, float]] | None:
        """The first optional foul of this step as (event, restart kind, team to restart, spot), or None.
        Also reports drawn crashes (no stoppage) into ``events``."""
        cfg = self.config
        rob, ball = world.robots, world.ball
        bx, by = float(ball[0]), float(ball[1])
        touching = world.touching
        foul: tuple[str, str, Team, tuple[float, float]] | None = None

        # ball contacts: defense areas and dribbling
        idx = np.flatnonzero(touching)
        contact = self._contact_from
        if cfg.max_dribble_distance is not None:
            lost = ~touching & ~np.isnan(contact[:, 0])
            contact[lost] = np.nan
        for i in idx:
            i = int(i)
            team = self.team_of(i)
            x, y, r = float(rob[i, 0]), float(rob[i, 1]), float(world.radius[i])
            if cfg.max_dribble_distance is not None:
                if np.isnan(contact[i, 0]):
                    contact[i] = (bx, by)
                elif in_play and math.hypot(bx - contact[i, 0], by - contact[i, 1]) > cfg.max_dribble_distance:
                    start = (float(contact[i, 0]), float(contact[i, 1]))
                    contact[i] = (bx, by)
                    foul = foul or (f"dribbled_too_far_{team.value}", "free_kick", team.opponent, start)
            if not in_play or foul is not None:
                continue
            if cfg.foul_defender_in_area and i != self._goalie_index(team, world) and self._area_overlap(x, y, r, team):
                foul = (f"defender_in_defense_area_{team.value}", "penalty", team.opponent, (bx, by))
            elif cfg.foul_attacker_in_area and self._area_overlap(x, y, r, team.opponent):
                foul = (f"attacker_in_defense_area_{team.value}", "free_kick", team.opponent, (bx, by))

        # kick speed
        if world.kicks != self._kicks_seen:
            self._kicks_seen = world.kicks
            k = world.kicker
            if (
                in_play
                and foul is None
                and cfg.max_ball_speed is not None
                and k >= 0
                and math.hypot(float(ball[2]), float(ball[3])) > cfg.max_ball_speed
            ):
                team = self.team_of(k)
                foul = (
                    f"kicked_too_fast_{team.value}",
                    "free_kick",
                    team.opponent,
                    (float(rob[k, 0]), float(rob[k, 1])),
                )

        # crashes between robots of different teams, judged on the velocities before the contact
        if cfg.crash_speed is not None:
            nb, p = self.n_blue, rob[:, 0:2]
            now, gap = self._robot_contacts(world)
            onset = now & ~self._pairs_touching
            self._pairs_touching = now
            if in_play and onset.any():
                v = self._velocity_before
                for a, b in zip(*np.nonzero(onset)):
                    i, j = int(a), nb + int(b)
                    d = max(float(gap[a, b]), 1e-9)
                    ux, uy = (p[j, 0] - p[i, 0]) / d, (p[j, 1] - p[i, 1]) / d
                    closing = (v[i, 0] - v[j, 0]) * ux + (v[i, 1] - v[j, 1]) * uy
                    if abs(closing) <= cfg.crash_speed:
                        continue
                    si, sj = math.hypot(*v[i]), math.hypot(*v[j])
                    if abs(si - sj) < 0.3:
                        events.append("crash_drawn")
                        continue
                    k = i if si > sj else j
                    team = self.team_of(k)
                    spot = (float(p[i, 0] + p[j, 0]) / 2, float(p[i, 1] + p[j, 1]) / 2)
                    foul = foul or (f"crash_{team.value}", "free_kick", team.opponent, spot)
            self._velocity_before = rob[:, 3:5].copy()
        return foul

    # ----------------------------------------------------------------------------------------- motion rules
    def motion_limits(self) -> tuple[float | None, bool]:
        """(speed cap in m/s or None, kicks allowed) for the current command: HALT stops everyone, STOP caps
        the speed and forbids kicks, PREPARE_KICKOFF / PREPARE_PENALTY forbid kicks until NORMAL_START."""
        command = self._state.command
        if not self.config.enforce_stop:
            return None, True
        if command is RefereeCommand.HALT:
            return 0.0, False
        if command is RefereeCommand.STOP:
            return self.config.stop_speed, False
        if command.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY"):
            return None, False  # the kick waits for NORMAL_START
        return None, True
