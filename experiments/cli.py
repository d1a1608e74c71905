"""The ``ssl-soccer`` command line.

Subcommands:
    ``match``  play a match between two teams (progress bar, score, optional GIF/MP4 and JSON);
    ``bench``  run a benchmark and print its figures (``--json`` for the machine-readable record);
    ``teams``  list the registered teams.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.bench_opponent_model import ARMS
from experiments.provenance import provenance

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``ssl-soccer``."""
    from sslenv.config import REALISM_PRESETS
    from sslenv.field import FIELD_PRESETS

    parser = argparse.ArgumentParser(prog="ssl-soccer", description="Small-size league robot soccer (CMDragons'02).")
    sub = parser.add_subparsers(dest="command", required=True)

    m = sub.add_parser("match", help="play a match in the embedded simulator")
    m.add_argument("--blue", default="scripted", help="blue team: a registered name or path/to/file.py:ClassName")
    m.add_argument("--yellow", default="ballchaser", help="yellow team, likewise")
    m.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    m.add_argument("--realism", default="cmdragons2002", choices=sorted(REALISM_PRESETS))
    m.add_argument("--minutes", type=float, default=10.0, help="match length in minutes, both halves (default 10)")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--video", help="write a video of the match (.gif or .mp4)")
    m.add_argument("--video-every", type=float, default=0.5, help="simulated seconds between video frames")
    m.add_argument("--video-fps", type=float, default=10.0)
    m.add_argument(
        "--goal-frames", metavar="DIR",
        help="write a picture of the last 3 s before every goal into DIR (paths, plays and tactic labels)",
    )  # fmt: skip
    m.add_argument(
        "--anatomy", action="store_true",
        help="classify every goal: the touches before it, shot or deflection, the goalie in the shot's path",
    )  # fmt: skip
    m.add_argument("--json", help="write the result as JSON here")
    m.add_argument(
        "--fouls", action="store_true",
        help="the league's optional fouls on (defense areas, dribbling, ball speed, crashes; penalty kicks)",
    )  # fmt: skip
    m.add_argument("--no-progress", action="store_true", help="no progress bar")

    b = sub.add_parser("bench", help="run a benchmark")
    b.add_argument("name", choices=sorted(_BENCH_OPTIONS), help="which benchmark")
    b.add_argument("--json", action="store_true", help="print only the JSON record")
    b.add_argument("--repeats", type=int, help="env: repeats per scene (default 7)")
    b.add_argument("--steps", type=int, help="env: control steps per repeat (1500); train: PPO steps")
    b.add_argument("--seconds", type=float, help="tracker: seconds per preset; agent, hardware: game length")
    b.add_argument("--moves", type=int, help="motion: point-to-point moves in the suite (default 200)")
    b.add_argument("--scenes", type=int, help="errt: static scenes (default 300)")
    b.add_argument("--sequences", type=int, help="errt: replanning sequences (default 50)")
    b.add_argument("--crossing-runs", type=int, help="errt: in-env crossing runs (default 100)")
    b.add_argument("--picture", help="errt: write a PNG of example scenes, trees and paths")
    b.add_argument("--trials", type=int, help="tactics: seeded trials per scenario (default 30)")
    b.add_argument("--seed", type=int, help="seed (default 0)")
    b.add_argument("--variants", action="store_const", const=True, help="agent: also the speed variants side by side")
    b.add_argument(
        "--games",
        type=int,
        help="opponent-model: games per opponent and arm (50); train: tournament games; agent: mirror games (3)",
    )
    b.add_argument("--minutes", type=float, help="opponent-model: length of each game (default 2)")
    b.add_argument("--workers", type=int, help="opponent-model: worker processes (default 1)")
    b.add_argument("--opponents", help="opponent-model: comma-separated opponents (default: the four built for it)")
    b.add_argument(
        "--arms",
        metavar="WITH,WITHOUT",
        help="opponent-model: the two teams compared (default playbook-model,playbook); e.g. "
        "playbook-model:my/book.plb,playbook for a variant of the model's plays",
    )
    b.add_argument(
        "--keep-weights",
        action="store_const",
        const=True,
        help="opponent-model: carry the play weights from game to game (default: they start over every game)",
    )
    b.add_argument(
        "--pool",
        nargs="+",
        metavar="RECORD.json",
        help="opponent-model: pool the stored records of runs on disjoint seeds (no games are played)",
    )
    b.add_argument(
        "--checkpoint",
        metavar="RUN.jsonl",
        help="opponent-model: keep every finished series in this file; run again with it to play only the rest",
    )

    t = sub.add_parser("tournament", help="many seeded games: win rates with Wilson 95%% intervals")
    t.add_argument("--blue", default="playbook", help="blue team: a registered name or path/to/file.py:ClassName")
    t.add_argument("--yellow", default="scripted", help="yellow team, likewise")
    t.add_argument("--games", type=int, default=50, help="number of games (default 50)")
    t.add_argument("--minutes", type=float, default=2.0, help="length of each game, both halves (default 2)")
    t.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    t.add_argument("--realism", default="cmdragons2002", choices=sorted(REALISM_PRESETS))
    t.add_argument("--seed", type=int, default=0, help="seed of the first game")
    t.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    t.add_argument("--json", nargs="?", const="-", help="print the summary as JSON (or write it to a file)")
    t.add_argument("--fouls", action="store_true", help="the league's optional fouls on (see match --fouls)")
    t.add_argument("--anatomy", action="store_true", help="classify every goal (see match --anatomy) and count them")
    t.add_argument(
        "--checkpoint",
        metavar="RUN.jsonl",
        help="keep every finished game in this file; run again with it to play only the games not there",
    )
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    co = sub.add_parser(
        "compare", help="two tournament (or opponent-model benchmark) JSONs game by game over their shared seeds"
    )
    co.add_argument("before", help="tournament summary JSON (ssl-soccer tournament --json FILE), or a bench "
                    "opponent-model record")  # fmt: skip
    co.add_argument("after", help="the same after a change")
    co.add_argument("--opponent", help="opponent-model records: the opponent whose games to compare")
    co.add_argument("--before-arm", default="with_model", choices=ARMS,
                    help="opponent-model records: the arm of BEFORE (default with_model)")  # fmt: skip
    co.add_argument("--after-arm", default="with_model", choices=ARMS,
                    help="opponent-model records: the arm of AFTER (default with_model)")  # fmt: skip
    ad = sub.add_parser("adapt", help="play-selection adaptation: adaptive vs frozen weights (issue 6)")
    ad.add_argument("--games", type=int, default=50, help="games per side of the comparison (default 50)")
    ad.add_argument("--seconds", type=float, default=120.0, help="length of each game (default 120)")
    ad.add_argument("--seed", type=int, default=0)
    ad.add_argument("--plot", help="write the weights-over-games plot here (PNG)")
    ad.add_argument("--json", help="write the result as JSON here")
    mo = sub.add_parser("model", help="opponent model: collect it over games (or load one) and draw its figures")
    mo.add_argument("--from", dest="source", help="a saved model (.npz) to draw instead of collecting one")
    mo.add_argument("--opponent", default="circle-defenders", help="the opponent team to watch (a registered name)")
    mo.add_argument("--observer", default="scripted", help="the team playing against it while the model watches")
    mo.add_argument("--games", type=int, default=1)
    mo.add_argument("--seconds", type=float, default=120.0, help="length of each game (s)")
    mo.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    mo.add_argument("--seed", type=int, default=0)
    mo.add_argument("--out", default="opponent_model", help="directory for the images and the saved model")
    mo.add_argument("--json", action="store_true", help="print the model's summary as JSON")
    ru = sub.add_parser("run", help="play a team on a backend: the embedded sim, a simulator or real robots")
    ru.add_argument("--backend", default="sim", choices=["sim", "simproto", "grsim", "real"])
    ru.add_argument("--team", default="playbook", help="our team (a registered name or path/to/file.py:ClassName)")
    ru.add_argument("--colour", "--color", dest="colour", default="blue", choices=["blue", "yellow"])
    ru.add_argument("--playbook", help="a .plb playbook for the playbook team (default: plays/default.plb)")
    ru.add_argument("--opponent", help="the other colour's team when this process commands it (sim: idle)")
    ru.add_argument("--serial", help="real: the radio base station's serial port (e.g. /dev/ttyACM0, loop://)")
    ru.add_argument("--vision-port", type=int, help="SSL-Vision port (default 10006; grsim 10020)")
    ru.add_argument("--referee-port", type=int, default=10003, help="game-controller port (default 10003)")
    ru.add_argument("--no-referee", action="store_true", help="no game controller: play as FORCE_START")
    ru.add_argument("--interface", default="127.0.0.1", help="interface to receive on (default loopback)")
    ru.add_argument("--host", default="127.0.0.1", help="the simulator's address (simproto, grsim)")
    ru.add_argument("--embedded", action="store_true", help="simproto: against the embedded simulator, lockstep")
    ru.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    ru.add_argument("--duration", type=float, default=60.0, help="game time to run (s)")
    ru.add_argument("--seed", type=int, default=0)
    ru.add_argument("--json", help="write the record as JSON here")
    ru.add_argument(
        "--close-range",
        default="auto",
        help="the playbook's close range in m, or 'none' to plan every move round the robots "
        "(default 'auto': none on real robots, 1 m elsewhere)",
    )
    se = sub.add_parser("serve", help="run the embedded simulator in real time on the league's ports (loopback)")
    se.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    se.add_argument("--realism", default="cmdragons2002", choices=sorted(REALISM_PRESETS))
    se.add_argument("--duration", type=float, help="simulated seconds (default: the whole match)")
    se.add_argument("--seed", type=int, default=0)
    se.add_argument("--grsim", action="store_true", help="also accept grSim command packets on port 20011")
    se.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second")
    from experiments.train_cli import add_train_parser

    add_train_parser(sub)
    sub.add_parser("teams", help="list the registered teams")
    fp = sub.add_parser(
        "fingerprint", help="digest of every action of a seeded game's first seconds (same digest: same games)"
    )
    fp.add_argument("--blue", default="playbook")
    fp.add_argument("--yellow", default="playbook")
    fp.add_argument("--seconds", type=float, default=20.0, help="simulated seconds (default 20)")
    fp.add_argument("--seed", type=int, default=0)
    fp.add_argument("--field", default="cmdragons2002", choices=sorted(FIELD_PRESETS))
    fp.add_argument("--realism", default="cmdragons2002", choices=sorted(REALISM_PRESETS))
    return parser


def _cmd_match(args: argparse.Namespace) -> int:
    from experiments.match import play_match

    result = play_match(
        blue=args.blue,
        yellow=args.yellow,
        field=args.field,
        realism=args.realism,
        minutes=args.minutes,
        seed=args.seed,
        video=args.video,
        video_every_s=args.video_every,
        video_fps=args.video_fps,
        progress=not args.no_progress,
        goal_frames=args.goal_frames,
        goal_anatomy=args.anatomy,
        **({"referee": _league_fouls()} if args.fouls else {}),
    )
    print(
        f"final score: {args.blue} (blue) {result.score_blue} : {result.score_yellow} {args.yellow} (yellow)"
        f" — {result.winner if result.winner == 'draw' else result.winner + ' wins'}"
    )
    print(
        f"{result.steps} steps, {result.sim_time_s:.1f} s simulated in {result.wall_time_s:.1f} s, "
        f"{result.kicks} kicks, {sum(1 for _, e in result.events if e.startswith('goal'))} goals"
    )
    for colour, rows in result.play_statistics.items():
        print(f"plays of {colour} ({getattr(args, colour)}):")
        print(f"  {'play':32s} {'runs':>5s} {'seconds':>8s} {'succ':>5s} {'fail':>5s} {'compl':>5s} {'abort':>5s} "
              f"{'goals+':>6s} {'goals-':>6s} {'weight':>8s}")  # fmt: skip
        for r in sorted(rows, key=lambda r: -r.get("runs", 0)):
            print(
                f"  {r['play'][:32]:32s} {r.get('runs', 0):5d} {r.get('seconds', 0.0):8.1f} {r.get('success', 0):5d} "
                f"{r.get('failure', 0):5d} {r.get('completed', 0):5d} {r.get('aborted', 0):5d} "
                f"{r.get('goals_for', 0):6d} {r.get('goals_against', 0):6d} {r['weight']:8.3f}"
            )
    if args.fouls:
        from sslenv.referee import FOUL_EVENTS

        fouls = [(t, e) for t, e in result.events if e.startswith(FOUL_EVENTS)]
        print(f"fouls: {len(fouls)}" + "".join(f"\n  {t:7.2f} s  {e}" for t, e in fouls))
    if result.video:
        print(f"video: {result.video}")
    for path in result.goal_frames:
        print(f"goal replay: {path}")
    if args.anatomy:
        print("goals:")
        for g in result.goals:
            print("  " + _goal_line(g))
        from experiments.goal_anatomy import summarise_shots

        for colour in ("blue", "yellow"):
            sh = summarise_shots(s for s in result.shots if s["team"] == colour)
            outcomes = ", ".join(f"{o} {n}" for o, n in sh["by_outcome"].items() if n)
            print(f"shots by {colour}: {sh['shots']} ({outcomes or 'none'})")
        if result.possession is not None:
            print("possession: " + _possession_line(result.possession))
    if args.json:
        print(f"result: {result.save(args.json)}")
    return 0


_BENCH_OPTIONS: dict[str, tuple[str, ...]] = {
    "env": ("repeats", "steps", "seed"),
    "tracker": ("seconds", "seed"),
    "motion": ("moves", "seed"),
    "errt": ("scenes", "sequences", "crossing_runs", "picture", "seed"),
    "tactics": ("trials", "seed"),
    "agent": ("seconds", "seed", "variants", "games"),
    "opponent-model": (
        "games",
        "minutes",
        "workers",
        "opponents",
        "arms",
        "seed",
        "keep_weights",
        "pool",
        "checkpoint",
    ),
    "hardware": ("seconds", "seed"),
    "train": ("steps", "games", "seconds", "seed"),
}
"""Each benchmark's options (the CLI flags it accepts)."""


def _cmd_bench(args: argparse.Namespace) -> int:
    from experiments.bench import BENCHMARKS

    names = sorted({k for v in _BENCH_OPTIONS.values() for k in v})
    options = {k: getattr(args, k) for k in names}
    accepted = _BENCH_OPTIONS[args.name]
    given = {k: v for k, v in options.items() if v is not None}
    wrong = sorted(set(given) - set(accepted))
    if wrong:
        raise ValueError(
            f"bench {args.name} takes {', '.join('--' + a.replace('_', '-') for a in accepted)}, "
            f"not {', '.join('--' + w.replace('_', '-') for w in wrong)}"
        )
    record = BENCHMARKS[args.name](**given)
    record["provenance"] = provenance()
    if args.json:
        print(json.dumps(record, indent=2))
        return 0
    for name, r in record.get("results", {}).items():
        print(f"{name}: " + ", ".join(f"{k}={v}" for k, v in r.items()))
    for c in record["checks"]:
        print(f"[{'met' if c['met'] else 'NOT MET'}] {c['name']}: {c['value']} {c['unit']} (target {c['target']})")
    return 0


def _cmd_tournament(args: argparse.Namespace) -> int:
    from experiments.tournament import run_tournament, save

    summary = run_tournament(
        args.blue,
        args.yellow,
        args.games,
        args.minutes,
        args.field,
        args.realism,
        args.seed,
        args.workers,
        fouls=args.fouls,
        anatomy=args.anatomy,
        checkpoint=args.checkpoint,
        progress=not args.no_progress,
    )
    summary["provenance"] = provenance()
    if args.json == "-":
        print(json.dumps(summary, indent=2))
        return 0
    lo, hi = summary["win_rate_wilson95"]
    print(
        f"{args.blue} (blue) vs {args.yellow} (yellow), {summary['games']} games of {args.minutes:g} min on "
        f"{args.field} / {args.realism}: {summary['wins']} won, {summary['draws']} drawn, {summary['losses']} lost"
    )
    print(f"win rate {summary['win_rate']:.3f} (Wilson 95%: {lo:.3f}-{hi:.3f}); "
          f"goals {summary['goals_for']} : {summary['goals_against']}")  # fmt: skip
    for row in summary["blue_plays"][:12]:
        rate = "-" if row["success_rate"] is None else f"{row['success_rate']:.2f}"
        print(f"  {row['play'][:32]:32s} runs {int(row.get('runs', 0)):5d}  success rate {rate}")
    if args.fouls:
        print("fouls: " + (", ".join(f"{e} {n}" for e, n in summary["fouls"].items()) or "none"))
    if args.anatomy:
        for side, title in (("against", "goals against blue"), ("for", "goals by blue")):
            a = summary["goal_anatomy"][side]
            cats = ", ".join(f"{c} {n}" for c, n in a["by_category"].items() if n)
            covered = a["goalie_in_path"]
            print(f"{title}: {a['goals']} ({cats or 'none'}); the goalie stood in the shot's path for {covered}")
            if side == "against" and a["by_own_last_touch_label"]:
                labels = ", ".join(f"{k} {v}" for k, v in list(a["by_own_last_touch_label"].items())[:8])
                print(f"  blue's last touch before them, by request: {labels}")
            sh = summary["goal_anatomy"][f"shots_{side}"]
            outcomes = ", ".join(f"{o} {n}" for o, n in sh["by_outcome"].items() if n)
            paths = ", ".join(f"{k} {v['goals']}/{v['shots']}" for k, v in sh["by_path"].items() if v["shots"])
            print(f"  shots {sh['shots']}: {outcomes or 'none'}; goals/shots by who stood in the path: {paths}")
        if "possession" in summary["goal_anatomy"]:
            print("possession: " + _possession_line(summary["goal_anatomy"]["possession"]))
    if args.json:
        print(f"summary: {save(summary, args.json)}")
    return 0


def _possession_line(p: dict) -> str:
    """One line of a possession summary (``--anatomy``): shares of the ball in play and each side's spells."""
    sides = ("blue", "loose", "yellow")
    share = ", ".join(f"{s} {100 * p['share'][s]:.0f} %" for s in sides if p["share"][s] is not None)
    spells = []
    for team in ("blue", "yellow"):
        n, median = p["spells"][team], p["median_spell_s"][team]
        spells.append(f"{team} {n} spell{'' if n == 1 else 's'}" + (f", median {median:.2f} s" if n else ""))
    return f"{share or 'the ball was never in play'} of the time in play ({'; '.join(spells)})"


def _goal_line(g: dict) -> str:
    """One line of a goal record (``--anatomy``)."""
    text = f"{g['time']:7.2f} s  {g['scorer']:6s} {g['category']:24s}"
    last = g.get("last_touch")
    if last is not None:
        label = f" ({last['label']})" if last.get("label") else ""
        text += f" last touch {last['team']} {last['robot_id']}{label} at {g['last_touch_distance']:.2f} m"
    kick = g.get("scorer_kick")
    if kick is not None:
        covered = ", the goalie in its path" if kick.get("goalie_in_path") else ""
        text += f"; shot from {kick['distance']:.2f} m at {kick['speed']:.1f} m/s{covered}"
    if g.get("conceder_play"):
        text += f"; conceding play {g['conceder_play']}"
    return text


def _league_fouls():
    from sslenv.config import RefereeConfig

    return RefereeConfig.with_league_fouls()


def _close_range(text: str) -> float | None | str:
    """``--close-range``: "auto", "none" or a distance >= 0 (m)."""
    if text in ("auto", "none"):
        return None if text == "none" else "auto"
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value >= 0 and value != float("inf")):
        raise ValueError(f"--close-range must be 'auto', 'none' or a distance >= 0 m, got {text!r}")
    return value


def _cmd_run(args: argparse.Namespace) -> int:
    from experiments.run_backend import run

    if args.backend == "real" and not args.serial:
        raise ValueError("--backend real needs --serial (the radio base station's port, e.g. /dev/ttyACM0)")
    record = run(
        backend=args.backend,
        team=args.team,
        playbook=args.playbook,
        serial=args.serial,
        vision_port=args.vision_port,
        colour=args.colour,
        opponent=args.opponent,
        referee_port=None if args.no_referee else args.referee_port,
        interface=args.interface,
        host=args.host,
        field=args.field,
        duration_s=args.duration,
        seed=args.seed,
        embedded=args.embedded,
        progress=True,
        close_range=_close_range(args.close_range),
    )
    print(json.dumps(record, indent=2, default=str))
    if args.json:
        Path(args.json).write_text(json.dumps(record, indent=2, default=str))
    return 0


def _cmd_serve(args: argparse.Namespace) -> int:
    from experiments.run_backend import serve

    record = serve(
        field=args.field, realism=args.realism, duration_s=args.duration, seed=args.seed, grsim=args.grsim,
        speed=args.speed,
    )  # fmt: skip
    print(json.dumps(record, indent=2, default=str))
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    from experiments.train_cli import cmd_train

    return cmd_train(args)


def _cmd_model(args: argparse.Namespace) -> int:
    from experiments.opponent_figures import collect, plot_model
    from playbook_agent.opponent_model import OpponentModel, summarize

    out = Path(args.out)
    if args.source:
        src = Path(args.source)
        if not src.is_file():
            raise ValueError(f"--from {args.source!r}: no such model file (expected a .npz written by a model's save)")
        model = OpponentModel.load(src.parent, src.stem)
    else:
        if args.games < 1:
            raise ValueError(f"--games must be >= 1, got {args.games}")
        model = collect(args.opponent, args.games, args.seconds, args.seed, observer=args.observer, field=args.field)
        print(f"model saved: {model.save(out, args.opponent)}")
    summary = summarize(model)
    if args.json:
        print(json.dumps(summary.to_dict(), indent=2, default=str))
    else:
        print(f"observed {summary.observed_seconds:.1f} s; roles: {summary.roles.summary}")
        team = summary.team
        print(f"attacks from: {summary.attacks.side}; robots sent to the ball: {summary.ball.sent}; "
              f"top speed {team.max_speed:.2f} m/s, acceleration {team.max_accel:.2f} m/s²")  # fmt: skip
        for name, value in summary.predicates().items():
            print(f"  {name:22s} {value}")
    for path in plot_model(model, out):
        print(f"figure: {path}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from experiments.bench import load_record
    from experiments.bench_opponent_model import arm_games
    from experiments.tournament import paired_comparison

    def games(path: str, arm: str) -> dict:
        record = load_record(path, "tournament summary or opponent-model record")
        if isinstance(record, dict) and record.get("benchmark") == "opponent-model":
            return arm_games(record, args.opponent, arm)
        return record

    r = paired_comparison(games(args.before, args.before_arm), games(args.after, args.after_arm))
    for name in ("before", "after"):
        x = r[name]
        record = f"{x['won']}/{x['drawn']}/{x['lost']}"
        print(f"{name:6s} won/drawn/lost {record}, goals {x['goals_for']} : {x['goals_against']}")
    lo, hi = r["difference_95"]
    print(f"goal difference per game, after - before: {r['difference_mean']:+.2f} (95%: {lo:+.2f} to {hi:+.2f}) "
          f"over {r['seeds']} shared seeds")  # fmt: skip
    anatomy = r.get("goal_anatomy")
    if anatomy is not None:
        before, after = anatomy["before"], anatomy["after"]
        for side in ("against", "for"):
            print(f"goals {side} blue by category (before -> after):")
            for cat, n in before[side]["by_category"].items():
                m = after[side]["by_category"].get(cat, 0)
                if n or m:
                    print(f"  {cat:26s} {n:4d} -> {m:4d}")
        print("the opponent's shots by outcome (before -> after):")
        for outcome, n in before["shots_against"]["by_outcome"].items():
            print(f"  {outcome:26s} {n:4d} -> {after['shots_against']['by_outcome'].get(outcome, 0):4d}")
        if "possession" in before and "possession" in after:
            print("possession (before -> after):")
            print(f"  before: {_possession_line(before['possession'])}")
            print(f"  after:  {_possession_line(after['possession'])}")
    return 0


def _cmd_adapt(args: argparse.Namespace) -> int:
    from experiments.adaptation import plot_weights, run_adaptation

    if args.games < 2:
        raise ValueError(f"--games must be >= 2 (an interval needs two games), got {args.games}")
    result = run_adaptation(games=args.games, seconds=args.seconds, seed=args.seed)
    result["provenance"] = provenance()
    for name in ("adaptive", "frozen"):
        r = result[name]
        lo, hi = r["goal_difference_95"]
        print(f"{name:9s} goal difference per game {r['goal_difference_mean']:+.2f} (95%: {lo:+.2f} to {hi:+.2f})")
    final = result["adaptive"]["final_weights"]
    for play, w in sorted(final.items(), key=lambda kv: -kv[1])[:8]:
        print(f"  {play[:32]:32s} weight {w:.3f}")
    if args.plot:
        print(f"plot: {plot_weights(result, args.plot)}")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2, default=str))
        print(f"result: {args.json}")
    return 0


def _cmd_teams(_: argparse.Namespace) -> int:
    from sslenv.policies import registered_teams
    from sslenv.policies.base import registered_team_prefixes

    for name in registered_teams():
        print(name)
    for prefix in registered_team_prefixes():  # names with an argument: playbook:my/book.plb, rl:model.zip, ...
        print(f"{prefix}:PATH")
    print("path/to/file.py:ClassName")
    return 0


def _cmd_fingerprint(args: argparse.Namespace) -> int:
    from experiments.fingerprint import action_fingerprint

    print(action_fingerprint(args.blue, args.yellow, args.seconds, args.seed, args.field, args.realism))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ssl-soccer``."""
    args = build_parser().parse_args(argv)
    handlers = {
        "match": _cmd_match,
        "bench": _cmd_bench,
        "model": _cmd_model,
        "compare": _cmd_compare,
        "train": _cmd_train,
        "run": _cmd_run,
        "serve": _cmd_serve,
        "tournament": _cmd_tournament,
        "adapt": _cmd_adapt,
        "teams": _cmd_teams,
        "fingerprint": _cmd_fingerprint,
    }
    compiles = "playbook" in " ".join(str(v) for v in vars(args).values()) or (
        args.command == "bench" and getattr(args, "name", "") not in ("env", "train")
    )  # a playbook team, or a benchmark of the planner, motion or tracker
    if compiles:
        from sslenv import _jit

        if _jit.cache_is_cold():
            print(
                "ssl-soccer: compiling the planner's numeric loops once (about 12 s; later runs load them)",
                file=sys.stderr,
            )
    try:
        code = handlers[args.command](args)
        sys.stdout.flush()  # here, where a closed pipe is caught below, not at the interpreter's exit
        return code
    except (ValueError, FileNotFoundError) as error:
        print(f"ssl-soccer {args.command}: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader of our output went away (``ssl-soccer compare A B | head``): stop quietly, as a Unix filter
        # does, and keep the interpreter from reporting the same error again when it flushes stdout at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, what a shell reports for a filter killed by it


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
