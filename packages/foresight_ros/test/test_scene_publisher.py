"""A scene topic does no work for nobody: scenes kept unbuilt until a subscriber matches, then the last ones.

The same for a latched state topic (:class:`LatchedPublisher`); and the executive's ``map → odom``
from the driver's nav_msgs/Odometry (no ``/tf`` subscription).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence

from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from foresight_ros.channels import ODOMETRY_TOPIC, ROBOT_STATE_QOS
from foresight_ros.frames import BASE_FRAME, MAP_FRAME, ODOM_FRAME, map_to_odom, odometry
from foresight_ros.latched_publisher import LatchedPublisher
from foresight_ros.localization_frame import LocalizationFrame
from foresight_ros.scene_markers import SCENE_QOS, ScenePublisher
from foresight_ros.tf_messages import TF_QOS, TF_TOPIC, odometry_message, odometry_pose, pose_from_transform
from foresight_world.scene import Shape
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile
from spun import SpunContext
from std_msgs.msg import String
from system import wait_until
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

_HISTORY = QoSProfile(depth=10, reliability=SCENE_QOS.reliability, durability=SCENE_QOS.durability)
"""A viewer that keeps what comes (a depth-1 reader may lose a message taken too late)."""


def _wait(condition: Callable[[], object], timeout: float = 20.0) -> None:
    assert wait_until(lambda: bool(condition()), timeout), "timed out"


def _box(x: float, ns: str = "robot") -> Shape:
    return Shape(ns, 0, "box", Pose((x, 0.0, 0.0)), (0.1, 0.1, 0.1), (1.0, 0.0, 0.0, 1.0))


class _Counted:
    """A scene's shapes, counting how often they are built."""

    def __init__(self) -> None:
        self.built = 0

    def scene(self, shapes: Sequence[Shape]) -> Callable[[], Sequence[Shape]]:
        def build() -> Sequence[Shape]:
            self.built += 1
            return shapes

        return build


class _Received:
    """Every MarkerArray a subscriber got, in order."""

    def __init__(self, node: Node, topic: str, qos: QoSProfile) -> None:
        self.lock = threading.Lock()
        self.messages: list[MarkerArray] = []
        node.create_subscription(MarkerArray, topic, self._store, qos)

    def _store(self, msg: MarkerArray) -> None:
        with self.lock:
            self.messages.append(msg)

    def __len__(self) -> int:
        with self.lock:
            return len(self.messages)


def test_nothing_is_built_for_nobody_and_a_late_subscriber_gets_the_last_scene(spun: SpunContext) -> None:
    publisher = ScenePublisher(spun.add_node("scene_source"), "lazy/scene")
    counted = _Counted()
    for x in (1.0, 2.0, 3.0):
        assert not publisher.publish(counted.scene([_box(x)]), Time(sec=int(x)))
    assert counted.built == 0 and publisher.published == 0
    received = _Received(spun.add_node("late_viewer"), "lazy/scene", _HISTORY)
    _wait(lambda: len(received) == 1)
    time.sleep(0.3)
    assert counted.built == 1 and len(received) == 1, "only the last kept scene is built and sent"
    (msg,) = received.messages
    assert [(m.action, m.pose.position.x) for m in msg.markers] == [(Marker.DELETEALL, 0.0), (Marker.ADD, 3.0)]
    assert msg.markers[1].header.stamp.sec == 3
    # Subscribed: published at once, an equal scene not again, a kept shape's marker with the new stamp.
    assert publisher.publish(counted.scene([_box(3.0), _box(4.0, "other")]), Time(sec=4))
    assert not publisher.publish(counted.scene([_box(3.0), _box(4.0, "other")]), Time(sec=5))
    assert publisher.publish([_box(3.0), _box(6.0, "other")], Time(sec=6))
    _wait(lambda: len(received) == 3)
    last = received.messages[-1]
    assert [(m.ns, m.pose.position.x, m.header.stamp.sec) for m in last.markers[1:]] == [
        ("robot", 3.0, 6),
        ("other", 6.0, 6),
    ]


def test_a_late_subscriber_of_a_history_gets_the_last_runs_and_a_clear_first(spun: SpunContext) -> None:
    """Five add-only scenes kept on a depth-3 topic: the first of the three sent clears everything."""
    publisher = ScenePublisher(spun.add_node("ghost_source"), "lazy/ghosts", depth=3)
    for run in range(5):
        publisher.publish([_box(float(run), f"run-{run}")], Time(sec=run), clear=[] if run else None)
    received = _Received(spun.add_node("late_ghost_viewer"), "lazy/ghosts", _HISTORY)
    _wait(lambda: len(received) == 3)
    starts = [(m.markers[0].action, m.markers[0].ns) for m in received.messages]
    assert starts == [(Marker.DELETEALL, ""), (Marker.ADD, "run-3"), (Marker.ADD, "run-4")]


def test_a_latched_state_is_built_once_for_the_first_subscriber_then_every_time(spun: SpunContext) -> None:
    publisher = LatchedPublisher(spun.add_node("state_source"), String, "lazy/state")
    built: list[str] = []

    def state(text: str) -> Callable[[], String]:
        return lambda: built.append(text) or String(data=text)

    assert not publisher.publish(state("a")) and not publisher.publish(state("b"))
    got: list[str] = []
    spun.add_node("state_listener").create_subscription(String, "lazy/state", lambda m: got.append(m.data), _HISTORY)
    _wait(lambda: got == ["b"])
    assert built == ["b"]
    assert publisher.publish(state("c"))
    _wait(lambda: got == ["b", "c"])
    assert built == ["b", "c"]


def test_map_to_odom_pairs_the_estimate_with_the_odometry_message_of_its_stamp(spun: SpunContext) -> None:
    truth = Pose.from_xy_yaw(1.0, 2.0, 0.3)
    estimate = Pose.from_xy_yaw(1.05, 1.98, 0.31)
    msg = odometry_message(odometry(truth), BASE_FRAME, Time(sec=7, nanosec=5))
    assert (msg.header.frame_id, msg.child_frame_id) == (ODOM_FRAME, BASE_FRAME)
    assert odometry_pose(msg) == odometry(truth)
    frame = LocalizationFrame(spun.add_node("localization_under_test"))
    got: list[TFMessage] = []
    listener = spun.add_node("tf_listener")
    listener.create_subscription(TFMessage, TF_TOPIC, got.append, TF_QOS)
    driver = spun.add_node("driver").create_publisher(Odometry, ODOMETRY_TOPIC, ROBOT_STATE_QOS)
    driver.publish(odometry_message(odometry(Pose.from_xy_yaw(9.0, 9.0, 0.0)), "elsewhere", Time(sec=7, nanosec=5)))
    driver.publish(msg)
    time.sleep(0.5)
    frame.estimate(Time(sec=7, nanosec=5), estimate)  # the estimate after its odometry
    _wait(lambda: got)
    ((t,),) = [m.transforms for m in got]
    assert (t.header.frame_id, t.child_frame_id, t.header.stamp.sec, t.header.stamp.nanosec) == (
        MAP_FRAME,
        ODOM_FRAME,
        7,
        5,
    )
    expected = map_to_odom(estimate, odometry(truth))
    assert pose_from_transform(t).distance_to(expected) < 1e-9
