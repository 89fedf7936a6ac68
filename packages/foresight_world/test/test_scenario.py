import itertools
import random

import pytest
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.scenario import ScenarioError, load_scenario, parse_scenario
from foresight_world.stability import is_stable
from foresight_world.world import World

SCENARIOS = ["breakfast", "island_kitchen", "galley_kitchen"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_shipped_scenarios_are_valid(name):
    s = load_scenario(name)
    assert [o.type for o in s.objects] == ["milk", "cup", "cereal", "bowl", "spoon"]
    assert set(s.targets) == {o.name for o in s.objects}
    w = World(s)
    try:
        for a, b in itertools.combinations(w.object_names(), 2):
            import pybullet as p

            assert not p.getClosestPoints(w.bodies[a], w.bodies[b], 0.02, physicsClientId=w.client), (a, b)
        for n in w.object_names():
            assert is_stable(w, n), n
            assert is_stable(w, n, s.targets[n].pose), n
    finally:
        w.close()


def test_errors_name_the_offending_key():
    data = {
        "name": "x",
        "map": {"x": [0, 1], "y": [0, 1]},
        "furniture": [{"name": "t", "size": [1, 1, 1], "position": [0.5, 0.5, 0.5]}],
        "locations": {"table": {"furniture": "t", "x": [0.1, 0.9], "y": [0.1, 0.9]}},
        "objects": [{"name": "c", "type": "cup", "location": "sofa", "xy": [0.5, 0.5]}],
    }
    with pytest.raises(ScenarioError, match=r"objects\[0\]\.location: unknown location 'sofa'"):
        parse_scenario(data)
    data["objects"][0]["location"] = "table"
    data["objects"][0]["xy"] = [2.0, 0.5]
    with pytest.raises(ScenarioError, match="outside location"):
        parse_scenario(data)
    data["objects"][0]["xy"] = [0.5, 0.5]
    data["furniture"][0]["size"] = [1, 1]
    with pytest.raises(ScenarioError, match=r"furniture\[0\]\.size"):
        parse_scenario(data)


def test_knowledge_answers_from_the_scenario(world: World):
    k = GeometricKnowledge(world)
    assert list(k.location_names()) == ["counter", "sink-area", "table"]
    assert k.grasps("cereal") == ("back", "front")
    first = next(iter(k.target_locations("milk", "table", random.Random(0))))
    assert first == world.scenario.targets["milk-1"].pose
    others = list(itertools.islice(k.target_locations("milk", "table", random.Random(0)), 1, 4))
    assert others and all(world.scenario.locations["table"].contains(*p.position[:2]) for p in others)
    points = list(k.search_locations("milk", "counter"))
    assert points and all(world.scenario.locations["counter"].contains(*p.position[:2]) for p in points)
