"""The reality model: each mismatch source acts, ``ideal`` turns each off, the seed decides every draw."""

import math
import random
from collections.abc import Iterator
from dataclasses import replace

import pybullet as p
import pytest
from foresight.failures import NavigationPoseInCollision
from foresight.geometry import Pose
from foresight_world import pr2
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.mismatch import (
    NO_MISMATCH,
    Mismatch,
    displace_furniture,
    planar_error,
    stream,
    through_estimate,
)
from foresight_world.motion import solve_arm
from foresight_world.perception import NO_NOISE, Perception, PerceptionNoise, detect_objects
from foresight_world.projection import ProjectionEngine, _navigation_checks
from foresight_world.reality import MotionNoise, RealityEngine, build_reality, build_world, reality_model
from foresight_world.scenario import load_scenario
from foresight_world.world import World

PICK_BASE = Pose.from_xy_yaw(1.05, 2.99, math.pi / 2)  # reaches the breakfast cereal (test_engines)
FREE = Pose.from_xy_yaw(1.35, 3.49, math.pi / 2, 1.1)  # from PICK_BASE: above the counter, no joint near a limit
SCENARIO = load_scenario("breakfast")


@pytest.fixture
def worlds() -> Iterator[list[World]]:
    """Worlds a test builds; all closed at the end."""
    made: list[World] = []
    yield made
    for w in made:
        w.close()


def _engine(worlds: list[World], seed: int, mode: str = "mismatch", **changes: float) -> RealityEngine:
    """An engine of ``mode`` over its true world; ``changes`` replace Mismatch fields."""
    model = reality_model(mode)
    if changes:
        model = replace(model, mismatch=replace(model.mismatch, **changes))
    world = build_world(SCENARIO, seed, model)
    worlds.append(world)
    engine = RealityEngine(world, seed)
    engine.restart(world, seed, model)
    return engine


def _same(a: Pose, b: Pose, tol: float = 1e-9) -> bool:
    return a.distance_to(b) <= tol and a.angle_to(b) <= max(tol, 1e-7)


def test_reality_modes():
    ideal, noise, mismatch = (reality_model(m) for m in ("ideal", "noise", "mismatch"))
    assert ideal.perception == NO_NOISE and ideal.mismatch == NO_MISMATCH
    assert ideal.motion.base_xy_sigma == ideal.motion.base_yaw_sigma == 0.0
    assert noise.perception == PerceptionNoise() and noise.motion == MotionNoise() and noise.mismatch == NO_MISMATCH
    m = mismatch.mismatch
    assert (m.furniture_xy_sigma, m.localization_xy_sigma, m.joint_sigma) == (0.015, 0.01, 0.003)
    assert m.furniture_yaw_sigma == m.localization_yaw_sigma == pytest.approx(math.radians(0.5))
    assert (m.flip_viewpoint_distance, m.flip_viewpoint_angle) == (0.10, pytest.approx(math.radians(10)))
    with pytest.raises(ValueError, match="unknown reality"):
        reality_model("perfect")


# --- map error -------------------------------------------------------------------------------


def test_map_error_moves_every_piece_by_its_drawn_offset(worlds: list[World]):
    world = build_world(SCENARIO, 4, reality_model("mismatch"))
    fresh = World(SCENARIO)
    worlds += [world, fresh]
    offsets = displace_furniture(fresh, Mismatch(), stream(4, "map"))  # the same seed draws the same
    assert set(offsets) == {f.name for f in SCENARIO.furniture}
    moved = 0
    for f in SCENARIO.furniture:
        dx, dy, dyaw = offsets[f.name]
        true = world.furniture_pose(f.name)
        assert true.position == pytest.approx((f.position[0] + dx, f.position[1] + dy, f.position[2]), abs=1e-9)
        assert math.remainder(true.yaw - f.yaw - dyaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-6)
        assert world.scenario.furniture_named(f.name).position == pytest.approx(true.position)  # nav checks follow
        lo, hi = p.getAABB(world.furniture[f.name], physicsClientId=world.client)  # so does the collision body
        assert [(a + b) / 2 for a, b in zip(lo, hi, strict=True)][:2] == pytest.approx(true.position[:2], abs=1e-6)
        assert math.hypot(dx, dy) < 0.08 and abs(dyaw) < math.radians(3)
        moved += math.hypot(dx, dy) > 1e-4
    assert moved >= len(SCENARIO.furniture) - 1


def test_map_error_magnitude_matches_its_sigma(worlds: list[World]):
    dxs: list[float] = []
    yaws: list[float] = []
    for seed in range(8):
        w = World(SCENARIO)
        worlds.append(w)
        for dx, dy, dyaw in displace_furniture(w, Mismatch(), stream(seed, "map")).values():
            dxs += [dx, dy]
            yaws.append(dyaw)
    rms = math.sqrt(sum(d * d for d in dxs) / len(dxs))
    rms_yaw = math.sqrt(sum(d * d for d in yaws) / len(yaws))
    assert 0.7 * 0.015 < rms < 1.3 * 0.015
    assert 0.7 * math.radians(0.5) < rms_yaw < 1.3 * math.radians(0.5)


def test_objects_keep_their_map_poses_and_rest_on_the_true_tops(worlds: list[World]):
    for seed in range(4):
        world = build_world(SCENARIO, seed, reality_model("mismatch"))
        worlds.append(world)
        before = {o.name: world.object_pose(o.name) for o in SCENARIO.objects}
        assert all(_same(before[o.name], o.pose) for o in SCENARIO.objects)
        world.step(240)  # one second of physics: nothing floats, nothing is pushed out of furniture
        for o in SCENARIO.objects:
            assert world.object_pose(o.name).distance_to(before[o.name]) < 0.003, (seed, o.name)


def test_ideal_and_noise_keep_the_map(worlds: list[World]):
    for mode in ("ideal", "noise"):
        world = build_world(SCENARIO, 4, reality_model(mode))
        worlds.append(world)
        for f in SCENARIO.furniture:
            assert _same(
                world.furniture_pose(f.name), Pose.from_xy_yaw(f.position[0], f.position[1], f.yaw, f.position[2])
            )


def test_a_base_pose_free_on_the_map_collides_with_the_true_counter(worlds: list[World]):
    nominal = World(SCENARIO)
    worlds.append(nominal)
    # The base pose closest to the counter's front that the map allows (as projection checks it).
    y, step = 2.9, 0.002
    while True:
        try:
            _navigation_checks(nominal, Pose.from_xy_yaw(0.9, y + step, math.pi / 2))
        except NavigationPoseInCollision:
            break
        y += step
    close = Pose.from_xy_yaw(0.9, y, math.pi / 2)
    ProjectionEngine(nominal).navigate(close)  # free on the map
    # A run whose true counter stands at least 1 cm closer to the robot than the map says.
    seed = next(
        s for s in range(100) if displace_furniture(World(SCENARIO), Mismatch(), stream(s, "map"))["counter"][1] < -0.01
    )
    for mode, collides in (("mismatch", True), ("ideal", False)):
        world = build_world(SCENARIO, seed, reality_model(mode))
        worlds.append(world)
        if collides:
            with pytest.raises(NavigationPoseInCollision):
                _navigation_checks(world, close)
        else:
            _navigation_checks(world, close)


# --- localization ----------------------------------------------------------------------------


def test_reported_base_pose_is_off_the_truth_by_the_drawn_error(worlds: list[World]):
    engine = _engine(worlds, 5)
    m = engine.mismatch
    draws = stream(5, "localization")
    start = engine.world.base_pose()
    assert _same(engine.estimate, planar_error(start, m.localization_xy_sigma, m.localization_yaw_sigma, draws))
    reached = engine.navigate(PICK_BASE)
    true = engine.world.base_pose()
    assert _same(reached, engine.estimate)
    assert _same(reached, planar_error(true, m.localization_xy_sigma, m.localization_yaw_sigma, draws))
    assert 1e-4 < reached.distance_to(true) < 0.05 and reached.angle_to(true) > 1e-5
    # Drawn again after each navigation.
    again = engine.navigate(PICK_BASE.translated(dx=0.1))
    assert not _same(again.compose(engine.world.base_pose().inverse()), reached.compose(true.inverse()), 1e-4)


def test_the_navigation_goal_is_reached_as_the_estimate_sees_it(worlds: list[World]):
    engine = _engine(worlds, 6)
    engine.motion_noise = MotionNoise(0.0, 0.0)  # no arrival error: only the localization's
    estimate, true = engine.estimate, engine.world.base_pose()
    engine.navigate(PICK_BASE)
    assert _same(engine.world.base_pose(), through_estimate(PICK_BASE, true, estimate), 1e-6)
    assert engine.world.base_pose().distance_to(PICK_BASE) > 1e-3


def test_a_reach_planned_in_map_is_off_by_the_localization_error(worlds: list[World]):
    # A larger error than the default, so that it stands out from the arm model's own 2 mm.
    engine = _engine(worlds, 7, joint_sigma=0.0, localization_xy_sigma=0.03)
    engine.motion_noise = MotionNoise(0.0, 0.0)
    world = engine.world
    engine.navigate(PICK_BASE)
    engine.move_arm("right", [FREE])
    tool = world.tool_pose("right")
    base = world.base_pose()
    assert tool.distance_to(through_estimate(FREE, base, engine.estimate)) < 0.004
    # Relative to the true base the tool is where the target is relative to the estimate.
    assert base.inverse().compose(tool).distance_to(engine.estimate.inverse().compose(FREE)) < 0.004
    error = engine.estimate.distance_to(base)
    assert error > 0.01 and tool.distance_to(FREE) > 0.5 * error


def test_detections_are_expressed_through_the_estimate(worlds: list[World]):
    engine = _engine(worlds, 8)
    engine.perception.noise = NO_NOISE
    world = engine.world
    engine.navigate(PICK_BASE)
    engine.look_at(world.object_pose("cereal-1"))
    found = {d.name: d.pose for d in engine.detect("")}
    assert found
    correction = engine.estimate.compose(world.base_pose().inverse())
    for name, pose in found.items():
        assert _same(pose, correction.compose(world.object_pose(name)), 1e-9)
        assert pose.distance_to(world.object_pose(name)) > 1e-4


def test_ideal_reports_the_true_pose_and_reaches_the_goal_exactly(worlds: list[World]):
    engine = _engine(worlds, 5, "ideal")
    reached = engine.navigate(PICK_BASE)
    assert _same(reached, engine.world.base_pose()) and _same(reached, PICK_BASE, 1e-6)
    engine.look_at(engine.world.object_pose("cereal-1"))
    for d in engine.detect(""):
        assert _same(d.pose, engine.world.object_pose(d.name))


# --- arm control -----------------------------------------------------------------------------


def test_executed_joints_differ_from_the_commanded_ones_by_the_drawn_error(worlds: list[World]):
    engine = _engine(worlds, 9, localization_xy_sigma=0.0, localization_yaw_sigma=0.0)
    world = engine.world
    draws = stream(9, "arm")
    engine.navigate(PICK_BASE)
    joints = pr2.ARM_JOINTS["right"]
    for waypoint in (FREE, FREE.translated(dx=-0.05, dz=-0.05)):
        commanded = solve_arm(world, engine.kinematics, "right", waypoint)
        assert commanded is not None
        engine.move_arm("right", [waypoint])
        q = commanded.joint_positions()
        errors = [math.remainder(world.joint_position(n) - q[n], 2 * math.pi) for n in joints]
        assert errors == pytest.approx([draws.gauss(0.0, 0.003) for _ in joints], abs=1e-9)
        assert max(abs(e) for e in errors) > 1e-4
    # Parking is a commanded configuration too.
    engine.park_arm("right")
    parked = [world.joint_position(n) - v for n, v in zip(joints, pr2.PARK_CONFIGURATIONS["right"], strict=True)]
    assert parked == pytest.approx([draws.gauss(0.0, 0.003) for _ in joints], abs=1e-9)


def test_ideal_executes_the_commanded_joints(worlds: list[World]):
    engine = _engine(worlds, 9, "ideal")
    engine.navigate(PICK_BASE)
    engine.park_arm("left")
    for n, v in zip(pr2.ARM_JOINTS["left"], pr2.PARK_CONFIGURATIONS["left"], strict=True):
        assert engine.world.joint_position(n) == pytest.approx(v, abs=1e-9)


def test_the_grip_holds_the_object_where_the_fingers_closed(worlds: list[World]):
    engine = _engine(worlds, 10)
    world = engine.world
    k = GeometricKnowledge(world)
    engine.navigate(PICK_BASE)
    engine.set_gripper("right", k.gripper_opening("cereal"))
    reach = k.reaching_trajectory("cereal", "right", "back", world.object_pose("cereal-1"))
    engine.move_arm("right", reach)
    before = world.object_pose("cereal-1")
    engine.grip("right", k.grasping_force("cereal"))
    assert _same(world.object_pose("cereal-1"), before, 1e-9)  # the object did not jump to the planned grasp
    held = world.held["right"].in_tool
    assert _same(held, world.tool_pose("right").inverse().compose(before), 1e-9)
    planned = reach[-1].inverse().compose(before)  # where the plan expected the object in the hand
    assert held.distance_to(planned) > 1e-4


# --- perception ------------------------------------------------------------------------------


def _flipped(world: World, perception: Perception) -> bool:
    d = perception.detect(world, "cereal")
    assert len(d) == 1
    return d[0].pose.angle_to(world.object_pose("cereal-1")) > 1.0


def _view(world: World, x: float, y: float = 2.9) -> None:
    world.set_base_pose(Pose.from_xy_yaw(x, y, math.pi / 2))
    ProjectionEngine(world).look_at(world.object_pose("cereal-1"))


def test_a_flip_persists_for_a_viewpoint_and_is_redrawn_from_another(world: World):
    noise = PerceptionNoise(flip_probability=0.5)
    m = Mismatch()
    memory = Perception(
        random.Random(1), noise, flip_distance=m.flip_viewpoint_distance, flip_angle=m.flip_viewpoint_angle
    )
    _view(world, 1.05)
    first = _flipped(world, memory)
    assert all(_flipped(world, memory) == first for _ in range(15))
    _view(world, 1.08)  # 3 cm away, a slightly different look: the same view
    assert _flipped(world, memory) == first
    outcomes = set()
    for i in range(12):  # viewpoints 20 cm apart: each draws its own flip
        _view(world, 0.55 + 0.2 * i, 2.7)
        outcomes.add(_flipped(world, memory))
    assert outcomes == {True, False}
    # Without the memory the same viewpoint redraws at every detection.
    redrawn = Perception(random.Random(1), noise)
    _view(world, 1.05)
    assert {_flipped(world, redrawn) for _ in range(16)} == {True, False}
    # A reset forgets every viewpoint: the same as a new perception with that stream.
    memory.reset(random.Random(3))
    new = Perception(
        random.Random(3), noise, flip_distance=m.flip_viewpoint_distance, flip_angle=m.flip_viewpoint_angle
    )
    assert [_flipped(world, memory) for _ in range(5)] == [_flipped(world, new) for _ in range(5)]


# --- seeds and the noise mode ----------------------------------------------------------------


def _run(engine: RealityEngine) -> tuple:
    reached = engine.navigate(PICK_BASE)
    engine.park_arm("right")
    w = engine.world
    return (
        tuple(w.furniture_poses().items()),
        reached,
        w.base_pose(),
        tuple(sorted(w.joint_positions().items())),
        engine.clock.now(),
    )


def test_the_same_seed_gives_the_same_draws(worlds: list[World]):
    a, b, c = _run(_engine(worlds, 11)), _run(_engine(worlds, 11)), _run(_engine(worlds, 12))
    assert a == b
    assert a[0] != c[0] and a[1] != c[1] and a[3] != c[3]


def test_restart_gives_the_same_run_as_a_fresh_engine(worlds: list[World]):
    used = _engine(worlds, 13)
    _run(used)
    fresh_world = build_world(SCENARIO, 14, reality_model("mismatch"))
    worlds.append(fresh_world)
    used.restart(fresh_world, 14, reality_model("mismatch"))
    assert used.clock.now() == 0.0
    assert _run(used) == _run(build_reality_in(worlds, 14))


def build_reality_in(worlds: list[World], seed: int) -> RealityEngine:
    engine = build_reality(SCENARIO, seed, "mismatch")
    worlds.append(engine.world)
    return engine


def test_noise_mode_keeps_todays_numbers(worlds: list[World]):
    engine = _engine(worlds, 15, "noise")
    world = engine.world
    legacy = random.Random(15)  # today's engine: one stream, arrival error x, y, yaw, then perception
    reached = engine.navigate(PICK_BASE)
    ex, ey, eyaw = legacy.gauss(0.0, 0.01), legacy.gauss(0.0, 0.01), legacy.gauss(0.0, 0.01)
    expected = Pose.from_xy_yaw(PICK_BASE.position[0] + ex, PICK_BASE.position[1] + ey, PICK_BASE.yaw + eyaw)
    assert _same(world.base_pose(), expected, 1e-9) and _same(reached, world.base_pose())
    engine.look_at(world.object_pose("cereal-1"))
    found = engine.detect("")
    assert [(d.name, d.pose) for d in found] == [(d.name, d.pose) for d in detect_objects(world, "", legacy)]
