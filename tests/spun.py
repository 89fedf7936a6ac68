"""A test-side ROS context of its own: nodes spun in a background thread, calls bounded by a deadline.

Importable from every test (``pythonpath = ["tests"]`` in pyproject.toml).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import rclpy
from foresight_ros.channels import NAMESPACED_REMAPS
from foresight_ros.launcher import NodeSet, executable
from foresight_ros.runtime import YieldingExecutor
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python

TEST_DOMAIN = int(os.environ.get("FORESIGHT_TEST_DOMAIN_ID") or 51 + os.getpid() % 50)
"""This test run's ROS domain: ``scripts/test`` sets FORESIGHT_TEST_DOMAIN_ID (one per run, so
concurrent runs never see each other). IDs above 101 map DDS ports into the ephemeral range."""


class SpunContext:
    """An rclpy context on :data:`TEST_DOMAIN` whose nodes a background executor spins.

    Its nodes are in ``namespace`` (``/robot1``: they reach a system started there, relative names
    resolve into it, and ``/clock``, ``/tf``, ``/tf_static`` are remapped into it as the system's are).
    """

    def __init__(self, *names: str, threads: int = 2, namespace: str = "") -> None:
        self.namespace = namespace
        self.context = Context()
        rclpy.init(context=self.context, domain_id=TEST_DOMAIN)
        self.executor = YieldingExecutor(num_threads=threads, context=self.context)
        self.nodes: list[Node] = []
        self._clients: dict[str, Any] = {}
        for name in names:
            self.add_node(name)
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)
        self._thread.start()

    @property
    def node(self) -> Node:
        """The first node."""
        return self.nodes[0]

    def add_node(self, name: str) -> Node:
        """A new node of this context (in its namespace), spun from now on."""
        remaps = [arg for s, t in NAMESPACED_REMAPS for arg in ("-r", f"{s}:={t}")] if self.namespace.strip("/") else []
        node = Node(
            name,
            namespace=self.namespace or None,
            context=self.context,
            cli_args=["--ros-args", *remaps] if remaps else None,
        )
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 30.0, attempts: int = 1) -> Any:
        """Call service ``name`` (its client is kept); fails the test when it is not up or does not answer.

        ``attempts`` > 1 (only for a request that may be sent twice, a read) splits ``timeout``
        into that many tries: a request sent while a restarted server is still undiscovered is lost.
        """
        client = self._clients.get(name) or self._clients.setdefault(name, self.node.create_client(srv_type, name))
        assert client.wait_for_service(timeout_sec=timeout), f"{name} never came up"
        for _ in range(attempts):
            done = threading.Event()
            future = client.call_async(request)
            future.add_done_callback(lambda _f, answered=done: answered.set())
            if done.wait(timeout / attempts):
                return future.result()
            client.remove_pending_request(future)
        raise AssertionError(f"{name} did not answer within {timeout} s")

    def close(self) -> None:
        """Stop spinning, destroy the nodes, shut the context down."""
        self.executor.shutdown(timeout_sec=2.0)
        self._thread.join(5.0)  # a spin thread still in rcl at interpreter exit aborts the process
        for node in self.nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> SpunContext:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


class ParameterClient(SpunContext):
    """A client of other nodes' parameter services (what ``ros2 param set/get`` calls)."""

    def __init__(self, name: str = "param_test_client") -> None:
        super().__init__(name)

    def set(self, node: str, name: str, value: Any) -> tuple[bool, str]:
        """SetParameters of ``node`` with one parameter: (successful, reason)."""
        request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        (result,) = self.call(SetParameters, f"/{node}/set_parameters", request, timeout=60.0).results
        return result.successful, result.reason

    def get(self, node: str, name: str) -> Any:
        """The value of ``node``'s parameter ``name``."""
        request = GetParameters.Request(names=[name])
        (value,) = self.call(GetParameters, f"/{node}/get_parameters", request, timeout=60.0).values
        return parameter_value_to_python(value)


@contextmanager
def node_processes(log_dir: Path, *nodes: tuple[str, Sequence[str]]) -> Iterator[NodeSet]:
    """The foresight_ros executables ``(name, ros_args)`` as processes on this run's domain, stopped
    on exit; the test is skipped where they are not built."""
    for name, _ in nodes:
        try:
            executable(name)
        except FileNotFoundError as e:
            pytest.skip(str(e))
    os.environ["ROS_DOMAIN_ID"] = str(TEST_DOMAIN)
    started = NodeSet(log_dir)
    with started.running():
        for name, args in nodes:
            started.start(name, ros_args=args)
        yield started
