"""RadioLink (host driver) and RobotRadioDecoder (robot side): pyserial loop:// and a pty pair, loss and
garbage, the watchdog, HALT, and a device that disappears and comes back."""

from __future__ import annotations

import os
import random
import select
import time
import tty
from pathlib import Path

import numpy as np
import pytest
import serial
from hypothesis import given, settings
from hypothesis import strategies as st

from sslenv.backends.radio import COMMAND_ROW, RadioLink
from sslenv.backends.robot_decoder import RobotRadioDecoder
from sslenv.protocols.radio import (
    CommandBatch,
    Feedback,
    FrameReader,
    Ping,
    Pong,
    RadioCommand,
    RadioProtocolError,
    RobotFeedback,
    encode_frame,
)
from sslenv.types import RefereeCommand, RefereeState, RobotCommand, Team


class FakeClock:
    """A clock the test moves by hand (s)."""

    def __init__(self, t: float = 0.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def drain_loop(link: RadioLink) -> list:
    """Messages the link wrote to a loop:// port (read back through its own poll)."""
    return link.poll()


def batches_of(messages) -> list[CommandBatch]:
    return [m for m in messages if isinstance(m, CommandBatch)]


ROWS = np.array(
    [
        [1.0, 0.0, 0.5, 0.0, 0.0],
        [0.2, -0.3, 0.0, 4.0, 1.0],
        [0.0, 0.0, -3.0, 0.0, 0.25],
    ]
)


# ----------------------------------------------------------------------------------------------- loop://


def test_columns_match_the_match_command_columns():
    from sslenv.match import COMMAND_COLUMNS

    assert COMMAND_ROW == COMMAND_COLUMNS


def test_send_rows_through_loop_and_read_them_back():
    clock = FakeClock()
    link = RadioLink("loop://", team="yellow", clock=clock)
    assert link.link_up and link.status().link_up
    assert link.send(ROWS, robot_ids=[4, 7, 9], chip=[7])
    (batch,) = batches_of(drain_loop(link))
    assert batch.seq == 0 and not batch.halt_all
    assert batch.commands == (
        RadioCommand(4, Team.YELLOW, vx=1.0, omega=0.5),
        RadioCommand(7, Team.YELLOW, vx=0.2, vy=-0.3, kick_speed=4.0, chip=True, dribble=1.0),
        RadioCommand(9, Team.YELLOW, omega=-3.0, dribble=0.25),
    )
    assert link.send(ROWS[:1])
    (batch,) = batches_of(drain_loop(link))
    assert batch.seq == 1 and batch.commands == (RadioCommand(0, Team.YELLOW, vx=1.0, omega=0.5),)
    assert link.stats.frames_sent == 2 and link.stats.frames_received == 2 and link.dropped == 0
    link.close(stop_robots=False)
    assert not link.link_up


def test_send_accepts_robot_commands_radio_commands_and_mappings():
    link = RadioLink("loop://", clock=FakeClock())
    link.send([RobotCommand(2, vx=0.5, kick_speed=2.0), RobotCommand(5, omega=1.0)], chip=[2])
    link.send([RadioCommand(1, Team.YELLOW, vy=0.1)])
    link.send({3: [0.1, 0.0, 0.0, 0.0, 0.0], 6: RobotCommand(0, vx=-0.2)})
    a, b, c = batches_of(drain_loop(link))
    assert a.commands == (RadioCommand(2, vx=0.5, kick_speed=2.0, chip=True), RadioCommand(5, omega=1.0))
    assert b.commands == (RadioCommand(1, Team.YELLOW, vy=0.1),)
    assert c.commands == (RadioCommand(3, vx=0.1), RadioCommand(6, vx=-0.2))
    link.close()


@pytest.mark.parametrize(
    ("commands", "kwargs", "text"),
    [
        (np.array([[40.0, 0, 0, 0, 0]]), {}, r"vx=40\.0 m/s is out of range \[-32.767, 32.767\] m/s"),
        (np.array([[0, 0, 0, 0, 1.5]]), {}, "dribble=1.5"),
        (np.array([[0, 0, np.nan, 0, 0]]), {}, "omega=nan"),
        (np.array([[0, 0, 0, 0, 0]]), {"robot_ids": [16]}, "robot_id=16"),
        (np.zeros((2, 5)), {"robot_ids": [1, 1]}, "two records"),
        (np.zeros((2, 4)), {}, "expected 5"),
        (np.zeros((2, 5)), {"robot_ids": [1]}, "robot ids"),
        (np.zeros((17, 5)), {}, "record count"),
        (5, {}, "sequence"),
    ],
)
def test_invalid_commands_raise_send_nothing_and_do_not_feed_the_watchdog(commands, kwargs, text):
    clock = FakeClock()
    link = RadioLink("loop://", clock=clock)
    clock.t = 0.09
    with pytest.raises(RadioProtocolError, match=text):
        link.send(commands, **kwargs)
    assert link.stats.frames_sent == 0 and drain_loop(link) == []
    clock.t = 0.11
    assert link.tick()  # the failed send did not count as a command
    link.close()


def test_feedback_and_pong_are_read_by_poll_with_garbage_around():
    clock = FakeClock(10.0)
    link = RadioLink("loop://", clock=clock)
    fb = Feedback(
        seq=3, robots=(RobotFeedback(1, battery_v=15.9, ball_in_dribbler=True, link_quality=0.8, last_seq=0),)
    )
    assert link.ping()
    (ping,) = drain_loop(link)
    assert isinstance(ping, Ping)
    clock.t = 10.004
    link.port.write(b"\x13\x37garbage" + b"\x00" + encode_frame(fb) + b"\xff\x01\x00")
    link.port.write(encode_frame(Pong(seq=9, ping_seq=ping.seq, token=ping.token)))
    messages = link.poll()
    assert messages == [fb, Pong(seq=9, ping_seq=ping.seq, token=ping.token)]
    assert link.feedback[(Team.BLUE, 1)] == fb.robots[0] and link.feedback_time[(Team.BLUE, 1)] == 10.004
    assert link.rtt_s == pytest.approx(0.004)
    assert link.dropped == 2 and link.status().dropped == 2
    link.close()


# --------------------------------------------------------------------------------------------- watchdog


def test_watchdog_all_stop_within_the_deadline_and_repeated_while_stale():
    clock = FakeClock()
    link = RadioLink("loop://", clock=clock, watchdog_s=0.1)
    link.send(ROWS, robot_ids=[0, 1, 2])
    drain_loop(link)
    for t in (0.02, 0.05, 0.1):
        clock.t = t
        assert not link.tick() and not link.watchdog_tripped
    clock.t = 0.1001
    assert link.tick() and link.watchdog_tripped
    (stop,) = batches_of(drain_loop(link))
    assert stop.halt_all and stop.watchdog
    assert stop.commands == tuple(RadioCommand.stop(i) for i in range(3))
    clock.t = 0.15
    assert not link.tick()  # not more often than every watchdog_s
    clock.t = 0.21
    assert link.tick() and link.stats.watchdog_stops == 2
    clock.t = 0.22
    link.send(ROWS[:1])
    assert not link.watchdog_tripped
    clock.t = 0.31
    assert not link.tick()
    link.close()


def test_watchdog_stops_robots_within_0_25_s_of_the_last_command_at_10_ms_ticks():
    clock = FakeClock()
    link = RadioLink("loop://", clock=clock)
    robots = [RobotRadioDecoder(i) for i in range(3)]
    reader = FrameReader()
    last_command = None
    stopped_at = None
    for k in range(100):  # 1 s in 10 ms steps; the AI sends at 60 Hz for the first 0.4 s
        clock.t = k * 0.01
        if clock.t < 0.4 and k % 2 == 0:
            link.send(ROWS)
            last_command = clock.t
        link.tick()
        data = link.port.read(4096)
        reader.feed(data)
        for r in robots:
            r.feed(data, now=clock.t)
        if last_command is not None and stopped_at is None and all(r.state(clock.t) == "halted" for r in robots):
            stopped_at = clock.t
    assert stopped_at is not None and stopped_at - last_command <= 0.25
    assert stopped_at - last_command <= 0.11 + 1e-9
    assert link.stats.watchdog_stops >= 4
    link.close()


def test_all_stop_of_two_full_teams_fits_one_batch():
    clock = FakeClock()
    link = RadioLink("loop://", clock=clock)
    link.send(np.zeros((16, 5)))
    link.send([RadioCommand(i, Team.YELLOW) for i in range(16)])
    drain_loop(link)
    clock.t = 0.2
    assert link.tick() and link.set_halt(True)
    for stop in batches_of(drain_loop(link)):
        assert stop.halt_all and len(stop.commands) == 16  # HALT_ALL stops the robots without a record


def test_watchdog_counts_from_open_when_nothing_was_ever_sent():
    clock = FakeClock(5.0)
    link = RadioLink("loop://", clock=clock)
    clock.t = 5.11
    assert link.tick()
    (stop,) = batches_of(drain_loop(link))
    assert stop.halt_all and stop.watchdog and stop.commands == ()
    link.close()


def test_background_watchdog_thread_stops_the_robots():
    link = RadioLink("loop://", watchdog_s=0.05)
    robot = RobotRadioDecoder(0)
    link.send(ROWS[:1])
    t_sent = time.monotonic()
    robot.feed(link.port.read(4096), now=t_sent)
    assert robot.state(t_sent) == "active"
    link.start_watchdog(period_s=0.005)
    halted_at = None
    while time.monotonic() - t_sent < 0.5 and halted_at is None:
        data = link.port.read(4096)
        now = time.monotonic()
        robot.feed(data, now=now)
        if robot.state(now) == "halted":
            halted_at = now
        time.sleep(0.002)
    link.close()
    assert halted_at is not None and halted_at - t_sent < 0.25
    assert link.stats.watchdog_stops >= 1


# ------------------------------------------------------------------------------------------------- HALT


def test_halt_takes_effect_on_the_very_next_frame_and_can_be_lifted():
    clock = FakeClock()
    link = RadioLink("loop://", clock=clock)
    robot = RobotRadioDecoder(1)
    link.send(ROWS, robot_ids=[0, 1, 2])
    robot.feed(link.port.read(4096), now=0.0)
    assert robot.command(0.0).vx == pytest.approx(0.2)
    clock.t = 0.01
    assert link.follow_referee(RefereeState(command=RefereeCommand.HALT)) and link.halted
    data = link.port.read(4096)
    (halt,) = batches_of(FrameReader().feed(data))
    assert halt.halt_all and not halt.watchdog
    assert halt.commands == tuple(RadioCommand.stop(i) for i in range(3))
    robot.feed(data, now=0.01)
    assert robot.state(0.01) == "halted" and robot.command(0.01) == RadioCommand.stop(1)
    clock.t = 0.02
    link.send(ROWS, robot_ids=[0, 1, 2])  # the AI keeps commanding: still all halted, zero velocity
    (b,) = batches_of(drain_loop(link))
    assert b.halt_all and all(c.halt and c.vx == c.vy == c.omega == c.kick_speed == c.dribble == 0 for c in b.commands)
    assert not link.follow_referee(RefereeCommand.HALT)  # already halted: nothing new to send
    assert not link.follow_referee(RefereeState(command=RefereeCommand.STOP)) and not link.halted
    link.send(ROWS, robot_ids=[0, 1, 2])
    (b,) = batches_of(drain_loop(link))
    assert not b.halt_all and b.commands[1] == RadioCommand(1, vx=0.2, vy=-0.3, kick_speed=4.0, dribble=1.0)
    assert link.stats.halt_batches == 2
    assert link.set_halt(True) and link.set_halt(True)  # every call sends a halt batch
    link.close()


# ------------------------------------------------------------------------------------ device failures (fake)


class FakePort:
    """A serial port that can be broken from the test."""

    def __init__(self, device: FakeDevice) -> None:
        self.device = device
        self.written = bytearray()
        self.closed = False

    def write(self, data: bytes) -> int:
        if self.device.broken:
            raise serial.SerialException("write failed: [Errno 5] Input/output error")
        if self.device.write_timeout:
            raise serial.SerialTimeoutException("Write timeout")
        n = len(data) if self.device.short_write is None else self.device.short_write
        self.written += data[:n]
        return n

    def read(self, size: int) -> bytes:
        if self.device.broken:
            raise OSError(5, "Input/output error")
        data, self.device.inbox = self.device.inbox[:size], self.device.inbox[size:]
        return bytes(data)

    def close(self) -> None:
        self.closed = True
        if self.device.broken:
            raise OSError(5, "close on a dead device")


class FakeDevice:
    """A device node that can vanish and reappear; ``open`` is the serial factory."""

    def __init__(self) -> None:
        self.present = True
        self.broken = False
        self.write_timeout = False
        self.short_write: int | None = None
        self.inbox = b""
        self.opens = 0
        self.ports: list[FakePort] = []

    def open(self, url: str, **kwargs: object) -> FakePort:
        if not self.present:
            raise serial.SerialException(f"[Errno 2] could not open port {url}: No such file or directory")
        assert kwargs["timeout"] == 0
        self.opens += 1
        self.broken = False
        self.ports.append(FakePort(self))
        return self.ports[-1]


def test_device_disappearing_is_reported_and_reconnected_with_backoff(caplog):
    clock = FakeClock()
    dev = FakeDevice()
    link = RadioLink("/dev/ttyFAKE", clock=clock, serial_factory=dev.open, backoff_initial_s=0.05)
    assert link.send(ROWS) and link.link_up
    dev.broken, dev.present = True, False  # unplugged
    clock.t = 0.01
    with caplog.at_level("WARNING", logger="sslenv.backends.radio"):
        assert not link.send(ROWS)
    assert not link.link_up and "Input/output error" in link.last_error
    assert "link down" in caplog.text
    status = link.status()
    assert not status.link_up and status.stats.disconnects == 1 and status.next_reconnect_s == pytest.approx(0.05)
    assert link.poll() == [] and not link.send(ROWS) and link.stats.send_failures == 2
    assert dev.opens == 1  # backoff: no reopen attempt yet
    clock.t = 0.07
    link.tick()  # attempt fails: device still absent
    assert dev.opens == 1 and link.stats.open_failures == 1 and not link.link_up
    clock.t = 0.1
    link.tick()
    assert link.stats.open_failures == 1  # next attempt only after the doubled backoff (0.1 s)
    dev.present = True
    clock.t = 0.175
    link.tick()
    assert link.link_up and link.stats.reconnects == 1 and dev.opens == 2
    link.send(ROWS)
    assert dev.ports[-1].written.startswith(b"\x00")  # resync delimiter first after a reopen
    assert batches_of(FrameReader().feed(bytes(dev.ports[-1].written)))[-1].commands[0] == RadioCommand(
        0, vx=1.0, omega=0.5
    )


def test_read_failure_is_reported_and_recovered():
    clock = FakeClock()
    dev = FakeDevice()
    link = RadioLink("fake", clock=clock, serial_factory=dev.open)
    dev.inbox = encode_frame(Feedback(seq=0, robots=(RobotFeedback(3, battery_v=16.0),)))
    assert len(link.poll()) == 1
    dev.broken = True
    assert link.poll() == [] and not link.link_up and "OSError" in link.last_error
    clock.t = 1.0
    dev.inbox = encode_frame(Feedback(seq=1, robots=(RobotFeedback(3, battery_v=15.5),)))
    assert len(link.poll()) == 1 and link.link_up and link.feedback[(Team.BLUE, 3)].battery_v == 15.5


def test_first_open_failure_does_not_raise_and_a_bad_url_does():
    clock = FakeClock()
    dev = FakeDevice()
    dev.present = False
    link = RadioLink("/dev/ttyNONE", clock=clock, serial_factory=dev.open)
    assert not link.link_up and link.stats.open_failures == 1
    assert not link.send(ROWS) and link.poll() == []
    dev.present = True
    clock.t = 0.06
    assert link.poll() == [] and link.link_up and link.stats.reconnects == 1
    with pytest.raises(ValueError):
        RadioLink("nosuchscheme://x")
    with pytest.raises(ValueError):
        RadioLink("loop://", watchdog_s=0)


def test_missing_real_device_starts_down():
    link = RadioLink("/dev/this-radio-does-not-exist", clock=FakeClock())
    assert not link.link_up and "SerialException" in link.status().last_error
    link.close()


def test_write_timeout_and_short_write_drop_the_frame_but_keep_the_port():
    dev = FakeDevice()
    link = RadioLink("fake", clock=FakeClock(), serial_factory=dev.open)
    dev.write_timeout = True
    assert not link.send(ROWS) and link.link_up and link.stats.write_timeouts == 1
    dev.write_timeout = False
    dev.short_write = 3
    assert not link.send(ROWS) and link.link_up
    dev.short_write = None
    assert link.send(ROWS)
    written = bytes(dev.ports[0].written)  # 3 bytes of a frame, then a delimiter closes it before the next
    reader = FrameReader()
    msgs = reader.feed(written)
    assert len(msgs) == 1 and msgs[0].seq == 2 and reader.stats.dropped == 1
    assert link.stats.send_failures == 2 and link.stats.frames_sent == 1


# ---------------------------------------------------------------------------------------------- pty pair


class Pty:
    """A pty pair whose slave is reachable through a stable symlink (so it can 'reappear')."""

    def __init__(self, link_path: Path) -> None:
        self.path = link_path
        self.master = -1
        self.plug()

    def plug(self) -> None:
        self.master, slave = os.openpty()
        tty.setraw(slave)
        name = os.ttyname(slave)
        os.close(slave)
        if self.path.is_symlink():
            self.path.unlink()
        self.path.symlink_to(name)

    def unplug(self) -> None:
        os.close(self.master)
        self.master = -1
        self.path.unlink()

    def read(self, timeout: float = 0.05) -> bytes:
        out = bytearray()
        while True:
            ready, _, _ = select.select([self.master], [], [], timeout)
            if not ready:
                return bytes(out)
            try:
                chunk = os.read(self.master, 65536)
            except OSError:
                return bytes(out)
            if not chunk:
                return bytes(out)
            out += chunk
            timeout = 0.002

    def write(self, data: bytes) -> None:
        os.write(self.master, data)

    def close(self) -> None:
        if self.master >= 0:
            os.close(self.master)


@pytest.fixture
def pty_pair(tmp_path):
    p = Pty(tmp_path / "radio")
    yield p
    p.close()


def test_pty_host_to_robot_and_feedback_back(pty_pair):
    clock = FakeClock()
    link = RadioLink(str(pty_pair.path), clock=clock)
    robots = {i: RobotRadioDecoder(i, timeout_s=0.2) for i in (0, 1, 2)}
    assert link.send(ROWS)
    data = pty_pair.read()
    for r in robots.values():
        r.feed(data, now=0.0)
    assert robots[1].command(0.0) == RadioCommand(1, vx=0.2, vy=-0.3, kick_speed=4.0, dribble=1.0)
    assert robots[0].last_seq == 0 and robots[0].state(0.0) == "active"
    assert robots[0].state(0.21) == "timed_out" and robots[0].command(0.21) == RadioCommand.stop(0)
    pty_pair.write(b"\x99noise\x00" + robots[2].feedback_frame(16.2, kicker_charged=True) + b"\x05\x06\x00")
    pty_pair.write(robots[0].feedback_frame(15.0))
    deadline = time.monotonic() + 1.0
    while len(link.feedback) < 2 and time.monotonic() < deadline:
        link.poll()
        time.sleep(0.002)
    fb = link.feedback[(Team.BLUE, 2)]
    assert fb.kicker_charged and fb.battery_v == pytest.approx(16.2) and fb.last_seq == 0 and fb.link_quality == 1.0
    assert link.feedback[(Team.BLUE, 0)].battery_v == 15.0
    assert link.dropped >= 1
    link.close(stop_robots=False)


def test_pty_with_byte_loss_and_garbage_resynchronises(pty_pair):
    rng = random.Random(1234)
    clock = FakeClock()
    link = RadioLink(str(pty_pair.path), clock=clock)
    robot = RobotRadioDecoder(2)
    sent = 0
    for k in range(40):
        clock.t = k / 60
        rows = ROWS.copy()
        rows[2, 0] = k / 100  # robot 2's vx tells the batches apart
        assert link.send(rows)
        sent += 1
        data = bytearray(pty_pair.read(timeout=0.02))
        if k < 35:  # damage the channel, but leave the last frames intact
            for _ in range(rng.randint(0, 3)):
                del data[rng.randrange(len(data))]
            if rng.random() < 0.5:
                at = rng.randrange(len(data))
                data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 12)))
        cut = rng.randrange(len(data) + 1)
        robot.feed(bytes(data[:cut]), now=clock.t)
        robot.feed(bytes(data[cut:]), now=clock.t)
    assert robot.command(clock.t).vx == pytest.approx(0.39)
    assert robot.last_seq == sent - 1
    assert robot.stats.dropped > 0 and robot.accepted < sent and robot.accepted >= 5
    assert 0.0 < robot.link_quality < 1.0  # some of the last 32 frames were damaged
    link.close(stop_robots=False)


def test_pty_device_disappears_and_reappears(pty_pair, caplog):
    clock = FakeClock()
    link = RadioLink(str(pty_pair.path), clock=clock, backoff_initial_s=0.05)
    robot = RobotRadioDecoder(0)
    assert link.send(ROWS)
    robot.feed(pty_pair.read(), now=0.0)
    assert robot.state(0.0) == "active"
    pty_pair.unplug()
    clock.t = 0.02
    with caplog.at_level("WARNING", logger="sslenv.backends.radio"):
        link.poll()
        link.send(ROWS)
    assert not link.link_up and link.stats.disconnects == 1 and "link down" in caplog.text
    clock.t = 0.08
    link.tick()  # device still absent: a failed reopen, no exception
    assert not link.link_up and link.stats.open_failures >= 1
    pty_pair.plug()
    clock.t = 1.0
    link.tick()
    assert link.link_up and link.stats.reconnects == 1
    robot2 = RobotRadioDecoder(0)
    clock.t = 1.01
    assert link.send(ROWS)
    robot2.feed(pty_pair.read(), now=1.01)
    assert robot2.command(1.01) == RadioCommand(0, vx=1.0, omega=0.5)
    link.close()
    stop = batches_of(FrameReader().feed(pty_pair.read()))
    assert stop and stop[-1].halt_all  # close() stops the robots


# ------------------------------------------------------------------------------------------ robot decoder


def test_robot_decoder_follows_its_own_record_only():
    robot = RobotRadioDecoder(3, "yellow", timeout_s=0.2)
    assert robot.state(0.0) == "no_command" and robot.halted(0.0)
    frame = encode_frame(
        CommandBatch(seq=7, commands=(RadioCommand(3, Team.BLUE, vx=1.0), RadioCommand(4, Team.YELLOW, vx=2.0)))
    )
    robot.feed(frame, now=0.0)
    assert robot.state(0.0) == "no_command" and robot.last_seq is None  # blue 3 and yellow 4 are not us
    robot.feed(encode_frame(CommandBatch(seq=8, commands=(RadioCommand(3, Team.YELLOW, vx=0.7),))), now=0.1)
    assert robot.command(0.1).vx == 0.7 and robot.last_seq == 8
    robot.feed(encode_frame(CommandBatch(seq=8, commands=(RadioCommand(3, Team.YELLOW, vx=0.1),))), now=0.15)
    assert robot.duplicates == 1 and robot.command(0.15).vx == 0.7  # duplicate seq ignored
    assert robot.state(0.3) == "active" and robot.state(0.30001) == "timed_out"
    robot.feed(encode_frame(CommandBatch(seq=9, halt_all=True)), now=0.4)
    assert robot.state(0.4) == "halted" and robot.halt_all_received == 1
    fb = FrameReader().feed(robot.feedback_frame(16.0, ball_in_dribbler=True))
    assert fb == [Feedback(seq=0, robots=(RobotFeedback(3, Team.YELLOW, 16.0, True, False, 1.0, last_seq=9),))]
    robot.feed(encode_frame(Ping(seq=4, token=99)), now=0.5)
    assert FrameReader().feed(robot.pong_frames()) == [Pong(seq=1, ping_seq=4, token=99)]
    assert robot.pong_frames() == b""
    with pytest.raises(ValueError):
        RobotRadioDecoder(16)


@settings(max_examples=40, deadline=None)
@given(st.binary(max_size=600), st.lists(st.integers(0, 1000), max_size=10))
def test_robot_decoder_never_raises_on_garbage_and_stays_stopped(data, cuts):
    robot = RobotRadioDecoder(0)
    points = sorted({c % (len(data) + 1) for c in cuts})
    last = 0
    for p in [*points, len(data)]:
        robot.feed(data[last:p], now=0.0)
        last = p
    assert robot.command(1.0).halt
    assert 0.0 <= robot.link_quality <= 1.0
