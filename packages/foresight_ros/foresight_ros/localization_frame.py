"""The executive's ``map → odom`` on ``/tf``: its localization against the driver's odometry.

As AMCL does on a real robot: for each localization estimate (``/pr2/base_pose``, the base pose
the belief takes) the odometry ``odom → base_footprint`` of the same stamp comes from ``/tf``
(pr2_motion sends it with the same robot state), and ``map → odom`` = estimate · odometry⁻¹ goes
out at that stamp (:mod:`foresight_ros.frames`). ``map → base_footprint`` is then the believed
base pose, and ``map → odom`` the localization error. Only the real robot's state goes in:
nothing here is published while projecting.
"""

from __future__ import annotations

import threading

from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from tf2_msgs.msg import TFMessage

from .frames import BASE_FRAME, ODOM_FRAME, StampPairing
from .tf_messages import TF_QOS, TF_SUBSCRIBER_QOS, TF_TOPIC, TfPublisher, pose_from_transform, stamp_nanoseconds

__all__ = ["LocalizationFrame"]


class LocalizationFrame:
    """Publishes ``map → odom`` for each estimate once the odometry of its stamp is known (either first)."""

    def __init__(self, node: Node, group: CallbackGroup | None = None) -> None:
        self._lock = threading.Lock()
        self._pairing = StampPairing()
        self._publisher = TfPublisher(node)
        # Volatile to match any driver's odometry, transient local for pr2_motion's latest one when
        # the executive starts after it (a repeat of an odometry already paired is never paired again).
        for qos in (TF_SUBSCRIBER_QOS, TF_QOS):
            node.create_subscription(TFMessage, TF_TOPIC, self._on_tf, qos, callback_group=group)

    def estimate(self, stamp: Time, pose: Pose) -> None:
        """The localization estimate (the base in map) at ``stamp``."""
        with self._lock:
            correction = self._pairing.estimate(stamp_nanoseconds(stamp), pose)
            if correction is not None:
                self._publisher.publish([(ODOM_FRAME, correction)], stamp)

    def _on_tf(self, msg: TFMessage) -> None:
        for t in msg.transforms:
            if t.header.frame_id != ODOM_FRAME or t.child_frame_id != BASE_FRAME:
                continue
            with self._lock:
                correction = self._pairing.odometry(stamp_nanoseconds(t.header.stamp), pose_from_transform(t))
                if correction is not None:
                    self._publisher.publish([(ODOM_FRAME, correction)], t.header.stamp)
