"""LatestThrottle: at most one item per period, the latest one never lost (the recorder's snapshots)."""

from __future__ import annotations

import pytest
from foresight_ros.recording import LatestThrottle


def test_one_item_per_period_and_the_latest_is_kept() -> None:
    now = [0.0]
    throttle: LatestThrottle[str] = LatestThrottle(5.0, clock=lambda: now[0])
    assert throttle.offer("a") == "a"  # the first passes at once
    now[0] = 1.0
    assert throttle.offer("b") is None and throttle.due() is None  # held: the period has not ended
    now[0] = 2.0
    assert throttle.offer("c") is None  # replaces b
    now[0] = 5.0
    assert throttle.due() == "c" and throttle.due() is None  # released once
    now[0] = 6.0
    assert throttle.offer("d") is None
    assert throttle.flush() == "d" and throttle.flush() is None  # at the end, whatever the time
    now[0] = 11.0
    assert throttle.offer("e") == "e"  # the flush started a period: 6 + 5 <= 11


def test_period_zero_passes_everything() -> None:
    throttle: LatestThrottle[int] = LatestThrottle(0.0, clock=lambda: 0.0)
    assert [throttle.offer(i) for i in range(3)] == [0, 1, 2]
    assert throttle.flush() is None
    with pytest.raises(ValueError, match="negative"):
        LatestThrottle(-1.0)
