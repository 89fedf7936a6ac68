"""``ros2 param set`` on the executive: settable parameters change (checked) and take effect; the rest are read-only."""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import send_goal
from foresight_ros.launcher import NodeSet, executable
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter, parameter_value_to_python
from spun import TEST_DOMAIN, SpunContext


class _Caller(SpunContext):
    """A client of the executive's parameter services."""

    def __init__(self) -> None:
        super().__init__("param_test_client")

    def set(self, name: str, value: Any) -> tuple[bool, str]:
        """SetParameters with one parameter: (successful, reason)."""
        request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        (result,) = self.call(SetParameters, "/executive/set_parameters", request, timeout=60.0).results
        return result.successful, result.reason

    def get(self, name: str) -> Any:
        request = GetParameters.Request(names=[name])
        (value,) = self.call(GetParameters, "/executive/get_parameters", request, timeout=60.0).values
        return parameter_value_to_python(value)


@pytest.fixture()
def executive(tmp_path: Path) -> Iterator[_Caller]:
    """An executive alone (no backends, no workers) and a client of its parameter services."""
    try:
        executable("executive")
    except FileNotFoundError as e:
        pytest.skip(str(e))
    os.environ["ROS_DOMAIN_ID"] = str(TEST_DOMAIN)
    nodes = NodeSet(tmp_path)
    with nodes.running():
        nodes.start("executive", ros_args=["-p", "projection_runs:=4"])
        caller = _Caller()
        try:
            yield caller
        finally:
            caller.close()


def test_settable_parameters_change_checked_and_take_effect(executive: _Caller) -> None:
    assert executive.set("projection_runs", 0) == (True, "")
    assert executive.get("projection_runs") == 0
    ok, reason = executive.set("projection_runs", 65)  # the descriptor's range 0..64
    assert not ok and executive.get("projection_runs") == 0
    ok, reason = executive.set("projection_runs", "four")  # another type
    assert not ok and executive.get("projection_runs") == 0

    ok, reason = executive.set("cost_function", "pick_worst")
    assert not ok and "unknown cost_function 'pick_worst'" in reason
    assert executive.set("cost_function", "pick_best_parameters_by_distance") == (True, "")

    assert executive.set("request_timeout", 0.5) == (True, "")
    assert not executive.set("request_timeout", 0.0)[0]  # below 0.1 s
    assert executive.get("request_timeout") == 0.5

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
def test_the_other_parameters_stay_read_only(executive: _Caller, name: str, value: Any) -> None:
    ok, reason = executive.set(name, value)
    assert not ok and "read-only" in reason
