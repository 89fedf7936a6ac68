"""Publish task-tree events live: a TaskTree listener that sends every change as a TaskTreeEvent.

With a snapshot topic it also keeps the latest state of every task of the current tree and
publishes it, latched, as one TaskTreeSnapshot at most every ``snapshot_period`` seconds (on a
steady timer, whatever clock the node follows), so a viewer that joins late sees the whole tree.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from typing import Any

from foresight_interfaces.msg import TaskTreeEvent, TaskTreeSnapshot
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .conversions import event_to_msg

__all__ = ["SNAPSHOT_QOS", "TASK_TREE_QOS", "TaskTreePublisher"]

TASK_TREE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""Reliable and deep: a recorder must not lose an event even when a projection burst arrives."""

SNAPSHOT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""Latched: a subscriber that joins late gets the latest snapshot."""


class TaskTreePublisher:
    """Callable listener for :meth:`foresight.task_tree.TaskTree.add_listener`."""

    def __init__(self, node: Node, topic: str, snapshot_topic: str | None = None, snapshot_period: float = 1.0) -> None:
        self._node = node
        self._publisher = node.create_publisher(TaskTreeEvent, topic, TASK_TREE_QOS)
        self.published = 0
        self._lock = threading.Lock()
        self._tree_id = ""
        self._tasks: dict[str, TaskTreeEvent] = {}
        self._changed = False
        self._snapshots = None
        if snapshot_topic is not None:
            self._snapshots = node.create_publisher(TaskTreeSnapshot, snapshot_topic, SNAPSHOT_QOS)
            node.create_timer(snapshot_period, self.publish_snapshot, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def wait_for_subscriber(self, node_name: str, timeout: float) -> bool:
        """Block (at most ``timeout`` s) until node ``node_name`` subscribes and every known subscriber
        is matched to this publisher; whether that happened.

        The events are volatile: a subscriber this publisher has not matched yet misses them, so a
        recorder that starts with the system would lose a first goal's first events.
        """
        topic = self._publisher.topic_name
        end = time.monotonic() + timeout
        while True:
            # A latched (transient-local) reader never matches this volatile writer: not waited for.
            known = [
                s
                for s in self._node.get_subscriptions_info_by_topic(topic)
                if s.qos_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL
            ]
            if any(s.node_name == node_name for s in known) and self._publisher.get_subscription_count() >= len(known):
                return True
            if time.monotonic() >= end:
                return False
            time.sleep(0.05)

    def has_subscribers(self) -> bool:
        """Whether any subscriber is matched to the events now (the events are volatile: without one a
        published event reaches no one)."""
        return self._publisher.get_subscription_count() > 0

    def __call__(self, event: Mapping[str, Any]) -> None:
        self.publish(event_to_msg(event))

    def publish(self, msg: TaskTreeEvent) -> None:
        """Publish an event already in message form."""
        self._publisher.publish(msg)
        self.published += 1
        if self._snapshots is not None:
            with self._lock:
                if msg.tree_id != self._tree_id:
                    self._tree_id, self._tasks = msg.tree_id, {}
                self._tasks[msg.path] = msg
                self._changed = True

    def publish_snapshot(self) -> bool:
        """Publish the current tree's snapshot if it changed since the last one; whether it did."""
        if self._snapshots is None:
            return False
        with self._lock:
            if not self._changed:
                return False
            snapshot = TaskTreeSnapshot(tree_id=self._tree_id, tasks=list(self._tasks.values()))
            self._changed = False
        self._snapshots.publish(snapshot)
        return True
