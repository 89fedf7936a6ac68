"""Object types as data: the built-in types keep CRAM's grasp table, new types get grasps from YAML or their shape."""

from __future__ import annotations

import math
import random

import pytest
from foresight.geometry import Pose
from foresight_world.grasping import grasp_in_object, pregrasp_pose
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.object_types import builtin_object_types, default_grasps, parse_object_types
from foresight_world.scenario import ScenarioError, load_scenario
from foresight_world.world import World

SIDES = ("back", "front", "left-side", "right-side")

# grasping.GRASP_TABLE and scenario.DEFAULT_OBJECT_TYPES before the grasps moved into
# data/object_types.yaml (commit 1e5e463), value by value: (grasps, effort, opening, pregrasp
# offset of each grasp), (shape, size, mass, colour).
BEFORE = {
    "milk": ((SIDES, 15.0, 0.10, 0.15), ("box", (0.07, 0.07, 0.2), 0.5, (0.95, 0.95, 0.98, 1.0))),
    "cup": ((SIDES, 50.0, 0.10, 0.15), ("cylinder", (0.04, 0.1), 0.2, (0.2, 0.4, 0.85, 1.0))),
    "cereal": ((("back", "front"), 20.0, 0.10, 0.15), ("box", (0.19, 0.07, 0.27), 0.4, (0.9, 0.65, 0.1, 1.0))),
    "bowl": ((("top",), 100.0, 0.10, 0.20), ("cylinder", (0.075, 0.06), 0.3, (0.85, 0.25, 0.25, 1.0))),
    "spoon": ((("top",), 100.0, 0.04, 0.15), ("box", (0.16, 0.03, 0.01), 0.05, (0.6, 0.6, 0.65, 1.0))),
}
JAM = {"jam": {"shape": "cylinder", "size": [0.035, 0.09], "mass": 0.3, "color": [0.6, 0.1, 0.2]}}


def test_builtin_types_are_the_grasp_table_of_before() -> None:
    types = builtin_object_types()
    assert list(types) == list(BEFORE)  # the world creates its probe bodies in this order
    for name, ((grasps, effort, opening, pregrasp), (shape, size, mass, color)) in BEFORE.items():
        t = types[name]
        assert (t.shape, t.size, t.mass, t.color) == (shape, size, mass, color), name
        assert (t.grasp_names, t.effort, t.opening) == (grasps, effort, opening), name
        assert all(g.pregrasp == pregrasp for g in t.grasps), name


def test_builtin_grasp_poses_are_those_of_before() -> None:
    """Tool poses in the object frame and pregrasp offsets as the name-based code computed them."""
    s2 = math.sqrt(0.5)
    types = builtin_object_types()
    cereal = grasp_in_object(types["cereal"], "back")
    assert cereal.position == pytest.approx((-0.06, 0.0, 0.0)) and cereal.orientation == (0.0, 0.0, 0.0, 1.0)
    assert grasp_in_object(types["cup"], "left-side").position == pytest.approx((0.0, 0.005, 0.0))
    assert grasp_in_object(types["cup"], "left-side").orientation == pytest.approx((0.0, 0.0, -s2, s2))
    spoon = grasp_in_object(types["spoon"], "top")
    assert spoon.position == pytest.approx((0.0, 0.0, 0.001)) and spoon.orientation == pytest.approx((0.0, s2, 0.0, s2))
    bowl = grasp_in_object(types["bowl"], "top")  # pinched at the rim
    assert bowl.position == pytest.approx((-0.065, 0.0, 0.01))
    assert bowl.orientation == pytest.approx((0.5, 0.5, -0.5, 0.5))
    tool = Pose.from_xy_yaw(1.0, 2.0, 0.3, 0.9)
    assert pregrasp_pose(tool, types["bowl"].grasp("top")).position == pytest.approx((1.0, 2.0, 1.1))
    back = pregrasp_pose(tool, types["milk"].grasp("back")).position
    assert back == pytest.approx((1.0 - 0.15 * math.cos(0.3), 2.0 - 0.15 * math.sin(0.3), 0.9))


def test_derived_grasps_give_the_builtin_names_and_an_opening_from_the_width() -> None:
    for name, t in builtin_object_types().items():
        assert tuple(g.name for g in default_grasps(t.shape, t.size)) == t.grasp_names, name
    jam = parse_object_types(JAM, {})["jam"]
    assert jam.grasp_names == SIDES
    assert jam.effort == 35.0 and jam.opening == pytest.approx(0.09)  # 7 cm wide + 2 cm, CRAM's default effort
    plate = parse_object_types({"plate": {"shape": "box", "size": [0.2, 0.06, 0.02]}}, {})["plate"]
    assert plate.grasp_names == ("top",) and plate.opening == pytest.approx(0.08)
    with pytest.raises(ScenarioError, match=r"object_types\.pot: no grasp can be derived"):
        parse_object_types({"pot": {"shape": "box", "size": [0.3, 0.3, 0.2]}}, {})


def test_grasps_given_in_yaml() -> None:
    data = {
        "jar": {
            "shape": "cylinder",
            "size": [0.03, 0.12],
            "grasps": ["front", {"name": "lid", "approach": "-z", "pregrasp": 0.1}, {"name": "back", "pregrasp": 0.2}],
            "effort": 40,
            "opening": 0.08,
        }
    }
    jar = parse_object_types(data, builtin_object_types())["jar"]
    assert jar.grasp_names == ("front", "lid", "back") and (jar.effort, jar.opening) == (40.0, 0.08)
    assert [(g.approach, g.pregrasp) for g in jar.grasps] == [("-x", 0.15), ("-z", 0.1), ("+x", 0.2)]
    # A named grasp along -z is a top grasp: same tool pose, pregrasp straight up by its own offset.
    top = parse_object_types({"jar": {**data["jar"], "grasps": ["top"]}}, {})["jar"]
    assert grasp_in_object(jar, "lid") == grasp_in_object(top, "top")
    tool = Pose.from_xy_yaw(0.0, 0.0, 0.0, 1.0)
    assert pregrasp_pose(tool, jar.grasp("lid")).position == pytest.approx((0.0, 0.0, 1.1))


def test_a_scenario_type_replaces_a_builtin_one() -> None:
    milk = {"shape": "box", "size": [0.07, 0.07, 0.2], "effort": 30}
    types = parse_object_types({"milk": milk}, builtin_object_types())
    assert types["milk"].effort == 30.0 and types["milk"].grasp_names == SIDES
    assert builtin_object_types()["milk"].effort == 15.0


def test_knowledge_of_a_yaml_only_type(tmp_path) -> None:
    """The README's jam: the scenario loads, and the geometric knowledge has its grasps and trajectories."""
    scenario = load_scenario("breakfast_jam")
    assert scenario.object("jam-1").type == "jam" and "jam" not in builtin_object_types()
    with World(scenario) as world:
        k = GeometricKnowledge(world)
        assert "jam" in k.object_types()
        assert tuple(k.grasps("jam")) == SIDES and k.gripper_opening("jam") == pytest.approx(0.09)
        reach = k.reaching_trajectory("jam", "right", "right-side", world.object_pose("jam-1"))
        assert reach[0].position[1] == pytest.approx(reach[1].position[1] - 0.15)  # from the room side
        assert next(iter(k.target_locations("jam", "table", random.Random(0)))) == scenario.targets["jam-1"].pose


@pytest.mark.parametrize("seed", [0, 1])
def test_a_yaml_only_type_is_transported_with_projection_in_process(seed: int) -> None:
    """The jam of ``breakfast_jam.yaml`` goes from the counter to the table: projected, then really."""
    from foresight.belief import BeliefState
    from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
    from foresight.plans import default_library
    from foresight.plans.transporting import transport
    from foresight_world.reality import build_reality
    from foresight_world.worker import ProjectionWorker

    reality = build_reality("breakfast_jam", seed)  # noise and a map that is off, as the system's default
    projection = ProjectionWorker("breakfast_jam")
    belief_world = World("breakfast_jam", objects=False)
    try:
        real = reality.world
        ctx = PlanContext(
            PlanDependencies(reality, GeometricKnowledge(belief_world), default_library()),
            belief=BeliefHolder(BeliefState(robot_pose=real.base_pose(), joint_positions=real.joint_positions())),
            seed=seed,
            projection=ProjectionSettings(projection, runs=4),
        )
        result = transport(ctx, "jam", target_location="table")
        assert result.success, result.failure
        assert result.projection is not None and result.chosen_parameters, "the projection chose no run"
        assert result.parameters["grasp"] in SIDES
        placed = real.object_pose("jam-1")
        assert real.scenario.locations["table"].contains(*placed.position[:2])
    finally:
        belief_world.close()
        projection.close()
        reality.world.close()
