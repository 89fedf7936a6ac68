"""An executive that starts after pr2_motion still learns where the robot is (latched robot state).

Before, the executive subscribed to /pr2/base_pose and /pr2/joint_states as volatile topics: one
that came up after pr2_motion's start-up publication believed the default pose until the first
motion, so on a loaded machine a fresh system's first projection could choose another run.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest
from foresight.belief import NO_COVARIANCE
from foresight.context import BeliefHolder
from foresight.geometry import Pose
from foresight_ros.channels import ROBOT_STATE_QOS
from foresight_ros.conversions import pose_from_stamped, pose_to_stamped
from foresight_ros.dds import dds_environment
from foresight_ros.launcher import NodeSet, executable
from foresight_ros.process_module_client import RunWatch
from foresight_ros.robot_state import RobotState
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from spun import TEST_DOMAIN, SpunContext


@pytest.fixture()
def pr2_motion(tmp_path: Path) -> Iterator[NodeSet]:
    """pr2_motion alone, stopped (SIGINT, SIGKILL after a deadline) whatever happens."""
    try:
        executable("pr2_motion")
    except FileNotFoundError as error:
        pytest.fail(str(error))
    nodes = NodeSet(tmp_path / "logs", dds_environment({**os.environ, "ROS_DOMAIN_ID": str(TEST_DOMAIN)}))
    with nodes.running():
        nodes.start("pr2_motion", ros_args=["-p", "scenario:=breakfast", "-p", "layout_seed:=7"])
        yield nodes


def test_an_executive_started_late_knows_the_robot_pose(pr2_motion: NodeSet) -> None:
    watcher = SpunContext("robot_state_watcher")
    late = None
    try:
        poses: list[PoseStamped] = []
        watcher.node.create_subscription(PoseStamped, "/pr2/base_pose", poses.append, ROBOT_STATE_QOS)
        end = time.monotonic() + 60.0
        while not poses and time.monotonic() < end:
            time.sleep(0.05)
        assert poses, "pr2_motion published no base pose"
        time.sleep(1.0)  # pr2_motion has published its start-up state well before the executive comes up
        published = pose_from_stamped(poses[-1])
        assert published.distance_to(Pose()) > 0.1, "the test needs a start pose away from the default"

        late = SpunContext("late_executive")
        belief = BeliefHolder()
        robot = RobotState(late.node, SimpleNamespace(state_stamp=0.0, runs=RunWatch()), belief, lambda: NO_COVARIANCE)  # type: ignore[arg-type]
        robot.wait_for_state(10.0)  # the first state, bounded; without latching it never comes without a motion
        assert belief.state.robot_pose.distance_to(published) < 1e-9
        assert robot.with_robot_state(belief.state).joint_positions, "no joint state was heard"
    finally:
        if late is not None:
            late.close()
        watcher.close()


def _base_pose(x: float, stamp: float) -> PoseStamped:
    msg = pose_to_stamped(Pose.from_xy_yaw(x, 1.0, 0.0))
    msg.header.stamp.sec = int(stamp)
    return msg


def _joints(stamp: float) -> JointState:
    msg = JointState(name=["torso_lift_joint"], position=[0.1])
    msg.header.stamp.sec = int(stamp)
    return msg


def test_after_a_reset_a_goal_waits_for_the_reset_pose_not_only_the_joints() -> None:
    """Seen in the benchmark, once in 60 runs under load: the reset's joint state arrived before its
    base pose, the goal stopped waiting, and the first projection started from the run before's
    final pose (another grasp chosen)."""
    node = SimpleNamespace(
        create_subscription=lambda *a, **k: None,
        create_publisher=lambda *a, **k: SimpleNamespace(publish=lambda _msg: None),
        get_logger=lambda: SimpleNamespace(warn=print),
    )
    belief = BeliefHolder()
    robot = RobotState(node, SimpleNamespace(state_stamp=0.0, runs=RunWatch()), belief, lambda: NO_COVARIANCE)  # type: ignore[arg-type]
    robot._on_base_pose(_base_pose(3.0, 40))  # the run before ends at x = 3
    robot._on_joints(_joints(40))
    robot.restart_clock()  # /executive/reset
    robot._on_joints(_joints(0))  # the stand-in's reset state: the joints first ...
    late = threading.Timer(0.3, robot._on_base_pose, (_base_pose(1.0, 0),))  # ... its pose a moment later
    late.start()
    try:
        robot.wait_for_state(5.0)
        assert belief.state.robot_pose.position[0] == pytest.approx(1.0), "the goal planned from the run before's pose"
    finally:
        late.join()
