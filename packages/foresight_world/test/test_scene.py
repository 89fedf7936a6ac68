"""Scenes (issue 15): the URDF's forward kinematics, the URDF joint names, reality/belief/ghost shapes, key frames."""

from __future__ import annotations

import math
import random

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.belief_sampling import diagonal_covariance
from foresight.designators import a_location, an_action, an_object
from foresight.geometry import Pose
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight_world import pr2
from foresight_world.key_frames import capture_frame
from foresight_world.robot_model import load_robot_model
from foresight_world.scene import (
    FAILURE_COLOR,
    GHOST_ALPHA,
    SUCCESS_COLOR,
    belief_scene,
    final_frame,
    ghost_scene,
    reality_scene,
    uncertainty_shape,
)
from foresight_world.worker import ProjectionWorker
from foresight_world.world import World


def _cereal_job(seed: int) -> ProjectionJob:
    """Fetch and deliver the breakfast cereal, believed where it stands."""
    truth = World("breakfast")
    pose = truth.object_pose("cereal-1")
    belief = BeliefState(robot_pose=truth.base_pose(), objects={"cereal-1": ObjectBelief("cereal-1", "cereal", pose)})
    truth.close()
    found = an_object(type="cereal", name="cereal-1", location=pose)
    action = an_action(type="transporting", object=an_object(type="cereal"), target=a_location(on="table"))
    segment = Segment("fetch-and-deliver", {"object": found.to_data(), "action": action.to_data()})
    return ProjectionJob(0, "projection/test/0", seed, belief, segment, "transporting", action)


def _random_joints(rng: random.Random) -> dict[str, float]:
    joints = {}
    for name, limit in pr2.JOINT_LIMITS.items():
        joints[name] = rng.uniform(limit.lower, limit.upper)
    for arm in ("left", "right"):
        joints[pr2.gripper_joint(arm)] = rng.uniform(0.0, pr2.GRIPPER_MAX_OPENING)
    return joints


def _close(a: Pose, b: Pose, tol: float = 1e-5) -> bool:
    """Positions within 0.01 mm, quaternions (up to sign) within 1e-5 (pybullet computes in float32)."""
    dot = sum(x * y for x, y in zip(a.orientation, b.orientation, strict=True))
    sign = 1.0 if dot >= 0 else -1.0
    same = all(abs(x - sign * y) < tol for x, y in zip(a.orientation, b.orientation, strict=True))
    return a.distance_to(b) < tol and same


def test_urdf_forward_kinematics_equals_pybullets_for_every_link(world: World) -> None:
    model = load_robot_model()
    rng = random.Random(7)
    for k in range(6):  # the first base turned by 180° (quaternions near w = 0)
        base = Pose.from_xy_yaw(rng.uniform(-1, 3), rng.uniform(-1, 3), math.pi if k == 0 else rng.uniform(-3, 3))
        joints = _random_joints(rng)
        world.set_base_pose(base)
        world.set_joint_positions(joints)
        poses = model.link_poses(base, pr2.urdf_joint_positions(joints))
        assert set(poses) == set(world.link_index)
        for link, pose in poses.items():
            assert _close(pose, world.link_pose(link)), link
        for box, pose in model.box_poses(base, pr2.urdf_joint_positions(joints)):
            assert _close(pose, world.link_pose(box.link).compose(Pose(box.origin))), box.link


def test_urdf_joint_names_are_the_urdf_movable_joints(world: World) -> None:
    """What /pr2/joint_states carries: exactly the URDF's non-fixed joints, the gaps as fingers."""
    model = load_robot_model()
    joints = world.joint_positions()
    urdf = pr2.urdf_joint_positions(joints)
    assert set(urdf) == set(model.movable_joints)
    assert urdf["l_gripper_l_finger_joint"] == pytest.approx(joints["l_gripper_joint"] / 2.0)
    assert pr2.model_joint_positions(urdf) == pytest.approx(joints)
    assert "l_gripper_joint" not in urdf


def test_reality_scene_shows_the_true_robot_furniture_and_objects(world: World) -> None:
    world.set_joint_positions({"r_shoulder_pan_joint": -0.5, "torso_lift_joint": 0.2})
    truth = world.ground_truth()
    shapes = reality_scene(world.scenario, truth, world.furniture_poses())
    robot = [s for s in shapes if s.ns == "robot"]
    model = load_robot_model()
    assert len(robot) == len(model.boxes)
    for shape, box in zip(robot, model.boxes, strict=True):
        link = world.link_pose(box.link)
        assert _close(shape.pose, link.compose(Pose(box.origin)))
        assert shape.scale == box.size
    objects = {s.id: s for s in shapes if s.ns == "objects"}
    assert len(objects) == len(truth.objects)
    for shape, obj in zip(objects.values(), truth.objects.values(), strict=True):
        assert _close(shape.pose, obj.pose)
    furniture = [s for s in shapes if s.ns == "furniture"]
    assert [s.pose.position for s in furniture] == [p.position for p in world.furniture_poses().values()]
    assert not any(s.ns.startswith("run-") for s in shapes)


def test_belief_scene_draws_the_covariance_as_an_ellipsoid(world: World) -> None:
    pose = Pose((1.0, 2.0, 0.9))
    cov = diagonal_covariance(x=0.02, y=0.01, z=0.005)
    belief = BeliefState(world.base_pose(), world.joint_positions(), {"cup-1": ObjectBelief("cup-1", "cup", pose, cov)})
    shapes = belief_scene(world.scenario, belief)
    (ellipsoid,) = [s for s in shapes if s.ns == "uncertainty"]
    assert ellipsoid.kind == "sphere" and ellipsoid.pose.position == pose.position
    assert sorted(ellipsoid.scale) == pytest.approx([0.02, 0.04, 0.08])  # 2 σ semi-axes: 4 σ extents
    assert [s.pose for s in shapes if s.ns == "objects"] == [pose]
    assert uncertainty_shape(pose, (), "u", 0) is None


def test_a_rotated_covariance_turns_the_ellipsoid() -> None:
    c, s = math.cos(0.5), math.sin(0.5)
    sx, sy = 0.04**2, 0.01**2
    cov = [0.0] * 36
    cov[0], cov[1], cov[6], cov[7] = (
        c * c * sx + s * s * sy,
        c * s * (sx - sy),
        c * s * (sx - sy),
        s * s * sx + c * c * sy,
    )
    cov[14] = 0.001**2
    shape = uncertainty_shape(Pose(), tuple(cov), "u", 0)
    assert shape is not None
    longest = max(range(3), key=lambda i: shape.scale[i])
    axis = [0.0, 0.0, 0.0]
    axis[longest] = 1.0
    from foresight.geometry import rotate_vector

    direction = rotate_vector(shape.pose.orientation, (axis[0], axis[1], axis[2]))
    assert abs(direction[0] * c + direction[1] * s) == pytest.approx(1.0, abs=1e-6)
    assert shape.scale[longest] == pytest.approx(4 * 0.04)


def test_key_frames_of_a_projected_run_and_its_ghosts() -> None:
    plain, framed = ProjectionWorker("breakfast"), ProjectionWorker("breakfast", key_frames=True)
    try:
        job = _cereal_job(seed=3)
        a, b = plain.project(job), framed.project(job)
        tree_a, failure_a, tree_b, failure_b = a.tree, a.failure, b.tree, b.failure
        # Recording key frames changes nothing about the run.
        assert failure_a is None and failure_b is None
        assert [(n.path, str(n.status)) for n in tree_a] == [(n.path, str(n.status)) for n in tree_b]
        labels = [f.label for f in framed.frames]
        assert labels[-1] == "end" and {"navigate", "grip", "release"} <= set(labels)
        start = job.belief.objects["cereal-1"].pose
        gripped = {o.name: o.pose for o in framed.frames[labels.index("grip")].objects}
        placed = {o.name: o.pose for o in framed.frames[labels.index("release")].objects}
        assert gripped["cereal-1"].distance_to(start) < 0.01  # taken where it stood
        assert placed["cereal-1"].distance_to(start) > 0.5  # put down on the table
        final = capture_frame(framed.world)
        assert final.robot_pose == framed.frames[-1].robot_pose
        ghosts = ghost_scene(framed.frames, framed.world.scenario.object_types, "run-0", success=True, label="run 0")
        namespaces = list(dict.fromkeys(s.ns for s in ghosts))
        assert namespaces == [f"run-0/{j}-{label}" for j, label in enumerate(labels)] + ["run-0/label"]
        for ns in namespaces:
            assert [s.id for s in ghosts if s.ns == ns] == list(range(sum(s.ns == ns for s in ghosts)))
        boxes = [s for s in ghosts if s.kind == "box" and s.scale in {b.size for b in load_robot_model().boxes}]
        assert all(s.color[:3] == SUCCESS_COLOR[:3] and s.color[3] == GHOST_ALPHA for s in boxes)
        assert ghosts[-1].kind == "text" and ghosts[-1].text == "run 0"
        end = final_frame(ghosts)
        assert {s.ns for s in end} == {namespaces[-2]} and namespaces[-2].endswith("-end")
        assert len(end) == len(load_robot_model().boxes) + len(framed.frames[-1].objects)
        failed = ghost_scene(framed.frames[:1], framed.world.scenario.object_types, "run-1", success=False, label="x")
        assert failed[0].color[:3] == FAILURE_COLOR[:3]
    finally:
        plain.close()
        framed.close()
