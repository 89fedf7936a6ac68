"""The fake kitchen's geometry and its world knowledge (see :mod:`foresight.testing`).

Two surfaces (``counter`` at +x, ``table`` at −x) that the base (radius :data:`ROBOT_RADIUS`)
must not overlap; CRAM's grasp table; :class:`FakeKnowledge` answers the rules' questions about
them (grasps, trajectories, base poses on a ring around a target, search and target locations).
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from .geometry import Pose, Quaternion, quaternion_multiply, rotate_vector

__all__ = ["GRASPS", "GRASP_ROTATION", "ROBOT_RADIUS", "SURFACES", "FakeKnowledge", "Surface"]

ROBOT_RADIUS = 0.35


@dataclass(frozen=True)
class Surface:
    """An axis-aligned furniture top: x/y extent and height."""

    x: tuple[float, float]
    y: tuple[float, float]
    z: float

    def contains(self, px: float, py: float, margin: float = 0.0) -> bool:
        """True if (px, py) is within the extent grown by ``margin``."""
        return self.x[0] - margin <= px <= self.x[1] + margin and self.y[0] - margin <= py <= self.y[1] + margin


SURFACES: dict[str, Surface] = {
    "counter": Surface((1.4, 2.0), (-0.8, 0.8), 0.9),
    "table": Surface((-2.0, -1.2), (-0.6, 0.6), 0.75),
}

GRASPS: dict[str, tuple[tuple[str, ...], float, float]] = {
    "cup": (("back", "front", "left-side", "right-side"), 50.0, 0.10),
    "milk": (("back", "front", "left-side", "right-side"), 15.0, 0.10),
    "cereal": (("back", "front"), 20.0, 0.10),
    "bowl": (("top",), 100.0, 0.10),
    "spoon": (("top",), 100.0, 0.04),
}
"""CRAM's grasp table (DESIGN §5): grasps, effort N, opening m."""

GRASP_ROTATION: dict[str, Quaternion] = {
    "back": (0.0, 0.0, 0.0, 1.0),
    "front": (0.0, 0.0, 1.0, 0.0),
    "left-side": (0.0, 0.0, -math.sqrt(0.5), math.sqrt(0.5)),
    "right-side": (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)),
    "top": (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)),
}


class FakeKnowledge:
    """:class:`~foresight.knowledge.WorldKnowledge` for the fake kitchen."""

    def __init__(self, targets: dict[str, Pose] | None = None, max_base_samples: int = 60) -> None:
        self.targets = targets if targets is not None else self.default_targets()
        self.max_base_samples = max_base_samples

    @staticmethod
    def default_targets() -> dict[str, Pose]:
        """Breakfast places on the table, facing +x."""
        spots = {"milk": 0.45, "cup": 0.15, "cereal": -0.15, "bowl": -0.35, "spoon": -0.5}
        return {t: Pose.from_xy_yaw(-1.35, y, 0.0, z=0.8) for t, y in spots.items()}

    def object_types(self) -> Sequence[str]:
        return list(GRASPS)

    def location_names(self) -> Sequence[str]:
        return list(SURFACES)

    def grasps(self, object_type: str) -> Sequence[str]:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[0]

    def gripper_opening(self, object_type: str) -> float:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[2]

    def grasping_force(self, object_type: str) -> float:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[1]

    @staticmethod
    def _tool(at: Pose, grasp: str) -> Pose:
        return Pose(at.position, quaternion_multiply(at.orientation, GRASP_ROTATION[grasp]), at.frame)

    def reaching_trajectory(self, object_type: str, arm: str, grasp: str, object_pose: Pose) -> list[Pose]:
        tool = self._tool(object_pose, grasp)
        ax, ay, az = rotate_vector(tool.orientation, (1.0, 0.0, 0.0))
        back = 0.2 if object_type == "bowl" else 0.15
        return [tool.translated(-ax * back, -ay * back, -az * back), tool]

    def lifting_trajectory(self, object_type: str, arm: str, grasp: str, reach: Sequence[Pose]) -> list[Pose]:
        return [reach[-1].translated(dz=0.15)]

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        tool = self._tool(target_pose, grasp)
        return [tool.translated(dz=0.1), tool]

    def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put: Sequence[Pose]) -> list[Pose]:
        ax, ay, az = rotate_vector(put[-1].orientation, (1.0, 0.0, 0.0))
        return [put[-1].translated(-ax * 0.15, -ay * 0.15, -az * 0.15)]

    def robot_base_locations(self, target: Pose, purpose: str, rng: random.Random) -> Iterator[Pose]:
        """Collision-free poses on a ring around the target, facing it (at most ``max_base_samples``)."""
        low, high = (0.5, 0.8) if purpose == "reach" else (0.9, 1.4)
        tx, ty, _ = target.position
        yielded = 0
        for _ in range(20 * self.max_base_samples):
            r, a = rng.uniform(low, high), rng.uniform(-math.pi, math.pi)
            x, y = tx + r * math.cos(a), ty + r * math.sin(a)
            if not any(s.contains(x, y, ROBOT_RADIUS) for s in SURFACES.values()):
                yield Pose.from_xy_yaw(x, y, math.atan2(ty - y, tx - x))
                yielded += 1
                if yielded >= self.max_base_samples:
                    return

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        """Points along the surface's long axis, centre first."""
        for name in [location] if location else list(SURFACES):
            s = SURFACES.get(name)
            if s is None:
                continue
            cx, cy = (s.x[0] + s.x[1]) / 2, (s.y[0] + s.y[1]) / 2
            for k in (0, 1, -1, 2, -2):
                y = cy + 0.4 * k
                if s.y[0] <= y <= s.y[1]:
                    yield Pose((cx, y, s.z))

    def target_locations(self, object_type: str, location: str, rng: random.Random) -> Iterator[Pose]:
        """The scenario's target for the type first, then random poses on the surface."""
        s = SURFACES.get(location)
        if s is None:
            return
        own = self.targets.get(object_type)
        if own is not None and s.contains(own.position[0], own.position[1]):
            yield own
        for _ in range(20):
            x, y = rng.uniform(s.x[0] + 0.1, s.x[1] - 0.1), rng.uniform(s.y[0] + 0.1, s.y[1] - 0.1)
            yield Pose.from_xy_yaw(x, y, 0.0, z=s.z + 0.05)
