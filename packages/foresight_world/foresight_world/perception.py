"""Noisy object detection on a world (the perception stand-in, DESIGN §7).

What the camera sees (frustum + occlusion, ≥ 90 % visible) is reported with position noise
growing with distance (σ = 0.005 m + 0.01 per metre, ≈ 2 cm at 1.5 m), small height and yaw
noise, and random axis flips of box-shaped objects (yaw off by a multiple of 90°/180°),
the failure source the paper reports for the milk. Works on any :class:`World`.
Each detection carries the model's uncertainty at that distance — a diagonal pose covariance
(σ_xy, σ_z, σ_yaw) and, for boxes, the other axis hypotheses with their share of the flip
probability — which is what a real perception pipeline reports with its detections
(:func:`detection_uncertainty`); it uses no random draws, so the noise streams are unchanged.

:class:`Perception` adds what a real robot's perception has besides noise: detections are
expressed in map through the robot's localization estimate, and with a flip memory an axis
flip persists for a viewpoint (the same object seen again from nearly the same camera pose
flips the same way) instead of being redrawn at every detection.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from foresight.belief import Covariance, FlipHypotheses
from foresight.belief_sampling import diagonal_covariance
from foresight.geometry import Pose, quaternion_from_yaw, quaternion_multiply
from foresight.process_modules import Detection

from .visibility import is_visible, visible_fraction
from .world import World

__all__ = ["NO_NOISE", "Perception", "PerceptionNoise", "detect_objects", "detection_uncertainty", "flip_yaws"]


@dataclass(frozen=True)
class PerceptionNoise:
    """Parameters of the perception noise model (documented in the package README)."""

    position_sigma: float = 0.005
    position_sigma_per_metre: float = 0.01
    height_sigma: float = 0.002
    yaw_sigma: float = 0.03
    flip_probability: float = 0.05


NO_NOISE = PerceptionNoise(0.0, 0.0, 0.0, 0.0, 0.0)


def flip_yaws(size: tuple[float, ...]) -> tuple[float, ...]:
    """The yaw flips a box of ``size`` can be perceived with: ±90° and 180° when square, else 180°."""
    return (math.pi / 2.0, math.pi, -math.pi / 2.0) if abs(size[0] - size[1]) < 0.01 else (math.pi,)


def detection_uncertainty(
    noise: PerceptionNoise, distance: float, box_size: tuple[float, ...] | None
) -> tuple[Covariance, FlipHypotheses]:
    """The covariance and axis hypotheses of a detection at ``distance`` m (``box_size`` for boxes, else None)."""
    sigma = noise.position_sigma + noise.position_sigma_per_metre * distance
    covariance = diagonal_covariance(x=sigma, y=sigma, z=noise.height_sigma, yaw=noise.yaw_sigma)
    if box_size is None or noise.flip_probability <= 0.0:
        return covariance, ()
    yaws = flip_yaws(box_size)
    # A flip of +90° is undone by −90°: the hypotheses about the truth are the flips negated.
    return covariance, tuple((-yaw, noise.flip_probability / len(yaws)) for yaw in yaws)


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

    def remembered_flips(self) -> dict[str, list[tuple[Pose, float]]]:
        """The flip memory: per object, each viewpoint (camera in object frame) with its flip, in order seen."""
        return {name: list(seen) for name, seen in self._flips.items()}

    def remember_flips(self, flips: dict[str, list[tuple[Pose, float]]]) -> None:
        """Replace the flip memory with ``flips`` (:meth:`remembered_flips` of another perception)."""
        self._flips = {name: list(seen) for name, seen in flips.items()}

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
            self._detection(world, n, correction)
            for n in world.object_names()
            if (not object_type or world.types[n] == object_type) and n not in held and is_visible(world, n)
        ]

    def detect_held(
        self, world: World, object_type: str, estimate: Pose | None = None, min_visible: float = 0.5
    ) -> list[Detection]:
        """Detections of the objects in the grippers of which at least ``min_visible`` is in sight.

        A look at the robot's own hands: the camera's ray test does not care what a gripper
        holds; the noise and the frame are those of :meth:`detect`.
        """
        correction = estimate.compose(world.base_pose().inverse()) if estimate is not None else None
        return [
            self._detection(world, h.name, correction)
            for h in world.held.values()
            if (not object_type or world.types[h.name] == object_type)
            and visible_fraction(world, h.name) >= min_visible
        ]

    def _detection(self, world: World, name: str, correction: Pose | None) -> Detection:
        pose = self._noisy(world, name, correction)
        otype = world.object_type(world.types[name])
        distance = world.object_pose(name).distance_to(world.camera_pose())
        box = otype.size if otype.shape == "box" else None
        covariance, flips = detection_uncertainty(self.noise, distance, box)
        return Detection(name, world.types[name], pose, covariance, flips)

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
                yaws = flip_yaws(otype.size)
                flip = rng.choice(yaws) if len(yaws) > 1 else math.pi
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
