"""Poses, stamps and covariances: geometry_msgs / builtin_interfaces ↔ :mod:`foresight.geometry`."""

from __future__ import annotations

import math
from collections.abc import Iterable

from builtin_interfaces.msg import Time
from foresight.belief import NO_COVARIANCE, Covariance
from foresight.geometry import Pose
from geometry_msgs.msg import Point, PointStamped, PoseStamped, Quaternion
from geometry_msgs.msg import Pose as PoseMsg

__all__ = [
    "covariance_from_msg",
    "covariance_to_msg",
    "pose_from_msg",
    "pose_from_stamped",
    "pose_to_msg",
    "pose_to_point_stamped",
    "pose_to_stamped",
    "seconds_to_stamp",
    "stamp_to_seconds",
]


def pose_to_msg(pose: Pose) -> PoseMsg:
    """Domain pose → geometry_msgs/Pose (frame dropped)."""
    x, y, z = pose.position
    qx, qy, qz, qw = pose.orientation
    return PoseMsg(position=Point(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def pose_from_msg(msg: PoseMsg, frame: str = "map") -> Pose:
    """geometry_msgs/Pose → domain pose in ``frame``."""
    p, q = msg.position, msg.orientation
    return Pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), frame)


def pose_to_stamped(pose: Pose) -> PoseStamped:
    """Domain pose → geometry_msgs/PoseStamped."""
    msg = PoseStamped(pose=pose_to_msg(pose))
    msg.header.frame_id = pose.frame
    return msg


def pose_from_stamped(msg: PoseStamped) -> Pose:
    """geometry_msgs/PoseStamped → domain pose."""
    return pose_from_msg(msg.pose, msg.header.frame_id or "map")


def pose_to_point_stamped(pose: Pose) -> PointStamped:
    """The position of a pose as geometry_msgs/PointStamped."""
    x, y, z = pose.position
    msg = PointStamped(point=Point(x=x, y=y, z=z))
    msg.header.frame_id = pose.frame
    return msg


def seconds_to_stamp(seconds: float) -> Time:
    """Float seconds → builtin_interfaces/Time."""
    sec = math.floor(seconds)
    return Time(sec=int(sec), nanosec=min(999_999_999, round((seconds - sec) * 1e9)))


def stamp_to_seconds(stamp: Time) -> float:
    """builtin_interfaces/Time → float seconds."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def covariance_to_msg(covariance: Covariance) -> list[float]:
    """A covariance (36 values, or ``()`` for none) → the 36 values of a message (zeros for none)."""
    return [float(v) for v in covariance] if covariance else [0.0] * 36


def covariance_from_msg(values: Iterable[float]) -> Covariance:
    """36 message values → a covariance; all zero (the field's default) means none (``()``)."""
    covariance = tuple(float(v) for v in values)
    return covariance if any(covariance) else NO_COVARIANCE
