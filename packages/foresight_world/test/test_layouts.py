"""Random layouts: deterministic per seed, objects apart, inside their location, resting and reachable."""

from __future__ import annotations

import itertools
import math
import random
import time
from typing import Any

import numpy as np
import pybullet as p
import pytest
from foresight.geometry import Pose
from foresight_world import scenario as scenario_module
from foresight_world.grasping import grasp_pose, pregrasp_pose
from foresight_world.kinematics import Kinematics
from foresight_world.layouts import (
    LAYOUT_CLEARANCE,
    LayoutError,
    footprint,
    footprint_distance,
    layout_summary,
    random_layout,
    reach_witness,
)
from foresight_world.scenario import Scenario, load_scenario, parse_scenario
from foresight_world.world import World

SCENARIOS = ("breakfast", "island_kitchen", "galley_kitchen")


@pytest.fixture(scope="module")
def scenarios() -> dict[str, Scenario]:
    return {name: load_scenario(name) for name in SCENARIOS}


@pytest.fixture(scope="module")
def layouts(scenarios: dict[str, Scenario]) -> dict[tuple[str, int], Scenario]:
    """Two layouts per shipped scenario, made once for the module."""
    return {(name, seed): random_layout(scenarios[name], seed) for name in SCENARIOS for seed in (1, 2)}


def _corners(otype: Any, pose: Pose) -> np.ndarray:
    """Outline points of an upright object (a box's corners, a circle's 64 rim points)."""
    hx, hy, _ = otype.half_extents
    if otype.shape == "cylinder":
        a = np.linspace(0.0, 2.0 * math.pi, 64, endpoint=False)
        local = np.stack([hx * np.cos(a), hx * np.sin(a)], axis=1)
    else:
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    out: np.ndarray = local @ np.array([[c, s], [-s, c]]) + np.array(pose.position[:2])
    return out


def test_same_seed_gives_the_same_layout(scenarios: dict[str, Scenario], layouts: dict[tuple[str, int], Scenario]):
    again = random_layout(scenarios["breakfast"], 1)
    assert again == layouts[("breakfast", 1)]
    assert layout_summary(again) == layout_summary(layouts[("breakfast", 1)])


def test_different_seeds_give_different_layouts(
    scenarios: dict[str, Scenario], layouts: dict[tuple[str, int], Scenario]
):
    for name in SCENARIOS:
        a, b = layouts[(name, 1)], layouts[(name, 2)]
        original = scenarios[name]
        for o in original.objects:
            pa, pb = a.object(o.name).pose, b.object(o.name).pose
            assert pa.distance_to(pb) > 1e-3 or abs(pa.yaw - pb.yaw) > 1e-3, (name, o.name)
            assert pa.distance_to(o.pose) > 1e-3, (name, o.name)


def test_layout_keeps_everything_but_the_object_poses(
    scenarios: dict[str, Scenario], layouts: dict[tuple[str, int], Scenario]
):
    for (name, seed), layout in layouts.items():
        s = scenarios[name]
        assert layout.name == f"{name}@layout-{seed}" and layout.seed == seed
        assert layout.furniture == s.furniture and layout.locations == s.locations
        assert layout.targets == s.targets and layout.robot_pose == s.robot_pose and layout.torso == s.torso
        assert [(o.name, o.type, o.location) for o in layout.objects] == [
            (o.name, o.type, o.location) for o in s.objects
        ]
    assert layout_summary(layouts[("breakfast", 1)]).keys() == {o.name for o in scenarios["breakfast"].objects}


@pytest.mark.parametrize("name", SCENARIOS)
def test_objects_inside_their_location_resting_on_it(name: str, layouts: dict[tuple[str, int], Scenario]):
    for seed in (1, 2):
        layout = layouts[(name, seed)]
        for o in layout.objects:
            loc = layout.locations[o.location]
            outline = _corners(layout.object_types[o.type], o.pose)
            assert (outline[:, 0] >= loc.x[0] - 1e-9).all() and (outline[:, 0] <= loc.x[1] + 1e-9).all(), o.name
            assert (outline[:, 1] >= loc.y[0] - 1e-9).all() and (outline[:, 1] <= loc.y[1] + 1e-9).all(), o.name
            # The scenario loader's own placement of this xy and yaw gives the same pose.
            spec = {"location": o.location, "xy": list(o.pose.position[:2]), "yaw": o.pose.yaw}
            _, expected = scenario_module._placed(spec, o.name, layout.locations, layout.object_types, o.type)
            assert o.pose.distance_to(expected) < 1e-9 and o.pose.angle_to(expected) < 1e-6, o.name
        # Resting: neither floating nor sunk in, so physics leaves every object where it is.
        with World(layout) as world:
            before = {n: world.object_pose(n) for n in world.object_names()}
            world.step(60)
            for n, pose in before.items():
                assert world.object_pose(n).distance_to(pose) < 0.003, n


@pytest.mark.parametrize("name", SCENARIOS)
def test_objects_at_least_2_cm_apart(name: str, layouts: dict[tuple[str, int], Scenario]):
    for seed in (1, 2):
        with World(layouts[(name, seed)]) as world:
            for a, b in itertools.combinations(world.object_names(), 2):
                points = p.getClosestPoints(world.bodies[a], world.bodies[b], 0.1, physicsClientId=world.client)
                gap = min((pt[8] for pt in points), default=math.inf)
                assert gap >= LAYOUT_CLEARANCE - 1e-3, (seed, a, b, gap)


def test_footprint_distance_matches_pybullet():
    """The footprint math agrees with pybullet's closest points for boxes and cylinders at random yaws."""
    s = load_scenario("breakfast")
    rng = random.Random(5)
    with World(s, objects=False) as world:
        for _ in range(40):
            ta, tb = rng.choice(["milk", "cereal", "cup", "bowl", "spoon"]), rng.choice(["cereal", "cup", "spoon"])
            z = 1.0
            pa = Pose.from_xy_yaw(1.0, 1.0, rng.uniform(-math.pi, math.pi), z + s.object_types[ta].height / 2)
            pb = Pose.from_xy_yaw(
                1.0 + rng.uniform(-0.25, 0.25),
                1.0 + rng.uniform(-0.25, 0.25),
                rng.uniform(-math.pi, math.pi),
                z + s.object_types[tb].height / 2,
            )
            a = world.add_object(f"a/{ta}", ta, pa)
            b = world.add_object(f"b/{tb}", tb, pb)
            points = p.getClosestPoints(a, b, 1.0, physicsClientId=world.client)
            expected = max(0.0, min(pt[8] for pt in points))
            got = footprint_distance(footprint(s.object_types[ta], pa), footprint(s.object_types[tb], pb))
            assert got == pytest.approx(expected, abs=2e-3), (ta, tb)
            world.remove_object(f"a/{ta}")
            world.remove_object(f"b/{tb}")


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_object_reachable_rechecked_by_ik(name: str, layouts: dict[tuple[str, int], Scenario]):
    layout = layouts[(name, 1)]
    kin = Kinematics()
    with World(layout) as world:
        for o in layout.objects:
            witness = reach_witness(world, o.name, random.Random(0))
            assert witness is not None, o.name
            # Independently: the grasping module's poses and plain IK from the witness base.
            otype = layout.object_types[o.type]
            g = grasp_pose(o.pose, otype, witness.grasp)
            for target in (pregrasp_pose(g, otype.grasp(witness.grasp)), g):
                sol = kin.ik(witness.arm, witness.base, target, 0.3, [0.0] * 7)
                assert sol is not None, (o.name, witness)
                tool = kin.fk(witness.arm, witness.base, sol.torso, sol.joints)
                assert tool.distance_to(target) < 0.01, o.name
            assert witness.base.distance_to(Pose(o.pose.position)) < 1.5


def test_reach_witness_rejects_an_object_out_of_reach():
    """No base pose reaches a carton behind the breakfast kitchen's back wall; the cereal on the counter is fine."""
    s = load_scenario("breakfast")
    with World(s) as world:
        assert reach_witness(world, "cereal-1", random.Random(0)) is not None
        far = Pose.from_xy_yaw(1.0, 3.95 + 0.5, 0.0, 0.9 + 0.1)  # behind the back wall, on nothing
        world.set_object_pose("milk-1", far)
        assert reach_witness(world, "milk-1", random.Random(0)) is None


def _kitchen(depth: float, loc_x: list[float], loc_y: list[float], objects: list[dict[str, Any]]) -> Scenario:
    """A one-counter kitchen: a counter ``depth`` m deep against the back wall at y 4."""
    return parse_scenario(
        {
            "name": "test-kitchen",
            "map": {"x": [0.0, 4.0], "y": [0.0, 4.0]},
            "robot": {"pose": {"xy": [2.0, 1.0], "yaw": 1.5708}},
            "furniture": [{"name": "counter", "size": [1.6, depth, 0.9], "position": [2.0, 4.0 - depth / 2, 0.45]}],
            "locations": {"counter": {"furniture": "counter", "x": loc_x, "y": loc_y}},
            "objects": objects,
        }
    )


def test_location_too_small_fails_clearly_and_fast():
    cereal = {"name": "cereal-1", "type": "cereal", "location": "counter", "xy": [2.0, 3.7]}
    too_small = _kitchen(0.6, [1.95, 2.05], [3.65, 3.75], [cereal])
    start = time.perf_counter()
    with pytest.raises(LayoutError, match=r"cereal-1.*does not fit"):
        random_layout(too_small, 0)
    # Two cups fit one at a time but not 2 cm apart.
    cups = [{"name": f"cup-{i}", "type": "cup", "location": "counter", "xy": [2.0, 3.7]} for i in (1, 2)]
    crowded = _kitchen(0.6, [1.95, 2.05], [3.62, 3.78], cups)
    with pytest.raises(LayoutError, match=r"cup-2.*0\.02 m to the other objects"):
        random_layout(crowded, 0)
    assert time.perf_counter() - start < 10.0
    # The same kitchen with room enough works.
    roomy = _kitchen(0.6, [1.5, 2.5], [3.45, 3.95], cups)
    assert len(random_layout(roomy, 0).objects) == 2


def test_location_out_of_reach_fails_clearly_in_bounded_time():
    milk = {"name": "milk-1", "type": "milk", "location": "counter", "xy": [2.0, 3.8]}
    deep = _kitchen(2.0, [1.5, 2.5], [3.6, 3.95], [milk])  # 1.6 m and more behind the front edge
    start = time.perf_counter()
    with pytest.raises(LayoutError, match=r"milk-1.*reachable"):
        random_layout(deep, 0)
    assert time.perf_counter() - start < 30.0
    shallow = _kitchen(0.6, [1.5, 2.5], [3.45, 3.95], [milk])
    assert random_layout(shallow, 0).object("milk-1").location == "counter"
