"""Motion helpers shared by the projection and reality engines: head goals, IK on a world, durations."""

from __future__ import annotations

import math

from foresight.failures import NeckGoalUnreachable
from foresight.geometry import Pose

from . import pr2
from .kinematics import IKSolution, Kinematics
from .world import World

__all__ = ["SPEEDS", "arm_seed", "head_goal", "joint_motion_duration", "solve_arm", "torso_moves"]

SPEEDS = {
    "base_linear": 0.5,
    "base_angular": 1.0,
    "arm": 1.0,
    "head": 2.0,
    "torso": 0.013,
    "gripper": 1.0,
    "detect": 1.0,
}
"""Simulated-clock speeds (m/s, rad/s) and fixed durations (s) of DESIGN §6."""


def head_goal(world: World, target: Pose) -> tuple[float, float]:
    """Pan and tilt that point the camera's x axis at ``target``; raises NeckGoalUnreachable."""
    torso = world.joint_position("torso_lift_joint")
    x, y, z = pr2.TORSO_OFFSET
    pan_origin = Pose((x + pr2.HEAD_PAN_OFFSET[0], y, pr2.BASE_LINK_Z + z + torso + pr2.HEAD_PAN_OFFSET[2]))
    local = world.base_pose().compose(pan_origin).inverse().compose(Pose(target.position)).position
    pan = math.atan2(local[1], local[0])
    r = math.hypot(local[0], local[1]) - pr2.HEAD_TILT_OFFSET[0]
    dz = local[2]
    rho = math.hypot(r, dz)
    cz = pr2.CAMERA_OFFSET[2]
    pan_lim, tilt_lim = pr2.JOINT_LIMITS["head_pan_joint"], pr2.JOINT_LIMITS["head_tilt_joint"]
    if rho <= cz + 0.05:
        raise NeckGoalUnreachable(f"target {target.position} is too close to the head")
    tilt = math.asin(cz / rho) - math.atan2(dz, r)
    if not (pan_lim.lower <= pan <= pan_lim.upper and tilt_lim.lower <= tilt <= tilt_lim.upper):
        raise NeckGoalUnreachable(f"pan {pan:.2f} / tilt {tilt:.2f} rad are beyond the neck's limits")
    return pan, tilt


def arm_seed(world: World, arm: str) -> list[float]:
    """Current arm joint positions."""
    return [world.joint_position(n) for n in pr2.ARM_JOINTS[arm]]


def solve_arm(
    world: World, kinematics: Kinematics, arm: str, target: Pose, seed: list[float] | None = None
) -> IKSolution | None:
    """IK for ``arm``'s tool frame at ``target`` from the world's current base and torso."""
    return kinematics.ik(
        arm, world.base_pose(), target, world.joint_position("torso_lift_joint"), seed or arm_seed(world, arm)
    )


def torso_moves(start: dict[str, float], goal: dict[str, float]) -> bool:
    """Whether a joint goal moves the torso (then the whole upper body moves, not only one arm)."""
    name = "torso_lift_joint"
    return name in goal and abs(goal[name] - start.get(name, goal[name])) > 1e-9


def joint_motion_duration(start: dict[str, float], goal: dict[str, float]) -> float:
    """Time for a synchronous joint move at the arm and torso speeds."""
    arm = max((abs(goal[n] - start[n]) for n in goal if n != "torso_lift_joint"), default=0.0)
    torso = abs(goal.get("torso_lift_joint", 0.0) - start.get("torso_lift_joint", 0.0))
    return max(arm / SPEEDS["arm"], torso / SPEEDS["torso"])
