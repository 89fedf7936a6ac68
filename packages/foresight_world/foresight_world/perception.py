"""Noisy object detection on a world (the perception stand-in, DESIGN §7).

What the camera sees (frustum + occlusion, ≥ 90 % visible) is reported with position noise
growing with distance (σ = 0.005 m + 0.01 per metre, ≈ 2 cm at 1.5 m), small height and yaw
noise, and random axis flips of box-shaped objects (yaw off by a multiple of 90°/180°),
the failure source the paper reports for the milk. Works on any :class:`World`.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from foresight.geometry import Pose, quaternion_from_yaw, quaternion_multiply
from foresight.process_modules import Detection

from .visibility import is_visible
from .world import World

__all__ = ["NO_NOISE", "PerceptionNoise", "detect_objects"]


@dataclass(frozen=True)
class PerceptionNoise:
    """Parameters of the perception noise model (documented in the package README)."""

    position_sigma: float = 0.005
    position_sigma_per_metre: float = 0.01
    height_sigma: float = 0.002
    yaw_sigma: float = 0.03
    flip_probability: float = 0.05


NO_NOISE = PerceptionNoise(0.0, 0.0, 0.0, 0.0, 0.0)


def _noisy(world: World, name: str, rng: random.Random, noise: PerceptionNoise) -> Pose:
    pose = world.object_pose(name)
    distance = pose.distance_to(world.camera_pose())
    sigma = noise.position_sigma + noise.position_sigma_per_metre * distance
    x, y, z = pose.position
    position = (x + rng.gauss(0.0, sigma), y + rng.gauss(0.0, sigma), z + rng.gauss(0.0, noise.height_sigma))
    yaw = rng.gauss(0.0, noise.yaw_sigma)
    otype = world.object_type(world.types[name])
    if otype.shape == "box" and rng.random() < noise.flip_probability:
        square = abs(otype.size[0] - otype.size[1]) < 0.01
        yaw += rng.choice((math.pi / 2.0, math.pi, -math.pi / 2.0)) if square else math.pi
    return Pose(position, quaternion_multiply(quaternion_from_yaw(yaw), pose.orientation))


def detect_objects(
    world: World, object_type: str, rng: random.Random, noise: PerceptionNoise | None = None
) -> list[Detection]:
    """Detections of the visible objects of ``object_type`` (any type for ``""``; not held ones), with noise."""
    noise = noise or PerceptionNoise()
    held = {h.name for h in world.held.values()}
    return [
        Detection(n, world.types[n], _noisy(world, n, rng, noise))
        for n in world.object_names()
        if (not object_type or world.types[n] == object_type) and n not in held and is_visible(world, n)
    ]
