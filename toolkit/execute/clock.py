"""Simulated time, with the timer queue that BT.CPP's Timeout, Delay and Sleep use.

BT.CPP runs those nodes on a real ``TimerQueue`` thread whose callbacks fire
*between* ticks. :class:`SimClock` keeps the same shape (timers with a
deadline and a callback taking ``aborted``) but fires them only when the
caller advances time, in deadline order, so an episode is deterministic and
runs as fast as the CPU allows. Milliseconds are the unit, as in BT.CPP's
ports.
"""

from __future__ import annotations

import heapq
import itertools
from typing import Callable

TimerCallback = Callable[[bool], None]


class SimClock:
    """A clock that only moves when told to."""

    def __init__(self, start_ms: float = 0.0):
        self._now = float(start_ms)
        self._heap: list[tuple[float, int]] = []
        self._callbacks: dict[int, TimerCallback] = {}
        self._ids = itertools.count(1)

    def now_ms(self) -> float:
        return self._now

    def now_s(self) -> float:
        return self._now / 1000.0

    def add_timer(self, delay_ms: float, callback: TimerCallback) -> int:
        """Call ``callback(False)`` once ``delay_ms`` of simulated time have passed."""
        timer_id = next(self._ids)
        self._callbacks[timer_id] = callback
        heapq.heappush(self._heap, (self._now + max(0.0, float(delay_ms)), timer_id))
        return timer_id

    def cancel(self, timer_id: int) -> None:
        """Abort a pending timer: its callback runs once with ``aborted=True``."""
        callback = self._callbacks.pop(timer_id, None)
        if callback is not None:
            callback(True)

    def pending(self) -> int:
        return len(self._callbacks)

    def next_deadline(self) -> float | None:
        while self._heap and self._heap[0][1] not in self._callbacks:
            heapq.heappop(self._heap)
        return self._heap[0][0] if self._heap else None

    def advance(self, ms: float, stop: Callable[[], bool] | None = None) -> float:
        """Move time forward by ``ms``, firing due timers in order.

        With ``stop``, time stops right after the first timer whose callback
        makes ``stop()`` true (a wake-up signal interrupting a sleep), and the
        milliseconds actually advanced are returned.
        """
        target = self._now + max(0.0, float(ms))
        start = self._now
        while True:
            deadline = self.next_deadline()
            if deadline is None or deadline > target:
                break
            _, timer_id = heapq.heappop(self._heap)
            callback = self._callbacks.pop(timer_id)
            self._now = max(self._now, deadline)
            callback(False)
            if stop is not None and stop():
                return self._now - start
        self._now = target
        return self._now - start
