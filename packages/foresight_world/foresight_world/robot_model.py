"""The PR2's URDF as a kinematic tree: every link's pose from a base pose and joint positions.

Pure numpy over the shipped ``data/pr2.urdf`` (no pybullet): what a robot_state_publisher
computes for TF (:meth:`RobotModel.joint_poses`, sent by the ``robot_state_publisher`` node), and
every link's pose for scene markers and offscreen pictures. Joint positions are URDF
names (:func:`foresight_world.pr2.urdf_joint_positions` turns a world's gripper gaps into the
finger joints); a joint left out stays at 0.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import numpy.typing as npt
from foresight.geometry import Pose

from . import pr2
from .kinematics import matrix_from_quaternion, quaternion_from_matrix

__all__ = ["LinkBox", "RobotJoint", "RobotModel", "load_robot_model"]

Matrix = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LinkBox:
    """One box of a link's visual: its centre in the link frame, size and colour."""

    link: str
    origin: tuple[float, float, float]
    size: tuple[float, float, float]
    color: tuple[float, float, float, float]


@dataclass(frozen=True)
class RobotJoint:
    """A URDF joint: kind, parent and child link, origin (xyz, rpy) and axis."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]


def _floats(text: str | None, default: str = "0 0 0") -> tuple[float, float, float]:
    a, b, c = (float(v) for v in (text or default).split())
    return (a, b, c)


def _rpy_matrix(rpy: tuple[float, float, float]) -> Matrix:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _axis_angle(axis: Matrix, angle: float) -> Matrix:
    x, y, z = axis
    c, s = float(np.cos(angle)), float(np.sin(angle))
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    out: Matrix = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    return out


def _transform(rot: Matrix, pos: Matrix) -> Matrix:
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = pos
    return t


class RobotModel:
    """The kinematic tree of a URDF: joints in parent-before-child order and the links' boxes."""

    def __init__(self, urdf: str) -> None:
        root = ET.fromstring(urdf)
        self.name = root.get("name", "")
        self.boxes: tuple[LinkBox, ...] = tuple(self._boxes(root))
        joints = [self._joint(j) for j in root.findall("joint")]
        children = {j.child for j in joints}
        links = [str(link.get("name")) for link in root.findall("link")]
        roots = [name for name in links if name not in children]
        if len(roots) != 1:
            raise ValueError(f"URDF {self.name!r} has {len(roots)} root links, not one: {roots}")
        self.root: str = roots[0]
        ordered: list[RobotJoint] = []
        known = {self.root}
        pending = list(joints)
        while pending:
            ready = [j for j in pending if j.parent in known]
            if not ready:
                raise ValueError(
                    f"URDF {self.name!r}: joints not connected to {self.root}: {[j.name for j in pending]}"
                )
            for j in ready:
                ordered.append(j)
                known.add(j.child)
                pending.remove(j)
        self.joints: tuple[RobotJoint, ...] = tuple(ordered)
        self._origins = {j.name: _transform(_rpy_matrix(j.rpy), np.asarray(j.xyz)) for j in ordered}
        self._box_origins: Matrix = np.array([box.origin for box in self.boxes], dtype=float).reshape(-1, 3)

    @staticmethod
    def _joint(element: ET.Element) -> RobotJoint:
        origin = element.find("origin")
        axis = element.find("axis")
        return RobotJoint(
            name=str(element.get("name")),
            kind=str(element.get("type")),
            parent=str(element.find("parent").get("link")),  # type: ignore[union-attr]
            child=str(element.find("child").get("link")),  # type: ignore[union-attr]
            xyz=_floats(origin.get("xyz") if origin is not None else None),
            rpy=_floats(origin.get("rpy") if origin is not None else None),
            axis=_floats(axis.get("xyz") if axis is not None else None, "1 0 0"),
        )

    @staticmethod
    def _boxes(root: ET.Element) -> list[LinkBox]:
        out = []
        for link in root.findall("link"):
            for visual in link.findall("visual"):
                box = visual.find("geometry/box")
                if box is None:
                    continue
                origin = visual.find("origin")
                color = visual.find("material/color")
                text = color.get("rgba") if color is not None else None
                rgba = [float(v) for v in (text or "0.5 0.5 0.5 1").split()]
                out.append(
                    LinkBox(
                        str(link.get("name")),
                        _floats(origin.get("xyz") if origin is not None else None),
                        _floats(box.get("size")),
                        (rgba[0], rgba[1], rgba[2], rgba[3]),
                    )
                )
        return out

    @property
    def movable_joints(self) -> tuple[str, ...]:
        """Names of the joints that a joint state sets (everything but ``fixed``)."""
        return tuple(j.name for j in self.joints if j.kind != "fixed")

    @property
    def links(self) -> tuple[str, ...]:
        """Every link, the root first, each after its parent."""
        return (self.root, *(j.child for j in self.joints))

    def joint_transform(self, joint: RobotJoint, position: float = 0.0) -> Matrix:
        """4×4 pose of ``joint``'s child link in its parent link at ``position`` (what TF carries)."""
        motion = _motion(joint, position)
        t = self._origins[joint.name]
        return t if motion is None else t @ motion

    def joint_poses(self, joints: Mapping[str, float], *, fixed: bool) -> list[tuple[RobotJoint, Pose]]:
        """Each fixed (``fixed=True``) or movable joint with its child's pose in the parent link.

        What a robot_state_publisher sends: the fixed joints once on ``/tf_static``, the movable
        ones from every joint state on ``/tf``; a joint left out of ``joints`` is at 0.
        """
        return [
            (j, _pose(self.joint_transform(j, float(joints.get(j.name, 0.0))), j.parent))
            for j in self.joints
            if (j.kind == "fixed") == fixed
        ]

    def link_transforms(self, base: Pose, joints: Mapping[str, float]) -> dict[str, Matrix]:
        """4×4 transform of every link frame in the base pose's frame (the root link at ``base``)."""
        out = {self.root: _transform(matrix_from_quaternion(base.orientation), np.asarray(base.position))}
        for j in self.joints:
            t = out[j.parent] @ self._origins[j.name]
            motion = _motion(j, float(joints.get(j.name, 0.0)))
            out[j.child] = t if motion is None else t @ motion
        return out

    def link_poses(self, base: Pose, joints: Mapping[str, float]) -> dict[str, Pose]:
        """Pose of every link frame (see :meth:`link_transforms`)."""
        return {name: _pose(t, base.frame) for name, t in self.link_transforms(base, joints).items()}

    def box_poses(self, base: Pose, joints: Mapping[str, float]) -> list[tuple[LinkBox, Pose]]:
        """Every visual box with its centre pose (computed for all boxes at once)."""
        links = self.link_transforms(base, joints)
        t = np.stack([links[box.link] for box in self.boxes])
        rot = t[:, :3, :3]
        centres = np.einsum("nij,nj->ni", rot, self._box_origins) + t[:, :3, 3]
        quats = _quaternions(rot)
        return [
            (box, Pose((c[0], c[1], c[2]), (q[0], q[1], q[2], q[3]), base.frame))
            for box, c, q in zip(self.boxes, centres.tolist(), quats.tolist(), strict=True)
        ]


def _motion(joint: RobotJoint, position: float) -> Matrix | None:
    """The 4×4 motion of a joint at ``position`` about or along its axis; None for none."""
    if joint.kind in ("revolute", "continuous") and position:
        return _transform(_axis_angle(np.asarray(joint.axis), position), np.zeros(3))
    if joint.kind == "prismatic" and position:
        return _transform(np.eye(3), np.asarray(joint.axis) * position)
    return None


def _quaternions(rot: Matrix) -> Matrix:
    """``(x, y, z, w)`` quaternions of a stack of rotation matrices (N, 3, 3) → (N, 4).

    From the trace where ``w`` is not small; the few others (rotations near 180°) one by one.
    """
    w = 0.5 * np.sqrt(np.maximum(0.0, 1.0 + rot[:, 0, 0] + rot[:, 1, 1] + rot[:, 2, 2]))
    safe = np.maximum(w, 1e-9) * 4.0
    q: Matrix = np.stack(
        [
            (rot[:, 2, 1] - rot[:, 1, 2]) / safe,
            (rot[:, 0, 2] - rot[:, 2, 0]) / safe,
            (rot[:, 1, 0] - rot[:, 0, 1]) / safe,
            w,
        ],
        axis=1,
    )
    for i in np.flatnonzero(w < 0.1):
        q[i] = quaternion_from_matrix(rot[i])
    return q


def _pose(t: Matrix, frame: str) -> Pose:
    x, y, z = (float(v) for v in t[:3, 3])
    qx, qy, qz, qw = (float(v) for v in quaternion_from_matrix(t[:3, :3]))
    return Pose((x, y, z), (qx, qy, qz, qw), frame)


@cache
def load_robot_model(path: Path = pr2.URDF_PATH) -> RobotModel:
    """The robot model of a URDF file (default: the shipped PR2), parsed once."""
    return RobotModel(path.read_text())
