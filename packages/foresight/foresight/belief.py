"""The belief state: what the executive knows of the world besides the fixed semantic map.

It is what gets synced into a projection world before projecting: the robot's own state,
the objects perception reported and what each gripper holds. Never ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .geometry import Pose

__all__ = ["ARMS", "BeliefState", "ObjectBelief"]

ARMS: tuple[str, str] = ("left", "right")
"""PR2 arms, in the order the ``arm`` rule tries them (as CRAM)."""


@dataclass(frozen=True)
class ObjectBelief:
    """An object as perceived: unique name (``milk-1``), type (``milk``) and pose in ``map``."""

    name: str
    type: str
    pose: Pose


@dataclass(frozen=True)
class BeliefState:
    """Robot base pose, joint positions (pr2_description names), objects, and held objects."""

    robot_pose: Pose = field(default_factory=Pose)
    joint_positions: dict[str, float] = field(default_factory=dict)
    objects: dict[str, ObjectBelief] = field(default_factory=dict)
    held: dict[str, str] = field(default_factory=dict)
    """arm → name of the object in that gripper."""

    def with_object(self, obj: ObjectBelief) -> BeliefState:
        """A copy with ``obj`` added or replaced."""
        return replace(self, objects={**self.objects, obj.name: obj})

    def to_data(self) -> dict[str, object]:
        """Plain data (JSON-able)."""
        return {
            "robot_pose": self.robot_pose.to_data(),
            "joint_positions": dict(self.joint_positions),
            "objects": {n: {"type": o.type, "pose": o.pose.to_data()} for n, o in self.objects.items()},
            "held": dict(self.held),
        }

    @classmethod
    def from_data(cls, data: dict[str, object]) -> BeliefState:
        """Inverse of :meth:`to_data`."""
        objects_data: dict[str, dict[str, object]] = data.get("objects", {})  # type: ignore[assignment]
        return cls(
            robot_pose=Pose.from_data(data["robot_pose"]),  # type: ignore[arg-type]
            joint_positions={str(k): float(v) for k, v in data.get("joint_positions", {}).items()},  # type: ignore[attr-defined]
            objects={
                n: ObjectBelief(n, str(o["type"]), Pose.from_data(o["pose"]))  # type: ignore[arg-type]
                for n, o in objects_data.items()
            },
            held={str(k): str(v) for k, v in data.get("held", {}).items()},  # type: ignore[attr-defined]
        )
