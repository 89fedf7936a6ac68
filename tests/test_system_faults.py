"""Faults: a dead backend fails a goal in bounded time; SIGTERM stops every node.

In a module of its own so that no other test's system runs on the domain at the same time.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from system import running_system

pytestmark = pytest.mark.system


def test_dead_perception_fails_in_bounded_time_and_sigterm_stops_all(tmp_path: Path) -> None:
    with running_system(tmp_path, workers=1, projection_runs=2) as (nodes, client):
        perception = next(n for n in nodes.nodes if n.name == "perception_stub")
        perception.signal(signal.SIGKILL)
        assert perception.wait(5.0) is not None
        started = time.monotonic()
        result = client.transport(object_type="milk", target_location="table", timeout=120)
        elapsed = time.monotonic() - started
        assert not result.success
        assert result.failure_type == "backend-unavailable"
        assert "/perception/detect" in result.message
        assert elapsed < 60.0
        codes = nodes.stop(signal.SIGTERM, deadline=5.0)
        assert all(code is not None for code in codes.values()), f"needed SIGKILL: {codes}"
