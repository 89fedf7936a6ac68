"""The tool poses of grasps: grasping, pregrasp, lift, put and retract poses, and the grip zone.

Grasps come with their object type (:mod:`.object_types`); a grasp's approach direction decides
where the tool goes: ``+x`` (CRAM's ``back``) puts the gripper at the object's −x side
approaching along +x, ``-x`` (``front``) at +x, ``-y`` (``left-side``) at +y, ``+y``
(``right-side``) at −y, ``-z`` (``top``) from above. The tool frame's x axis is the approach
direction, fingers close along its y.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from foresight.geometry import Pose, quaternion_multiply

from . import pr2
from .kinematics import matrix_from_quaternion
from .object_types import RIM_RADIUS, Grasp, ObjectType

__all__ = [
    "LIFT_HEIGHT",
    "PUT_CLEARANCE",
    "grasp_in_object",
    "grasp_pose",
    "grip_zone_points",
    "lift_poses",
    "object_width_along",
    "points_inside",
    "pregrasp_pose",
    "put_poses",
    "retract_poses",
]

LIFT_HEIGHT = 0.15
PUT_CLEARANCE = 0.01
"""The put pose holds the object this far above its target; release drops it."""
_SIDE_DEPTH = 0.035
"""How far the tool frame goes past an object's face on a side grasp (at most to its centre)."""


def _yaw_q(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


_TOP = (0.0, math.sin(math.pi / 4.0), 0.0, math.cos(math.pi / 4.0))  # R_y(90°): tool x = −z
_ORIENTATION = {
    "+x": (0.0, 0.0, 0.0, 1.0),
    "-x": _yaw_q(math.pi),
    "-y": _yaw_q(-math.pi / 2.0),
    "+y": _yaw_q(math.pi / 2.0),
    "-z": _TOP,
}


def grasp_in_object(otype: ObjectType, grasp: str) -> Pose:
    """The tool-frame pose in the object frame for the type's grasp ``grasp`` (ValueError if it has none)."""
    approach = otype.grasp(grasp).approach
    hx, hy, hz = otype.half_extents
    if approach == "+x":
        return Pose((-hx + min(hx, _SIDE_DEPTH), 0.0, 0.0), _ORIENTATION[approach], "object")
    if approach == "-x":
        return Pose((hx - min(hx, _SIDE_DEPTH), 0.0, 0.0), _ORIENTATION[approach], "object")
    if approach == "-y":
        return Pose((0.0, hy - min(hy, _SIDE_DEPTH), 0.0), _ORIENTATION[approach], "object")
    if approach == "+y":
        return Pose((0.0, -hy + min(hy, _SIDE_DEPTH), 0.0), _ORIENTATION[approach], "object")
    if approach == "-z":
        z = hz - min(2.0 * hz - 0.006, 0.02)
        if otype.shape == "cylinder" and hx > RIM_RADIUS:  # a bowl: pinch the rim at its back
            rim = quaternion_multiply(_TOP, (math.sin(math.pi / 4.0), 0.0, 0.0, math.cos(math.pi / 4.0)))
            return Pose((-(hx - 0.01), 0.0, z), rim, "object")
        return Pose((0.0, 0.0, z), _TOP, "object")
    raise ValueError(f"unknown approach {approach!r} of grasp {grasp!r}")


def grasp_pose(object_pose: Pose, otype: ObjectType, grasp: str) -> Pose:
    """Tool pose in map that grasps an object at ``object_pose``."""
    return object_pose.compose(grasp_in_object(otype, grasp))


def pregrasp_pose(grasp_tool: Pose, grasp: Grasp) -> Pose:
    """Back off by the grasp's pregrasp offset along the approach axis (from the side) or up (from above)."""
    if grasp.approach == "-z":
        return grasp_tool.translated(dz=grasp.pregrasp)
    return grasp_tool.compose(Pose((-grasp.pregrasp, 0.0, 0.0)))


def lift_poses(grasp_tool: Pose) -> list[Pose]:
    """Straight up by the lift height."""
    return [grasp_tool.translated(dz=LIFT_HEIGHT)]


def put_poses(target: Pose, otype: ObjectType, grasp: str) -> list[Pose]:
    """Pre-put (above) and put pose that set the held object down at ``target``."""
    put = grasp_pose(target, otype, grasp).translated(dz=PUT_CLEARANCE)
    return [put.translated(dz=LIFT_HEIGHT), put]


def retract_poses(put_tool: Pose, grasp: Grasp) -> list[Pose]:
    """Move the open gripper away from the put pose (the reverse of the approach)."""
    return [pregrasp_pose(put_tool, grasp)]


def grip_zone_points(tool: Pose, opening: float) -> np.ndarray:
    """Points (N,3) in map filling the space between the finger pads."""
    w = max(opening, 0.0) / 2.0
    xs = np.linspace(-(pr2.FINGER_DEPTH - 0.01), 0.0, 6)
    ys = np.linspace(-w, w, 5)
    zs = np.linspace(-pr2.FINGER_HEIGHT / 2.0, pr2.FINGER_HEIGHT / 2.0, 3)
    grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
    rot = matrix_from_quaternion(tool.orientation)
    out: np.ndarray = grid @ rot.T + np.asarray(tool.position)
    return out


def points_inside(points: np.ndarray, pose: Pose, otype: ObjectType) -> int:
    """How many of ``points`` (map) lie inside the object at ``pose``."""
    rot = matrix_from_quaternion(pose.orientation)
    local = (points - np.asarray(pose.position)) @ rot
    hx, hy, hz = otype.half_extents
    if otype.shape == "box":
        inside = (np.abs(local[:, 0]) <= hx) & (np.abs(local[:, 1]) <= hy) & (np.abs(local[:, 2]) <= hz)
    else:
        inside = (np.hypot(local[:, 0], local[:, 1]) <= hx) & (np.abs(local[:, 2]) <= hz)
    return int(inside.sum())


def object_width_along(pose: Pose, otype: ObjectType, direction: Sequence[float] | np.ndarray) -> float:
    """Extent of the object along a unit ``direction`` in map (what the fingers close on)."""
    rot = matrix_from_quaternion(pose.orientation)
    d = rot.T @ np.asarray(direction, dtype=float)
    hx, hy, hz = otype.half_extents
    if otype.shape == "box":
        return float(2.0 * (abs(d[0]) * hx + abs(d[1]) * hy + abs(d[2]) * hz))
    axial = abs(float(d[2]))
    return float(2.0 * (axial * hz + hx * math.sqrt(max(0.0, 1.0 - axial * axial))))
