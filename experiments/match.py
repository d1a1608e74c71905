"""Play one match between two team policies in the embedded simulator."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sslenv.policies import TeamContext, make_team, team_observation
from sslenv.soccer.env import SSLSoccerEnv
from sslenv.types import Team

__all__ = ["MatchResult", "play_match"]


@dataclass
class MatchResult:
    """The outcome of a match.

    Attributes:
        blue: Blue team spec.
        yellow: Yellow team spec.
        score_blue: Goals by blue.
        score_yellow: Goals by yellow.
        steps: Control steps played.
        sim_time_s: Simulated time (s).
        wall_time_s: Wall-clock time of the match loop (s), rendering included.
        seed: The seed.
        field: Field preset.
        realism: Realism preset.
        events: (simulated time s, event) for every referee event.
        kicks: Kicks in the match.
        video: Path of the video written, if any.
        play_statistics: Per team colour, the per-play statistics of a team that keeps them (the playbook).
        goal_frames: The goal replay pictures written (``goal_frames=DIR``), in order.
        goals: With ``goal_anatomy``, one record per goal, in order (:mod:`experiments.goal_anatomy`).
        shots: With ``goal_anatomy``, one record per shot (a kick at a goal mouth) of either team, in order.
        possession: With ``goal_anatomy``, who had the ball while it was in play: seconds, shares and spells
            (:mod:`experiments.possession_share`); None without.
    """

    blue: str
    yellow: str
    score_blue: int
    score_yellow: int
    steps: int
    sim_time_s: float
    wall_time_s: float
    seed: int
    field: str
    realism: str
    events: list[tuple[float, str]] = field(default_factory=list)
    kicks: int = 0
    video: str | None = None
    play_statistics: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    goal_frames: list[str] = field(default_factory=list)
    goals: list[dict[str, Any]] = field(default_factory=list)
    shots: list[dict[str, Any]] = field(default_factory=list)
    possession: dict[str, Any] | None = None

    @property
    def winner(self) -> str:
        """``"blue"``, ``"yellow"`` or ``"draw"``."""
        if self.score_blue == self.score_yellow:
            return "draw"
        return "blue" if self.score_blue > self.score_yellow else "yellow"

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        d = asdict(self)
        d["winner"] = self.winner
        return d

    def save(self, path: str | Path) -> Path:
        """Write the result as JSON."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        from experiments.provenance import provenance

        path.write_text(json.dumps({**self.to_dict(), "provenance": provenance()}, indent=2))
        return path


def seeded_teams(env: SSLSoccerEnv, blue: str, yellow: str, seed: int) -> tuple[dict[Team, Any], dict[Team, list[str]]]:
    """Both teams built for ``env`` and reset as a match seeds them (blue ``seed + 1``, yellow ``seed + 2``; the
    env itself takes ``seed``), with each team's agent names."""
    teams = {
        Team.BLUE: make_team(blue, TeamContext.from_env(env, Team.BLUE)),
        Team.YELLOW: make_team(yellow, TeamContext.from_env(env, Team.YELLOW)),
    }
    teams[Team.BLUE].reset(seed + 1)
    teams[Team.YELLOW].reset(seed + 2)
    agents = {t: [a for a in env.possible_agents if a.startswith(t.value + "_")] for t in Team}
    return teams, agents


def play_match(
    blue: str = "scripted",
    yellow: str = "ballchaser",
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    minutes: float = 10.0,
    seed: int = 0,
    video: str | Path | None = None,
    video_every_s: float = 0.5,
    video_fps: float = 10.0,
    video_width: int = 480,
    progress: bool = True,
    goal_frames: str | Path | None = None,
    goal_anatomy: bool = False,
    **env_kwargs: Any,
) -> MatchResult:
    """Play a full match (two halves of ``minutes / 2`` each) and return its result.

    Args:
        blue: Blue team: a registered name or ``path/to/file.py:ClassName``.
        yellow: Yellow team, likewise.
        field: Field preset.
        realism: Realism preset.
        minutes: Match length (min), both halves together.
        seed: Seed of the match (the teams get ``seed + 1`` and ``seed + 2``).
        video: Write a GIF (``.gif``) or MP4 (``.mp4``) of the match here.
        video_every_s: Simulated seconds between video frames.
        video_fps: Frames per second of the video (with the defaults it plays at 5× speed).
        video_width: Video width (px).
        progress: Show a progress bar.
        goal_frames: Write a replay picture of the last 3 s before every goal into this directory
            (:mod:`experiments.goal_replay`); the files are listed in the result's ``goal_frames``.
        goal_anatomy: Classify every goal from the true state — the touches before it, shot or deflection,
            the goalie in the shot's path — and follow every shot to its outcome (:mod:`experiments.goal_anatomy`);
            the records are the result's ``goals`` and ``shots``.
        **env_kwargs: More :class:`SSLSoccerEnv` keywords.

    Raises:
        ValueError: for unknown teams or presets, or a non-positive match length.
    """
    if not minutes > 0:
        raise ValueError(f"minutes must be > 0, got {minutes!r}")
    observe = {"blue": team_observation(blue), "yellow": team_observation(yellow)}
    env_kwargs.setdefault("observe", observe)
    env = SSLSoccerEnv(
        field=field,
        realism=realism,
        half_duration_s=minutes * 30.0,
        render_mode="rgb_array" if video else None,
        render_width=video_width,
        **env_kwargs,
    )
    teams, agents = seeded_teams(env, blue, yellow, seed)
    recorder = None
    if video:
        from sslenv.render import VideoRecorder

        video_every = max(1, int(round(video_every_s / env.physics_config.dt)))
        recorder = VideoRecorder(video, fps=video_fps)

    replay = None
    if goal_frames is not None:
        from experiments.goal_replay import GoalReplay

        replay = GoalReplay(goal_frames, env.field, env.match.n_blue)

    anatomy = possession = None
    if goal_anatomy:
        from experiments.goal_anatomy import GoalAnatomy
        from experiments.possession_share import PossessionShare

        reach = float(np.min(env.match.world.touch_distance)) - 0.01
        anatomy = GoalAnatomy(env.field, env.match.n_blue, reach=reach)
        possession = PossessionShare()

    obs, _ = env.reset(seed=seed)
    if recorder is not None:
        recorder.add(env.render())
    total_steps = int(
        round((2 * env.referee_config.half_duration_s + env.referee_config.half_time_s) / env.physics_config.dt)
    )
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total_steps, unit="step", desc=f"{blue} vs {yellow}", leave=True, mininterval=0.5)
    events: list[tuple[float, str]] = []
    steps = 0
    start = time.perf_counter()
    while env.agents:
        actions: dict[str, np.ndarray] = {}
        for team, policy in teams.items():
            actions.update(policy.act({a: obs[a] for a in agents[team] if a in obs}))
        ordered = {a: actions[a] for a in env.agents if a in actions}
        obs, _, _, _, infos = env.step(ordered)
        steps += 1
        first = next(iter(infos.values()), {})
        new_events = first.get("events", ())
        for event in new_events:
            events.append((round(env.match.time, 3), event))
        if replay is not None:
            referee = env.match.referee
            signs = {t: referee.team_sign(t) for t in Team}
            for event in new_events:
                if event.startswith("goal_"):
                    replay.goal(event[len("goal_") :], signs)
            replay.record(env.match.time, env.match.world, teams, signs)
        if anatomy is not None and possession is not None:
            referee = env.match.referee
            anatomy.record(env.match.time, env.match.world, teams, {t: referee.team_sign(t) for t in Team})
            world = env.match.world
            rows = world.robots[:, 0:2].tolist()
            n_blue = env.match.n_blue
            possession.record(
                env.match.time,
                (float(world.ball[0]), float(world.ball[1])),
                rows[:n_blue],
                rows[n_blue:],
                in_play=bool(referee.raw_state.ball_in_play),
            )
            for event in new_events:
                if event in ("goal_blue", "goal_yellow"):
                    scorer = event[len("goal_") :]
                    conceder = Team.YELLOW if scorer == "blue" else Team.BLUE
                    anatomy.goal(scorer, env.match.referee.team_sign(conceder))
        if recorder is not None and steps % video_every == 0:
            recorder.add(env.render())
        if bar is not None:
            bar.update(1)
            if any(e.startswith("goal") for e in new_events):
                ref = env.match.referee.raw_state
                bar.set_postfix_str(f"blue {ref.score_blue} : {ref.score_yellow} yellow", refresh=False)
    wall = time.perf_counter() - start
    if bar is not None:
        bar.close()
    ref = env.match.referee.raw_state
    path = None
    if recorder is not None and len(recorder):
        if progress:
            print(f"writing {len(recorder)} frames to {recorder.path} ...", file=sys.stderr, flush=True)
        path = str(recorder.save())
    env.close()
    return MatchResult(
        blue=blue,
        yellow=yellow,
        score_blue=ref.score_blue,
        score_yellow=ref.score_yellow,
        steps=steps,
        sim_time_s=round(env.match.time, 6),
        wall_time_s=round(wall, 3),
        seed=seed,
        field=env.field.name,
        realism=env.realism.name,
        events=events,
        kicks=env.match.world.kicks,
        video=path,
        play_statistics={
            t.value: p.play_statistics() for t, p in teams.items() if callable(getattr(p, "play_statistics", None))
        },
        goal_frames=[str(p) for p in replay.written] if replay is not None else [],
        goals=anatomy.goals if anatomy is not None else [],
        shots=anatomy.shots if anatomy is not None else [],
        possession=possession.summary() if possession is not None else None,
    )
