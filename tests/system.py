"""Helpers for system tests: the whole Foresight system as processes, and a client node."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import rclpy
from foresight_interfaces.action import SetTable, Transport
from foresight_ros.cli.action_client import send_goal
from foresight_ros.cli.demo import start_system
from foresight_ros.launcher import NodeSet
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node


class Client:
    """A test-side node spun in a background thread."""

    def __init__(self, name: str = "system_test_client") -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node: Node = rclpy.create_node(name, context=self.context)
        self.executor = MultiThreadedExecutor(num_threads=4, context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)
        self._thread.start()

    def transport(self, timeout: float = 180.0, **fields: Any) -> Transport.Result:
        """Send one Transport goal and wait for its result."""
        return send_goal(self.node, Transport, "/executive/transport", Transport.Goal(**fields), timeout=timeout)

    def set_table(self, timeout: float = 600.0, **fields: Any) -> SetTable.Result:
        """Send one SetTable goal and wait for its result."""
        return send_goal(self.node, SetTable, "/executive/set_table", SetTable.Goal(**fields), timeout=timeout)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextmanager
def running_system(
    log_dir: Path, workers: int = 2, projection_runs: int = 4, seed: int = 0, scenario: str = "breakfast"
) -> Iterator[tuple[NodeSet, Client]]:
    """Start every node and a client; the executive's action server is up when this yields."""
    nodes = NodeSet(log_dir)
    with nodes.running():
        start_system(nodes, scenario, workers, seed, projection_runs)
        client = Client()
        try:
            from rclpy.action import ActionClient

            probe = ActionClient(client.node, Transport, "/executive/transport")
            assert probe.wait_for_server(timeout_sec=60.0), f"executive did not come up; logs in {log_dir}"
            probe.destroy()
            yield nodes, client
        finally:
            client.close()


def wait_until(condition: Callable[[], bool], timeout: float, step: float = 0.05) -> bool:
    """Poll ``condition`` until it holds or ``timeout`` s pass."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(step)
    return condition()
