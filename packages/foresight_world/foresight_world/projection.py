"""The projection engine: process modules that teleport through key poses (DESIGN §2).

Fast and without noise: every motion is checked at its goal only (IK, collisions,
visibility), objects resting on the belief state the world was synced with. It raises the
Table I failures of :mod:`foresight.failures` and satisfies ``ProcessModules``.

Reality is noisy, so an arm pose that IK reaches only from the exact base pose is not a pose
the real robot can count on: with a ``reach_margin`` (default :data:`REACH_MARGIN`) a waypoint
must also be reachable with the base that much farther away from it, else the move fails
with ManipulationPoseUnreachable, as it would in reality after a small navigation or
perception error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from foresight.failures import (
    GripperClosedCompletely,
    ManipulationPoseInCollision,
    ManipulationPoseUnreachable,
    NavigationPoseInCollision,
    NavigationPoseUnreachable,
    PerceptionObjectNotFound,
)
from foresight.geometry import Pose
from foresight.process_modules import Detection

from . import pr2
from .collision import arm_motion_collisions, grasped_candidate, robot_collisions
from .costmaps import footprint_free
from .grasping import object_width_along
from .kinematics import IKSolution, Kinematics, matrix_from_quaternion
from .motion import head_goal, solve_arm, torso_moves
from .stability import STABILITY_STEPS
from .visibility import is_visible
from .world import World

__all__ = ["REACH_MARGIN", "ProjectionEngine", "grip_object", "release_object"]

REACH_MARGIN = 0.015
"""Metres the base may be off (away from a waypoint) while the waypoint stays reachable.

One and a half standard deviations of reality's base error (σ 1 cm), about one of a close-range
re-perception of the object (σ ≈ 1.3 cm at 0.8 m)."""


def grip_object(world: World, arm: str) -> str:
    """Close ``arm``'s gripper on what is between the fingers; raises GripperClosedCompletely."""
    name = grasped_candidate(world, arm)
    if name is None:
        world.set_gripper_opening(arm, 0.0)
        raise GripperClosedCompletely(f"{arm} gripper closed on nothing")
    y_axis = matrix_from_quaternion(world.tool_pose(arm).orientation)[:, 1]
    width = object_width_along(world.object_pose(name), world.object_type(world.types[name]), y_axis)
    world.set_gripper_opening(arm, min(width, world.gripper_opening(arm)))
    world.attach(arm, name)
    return name


def release_object(world: World, arm: str, opening: float, settle_steps: int) -> str | None:
    """Open the gripper; a held object is released and physics settles it."""
    name = world.detach(arm)
    world.set_gripper_opening(arm, opening)
    if name is not None and settle_steps > 0:
        world.step(settle_steps)
    return name


def _navigation_checks(world: World, pose: Pose) -> None:
    free = footprint_free(
        world.scenario, np.array([pose.position[0]]), np.array([pose.position[1]]), np.array([pose.yaw]), 0.0
    )
    x, y = pose.position[0], pose.position[1]
    s = world.scenario
    if not (s.map_x[0] <= x <= s.map_x[1] and s.map_y[0] <= y <= s.map_y[1]):
        raise NavigationPoseUnreachable(f"({x:.2f}, {y:.2f}) is outside the map")
    previous = world.base_pose()
    world.set_base_pose(pose)
    hits = robot_collisions(world)
    if hits or not free[0]:
        world.set_base_pose(previous)
        what = ", ".join(f"{h.a}/{h.b}" for h in hits[:3]) or "footprint on furniture or the map's edge"
        raise NavigationPoseInCollision(f"base pose ({x:.2f}, {y:.2f}) collides: {what}")


class ProjectionEngine:
    """Teleporting process modules over a (belief-synced) :class:`World`."""

    def __init__(self, world: World, kinematics: Kinematics | None = None, reach_margin: float = REACH_MARGIN) -> None:
        self.world = world
        self.kinematics = kinematics or Kinematics()
        self.reach_margin = reach_margin

    def navigate(self, pose: Pose) -> Pose:
        """Teleport the base; raises NavigationPoseUnreachable / NavigationPoseInCollision."""
        _navigation_checks(self.world, Pose((*pose.position[:2], 0.0), pose.orientation))
        return self.world.base_pose()

    def move_torso(self, height: float) -> None:
        """Set the torso (clamped to its limits)."""
        lo, hi = pr2.TORSO_LIMITS
        self.world.set_joint_positions({"torso_lift_joint": min(max(height, lo), hi)})

    def look_at(self, target: Pose) -> None:
        """Point the head at ``target``; raises NeckGoalUnreachable."""
        pan, tilt = head_goal(self.world, target)
        self.world.set_joint_positions({"head_pan_joint": pan, "head_tilt_joint": tilt})

    def detect(self, object_type: str) -> list[Detection]:
        """The believed objects of the type (any type for ``""``) that the camera sees (no noise)."""
        w = self.world
        held = {h.name for h in w.held.values()}
        found = [
            Detection(n, w.types[n], w.object_pose(n))
            for n in w.object_names()
            if (not object_type or w.types[n] == object_type) and n not in held and is_visible(w, n)
        ]
        if not found:
            raise PerceptionObjectNotFound(f"no {object_type or 'object'} in view")
        return found

    def park_arm(self, arm: str) -> None:
        """Teleport the arm to its tucked configuration."""
        self.world.set_joint_positions(dict(zip(pr2.ARM_JOINTS[arm], pr2.PARK_CONFIGURATIONS[arm], strict=True)))

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Teleport through the waypoints; raises ManipulationPoseUnreachable / ManipulationPoseInCollision."""
        w = self.world
        for i, target in enumerate(waypoints):
            sol = solve_arm(w, self.kinematics, arm, target)
            if sol is None:
                raise ManipulationPoseUnreachable(f"no IK solution for the {arm} arm at waypoint {i}")
            if not self._reachable_with_margin(arm, target, sol):
                raise ManipulationPoseUnreachable(
                    f"{arm} arm reaches waypoint {i} only within {self.reach_margin:.3f} m of this base pose"
                )
            goal = sol.joint_positions()
            previous = {n: w.joint_position(n) for n in goal}
            w.set_joint_positions(goal)
            hits = arm_motion_collisions(w, arm, torso_moved=torso_moves(previous, goal))
            if hits:
                w.set_joint_positions(previous)
                what = ", ".join(f"{h.a}/{h.b}" for h in hits[:3])
                raise ManipulationPoseInCollision(f"{arm} arm at waypoint {i} collides: {what}")

    def _reachable_with_margin(self, arm: str, target: Pose, sol: IKSolution) -> bool:
        """Whether IK still reaches ``target`` with the base ``reach_margin`` farther away from it."""
        if self.reach_margin <= 0.0:
            return True
        base = self.world.base_pose()
        dx, dy = target.position[0] - base.position[0], target.position[1] - base.position[1]
        norm = math.hypot(dx, dy)
        if norm < 1e-6:
            return True
        away = base.translated(-self.reach_margin * dx / norm, -self.reach_margin * dy / norm)
        return self.kinematics.ik(arm, away, target, sol.torso, sol.joints, resample_torso=False) is not None

    def set_gripper(self, arm: str, opening: float) -> None:
        """Open to ``opening``; a held object is released (a few physics steps let it settle)."""
        release_object(self.world, arm, opening, STABILITY_STEPS * 4)

    def grip(self, arm: str, effort: float) -> None:
        """Hold what is between the fingers; raises GripperClosedCompletely."""
        del effort
        grip_object(self.world, arm)
