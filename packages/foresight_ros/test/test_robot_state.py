"""An executive that starts after pr2_motion still learns where the robot is (latched robot state).

Before, the executive subscribed to /pr2/base_pose and /pr2/joint_states as volatile topics: one
that came up after pr2_motion's start-up publication believed the default pose until the first
motion, so on a loaded machine a fresh system's first projection could choose another run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest
from foresight.belief import NO_COVARIANCE
from foresight.context import BeliefHolder
from foresight.geometry import Pose
from foresight_ros.channels import ROBOT_STATE_QOS
from foresight_ros.conversions import pose_from_stamped
from foresight_ros.dds import dds_environment
from foresight_ros.launcher import NodeSet, executable
from foresight_ros.robot_state import RobotState
from geometry_msgs.msg import PoseStamped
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
        robot = RobotState(late.node, SimpleNamespace(state_stamp=0.0), belief, lambda: NO_COVARIANCE)  # type: ignore[arg-type]
        robot.wait_for_state(10.0)  # the first state, bounded; without latching it never comes without a motion
        assert belief.state.robot_pose.distance_to(published) < 1e-9
        assert robot.with_robot_state(belief.state).joint_positions, "no joint state was heard"
    finally:
        if late is not None:
            late.close()
        watcher.close()
