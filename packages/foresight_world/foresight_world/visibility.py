"""Can the head camera see an object? Field of view (DESIGN §6) plus ray-cast occlusion.

An object's visibility is the fraction of sample points inside it (a 3×3×3 grid in its
shrunk bounding box) that are in the camera frustum and whose ray from the camera reaches
the object before anything else. ``is_visible`` asks for ≥ 90 % (DESIGN §5).
"""

from __future__ import annotations

import numpy as np
import pybullet as p
from foresight.geometry import Pose

from . import pr2
from .kinematics import matrix_from_quaternion
from .world import World

__all__ = [
    "FAR",
    "NEAR",
    "VISIBLE_FRACTION",
    "in_frustum",
    "is_visible",
    "object_sample_points",
    "visible_fraction",
]

NEAR = 0.3
FAR = 4.0
VISIBLE_FRACTION = 0.9


def object_sample_points(pose: Pose, half_extents: tuple[float, float, float], shrink: float = 0.7) -> np.ndarray:
    """A 3×3×3 grid (27,3) in map inside the object's bounding box shrunk by ``shrink``."""
    axes = [np.linspace(-h * shrink, h * shrink, 3) for h in half_extents]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    out: np.ndarray = grid @ matrix_from_quaternion(pose.orientation).T + np.asarray(pose.position)
    return out


def in_frustum(camera: Pose, points: np.ndarray) -> np.ndarray:
    """Boolean mask of points (N,3) inside the camera frustum (x forward, z up)."""
    local = (points - np.asarray(camera.position)) @ matrix_from_quaternion(camera.orientation)
    x = local[:, 0]
    h, v = pr2.CAMERA_FOV
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = (x > NEAR) & (x < FAR)
        ok &= np.abs(np.arctan2(local[:, 1], x)) <= h / 2.0
        ok &= np.abs(np.arctan2(local[:, 2], x)) <= v / 2.0
    mask: np.ndarray = ok
    return mask


def visible_fraction(world: World, name: str, camera: Pose | None = None) -> float:
    """Fraction of the object's sample points that the camera sees."""
    camera = camera or world.camera_pose()
    pose = world.object_pose(name)
    points = object_sample_points(pose, world.object_type(world.types[name]).half_extents)
    mask = in_frustum(camera, points)
    if not mask.any():
        return 0.0
    targets = points[mask]
    origin = list(camera.position)
    results = p.rayTestBatch([origin] * len(targets), targets.tolist(), physicsClientId=world.client)
    body = world.bodies[name]
    seen = sum(1 for r in results if r[0] in (body, -1) or r[2] >= 0.999)
    return seen / len(points)


def is_visible(world: World, name: str, camera: Pose | None = None, threshold: float = VISIBLE_FRACTION) -> bool:
    """Whether at least ``threshold`` of the object is seen."""
    return visible_fraction(world, name, camera) >= threshold - 1e-9
