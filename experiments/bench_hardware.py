"""``bench hardware``: the host side of the real-robot path, per control period.

vision datagram bytes (SSL-Vision packets as they arrive) → decoded :class:`~sslenv.types.DetectionFrame`
(:class:`~sslenv.backends.net.VisionReceiver`, range checks included) → the team's view (ids mapped,
referee state completed: :class:`~sslenv.backends.base.VisionAssembler`, :class:`~sslenv.backends.base.
RefereeTracker`) → the team's decision (``PlaybookTeam.act``) → command rows → radio frame bytes (the radio
protocol's COBS frame of the command batch; and, with pyserial installed, ``RadioLink.send`` onto a
``loop://`` port).

The datagrams are those of a real game: the embedded simulator plays the playbook against the scripted
team, and every step its delivered frames are encoded as SSL-Vision packets and its referee state as a
referee packet before the timed path decodes them — the playbook decides from what it decoded. Timing stops
at the bytes (the serial line's own time is not the host's: 5.6 ms per 6-robot batch at 115200 baud).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

__all__ = ["bench_hardware"]


def _stats(values: list[float]) -> dict[str, float]:
    a = np.array(values) * 1e3
    if a.size == 0:
        return {"n": 0, "median_ms": float("nan"), "p99_ms": float("nan"), "max_ms": float("nan")}
    return {
        "n": int(a.size),
        "median_ms": float(np.median(a)),
        "p99_ms": float(np.percentile(a, 99)),
        "max_ms": float(a.max()),
    }


def _radio_encoder() -> tuple[Any, str]:
    """A function rows → radio frame bytes, and what it is."""
    from sslenv.protocols import radio as rp
    from sslenv.types import Team

    seq = [0]

    def encode(rows: np.ndarray) -> bytes:
        records = tuple(
            rp.RadioCommand(robot_id=i, team=Team.BLUE, vx=r[0], vy=r[1], omega=r[2], kick_speed=r[3], dribble=r[4])
            for i, r in enumerate(rows.tolist())
        )
        seq[0] = rp.seq_next(seq[0])
        return rp.encode_frame(rp.CommandBatch(seq=seq[0], commands=records))

    return encode, "sslenv.protocols.radio.encode_frame(CommandBatch)"


def bench_hardware(seconds: float = 20.0, seed: int = 0, field: str = "cmdragons2002") -> dict[str, Any]:
    """Time the host path vision bytes → decision → radio bytes during a game; the record with its ``checks``.

    Args:
        seconds: Simulated game time (s); one timed path per control period.
        seed: Seed of the game.
        field: Field preset (5 robots a side on the default 2002 field, 6 on division B).
    """
    import experiments  # noqa: F401  (registers the playbook team)
    from experiments.bench import check
    from sslenv.backends import net
    from sslenv.backends.base import RefereeTracker, VisionAssembler
    from sslenv.backends.runner import TeamRunner
    from sslenv.backends.sim import SimBackend
    from sslenv.protocols import league
    from sslenv.soccer.env import TeamFrames
    from sslenv.types import Team

    sim = SimBackend(field=field, half_duration_s=max(seconds, 1.0))
    # blue: the playbook, fed from decoded bytes; yellow: the scripted team, in-process
    blue = TeamRunner(sim, {"blue": "playbook"})
    yellow = TeamRunner(sim, {"yellow": "scripted"})
    blue.reset(seed)
    yellow.reset(seed, reset_backend=False)
    playbook = blue.policies[Team.BLUE]
    agents = blue.contexts[Team.BLUE].agents
    vision_rx = net.VisionReceiver(None, timestamps="sender")
    referee_rx = net.RefereeReceiver(None, timestamps="sender")
    assembler = VisionAssembler(sim.n_blue, sim.n_yellow)
    tracker = RefereeTracker()
    encode_radio, radio_what = _radio_encoder()
    link = None
    try:
        from sslenv.backends.radio import RadioLink

        link = RadioLink("loop://", team=Team.BLUE)
        radio_what += "; RadioLink.send on loop://"
    except ImportError:
        pass

    decode_t: list[float] = []
    view_t: list[float] = []
    decide_t: list[float] = []
    radio_t: list[float] = []
    link_t: list[float] = []
    path_t: list[float] = []
    path_frames_t: list[float] = []
    datagram_bytes: list[int] = []
    obs = sim.frames()
    yellow._take(obs)
    steps = int(round(seconds / sim.control_dt))
    ball: tuple[float, float] | None = None
    for _ in range(steps):
        datagrams = [league.encode_detection(f) for f in obs.frames]
        ref_bytes = league.encode_referee(obs.referee, obs.time)
        datagram_bytes.extend(len(d) for d in datagrams)
        # ---- timed path
        t0 = time.perf_counter()
        frames = []
        for d in datagrams:
            ts = time.perf_counter()
            f = vision_rx.feed(d, t_receipt=obs.time)
            decode_t.append(time.perf_counter() - ts)
            if f is not None:
                frames.append(f)
        packet = referee_rx.feed(ref_bytes, t_receipt=obs.time)
        t1 = time.perf_counter()
        frames = [assembler.rename(f) for f in frames]
        for f in frames:
            if f.balls:
                best = max(f.balls, key=lambda b: b.confidence)
                ball = (best.x, best.y)
        state, _ = tracker.update(packet.state if packet else obs.referee, ball, obs.time)
        view = TeamFrames(Team.BLUE, obs.time, tuple(frames), state)
        t2 = time.perf_counter()
        actions = playbook.act(dict.fromkeys(agents, view))
        t3 = time.perf_counter()
        rows = blue.command_rows(Team.BLUE, actions)
        radio_bytes = encode_radio(rows)
        t4 = time.perf_counter()
        view_t.append(t2 - t1)
        decide_t.append(t3 - t2)
        radio_t.append(t4 - t3)
        path_t.append(t4 - t0)
        if datagrams:
            path_frames_t.append(t4 - t0)
        assert radio_bytes
        if link is not None:
            tl = time.perf_counter()
            link.send(rows)
            link_t.append(time.perf_counter() - tl)
            if link.port is not None:
                link.port.reset_input_buffer()  # loop:// echoes the frames back
        # ---- the world moves on
        sim.send(Team.BLUE, rows)
        sim.send(
            Team.YELLOW,
            yellow.command_rows(Team.YELLOW, yellow.policies[Team.YELLOW].act(yellow.observations(Team.YELLOW))),
        )
        sim.advance()
        obs = sim.frames()
        yellow._take(obs)
    if link is not None:
        link.close()
    stages = {
        "decode_per_datagram": _stats(decode_t),
        "view": _stats(view_t),
        "decision_playbook_act": _stats(decide_t),
        "rows_and_radio_frame": _stats(radio_t),
        "radio_link_send_loop": _stats(link_t),
        "path": _stats(path_t),
        "path_steps_with_frames": _stats(path_frames_t),
    }
    # the whole path is timed on the control steps that received vision (at 30 Hz vision and 60 Hz control,
    # every other step decides on no new frame)
    d, p, r = stages["decode_per_datagram"], stages["path_steps_with_frames"], stages["rows_and_radio_frame"]
    return {
        "benchmark": "hardware",
        "seconds": seconds,
        "seed": seed,
        "field": field,
        "steps": steps,
        "datagrams": len(decode_t),
        "datagram_bytes_median": float(np.median(datagram_bytes)) if datagram_bytes else 0.0,
        "dropped": dict(vision_rx.stats.dropped),
        "radio_encoder": radio_what,
        "score": [sim.match.referee.state.score_blue, sim.match.referee.state.score_yellow],
        "stages": stages,
        "checks": [
            check("vision datagram -> DetectionFrame (median)", d["median_ms"], "ms", "<= 0.5"),
            check("vision datagram -> DetectionFrame (p99)", d["p99_ms"], "ms", "<= 1.0"),
            check("command rows -> radio frame bytes (median)", r["median_ms"], "ms", "<= 0.5"),
            check("vision bytes -> decision -> radio bytes (median)", p["median_ms"], "ms", "<= 10.0"),
            check("vision bytes -> decision -> radio bytes (p99)", p["p99_ms"], "ms", "<= 16.7"),
        ],
    }
