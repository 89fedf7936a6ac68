import contextlib
import itertools
import math
import random

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.failures import (
    GripperClosedCompletely,
    ManipulationPoseInCollision,
    PerceptionObjectNotFound,
    PlanFailure,
)
from foresight.geometry import Pose
from foresight.knowledge import WorldKnowledge
from foresight.process_modules import ProcessModules
from foresight_world.collision import robot_collisions
from foresight_world.kinematics import matrix_from_quaternion
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.motion import SPEEDS
from foresight_world.perception import NO_NOISE, Perception, PerceptionNoise, detect_objects
from foresight_world.projection import ProjectionEngine
from foresight_world.reality import MotionNoise, RealityEngine, SimClock
from foresight_world.world import World

# A grounding that works in the breakfast kitchen (found by projection): cereal, right arm, back grasp.
PICK_BASE = Pose.from_xy_yaw(1.05, 2.99, math.pi / 2)


def _state(world: World) -> tuple:
    return (
        world.base_pose(),
        tuple(sorted((k, round(v, 9)) for k, v in world.joint_positions().items())),
        tuple((n, world.object_pose(n)) for n in world.object_names()),
        tuple(sorted((a, h.name) for a, h in world.held.items())),
    )


def _pick(engine, knowledge: GeometricKnowledge, name: str, otype: str, arm: str, grasp: str, pose: Pose) -> None:
    engine.navigate(PICK_BASE)
    engine.set_gripper(arm, knowledge.gripper_opening(otype))
    reach = knowledge.reaching_trajectory(otype, arm, grasp, pose)
    engine.move_arm(arm, reach)
    engine.grip(arm, knowledge.grasping_force(otype))
    engine.move_arm(arm, knowledge.lifting_trajectory(otype, arm, grasp, reach))


def test_engines_and_knowledge_satisfy_the_protocols(world: World):
    assert isinstance(ProjectionEngine(world), ProcessModules)
    assert isinstance(RealityEngine(world, 0), ProcessModules)
    assert isinstance(GeometricKnowledge(world), WorldKnowledge)


def test_save_restore_leaves_world_identical(world: World):
    engine = ProjectionEngine(world)
    k = GeometricKnowledge(world)
    before = _state(world)
    with world.saved():
        _pick(engine, k, "cereal-1", "cereal", "right", "back", world.object_pose("cereal-1"))
        assert world.held["right"].name == "cereal-1"
        world.remove_object("milk-1")
        world.step(20)
        assert _state(world) != before
    assert _state(world) == before
    assert world.held == {}


def test_worlds_coexist(world: World):
    other = World("island_kitchen")
    try:
        other.set_base_pose(Pose.from_xy_yaw(3.0, 1.0, 0.0))
        assert world.base_pose().position[:2] == pytest.approx((2.2, 1.6))
        assert set(other.furniture) != set(world.furniture)
    finally:
        other.close()


def test_apply_belief_and_ground_truth_round_trip(world: World, empty_world: World):
    world.set_base_pose(Pose.from_xy_yaw(1.0, 2.9, 1.0))
    truth = world.ground_truth()
    assert set(truth.objects) == {"milk-1", "cup-1", "cereal-1", "bowl-1", "spoon-1"}
    empty_world.apply_belief(truth)
    assert empty_world.ground_truth().objects.keys() == truth.objects.keys()
    assert empty_world.base_pose().distance_to(truth.robot_pose) < 1e-6
    # Only what is believed is in a projection world.
    partial = BeliefState(truth.robot_pose, truth.joint_positions, {"cup-1": truth.objects["cup-1"]})
    empty_world.apply_belief(partial)
    assert empty_world.object_names() == ["cup-1"]


def test_projected_pick_and_place(world: World):
    engine = ProjectionEngine(world)
    k = GeometricKnowledge(world)
    _pick(engine, k, "cereal-1", "cereal", "right", "back", world.object_pose("cereal-1"))
    assert world.object_pose("cereal-1").position[2] > 1.1
    engine.park_arm("right")
    target = world.scenario.targets["cereal-1"].pose

    def place(base: Pose) -> None:
        engine.navigate(base)
        put = k.putting_trajectory("cereal", "right", "back", target)
        engine.move_arm("right", put)
        engine.set_gripper("right", 0.09)
        engine.move_arm("right", k.retracting_trajectory("cereal", "right", "back", put))

    chosen = None
    for base in itertools.islice(k.robot_base_locations(target, "reach", random.Random(0)), 20):
        with world.saved():
            try:
                place(base)
                chosen = base
            except PlanFailure:
                continue
        break
    assert chosen is not None
    place(chosen)
    assert world.object_pose("cereal-1").distance_to(target) < 0.02


def test_projection_detects_only_visible_believed_objects(world: World):
    engine = ProjectionEngine(world)
    engine.navigate(Pose.from_xy_yaw(1.2, 2.6, math.pi / 2))
    engine.look_at(Pose((1.0, 3.6, 0.9)))
    found = {d.name for d in engine.detect("cereal")}
    assert found == {"cereal-1"}
    engine.look_at(Pose((2.6, 2.6, 0.5)))  # away to the right
    with pytest.raises(PerceptionObjectNotFound):
        engine.detect("cereal")


def test_reality_clock_advances_by_motion_durations(world: World):
    clock = SimClock()
    engine = RealityEngine(world, 1, clock=clock)
    engine.move_torso(0.15 + 0.13)
    assert clock.now() == pytest.approx(0.13 / SPEEDS["torso"])
    t = clock.now()
    engine.set_gripper("left", 0.05)
    assert clock.now() - t == pytest.approx(SPEEDS["gripper"])
    t = clock.now()
    engine.navigate(Pose.from_xy_yaw(2.2, 2.6, math.pi / 2))  # 1 m straight ahead, no turn
    assert clock.now() - t == pytest.approx(1.0 / SPEEDS["base_linear"], abs=0.25)
    t = clock.now()
    engine.look_at(Pose((2.2, 3.6, 0.9)))
    pan_tilt = abs(world.joint_position("head_tilt_joint"))
    assert clock.now() - t == pytest.approx(pan_tilt / SPEEDS["head"], rel=0.05)
    t = clock.now()
    with contextlib.suppress(PerceptionObjectNotFound):
        engine.detect("cup")
    assert clock.now() - t == pytest.approx(SPEEDS["detect"])


def test_reality_runs_faster_than_real_time(world: World):
    import time

    engine = RealityEngine(world, 2)
    start = time.process_time()  # CPU time: a loaded machine stretches the wall clock, not the work
    engine.move_torso(0.3)
    assert engine.clock.now() > 10 and time.process_time() - start < 1.0


def test_grasp_on_badly_perceived_pose_closes_gripper_completely(world: World):
    engine = RealityEngine(world, 3, perception_noise=NO_NOISE)
    k = GeometricKnowledge(world)
    true = world.object_pose("cereal-1")
    perceived = true.translated(dx=0.1)  # 10 cm off sideways: beyond the fingers
    with pytest.raises(GripperClosedCompletely):
        _pick(engine, k, "cereal-1", "cereal", "right", "back", perceived)
    assert world.gripper_opening("right") == 0.0
    assert world.held == {}


def test_grasp_on_slightly_off_pose_still_holds(world: World):
    engine = RealityEngine(world, 4)
    k = GeometricKnowledge(world)
    perceived = world.object_pose("cereal-1").translated(dx=0.008, dy=-0.01)
    _pick(engine, k, "cereal-1", "cereal", "right", "back", perceived)
    assert world.held["right"].name == "cereal-1"


def test_reality_collides_along_the_path(world: World):
    engine = RealityEngine(world, 5)
    engine.navigate(PICK_BASE)
    # Straight through the counter to a pose below its top.
    with pytest.raises(ManipulationPoseInCollision):
        engine.move_arm("right", [Pose((1.0, 3.55, 0.7), (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))])


def test_unstable_release_topples_in_reality(world: World):
    engine = RealityEngine(world, 6)
    counter = world.scenario.furniture_named("counter")
    world.set_object_pose("cup-1", Pose((0.72, counter.position[1] - counter.size[1] / 2 - 0.02, counter.top + 0.05)))
    world.attach("left", "cup-1")  # as if put there by the left gripper
    engine.set_gripper("left", 0.09)  # released: physics settles
    assert world.object_pose("cup-1").position[2] < counter.top - 0.05


def test_perception_noise_grows_with_distance(world: World):
    world.set_base_pose(Pose.from_xy_yaw(1.05, 2.9, math.pi / 2))
    ProjectionEngine(world).look_at(world.object_pose("cereal-1"))
    rng = random.Random(0)
    noise = PerceptionNoise(flip_probability=0.0)
    errors = [
        detect_objects(world, "cereal", rng, noise)[0].pose.distance_to(world.object_pose("cereal-1"))
        for _ in range(200)
    ]
    near = sum(errors) / len(errors)
    world.set_base_pose(Pose.from_xy_yaw(1.05, 1.6, math.pi / 2))
    ProjectionEngine(world).look_at(world.object_pose("cereal-1"))
    errors = [
        detect_objects(world, "cereal", rng, noise)[0].pose.distance_to(world.object_pose("cereal-1"))
        for _ in range(200)
    ]
    assert sum(errors) / len(errors) > 1.3 * near
    flips = PerceptionNoise(flip_probability=1.0)
    d = detect_objects(world, "cereal", rng, flips)[0]
    assert d.pose.angle_to(world.object_pose("cereal-1")) > 2.5


def test_belief_objects_are_carried_in_projection(empty_world: World):
    cup = ObjectBelief("cup-1", "cup", Pose((0.72, 3.52, 0.95)))
    empty_world.apply_belief(BeliefState(Pose.from_xy_yaw(0.75, 3.0, math.pi / 2), {}, {"cup-1": cup}))
    assert empty_world.object_names() == ["cup-1"]


def _hand_touching_spoon(world: World, engine: RealityEngine, knowledge: GeometricKnowledge) -> list[Pose]:
    """The right hand closed at the cereal's grasp, its palm pressed into the spoon beside it.

    What a failed grasp can leave behind: the gripper closed on nothing, touching an object.
    Returns the reaching trajectory that brought the hand there.
    """
    engine.navigate(PICK_BASE)
    reach = knowledge.reaching_trajectory("cereal", "right", "back", world.object_pose("cereal-1"))
    engine.move_arm("right", reach)
    world.set_gripper_opening("right", 0.0)
    side = matrix_from_quaternion(world.tool_pose("right").orientation)[:, 1]  # the fingers close along y
    palm = world.link_pose("r_gripper_r_finger_link").position
    world.set_object_pose("spoon-1", Pose(tuple(palm + 0.06 * side), world.object_pose("spoon-1").orientation))
    assert [(h.a, h.b) for h in robot_collisions(world)][:1] == [("r_gripper_palm_link", "spoon-1")]
    return list(reach)


def test_an_arm_parks_while_the_other_hand_touches_an_object(world: World):
    # A hand left touching an object must not keep the other arm (or itself) from parking:
    # with the whole robot checked, every later navigation failed ("left arm parking collides").
    engine = RealityEngine(world, 0, perception_noise=NO_NOISE, motion_noise=MotionNoise(0.0, 0.0))
    _hand_touching_spoon(world, engine, GeometricKnowledge(world))
    engine.park_arm("left")
    engine.park_arm("right")
    assert robot_collisions(world) == []


def test_an_arm_backs_out_of_a_contact_but_not_deeper_into_it(world: World):
    engine = RealityEngine(world, 0, perception_noise=NO_NOISE, motion_noise=MotionNoise(0.0, 0.0))
    reach = _hand_touching_spoon(world, engine, GeometricKnowledge(world))
    tool = world.tool_pose("right")
    side = matrix_from_quaternion(tool.orientation)[:, 1]
    with pytest.raises(ManipulationPoseInCollision, match="spoon-1"):
        engine.move_arm("right", [tool.translated(*(0.03 * side))])
    # Back along the approach to the pre-grasp pose: allowed, the contact only gets shallower.
    engine.move_arm("right", reach[:1])
    assert robot_collisions(world) == []


def test_perception_sees_a_held_object_only_when_asked_and_enough_of_it_is_in_sight(world: World):
    # What start-up recovery asks: a look at the robot's own hand.
    engine = RealityEngine(world, 0, perception_noise=NO_NOISE, motion_noise=MotionNoise(0.0, 0.0))
    engine.navigate(Pose.from_xy_yaw(2.2, 1.6, 0.0))
    engine.move_arm("right", [world.base_pose().compose(Pose((0.5, -0.2, 1.0)))])
    world.set_object_pose("cup-1", world.tool_pose("right"))
    world.attach("right", "cup-1")
    engine.look_at(world.tool_pose("right"))
    perception = Perception(random.Random(0), NO_NOISE)
    assert "cup-1" not in {d.name for d in perception.detect(world, "")}
    (held,) = perception.detect_held(world, "", min_visible=0.5)
    assert held.name == "cup-1" and held.pose.distance_to(world.object_pose("cup-1")) < 1e-9
    assert perception.detect_held(world, "milk") == []
    assert perception.detect_held(world, "", min_visible=1.01) == []
