import math
import random

import numpy as np
import pytest
from foresight.failures import NavigationPoseInCollision
from foresight.geometry import Pose
from foresight_world.collision import base_collisions, robot_collisions
from foresight_world.costmaps import base_locations, footprint_free
from foresight_world.grasping import grasp_pose, pregrasp_pose
from foresight_world.motion import head_goal
from foresight_world.projection import ProjectionEngine
from foresight_world.stability import is_stable
from foresight_world.visibility import is_visible, visible_fraction
from foresight_world.world import World


def test_base_inside_counter_is_in_collision(world: World):
    world.set_base_pose(Pose.from_xy_yaw(0.9, 3.5, 0.0))
    assert any(c.b == "counter" for c in base_collisions(world))
    engine = ProjectionEngine(world)
    world.set_base_pose(Pose.from_xy_yaw(2.2, 1.6, 0.0))
    with pytest.raises(NavigationPoseInCollision):
        engine.navigate(Pose.from_xy_yaw(0.9, 3.5, 0.0))
    assert world.base_pose().position[:2] == pytest.approx((2.2, 1.6))


def test_free_base_pose_is_not_in_collision(world: World):
    world.set_base_pose(Pose.from_xy_yaw(2.2, 1.6, 0.3))
    assert robot_collisions(world) == []
    ProjectionEngine(world).navigate(Pose.from_xy_yaw(1.0, 2.9, math.pi / 2))


def test_footprint_check_matches_furniture():
    from foresight_world.scenario import load_scenario

    s = load_scenario("breakfast")
    free = footprint_free(s, np.array([0.9, 0.9, 2.2]), np.array([3.5, 2.9, 1.6]), np.array([0.0, 1.57, 0.0]))
    assert free.tolist() == [False, True, True]


def test_arm_collides_with_furniture(world: World):
    world.set_base_pose(Pose.from_xy_yaw(0.9, 2.95, math.pi / 2))
    world.set_joint_positions({"r_shoulder_pan_joint": 0.0, "r_shoulder_lift_joint": 0.9, "r_elbow_flex_joint": 0.0})
    hits = robot_collisions(world)
    assert any(h.b == "counter" and h.a.startswith("r_") for h in hits)


def test_cup_half_over_edge_is_unstable(world: World):
    counter = world.scenario.furniture_named("counter")
    edge_y = counter.position[1] - counter.size[1] / 2.0
    z = counter.top + 0.05
    assert is_stable(world, "cup-1", Pose((0.72, edge_y + 0.1, z)))
    assert not is_stable(world, "cup-1", Pose((0.72, edge_y, z)))
    assert not is_stable(world, "cup-1", Pose((0.72, edge_y - 0.03, z)))
    assert world.object_pose("cup-1").position[:2] == pytest.approx((0.72, 3.52))  # world unchanged


def test_box_behind_another_box_is_not_visible(world: World):
    engine = ProjectionEngine(world)
    engine.navigate(Pose.from_xy_yaw(1.0, 2.6, math.pi / 2))
    milk = world.object_pose("milk-1")
    world.set_object_pose("milk-1", Pose((1.0, 3.75, milk.position[2])))
    world.set_object_pose("cereal-1", Pose((2.0, 3.75, world.object_pose("cereal-1").position[2])))
    engine.look_at(world.object_pose("milk-1"))
    assert is_visible(world, "milk-1")
    # Put the cereal box between the camera and the milk.
    cam = world.camera_pose().position
    target = world.object_pose("milk-1").position
    mid = [cam[i] + 0.6 * (target[i] - cam[i]) for i in range(2)]
    world.set_object_pose("cereal-1", Pose((mid[0], 3.55, 1.035)))
    assert visible_fraction(world, "milk-1") < 0.9
    assert not is_visible(world, "milk-1")


def test_object_outside_field_of_view_is_not_visible(world: World):
    engine = ProjectionEngine(world)
    engine.navigate(Pose.from_xy_yaw(1.0, 2.6, -math.pi / 2))  # facing away from the counter
    engine.look_at(Pose((1.0, 1.0, 0.8)))
    assert visible_fraction(world, "cereal-1") == 0.0


def test_head_goal_limits(world: World):
    world.set_base_pose(Pose.from_xy_yaw(1.0, 2.6, 0.0))
    pan, tilt = head_goal(world, Pose((1.0, 3.6, 0.9)))
    assert (
        pan == pytest.approx(math.atan2(1.0, 0.05 + 0.017), abs=0.01) and tilt > 0
    )  # pan axis is behind the base centre


def test_grasp_poses():
    from foresight_world.object_types import builtin_object_types

    cup, spoon = builtin_object_types()["cup"], builtin_object_types()["spoon"]
    obj = Pose.from_xy_yaw(1.0, 1.0, 0.0, 1.0)
    back = grasp_pose(obj, cup, "back")
    pre = pregrasp_pose(back, cup.grasp("back"))
    assert pre.position[0] == pytest.approx(back.position[0] - 0.15)  # backed off along -x
    top = grasp_pose(obj, spoon, "top")
    assert pregrasp_pose(top, spoon.grasp("top")).position[2] == pytest.approx(top.position[2] + 0.15)
    with pytest.raises(ValueError, match="unknown grasp 'top' for cup"):
        grasp_pose(obj, cup, "top")


def test_base_locations_are_lazy_free_and_face_target(world: World):
    target = world.object_pose("cereal-1")
    poses = []
    for pose in base_locations(world.scenario, target, "reach", random.Random(1)):
        poses.append(pose)
        if len(poses) == 20:
            break
    assert len(poses) == 20
    for pose in poses:
        world.set_base_pose(pose)
        assert base_collisions(world) == []
        d = math.hypot(target.position[0] - pose.position[0], target.position[1] - pose.position[1])
        assert 0.2 <= d <= 1.0
        facing = math.atan2(target.position[1] - pose.position[1], target.position[0] - pose.position[0])
        assert abs(math.remainder(facing - pose.yaw, 2 * math.pi)) < 1e-6
    again = list(zip(range(20), base_locations(world.scenario, target, "reach", random.Random(1)), strict=False))
    assert [p for _, p in again] == poses  # reproducible for the same rng


def _overlaps(pose: Pose, radius: float, others: list[Pose], other_radius: float) -> bool:
    return any(math.dist(pose.position[:2], o.position[:2]) < radius + other_radius for o in others)


def test_targets_follow_the_belief_and_never_overlap_placed_objects():
    """The executive's knowledge world shows what it believes: no target lands on a placed object."""
    from foresight.belief import BeliefState, ObjectBelief
    from foresight.context import BeliefHolder
    from foresight_world.knowledge import GeometricKnowledge

    blind_world, world = World("breakfast", objects=False), World("breakfast", objects=False)
    try:
        table = world.scenario.locations["table"]
        z = table.z + world.object_type("bowl").height / 2.0
        # Bowls placed all over the table band, the cup's own target among them.
        cup_target = world.scenario.targets["cup-1"].pose
        placed = [Pose.from_xy_yaw(cup_target.position[0], cup_target.position[1], 0.0, z)]
        placed += [Pose.from_xy_yaw(x, y, 0.0, z) for x in (0.4, 0.6) for y in (1.15, 1.45, 1.85, 2.05)]
        belief = BeliefHolder()
        belief.set(
            BeliefState(objects={f"bowl-{i}": ObjectBelief(f"bowl-{i}", "bowl", p) for i, p in enumerate(placed)})
        )
        following = GeometricKnowledge(world, belief=belief)
        blind = GeometricKnowledge(blind_world)  # the executive's knowledge before it followed its belief
        # Bowl radius 0.075 m plus the cup's 0.04 m: closer centres mean the two objects intersect.
        targets = list(following.target_locations("cup", "table", random.Random(4)))
        assert targets and not any(_overlaps(t, 0.04, placed, 0.075) for t in targets)
        assert cup_target not in targets
        blind_targets = list(blind.target_locations("cup", "table", random.Random(4)))
        assert any(_overlaps(t, 0.04, placed, 0.075) for t in blind_targets)
        # A belief that changes is followed: without the bowls the cup's own target is free again.
        belief.set(BeliefState())
        assert next(following.target_locations("cup", "table", random.Random(4))) == cup_target
    finally:
        world.close()
        blind_world.close()
