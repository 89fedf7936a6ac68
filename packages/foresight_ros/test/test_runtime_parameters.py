"""``ros2 param set`` on the executive: settable parameters change (checked) and take effect; the rest are read-only."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import send_goal
from spun import ParameterClient, node_processes

pytestmark = pytest.mark.system  # every test here starts an executive process


@pytest.fixture()
def executive(tmp_path: Path) -> Iterator[ParameterClient]:
    """An executive alone (no backends, no workers) and a client of its parameter services."""
    with node_processes(tmp_path, ("executive", ["-p", "projection_runs:=4"])):
        caller = ParameterClient()
        try:
            yield caller
        finally:
            caller.close()


def test_settable_parameters_change_checked_and_take_effect(executive: ParameterClient) -> None:
    assert executive.set("executive", "projection_runs", 0) == (True, "")
    assert executive.get("executive", "projection_runs") == 0
    ok, reason = executive.set("executive", "projection_runs", 65)  # the descriptor's range 0..64
    assert not ok and executive.get("executive", "projection_runs") == 0
    ok, reason = executive.set("executive", "projection_runs", "four")  # another type
    assert not ok and executive.get("executive", "projection_runs") == 0

    ok, reason = executive.set("executive", "cost_function", "pick_worst")
    assert not ok and "unknown cost_function 'pick_worst'" in reason
    assert executive.set("executive", "cost_function", "pick_best_parameters_by_distance") == (True, "")

    assert executive.set("executive", "request_timeout", 0.5) == (True, "")
    assert not executive.set("executive", "request_timeout", 0.0)[0]  # below 0.1 s
    assert executive.get("executive", "request_timeout") == 0.5

    # In effect: with no backend running, the goal fails after the new 0.5 s (not 10 s), without projection.
    started = time.monotonic()
    result = send_goal(
        executive.node,
        Transport,
        "/executive/transport",
        Transport.Goal(object_type="milk", target_location="table", projection_runs=-1),
        timeout=60.0,
    )
    elapsed = time.monotonic() - started
    assert result.failure_type == "backend-unavailable" and "0.5 s" in result.message, result.message
    assert list(result.projection) == [] and elapsed < 8.0


@pytest.mark.parametrize(("name", "value"), [("scenario", "other"), ("seed", 3), ("projection_workers", ["w9"])])
def test_the_other_parameters_stay_read_only(executive: ParameterClient, name: str, value: Any) -> None:
    ok, reason = executive.set("executive", name, value)
    assert not ok and "read-only" in reason
