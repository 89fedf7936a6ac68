"""The executive's ``map → odom`` on ``/tf``: its localization against the driver's odometry.

As AMCL does on a real robot: for each localization estimate (``/pr2/base_pose``, the base pose
the belief takes) the odometry ``odom → base_footprint`` of the same stamp comes from the
driver's ``nav_msgs/Odometry`` (``/pr2/odom``: pr2_motion sends it with the same robot state, and
on ``/tf``), and ``map → odom`` = estimate · odometry⁻¹ goes out at that stamp
(:mod:`foresight_ros.frames`). ``map → base_footprint`` is then the believed base pose, and
``map → odom`` the localization error. Only the real robot's state goes in: nothing here is
published while projecting. The executive does not listen to ``/tf``: every link's transforms
of every robot state would wake it for the one it needs.
"""

from __future__ import annotations

import threading

from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from nav_msgs.msg import Odometry
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from .channels import ODOMETRY_TOPIC, ROBOT_STATE_QOS
from .frames import BASE_FRAME, ODOM_FRAME, StampPairing
from .tf_messages import TfPublisher, odometry_pose, stamp_nanoseconds

__all__ = ["LocalizationFrame"]


class LocalizationFrame:
    """Publishes ``map → odom`` for each estimate once the odometry of its stamp is known (either first)."""

    def __init__(self, node: Node, group: CallbackGroup | None = None) -> None:
        self._lock = threading.Lock()
        self._pairing = StampPairing()
        self._publisher = TfPublisher(node)
        # Latched like the estimate: an executive that starts after pr2_motion pairs its latest state.
        node.create_subscription(Odometry, ODOMETRY_TOPIC, self.odometry, ROBOT_STATE_QOS, callback_group=group)

    def estimate(self, stamp: Time, pose: Pose) -> None:
        """The localization estimate (the base in map) at ``stamp``."""
        with self._lock:
            correction = self._pairing.estimate(stamp_nanoseconds(stamp), pose)
            if correction is not None:
                self._publisher.publish([(ODOM_FRAME, correction)], stamp)

    def odometry(self, msg: Odometry) -> None:
        """The driver's odometry (``odom → base_footprint``; another frame pair is ignored)."""
        if msg.header.frame_id != ODOM_FRAME or msg.child_frame_id != BASE_FRAME:
            return
        with self._lock:
            correction = self._pairing.odometry(stamp_nanoseconds(msg.header.stamp), odometry_pose(msg))
            if correction is not None:
                self._publisher.publish([(ODOM_FRAME, correction)], msg.header.stamp)
