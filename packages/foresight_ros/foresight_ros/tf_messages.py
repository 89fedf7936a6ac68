"""``/tf``, ``/tf_static`` and odometry: ``tf2_msgs/TFMessage`` publishers, ``nav_msgs/Odometry`` (see :mod:`.frames`).

The names are absolute, the ROS convention (a namespaced launch remaps them, ``/tf:=tf``). The
static topic is latched, as tf2's static broadcaster has it. ``/tf`` keeps the last messages for
late joiners too (transient local): the stand-in's robot stands still between motions and a goal's
end, so a viewer that joins then would otherwise wait for the next motion to see the robot (a
periodic re-send of the same stamps instead would make tf2 listeners warn about repeated data).
A volatile subscriber, e.g. a tf2 listener, still matches. The driver's odometry also goes out
as ``nav_msgs/Odometry`` (:func:`odometry_message`), so its one consumer, the executive's
localization, need not take every link's transforms from ``/tf``.
"""

from __future__ import annotations

from collections.abc import Iterable

from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage

from .channels import TF_STATIC_TOPIC, TF_TOPIC

__all__ = [
    "TF_QOS",
    "TF_STATIC_QOS",
    "TF_STATIC_TOPIC",
    "TF_SUBSCRIBER_QOS",
    "TF_TOPIC",
    "TfPublisher",
    "odometry_message",
    "odometry_pose",
    "pose_from_transform",
    "stamp_nanoseconds",
    "transform_stamped",
    "transforms_of",
]

TF_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""``/tf`` publishers: reliable, the last messages kept for late joiners."""
TF_SUBSCRIBER_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""A ``/tf`` subscriber that matches every publisher (tf2's own, volatile ones too)."""
TF_STATIC_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""``/tf_static``: latched, one message with every static transform (tf2's StaticTransformBroadcaster)."""


def transform_stamped(pose: Pose, child: str, stamp: Time) -> TransformStamped:
    """``child``'s ``pose`` in ``pose.frame`` at ``stamp`` as a geometry_msgs/TransformStamped."""
    # Field by field: 10 µs instead of 18 with nested keyword constructors (a robot state sends ~20).
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = pose.frame
    msg.child_frame_id = child
    t, r = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = pose.position
    r.x, r.y, r.z, r.w = pose.orientation
    return msg


def odometry_message(pose: Pose, child: str, stamp: Time) -> Odometry:
    """``child``'s ``pose`` in ``pose.frame`` (the odometry frame) at ``stamp`` as a nav_msgs/Odometry.

    Only the pose is filled: the stand-in's odometry is exact (zero covariance) and reports no twist.
    """
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = pose.frame
    msg.child_frame_id = child
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = pose.position
    q.x, q.y, q.z, q.w = pose.orientation
    return msg


def odometry_pose(msg: Odometry) -> Pose:
    """The child's pose in the odometry frame (``header.frame_id``)."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    return Pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), msg.header.frame_id)


def pose_from_transform(msg: TransformStamped) -> Pose:
    """The child's pose in the parent frame (``header.frame_id``)."""
    t, r = msg.transform.translation, msg.transform.rotation
    return Pose((t.x, t.y, t.z), (r.x, r.y, r.z, r.w), msg.header.frame_id)


def stamp_nanoseconds(stamp: Time) -> int:
    """A stamp as integer nanoseconds (exact, for pairing equal stamps)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def transforms_of(msg: TFMessage) -> list[tuple[str, str, Pose]]:
    """``(parent, child, pose)`` of every transform in a TFMessage (for :class:`.frames.FrameTree`)."""
    return [(t.header.frame_id, t.child_frame_id, pose_from_transform(t)) for t in msg.transforms]


class TfPublisher:
    """Publishes transforms on ``/tf`` or, with ``static``, latched on ``/tf_static``."""

    def __init__(self, node: Node, *, static: bool = False) -> None:
        topic, qos = (TF_STATIC_TOPIC, TF_STATIC_QOS) if static else (TF_TOPIC, TF_QOS)
        self._publisher = node.create_publisher(TFMessage, topic, qos)

    def publish(self, transforms: Iterable[tuple[str, Pose]], stamp: Time) -> None:
        """One TFMessage: each ``(child, pose in its parent)`` at ``stamp``."""
        self.publish_transforms([transform_stamped(pose, child, stamp) for child, pose in transforms])

    def publish_transforms(self, transforms: list[TransformStamped]) -> None:
        """One TFMessage of ready transforms (each with its own frames and stamp)."""
        self._publisher.publish(TFMessage(transforms=transforms))
