"""How the reality stand-in differs from the robot's model, the way a real kitchen does (DESIGN §7).

Besides the noise of perception and navigation (``perception.PerceptionNoise``,
``reality.MotionNoise``), a real robot faces a kitchen that is not where its map says, a
localization estimate that is off the true base pose, arm controllers that do not execute
the commanded joints exactly, and perception errors that repeat for a viewpoint. Every
magnitude is a field of :class:`Mismatch`; every draw comes from a random stream of the run's
seed (:func:`stream`), one stream per source, so switching one source on or off leaves the
others' draws unchanged. None of them says "fail": failures still come from the geometry.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import pybullet as p
from foresight.geometry import Pose

from .collision import PENETRATION_TOLERANCE
from .world import World

__all__ = [
    "DEFAULT_REALITY",
    "NO_MISMATCH",
    "REALITY_MODES",
    "SUPPORT_MARGIN",
    "Mismatch",
    "displace_furniture",
    "planar_error",
    "stream",
    "through_estimate",
]

REALITY_MODES = ("ideal", "noise", "mismatch")
"""``ideal``: no noise, no mismatch (an ablation only); ``noise``: perception and motion noise;
``mismatch``: noise plus every source of :class:`Mismatch` (the default)."""

DEFAULT_REALITY = "mismatch"

SUPPORT_MARGIN = 0.01
"""Metres an object's centre must stay inside the true top of the furniture it rests on."""

_ATTEMPTS = 10


@dataclass(frozen=True)
class Mismatch:
    """Magnitudes of the differences between reality and the robot's model (package README)."""

    furniture_xy_sigma: float = 0.015
    """Map error: σ of each furniture piece's true x and y offset from the map, m (per piece and run)."""
    furniture_yaw_sigma: float = math.radians(0.5)
    """Map error: σ of each piece's true yaw offset, rad."""
    localization_xy_sigma: float = 0.01
    """σ of the localization estimate's x and y error about the true base, m (drawn after every navigation)."""
    localization_yaw_sigma: float = math.radians(0.5)
    """σ of the estimate's yaw error, rad."""
    joint_sigma: float = 0.003
    """Arm control: σ of the executed minus the commanded position, rad (per joint and waypoint)."""
    flip_viewpoint_distance: float = 0.10
    """A box's axis flip persists for camera poses within this distance of an earlier view, m (0: redrawn)."""
    flip_viewpoint_angle: float = math.radians(10.0)
    """... and within this angle, rad."""


NO_MISMATCH = Mismatch(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def stream(seed: int, source: str) -> random.Random:
    """The random stream of one mismatch ``source`` (``map``, ``localization``, ``arm``) for a run's seed."""
    return random.Random(f"{source}/{seed}")


def planar_error(pose: Pose, xy_sigma: float, yaw_sigma: float, rng: random.Random) -> Pose:
    """``pose`` off by Gaussian errors in x, y (map axes) and yaw, drawn in that order."""
    dx, dy, dyaw = rng.gauss(0.0, xy_sigma), rng.gauss(0.0, xy_sigma), rng.gauss(0.0, yaw_sigma)
    x, y, z = pose.position
    return Pose.from_xy_yaw(x + dx, y + dy, pose.yaw + dyaw, z, pose.frame)


def through_estimate(target: Pose, true_base: Pose, estimate: Pose) -> Pose:
    """Where a map-frame ``target`` really is for a robot that believes its base is at ``estimate``.

    The robot turns the target into its base frame with the estimate (``estimate⁻¹ · target``)
    and its motors act in the true base frame: ``true_base · estimate⁻¹ · target``.
    """
    return true_base.compose(estimate.inverse().compose(target))


def _penetrates(world: World, a: int, b: int) -> bool:
    return any(c[8] < -PENETRATION_TOLERANCE for c in p.getClosestPoints(a, b, 0.0, physicsClientId=world.client))


def _acceptable(world: World, name: str, supported: list[str]) -> bool:
    """Whether furniture ``name`` where it is now still carries its objects and hits no object or the robot."""
    piece = world.scenario.furniture_named(name)
    inverse = world.furniture_pose(name).inverse()
    for o in supported:
        x, y, _ = inverse.compose(world.object_pose(o)).position
        if abs(x) > piece.size[0] / 2.0 - SUPPORT_MARGIN or abs(y) > piece.size[1] / 2.0 - SUPPORT_MARGIN:
            return False
    body = world.furniture[name]
    others = [world.bodies[o] for o in world.object_names()] + [world.robot]
    return not any(_penetrates(world, body, other) for other in others)


def displace_furniture(world: World, mismatch: Mismatch, rng: random.Random) -> dict[str, tuple[float, float, float]]:
    """Move every piece of furniture off its map pose by the map error; returns each one's (dx, dy, dyaw).

    The offsets are in map axes, drawn by :func:`planar_error`; the height stays, so objects
    keep resting on the true top at their map poses. A draw that would leave an object
    resting on the piece with its centre less than :data:`SUPPORT_MARGIN` inside the true top,
    or push the piece into an object or the robot, is drawn again (up to 10 times, then the
    piece keeps its map pose). Pieces may touch or overlap one another slightly, as static
    bodies they do not interact.
    """
    offsets: dict[str, tuple[float, float, float]] = {}
    if mismatch.furniture_xy_sigma <= 0.0 and mismatch.furniture_yaw_sigma <= 0.0:
        return offsets
    here = set(world.object_names())
    supports = {
        o.name: world.scenario.locations[o.location].furniture for o in world.scenario.objects if o.name in here
    }
    for piece in world.scenario.furniture:
        nominal = world.furniture_pose(piece.name)
        supported = [o for o, f in supports.items() if f == piece.name]
        for _ in range(_ATTEMPTS):
            world.set_furniture_pose(
                piece.name, planar_error(nominal, mismatch.furniture_xy_sigma, mismatch.furniture_yaw_sigma, rng)
            )
            if _acceptable(world, piece.name, supported):
                break
        else:
            world.set_furniture_pose(piece.name, nominal)
        true = world.furniture_pose(piece.name)
        offsets[piece.name] = (
            true.position[0] - nominal.position[0],
            true.position[1] - nominal.position[1],
            math.remainder(true.yaw - nominal.yaw, 2.0 * math.pi),
        )
    return offsets
