"""At most one message per period of a topic, the latest one never lost: what the recorder keeps of the snapshot.

The task-tree snapshot (the whole tree, ~75 kB at a goal's end) comes at most once a second; in a
paced demo it was 56 % of the bag's bytes. The events rebuild the tree at every change anyway, so
a recording keeps one snapshot per period: :meth:`LatestThrottle.offer` passes a message at once
when the period since the last one passed has ended, else holds it (replacing what it held);
:meth:`LatestThrottle.due` releases the held one when its time has come, and :meth:`flush`
releases it whatever the time (at the end of a recording: its last state is kept).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Generic, TypeVar

__all__ = ["LatestThrottle"]

T = TypeVar("T")


class LatestThrottle(Generic[T]):
    """Pass at most one item per ``period`` seconds of ``clock``; the latest item offered is never dropped.

    ``period`` 0 passes every item. Not thread-safe (the recorder calls it from one callback group).
    """

    def __init__(self, period: float, clock: Callable[[], float] = time.monotonic) -> None:
        if period < 0:
            raise ValueError("period must not be negative")
        self._period = period
        self._clock = clock
        self._next = float("-inf")
        self._held: T | None = None

    def offer(self, item: T) -> T | None:
        """``item`` if it may pass now (then nothing is held any more), else None (it is held)."""
        if self._clock() >= self._next:
            return self._pass(item)
        self._held = item
        return None

    def due(self) -> T | None:
        """The held item once its period has ended (None: nothing held, or not yet)."""
        if self._held is not None and self._clock() >= self._next:
            return self._pass(self._held)
        return None

    def flush(self) -> T | None:
        """The held item whatever the time (None: nothing held)."""
        return None if self._held is None else self._pass(self._held)

    def _pass(self, item: T) -> T:
        self._held = None
        self._next = self._clock() + self._period
        return item
