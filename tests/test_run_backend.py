"""The CLI pieces: ``experiments.run_backend.run`` on each backend, and ``bench_hardware``'s record."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from experiments.run_backend import run


def _free_ports(n: int) -> tuple[int, ...]:
    """``n`` distinct free loopback UDP ports: the sockets are held open together while the ports are picked,
    since a port freed by one probe may be handed out again to the next (two servers would then share it)."""
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    try:
        for s in sockets:
            s.bind(("127.0.0.1", 0))
        return tuple(s.getsockname()[1] for s in sockets)
    finally:
        for s in sockets:
            s.close()


def test_run_on_the_embedded_sim() -> None:
    record = run("sim", team="ballchaser", duration_s=1.0)
    assert record["steps"] == 60 and record["sim_time_s"] == pytest.approx(1.0)


@pytest.mark.parametrize("backend", ["simproto", "grsim"])
def test_run_over_the_network_against_the_embedded_sim(backend: str) -> None:
    pytest.importorskip("google.protobuf")
    record = run(backend, team="playbook", embedded=True, duration_s=1.0)
    assert record["steps"] == 60
    assert record["vision"]["dropped"] == {} and record["vision"]["accepted"] >= 25
    assert record["geometry"] == "cmdragons2002"


def test_run_real_needs_a_serial_port() -> None:
    with pytest.raises(ValueError, match="serial"):
        run("real")
    with pytest.raises(ValueError, match="unknown backend"):
        run("gazebo")


def test_real_time_serve_and_run() -> None:
    pytest.importorskip("google.protobuf")
    from experiments.run_backend import serve

    ports = _free_ports(5)
    ready = threading.Event()
    out: dict = {}
    kwargs = {
        "ports": ports[:3],
        "vision": ("224.5.23.2", ports[3]),
        "referee": ("224.5.23.1", ports[4]),
        "duration_s": 2.0,
        "on_start": lambda _: ready.set(),
    }
    thread = threading.Thread(target=lambda: out.update(serve(**kwargs)), daemon=True)
    thread.start()
    assert ready.wait(10.0)
    record = run(
        "simproto", team="ballchaser", duration_s=1.0, sim_ports=ports[:3], vision_port=ports[3], referee_port=ports[4]
    )
    thread.join(10.0)
    assert record["vision"]["accepted"] >= 15 and out["commands"]["blue"] >= 30


def test_bench_hardware_record() -> None:
    pytest.importorskip("google.protobuf")
    from experiments.bench_hardware import bench_hardware

    start = time.perf_counter()
    record = bench_hardware(seconds=1.0)
    assert time.perf_counter() - start < 30
    assert record["dropped"] == {} and record["datagrams"] >= 25
    for check in record["checks"]:
        assert set(check) == {"name", "value", "unit", "target", "met"}
        assert check["unit"] == "ms" and check["target"].startswith("<= ")
        assert isinstance(check["value"], float) and isinstance(check["met"], bool)


def test_the_playbook_plans_every_move_round_robots_and_teammates_on_real_robots_unless_told_otherwise():
    from experiments.cli import _close_range, main
    from experiments.run_backend import _team_spec
    from sslenv import ssl_soccer_v0
    from sslenv.policies.base import TeamContext

    env = ssl_soccer_v0.parallel_env()
    context = TeamContext.from_env(env, "blue")
    assert _team_spec("playbook", None) == "playbook"  # the team's own default
    real = _team_spec("playbook", None, None)(context)  # what run() passes for backend="real" on "auto"
    assert all(c.close_range is None and c.teammates for c in real.controllers)  # the 2002 way: round everyone
    chosen = _team_spec("playbook", None, 0.5)(context)
    assert all(c.close_range == 0.5 and not c.teammates for c in chosen.controllers)
    assert _close_range("none") is None and _close_range("auto") == "auto" and _close_range("0.8") == 0.8
    for bad in ("-1", "far", "inf"):
        assert main(["run", "--backend", "sim", "--close-range", bad, "--duration", "0.1"]) != 0
