"""Goal names are exact, and a SetTable result names what it did not deliver (invalid entries with their reason)."""

from __future__ import annotations

import re
from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import pytest
import rclpy
from foresight_interfaces.action import SetTable, Transport
from foresight_ros.executive import Executive
from foresight_ros.executive_config import ExecutiveConfig
from foresight_ros.goals import InvalidGoal, TransportRequest, validate_transport
from foresight_ros.results import ObjectRow
from rclpy.context import Context
from rclpy.node import Node
from spun import TEST_DOMAIN

TYPES = ["milk", "cup"]
LOCATIONS = ["counter", "table"]


def _validate(**fields: Any) -> TransportRequest:
    goal = Transport.Goal(**{"object_type": "milk", "target_location": "table", **fields})
    return validate_transport(goal, TYPES, LOCATIONS, lambda _: ["front", "back"])


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("object_type", " milk"),
        ("object_type", "milk  "),
        ("target_location", "table "),
        ("search_location", " counter"),
        ("arm", " left"),
        ("grasp", "front "),
        ("projection_rule", " robust"),
        ("arm", "   "),  # not "unset": a blank is not an empty name
    ],
)
def test_names_with_surrounding_whitespace_are_refused_like_another_case(field: str, value: str) -> None:
    with pytest.raises(InvalidGoal, match=re.escape(f"{field} {value!r} has leading or trailing whitespace")):
        _validate(**{field: value})
    with pytest.raises(InvalidGoal, match="unknown object type 'MILK'"):
        _validate(object_type="MILK")


def test_exact_names_and_empty_optional_ones_are_accepted() -> None:
    request = _validate(search_location="", arm="left", grasp="front", projection_rule="robust")
    assert (request.object_type, request.search_location, request.arm, request.grasp) == ("milk", None, "left", "front")
    assert request.projection_rule == "robust"


class _Handle:
    """What the executive uses of rclpy's ServerGoalHandle."""

    def __init__(self, object_types: list[str]) -> None:
        self.request = SetTable.Goal(object_types=object_types)
        self.is_cancel_requested = False
        self.state = ""

    def publish_feedback(self, _feedback: Any) -> None:
        pass

    def succeed(self) -> None:
        self.state = "succeeded"

    def abort(self) -> None:
        self.state = "aborted"

    def canceled(self) -> None:
        self.state = "canceled"


@pytest.fixture()
def executive() -> Iterator[Executive]:
    """An executive on a node of a private context whose transports are stand-ins (nothing moves)."""
    context = Context()
    rclpy.init(context=context, domain_id=TEST_DOMAIN)
    node = Node("executive_messages", context=context)
    knowledge = SimpleNamespace(object_types=lambda: TYPES, location_names=lambda: LOCATIONS, grasps=lambda _t: [])
    executive = Executive(node, ExecutiveConfig(), knowledge)  # type: ignore[arg-type]
    try:
        yield executive
    finally:
        executive.destroy()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _delivering(outcomes: dict[str, ObjectRow]) -> Any:
    def transport(request: TransportRequest, *_args: Any) -> tuple[ObjectRow, list[Any]]:
        return outcomes.get(request.object_type, ObjectRow(request.object_type, True, 0, message="delivered")), []

    return transport


def test_set_table_names_the_invalid_entry_not_none_attempted(executive: Executive) -> None:
    executive._transport = _delivering({})  # type: ignore[method-assign]
    handle = _Handle(["milk", ""])
    result = executive._execute_set_table(handle)
    assert [(o.object_type, o.success) for o in result.objects] == [("milk", True), ("", False)]
    assert not result.success and handle.state == "aborted"
    assert result.message == "not delivered: '' (invalid-goal: object_type is empty)", result.message


def test_set_table_names_what_it_never_attempted(executive: Executive) -> None:
    unavailable = ObjectRow("milk", False, 0, failure_type="backend-unavailable", message="/pr2/navigate is down")
    executive._transport = _delivering({"milk": unavailable})  # type: ignore[method-assign]
    result = executive._execute_set_table(_Handle(["milk", "cup"]))
    assert result.message == "not delivered: milk; not attempted: cup", result.message
