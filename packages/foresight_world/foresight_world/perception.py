"""Noisy object detection on a world (the perception stand-in, DESIGN §7).

What the camera sees (frustum + occlusion, ≥ 90 % visible) is reported with position noise
growing with distance (σ = 0.005 m + 0.01 per metre, ≈ 2 cm at 1.5 m), small height and yaw
noise, and random axis flips of box-shaped objects (yaw off by a multiple of 90°/180°),
the failure source the paper reports for the milk. Works on any :class:`World`.

:class:`Perception` adds what a real robot's perception has besides noise: detections are
expressed in map through the robot's localization estimate, and with a flip memory an axis
flip persists for a viewpoint (the same object seen again from nearly the same camera pose
flips the same way) instead of being redrawn at every detection.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from foresight.geometry import Pose, quaternion_from_yaw, quaternion_multiply
from foresight.process_modules import Detection

from .visibility import is_visible
from .world import World

__all__ = ["NO_NOISE", "Perception", "PerceptionNoise", "detect_objects"]


@dataclass(frozen=True)
class PerceptionNoise:
    """Parameters of the perception noise model (documented in the package README)."""

    position_sigma: float = 0.005
    position_sigma_per_metre: float = 0.01
    height_sigma: float = 0.002
    yaw_sigma: float = 0.03
    flip_probability: float = 0.05


NO_NOISE = PerceptionNoise(0.0, 0.0, 0.0, 0.0, 0.0)


class Perception:
    """Noisy detections with an optional memory of axis flips per viewpoint.

    Args:
        rng: the noise's random stream.
        noise: the noise model (default :class:`PerceptionNoise`).
        flip_distance: a flip persists for camera poses within this many metres of one the
            object was seen from (relative to the object, so a moved object is a new view);
            0 = no memory, every detection draws its flip anew.
        flip_angle: ... and within this rotation angle, rad.
    """

    def __init__(
        self,
        rng: random.Random,
        noise: PerceptionNoise | None = None,
        *,
        flip_distance: float = 0.0,
        flip_angle: float = 0.0,
    ) -> None:
        self.rng = rng
        self.noise = noise or PerceptionNoise()
        self.flip_distance = flip_distance
        self.flip_angle = flip_angle
        self._flips: dict[str, list[tuple[Pose, float]]] = {}

    def reset(self, rng: random.Random) -> None:
        """Start over with ``rng`` and an empty flip memory."""
        self.rng = rng
        self._flips.clear()

    def detect(self, world: World, object_type: str, estimate: Pose | None = None) -> list[Detection]:
        """Detections of the visible objects of ``object_type`` (any type for ``""``; not held ones).

        ``estimate`` is where the robot believes its base is: a detection is made in the
        camera (the true one) and expressed in map through it, as
        ``estimate · true_base⁻¹ · true_object``, then the noise is added.
        """
        correction = estimate.compose(world.base_pose().inverse()) if estimate is not None else None
        held = {h.name for h in world.held.values()}
        return [
            Detection(n, world.types[n], self._noisy(world, n, correction))
            for n in world.object_names()
            if (not object_type or world.types[n] == object_type) and n not in held and is_visible(world, n)
        ]

    def _noisy(self, world: World, name: str, correction: Pose | None) -> Pose:
        rng, noise = self.rng, self.noise
        true = world.object_pose(name)
        camera = world.camera_pose()
        distance = true.distance_to(camera)
        pose = correction.compose(true) if correction is not None else true
        sigma = noise.position_sigma + noise.position_sigma_per_metre * distance
        x, y, z = pose.position
        position = (x + rng.gauss(0.0, sigma), y + rng.gauss(0.0, sigma), z + rng.gauss(0.0, noise.height_sigma))
        yaw = rng.gauss(0.0, noise.yaw_sigma)
        otype = world.object_type(world.types[name])
        if otype.shape == "box":
            # Always the same draws as without a memory, so the other noise stays the same stream.
            flip = 0.0
            if rng.random() < noise.flip_probability:
                square = abs(otype.size[0] - otype.size[1]) < 0.01
                flip = rng.choice((math.pi / 2.0, math.pi, -math.pi / 2.0)) if square else math.pi
            yaw += self._remembered_flip(name, true.inverse().compose(camera), flip)
        return Pose(position, quaternion_multiply(quaternion_from_yaw(yaw), pose.orientation))

    def _remembered_flip(self, name: str, viewpoint: Pose, drawn: float) -> float:
        """The flip of an earlier detection from about ``viewpoint`` (camera in object frame), else ``drawn``."""
        if self.flip_distance <= 0.0:
            return drawn
        seen = self._flips.setdefault(name, [])
        for view, flip in seen:
            if view.distance_to(viewpoint) <= self.flip_distance and view.angle_to(viewpoint) <= self.flip_angle:
                return flip
        seen.append((viewpoint, drawn))
        return drawn


def detect_objects(
    world: World, object_type: str, rng: random.Random, noise: PerceptionNoise | None = None
) -> list[Detection]:
    """Detections of the visible objects of ``object_type`` (any type for ``""``; not held ones), with noise."""
    return Perception(rng, noise).detect(world, object_type)
