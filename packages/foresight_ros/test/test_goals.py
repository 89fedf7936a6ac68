"""Transport goal validation: every bad goal gets a short, clear reason (issues 5 and 16)."""

from __future__ import annotations

import pytest
from foresight_interfaces.action import Transport
from foresight_ros.goals import MAX_FIELD_LENGTH, InvalidGoal, validate_transport
from foresight_world.scenario import load_scenario
from geometry_msgs.msg import PoseStamped

SCENARIO = load_scenario("breakfast")
TYPES = [o.type for o in SCENARIO.objects]


def _validate(goal: Transport.Goal):
    return validate_transport(goal, TYPES, list(SCENARIO.locations), lambda _: ["top", "front"], SCENARIO.locations)


def _pose_goal(x: float, y: float, z: float) -> Transport.Goal:
    stamped = PoseStamped()
    stamped.header.frame_id = "map"
    stamped.pose.position.x, stamped.pose.position.y, stamped.pose.position.z = x, y, z
    stamped.pose.orientation.w = 1.0
    return Transport.Goal(object_type="cup", target_pose=stamped)


@pytest.mark.parametrize("field", ["object_type", "search_location", "target_location", "arm", "grasp"])
def test_long_fields_are_refused_with_a_truncated_quote(field: str) -> None:
    goal = Transport.Goal(object_type="cup", target_location="table")
    setattr(goal, field, "x" * 1_000_000)
    with pytest.raises(InvalidGoal, match=f"{field} is longer than {MAX_FIELD_LENGTH}") as error:
        _validate(goal)
    assert len(str(error.value)) < 120


def test_control_characters_are_refused() -> None:
    with pytest.raises(InvalidGoal, match="control characters"):
        _validate(Transport.Goal(object_type="cup\x1b[2J", target_location="table"))


def test_a_target_pose_on_the_table_is_accepted() -> None:
    table = SCENARIO.locations["table"]
    request = _validate(_pose_goal(0.5, 1.6, table.z + 0.05))
    assert request.target_pose is not None and request.target_pose.position[0] == 0.5


@pytest.mark.parametrize(
    ("x", "y", "z"),
    [(100.0, 100.0, 0.79), (0.5, 1.6, 3.0), (-0.05, 2.0, 1.0), (2.2, 1.6, 0.79), (0.5, 1.6, 0.5)],
    ids=["far-away", "above-the-table", "inside-a-wall", "mid-room", "below-the-table-top"],
)
def test_a_target_pose_off_every_surface_is_refused(x: float, y: float, z: float) -> None:
    with pytest.raises(InvalidGoal, match="not on a known surface"):
        _validate(_pose_goal(x, y, z))


def test_a_bound_is_parsed_and_a_wrong_one_refused_with_the_names() -> None:
    goal = Transport.Goal(object_type="milk", target_location="table")
    assert _validate(goal).bound == frozenset()
    goal.bound = "perfect-model+clairvoyant"
    assert _validate(goal).bound == {"perfect-model", "clairvoyant"}
    for wrong in ("perfect", "clairvoyant+perfect-model", "clairvoyant+clairvoyant", " clairvoyant"):
        goal.bound = wrong
        with pytest.raises(InvalidGoal, match="bound"):
            _validate(goal)
    goal.bound, goal.projection_runs = "clairvoyant", 0
    with pytest.raises(InvalidGoal, match="projection_runs 0"):
        _validate(goal)
