"""What the reasoning rules may ask of the world: the explicit knowledge interface.

The rules of Table II never reach globals; they get an object with this protocol.
``foresight_world`` implements it from the semantic map, object-type knowledge (CRAM's
grasp table) and geometric reasoning (costmaps, stability); tests use a small fake.
All trajectories are lists of tool-frame poses in ``map`` (see ``ProcessModules.move_arm``).
Samplers are lazy and take the caller's ``random.Random`` so runs are reproducible.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Sequence
from typing import Protocol, runtime_checkable

from .geometry import Pose

__all__ = ["WorldKnowledge"]


@runtime_checkable
class WorldKnowledge(Protocol):
    """Semantic map, object-type knowledge and geometric reasoning for the rules."""

    def object_types(self) -> Sequence[str]:
        """Object types the robot knows how to handle (``milk``, ``cup``, ...)."""
        ...

    def location_names(self) -> Sequence[str]:
        """Named locations of the semantic map (``counter``, ``table``, ...)."""
        ...

    def grasps(self, object_type: str) -> Sequence[str]:
        """Grasps for the type, in CRAM's order (``back``, ``front``, ``left-side``, ``right-side``, ``top``)."""
        ...

    def gripper_opening(self, object_type: str) -> float:
        """Opening before grasping, metres."""
        ...

    def grasping_force(self, object_type: str) -> float:
        """Gripper effort when gripping, N."""
        ...

    def reaching_trajectory(self, object_type: str, arm: str, grasp: str, object_pose: Pose) -> list[Pose]:
        """Pregrasp then grasp pose for grasping the object at ``object_pose``."""
        ...

    def lifting_trajectory(self, object_type: str, arm: str, grasp: str, reach: Sequence[Pose]) -> list[Pose]:
        """Poses that lift the grasped object from the end of ``reach``."""
        ...

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        """Pre-put then put pose that sets the held object down at ``target_pose``."""
        ...

    def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put: Sequence[Pose]) -> list[Pose]:
        """Poses that move the opened gripper away from the end of ``put``."""
        ...

    def robot_base_locations(self, target: Pose, purpose: str, rng: random.Random) -> Iterator[Pose]:
        """Base poses (``base_footprint`` in ``map``) for ``purpose`` ``reach`` or ``see`` at ``target``.

        Lazily sampled from a costmap, best first, collision-free with the furniture.
        """
        ...

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        """Points to look at when searching for the type (at ``location`` or anywhere likely)."""
        ...

    def target_locations(self, object_type: str, location: str, rng: random.Random) -> Iterator[Pose]:
        """Stable object poses on ``location`` to deliver the type to, the scenario's own target first."""
        ...
