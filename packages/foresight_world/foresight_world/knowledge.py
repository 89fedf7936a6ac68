"""``GeometricKnowledge``: the ``WorldKnowledge`` of the rules, from a world's semantic map and geometry."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator, Sequence

import pybullet as p
from foresight.belief import BeliefState
from foresight.geometry import Pose
from foresight.rules import BeliefSource

from .costmaps import base_locations
from .grasping import grasp_pose, lift_poses, pregrasp_pose, put_poses, retract_poses
from .object_types import ObjectType
from .stability import is_stable
from .world import World

__all__ = ["SEARCH_SPACING", "GeometricKnowledge"]

SEARCH_SPACING = 0.4
_CLEARANCE = 0.02


class GeometricKnowledge:
    """Semantic map (the scenario's furniture and locations), its object types' grasps and geometric reasoning.

    Args:
        world: the world whose geometry answers the questions (the executive's belief world
            or a projection world); it is left unchanged.
        target_samples: how many random placements ``target_locations`` tries after the
            scenario's own target.
        belief: a belief the world follows (the executive's): before each placement check the
            world is made to show the belief's current state, so a target never overlaps an
            object that was perceived or placed. None for a world kept up to date otherwise
            (a projection worker resets its world to each job's belief).
    """

    def __init__(self, world: World, target_samples: int = 30, belief: BeliefSource | None = None) -> None:
        self.world = world
        self.target_samples = target_samples
        self._belief = belief
        self._shown: BeliefState | None = None

    def follow_belief(self) -> None:
        """Make the world show the followed belief if it changed since last time (no-op without one)."""
        if self._belief is None:
            return
        state = self._belief.state
        if state is not self._shown:
            self.world.apply_belief(state)
            self._shown = state

    def _type(self, object_type: str) -> ObjectType:
        try:
            return self.world.object_type(object_type)
        except KeyError:
            raise KeyError(f"no object type {object_type!r} in scenario {self.world.scenario.name!r}") from None

    def object_types(self) -> Sequence[str]:
        """The scenario's object types (each has its grasps)."""
        return list(self.world.scenario.object_types)

    def location_names(self) -> Sequence[str]:
        """The scenario's named locations."""
        return list(self.world.scenario.locations)

    def grasps(self, object_type: str) -> Sequence[str]:
        """The type's grasps, in order (CRAM's for the built-in types)."""
        return self._type(object_type).grasp_names

    def gripper_opening(self, object_type: str) -> float:
        """Opening before grasping (m)."""
        return self._type(object_type).opening

    def grasping_force(self, object_type: str) -> float:
        """Effort when gripping (N)."""
        return self._type(object_type).effort

    def reaching_trajectory(self, object_type: str, arm: str, grasp: str, object_pose: Pose) -> list[Pose]:
        """Pregrasp, grasp."""
        del arm
        otype = self._type(object_type)
        g = grasp_pose(object_pose, otype, grasp)
        return [pregrasp_pose(g, otype.grasp(grasp)), g]

    def lifting_trajectory(self, object_type: str, arm: str, grasp: str, reach: Sequence[Pose]) -> list[Pose]:
        """Straight up from the grasp pose."""
        del object_type, arm, grasp
        return lift_poses(reach[-1])

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        """Pre-put above the target, put."""
        del arm
        return put_poses(target_pose, self.world.object_type(object_type), grasp)

    def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put: Sequence[Pose]) -> list[Pose]:
        """Back off from the put pose."""
        del arm
        return retract_poses(put[-1], self._type(object_type).grasp(grasp))

    def robot_base_locations(self, target: Pose, purpose: str, rng: random.Random) -> Iterator[Pose]:
        """Costmap samples for ``reach`` or ``see``, collision-free with the furniture."""
        w = self.world
        ignore = {w.robot, *w.bodies.values()}
        return base_locations(w.scenario, target, purpose, rng, client=w.client, ignore=ignore)

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        """Points on the location's surface (all locations if ``None``), centre first, then outwards."""
        del object_type
        s = self.world.scenario
        names = [location] if location is not None else list(s.locations)
        for name in names:
            loc = s.locations[name]
            cx, cy = (loc.x[0] + loc.x[1]) / 2.0, (loc.y[0] + loc.y[1]) / 2.0
            nx = max(1, round((loc.x[1] - loc.x[0]) / SEARCH_SPACING))
            ny = max(1, round((loc.y[1] - loc.y[0]) / SEARCH_SPACING))
            points = [
                (loc.x[0] + (i + 0.5) * (loc.x[1] - loc.x[0]) / nx, loc.y[0] + (j + 0.5) * (loc.y[1] - loc.y[0]) / ny)
                for i in range(nx)
                for j in range(ny)
            ]
            points.sort(key=lambda q: math.hypot(q[0] - cx, q[1] - cy))
            for x, y in points:
                yield Pose((x, y, loc.z + 0.05))

    def placement_ok(self, object_type: str, pose: Pose) -> bool:
        """Whether an object of the type at ``pose`` is free of other objects and stable."""
        self.follow_belief()
        w = self.world
        probe = w.probe(object_type)
        with w.saved():
            body = w.add_object(probe, object_type, pose)
            for name in w.object_names():
                if name == probe or name in {h.name for h in w.held.values()}:
                    continue
                if p.getClosestPoints(body, w.bodies[name], _CLEARANCE, physicsClientId=w.client):
                    return False
            return is_stable(w, probe)

    def target_locations(self, object_type: str, location: str, rng: random.Random) -> Iterator[Pose]:
        """The scenario's target for the type on ``location`` first (if free), then random stable free poses there."""
        s = self.world.scenario
        if location not in s.locations:
            raise KeyError(f"unknown location {location!r}")
        for target in s.targets.values():
            if (
                target.type == object_type
                and target.location == location
                and self.placement_ok(object_type, target.pose)
            ):
                yield target.pose
        loc = s.locations[location]
        otype = self.world.object_type(object_type)
        margin = max(otype.half_extents[0], otype.half_extents[1])
        z = loc.z + otype.height / 2.0
        for _ in range(self.target_samples):
            x = (
                rng.uniform(loc.x[0] + margin, loc.x[1] - margin)
                if loc.x[1] - loc.x[0] > 2 * margin
                else sum(loc.x) / 2
            )
            y = (
                rng.uniform(loc.y[0] + margin, loc.y[1] - margin)
                if loc.y[1] - loc.y[0] > 2 * margin
                else sum(loc.y) / 2
            )
            pose = Pose.from_xy_yaw(x, y, rng.uniform(-math.pi, math.pi), z)
            if self.placement_ok(object_type, pose):
                yield pose
