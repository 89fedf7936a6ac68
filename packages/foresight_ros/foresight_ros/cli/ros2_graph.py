"""The ROS side of the ``ros2`` subset: one hidden node that looks at the graph, calls parameter
and other services, and subscribes to a topic. Parsing and printing live in ``ros2_values``."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

import rclpy
from rcl_interfaces.msg import ListParametersResult, Parameter, ParameterValue, SetParametersResult
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from .ros2_values import CliError, absolute_name

__all__ = ["Graph", "graph"]

_POLL = 0.1
"""Seconds between looks at the graph while waiting for discovery."""
_STABLE = 0.3
"""Seconds the graph must stay unchanged before a list is printed (after ``--spin-time``)."""
_REANNOUNCE = 3.5
"""Seconds a list waits while it sees no other node: a participant that missed this one's first
announcements (seen right after a large transient-local message went to a reader that then left)
answers at its next periodic one, every 3 s (``leaseAnnouncement`` in config/fastdds_loopback.xml)."""

T = TypeVar("T")


class Graph:
    """A hidden node (``_ros2cli_<pid>``, left out of ``node list``) on ``ROS_DOMAIN_ID``."""

    def __init__(self, node: Node, executor: SingleThreadedExecutor) -> None:
        self.node = node
        self.executor = executor

    # ------------------------------------------------------------ discovery

    def _wait(self, probe: Callable[[], T | None], timeout: float) -> T | None:
        """``probe()`` once it is not None, or None after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            found = probe()
            if found is not None or time.monotonic() >= deadline:
                return found
            self.executor.spin_once(timeout_sec=_POLL)

    def settle(self, spin_time: float) -> None:
        """Wait ``spin_time`` seconds for discovery, then until the graph stops changing (at most
        as long again); while no other node is seen, up to :data:`_REANNOUNCE` s."""
        started = time.monotonic()
        last = self._snapshot()
        changed = started
        while True:
            now = time.monotonic()
            alone = len(last[0]) <= 1 and now - started < _REANNOUNCE
            if (
                not alone
                and now - started >= spin_time
                and (now - changed >= _STABLE or now - started >= 2 * spin_time)
            ):
                return
            self.executor.spin_once(timeout_sec=_POLL)
            current = self._snapshot()
            if current != last:
                last, changed = current, time.monotonic()

    def _snapshot(self) -> tuple[Any, ...]:
        return (
            tuple(self.node.get_node_names_and_namespaces()),
            tuple((n, tuple(t)) for n, t in self.node.get_topic_names_and_types()),
            tuple((n, tuple(t)) for n, t in self.node.get_service_names_and_types()),
        )

    def node_names(self, include_hidden: bool = False) -> list[str]:
        """The full names of the nodes on the graph, sorted; hidden ones (``_name``) only if asked."""
        names = set()
        for name, namespace in self.node.get_node_names_and_namespaces():
            if include_hidden or not name.startswith("_"):
                names.add(namespace.rstrip("/") + "/" + name)
        return sorted(names)

    def require_node(self, name: str, timeout: float) -> str:
        """``name`` as a full node name, once it is on the graph; :class:`CliError` if it never comes."""
        full = absolute_name(name)
        if self._wait(lambda: full if full in self.node_names(include_hidden=True) else None, timeout) is None:
            raise CliError(f"Node not found: {full}")
        return full

    def topics(self) -> list[tuple[str, list[str]]]:
        """(topic, types) on the graph, sorted by name."""
        return sorted(self.node.get_topic_names_and_types())

    def services(self) -> list[tuple[str, list[str]]]:
        """(service, types) on the graph, sorted by name."""
        return sorted(self.node.get_service_names_and_types())

    def topic_types(self, topic: str, timeout: float) -> list[str]:
        """The types ``topic`` is published or subscribed with, waiting up to ``timeout`` s for it."""
        found = self._wait(lambda: dict(self.node.get_topic_names_and_types()).get(topic), timeout)
        return list(found or [])

    def service_types(self, service: str, timeout: float) -> list[str]:
        """The types ``service`` is served with, waiting up to ``timeout`` s for it."""
        found = self._wait(lambda: dict(self.node.get_service_names_and_types()).get(service), timeout)
        return list(found or [])

    # ------------------------------------------------------------ services

    def call(self, srv_type: Any, service: str, request: Any, timeout: float) -> Any:
        """The response of ``service`` to ``request``; :class:`CliError` when it is not there or
        does not answer within ``timeout`` seconds."""
        client = self.node.create_client(srv_type, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise CliError(f"Service {service} is not available (waited {timeout:g} s)")
            future = client.call_async(request)
            self.executor.spin_until_future_complete(future, timeout_sec=timeout)
            if not future.done():
                client.remove_pending_request(future)
                raise CliError(f"Service {service} did not answer within {timeout:g} s")
            return future.result()
        finally:
            self.node.destroy_client(client)

    def list_parameters(self, node: str, timeout: float) -> list[str]:
        """The names of ``node``'s parameters, sorted."""
        response = self.call(ListParameters, f"{node}/list_parameters", ListParameters.Request(), timeout)
        result: ListParametersResult = response.result
        return sorted(result.names)

    def get_parameters(self, node: str, names: list[str], timeout: float) -> list[ParameterValue]:
        """The values of ``node``'s parameters ``names`` (empty if one is not declared)."""
        response = self.call(GetParameters, f"{node}/get_parameters", GetParameters.Request(names=names), timeout)
        return list(response.values)

    def set_parameter(self, node: str, name: str, value: ParameterValue, timeout: float) -> SetParametersResult:
        """Set ``node``'s parameter ``name``: the node's answer (successful, reason)."""
        request = SetParameters.Request(parameters=[Parameter(name=name, value=value)])
        (result,) = self.call(SetParameters, f"{node}/set_parameters", request, timeout).results
        return result

    # ------------------------------------------------------------ topics

    def publisher_qos(self, topic: str, reliability: str | None, durability: str | None, depth: int) -> QoSProfile:
        """A subscription's QoS matching every publisher of ``topic`` (as ``ros2 topic echo``
        chooses: reliable / transient local only if all publishers offer it), the given policies first."""
        publishers = self.node.get_publishers_info_by_topic(topic)
        profile = QoSProfile(depth=depth)
        profile.reliability = ReliabilityPolicy.BEST_EFFORT
        profile.durability = DurabilityPolicy.VOLATILE
        if publishers and all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers):
            profile.reliability = ReliabilityPolicy.RELIABLE
        if publishers and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers):
            profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
        if reliability is not None:
            profile.reliability = ReliabilityPolicy[reliability.upper()]
        if durability is not None:
            profile.durability = DurabilityPolicy[durability.upper()]
        return profile

    def echo(
        self,
        msg_type: Any,
        topic: str,
        qos: QoSProfile,
        show: Callable[[Any], None],
        *,
        once: bool,
        timeout: float | None,
    ) -> int:
        """Show each message on ``topic`` until the first (``once``), ``timeout`` s or Ctrl-C: how many arrived."""
        received: list[Any] = []

        def on_message(msg: Any) -> None:
            if not (once and received):
                received.append(msg)
                show(msg)

        subscription = self.node.create_subscription(msg_type, topic, on_message, qos)
        deadline = None if timeout is None else time.monotonic() + timeout
        try:
            while not (once and received) and (deadline is None or time.monotonic() < deadline):
                self.executor.spin_once(timeout_sec=_POLL)
        finally:
            self.node.destroy_subscription(subscription)
        return len(received)


@contextmanager
def graph() -> Iterator[Graph]:
    """A :class:`Graph` for one command, shut down after it."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node(f"_ros2cli_{os.getpid()}", context=context, start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield Graph(node, executor)
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown(context=context)
