"""Base-location costmaps: where can the robot stand to reach or to see a target?

A grid (0.04 m) around the target is weighted by a Gaussian around the target times a ring
(``reach``: 0.2–1.0 m, i.e. 0.7 m arm reach plus 0.3 m padding; ``see``: 0.5–2.0 m). Cells
whose base footprint (the 0.668 m square facing the target) overlaps furniture or leaves the
map are dropped. Samples come lazily in a weighted random order (Efraimidis–Spirakis keys),
so better cells come first on average and every ``rng`` gives a different sequence.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p
from foresight.geometry import Pose

from . import pr2
from .scenario import Furniture, Scenario

__all__ = [
    "COSTMAP_PADDING",
    "COSTMAP_RESOLUTION",
    "RINGS",
    "Ring",
    "base_locations",
    "costmap",
    "footprint_free",
]

COSTMAP_RESOLUTION = 0.04
COSTMAP_PADDING = 0.3
_FOOTPRINT_MARGIN = 0.03
_BASE_HEIGHT = 0.35


@dataclass(frozen=True)
class Ring:
    """Distance band and Gaussian width of a costmap purpose."""

    inner: float
    outer: float
    sigma: float


RINGS: dict[str, Ring] = {"reach": Ring(0.2, 0.7 + COSTMAP_PADDING, 0.3), "see": Ring(0.5, 2.0, 1.2)}
"""``reach``: σ 0.3 m keeps most samples within the arm's reach. At the breakfast bowl's top
grasp every free base cell up to 0.65 m from the object reached it and none beyond 0.75 m
(most free cells lie farther out: with σ 0.5 the rules sampled mostly unreachable bases)."""

Array = npt.NDArray[np.float64]


def _obstacles(furniture: tuple[Furniture, ...]) -> list[Furniture]:
    return [f for f in furniture if f.position[2] - f.size[2] / 2.0 < _BASE_HEIGHT]


def footprint_free(scenario: Scenario, x: Array, y: Array, yaw: Array, margin: float = _FOOTPRINT_MARGIN) -> Array:
    """Boolean mask: the base square at ``(x, y, yaw)`` overlaps no furniture and stays in the map.

    Separating-axis test of oriented rectangles, vectorised over the candidates.
    """
    half = pr2.BASE_FOOTPRINT_HALF + margin
    ca, sa = np.cos(yaw), np.sin(yaw)
    free = np.ones(x.shape, dtype=bool)
    corner = half * math.sqrt(2.0)
    free &= (x - corner >= scenario.map_x[0]) & (x + corner <= scenario.map_x[1])
    free &= (y - corner >= scenario.map_y[0]) & (y + corner <= scenario.map_y[1])
    for f in _obstacles(scenario.furniture):
        cb, sb = math.cos(f.yaw), math.sin(f.yaw)
        bx, by = f.size[0] / 2.0, f.size[1] / 2.0
        dx, dy = x - f.position[0], y - f.position[1]
        separated = np.zeros(x.shape, dtype=bool)
        axes: list[tuple[Array | float, Array | float]] = [(ca, sa), (-sa, ca), (cb, sb), (-sb, cb)]
        for ux, uy in axes:
            ra = half * (np.abs(ux * ca + uy * sa) + np.abs(-ux * sa + uy * ca))
            rb = bx * np.abs(ux * cb + uy * sb) + by * np.abs(-ux * sb + uy * cb)
            separated |= np.abs(ux * dx + uy * dy) > ra + rb
        free &= separated
    return free


def costmap(scenario: Scenario, target: Pose, purpose: str) -> tuple[Array, Array, Array, Array]:
    """Candidate cells ``(x, y, yaw, weight)`` for ``purpose`` at ``target``, footprint-free only."""
    if purpose not in RINGS:
        raise ValueError(f"unknown costmap purpose {purpose!r} (expected one of {sorted(RINGS)})")
    ring = RINGS[purpose]
    tx, ty = target.position[0], target.position[1]
    n = math.ceil(ring.outer / COSTMAP_RESOLUTION)
    offsets = np.arange(-n, n + 1) * COSTMAP_RESOLUTION
    gx, gy = np.meshgrid(tx + offsets, ty + offsets, indexing="ij")
    x, y = gx.ravel(), gy.ravel()
    d = np.hypot(x - tx, y - ty)
    keep = (d >= ring.inner) & (d <= ring.outer)
    x, y, d = x[keep], y[keep], d[keep]
    yaw = np.arctan2(ty - y, tx - x)
    free = footprint_free(scenario, x, y, yaw)
    x, y, yaw, d = x[free], y[free], yaw[free], d[free]
    weight = np.exp(-(d**2) / (2.0 * ring.sigma**2))
    return x, y, yaw, weight


def _line_of_sight(client: int, start: tuple[float, float, float], target: Pose, ignore: set[int]) -> bool:
    hit = p.rayTest(start, target.position, physicsClientId=client)[0]
    return hit[0] == -1 or hit[0] in ignore or hit[2] > 0.97


def base_locations(
    scenario: Scenario,
    target: Pose,
    purpose: str,
    rng: random.Random,
    *,
    client: int | None = None,
    ignore: set[int] | None = None,
) -> Iterator[Pose]:
    """Lazily sampled base poses (``base_footprint`` in map) facing ``target``, better ones first on average.

    For ``see`` with a pybullet ``client``, cells without a line of sight from the camera
    height (torso half up) to the target are skipped (``ignore``: bodies that do not occlude).
    """
    x, y, yaw, weight = costmap(scenario, target, purpose)
    if len(x) == 0:
        return
    gen = np.random.default_rng(rng.getrandbits(64))
    keys = np.log(gen.random(len(x))) / weight
    order = np.argsort(-keys)
    camera_z = pr2.BASE_LINK_Z + pr2.TORSO_OFFSET[2] + 0.17 + pr2.HEAD_PAN_OFFSET[2] + pr2.CAMERA_OFFSET[2]
    for i in order:
        pose = Pose.from_xy_yaw(float(x[i]), float(y[i]), float(yaw[i]))
        if purpose == "see" and client is not None:
            eye = pose.compose(Pose((pr2.TORSO_OFFSET[0], 0.0, camera_z))).position
            if not _line_of_sight(client, eye, target, ignore or set()):
                continue
        yield pose
