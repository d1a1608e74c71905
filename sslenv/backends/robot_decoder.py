"""The robot side of the radio protocol: a reference decoder for firmware authors and for tests.

A robot listens to every frame the base station transmits, keeps the latest command addressed to it and
stops by itself when commands go stale. :class:`RobotRadioDecoder` does exactly what the firmware must do
(``docs/radio_protocol.md``, section "Robot behaviour"):

- decode the byte stream with :class:`~sslenv.protocols.radio.FrameReader` (garbage and loss cost frames,
  never the robot);
- accept a :class:`~sslenv.protocols.radio.CommandBatch` that holds a record for its (team, id), or that has
  the HALT_ALL flag; ignore a batch whose sequence number equals the last accepted one (a duplicate);
- act on the latest accepted command for at most ``timeout_s`` seconds; without a newer one, halt;
- answer with :class:`~sslenv.protocols.radio.Feedback` frames (battery, ball sensor, kicker, link quality
  and the sequence number of the last accepted batch).

It does no I/O: feed it bytes from wherever they come from (a pty, a socket, a test) with a timestamp.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable

from sslenv.protocols.radio import (
    CommandBatch,
    Feedback,
    FrameReader,
    FrameStats,
    Message,
    Ping,
    Pong,
    RadioCommand,
    RobotFeedback,
    encode_frame,
    seq_next,
)
from sslenv.types import Team

__all__ = ["RobotRadioDecoder", "DEFAULT_ROBOT_TIMEOUT_S"]

DEFAULT_ROBOT_TIMEOUT_S = 0.2
"""A robot halts when it has had no valid command for this long (s)."""

_QUALITY_WINDOW = 32


class RobotRadioDecoder:
    """Robot-side receiver for one robot.

    Args:
        robot_id: The robot's id within its team, 0–15.
        team: The robot's team colour.
        timeout_s: Halt when the last accepted command is older than this (s).
        clock: Monotonic clock (s) used when a method is called without ``now``.
    """

    def __init__(
        self,
        robot_id: int,
        team: Team | str = Team.BLUE,
        *,
        timeout_s: float = DEFAULT_ROBOT_TIMEOUT_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not 0 <= int(robot_id) <= 15:
            raise ValueError(f"robot_id={robot_id!r} is out of range [0, 15]")
        if not timeout_s > 0:
            raise ValueError(f"timeout_s={timeout_s!r} must be positive")
        self.robot_id = int(robot_id)
        self.team = Team.parse(team)
        self.timeout_s = float(timeout_s)
        self.clock = clock
        self.reader = FrameReader()
        self.last_seq: int | None = None
        """Sequence number of the last accepted command batch."""
        self.accepted = 0
        """Command batches accepted (addressed to this robot or HALT_ALL)."""
        self.duplicates = 0
        """Batches ignored because their sequence number equals the last accepted one."""
        self.halt_all_received = 0
        """Accepted batches that had the HALT_ALL flag."""
        self._latest: RadioCommand | None = None
        self._latest_time: float | None = None
        self._tx_seq = 0
        self._outcomes: deque[bool] = deque(maxlen=_QUALITY_WINDOW)
        self._pending_pongs: list[Pong] = []

    @property
    def stats(self) -> FrameStats:
        """Counters of the frame reader (frames, corrupt, oversized, bytes discarded)."""
        return self.reader.stats

    def _now(self, now: float | None) -> float:
        return self.clock() if now is None else float(now)

    def feed(self, data: bytes | bytearray | memoryview, now: float | None = None) -> list[Message]:
        """Take received bytes (any chunking); return every message decoded from them, oldest first.

        Args:
            data: Bytes as they came off the radio.
            now: Time of reception (s); the clock when None.
        """
        now = self._now(now)
        before_ok, before_bad = self.reader.stats.frames, self.reader.stats.dropped
        messages = self.reader.feed(data)
        self._outcomes.extend([False] * (self.reader.stats.dropped - before_bad))
        self._outcomes.extend([True] * (self.reader.stats.frames - before_ok))
        for m in messages:
            if isinstance(m, CommandBatch):
                self._accept(m, now)
            elif isinstance(m, Ping):
                self._pending_pongs.append(Pong(seq=0, ping_seq=m.seq, token=m.token))
        return messages

    def _accept(self, batch: CommandBatch, now: float) -> None:
        mine = batch.command_for(self.robot_id, self.team)
        if mine is None and not batch.halt_all:
            return
        if self.last_seq is not None and batch.seq == self.last_seq:
            self.duplicates += 1
            return
        if batch.halt_all:
            self.halt_all_received += 1
            mine = RadioCommand.stop(self.robot_id, self.team)
        self._latest = mine
        self._latest_time = now
        self.last_seq = batch.seq
        self.accepted += 1

    def timed_out(self, now: float | None = None) -> bool:
        """True when no command has been accepted for more than ``timeout_s`` (or none ever)."""
        now = self._now(now)
        return self._latest_time is None or now - self._latest_time > self.timeout_s

    def command(self, now: float | None = None) -> RadioCommand:
        """What the robot must execute now: the latest accepted command, or a halt when it timed out."""
        if self._latest is None or self.timed_out(now):
            return RadioCommand.stop(self.robot_id, self.team)
        return self._latest

    def halted(self, now: float | None = None) -> bool:
        """True when the robot must stand still with kicker and dribbler off."""
        return self.command(now).halt

    def state(self, now: float | None = None) -> str:
        """``"no_command"``, ``"timed_out"``, ``"halted"`` (by a halt record or HALT_ALL) or ``"active"``."""
        if self._latest is None:
            return "no_command"
        if self.timed_out(now):
            return "timed_out"
        return "halted" if self._latest.halt else "active"

    @property
    def link_quality(self) -> float:
        """Fraction of the last 32 received frames that decoded (1.0 before any frame)."""
        if not self._outcomes:
            return 1.0
        return sum(self._outcomes) / len(self._outcomes)

    def feedback(
        self,
        battery_v: float,
        *,
        ball_in_dribbler: bool = False,
        kicker_charged: bool = False,
        link_quality: float | None = None,
    ) -> Feedback:
        """This robot's feedback message (consumes one sequence number of the robot's own counter).

        Args:
            battery_v: Battery voltage (V).
            ball_in_dribbler: Ball sensor state.
            kicker_charged: Kicker capacitor state.
            link_quality: In [0, 1]; the measured :attr:`link_quality` when None.
        """
        quality = self.link_quality if link_quality is None else link_quality
        record = RobotFeedback(
            robot_id=self.robot_id,
            team=self.team,
            battery_v=battery_v,
            ball_in_dribbler=ball_in_dribbler,
            kicker_charged=kicker_charged,
            link_quality=quality,
            last_seq=self.last_seq,
        )
        message = Feedback(seq=self._tx_seq, robots=(record,))
        self._tx_seq = seq_next(self._tx_seq)
        return message

    def feedback_frame(self, battery_v: float, **kwargs: object) -> bytes:
        """:meth:`feedback` encoded for the wire (COBS frame with its 0x00 delimiter)."""
        return encode_frame(self.feedback(battery_v, **kwargs))  # type: ignore[arg-type]

    def pong_frames(self) -> bytes:
        """Frames answering every ping received since the last call (empty when none)."""
        out = bytearray()
        for p in self._pending_pongs:
            out += encode_frame(Pong(seq=self._tx_seq, ping_seq=p.ping_seq, token=p.token))
            self._tx_seq = seq_next(self._tx_seq)
        self._pending_pongs.clear()
        return bytes(out)
