"""Finished goals are kept RESULT_RETENTION seconds of steady time: a /clock jump erases no result."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import pytest
from action_msgs.msg import GoalStatus
from builtin_interfaces.msg import Time
from foresight_interfaces.action import SetTable, Transport
from foresight_ros.action_servers import retaining_action_server
from foresight_ros.executive import Executive
from foresight_ros.executive_config import ExecutiveConfig
from rclpy.action import ActionClient
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from spun import SpunContext


class _System(SpunContext):
    """An executive on robot time (use_sim_time), a /clock publisher and an action client, spun in one context."""

    def __init__(self) -> None:
        super().__init__("retention_client")
        self.executive_node = Node(
            "executive_retention", context=self.context, parameter_overrides=[Parameter("use_sim_time", value=True)]
        )
        self.nodes.append(self.executive_node)
        self.executor.add_node(self.executive_node)
        knowledge = SimpleNamespace(object_types=lambda: ["milk"], location_names=lambda: ["table"], grasps=list)
        self.executive = Executive(self.executive_node, ExecutiveConfig(), knowledge)  # type: ignore[arg-type]
        self._clock = self.node.create_publisher(Clock, "/clock", QoSProfile(depth=10))

    def set_clock(self, seconds: int) -> None:
        """Publish robot time ``seconds`` and wait until the executive's clock shows it."""
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            self._clock.publish(Clock(clock=Time(sec=seconds)))
            if abs(self.executive_node.get_clock().now().nanoseconds * 1e-9 - seconds) < 1.0:
                return
            time.sleep(0.05)
        raise AssertionError(f"the executive's clock did not reach {seconds} s")

    def finished_goal(self, client: ActionClient, goal: Any) -> Any:
        """Send ``goal`` (refused as invalid at once) and wait until it has finished; its goal handle."""
        assert client.wait_for_server(timeout_sec=20.0)
        accepted = _wait(client.send_goal_async(goal))
        assert accepted.accepted
        first = _wait(accepted.get_result_async())
        assert first.status == GoalStatus.STATUS_ABORTED, first.status
        return accepted

    def close(self) -> None:
        self.executive.destroy()
        super().close()


def _wait(future: Any, timeout: float = 20.0) -> Any:
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(timeout), "no answer"
    return future.result()


@pytest.fixture()
def system() -> Iterator[_System]:
    system = _System()
    try:
        yield system
    finally:
        system.close()


@pytest.mark.parametrize(("action", "name"), [(Transport, "/executive/transport"), (SetTable, "/executive/set_table")])
def test_a_clock_jump_after_a_goal_keeps_its_result(system: _System, action: Any, name: str) -> None:
    system.set_clock(100)
    client = ActionClient(system.node, action, name)
    goal = Transport.Goal(object_type="spoon", target_location="table") if action is Transport else None
    handle = system.finished_goal(client, goal or SetTable.Goal(object_types=["spoon"]))
    system.set_clock(100 + 24 * 3600)  # a day of robot time at once: far past RESULT_RETENTION
    time.sleep(3.0)
    late = _wait(handle.get_result_async())
    assert late.status == GoalStatus.STATUS_ABORTED, f"status {late.status} (6 = aborted, 0 = unknown: erased)"
    message = late.result.message
    assert "unknown object type 'spoon'" in message, message


def test_results_still_expire_after_the_retention_in_steady_time(system: _System) -> None:
    """Kept, not leaked: a server with a 1 s retention erases the result after that much wall time."""

    def execute(handle: Any) -> Transport.Result:
        handle.abort()
        return Transport.Result(success=False, message="refused")

    server = retaining_action_server(
        system.executive_node, Transport, "/retention/transport", execute, group=ReentrantCallbackGroup(), retention=1
    )
    try:
        system.set_clock(100)
        client = ActionClient(system.node, Transport, "/retention/transport")
        handle = system.finished_goal(client, Transport.Goal())
        system.set_clock(100 + 24 * 3600)
        time.sleep(0.3)
        assert _wait(handle.get_result_async()).result.message == "refused"
        time.sleep(2.0)
        assert _wait(handle.get_result_async()).status == GoalStatus.STATUS_UNKNOWN
    finally:
        server.destroy()
