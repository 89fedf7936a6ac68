"""Parameter checks rclpy leaves out: exact float ranges, no control characters, a read-only ``use_sim_time``."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
from foresight_ros.parameters import RuntimeParameters, declare, freeze_use_sim_time
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from spun import TEST_DOMAIN, ParameterClient, node_processes


@pytest.fixture()
def context() -> Iterator[Context]:
    """A context of this test only (nothing is spun: in-process calls)."""
    ctx = Context()
    rclpy.init(context=ctx, domain_id=TEST_DOMAIN)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def _node(context: Context, **overrides: Any) -> Node:
    return Node("checks", context=context, parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])


def _settable(node: Node) -> list[Any]:
    applied: list[Any] = []
    settable = RuntimeParameters(node)
    settable.declare("request_timeout", 10.0, "Seconds", applied.append, float_range=(0.1, 600.0))
    settable.declare("cost_function", "a", "Cost", applied.append)
    return applied


@pytest.mark.parametrize("value", [600.0000001, 600.0005, 0.09999999])
def test_a_float_just_outside_its_range_is_refused(context: Context, value: float) -> None:
    node = _node(context)
    try:
        applied = _settable(node)
        (result,) = node.set_parameters([Parameter("request_timeout", value=value)])
        assert not result.successful and "is out of range 0.1..600" in result.reason, result.reason
        assert node.get_parameter("request_timeout").value == 10.0 and applied == []
        (result,) = node.set_parameters([Parameter("request_timeout", value=600.0)])  # the bound itself is fine
        assert result.successful and applied == [600.0]
    finally:
        node.destroy_node()


def test_a_start_value_just_outside_its_range_is_a_startup_error(context: Context) -> None:
    node = _node(context, request_timeout=600.0000001)
    try:
        with pytest.raises(ValueError, match=r"request_timeout: 600\.0000001 is out of range"):
            declare(node, "request_timeout", 10.0, "Seconds", float_range=(0.1, 600.0))
    finally:
        node.destroy_node()


def test_a_name_with_control_characters_is_refused_not_stored(context: Context) -> None:
    node = _node(context, scenario="breakfast\x00.yaml", topics=["/a", "/b\n"])
    try:
        with pytest.raises(ValueError, match=r"scenario: 'breakfast\\x00.yaml' contains control characters"):
            declare(node, "scenario", "breakfast", "Scenario")
        with pytest.raises(ValueError, match="topics: '/b\\\\n' contains control characters"):
            declare(node, "topics", ["/a"], "Topics")
        applied = _settable(node)
        (result,) = node.set_parameters([Parameter("cost_function", value="pick_best\x00junk")])
        assert not result.successful and "contains control characters" in result.reason
        assert "\x00" not in result.reason  # escaped: a NUL would end the reason on the wire
        assert node.get_parameter("cost_function").value == "a" and applied == []
    finally:
        node.destroy_node()


def test_use_sim_time_is_read_only_once_frozen(context: Context) -> None:
    node = _node(context, use_sim_time=True)
    try:
        freeze_use_sim_time(node)
        (result,) = node.set_parameters([Parameter("use_sim_time", value=False)])
        assert not result.successful and "read-only" in result.reason
        assert node.get_parameter("use_sim_time").value is True and node.get_clock().ros_time_is_active
    finally:
        node.destroy_node()


@pytest.fixture()
def running(tmp_path: Path) -> Iterator[ParameterClient]:
    """The /clock source (pr2_motion, on its own clock) and the executive (on robot time) as processes."""
    with node_processes(tmp_path, ("pr2_motion", ()), ("executive", ["-p", "use_sim_time:=true"])):
        caller = ParameterClient()
        try:
            yield caller
        finally:
            caller.close()


@pytest.mark.system
def test_running_nodes_refuse_use_sim_time_and_an_inexact_range(running: ParameterClient) -> None:
    for node, value in (("pr2_motion", False), ("executive", True)):
        ok, reason = running.set(node, "use_sim_time", not value)  # pr2_motion onto its own /clock
        assert not ok and "read-only" in reason, (node, reason)
        assert running.get(node, "use_sim_time") is value
    ok, reason = running.set("executive", "request_timeout", 600.0000001)
    assert not ok and "out of range" in reason, reason
    assert running.get("executive", "request_timeout") == 10.0
    assert running.set("executive", "request_timeout", 600.0) == (True, "")
