"""Run a team on any backend (``ssl-soccer run``), or serve the embedded simulator to other league software.

Backends (SPEC §17):

=============  ==============================================================================================
``sim``        the embedded simulator, in-process, as fast as it steps (the opponent plays in-process too)
``simproto``   an external simulator speaking the SSL simulation protocol (ER-Force simulator, or this
               project's :func:`serve`): commands to ``host`` ports 10300–10302, vision from SSL-Vision
               multicast, in real time. ``embedded=True`` starts the embedded simulator behind those ports in
               this process instead and plays it in lockstep (a demonstration of the whole network path).
``grsim``      grSim: commands and teleports to ``host:20011``, vision from grSim's multicast (port 10020).
``real``       the real robots: SSL-Vision and game-controller multicast in, the radio base station on
               ``serial`` out.
=============  ==============================================================================================

Everything binds and sends to loopback unless ``interface`` / ``host`` are given.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["run", "serve", "BACKENDS"]

BACKENDS = ("sim", "simproto", "grsim", "real")
GRSIM_VISION_PORT = 10020


def _team_spec(team: str, playbook: str | None, close_range: float | None | str = "default") -> Any:
    """A registered team name, or (for the playbook with another playbook file or close range) a factory."""
    import experiments  # noqa: F401  (registers the playbook team)

    if team != "playbook" or (playbook is None and close_range == "default"):
        return team
    from playbook_agent.team import PlaybookTeam

    options: dict[str, Any] = {}
    if close_range != "default":
        # planning every move round the robots (real robots) is the 2002 behaviour: round teammates too
        options = {"close_range": close_range, "give_way_to_teammates": close_range is None}

    def factory(context: Any) -> Any:
        return PlaybookTeam(context, playbook=playbook, **options)

    return factory


def run(
    backend: str = "sim",
    team: str = "playbook",
    playbook: str | None = None,
    serial: str | None = None,
    vision_port: int | None = None,
    *,
    colour: str = "blue",
    opponent: str | None = None,
    referee_port: int | None = 10003,
    vision_group: str | None = "224.5.23.2",
    referee_group: str | None = "224.5.23.1",
    interface: str = "127.0.0.1",
    host: str = "127.0.0.1",
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    duration_s: float = 60.0,
    seed: int = 0,
    embedded: bool = False,
    robot_ids: list[int] | None = None,
    sim_ports: tuple[int, int, int] = (10300, 10301, 10302),
    grsim_port: int = 20011,
    progress: bool = False,
    close_range: float | None | str = "auto",
) -> dict[str, Any]:
    """Run ``team`` as ``colour`` on a backend for ``duration_s`` and return a JSON-ready record.

    Args:
        backend: One of :data:`BACKENDS`.
        team: The team (a registered name or ``path/to/file.py:ClassName``).
        playbook: A ``.plb`` file for the playbook team (default: the shipped playbook).
        serial: The radio base station's serial port (``real``; e.g. ``/dev/ttyUSB0``, ``loop://``).
        vision_port: SSL-Vision port (default 10006; grSim's 10020 for ``grsim``).
        colour: The team's colour.
        opponent: The other colour's team, commanded by this process (``sim``: default ``"idle"``; the network
            backends: default none — the other team is someone else's).
        referee_port: Game-controller port (None: no referee; the game is FORCE_START).
        vision_group: SSL-Vision multicast group (None: unicast on ``interface``).
        referee_group: Referee multicast group (None: unicast).
        interface: Interface to receive on (loopback by default).
        host: The simulator's address (``simproto``, ``grsim``).
        field: Field preset.
        realism: Realism preset of the embedded simulator (``sim``, ``embedded``).
        duration_s: Game time to run (s).
        seed: Seed (embedded simulator and teams).
        embedded: ``simproto`` against the embedded simulator in this process, in lockstep.
        robot_ids: League ids of the team's robots, in team order (``real``; default 0..n-1).
        sim_ports: The simulator's control, blue and yellow ports (``simproto``).
        grsim_port: grSim's command port (``grsim``).
        progress: Show a progress bar.
        close_range: The playbook team's close range (m; None: plan every move round the robots, teammates
            included — the 2002 behaviour, see :mod:`playbook_agent.tactics.controller`). ``"auto"``: None on
            real robots, where contact is a foul and damages robots, the team's default elsewhere (a close range,
            and no giving way to teammates).

    Raises:
        ValueError: for an unknown backend, or ``real`` without a serial port.
    """
    from sslenv.backends.runner import TeamRunner
    from sslenv.types import Team

    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; expected one of {BACKENDS}")
    ours = Team.parse(colour)
    if close_range == "auto":
        close_range = None if backend == "real" else "default"
    teams: dict[Team, Any] = {ours: _team_spec(team, playbook, close_range)}
    if backend == "sim" and opponent is None:
        opponent = "idle"
    if opponent is not None:
        teams[ours.opponent] = _team_spec(opponent, None)
    record: dict[str, Any] = {"backend": backend, "team": team, "colour": ours.value, "opponent": opponent}
    server = None
    if backend == "sim":
        from sslenv.backends.sim import SimBackend

        world: Any = SimBackend(field=field, realism=realism, seed=seed)
    else:
        from sslenv.backends import net

        receive = {
            "field": field,
            "vision_port": vision_port or (GRSIM_VISION_PORT if backend == "grsim" else net.VISION_PORT),
            "vision_group": vision_group,
            "referee_port": referee_port,
            "referee_group": referee_group,
            "interface": interface,
        }
        if backend == "real":
            from sslenv.backends.external import RealWorldBackend

            if serial is None:
                raise ValueError("the real backend needs the radio base station's serial port (serial=...)")
            ids = {ours: tuple(robot_ids)} if robot_ids else None
            world = RealWorldBackend(serial=serial, team=ours, robot_ids=ids, **receive)
        else:
            from sslenv.backends.external import ExternalSimBackend

            control, blue, yellow = sim_ports
            lockstep: dict[str, Any] = {
                "control_port": control,
                "blue_port": blue,
                "yellow_port": yellow,
                "grsim_port": grsim_port,
            }
            if embedded:
                from sslenv.backends.sim import SimBackend, SimulationProtocolServer

                server = SimulationProtocolServer(
                    SimBackend(field=field, realism=realism),
                    host=host,
                    control_port=0,
                    blue_port=0,
                    yellow_port=0,
                    grsim_port=0 if backend == "grsim" else None,
                    vision=(vision_group or interface, receive["vision_port"]),
                    referee=(referee_group or interface, referee_port) if referee_port else False,
                    interface=interface,
                    lockstep_wait_s=0.5,
                )
                ports = {
                    "control_port": server.control_port,
                    "blue_port": server.port("blue"),
                    "yellow_port": server.port("yellow"),
                }
                if server.grsim is not None:
                    ports["grsim_port"] = server.grsim.port
                srv = server
                lockstep.update(
                    clock=lambda: srv.time, timestamps="sender", pacer=srv.step, sync_referee=True, wait_s=0.5, **ports
                )
            world = ExternalSimBackend(backend, host=host, **receive, **lockstep)
    try:
        runner = TeamRunner(world, teams)
        if server is not None:
            server.reset(seed)
            runner.reset(seed, reset_backend=False)
            result = runner.run(duration_s, reset=False, progress=progress)
        else:
            result = runner.run(duration_s, seed=seed, progress=progress)
        record.update(
            score_blue=result.score_blue,
            score_yellow=result.score_yellow,
            goals=result.goals,
            steps=result.steps,
            sim_time_s=round(result.sim_time_s, 3),
            wall_time_s=round(result.wall_time_s, 3),
        )
        vision = getattr(world, "vision", None)
        if vision is not None:
            record["vision"] = {"accepted": vision.stats.accepted, "dropped": dict(vision.stats.dropped)}
            if vision.geometry is not None:
                record["geometry"] = vision.geometry.name
        referee = getattr(world, "referee", None)
        if referee is not None:
            record["referee"] = {"accepted": referee.stats.accepted, "dropped": dict(referee.stats.dropped)}
    finally:
        world.close()
        if server is not None:
            server.close()
    return record


def serve(
    field: str = "cmdragons2002",
    realism: str = "cmdragons2002",
    *,
    duration_s: float | None = None,
    seed: int = 0,
    host: str = "127.0.0.1",
    interface: str = "127.0.0.1",
    grsim: bool = False,
    ports: tuple[int, int, int] = (10300, 10301, 10302),
    vision: tuple[str, int] = ("224.5.23.2", 10006),
    referee: tuple[str, int] = ("224.5.23.1", 10003),
    speed: float = 1.0,
    time_offset_unix: bool = True,
    on_start: Callable[[Any], None] | None = None,
) -> dict[str, Any]:
    """Run the embedded simulator as a league simulator in real time: SSL-Vision on 224.5.23.2:10006, referee
    on 224.5.23.1:10003, simulation-protocol ports 10300–10302 (and grSim's 20011 with ``grsim``), loopback
    by default.

    Args:
        field: Field preset.
        realism: Realism preset.
        duration_s: Simulated seconds to run (None: the whole match).
        seed: Seed of the match.
        host: Address the command ports bind to.
        interface: Interface the multicast goes out on.
        grsim: Also accept grSim packets on port 20011.
        ports: Simulator control, blue and yellow robot-control ports.
        vision: Where SSL-Vision packets go (group or host, port).
        referee: Where referee packets go.
        speed: Multiple of real time.
        time_offset_unix: Send UNIX-like times (the start's ``time.time()`` plus simulation time), as
            SSL-Vision and the game controller do.
        on_start: Called with the server once it listens.
    """
    import time

    from sslenv.backends import net
    from sslenv.backends.sim import SimBackend, SimulationProtocolServer

    server = SimulationProtocolServer(
        SimBackend(field=field, realism=realism),
        host=host,
        control_port=ports[0],
        blue_port=ports[1],
        yellow_port=ports[2],
        grsim_port=net.GRSIM_COMMAND_PORT if grsim else None,
        vision=vision,
        referee=referee,
        interface=interface,
        time_offset=time.time() if time_offset_unix else 0.0,
    )
    try:
        server.reset(seed)
        if on_start is not None:
            on_start(server)
        server.run(duration_s, speed=speed)
        state = server.sim.match.referee.state
        return {
            "sim_time_s": round(server.time, 3),
            "score_blue": state.score_blue,
            "score_yellow": state.score_yellow,
            "commands": {t.value: n for t, n in server.received.items()},
            "errors": server.errors[-10:],
        }
    finally:
        server.close()
