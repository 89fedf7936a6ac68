"""``ros2 run foresight_ros robot_state_publisher``: the URDF's links on TF from /pr2/joint_states.

What ROS's robot_state_publisher does, for the pip environment (which has none): the fixed joints'
transforms once, latched on ``/tf_static``; the movable joints' from every joint state on ``/tf``,
stamped with the joint state's stamp (robot time); a joint state with the same positions as the
last one (the base moved, or only time passed) sends the same transforms again at its stamp. Each
transform is a joint's child link in its parent link
(:meth:`foresight_world.robot_model.RobotModel.joint_poses`), so with ``odom → base_footprint``
(pr2_motion) and ``map → odom`` (the executive) every link has a pose in ``map``
(:mod:`foresight_ros.frames`). A joint the state leaves out stays at 0. Parameter ``urdf_file``:
the robot model (empty: the shipped PR2, the one pr2_motion latches on ``/pr2/robot_description``).

Its clock is never read: every movable joint's transform carries its joint state's stamp and the
static ones 0 (valid at any time; what a robot clock reads before its first /clock). So it never
follows /clock (``use_sim_time`` stays false whatever it is given), which would wake it once
more for every robot state.
"""

from __future__ import annotations

import sys
from pathlib import Path

from builtin_interfaces.msg import Time
from foresight_world import pr2
from foresight_world.robot_model import RobotModel
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from ..channels import JOINT_STATES_TOPIC, ROBOT_STATE_QOS
from ..parameters import USE_SIM_TIME, declare
from ..runtime import run_node
from ..tf_messages import TfPublisher, transform_stamped

__all__ = ["RobotStatePublisherNode", "main"]


class RobotStatePublisherNode(Node):
    """Publishes the robot model's joints on ``/tf_static`` (fixed) and ``/tf`` (movable)."""

    def __init__(self) -> None:
        super().__init__("robot_state_publisher", parameter_overrides=[Parameter(USE_SIM_TIME, value=False)])
        path = declare(self, "urdf_file", "", "URDF of the robot (empty: the shipped PR2 model)")
        self._model = RobotModel(Path(path or pr2.URDF_PATH).read_text())
        self._static = TfPublisher(self, static=True)
        self._dynamic = TfPublisher(self)
        fixed = self._model.joint_poses({}, fixed=True)
        self._static.publish(((j.child, pose) for j, pose in fixed), Time())
        self._movable = set(self._model.movable_joints)
        self._positions: dict[str, float] | None = None
        """The last joint state's movable positions, of which :attr:`_transforms` are the transforms."""
        self._transforms: list[TransformStamped] = []
        self.create_subscription(JointState, JOINT_STATES_TOPIC, self._on_joints, ROBOT_STATE_QOS)
        self.get_logger().info(
            f"robot_state_publisher ready: {self._model.name}, {len(fixed)} fixed joints on /tf_static,"
            f" {len(self._movable)} movable from {JOINT_STATES_TOPIC} on /tf"
        )

    def _on_joints(self, msg: JointState) -> None:
        positions = {n: float(p) for n, p in zip(msg.name, msg.position, strict=False) if n in self._movable}
        stamp = msg.header.stamp
        if positions != self._positions:  # else (a navigation, an observation) the same transforms, restamped
            self._positions = positions
            self._transforms = [
                transform_stamped(pose, j.child, stamp) for j, pose in self._model.joint_poses(positions, fixed=False)
            ]
        else:
            for t in self._transforms:
                t.header.stamp = stamp
        self._dynamic.publish_transforms(self._transforms)


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(RobotStatePublisherNode, args, threads=1)


if __name__ == "__main__":
    sys.exit(main())
