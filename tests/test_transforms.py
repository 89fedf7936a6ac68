"""TF of a running system: at a goal's end every URDF link is in ``map`` through /tf and /tf_static.

A client that joins after the goal (as a viewer may) reads the transforms, composes them as a TF
listener does and compares: ``map → base_footprint`` is the localization estimate the executive's
belief takes (``/pr2/base_pose``), ``odom → base_footprint`` the true base pose (the stand-in's exact
odometry), ``map → odom`` the localization error (estimate · truth⁻¹), each link where the forward
kinematics of the last joint state puts it, and every transform at the last robot state's stamp.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest
from foresight.geometry import Pose
from foresight_interfaces.msg import BeliefState
from foresight_ros.channels import BASE_POSE_TOPIC, GROUND_TRUTH_TOPIC, JOINT_STATES_TOPIC, LATCHED, ROBOT_STATE_QOS
from foresight_ros.conversions import belief_from_msg, pose_from_stamped
from foresight_ros.frames import BASE_FRAME, MAP_FRAME, ODOM_FRAME, FrameTree
from foresight_ros.tf_messages import TF_QOS, TF_STATIC_QOS, TF_STATIC_TOPIC, TF_TOPIC, stamp_nanoseconds, transforms_of
from foresight_world.robot_model import load_robot_model
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from system import Client, running_system, wait_until
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.system

MM = 1e-3


class TfWatcher:
    """The latest transform of every child frame and its stamp, and the latest robot state topics."""

    def __init__(self, client: Client) -> None:
        self._lock = threading.Lock()
        self.tree = FrameTree()
        self.stamps: dict[str, tuple[int, bool]] = {}
        self.latest: dict[str, Any] = {}
        node = client.node
        node.create_subscription(TFMessage, TF_TOPIC, lambda m: self._tf(m, False), TF_QOS)
        node.create_subscription(TFMessage, TF_STATIC_TOPIC, lambda m: self._tf(m, True), TF_STATIC_QOS)
        for topic, msg_type, qos in (
            (BASE_POSE_TOPIC, PoseStamped, ROBOT_STATE_QOS),
            (JOINT_STATES_TOPIC, JointState, ROBOT_STATE_QOS),
            (GROUND_TRUTH_TOPIC, BeliefState, LATCHED),
        ):
            node.create_subscription(msg_type, topic, lambda m, t=topic: self._store(t, m), qos)

    def _tf(self, msg: TFMessage, static: bool) -> None:
        with self._lock:
            self.tree.update(transforms_of(msg))
            for t in msg.transforms:
                self.stamps[t.child_frame_id] = (stamp_nanoseconds(t.header.stamp), static)

    def _store(self, topic: str, msg: Any) -> None:
        with self._lock:
            self.latest[topic] = msg

    def settled(self, children: set[str]) -> bool:
        """Every frame of ``children`` has a transform and each on /tf is at the last joint state's stamp."""
        with self._lock:
            joints = self.latest.get(JOINT_STATES_TOPIC)
            if joints is None or BASE_POSE_TOPIC not in self.latest or GROUND_TRUTH_TOPIC not in self.latest:
                return False
            stamp = stamp_nanoseconds(joints.header.stamp)
            dynamic = {s for s, static in self.stamps.values() if not static}
            return dynamic == {stamp} and children <= set(self.stamps)

    def pose(self, frame: str) -> Pose:
        with self._lock:
            pose = self.tree.pose(frame, MAP_FRAME)
        assert pose is not None, f"{frame} is not connected to {MAP_FRAME}"
        return pose


def _close(a: Pose, b: Pose, tol: float = MM) -> bool:
    dot = sum(x * y for x, y in zip(a.orientation, b.orientation, strict=True))
    sign = 1.0 if dot >= 0 else -1.0
    same = all(abs(x - sign * y) < tol for x, y in zip(a.orientation, b.orientation, strict=True))
    return a.distance_to(b) < tol and same


def test_every_urdf_link_is_in_map_at_a_goals_end(tmp_path: Path) -> None:
    model = load_robot_model()
    children = {ODOM_FRAME, *model.links}  # every frame but map has a parent
    with running_system(tmp_path, workers=1, projection_runs=1, reality="mismatch") as (_nodes, client):
        # Before any motion too: the executive started after pr2_motion's first state and still pairs it.
        start = TfWatcher(client)
        assert wait_until(lambda: start.settled(children), 30.0), f"no whole tree at start: {start.stamps}"
        result = client.transport(object_type="milk", target_location="table")
        assert result.failure_type != "backend-unavailable", result.message
        late = Client("tf_late_joiner")  # joins after the goal: the latched topics must give it everything
        try:
            watcher = TfWatcher(late)
            assert wait_until(lambda: watcher.settled(children), 30.0), f"TF not at the last state: {watcher.stamps}"
            estimate = pose_from_stamped(watcher.latest[BASE_POSE_TOPIC])
            truth = belief_from_msg(watcher.latest[GROUND_TRUTH_TOPIC]).robot_pose
            joints = watcher.latest[JOINT_STATES_TOPIC]
            connected = watcher.tree.connected(MAP_FRAME)
            tree = watcher.tree
        finally:
            late.close()
    assert set(model.links) <= connected, f"not in map: {set(model.links) - connected}"
    assert joints.header.frame_id == ""
    assert tree.parent(BASE_FRAME) == ODOM_FRAME and tree.parent(ODOM_FRAME) == MAP_FRAME
    assert estimate.distance_to(truth) > MM, "the mismatch reality localizes with an error"
    assert _close(watcher.pose(BASE_FRAME), estimate)  # where the robot believes it is
    odom = tree.pose(BASE_FRAME, ODOM_FRAME)
    assert odom is not None and _close(odom, truth)  # the stand-in's exact odometry
    assert _close(watcher.pose(ODOM_FRAME), estimate.compose(truth.inverse()))  # the localization error
    positions = dict(zip(joints.name, joints.position, strict=True))
    expected = model.link_poses(estimate, positions)
    for link in model.links:
        assert _close(watcher.pose(link), expected[link]), link
