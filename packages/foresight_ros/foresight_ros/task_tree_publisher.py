"""Publish task-tree events live: a TaskTree listener that sends every change as a TaskTreeEvent."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from foresight_interfaces.msg import TaskTreeEvent
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .conversions import event_to_msg

__all__ = ["TASK_TREE_QOS", "TaskTreePublisher"]

TASK_TREE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""Reliable and deep: a recorder must not lose an event even when a projection burst arrives."""


class TaskTreePublisher:
    """Callable listener for :meth:`foresight.task_tree.TaskTree.add_listener`."""

    def __init__(self, node: Node, topic: str) -> None:
        self._publisher = node.create_publisher(TaskTreeEvent, topic, TASK_TREE_QOS)
        self.published = 0

    def __call__(self, event: Mapping[str, Any]) -> None:
        self.publish(event_to_msg(event))

    def publish(self, msg: TaskTreeEvent) -> None:
        """Publish an event already in message form."""
        self._publisher.publish(msg)
        self.published += 1
