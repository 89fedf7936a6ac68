"""Base-location costmaps: where can the robot stand to reach or to see a target?

A grid (0.04 m) around the target is weighted by a Gaussian around the target times a ring
(``reach``: 0.2–1.0 m, i.e. 0.7 m arm reach plus 0.3 m padding; ``see``: 0.5–2.0 m). Cells
whose base footprint (the 0.668 m square facing the target) overlaps furniture or leaves the
map are dropped. Samples come lazily in a weighted random order (Efraimidis–Spirakis keys),
so better cells come first on average and every ``rng`` gives a different sequence.
"""

from __future__ import annotations

import functools
import math
import random
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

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
_SCALAR_CANDIDATES = 8
"""Up to this many candidates :func:`footprint_free` tests one by one in floats (numpy's overhead dominates)."""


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


@dataclass(frozen=True)
class _FreeSpace:
    """What a base footprint must stay clear of: the furniture as low as the base, and the map's edges."""

    obstacles: tuple[Furniture, ...]
    map_x: tuple[float, float]
    map_y: tuple[float, float]

    @staticmethod
    def of(scenario: Scenario) -> _FreeSpace:
        """The scenario's free space."""
        obstacles = tuple(f for f in scenario.furniture if f.position[2] - f.size[2] / 2.0 < _BASE_HEIGHT)
        return _FreeSpace(obstacles, scenario.map_x, scenario.map_y)


Number = Any
"""An array of candidates' values or one candidate's float: :func:`_free` applies the same operators to both."""


def _free(space: _FreeSpace, half: float, x: Number, y: Number, heading: tuple[Number, Number]) -> Number:
    """The separating-axis test of :func:`footprint_free`, on arrays or on the floats of one candidate alike."""
    ca, sa = heading
    corner = half * math.sqrt(2.0)
    (x0, x1), (y0, y1) = space.map_x, space.map_y
    free = (x - corner >= x0) & (x + corner <= x1) & (y - corner >= y0) & (y + corner <= y1)
    for f in space.obstacles:
        cb, sb = math.cos(f.yaw), math.sin(f.yaw)
        bx, by = f.size[0] / 2.0, f.size[1] / 2.0
        dx, dy = x - f.position[0], y - f.position[1]
        separated: Number = False
        for ux, uy in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
            ra = half * (abs(ux * ca + uy * sa) + abs(-ux * sa + uy * ca))
            rb = bx * abs(ux * cb + uy * sb) + by * abs(-ux * sb + uy * cb)
            separated = separated | (abs(ux * dx + uy * dy) > ra + rb)
        free = free & separated
    return free


def footprint_free(scenario: Scenario, x: Array, y: Array, yaw: Array, margin: float = _FOOTPRINT_MARGIN) -> Array:
    """Boolean mask: the base square at ``(x, y, yaw)`` overlaps no furniture and stays in the map.

    Separating-axis test of oriented rectangles, vectorised over the candidates (a few
    candidates one by one: the same operations on floats, so the same answers).
    """
    return _footprint_free(_FreeSpace.of(scenario), x, y, yaw, margin)


def _footprint_free(space: _FreeSpace, x: Array, y: Array, yaw: Array, margin: float) -> Array:
    half = pr2.BASE_FOOTPRINT_HALF + margin
    ca, sa = np.cos(yaw), np.sin(yaw)
    if x.size > _SCALAR_CANDIDATES:
        return np.asarray(_free(space, half, x, y, (ca, sa)), dtype=bool)
    flat = [
        bool(_free(space, half, float(a), float(b), (float(c), float(d))))
        for a, b, c, d in zip(x.ravel(), y.ravel(), ca.ravel(), sa.ravel(), strict=True)
    ]
    return np.array(flat, dtype=bool).reshape(x.shape)


def costmap(scenario: Scenario, target: Pose, purpose: str) -> tuple[Array, Array, Array, Array]:
    """Candidate cells ``(x, y, yaw, weight)`` for ``purpose`` at ``target``, footprint-free only (read-only arrays).

    Computed once per free space, target position and purpose: the runs of a projection ask for
    the same targets again and again.
    """
    if purpose not in RINGS:
        raise ValueError(f"unknown costmap purpose {purpose!r} (expected one of {sorted(RINGS)})")
    return _costmap(_FreeSpace.of(scenario), target.position[0], target.position[1], purpose)


@functools.lru_cache(maxsize=256)
def _costmap(space: _FreeSpace, tx: float, ty: float, purpose: str) -> tuple[Array, Array, Array, Array]:
    ring = RINGS[purpose]
    n = math.ceil(ring.outer / COSTMAP_RESOLUTION)
    offsets = np.arange(-n, n + 1) * COSTMAP_RESOLUTION
    gx, gy = np.meshgrid(tx + offsets, ty + offsets, indexing="ij")
    x, y = gx.ravel(), gy.ravel()
    d = np.hypot(x - tx, y - ty)
    keep = (d >= ring.inner) & (d <= ring.outer)
    x, y, d = x[keep], y[keep], d[keep]
    yaw = np.arctan2(ty - y, tx - x)
    free = _footprint_free(space, x, y, yaw, _FOOTPRINT_MARGIN)
    x, y, yaw, d = x[free], y[free], yaw[free], d[free]
    weight = np.exp(-(d**2) / (2.0 * ring.sigma**2))
    for a in (x, y, yaw, weight):
        a.flags.writeable = False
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
