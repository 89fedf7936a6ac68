"""The live view: ROS topics passed through, byte for byte, to a Foxglove WebSocket server.

Every ROS topic whose name matches one of the served patterns (and that has a publisher) gets
a Foxglove channel with the ``ros2msg`` schema the recorder writes
(:func:`foresight_ros.recording.message_definition`) and message encoding ``cdr``; a raw
subscription hands the CDR bytes over unchanged, so the Foxglove app decodes them as it decodes
a rosbag2 recording. Topics are discovered from the ROS graph (projection workers' scene
topics come and go with the workers). A topic whose publishers are all latched (transient
local: the scenes, the robot description, the task-tree snapshot) is subscribed latched, and
its last :data:`LATCHED_HISTORY` messages are sent again when a client subscribes, so a viewer
that joins late sees it.

Transforms go out as the ROS ``tf2_msgs/msg/TFMessage`` of ``/tf`` and ``/tf_static``, which
Foxglove's 3D panel reads as it reads foxglove_bridge's (no second copy in Foxglove's own
``FrameTransforms`` schema: the panel would get every frame twice). When the clock topic
(``/clock``, robot time) is served, the server advertises Foxglove's ``time`` capability: each
``/clock`` message is broadcast as the server's time, and every message goes out stamped with the
latest robot time (as foxglove_bridge does with ``use_sim_time``), so Foxglove's timeline runs on
the robot's clock, not the wall clock.
"""

from __future__ import annotations

import fnmatch
import socket
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import foxglove
from foxglove.websocket import Capability, ChannelView, Client, ServerListener, WebSocketServer
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock

from .channels import (
    BASE_POSE_TOPIC,
    BELIEF_SCENE_TOPIC,
    JOINT_STATES_TOPIC,
    NAMESPACED_REMAPS,
    PROJECTION_SCENE_PATTERN,
    PROJECTION_TASK_TREE_TOPIC,
    REALITY_SCENE_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    resolve,
)
from .recording import SCHEMA_ENCODING, RecordingError, message_class, message_definition

__all__ = [
    "CLOCK_TYPE",
    "LATCHED_HISTORY",
    "ROBOT_TOPICS",
    "SCENE_TOPICS",
    "VIEWED_TOPICS",
    "VIEW_STARTUP",
    "LiveView",
    "ServedTopic",
    "subscription_qos",
    "wait_until_listening",
]

SCENE_TOPICS: tuple[str, ...] = (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC, PROJECTION_SCENE_PATTERN)
"""The 3D scenes (visualization_msgs/MarkerArray in frame ``map``); ``*`` is any projection worker."""

ROBOT_TOPICS: tuple[str, ...] = tuple(relative for _, relative in NAMESPACED_REMAPS)
"""``tf``, ``tf_static`` and ``clock``: relative, so in the root namespace ``/tf``, ``/tf_static`` and
``/clock``, and in a namespaced launch (which remaps them into the namespace) the namespace's own."""
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"

VIEWED_TOPICS: tuple[str, ...] = (
    *SCENE_TOPICS,
    *ROBOT_TOPICS,
    ROBOT_DESCRIPTION_TOPIC,
    JOINT_STATES_TOPIC,
    BASE_POSE_TOPIC,
    TASK_TREE_TOPIC,
    TASK_TREE_SNAPSHOT_TOPIC,
    PROJECTION_TASK_TREE_TOPIC,
)
"""What the viewer serves by default (names or :mod:`fnmatch` patterns)."""

_VOLATILE_DEPTH = 1000
"""Queue of a volatile subscription: deep enough for a burst of task-tree events."""
LATCHED_HISTORY = 16
"""Messages of a latched topic kept and replayed to a client that subscribes: a worker's scene
keeps its last 16 runs (``ProjectionScene.HISTORY``). DDS discovery does not tell a publisher's
history depth, so it is this one number; a topic latched with depth 1 is replayed from its
last few updates, ending with the current one."""


@dataclass
class ServedTopic:
    """One ROS topic and its Foxglove channel; a latched one keeps its last ``depth`` messages."""

    topic: str
    type_name: str
    latched: bool
    channel: foxglove.Channel
    recent: deque[bytes] = field(default_factory=deque)
    messages: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)
    """Held while a message of this topic is kept and goes out: a live one never overtakes a replay."""


def subscription_qos(offered: Sequence[QoSProfile]) -> QoSProfile | None:
    """A subscription QoS that matches every offered publisher QoS (rosbag2's rule); None without publishers.

    Latched (transient local, :data:`LATCHED_HISTORY` deep) when every publisher is, reliable when
    every publisher is.
    """
    if not offered:
        return None
    latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=LATCHED_HISTORY if latched else _VOLATILE_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class LiveView:
    """Serves the ROS topics matching ``patterns`` on a Foxglove WebSocket at ``host``:``port``.

    ``port`` 0 takes a free port (:attr:`port` says which). Call :meth:`discover` periodically
    (the node does, every second) to pick up topics that appeared; :meth:`close` stops the server.
    """

    def __init__(self, node: Node, patterns: Sequence[str], host: str = "127.0.0.1", port: int = 0) -> None:
        self._node = node
        self._patterns = tuple(resolve(p, node.get_namespace()) for p in patterns)  # relative: in its namespace
        self._lock = threading.Lock()
        self._topics: dict[str, ServedTopic] = {}
        self._by_channel: dict[int, ServedTopic] = {}
        self._skipped: set[str] = set()
        self._context = foxglove.Context()
        self.robot_time = self.serves(resolve("clock", node.get_namespace()))
        """Whether the server advertises ``time`` (robot time from the served clock topic)."""
        self._now: int | None = None
        """The latest robot time (ns) from the clock topic; None before its first message."""
        self._server: WebSocketServer = foxglove.start_server(
            name="foresight",
            host=host,
            port=port,
            capabilities=[Capability.Time] if self.robot_time else [],
            context=self._context,
            server_listener=_LatchedReplay(self),
        )

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return self._server.port

    @property
    def topics(self) -> dict[str, ServedTopic]:
        """The topics served so far, by name."""
        with self._lock:
            return dict(self._topics)

    def serves(self, topic: str) -> bool:
        """Whether ``topic`` matches one of the patterns."""
        return any(fnmatch.fnmatchcase(topic, p) for p in self._patterns)

    def discover(self) -> list[str]:
        """Serve every matching topic of the ROS graph not served yet; the topics added."""
        added = []
        for topic, types in self._node.get_topic_names_and_types():
            if topic in self._topics or topic in self._skipped or not self.serves(topic):
                continue
            if len(types) != 1:
                self._skip(topic, f"it has {len(types)} types ({', '.join(types)})")
                continue
            qos = subscription_qos([i.qos_profile for i in self._node.get_publishers_info_by_topic(topic)])
            if qos is None:
                continue  # only subscribers so far: try again when a publisher is there
            try:
                self._add(topic, types[0], qos)
            except RecordingError as e:
                self._skip(topic, str(e))
                continue
            added.append(topic)
        return added

    def _skip(self, topic: str, reason: str) -> None:
        self._skipped.add(topic)
        self._node.get_logger().warning(f"not serving {topic}: {reason}")

    def _add(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        schema = foxglove.Schema(name=type_name, encoding=SCHEMA_ENCODING, data=message_definition(type_name).encode())
        channel = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=self._context)
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        served = ServedTopic(topic, type_name, latched, channel, deque(maxlen=LATCHED_HISTORY if latched else 0))
        with self._lock:
            self._topics[topic] = served
            self._by_channel[channel.id()] = served
        self._node.create_subscription(message_class(type_name), topic, self._forward(served), qos, raw=True)

    def _log_time(self) -> int:
        """A message's time: the latest robot time with ``time`` advertised (0 before the first), else wall time."""
        if not self.robot_time:
            return time.time_ns()
        return self._now or 0

    def _forward(self, served: ServedTopic) -> Callable[[bytes], None]:
        clock = self.robot_time and served.type_name == CLOCK_TYPE

        def on_message(data: bytes) -> None:
            if clock:
                stamp = deserialize_message(data, Clock).clock
                self._now = stamp.sec * 1_000_000_000 + stamp.nanosec
                self._server.broadcast_time(self._now)
            with served.lock:  # after a replay under way, never amid it
                served.recent.append(data)  # a volatile topic's is 0 long
                served.messages += 1
                served.channel.log(data, log_time=self._log_time())

        return on_message

    def replay(self, channel_id: int) -> None:
        """Send a latched topic's kept messages again (to the channel's subscribers), oldest first."""
        with self._lock:
            served = self._by_channel.get(channel_id)
        if served is None:
            return
        if self._now is not None:  # the client's clock first: its replayed messages are not at time 0
            self._server.broadcast_time(self._now)
        with served.lock:  # a live message waits: a late client's last message is the newest
            for data in list(served.recent):
                served.channel.log(data, log_time=self._log_time())

    def close(self) -> None:
        """Stop the server (its clients are disconnected)."""
        self._server.stop()


class _LatchedReplay(ServerListener):
    """The server's listener: a client that subscribes gets a latched topic's kept messages."""

    def __init__(self, view: LiveView) -> None:
        self._view = view

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        """A client subscribed to ``channel``."""
        self._view.replay(channel.id)


VIEW_STARTUP = 30.0
"""Seconds a client of a starting viewer (the demo) waits for it to accept connections."""


def wait_until_listening(host: str, port: int, timeout: float) -> bool:
    """Whether a TCP connection to ``host``:``port`` succeeds within ``timeout`` s (tried every 0.1 s)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with socket.create_connection((host, port), timeout=max(0.1, min(1.0, deadline - time.monotonic()))):
                return True
        except OSError:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.1)
