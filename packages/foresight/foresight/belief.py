"""The belief state: what the executive knows of the world besides the fixed semantic map.

It is what gets synced into a projection world before projecting: the robot's own state,
the objects perception reported and what each gripper holds. Never ground truth, except in the
evaluation-only perfect-model bound, whose belief also names where the furniture truly stands.
Each object keeps its uncertainty as perception reported it (a pose covariance as in
``geometry_msgs/PoseWithCovariance`` and, for boxes, alternative axis hypotheses), and the base
pose keeps the localization's covariance; :mod:`foresight.belief_sampling` draws worlds from them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .geometry import Pose

__all__ = ["ARMS", "NO_COVARIANCE", "BeliefState", "Covariance", "FlipHypotheses", "ObjectBelief"]

ARMS: tuple[str, str] = ("left", "right")
"""PR2 arms, in the order the ``arm`` rule tries them (as CRAM)."""


Covariance = tuple[float, ...]
"""Row-major 6×6 covariance over (x, y, z, roll, pitch, yaw), 36 values; ``()`` = none given."""

FlipHypotheses = tuple[tuple[float, float], ...]
"""Alternative axis hypotheses of a box: ``(yaw offset rad, probability)``; the pose itself has the rest."""

NO_COVARIANCE: Covariance = ()


@dataclass(frozen=True)
class ObjectBelief:
    """An object as perceived: unique name (``milk-1``), type (``milk``) and pose in ``map``.

    ``covariance`` and ``flips`` are the perception's uncertainty about it (empty: none known).
    """

    name: str
    type: str
    pose: Pose
    covariance: Covariance = NO_COVARIANCE
    flips: FlipHypotheses = ()

    def to_data(self) -> dict[str, object]:
        """Plain data; the uncertainty only when there is some (older readers see the same keys)."""
        data: dict[str, object] = {"type": self.type, "pose": self.pose.to_data()}
        if self.covariance:
            data["covariance"] = list(self.covariance)
        if self.flips:
            data["flips"] = [[yaw, p] for yaw, p in self.flips]
        return data

    @classmethod
    def from_data(cls, name: str, data: dict[str, object]) -> ObjectBelief:
        """Inverse of :meth:`to_data`."""
        cov = tuple(float(v) for v in data.get("covariance", ()))  # type: ignore[attr-defined]
        flips = tuple((float(y), float(p)) for y, p in data.get("flips", ()))  # type: ignore[attr-defined]
        return cls(name, str(data["type"]), Pose.from_data(data["pose"]), cov, flips)  # type: ignore[arg-type]


@dataclass(frozen=True)
class BeliefState:
    """Robot base pose, joint positions (pr2_description names), objects, and held objects."""

    robot_pose: Pose = field(default_factory=Pose)
    joint_positions: dict[str, float] = field(default_factory=dict)
    objects: dict[str, ObjectBelief] = field(default_factory=dict)
    held: dict[str, str] = field(default_factory=dict)
    """arm → name of the object in that gripper."""
    robot_covariance: Covariance = NO_COVARIANCE
    """Covariance of ``robot_pose`` as the localization reports it (``()``: none)."""
    furniture: dict[str, Pose] = field(default_factory=dict)
    """Furniture name → its pose in map where it is not where the semantic map says (only the
    perfect-model bound sets it); pieces not named stand at their map poses."""

    def with_object(self, obj: ObjectBelief) -> BeliefState:
        """A copy with ``obj`` added or replaced."""
        return replace(self, objects={**self.objects, obj.name: obj})

    def to_data(self) -> dict[str, object]:
        """Plain data (JSON-able)."""
        data: dict[str, object] = {
            "robot_pose": self.robot_pose.to_data(),
            "joint_positions": dict(self.joint_positions),
            "objects": {n: o.to_data() for n, o in self.objects.items()},
            "held": dict(self.held),
        }
        if self.robot_covariance:
            data["robot_covariance"] = list(self.robot_covariance)
        if self.furniture:
            data["furniture"] = {n: pose.to_data() for n, pose in self.furniture.items()}
        return data

    @classmethod
    def from_data(cls, data: dict[str, object]) -> BeliefState:
        """Inverse of :meth:`to_data`."""
        objects_data: dict[str, dict[str, object]] = data.get("objects", {})  # type: ignore[assignment]
        furniture_data: dict[str, dict[str, object]] = data.get("furniture", {})  # type: ignore[assignment]
        return cls(
            robot_pose=Pose.from_data(data["robot_pose"]),  # type: ignore[arg-type]
            joint_positions={str(k): float(v) for k, v in data.get("joint_positions", {}).items()},  # type: ignore[attr-defined]
            objects={n: ObjectBelief.from_data(n, o) for n, o in objects_data.items()},
            held={str(k): str(v) for k, v in data.get("held", {}).items()},  # type: ignore[attr-defined]
            robot_covariance=tuple(float(v) for v in data.get("robot_covariance", ())),  # type: ignore[attr-defined]
            furniture={str(n): Pose.from_data(pose) for n, pose in furniture_data.items()},
        )
