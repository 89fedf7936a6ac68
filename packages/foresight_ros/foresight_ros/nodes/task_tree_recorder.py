"""``ros2 run foresight_ros task_tree_recorder``: the real and every projected task tree, to a rosbag2 bag.

One rosbag2 bag directory per session — ``<output>/<name>_0.mcap`` and its ``metadata.yaml``
(see :mod:`foresight_ros.recording`), or one MCAP file when ``output`` ends in ``.mcap``. The
callbacks only hand the raw CDR bytes to a :class:`~foresight_ros.recording.QueuedRecorder`,
whose thread writes them and ends a chunk every ``flush_interval`` seconds, so a kill -9 loses at
most that much (``metadata.yaml`` is rewritten at each flush). SIGINT/SIGTERM finish the file with
its summary and the final ``metadata.yaml``.

Besides the task trees it records by default the context a viewer or a replay needs
(:data:`CONTEXT_TOPICS`): the robot's state and description, the scenes, the latched task-tree
snapshot (at most one per ``snapshot_period``), ``/clock`` (one message per motion of the stand-in,
like its joint states) and the transforms (``/tf``, ``/tf_static``) that place the robot model.

Parameters: ``output`` (bag directory; default ``<run_dir>/task_trees``), ``run_dir`` (default
``runs/<UTC timestamp>``), ``record_context`` and ``context_topics`` (``/topic`` of a known
type or ``/topic:pkg/msg/Type``; a ``*`` matches one name and such topics are recorded as they
appear, e.g. every worker's ``/projection/*/scene``; a type that is not installed is a startup
error, for a ``*`` topic too), ``seed`` and ``scenario`` (for the metadata record),
``flush_interval``, ``chunk_size``, ``snapshot_period`` (seconds between the task-tree snapshots
kept, the last one always; 0 keeps every one).

The recorder reports its state on the latched :data:`~foresight_ros.channels.RECORDER_STATUS_TOPIC`
(OK while it writes; an executive names the file in a result only then). On its first write
error (a full disk) it logs one error line, reports ERROR and drops what follows; at stop it
then exits with :data:`RECORDING_FAILED_EXIT`, without a traceback.
"""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Callable
from datetime import UTC, datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..channels import (
    BASE_POSE_TOPIC,
    BELIEF_SCENE_TOPIC,
    CLOCK_TOPIC,
    GROUND_TRUTH_TOPIC,
    JOINT_STATES_TOPIC,
    LATCHED,
    PROJECTION_SCENE_PATTERN,
    PROJECTION_TASK_TREE_TOPIC,
    REALITY_SCENE_TOPIC,
    RECORDER_NODE,
    RECORDER_STATUS_QOS,
    RECORDER_STATUS_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    ROBOT_STATE_QOS,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    TF_STATIC_TOPIC,
    TF_TOPIC,
    resolve,
)
from ..parameters import declare
from ..recording import (
    EVENT_TYPE,
    BagRecorder,
    LatestThrottle,
    McapRecorder,
    QueuedRecorder,
    RecordingError,
    message_class,
    message_definition,
)
from ..runtime import run_node
from ..task_tree_publisher import SNAPSHOT_QOS, TASK_TREE_QOS
from ..tf_messages import TF_STATIC_QOS

__all__ = ["CONTEXT_TOPICS", "RECORDING_FAILED_EXIT", "TaskTreeRecorderNode", "main"]

RECORDING_FAILED_EXIT = 1
"""Exit code of a recorder whose file is incomplete because writing failed (e.g. a full disk)."""

_SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
_SCENES = QoSProfile(depth=16, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Latched like the scene publishers, deep enough for a projection's runs arriving at once."""
_CLOCK = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""What pr2_motion offers on /clock (depth 10, as ``create_publisher(Clock, ..., 10)``)."""
_TF = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Latched like the /tf publishers (depth 10 each), deep enough for three of them at once."""
_DISCOVERY_PERIOD = 1.0
"""Seconds between looks for new topics matching a ``*`` pattern."""

CONTEXT_TOPICS: dict[str, tuple[str, QoSProfile]] = {
    JOINT_STATES_TOPIC: ("sensor_msgs/msg/JointState", ROBOT_STATE_QOS),
    BASE_POSE_TOPIC: ("geometry_msgs/msg/PoseStamped", ROBOT_STATE_QOS),
    GROUND_TRUTH_TOPIC: ("foresight_interfaces/msg/BeliefState", LATCHED),
    ROBOT_DESCRIPTION_TOPIC: ("std_msgs/msg/String", LATCHED),
    REALITY_SCENE_TOPIC: ("visualization_msgs/msg/MarkerArray", _SCENES),
    BELIEF_SCENE_TOPIC: ("visualization_msgs/msg/MarkerArray", _SCENES),
    PROJECTION_SCENE_PATTERN: ("visualization_msgs/msg/MarkerArray", _SCENES),
    TASK_TREE_SNAPSHOT_TOPIC: ("foresight_interfaces/msg/TaskTreeSnapshot", SNAPSHOT_QOS),
    CLOCK_TOPIC: ("rosgraph_msgs/msg/Clock", _CLOCK),
    TF_TOPIC: ("tf2_msgs/msg/TFMessage", _TF),
    TF_STATIC_TOPIC: ("tf2_msgs/msg/TFMessage", TF_STATIC_QOS),
}
"""Context recorded by default: type and the QoS the publishers offer."""


def _version() -> str:
    try:
        return version("foresight_ros")
    except PackageNotFoundError:
        return "unknown"


def _check_type(topic: str, type_name: str) -> None:
    """ValueError (a startup error) unless ``type_name`` is installed and has a definition to record."""
    try:
        message_class(type_name)
        message_definition(type_name)
    except RecordingError as e:
        raise ValueError(f"context topic {topic}: {e}") from None


class TaskTreeRecorderNode(Node):
    """Subscribes raw to the task-tree (and context) topics; a thread writes the MCAP file."""

    def __init__(self) -> None:
        # No rosout: the final "recorded N messages" line comes after the context has shut down.
        super().__init__(RECORDER_NODE, enable_rosout=False)
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
        run_dir = declare(self, "run_dir", "", "Run folder (default runs/<UTC timestamp>)") or f"runs/{stamp}"
        output = declare(
            self, "output", "", "Bag directory (default <run_dir>/task_trees); a name ending in .mcap: one MCAP file"
        )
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
        snapshot_period = declare(
            self,
            "snapshot_period",
            5.0,
            "Seconds (wall) between the task-tree snapshots recorded, the last one always kept; 0 = every one",
            float_range=(0.0, 3600.0),
        )
        topics: dict[str, tuple[str, QoSProfile]] = {
            TASK_TREE_TOPIC: (EVENT_TYPE, TASK_TREE_QOS),
            PROJECTION_TASK_TREE_TOPIC: (EVENT_TYPE, TASK_TREE_QOS),
        }
        if record_context:
            for entry in context:
                topic, _, type_name = str(entry).partition(":")
                known = CONTEXT_TOPICS.get(topic) or CONTEXT_TOPICS.get(topic.lstrip("/"))  # /clock is absolute
                if type_name:
                    topics[topic] = (type_name, known[1] if known else _SENSOR)
                elif known:
                    topics[topic] = known
                else:
                    self.get_logger().warning(f"context topic {topic}: unknown type, give it as {topic}:pkg/msg/Type")
        # The full names in this node's namespace (and remappings): what the graph and the file show.
        topics = {
            resolve(t, self.get_namespace()) if "*" in t else self.resolve_topic_name(t): v for t, v in topics.items()
        }
        for topic, (type_name, _) in topics.items():
            _check_type(topic, type_name)  # a ``*`` topic too: its type is needed only once one appears
        path = Path(output or Path(run_dir) / "task_trees")
        started = datetime.now(UTC).isoformat()
        recorder = (McapRecorder if path.suffix == ".mcap" else BagRecorder)(
            path,
            {
                "seed": str(seed),
                "scenario": scenario,
                "version": _version(),
                "started": started,
                "recorder": "foresight_ros task_tree_recorder",
            },
            chunk_size=chunk_size,
        )
        # Which file, and which session of it: a restarted recorder rewrites the file from scratch.
        self._status_values = [
            KeyValue(key="path", value=str(path.absolute())),  # the bag directory (or the one file)
            KeyValue(key="file", value=str(recorder.path.absolute())),  # the MCAP file
            KeyValue(key="started", value=started),
        ]
        self._status = self.create_publisher(DiagnosticStatus, RECORDER_STATUS_TOPIC, RECORDER_STATUS_QOS)
        wildcards = [t for t in topics if "*" in t]
        # ``*`` stands for one name (``/projection/*/scene``: every worker's scene).
        self._patterns = {re.compile(re.escape(t).replace(r"\*", "[^/]+")): v for t, v in topics.items() if "*" in t}
        topics = {t: v for t, v in topics.items() if "*" not in t}
        self._group = MutuallyExclusiveCallbackGroup()  # one group: events of a topic are queued in arrival order
        for topic, (type_name, qos) in topics.items():
            recorder.add_topic(topic, type_name, qos)
        self._writer = QueuedRecorder(recorder, flush_interval, on_error=self._on_write_error)
        self._recorded = set(topics)
        # The snapshot (the whole tree) repeats what the events say: at most one per snapshot_period.
        self._snapshot_topic = self.resolve_topic_name(TASK_TREE_SNAPSHOT_TOPIC)
        self._snapshots: LatestThrottle[tuple[bytes, int]] = LatestThrottle(snapshot_period)
        for topic, (type_name, qos) in topics.items():
            self._subscribe(topic, type_name, qos)
        if self._snapshot_topic in topics and snapshot_period > 0:
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(snapshot_period, self._snapshot_due, callback_group=self._group, clock=steady)
        if self._patterns:
            # Steady: with use_sim_time the node's clock (/clock) stands still until the robot moves.
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(_DISCOVERY_PERIOD, self._discover, callback_group=self._group, clock=steady)
        self._report(DiagnosticStatus.OK, "recording")
        self.get_logger().info(f"recording {', '.join([*topics, *wildcards])} to {path.resolve()}")

    def _subscribe(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        self.create_subscription(
            message_class(type_name), topic, self._callback(topic), qos, callback_group=self._group, raw=True
        )

    def _discover(self) -> None:
        """Record the topics that match a pattern and appeared since the last look."""
        for topic, types in self.get_topic_names_and_types():
            for pattern, (type_name, qos) in self._patterns.items():
                if topic not in self._recorded and type_name in types and pattern.fullmatch(topic):
                    self._recorded.add(topic)
                    self._writer.add_topic(topic, type_name, qos)
                    self._subscribe(topic, type_name, qos)
                    self.get_logger().info(f"recording {topic} too")

    @property
    def path(self) -> Path:
        """The bag directory (or the file) being written."""
        recorder = self._writer.recorder
        return recorder.directory if isinstance(recorder, BagRecorder) else recorder.path

    @property
    def received(self) -> int:
        """Messages received so far."""
        return self._writer.received

    def _callback(self, topic: str) -> Callable[[bytes], None]:
        def on_message(data: bytes) -> None:
            self._writer.put(topic, data)

        def on_snapshot(data: bytes) -> None:
            self._put_snapshot(self._snapshots.offer((data, time.time_ns())))

        return on_snapshot if topic == self._snapshot_topic else on_message

    def _put_snapshot(self, snapshot: tuple[bytes, int] | None) -> None:
        if snapshot is not None:
            self._writer.put(self._snapshot_topic, snapshot[0], snapshot[1])  # stamped when it arrived

    def _snapshot_due(self) -> None:
        self._put_snapshot(self._snapshots.due())

    @property
    def failed(self) -> bool:
        """Whether writing failed: the file lacks messages the recorder received."""
        return self._writer.error is not None

    def _report(self, level: bytes, message: str) -> None:
        self._status.publish(
            DiagnosticStatus(level=level, name=RECORDER_NODE, message=message, values=self._status_values)
        )

    def _on_write_error(self, error: BaseException) -> None:
        """The one error line; from now on the recorder no longer claims to record (called once)."""
        reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
        self.get_logger().error(
            f"recording to {self.path} failed ({type(error).__name__}: {reason}); "
            "not recording from here on, the file stays unfinished (task_tree repair completes it)"
        )
        if self.context.ok():  # the summary fails after the context has shut down: nobody listens then
            self._report(DiagnosticStatus.ERROR, f"not recording: {reason}")

    def destroy_node(self) -> None:
        """Write what is queued (the last snapshot held back too), finish the file with its summary (unless
        writing failed)."""
        self._put_snapshot(self._snapshots.flush())
        self._writer.close()
        done = f"{self._writer.recorder.messages} of {self.received} messages to {self.path.resolve()}"
        if self.failed:
            self.get_logger().warning(f"recording failed: wrote {done}")
        else:
            self.get_logger().info(f"recorded {done}")
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point: 0, a start-up error's code, or :data:`RECORDING_FAILED_EXIT` when writing failed."""
    started: list[TaskTreeRecorderNode] = []

    def create() -> TaskTreeRecorderNode:
        started.append(TaskTreeRecorderNode())
        return started[-1]

    code = run_node(create, args if args is not None else sys.argv, threads=2)
    return RECORDING_FAILED_EXIT if code == 0 and started and started[0].failed else code


if __name__ == "__main__":
    raise SystemExit(main())
