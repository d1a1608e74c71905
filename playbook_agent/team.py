"""``PlaybookTeam``: the whole CMDragons'02 stack as a team policy (paper figure 2).

Every control period: the env's raw frames → the tracker (through the latency, with our sent commands) →
the team-frame world model → possession and the referee's game state → the play selector keeps the running
play or picks an applicable one by weight → the play executor assigns roles and ticks tactics (the goalie
outside the play) → each request through Nav2Point (ERRT, velocity check) and Go2Point → actions.

Referee rules: HALT stops everyone; during STOP and the opponents' restarts every robot keeps 0.6 m from the
ball below 1.4 m/s and nobody kicks (the env enforces kick rules too). Goals, penalties and free kicks are
credited to the responsible play (SPEC §14); per-play statistics are kept in :attr:`PlaybookTeam.stats`.

Usable in a plain PettingZoo loop (observation mode ``"frames"``) and as ``ssl-soccer match --blue playbook``.
"""

from __future__ import annotations

import functools
import math
from collections import defaultdict
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from playbook_agent.evaluation import PossessionTracker
from playbook_agent.motion import MotionTarget
from playbook_agent.plays.executor import ExecutorConfig, PlayExecutor
from playbook_agent.plays.predicates import GameState, PredicateState
from playbook_agent.plays.selector import PlaySelector, SelectorConfig
from playbook_agent.skills import KickConfig, MotionRequest
from playbook_agent.tactics import Tactic, TacticContext, make_tactic
from playbook_agent.tactics.controller import DEFAULT_CLOSE_RANGE, RobotController
from playbook_agent.tactics.defense import DefenseConfig, legal_field_point
from playbook_agent.world import (
    WorldModel,
    WorldModelBuilder,
    default_tracker_config,
    frames_view,
    goalie_ids,
    keeps_away,
)
from sslenv.field import FieldGeometry
from sslenv.policies.base import TeamContext
from sslenv.tracking import TrackerConfig
from sslenv.types import RefereeCommand

__all__ = [
    "PlaybookTeam",
    "DEFAULT_PLAYBOOK",
    "LEAGUE_AREA_MARGIN",
    "STOPPAGE_AREA_DISTANCE",
    "grown_defense_areas",
    "off_their_area",
    "playbook_team_factory",
]


BETWEEN_FRAMES = ("follow", "replan", "hold")
"""What a control step without new vision does (``PlaybookTeam(between_frames=...)``)."""


def _default_playbook(package_dir: Path) -> Path:
    """The shipped ``default.plb``: ``plays/`` at the top of the source tree (a checkout, an editable install),
    else the copy a wheel installs as the data package ``playbook_agent.book`` (``setup.py``)."""
    source = package_dir.parent / "plays" / "default.plb"
    return source if source.is_file() else package_dir / "book" / "default.plb"


DEFAULT_PLAYBOOK = _default_playbook(Path(__file__).resolve().parent)
LEAGUE_AREA_MARGIN = 0.10  # m our field robots keep from the defense areas when the referee judges them
STOPPAGE_AREA_DISTANCE = 0.2  # m every robot keeps from the other team's defense area in a stoppage (league rule)
_KEEP_AWAY = 0.6
_STOP_SPEED = 1.4

# run when no play of the playbook applies; not part of the selection, never credited
FALLBACK_PLAY = """
PLAY Fallback (no play applies)
APPLICABLE offense
APPLICABLE defense
TIMEOUT 5
ROLE 1 active_def
ROLE 2 block 300 700 1
ROLE 3 block 300 700 -1
ROLE 4 position_for_loose_ball { C { A -500 0 } 500 }
ROLE 5 mark 1
"""


def grown_defense_areas(field: FieldGeometry, margin: float) -> FieldGeometry:
    """``field`` with both defense areas ``margin`` (m) deeper and ``2 * margin`` wider — the field the team
    plans on, so every keep-out (navigation, ball skills, positions) stays that much clear of the real areas."""
    if margin == 0.0:
        return field
    return replace(field, defense_depth=field.defense_depth + margin, defense_width=field.defense_width + 2 * margin)


def off_their_area(x: float, y: float, field: FieldGeometry, clearance: float) -> tuple[float, float]:
    """``(x, y)`` moved out of the opponents' defense area (the rectangle at +x, team frame) grown by
    ``clearance`` (m) on its front and sides, to the nearer edge; unchanged when outside it (our area's
    :func:`~playbook_agent.tactics.defense.legal_field_point`, mirrored)."""
    mx, my = legal_field_point(-x, -y, field, clearance)
    return -mx, -my


class PlaybookTeam:
    """The playbook team (see the module docstring).

    Args:
        context: The team's context.
        playbook: A ``.plb`` path, a loaded playbook (plays and weights), or None for the shipped default.
        seed: Seed of the selector, the planners and region sampling.
        tracker_config: Tracker parameters (default: matched to the context's control period).
        executor: Executor parameters.
        selector: Selector parameters.
        weights: A JSON weights file to load (and ``opponent`` its entry) before the first play.
        opponent: The opponent's name for saved weights.
        opponent_model: Collect an :class:`~playbook_agent.opponent_model.OpponentModel` during play and use it
            (SPEC §15): its summary, refreshed every ``model_period_s``, feeds the ``opp_*`` predicates and the
            model's tactics through ``ctx.opponent``, and its estimate of the opponents' top speed and
            acceleration replaces the default robot model in pass-safety and intercept estimates. ``True`` makes
            a fresh model (or loads ``model_dir``'s file for ``opponent``); an ``OpponentModel`` is used as given.
        model_dir: A directory the model is loaded from (if a file for ``opponent`` is there) and saved to by
            :meth:`save_model`.
        model_period_s: How often the summary is recomputed (s).
        navigation: Keyword arguments for every robot's :class:`~playbook_agent.navigation.Nav2Point` (e.g.
            ``{"reuse_path": 0, "unreachable_budget": None}`` for the paper's replanning every frame).
        decide: ``"vision"`` (default): the team decides — play, roles, tactics, ERRT — on control steps that
            bring new vision frames (or a new referee command), as the 2002 system ran once per camera frame;
            the steps in between resend the last decision's commands or steer along it (see
            ``between_frames``). ``"every_step"``: decide on every control step.
        motion: ``"paper"`` (Nav2Point and Go2Point) or ``"point"``, an ablation that drives every request
            straight to its target with the baseline teams' point controller (see
            :mod:`playbook_agent.tactics.controller`); registered as the team ``playbook-point``.
        close_range: Within this distance of its target (m) a robot drives straight at it without giving way to
            other robots (:mod:`playbook_agent.tactics.controller`); None plans every request to the end (the
            2002 behaviour; for real robots under the league's crash rules).
        ball_in_own_area: A field robot playing the ball (kick, steal, clear, collect, dribble) may go into our
            own defense area (its other moves keep out) — legal while the optional defender-in-area foul is off
            (SPEC §5). False (the default) keeps every field robot out, the league's rule. Not a measurable gain:
            50 games against ``scripted`` (seeds 0–49, 2 × 60 s) went 8 / 16 / 26, goals 26 : 57, against
            10 / 18 / 22, 37 : 63 without (paired −0.10 goals per game, 95 % −0.60 to +0.40).
        between_frames: What a step without new vision does (``decide="vision"``). ``"hold"`` (the default
            since the twenty-sixth session): one command per camera frame, as the 2002 system sent them —
            every controller plans its command for the camera period (``context.vision_dt``, in whole control
            periods: :attr:`command_period`), and the steps in between resend it without updating the world
            model (not while a keep-away rule holds: those steps are decided; without a known camera period
            this is ``"follow"``). ``"follow"`` lets the robots in transit read their command off the Go2Point
            profiles of the last decision (robots playing the ball, at the end of a move or whose command the
            velocity check replaced plan again), ``"replan"`` re-runs Go2Point for every robot from the
            predicted state; both run the velocity check again on the predicted world. Measured (150 and 100
            games of 2 min against ``scripted``, fresh seeds 430–579 and 430–529, paired by seed; twenty-sixth
            session): holding for 1.2× the speed, **+0.02 goals per game (−0.32 to +0.36)** against
            ``"follow"``; holding a command planned for one control period instead (half the acceleration
            and braking) lost 1.02 goals per game (−1.34 to −0.70). ``"follow"`` against ``"replan"`` (50
            games, seeds 0–49): −0.02 (−0.52 to +0.48) in 12 % less time; following the ball players too
            scored 0.32 goals per game fewer (−0.60 to −0.04).
        model_plays_first: Among the applicable plays, choose from those written for a finding of the opponent
            model (an ``opp_*`` predicate other than ``opp_model_ready`` in their APPLICABLE) when there are
            any — a response to this opponent before the general plays. Only matters with the model on.
        keep_weights: True (default): the play weights are kept from episode to episode (what the team learned
            about its opponent, as the opponent model is). False: every :meth:`reset` puts them back to where
            they started (the playbook's, or the loaded ``weights``) and reseeds the selector with the
            episode's seed, so the weights adapt within a game only, as in the paper, and a game depends on
            its seed alone — not on the games before it. The opponent model, if any, is kept either way.
        give_way_to_teammates: False (the default since 2026-12-24): our robots give way to opponents only —
            ERRT, the velocity check and the close-range test leave our other robots out, and teammates that
            meet push each other. True: the 2002 behaviour, our robots plan round each other and the velocity
            check keeps them apart (``ssl-soccer run --backend real`` plans that way, with no close range).
            Measured (docs/benchmarks.md, issue 6, twenty-fifth session; 150 games of 2 min against
            ``scripted``, fresh seeds 200–349, paired by seed): 46 / 53 / 51, goals 115 : 117 against
            27 / 44 / 79, 86 : 170 giving way — **+0.55 goals per game (95 % +0.27 to +0.82)**, ahead in each
            block of 50. (The thirteenth session's 50 games on seeds 0–49 had measured no gain, −0.02.)
        area_margin: How far (m) our field robots keep from both defense areas, beyond the robot radius every
            keep-out already allows for: the team plans on a field whose areas are this much deeper and
            ``2 * area_margin`` wider (:func:`grown_defense_areas`; the goalie, clearing the ball from our
            area, takes the grown one as its own). None (default): :data:`LEAGUE_AREA_MARGIN` (0.10 m) when
            ``context.defense_area_fouls`` (the referee penalises a defender touching the ball from inside its
            area, ``--fouls``), else 0. Measured under the league fouls against ``scripted`` (12 games, seeds
            0–11): 19 penalty kicks given away with no margin, 9 with 0.05 m, 6 with 0.10 m; over 50 games
            (seeds 0–49) 42 / 6 / 2, 176 : 49 with 0.10 m against 37 / 6 / 7, 136 : 53 without (README, referee).
            With ``context.defense_area_fouls`` the team also keeps every robot not playing the ball
            :data:`STOPPAGE_AREA_DISTANCE` (0.2 m) plus the margin from *their* area during STOP and free kicks
            not yet in play (:func:`off_their_area`; not at kickoffs and penalties), as the rules ask.
        wait_out_of_area: With ``context.defense_area_fouls``, a field robot kicking a ball it cannot line up
            for within 90° of the aim outside our (grown) area waits outside facing it instead of lining up
            from up-field to push it back toward our goal line (``TacticContext.strict_areas``). Off by default:
            50 games ``--fouls`` against ``scripted`` (seeds 0–49) 37 / 5 / 8, 154 : 55 with it against
            43 / 2 / 5, 162 : 46 without (paired −0.34 goals per game, −1.19 to +0.51), penalties given away
            30 against 37; forced on in games without fouls (a scratch patch, 50 games against ``scripted``)
            it conceded 65 goals against 47, paired −0.76 (−1.42 to −0.10): the ball left beside our area goes
            to their attacker (docs/benchmarks.md, twenty-third session).
        ball_motion: ``"paper"`` (default): the robot playing the ball (a kick, the dribbler, no keep-out round
            the ball) is driven as every other robot, by Nav2Point and Go2Point; ``"point"``: by the point
            controller of the ``motion="point"`` ablation, straight at the skill's target (registered as the
            team ``playbook-ballpoint``). Measured (docs/benchmarks.md, issue 6; 2 min games against
            ``scripted``, paired by seed): on the 2002 field, fresh seeds 430–579 45 / 61 / 44, goals 99 : 101
            against 40 / 48 / 62, 102 : 144, **+0.27 goals per game (95 % −0.00 to +0.53)**, and fresh seeds
            660–809 45 / 51 / 54, 91 : 115 against 38 / 39 / 73, 100 : 169, **+0.30 (−0.04 to +0.64)** —
            nearly all of it in goals against; but on division B (100 games, seeds 810–909) 41 / 43 / 16,
            76 : 44 against 49 / 41 / 10, 84 : 30, **−0.22 (−0.48 to +0.04)**, and against the ball-chaser
            (80 games) −0.12 (−0.71 to +0.46). Not the default: the gain does not carry to the larger field.
        defense_motion: How the defense tactics' robots (goalie, block, mark, defend point, line and lane:
            ``MotionRequest.defends``) are driven: ``"point"`` (the default since the thirtieth session) by
            the point controller of the ``motion="point"`` ablation, straight at their spots; ``"paper"`` as
            every other robot, by Nav2Point (ERRT, the velocity check) and Go2Point — the 2002 stack,
            registered as ``playbook-defpaper``; ``"direct"`` straight at their spots under Go2Point (no ERRT,
            no velocity check). A deviation from the paper, measured: the defence spots move with the ball
            every frame, and the point controller's immediate turn and proportional arrival hold them where
            Go2Point's time-optimal stop at each frame's spot lags; long shots from about 2 m beat a goalie or
            blocker a centimetre short of its line. A defence request whose straight line crosses a defense
            area it avoids still goes through the planner. Against ``scripted`` (2 min games, paired by seed
            with ``"paper"``), fresh seeds 1060–1209: 41 / 62 / 47, goals 111 : 114 against 44 / 38 / 68,
            116 : 147, **+0.19 goals per game (95 % −0.11 to +0.49)**; before that area guard +0.27 (−0.03 to
            +0.57) on those seeds and +0.22 (−0.08 to +0.52) on seeds 910–1059. Division B (seeds 810–869)
            +0.00, the ball-chaser (80 games) −0.10 (−0.81 to +0.61) (docs/benchmarks.md, thirtieth session).
        turn: How Go2Point times a turn: ``"with_translation"`` (default; SPEC §8, the 2002 rule: the turn
            ends with the move, at the least angular acceleration that does so) or ``"fastest"`` (the
            time-optimal turn: a robot faces where its tactic asks at once). Measured (docs/benchmarks.md,
            twenty-eighth session; 2 min games against ``scripted``, paired by seed): +0.01 goals per game over
            150 games on the 2002 field (−0.28 to +0.31), +0.05 over 60 on division B (−0.24 to +0.34) — not the
            default (for a robot driven straight at its spot the turn was worth +0.29).
        approach_gain: Go2Point's proportional final approach (:attr:`Go2PointConfig.approach_gain`, 1/s); None
            (default): time-optimal to the end, as in 2002.
        drive_limited: With ``between_frames="hold"``, each held command asks for no more change of velocity than
            the drive gets over the camera period without losing traction in its last control period
            (:attr:`Go2PointConfig.drive_period` = the control period). False: the plan's change over the camera
            period, which the drive cannot follow without slipping.
        kick: The kick skill's parameters for every ball tactic and the goalie's clear
            (:class:`~playbook_agent.skills.KickConfig`); None: its defaults. ``playbook-meet`` is the team
            with ``KickConfig(meet_coming=True)``.
        meet_swarm: With the opponent model on, while it finds that they send two or more robots to the ball
            (``opp_swarms_ball``), the kick skill meets a ball rolling at the robot on its dribbler
            (``kick`` with ``meet_coming=True``) instead of lining up round it while their pressers close in;
            the team's own ``kick`` otherwise. No effect without the model. Measured against ``swarm``
            (docs/benchmarks.md, thirty-seventh session): +0.13 goals per game over 150 games paired with the
            plain team's stored games, +0.03 (−0.31 to +0.37) over 100 fresh games side by side; neither
            significant, where the model's team had been 0.11 behind.
        defense: The defence tactics' parameters for this team (goalie, block, mark, defend …:
            :class:`~playbook_agent.tactics.defense.DefenseConfig`); None: the module's defaults. A tactic
            takes them in every frame it is ticked or costed, so two teams in one process can differ.
    """

    observation = "frames"

    def __init__(
        self,
        context: TeamContext,
        playbook: Any = None,
        seed: int = 0,
        tracker_config: TrackerConfig | None = None,
        executor: ExecutorConfig | None = None,
        selector: SelectorConfig | None = None,
        weights: str | Path | None = None,
        opponent: str = "default",
        decide: str = "vision",
        opponent_model: Any = False,
        model_dir: str | Path | None = None,
        model_period_s: float = 1.0,
        navigation: dict[str, Any] | None = None,
        motion: str = "paper",
        close_range: float | None = DEFAULT_CLOSE_RANGE,
        ball_in_own_area: bool = False,
        wait_out_of_area: bool = False,
        between_frames: str = "hold",
        model_plays_first: bool = False,
        keep_weights: bool = True,
        give_way_to_teammates: bool = False,
        area_margin: float | None = None,
        ball_motion: str = "paper",
        defense_motion: str = "point",
        turn: str = "with_translation",
        approach_gain: float | None = None,
        drive_limited: bool = False,
        kick: KickConfig | None = None,
        meet_swarm: bool = True,
        defense: DefenseConfig | None = None,
    ) -> None:
        from playbook_agent.plays import load_playbook

        if context.action_mode != "velocity":
            raise ValueError(f"PlaybookTeam acts in 'velocity' action mode, not {context.action_mode!r}")
        if area_margin is None:
            area_margin = LEAGUE_AREA_MARGIN if context.defense_area_fouls else 0.0
        if isinstance(area_margin, bool) or not (isinstance(area_margin, (int, float)) and 0.0 <= area_margin <= 0.5):
            raise ValueError(f"area_margin must be a distance in metres from 0 to 0.5 (or None), got {area_margin!r}")
        if decide not in ("vision", "every_step"):
            raise ValueError(f"decide must be 'vision' or 'every_step', got {decide!r}")
        if between_frames not in BETWEEN_FRAMES:
            raise ValueError(f"between_frames must be one of {BETWEEN_FRAMES}, got {between_frames!r}")
        if kick is not None and not isinstance(kick, KickConfig):
            raise TypeError(f"kick must be a playbook_agent.skills.KickConfig (or None), got {type(kick).__name__}")
        self.kick = kick
        if defense is not None and not isinstance(defense, DefenseConfig):
            kind = type(defense).__name__
            raise TypeError(f"defense must be a playbook_agent.tactics.defense.DefenseConfig (or None), got {kind}")
        self.defense = defense
        self.meet_swarm = bool(meet_swarm)
        # the kick parameters while the model finds a swarm (meet_swarm); self._kick_now is what the tactics get
        self._swarm_kick = replace(kick if kick is not None else KickConfig(), meet_coming=True)
        self._kick_now = kick
        self.decide = decide
        self.between_frames = between_frames
        # holding needs the camera period to plan each command for (without it: "follow")
        self._hold = (
            between_frames == "hold"
            and decide == "vision"
            and context.vision_dt is not None
            and context.vision_dt > 1.5 * context.control_dt
        )
        self.model_plays_first = bool(model_plays_first)
        self.context = context
        self.area_margin = float(area_margin)
        # the field our robots plan on: the defense areas grown by the margin (see ``area_margin``)
        self.plan_field = grown_defense_areas(context.field, self.area_margin)
        self.opponent_name = opponent
        self.model_dir = Path(model_dir) if model_dir is not None else None
        self.model_period_s = float(model_period_s)
        self.opponent_model = self._make_model(opponent_model, context, opponent)
        self.opponent_summary: Any = None
        self._summary_time = -math.inf
        if playbook is None or isinstance(playbook, (str, Path)):
            playbook = load_playbook(playbook if playbook is not None else DEFAULT_PLAYBOOK)
        self.playbook = playbook
        self.plays = {p.name: p for p in playbook.plays}
        from playbook_agent.plays import parse_plays

        self.fallback = parse_plays(FALLBACK_PLAY, "<fallback>")[0]
        self.executor_config = executor or ExecutorConfig()
        self.selector = PlaySelector({p.name: w for p, w in zip(playbook.plays, playbook.weights)}, selector, seed)
        if weights is not None:
            self.selector.load(weights, opponent)
        self.keep_weights = bool(keep_weights)
        self._start_weights = dict(self.selector.weights)
        n = context.n_robots
        self._index = {a: i for i, a in enumerate(context.agents)}
        if tracker_config is None:
            tracker_config = default_tracker_config(context.control_dt, context.ball_decel)
        self.world_builder = WorldModelBuilder(context.team, context.field, n, n, tracker_config, context.specs)
        self._controller_options = {
            "navigation": navigation,
            "motion": motion,
            "close_range": close_range,
            # "hold" resends the team's last actions before any controller is asked (see ``act``)
            "between_frames": "follow" if between_frames == "hold" else between_frames,
            "teammates": give_way_to_teammates,
            "ball_motion": ball_motion,
            "defense_motion": defense_motion,
            "turn": turn,
            "approach_gain": approach_gain,
            "drive_period": context.control_dt if drive_limited and self._hold else None,
        }
        self.controllers = self._make_controllers(seed)
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.ball_areas = "none" if ball_in_own_area else "own"
        self.wait_out_of_area = bool(wait_out_of_area)
        self.possession = PossessionTracker()
        self.predicates = PredicateState()
        self.game: GameState | None = None
        self.goalie: Tactic = make_tactic("goalie")
        self.executor: PlayExecutor | None = None
        self.world: WorldModel | None = None
        self.ctx: TacticContext | None = None
        self._sent: np.ndarray | None = None
        self._held: dict[str, np.ndarray] | None = None
        self.requests: dict[int, MotionRequest] = {}
        self._score: tuple[int, int] | None = None
        self._last_command: RefereeCommand | None = None
        self._last_play_command: RefereeCommand | None = None
        self.stats: dict[str, dict[str, float]] = defaultdict(
            lambda: {
                "runs": 0,
                "seconds": 0.0,
                "success": 0,
                "failure": 0,
                "completed": 0,
                "aborted": 0,
                "timeout": 0,
                "goals_for": 0,
                "goals_against": 0,
            }  # fmt: skip
        )

    @property
    def command_period(self) -> float:
        """How long each command is sent for (s): the control period, or with ``between_frames="hold"`` the
        camera period (``context.vision_dt``) in whole control periods — the horizon Go2Point plans each
        command for, so that a held command still accelerates and brakes the robot at its limits."""
        c = self.context
        if not self._hold:
            return c.control_dt
        return max(1, round(c.vision_dt / c.control_dt)) * c.control_dt

    def _make_controllers(self, seed: int) -> list[RobotController]:
        context = self.context
        return [
            RobotController(
                spec,
                self.command_period,
                self.plan_field,
                context.kick_max_speed,
                seed=seed * 16 + i,
                **self._controller_options,
            )
            for i, spec in enumerate(context.specs)
        ]

    # ---------------------------------------------------------------------------------------------- episode

    def reset(self, seed: int | None = None) -> None:
        """A new episode: tracks, play state and planner caches are forgotten; the weights are kept (they are
        what the team learns about its opponent) unless ``keep_weights`` is False."""
        if seed is not None:
            self.seed = seed
            self.rng = np.random.default_rng(seed)
        if not self.keep_weights:
            self.selector.restart(self._start_weights, seed)
        self.world_builder.reset()
        if self.opponent_model is not None:  # its data are kept, like the weights: they describe the opponent
            self.opponent_model.new_episode()
        self._summary_time = -math.inf
        self.possession.reset()
        self.predicates.reset()
        if not self.keep_weights and seed is not None:
            self.controllers = self._make_controllers(seed)  # planners seeded as a new team's would be
        for c in self.controllers:
            c.reset()
        self.goalie = make_tactic("goalie")
        self.executor = None
        self.game = None
        self._sent = None
        self._held = None
        self._score = None
        self._last_command = None
        self._last_play_command = None
        self.world = None

    # ---------------------------------------------------------------------------------------------- opponent model

    def _make_model(self, spec: Any, context: TeamContext, opponent: str) -> Any:
        from playbook_agent.opponent_model import OpponentModel

        if spec is False or spec is None:
            return None
        if isinstance(spec, OpponentModel):
            return spec
        if spec is not True:
            raise TypeError(f"opponent_model must be a bool or an OpponentModel, got {type(spec).__name__}")
        model = OpponentModel(context.field, name=opponent)
        if self.model_dir is not None and model.path_for(self.model_dir).exists():
            return OpponentModel.load(self.model_dir, opponent)
        return model

    def save_model(self, directory: str | Path | None = None) -> Path | None:
        """Save the opponent model (to ``directory``, else ``model_dir``); None without a model or a place."""
        where = directory if directory is not None else self.model_dir
        if self.opponent_model is None or where is None:
            return None
        return self.opponent_model.save(where, self.opponent_name)

    def _observe_opponent(self, world: WorldModel, their_goalie: int | None) -> None:
        from playbook_agent.opponent_model import summarize

        model = self.opponent_model
        model.update(world, their_goalie)
        if world.time - self._summary_time >= self.model_period_s or world.time < self._summary_time:
            self._summary_time = world.time
            self.opponent_summary = summarize(model)
            swarm = self.meet_swarm and self.opponent_summary.predicates()["opp_swarms_ball"]
            self._kick_now = self._swarm_kick if swarm else self.kick

    def _opponent_dynamics(self) -> tuple[float, float]:
        """The opponents' speed and acceleration for estimates: the model's (with 10 % margin) once it is
        confident, else the default robot model's."""
        from playbook_agent.evaluation.ball import ROBOT_ACCEL, ROBOT_MAX_SPEED

        s = self.opponent_summary
        speed, accel = ROBOT_MAX_SPEED, ROBOT_ACCEL
        if s is not None and s.observed_seconds >= s.min_seconds:
            if math.isfinite(s.team.max_speed) and s.team.speed_seconds >= 2.0:
                speed = min(max(1.1 * s.team.max_speed, 0.3), 5.0)
            if math.isfinite(s.team.max_accel) and s.team.accel_seconds >= 1.0:
                accel = min(max(1.1 * s.team.max_accel, 0.5), 10.0)
        return speed, accel

    # ---------------------------------------------------------------------------------------------- plays

    def _applicable(self, ctx: TacticContext, game: GameState) -> list[str]:
        names = [name for name, p in self.plays.items() if p.is_applicable(ctx, game, self.predicates)]
        if game.command is not None and game.command.kind in _SET_PIECE_COMMANDS:
            # a set piece: the plays written for it, when there are any (an open-play offense that happens to
            # apply to a ball on the centre spot is no kickoff defense)
            special = [n for n in names if _names_set_piece(self.plays[n])]
            if special:
                return special
        if self.model_plays_first:
            # a play written for what the model found in this opponent beats the general ones
            special = [n for n in names if _names_model_finding(self.plays[n])]
            if special:
                return special
        return names

    def _end_play(self, now: float, outcome: str | None, reason: str) -> None:
        ex = self.executor
        if ex is None:
            return
        if ex.play is self.fallback:
            self.executor = None
            return
        name = ex.play.name
        ran = now - (ex.started if ex.started is not None else now)
        st = self.stats[name]
        st["seconds"] += ran
        if outcome is not None:
            st[outcome] += 1
        elif reason == "timeout":
            st["timeout"] += 1
        self.selector.end(now, outcome)
        self.executor = None

    def _choose_play(self, ctx: TacticContext, game: GameState, names: list[str]) -> None:
        if not names:
            self.executor = PlayExecutor(self.fallback, ctx.field, self.executor_config)
            return
        choice = self.selector.select(names, ctx.time)
        if choice is None:
            return
        self.stats[choice]["runs"] += 1
        self.executor = PlayExecutor(self.plays[choice], ctx.field, self.executor_config)

    def _credit_events(self, referee: Any, now: float) -> None:
        tc = self.context
        score = (referee.score(tc.team), referee.score(tc.team.opponent))
        if self._score is not None:
            running = self.executor.play.name if self.executor is not None else None
            if score[0] > self._score[0]:
                self.selector.event("goal", True, now)
                if running is not None:
                    self.stats[running]["goals_for"] += 1
            if score[1] > self._score[1]:
                self.selector.event("goal", False, now)
                if running is not None:
                    self.stats[running]["goals_against"] += 1
        self._score = score
        command = referee.command
        if command is not self._last_command and command.kind in ("DIRECT_FREE", "PREPARE_PENALTY"):
            kind = "free_kick" if command.kind == "DIRECT_FREE" else "penalty"
            self.selector.event(kind, command.team is tc.team, now)
        self._last_command = command

    # ---------------------------------------------------------------------------------------------- frame

    def act(self, observations: dict[str, Any]) -> dict[str, np.ndarray]:
        """Track, select, execute, command."""
        if not observations:
            return {}
        view = frames_view(observations, "PlaybookTeam")
        tc = self.context
        referee = view.referee
        if self._holds(view, referee):
            # between_frames="hold": the commands of the last decision again, as the 2002 radio sent one per
            # camera frame; the tracker learns of them at the next update (sent then, held since)
            self._credit_events(referee, view.time + self.world_builder.latency)
            held = self._held
            return {a: held[a].copy() if a in held else np.zeros(5, dtype=np.float32) for a in observations}
        world = self.world_builder.update_from_view(view, self._sent)
        self.world = world
        now = world.time
        command = referee.command
        self.game = GameState.from_referee(referee, tc.team, self.game)
        keep_away = keeps_away(command, tc.team, referee.ball_in_play)
        self._credit_events(referee, now)
        if command is RefereeCommand.HALT:
            self._sent = np.zeros((tc.n_robots, 3))
            self._held = None
            self.requests = {}
            return {a: np.zeros(5, dtype=np.float32) for a in observations}
        if (
            self.decide == "vision"
            and not view.frames
            and self.requests
            and command is self._last_play_command
            and self.executor is not None
            and not keep_away  # the ball may roll during STOP: keep its distance every step
        ):
            return self._drive(observations, world, self.requests, repeat=True)
        goalie_id, their_goalie = goalie_ids(referee, tc.team)
        if self.opponent_model is not None and view.frames:  # new sightings only, not predictions between them
            self._observe_opponent(world, their_goalie)
        opp_speed, opp_accel = self._opponent_dynamics()
        ctx = TacticContext(
            world=world,
            field=self.plan_field,
            specs=dict(enumerate(tc.specs)),
            possession=self.possession.update(world).value,
            ball_decel=tc.ball_decel,
            kick_max_speed=tc.kick_max_speed,
            goalie_id=goalie_id,
            their_goalie_id=their_goalie,
            keep_away=keep_away,
            rng=self.rng,
            opponent=self.opponent_summary,
            opponent_speed=opp_speed,
            opponent_accel=opp_accel,
            ball_areas=self.ball_areas,
            strict_areas=self.wait_out_of_area and tc.defense_area_fouls,
            kick=self._kick_now,
            defense=self.defense,
        )
        self.ctx = ctx
        # a new set piece ends the running play (its situation is gone)
        if self.executor is not None and command.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY", "DIRECT_FREE", "STOP"):
            if self._last_play_command is not command:
                self._end_play(now, None, "restart")
        self._last_play_command = command
        if self.executor is not None and self.executor.ended is not None:
            end = self.executor.ended
            self._end_play(now, end.outcome, end.reason)
        applicable: list[str] | None = None
        if self.executor is not None and self.executor.play is self.fallback:
            applicable = self._applicable(ctx, self.game)
            if applicable:
                self._end_play(now, None, "a play applies")
        if self.executor is None:
            if applicable is None:
                applicable = self._applicable(ctx, self.game)
            self._choose_play(ctx, self.game, applicable)
        present = [r.id for r in world.ours if r.visible or r.age < 0.5]
        field_robots = [r for r in present if r != goalie_id]
        requests: dict[int, MotionRequest] = {}
        if self.executor is not None:
            requests = self.executor.tick(ctx, field_robots, self.game, self.predicates)
        if goalie_id in present:
            requests[goalie_id] = self.goalie.tick(ctx, goalie_id)
        if keep_away or command.kind in ("PREPARE_KICKOFF", "PREPARE_PENALTY"):
            requests = {r: self._obey(ctx, r, q, keep_away) for r, q in requests.items()}
        if tc.defense_area_fouls and not referee.ball_in_play and command.kind in ("STOP", "DIRECT_FREE"):
            # (not at kickoffs and penalties: the penalty kicker goes to a mark within 0.2 m of their area)
            requests = {r: self._off_their_area(r, q) for r, q in requests.items()}
        self.requests = requests
        actions = self._drive(observations, world, requests, repeat=False)
        self._held = actions
        return actions

    def _holds(self, view: Any, referee: Any) -> bool:
        """This step resends the last decision's actions (``between_frames="hold"``): no new vision, the same
        referee command as the last decision, play under way and no keep-away rule to enforce."""
        return (
            self._hold
            and self._held is not None
            and not view.frames
            and bool(self.requests)
            and referee.command is self._last_play_command
            and self.executor is not None
            and not keeps_away(referee.command, self.context.team, referee.ball_in_play)
        )

    def _drive(
        self, observations: dict[str, Any], world: WorldModel, requests: dict[int, MotionRequest], repeat: bool
    ) -> dict[str, np.ndarray]:
        """Each robot's action for its request (zeros without one); ``repeat``: a step without new vision, where
        each controller steers toward the waypoint of its last decision (:meth:`RobotController.repeat`)."""
        actions: dict[str, np.ndarray] = {}
        sent = np.zeros((self.context.n_robots, 3))
        for agent in observations:
            i = self._index[agent]
            request = requests.get(i)
            if request is None or world.our_robot(i) is None:
                actions[agent] = np.zeros(5, dtype=np.float32)
                continue
            out = self.controllers[i].repeat(world, i) if repeat else None
            if out is None:
                out = self.controllers[i](world, i, request)
            sent[i] = out.command
            actions[agent] = out.action.astype(np.float32)
        self._sent = sent
        return actions

    def _off_their_area(self, robot_id: int, request: MotionRequest) -> MotionRequest:
        """STOP or a free kick not yet taken under the league's defense-area rules: every robot keeps
        0.2 m (:data:`STOPPAGE_AREA_DISTANCE`) from their defense area, beyond its radius, plus the planning margin
        (a position for a rebound or a pass near their goal is moved out; the referee places free kicks 1 m from
        the areas, so the kicker's spot behind the ball is never moved)."""
        t = request.target
        if request.kick > 0.0 or request.dribble or not request.avoid_ball:
            return request  # playing the ball (placed 1 m from the areas for free kicks)
        clearance = self.context.specs[robot_id].radius + STOPPAGE_AREA_DISTANCE + max(self.area_margin, 0.03)
        x, y = off_their_area(t.x, t.y, self.context.field, clearance)
        if (x, y) == (t.x, t.y):
            return request
        return replace(request, target=replace(t, x=x, y=y), label=request.label + " (off their area)")

    def _obey(self, ctx: TacticContext, robot_id: int, request: MotionRequest, keep_away: bool) -> MotionRequest:
        """STOP and the opponents' restarts: 0.6 m from the ball, under 1.4 m/s, no kick. Our own kickoff or
        penalty before NORMAL_START: no kick (the env would not let it fire anyway)."""
        if not keep_away:
            return MotionRequest(
                request.target, 0.0, False, True, request.avoid_robots, False, request.defense_areas,
                request.max_speed, request.max_accel, request.label + " (waiting for the start)",
                defends=request.defends,
            )  # fmt: skip
        b = ctx.world.ball
        t = request.target
        dx, dy = t.x - b.x, t.y - b.y
        d = math.hypot(dx, dy)
        x, y = t.x, t.y
        if d < _KEEP_AWAY:
            if d < 1e-6:
                me = ctx.robot(robot_id)
                dx, dy = (me.x - b.x, me.y - b.y) if me is not None else (-1.0, 0.0)
                d = math.hypot(dx, dy) or 1.0
            x, y = b.x + dx / d * _KEEP_AWAY, b.y + dy / d * _KEEP_AWAY
        speed = min(request.max_speed or _STOP_SPEED, _STOP_SPEED)
        return MotionRequest(
            MotionTarget(x, y, t.theta, 0.0), 0.0, False, True, request.avoid_robots, False, request.defense_areas,
            speed, request.max_accel, request.label + " (keep away)", give_way=True, defends=request.defends,
        )  # fmt: skip

    # ---------------------------------------------------------------------------------------------- report

    def play_statistics(self) -> list[dict[str, Any]]:
        """Per-play statistics (runs, seconds, outcomes, goals while running, current weight)."""
        out = []
        for name in self.plays:
            st = dict(self.stats.get(name, {}))
            if not st:
                st = {"runs": 0, "seconds": 0.0}
            out.append({"play": name, **st, "weight": round(self.selector.weights[name], 4)})
        return out


_SET_PIECE_COMMANDS = ("PREPARE_KICKOFF", "PREPARE_PENALTY", "DIRECT_FREE")
_SET_PIECE_PREDICATES = frozenset(
    ("our_kickoff", "their_kickoff", "our_freekick", "their_freekick", "our_penalty", "their_penalty")
)


def _names_model_finding(play: Any) -> bool:
    """The play's APPLICABLE asks for something the opponent model found (an ``opp_*`` predicate other than
    ``opp_model_ready``, not negated, in one of its lines)."""
    return any(
        not p.negated and p.name.startswith("opp_") and p.name != "opp_model_ready"
        for conj in play.applicable
        for p in conj
    )


def _names_set_piece(play: Any) -> bool:
    """The play's APPLICABLE asks for a set piece (a set-piece predicate, not negated, in one of its lines)."""
    return any(not p.negated and p.name in _SET_PIECE_PREDICATES for conj in play.applicable for p in conj)


class PointPlaybookTeam(PlaybookTeam):
    """The playbook with ``motion="point"`` (registered as ``playbook-point``): the motion ablation of issue 6."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("motion", "point")
        super().__init__(context, **kwargs)


class MeetPlaybookTeam(PlaybookTeam):
    """The playbook whose kick skill meets a ball rolling at the robot on its dribbler instead of lining up
    round it (:attr:`KickConfig.meet_coming <playbook_agent.skills.KickConfig>`; registered as
    ``playbook-meet``)."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("kick", KickConfig(meet_coming=True))
        super().__init__(context, **kwargs)


class BallPointPlaybookTeam(PlaybookTeam):
    """The playbook with ``ball_motion="point"`` (registered as ``playbook-ballpoint``): the robot playing the
    ball is driven by the point controller, every other request as in ``playbook`` (the defenders too by the point
    controller since the thirtieth session, the rest by the paper's stack)."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("ball_motion", "point")
        super().__init__(context, **kwargs)


class DefensePointPlaybookTeam(PlaybookTeam):
    """The playbook with ``defense_motion="point"`` (registered as ``playbook-defpoint``): the defense tactics'
    robots are driven by the point controller (unless the line crosses a defense area they avoid), every other
    request by the paper's stack. The same team as
    ``playbook`` since the thirtieth session made it the default; kept so earlier records' names still run."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("defense_motion", "point")
        super().__init__(context, **kwargs)


class DefensePaperPlaybookTeam(PlaybookTeam):
    """The playbook with ``defense_motion="paper"`` (registered as ``playbook-defpaper``): every robot, the
    defenders too, driven by the 2002 stack (Nav2Point with ERRT and the velocity check, then Go2Point) — the
    default before the thirtieth session."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("defense_motion", "paper")
        super().__init__(context, **kwargs)


class DefenseDirectPlaybookTeam(PlaybookTeam):
    """The playbook with ``defense_motion="direct"`` (registered as ``playbook-defdirect``): the defense
    tactics' robots go straight to their spots under Go2Point, every other request as the paper's stack."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("defense_motion", "direct")
        super().__init__(context, **kwargs)


class ModelPlaybookTeam(PlaybookTeam):
    """The playbook with the opponent model on (registered as ``playbook-model``), the plays written for the
    model's findings chosen first (``model_plays_first``): the same team as ``playbook`` otherwise, for the
    model's with/without comparison."""

    def __init__(self, context: TeamContext, **kwargs: Any) -> None:
        kwargs.setdefault("opponent_model", True)
        kwargs.setdefault("model_plays_first", True)
        super().__init__(context, **kwargs)


def playbook_team_factory(kind: str, path: str) -> Any:
    """The factory behind the team names ``playbook:PATH``, ``playbook-model:PATH`` and ``playbook-point:PATH``:
    that team playing the playbook file ``PATH`` (a ``.plb``, or a ``.play`` file whose plays get weight 1)
    instead of the shipped ``plays/default.plb`` — anywhere a team name is accepted (``ssl-soccer match``,
    ``tournament``, ``bench opponent-model --arms``, the learners' opponents). The file is parsed here, once, so
    that a broken book fails before any game starts; each team built then loads it again (teams share no
    state).

    Raises:
        ValueError: for an unknown ``kind``, an empty or missing ``path``, or a playbook that does not load
            (:class:`~playbook_agent.plays.PlayError`, with its file, line and column).
    """
    from playbook_agent import _TEAMS  # team name -> class name, the one table of them
    from playbook_agent.plays import load_playbook

    if kind not in _TEAMS:
        raise ValueError(f"unknown playbook team {kind!r}; expected one of {sorted(_TEAMS)}")
    cls = globals()[_TEAMS[kind]]
    if not path:
        raise ValueError(f"team '{kind}:' names no playbook; expected {kind}:path/to/book.plb")
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"team '{kind}:{path}': no playbook file {path!r} (expected a .plb or .play file)")
    load_playbook(file)
    factory = functools.partial(cls, playbook=str(file.resolve()))
    factory.observation = cls.observation  # type: ignore[attr-defined]  (what team_observation() reads)
    return factory
