import math
import random

import numpy as np
import pybullet as p
import pytest
from foresight.failures import ManipulationPoseUnreachable
from foresight.geometry import Pose
from foresight_world import pr2
from foresight_world.kinematics import Kinematics
from foresight_world.projection import ProjectionEngine
from foresight_world.world import World


def test_shipped_urdf_is_generated_one():
    assert pr2.URDF_PATH.read_text() == pr2.generate_urdf()


def test_urdf_joint_limits_match_design(world: World):
    for name, lim in pr2.JOINT_LIMITS.items():
        info = p.getJointInfo(world.robot, world.joint_index[name], physicsClientId=world.client)
        if lim.continuous:
            assert info[2] == p.JOINT_REVOLUTE and info[8] == 0.0 and info[9] == -1.0, name
        else:
            assert (info[8], info[9]) == pytest.approx((lim.lower, lim.upper)), name
    assert {"r_gripper_tool_frame", "l_gripper_tool_frame", "base_footprint", "base_link"} <= set(world.link_index)


@pytest.mark.parametrize(
    ("arm", "joints", "torso", "expected"),
    [
        # Arm stretched forward: shoulder at (-0.05, ∓0.188, 0.051 + 0.7397 + torso), links 0.1 + 0.4 + 0.321 + 0.18.
        ("right", (0, 0, 0, 0, 0, 0, 0), 0.1, (-0.05 + 1.001, -0.188, 0.051 + 0.7397 + 0.1)),
        ("left", (0, 0, 0, 0, 0, 0, 0), 0.3, (-0.05 + 1.001, 0.188, 0.051 + 0.7397 + 0.3)),
        # Shoulder pan 90°: the arm points sideways.
        ("left", (math.pi / 2, 0, 0, 0, 0, 0, 0), 0.0115, (-0.05, 0.188 + 1.001, 0.051 + 0.7397 + 0.0115)),
        # Elbow flexed -90° about y: the forearm points up.
        ("right", (0, 0, 0, -math.pi / 2, 0, 0, 0), 0.2, (-0.05 + 0.5, -0.188, 0.051 + 0.7397 + 0.2 + 0.501)),
    ],
)
def test_fk_reference_values(world: World, arm, joints, torso, expected):
    k = Kinematics()
    assert k.fk(arm, Pose(), torso, joints).position == pytest.approx(expected, abs=1e-6)
    world.set_base_pose(Pose())
    world.set_joint_positions({"torso_lift_joint": torso, **dict(zip(pr2.ARM_JOINTS[arm], joints, strict=True))})
    assert world.tool_pose(arm).position == pytest.approx(expected, abs=1e-5)


def test_fk_agrees_with_pybullet_for_random_configurations(world: World):
    k = Kinematics()
    rng = np.random.default_rng(3)
    base = Pose.from_xy_yaw(1.0, 2.0, 0.7)
    world.set_base_pose(base)
    for arm in ("left", "right"):
        solver = k.arms[arm]
        for _ in range(5):
            q = rng.uniform(solver.lower, solver.upper)
            h = float(rng.uniform(*pr2.TORSO_LIMITS))
            world.set_joint_positions({"torso_lift_joint": h, **dict(zip(pr2.ARM_JOINTS[arm], q, strict=True))})
            ours, theirs = k.fk(arm, base, h, q), world.tool_pose(arm)
            assert ours.distance_to(theirs) < 1e-4 and ours.angle_to(theirs) < 1e-3


def test_ik_solves_reachable_counter_pose_within_limits(world: World):
    k = Kinematics()
    base = Pose.from_xy_yaw(0.75, 3.0, math.pi / 2)
    target = Pose((0.72, 3.52, 0.95), (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))  # approach along +y
    sol = k.ik("right", base, target, 0.15, pr2.PARK_CONFIGURATIONS["right"])
    assert sol is not None
    reached = k.fk("right", base, sol.torso, sol.joints)
    assert reached.distance_to(target) < 0.01 and reached.angle_to(target) < math.radians(5)
    for name, value in zip(pr2.ARM_JOINTS["right"], sol.joints, strict=True):
        lim = pr2.JOINT_LIMITS[name]
        assert lim.continuous or lim.lower - 1e-9 <= value <= lim.upper + 1e-9
    assert pr2.TORSO_LIMITS[0] <= sol.torso <= pr2.TORSO_LIMITS[1]


def test_ik_resamples_torso_when_current_height_fails():
    k = Kinematics()
    base = Pose.from_xy_yaw(0.0, 0.0, 0.0)
    high = k.fk("left", base, 0.32, (0.0, -0.3, 0.0, -0.5, 0.0, -0.5, 0.0))
    assert k.ik("left", base, high, 0.0115, [0.0] * 7, resample_torso=False) is None
    sol = k.ik("left", base, high, 0.0115, [0.0] * 7)
    assert sol is not None and sol.torso > 0.2


def test_ik_reports_unreachable_poses(world: World):
    k = Kinematics()
    base = Pose.from_xy_yaw(0.75, 3.0, math.pi / 2)
    behind_wall = Pose((0.75, 4.5, 0.95))
    assert k.ik("left", base, behind_wall, 0.2, [0.0] * 7) is None
    engine = ProjectionEngine(world)
    world.set_base_pose(base)
    with pytest.raises(ManipulationPoseUnreachable):
        engine.move_arm("left", [behind_wall])


def test_ik_success_rate_on_random_reachable_poses():
    k = Kinematics()
    rng = random.Random(0)
    solver = k.arms["right"]
    ok = 0
    for _ in range(40):
        q = [rng.uniform(lo, hi) for lo, hi in zip(solver.lower, solver.upper, strict=True)]
        target = k.fk("right", Pose(), 0.2, q)
        ok += k.ik("right", Pose(), target, 0.2, pr2.PARK_CONFIGURATIONS["right"], resample_torso=False) is not None
    assert ok >= 36
