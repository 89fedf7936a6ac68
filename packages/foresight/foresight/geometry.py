"""Poses and the little quaternion algebra the plan language needs (pure Python).

Conventions: positions in metres, quaternions as ``(x, y, z, w)``, every pose in a
named frame (``map`` unless said otherwise), tool poses are ``r_gripper_tool_frame`` /
``l_gripper_tool_frame`` poses in ``map``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "Pose",
    "Quaternion",
    "Vector3",
    "quaternion_angle",
    "quaternion_from_yaw",
    "quaternion_inverse",
    "quaternion_multiply",
    "rotate_vector",
    "yaw_of",
]

Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


def quaternion_multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quaternion_inverse(q: Quaternion) -> Quaternion:
    """Inverse of a unit quaternion."""
    x, y, z, w = q
    return (-x, -y, -z, w)


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Rotation of ``yaw`` radians about +z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def yaw_of(q: Quaternion) -> float:
    """Heading (rotation about +z) of a quaternion."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_angle(a: Quaternion, b: Quaternion) -> float:
    """Angle in radians of the rotation taking ``a`` to ``b`` (0..pi)."""
    dot = abs(sum(i * j for i, j in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, dot))


def rotate_vector(q: Quaternion, v: Vector3) -> Vector3:
    """Rotate vector ``v`` by unit quaternion ``q``."""
    x, y, z, _ = quaternion_multiply(quaternion_multiply(q, (v[0], v[1], v[2], 0.0)), quaternion_inverse(q))
    return (x, y, z)


@dataclass(frozen=True)
class Pose:
    """A rigid pose in ``frame``."""

    position: Vector3 = (0.0, 0.0, 0.0)
    orientation: Quaternion = (0.0, 0.0, 0.0, 1.0)
    frame: str = "map"

    @classmethod
    def from_xy_yaw(cls, x: float, y: float, yaw: float, z: float = 0.0, frame: str = "map") -> Pose:
        """A planar pose, e.g. a robot base pose."""
        return cls((x, y, z), quaternion_from_yaw(yaw), frame)

    @property
    def yaw(self) -> float:
        """Heading about +z."""
        return yaw_of(self.orientation)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the positions."""
        return math.dist(self.position, other.position)

    def angle_to(self, other: Pose) -> float:
        """Angle of the rotation between the orientations."""
        return quaternion_angle(self.orientation, other.orientation)

    def compose(self, local: Pose) -> Pose:
        """``self * local``: ``local`` given in the frame this pose defines."""
        offset = rotate_vector(self.orientation, local.position)
        position = (
            self.position[0] + offset[0],
            self.position[1] + offset[1],
            self.position[2] + offset[2],
        )
        return Pose(position, quaternion_multiply(self.orientation, local.orientation), self.frame)

    def inverse(self) -> Pose:
        """The inverse transform (frame name kept)."""
        q = quaternion_inverse(self.orientation)
        p = rotate_vector(q, self.position)
        return Pose((-p[0], -p[1], -p[2]), q, self.frame)

    def translated(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> Pose:
        """The same pose moved by a vector given in its own frame's axes (not the pose's)."""
        x, y, z = self.position
        return Pose((x + dx, y + dy, z + dz), self.orientation, self.frame)

    def to_data(self) -> dict[str, object]:
        """Plain data (for the task tree and JSON)."""
        return {"position": list(self.position), "orientation": list(self.orientation), "frame": self.frame}

    @classmethod
    def from_data(cls, data: dict[str, object]) -> Pose:
        """Inverse of :meth:`to_data`."""
        position = tuple(float(v) for v in data["position"])  # type: ignore[attr-defined]
        orientation = tuple(float(v) for v in data["orientation"])  # type: ignore[attr-defined]
        return cls(position, orientation, str(data.get("frame", "map")))  # type: ignore[arg-type]
