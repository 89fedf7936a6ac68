"""The live view: a Foxglove WebSocket client receives the ROS messages as ros2msg/cdr and decodes them."""

from __future__ import annotations

import math
import os
import re
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

from foresight_interfaces.msg import TaskTreeEvent, TaskTreeSnapshot
from foresight_ros.channels import TASK_TREE_SNAPSHOT_TOPIC, TASK_TREE_TOPIC, resolve
from foresight_ros.live_view import VIEWED_TOPICS, LiveView, ServedTopic, subscription_qos
from foresight_ros.recording import message_definition
from foresight_ros.task_tree_publisher import SNAPSHOT_QOS, TASK_TREE_QOS, TaskTreePublisher
from foxglove_client import FoxgloveClient  # tests/, on pytest's pythonpath
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from spun import TEST_DOMAIN, SpunContext
from visualization_msgs.msg import Marker, MarkerArray

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _scene() -> MarkerArray:
    marker = Marker(ns="furniture", id=3, type=Marker.CUBE, action=Marker.ADD)
    marker.header.frame_id = "map"
    marker.pose.position.x, marker.pose.position.y, marker.pose.orientation.w = 1.25, -0.5, 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = 0.4
    marker.color.r, marker.color.a = 0.8, 1.0
    return MarkerArray(markers=[marker])


def _wait(condition: object, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:  # type: ignore[operator]
        time.sleep(0.05)
    assert condition(), "timed out"  # type: ignore[operator]


def test_a_late_client_decodes_the_latched_scene_and_live_events(spun: SpunContext) -> None:
    source = spun.add_node("scene_source")
    scene = source.create_publisher(MarkerArray, "/reality/scene", LATCHED)
    events = source.create_publisher(TaskTreeEvent, TASK_TREE_TOPIC, TASK_TREE_QOS)
    source.create_publisher(MarkerArray, "/not/viewed", LATCHED)
    scene.publish(_scene())  # before the viewer and long before the client: latched
    view = LiveView(spun.add_node("viewer_under_test"), VIEWED_TOPICS, port=0)
    try:
        _wait(lambda: {"/reality/scene", resolve(TASK_TREE_TOPIC)} <= set(view.discover()) | set(view.topics))
        assert "/not/viewed" not in view.topics
        assert view.topics["/reality/scene"].latched and not view.topics[resolve(TASK_TREE_TOPIC)].latched
        _wait(lambda: view.topics["/reality/scene"].messages == 1)

        client = FoxgloveClient(f"ws://127.0.0.1:{view.port}")
        try:
            channel = client.wait_for_channel("/reality/scene")
            assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == (
                "cdr",
                "ros2msg",
                "visualization_msgs/msg/MarkerArray",
            )
            assert channel["schema"] == message_definition("visualization_msgs/msg/MarkerArray")
            assert "/not/viewed" not in client.channels
            client.subscribe("/reality/scene")
            received = deserialize_message(client.wait_for_message("/reality/scene"), MarkerArray)
            (marker,) = received.markers
            assert (marker.ns, marker.id, marker.header.frame_id) == ("furniture", 3, "map")
            assert (marker.pose.position.x, marker.pose.position.y, marker.scale.z) == (1.25, -0.5, 0.4)

            client.wait_for_channel(resolve(TASK_TREE_TOPIC))
            client.subscribe(resolve(TASK_TREE_TOPIC))
            client.receive_for(0.5)  # the subscription reaches the server
            events.publish(TaskTreeEvent(tree_id="real/1", path="transporting", name="transporting", status=1))
            event = deserialize_message(client.wait_for_message(resolve(TASK_TREE_TOPIC)), TaskTreeEvent)
            assert (event.tree_id, event.path, event.status) == ("real/1", "transporting", 1)
        finally:
            client.close()
    finally:
        view.close()


def test_a_late_client_gets_a_latched_topics_whole_history(spun: SpunContext) -> None:
    """A worker's scene keeps one message per run (latched, depth 16): a late client gets every one, in order."""
    source = spun.add_node("ghost_source")
    history = QoSProfile(depth=3, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ghosts = source.create_publisher(MarkerArray, "/projection/w7/scene", history)
    for run in range(4):  # the first falls out of the publisher's history of 3
        scene = _scene()
        scene.markers[0].id = run
        ghosts.publish(scene)
    view = LiveView(spun.add_node("viewer_history"), VIEWED_TOPICS, port=0)
    try:
        _wait(lambda: "/projection/w7/scene" in view.discover() or "/projection/w7/scene" in view.topics)
        _wait(lambda: view.topics["/projection/w7/scene"].messages == 3)
        client = FoxgloveClient(f"ws://127.0.0.1:{view.port}")
        try:
            client.wait_for_channel("/projection/w7/scene")
            client.subscribe("/projection/w7/scene")
            received = [
                deserialize_message(client.wait_for_message("/projection/w7/scene", after=i), MarkerArray)
                for i in range(3)
            ]
            assert [r.markers[0].id for r in received] == [1, 2, 3]
        finally:
            client.close()
    finally:
        view.close()


class _SlowChannel:
    """A channel stand-in that records what goes out; while it sends ``b"old-1"`` a live message arrives."""

    def __init__(self) -> None:
        self.sent: list[bytes] = []
        self.live: Callable[[], None] = lambda: None

    def log(self, data: bytes, log_time: int) -> None:
        self.sent.append(data)
        if data == b"old-1":
            arrival = threading.Thread(target=self.live)
            arrival.start()
            arrival.join(timeout=1.0)  # time enough to overtake the replay, if it may


def test_a_live_message_never_overtakes_a_replay(spun: SpunContext) -> None:
    """A message that arrives while a late client's replay goes out follows the replayed ones, so the
    client's last message of a scene is the newest (before, it went out between them)."""
    view = LiveView(spun.add_node("viewer_race"), VIEWED_TOPICS, port=0)
    try:
        channel = _SlowChannel()
        served = ServedTopic("/reality/scene", "visualization_msgs/msg/MarkerArray", True, channel, deque(maxlen=16))  # type: ignore[arg-type]
        served.recent.extend([b"old-1", b"old-2"])
        view._by_channel[7] = served  # what _add registers, without a ROS subscription
        on_message = view._forward(served)
        channel.live = lambda: on_message(b"new")
        view.replay(7)
        _wait(lambda: len(channel.sent) == 3)
        assert channel.sent == [b"old-1", b"old-2", b"new"]
        assert list(served.recent) == [b"old-1", b"old-2", b"new"]
    finally:
        view.close()


def test_robot_time_and_transforms(spun: SpunContext) -> None:
    """/clock drives the server's ``time`` (advertised) and every message's stamp; /tf_static is relayed
    as the ROS TFMessage, latched, to a client that joins late."""
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import TransformStamped
    from rosgraph_msgs.msg import Clock
    from tf2_msgs.msg import TFMessage

    source = spun.add_node("robot_source")
    clock = source.create_publisher(Clock, "/clock", 10)
    static = source.create_publisher(TFMessage, "/tf_static", LATCHED)
    link = TransformStamped(child_frame_id="head_plate_frame")
    link.header.frame_id, link.header.stamp = "head_tilt_link", Time(sec=12, nanosec=5)
    link.transform.translation.z, link.transform.rotation.w = 0.25, 1.0
    static.publish(TFMessage(transforms=[link]))
    view = LiveView(spun.add_node("viewer_time"), VIEWED_TOPICS, port=0)
    try:
        assert view.robot_time
        _wait(lambda: {"/clock", "/tf_static"} <= set(view.discover()) | set(view.topics))
        assert view.topics["/tf_static"].latched and view.topics["/tf_static"].type_name == "tf2_msgs/msg/TFMessage"
        client = FoxgloveClient(f"ws://127.0.0.1:{view.port}")
        try:
            client.receive_for(0.5)
            assert client.server_info is not None and "time" in client.server_info["capabilities"]
            for topic in ("/clock", "/tf_static"):
                client.wait_for_channel(topic)
                client.subscribe(topic)
            received = deserialize_message(client.wait_for_message("/tf_static"), TFMessage)
            (back,) = received.transforms
            assert (back.header.frame_id, back.child_frame_id, back.transform.translation.z) == (
                "head_tilt_link",
                "head_plate_frame",
                0.25,
            )
            client.receive_for(0.5)  # the subscription reaches the server
            clock.publish(Clock(clock=Time(sec=42, nanosec=500)))
            tick = deserialize_message(client.wait_for_message("/clock"), Clock)
            assert (tick.clock.sec, tick.clock.nanosec) == (42, 500)
            robot_ns = 42 * 1_000_000_000 + 500
            deadline = time.monotonic() + 10.0
            while robot_ns not in client.times and time.monotonic() < deadline:  # time and data travel apart
                client.receive_for(0.1)
            assert client.times[-1:] == [robot_ns], client.times
            assert [stamp for topic, stamp, _ in client.messages if topic == "/clock"] == [robot_ns]
        finally:
            client.close()
    finally:
        view.close()


def test_without_a_clock_topic_there_is_no_time_capability(spun: SpunContext) -> None:
    view = LiveView(spun.add_node("viewer_wall_time"), ["reality/scene"], port=0)
    try:
        assert not view.robot_time
        client = FoxgloveClient(f"ws://127.0.0.1:{view.port}")
        try:
            client.receive_for(0.5)
            assert client.server_info is not None and "time" not in client.server_info["capabilities"]
        finally:
            client.close()
    finally:
        view.close()


def test_the_snapshot_holds_the_whole_tree_for_a_late_subscriber(spun: SpunContext) -> None:
    publisher = TaskTreePublisher(spun.add_node("tree_source"), TASK_TREE_TOPIC, TASK_TREE_SNAPSHOT_TOPIC, 3600.0)
    assert not publisher.publish_snapshot()  # nothing yet
    for path, status in (("transporting", 1), ("transporting/searching", 1), ("transporting/searching", 2)):
        publisher.publish(TaskTreeEvent(tree_id="real/1", path=path, status=status, started_at=math.nan))
    assert publisher.publish_snapshot() and not publisher.publish_snapshot()  # only when changed

    late = spun.add_node("late_subscriber")
    snapshots: list[TaskTreeSnapshot] = []
    late.create_subscription(TaskTreeSnapshot, TASK_TREE_SNAPSHOT_TOPIC, snapshots.append, SNAPSHOT_QOS)
    _wait(lambda: len(snapshots) == 1)
    (snapshot,) = snapshots
    assert snapshot.tree_id == "real/1"
    assert [(t.path, t.status) for t in snapshot.tasks] == [("transporting", 1), ("transporting/searching", 2)]

    publisher.publish(TaskTreeEvent(tree_id="real/2", path="transporting", status=1))  # a new goal's tree
    assert publisher.publish_snapshot()
    _wait(lambda: len(snapshots) == 2)
    assert snapshots[1].tree_id == "real/2" and [t.path for t in snapshots[1].tasks] == ["transporting"]


def test_subscription_qos_matches_every_publisher() -> None:
    volatile = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
    best_effort = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert subscription_qos([]) is None
    latched = subscription_qos([LATCHED, LATCHED])
    assert latched is not None and latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = subscription_qos([LATCHED, volatile])
    assert mixed is not None and mixed.durability == DurabilityPolicy.VOLATILE
    assert mixed.reliability == ReliabilityPolicy.RELIABLE
    lossy = subscription_qos([volatile, best_effort])
    assert lossy is not None and lossy.reliability == ReliabilityPolicy.BEST_EFFORT


def test_the_viewer_executable_serves_on_its_port(tmp_path: Path) -> None:
    """``viewer`` as a process: port 0 takes a free one, the log says which, a client gets the server info."""
    from foresight_ros.launcher import NodeSet

    os.environ["ROS_DOMAIN_ID"] = str(TEST_DOMAIN)
    nodes = NodeSet(tmp_path)
    with nodes.running():
        viewer = nodes.start("viewer", ros_args=["-p", "port:=0"])
        deadline = time.monotonic() + 30.0
        match = None
        while match is None and time.monotonic() < deadline and viewer.alive:
            match = re.search(r"serving on ws://127\.0\.0\.1:(\d+)", viewer.log_path.read_text())
            time.sleep(0.1)
        assert match, viewer.log_path.read_text()
        client = FoxgloveClient(f"ws://127.0.0.1:{match[1]}")
        try:
            client.receive_for(1.0)
            assert client.server_info is not None and client.server_info["name"] == "foresight"
        finally:
            client.close()


def test_a_port_in_use_is_a_startup_error(tmp_path: Path) -> None:
    """A second viewer on a taken port exits with the startup error code and one line, no traceback."""
    import socket
    import subprocess

    from foresight_ros.dds import dds_environment
    from foresight_ros.launcher import executable
    from foresight_ros.runtime import STARTUP_ERROR_EXIT

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        env = dds_environment({**os.environ, "ROS_DOMAIN_ID": str(TEST_DOMAIN)})
        done = subprocess.run(
            [str(executable("viewer")), "--ros-args", "-p", f"port:={port}"],
            env=env,
            check=False,
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert done.returncode == STARTUP_ERROR_EXIT, done.stderr
    assert f"viewer: cannot serve ws://127.0.0.1:{port}" in done.stderr and "Traceback" not in done.stderr


def test_waiting_for_a_port_to_accept_connections() -> None:
    """What ``demo --view`` waits for before it prints the URL."""
    import socket

    from foresight_ros.live_view import wait_until_listening

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        port = server.getsockname()[1]
        assert not wait_until_listening("127.0.0.1", port, 0.3), "bound but not listening: no connection"
        server.listen()
        assert wait_until_listening("127.0.0.1", port, 5.0)
