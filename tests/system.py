"""Helpers for system tests: the whole Foresight system as processes, and a client node."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from foresight_interfaces.action import SetTable, Transport
from foresight_interfaces.msg import BeliefState, TaskTreeEvent
from foresight_interfaces.srv import Detect, Gripper, LookAt, MoveArm, MoveTorso, Navigate
from foresight_ros.channels import (
    BASE_POSE_TOPIC,
    CLOCK_TOPIC,
    GROUND_TRUTH_TOPIC,
    JOINT_STATES_TOPIC,
    PROJECTION_TASK_TREE_TOPIC,
    REAL,
    REALITY_SCENE_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    SET_TABLE_ACTION,
    TRANSPORT_ACTION,
)
from foresight_ros.cli.action_client import send_goal
from foresight_ros.cli.demo import start_system
from foresight_ros.conversions import event_from_msg
from foresight_ros.launcher import NodeSet
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_system_default
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from service_msgs.msg import ServiceEventInfo
from spun import SpunContext
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray


class Client(SpunContext):
    """A test-side node spun in a background thread (in ``namespace``: the system started there)."""

    def __init__(self, name: str = "system_test_client", namespace: str = "") -> None:
        super().__init__(name, threads=4, namespace=namespace)

    def transport(self, timeout: float = 180.0, **fields: Any) -> Transport.Result:
        """Send one Transport goal and wait for its result."""
        return send_goal(self.node, Transport, TRANSPORT_ACTION, Transport.Goal(**fields), timeout=timeout)

    def set_table(self, timeout: float = 600.0, **fields: Any) -> SetTable.Result:
        """Send one SetTable goal and wait for its result."""
        return send_goal(self.node, SetTable, SET_TABLE_ACTION, SetTable.Goal(**fields), timeout=timeout)


REAL_SERVICES = {
    REAL.motion_service("navigate"): Navigate,
    REAL.motion_service("move_torso"): MoveTorso,
    REAL.motion_service("look_at"): LookAt,
    REAL.motion_service("move_arm"): MoveArm,
    REAL.motion_service("gripper"): Gripper,
    REAL.perception_service("detect"): Detect,
}
"""The real backends' services (relative: a client node resolves them in its namespace)."""
REAL_TOPICS = {
    JOINT_STATES_TOPIC: JointState,
    BASE_POSE_TOPIC: PoseStamped,
    CLOCK_TOPIC: Clock,
    GROUND_TRUTH_TOPIC: BeliefState,
    REALITY_SCENE_TOPIC: MarkerArray,
    ROBOT_DESCRIPTION_TOPIC: String,
}


class RealChannelMonitor:
    """Counts everything on the real channels, and the time windows of projected runs.

    The channels of the client's namespace (a system in ``/robot1``: ``/robot1/pr2/navigate``, its
    ``/robot1/clock``); :attr:`real` names them in full.
    """

    def __init__(self, client: Client) -> None:
        self._lock = threading.Lock()
        self.real: list[tuple[str, float]] = []
        self.windows: dict[str, list[float]] = {}
        self.projection_events: dict[str, list[dict[str, Any]]] = {}
        self.topics: list[str] = []
        """The full names of the real topics watched (remappings applied: ``/robot1/clock``)."""
        node = self._node = client.node
        for name, srv in REAL_SERVICES.items():
            node.create_subscription(
                srv.Event,
                f"{name}/_service_event",
                lambda m, info, n=node.resolve_service_name(name): self._service_event(n, m, info),
                qos_profile_system_default,
            )
        for name, msg_type in REAL_TOPICS.items():
            # The publisher's own send time, not the arrival time (discovery and transport lag).
            subscription = node.create_subscription(
                msg_type,
                name,
                lambda _m, info, n=node.resolve_topic_name(name): self._real(n, info["source_timestamp"] * 1e-9),
                10,
            )
            self.topics.append(subscription.topic_name)
        node.create_subscription(TaskTreeEvent, PROJECTION_TASK_TREE_TOPIC, self._projection, TASK_TREE_QOS)

    def _service_event(self, name: str, event: Any, info: Any) -> None:
        # A server publishes a request's receipt and, later, its response. Only the receipt says
        # when the real backend was asked; the response event is stamped after the answer went
        # out, so under load it can trail a projection that the answer itself started.
        if event.info.event_type != ServiceEventInfo.REQUEST_RECEIVED:
            return
        # The send time on the system clock: the event's own stamp is the server's ROS clock,
        # robot time with use_sim_time.
        self._real(name, info["source_timestamp"] * 1e-9)

    def _real(self, name: str, stamp: float) -> None:
        with self._lock:
            self.real.append((name, stamp))

    def _projection(self, event: TaskTreeEvent) -> None:
        with self._lock:
            self.projection_events.setdefault(event.tree_id, []).append(event_from_msg(event))
        if event.parent_path:
            return
        with self._lock:
            window = self.windows.setdefault(event.tree_id, [math.inf, -math.inf])
            for t in (event.created_at, event.started_at, event.ended_at):
                if not math.isnan(t):
                    window[0] = min(window[0], t)
                    window[1] = max(window[1], t)

    def wait_for_publishers(self, projection_publishers: int, timeout: float = 20.0) -> None:
        """Block until this node sees every real topic's publisher and ``projection_publishers`` tree publishers."""
        node = self._node
        ready = wait_until(
            lambda: (
                node.count_publishers(PROJECTION_TASK_TREE_TOPIC) >= projection_publishers
                and all(node.count_publishers(t) >= 1 for t in self.topics)
            ),
            timeout,
        )
        assert ready, "the monitor did not discover the publishers"
        time.sleep(0.5)  # discovery seen here; give the matching of reader and writers a moment

    def clear(self) -> None:
        """Forget what was seen so far (each test then judges only its own traffic)."""
        with self._lock:
            self.real.clear()
            self.windows.clear()
            self.projection_events.clear()

    def during_projection(self) -> list[tuple[str, float, str, float, float]]:
        """Real-channel traffic inside any projected run's [created, ended] window."""
        with self._lock:
            return [
                (n, t, tree, lo, hi) for n, t in self.real for tree, (lo, hi) in self.windows.items() if lo < t < hi
            ]


@contextmanager
def running_system(
    log_dir: Path,
    workers: int = 2,
    projection_runs: int = 4,
    seed: int = 0,
    scenario: str = "breakfast",
    worker_scenario: str | None = None,
    namespace: str = "",
    **options: Any,
) -> Iterator[tuple[NodeSet, Client]]:
    """Start every node and a client; the executive's action server is up when this yields.

    ``namespace`` (``/robot1``) starts the system and the client there. ``options`` go to
    :func:`start_system` (``reality``, ``candidate_order``, ``reach_margin``, ...).
    """
    nodes = NodeSet(log_dir)
    with nodes.running():
        start_system(
            nodes,
            scenario,
            workers,
            seed,
            projection_runs,
            worker_scenario=worker_scenario,
            namespace=namespace,
            **options,
        )
        client = Client(namespace=namespace)
        try:
            from rclpy.action import ActionClient

            probe = ActionClient(client.node, Transport, TRANSPORT_ACTION)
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


def wait_for_backends(node: Node, timeout: float = 60.0) -> None:
    """Block until ``node`` sees every real backend service (a loaded machine can take a while to
    discover them all), so a first goal does not spend the executive's request timeout on discovery."""
    end = time.monotonic() + timeout
    for name, srv in REAL_SERVICES.items():
        # not destroyed: destroying a client while its node spins can break the executor
        client = node.create_client(srv, name)
        assert client.wait_for_service(timeout_sec=max(0.1, end - time.monotonic())), f"no {name}"
    time.sleep(0.5)  # seen here; give the executive's side of the matching a moment too
