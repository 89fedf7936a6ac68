"""``ros2 run foresight_ros task_tree_recorder``: the real and every projected task tree, to MCAP.

One rosbag2-compatible MCAP file per session (see :mod:`foresight_ros.recording`). The
callbacks only hand the raw CDR bytes to a :class:`~foresight_ros.recording.QueuedRecorder`,
whose thread writes them and ends a chunk every ``flush_interval`` seconds, so a kill -9 loses at
most that much. SIGINT/SIGTERM finish the file with its summary.

Parameters: ``output`` (file; default ``<run_dir>/task_trees.mcap``), ``run_dir`` (default
``runs/<UTC timestamp>``), ``record_context`` and ``context_topics`` (``/topic`` of a known
type or ``/topic:pkg/msg/Type``), ``seed`` and ``scenario`` (for the metadata record),
``flush_interval``, ``chunk_size``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from datetime import UTC, datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..channels import PROJECTION_TASK_TREE_TOPIC, TASK_TREE_TOPIC
from ..parameters import declare
from ..recording import EVENT_TYPE, McapRecorder, QueuedRecorder, message_class
from ..runtime import run_node
from ..task_tree_publisher import TASK_TREE_QOS

__all__ = ["CONTEXT_TOPICS", "TaskTreeRecorderNode", "main"]

_LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
_SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

CONTEXT_TOPICS: dict[str, tuple[str, QoSProfile]] = {
    "/pr2/joint_states": ("sensor_msgs/msg/JointState", _SENSOR),
    "/pr2/base_pose": ("geometry_msgs/msg/PoseStamped", _LATCHED),
    "/reality/ground_truth": ("foresight_interfaces/msg/BeliefState", _LATCHED),
}
"""Context recorded by default: type and the QoS the publishers offer."""


def _version() -> str:
    try:
        return version("foresight_ros")
    except PackageNotFoundError:
        return "unknown"


class TaskTreeRecorderNode(Node):
    """Subscribes raw to the task-tree (and context) topics; a thread writes the MCAP file."""

    def __init__(self) -> None:
        # No rosout: the final "recorded N messages" line comes after the context has shut down.
        super().__init__("task_tree_recorder", enable_rosout=False)
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
        run_dir = declare(self, "run_dir", "", "Run folder (default runs/<UTC timestamp>)") or f"runs/{stamp}"
        output = declare(self, "output", "", "MCAP file (default <run_dir>/task_trees.mcap)")
        record_context = declare(self, "record_context", True, "Also record the context topics")
        context = declare(
            self,
            "context_topics",
            list(CONTEXT_TOPICS),
            "Context topics: /topic (known type) or /topic:pkg/msg/Type",
        )
        seed = declare(self, "seed", 0, "Seed of the session (metadata only)", int_range=(0, 2**31 - 1))
        scenario = declare(self, "scenario", "", "Scenario of the session (metadata only)")
        flush_interval = declare(self, "flush_interval", 0.5, "Seconds between chunk flushes", float_range=(0.01, 60.0))
        chunk_size = declare(self, "chunk_size", 64 * 1024, "Chunk size, bytes", int_range=(1024, 64 * 1024 * 1024))
        path = Path(output or Path(run_dir) / "task_trees.mcap")
        recorder = McapRecorder(
            path,
            {
                "seed": str(seed),
                "scenario": scenario,
                "version": _version(),
                "started": datetime.now(UTC).isoformat(),
                "recorder": "foresight_ros task_tree_recorder",
            },
            chunk_size=chunk_size,
        )
        topics: dict[str, tuple[str, QoSProfile]] = {
            TASK_TREE_TOPIC: (EVENT_TYPE, TASK_TREE_QOS),
            PROJECTION_TASK_TREE_TOPIC: (EVENT_TYPE, TASK_TREE_QOS),
        }
        if record_context:
            for entry in context:
                topic, _, type_name = str(entry).partition(":")
                if type_name:
                    topics[topic] = (type_name, CONTEXT_TOPICS.get(topic, (type_name, _SENSOR))[1])
                elif topic in CONTEXT_TOPICS:
                    topics[topic] = CONTEXT_TOPICS[topic]
                else:
                    self.get_logger().warning(f"context topic {topic}: unknown type, give it as {topic}:pkg/msg/Type")
        group = MutuallyExclusiveCallbackGroup()  # one group: events of a topic are queued in arrival order
        for topic, (type_name, qos) in topics.items():
            recorder.add_topic(topic, type_name, qos)
        self._writer = QueuedRecorder(recorder, flush_interval, on_error=self._on_write_error)
        for topic, (type_name, qos) in topics.items():
            self.create_subscription(
                message_class(type_name), topic, self._callback(topic), qos, callback_group=group, raw=True
            )
        self.get_logger().info(f"recording {', '.join(topics)} to {path.resolve()}")

    @property
    def path(self) -> Path:
        """The file being written."""
        return self._writer.recorder.path

    @property
    def received(self) -> int:
        """Messages received so far."""
        return self._writer.received

    def _callback(self, topic: str) -> Callable[[bytes], None]:
        def on_message(data: bytes) -> None:
            self._writer.put(topic, data)

        return on_message

    def _on_write_error(self, error: BaseException) -> None:
        self.get_logger().error(f"recording to {self.path} failed: {type(error).__name__}: {error}")

    def destroy_node(self) -> None:
        """Write what is queued, finish the file with its summary."""
        self._writer.close()
        self.get_logger().info(
            f"recorded {self._writer.recorder.messages} of {self.received} messages to {self.path.resolve()}"
        )
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(TaskTreeRecorderNode, args if args is not None else sys.argv, threads=2)


if __name__ == "__main__":
    raise SystemExit(main())
