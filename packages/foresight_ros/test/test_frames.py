"""The TF frames: the URDF's joints against pybullet's links, odom and map composed, the stamp pairing."""

from __future__ import annotations

import json
import math
import random
from collections.abc import Iterator
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from foresight_ros.frames import (
    BASE_FRAME,
    MAP_FRAME,
    ODOM_FRAME,
    FrameTree,
    StampPairing,
    map_to_odom,
    odometry,
)
from foresight_ros.tf_messages import stamp_nanoseconds, transform_stamped, transforms_of
from foresight_world import pr2
from foresight_world.mismatch import planar_error
from foresight_world.robot_model import load_robot_model
from foresight_world.world import World
from tf2_msgs.msg import TFMessage

JAZZY_TF_MESSAGE_HASH = "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"
"""tf2_msgs/msg/TFMessage's type hash in ROS 2 Jazzy (as rmw advertises it for /tf)."""


def _close(a: Pose, b: Pose, tol: float = 1e-5) -> bool:
    """Positions and quaternions (up to sign) within 1e-5 (pybullet computes in float32)."""
    dot = sum(x * y for x, y in zip(a.orientation, b.orientation, strict=True))
    sign = 1.0 if dot >= 0 else -1.0
    same = all(abs(x - sign * y) < tol for x, y in zip(a.orientation, b.orientation, strict=True))
    return a.distance_to(b) < tol and same


@pytest.fixture(scope="module")
def world() -> Iterator[World]:
    w = World("breakfast")
    yield w
    w.close()


def _random_joints(rng: random.Random) -> dict[str, float]:
    out = {name: rng.uniform(limit.lower, limit.upper) for name, limit in pr2.JOINT_LIMITS.items()}
    out.update({pr2.gripper_joint(arm): rng.uniform(0.0, pr2.GRIPPER_MAX_OPENING) for arm in ("left", "right")})
    return out


def _robot_tree(base: Pose, joints: dict[str, float]) -> FrameTree:
    """What /tf and /tf_static carry for one robot state: map → odom → base_footprint → every joint."""
    model = load_robot_model()
    tree = FrameTree()
    tree.add(MAP_FRAME, ODOM_FRAME, Pose())
    tree.add(ODOM_FRAME, BASE_FRAME, odometry(base))
    urdf = pr2.urdf_joint_positions(joints)
    for fixed in (True, False):
        tree.update((j.parent, j.child, pose) for j, pose in model.joint_poses(urdf, fixed=fixed))
    return tree


def test_the_tf_tree_of_the_urdf_joints_puts_every_link_where_pybullet_has_it(world: World) -> None:
    """Fixed joints (/tf_static) and movable ones (/tf) composed from map, as a TF listener does."""
    model = load_robot_model()
    rng = random.Random(3)
    for k in range(5):
        base = Pose.from_xy_yaw(rng.uniform(-1, 3), rng.uniform(-1, 3), math.pi if k == 0 else rng.uniform(-3, 3))
        joints = _random_joints(rng)
        world.set_base_pose(base)
        world.set_joint_positions(joints)
        tree = _robot_tree(base, joints)
        assert tree.connected(MAP_FRAME) == {MAP_FRAME, ODOM_FRAME, *model.links}
        for link in model.links:
            pose = tree.pose(link)
            assert pose is not None and _close(pose, world.link_pose(link)), link


def test_fixed_and_movable_joints_split_the_urdf() -> None:
    model = load_robot_model()
    fixed = [j.name for j, _ in model.joint_poses({}, fixed=True)]
    movable = [j.name for j, _ in model.joint_poses({}, fixed=False)]
    assert sorted(fixed + movable) == sorted(j.name for j in model.joints)
    assert tuple(movable) == model.movable_joints
    assert "base_footprint_joint" in fixed and "torso_lift_joint" in movable
    assert model.links[0] == BASE_FRAME == model.root


def test_map_odom_base_is_the_estimate_and_map_odom_the_localization_error() -> None:
    rng = random.Random(5)
    for _ in range(20):
        truth = Pose.from_xy_yaw(rng.uniform(-2, 4), rng.uniform(-2, 4), rng.uniform(-3, 3))
        estimate = planar_error(truth, 0.05, 0.05, rng)
        odom = odometry(truth)
        correction = map_to_odom(estimate, odom)
        assert correction.frame == MAP_FRAME and odom.frame == ODOM_FRAME
        assert _close(correction.compose(odom), estimate)  # map → base_footprint: the belief
        assert _close(correction, estimate.compose(truth.inverse()))  # the localization error
    exact = Pose.from_xy_yaw(1.0, 2.0, 0.5)
    assert _close(map_to_odom(exact, odometry(exact)), Pose())  # exact localization: odom is map


def test_an_estimate_pairs_with_the_odometry_of_its_stamp_in_either_order() -> None:
    pairing = StampPairing(depth=2)
    a, b = Pose.from_xy_yaw(1.0, 0.0, 0.1), Pose.from_xy_yaw(1.1, 0.0, 0.0, frame=ODOM_FRAME)
    assert pairing.estimate(10, a) is None
    assert pairing.odometry(20, b) is None  # another stamp: no pair
    paired = pairing.odometry(10, b)
    assert paired is not None and _close(paired, map_to_odom(a, b))
    assert pairing.odometry(10, b) is None  # a repeat is not paired again
    paired = pairing.estimate(20, a)  # the odometry came first
    assert paired is not None and _close(paired, map_to_odom(a, b))
    for stamp in (30, 40, 50):  # only the last `depth` wait
        pairing.estimate(stamp, a)
    assert pairing.odometry(30, b) is None
    assert pairing.odometry(50, b) is not None


def test_frame_tree_reports_unconnected_frames_and_loops() -> None:
    tree = FrameTree()
    tree.add("map", "odom", Pose((1.0, 0.0, 0.0)))
    tree.add("odom", "base", Pose((0.0, 2.0, 0.0)))
    tree.add("elsewhere", "hand", Pose())
    tree.add("a", "b", Pose())
    tree.add("b", "a", Pose())
    base = tree.pose("base")
    assert base is not None and base.position == pytest.approx((1.0, 2.0, 0.0)) and base.frame == "map"
    assert tree.pose("hand") is None and tree.pose("a") is None
    assert tree.connected() == {"map", "odom", "base"}
    assert tree.parent("base") == "odom" and tree.parent("map") is None


def test_tf_messages_round_trip() -> None:
    stamp = Time(sec=12, nanosec=345)
    pose = Pose((1.0, 2.0, 3.0), (0.0, 0.0, math.sin(0.3), math.cos(0.3)), ODOM_FRAME)
    msg = TFMessage(transforms=[transform_stamped(pose, BASE_FRAME, stamp)])
    assert stamp_nanoseconds(msg.transforms[0].header.stamp) == 12_000_000_345
    [(parent, child, back)] = transforms_of(msg)
    assert (parent, child) == (ODOM_FRAME, BASE_FRAME) and back == pose


def test_the_vendored_tf2_msgs_has_jazzys_type_hashes() -> None:
    """packages/tf2_msgs generates the same types as ROS 2 Jazzy's tf2_msgs (so it interoperates)."""
    rosbags = pytest.importorskip("rosbags.typesys")
    jazzy = rosbags.get_typestore(rosbags.Stores.ROS2_JAZZY)
    share = Path(get_package_share_directory("tf2_msgs"))
    for name in ("TF2Error", "TFMessage"):
        description = json.loads((share / "msg" / f"{name}.json").read_text())
        hashes = {h["type_name"]: h["hash_string"] for h in description["type_hashes"]}
        assert hashes[f"tf2_msgs/msg/{name}"] == jazzy.hash_rihs01(f"tf2_msgs/msg/{name}"), name
    assert hashes["geometry_msgs/msg/TransformStamped"] == jazzy.hash_rihs01("geometry_msgs/msg/TransformStamped")
    assert description["type_hashes"][0] == {
        "type_name": "tf2_msgs/msg/TFMessage",
        "hash_string": JAZZY_TF_MESSAGE_HASH,
    }
