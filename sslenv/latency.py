"""A time-released delay line (SPEC §4: latency is a queue released by time, cleared on reset)."""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

__all__ = ["DelayLine"]

T = TypeVar("T")


class DelayLine(Generic[T]):
    """Items go in with a release time and come out, in order, once the clock passes it.

    >>> line = DelayLine()
    >>> line.push(0.1, "a"); line.push(0.2, "b")
    >>> line.pop_ready(0.15)
    ['a']
    >>> line.pop_ready(0.15)
    []
    >>> line.clear(); len(line)
    0
    """

    def __init__(self) -> None:
        self._queue: deque[tuple[float, T]] = deque()

    def push(self, release_time: float, item: T) -> None:
        """Queue ``item`` for release at ``release_time`` (s). Items released out of order wait their turn."""
        self._queue.append((release_time, item))

    def pop_ready(self, now: float) -> list[T]:
        """Every item whose release time is ``<= now``, oldest first (a small tolerance absorbs rounding)."""
        q = self._queue
        out: list[T] = []
        limit = now + 1e-9
        while q and q[0][0] <= limit:
            out.append(q.popleft()[1])
        return out

    def clear(self) -> None:
        """Drop everything queued."""
        self._queue.clear()

    def __len__(self) -> int:
        return len(self._queue)
