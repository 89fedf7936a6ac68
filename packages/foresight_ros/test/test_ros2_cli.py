"""The ``ros2`` subset's parsing and printing, without a ROS graph: parameter values read as
``ros2 param set`` reads them, messages printed and filled as ros2 does, the command line."""

from __future__ import annotations

import math

import pytest
import yaml
from foresight_interfaces.msg import BeliefState, ObjectState, TaskTreeEvent
from foresight_interfaces.srv import Reset
from foresight_ros.cli.ros2 import build_parser
from foresight_ros.cli.ros2_values import (
    CliError,
    checked,
    convert_value,
    describe_parameter,
    interface_class,
    message_to_yaml,
    parameter_value,
    parse_values,
    select_field,
    set_message_fields,
)
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import parameter_value_to_python


@pytest.mark.parametrize(
    ("text", "kind", "value"),
    [
        ("4", ParameterType.PARAMETER_INTEGER, 4),
        ("-3", ParameterType.PARAMETER_INTEGER, -3),
        ("0.5", ParameterType.PARAMETER_DOUBLE, 0.5),
        ("1e-3", ParameterType.PARAMETER_STRING, "1e-3"),  # YAML 1.1 needs a dot: a string, as in ros2
        ("true", ParameterType.PARAMETER_BOOL, True),
        ("False", ParameterType.PARAMETER_BOOL, False),
        ("yes", ParameterType.PARAMETER_BOOL, True),  # YAML 1.1, as ros2 reads it
        ("pick_best", ParameterType.PARAMETER_STRING, "pick_best"),
        ("'4'", ParameterType.PARAMETER_STRING, "4"),
        ("[1, 2]", ParameterType.PARAMETER_INTEGER_ARRAY, [1, 2]),
        ("[0.5, 1.0]", ParameterType.PARAMETER_DOUBLE_ARRAY, [0.5, 1.0]),
        ("[true, false]", ParameterType.PARAMETER_BOOL_ARRAY, [True, False]),
        ("[w0, w1]", ParameterType.PARAMETER_STRING_ARRAY, ["w0", "w1"]),
        ("[1, w1]", ParameterType.PARAMETER_STRING, "[1, w1]"),  # mixed: the text itself
        ("{a: 1}", ParameterType.PARAMETER_STRING, "{a: 1}"),
        ("[unclosed", ParameterType.PARAMETER_STRING, "[unclosed"),  # not YAML: the text itself
        ("", ParameterType.PARAMETER_STRING, ""),
    ],
)
def test_parameter_values_are_read_as_yaml(text: str, kind: int, value: object) -> None:
    parsed = parameter_value(text)
    assert parsed.type == kind
    assert parameter_value_to_python(parsed) == value


def test_parameter_values_are_described_as_ros2_param_get_does() -> None:
    assert describe_parameter(parameter_value("4")) == "Integer value is: 4"
    assert describe_parameter(parameter_value("0.5")) == "Double value is: 0.5"
    assert describe_parameter(parameter_value("hello")) == "String value is: hello"
    assert describe_parameter(parameter_value("true")) == "Boolean value is: True"
    assert describe_parameter(parameter_value("[w0, w1]")) == "String values are: ['w0', 'w1']"
    assert describe_parameter(parameter_value("[1, 2]")) == "Integer values are: [1, 2]"
    assert describe_parameter(parameter_value("[1, 2]"), hide_type=True) == "[1, 2]"


def test_interface_names_resolve_in_both_spellings() -> None:
    assert interface_class("foresight_interfaces/srv/Reset", "srv") is Reset
    assert interface_class("foresight_interfaces/Reset", "srv") is Reset
    assert interface_class("/foresight_interfaces/msg/TaskTreeEvent", "msg") is TaskTreeEvent
    for bad in [
        "foresight_interfaces/srv/Nope",
        "no_such_pkg/srv/Reset",
        "Reset",
        "a/b/c/d",
        "foresight_interfaces/msg/Reset",
    ]:
        with pytest.raises(CliError, match="type is invalid"):
            interface_class(bad, "srv")


def test_messages_print_as_ros2_topic_echo_yaml() -> None:
    msg = BeliefState(joint_names=["a", "b"], joint_positions=[0.5, 1.0], held_arms=["left"])
    msg.robot_pose.position.x = 1.25
    msg.objects = [ObjectState(name="milk", object_type="milk")]
    text = message_to_yaml(msg)
    assert text.startswith("stamp:\n  sec: 0\n  nanosec: 0\nrobot_pose:\n  position:\n    x: 1.25\n")
    assert "joint_names:\n- a\n- b\njoint_positions:\n- 0.5\n- 1.0\n" in text
    assert "objects:\n- name: milk\n" in text
    loaded = yaml.safe_load(text)
    assert loaded["robot_covariance"] == [0.0] * 36 and loaded["held_arms"] == ["left"]
    assert list(loaded) == list(BeliefState.get_fields_and_field_types())
    # nan as YAML's .nan, long strings cut after the truncate length as ros2 does
    event = TaskTreeEvent(ended_at=math.nan, parameters_json="x" * 200)
    loaded = yaml.safe_load(message_to_yaml(event))
    assert math.isnan(loaded["ended_at"]) and loaded["parameters_json"] == "x" * 128 + "..."
    assert yaml.safe_load(message_to_yaml(event, truncate_length=None))["parameters_json"] == "x" * 200
    assert convert_value(msg.robot_covariance, no_arr=True) == "<array type: float64[36]>"
    assert convert_value([1.0] * 5, truncate=2) == [1.0, 1.0, "..."]


def test_fields_are_selected_by_dotted_path() -> None:
    msg = BeliefState()
    msg.robot_pose.position.y = 2.0
    assert select_field(msg, "robot_pose.position.y") == 2.0
    with pytest.raises(CliError, match="no field 'z'"):
        select_field(msg, "robot_pose.z")


def test_requests_are_filled_from_yaml_dictionaries() -> None:
    request = checked(Reset.Request)
    set_message_fields(request, parse_values("{scenario: breakfast, seed: 3, layout_seed: -1}"))
    assert (request.scenario, request.seed, request.layout_seed, request.reality) == ("breakfast", 3, -1, "")
    assert parse_values("") == {} and parse_values("{}") == {}

    nested = checked(BeliefState)
    set_message_fields(
        nested,
        parse_values("{robot_pose: {position: {x: 1}}, objects: [{name: milk}, {name: cup}], joint_positions: [1, 2]}"),
    )
    assert nested.robot_pose.position.x == 1.0 and isinstance(nested.robot_pose.position.x, float)
    assert [o.name for o in nested.objects] == ["milk", "cup"] and list(nested.joint_positions) == [1.0, 2.0]


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ("{seeds: 3}", "has no field 'seeds'"),
        ("{seed: lots}", "Failed to populate field 'seed'"),
        ("{seed: 99999999999999999999999}", "Failed to populate field 'seed'"),
        ("[1, 2]", "needs to be a dictionary"),
        ("{seed: [1", "not valid YAML"),
    ],
)
def test_bad_requests_are_one_clear_error(values: str, message: str) -> None:
    with pytest.raises(CliError, match=message) as raised:
        set_message_fields(checked(Reset.Request), parse_values(values))
    assert "\n" not in str(raised.value)


def test_nested_values_name_the_field_they_do_not_fit() -> None:
    with pytest.raises(CliError, match=r"'objects\[1\]\.' expects a dictionary|objects\[1\]"):
        set_message_fields(checked(BeliefState), {"objects": [{"name": "milk"}, 5]})
    with pytest.raises(CliError, match=r"robot_pose\.position\.w"):
        set_message_fields(checked(BeliefState), {"robot_pose": {"position": {"w": 1}}})


def test_the_command_line_follows_ros2() -> None:
    parser = build_parser()
    args = parser.parse_args(["service", "call", "/executive/reset", "foresight_interfaces/srv/Reset", "{}"])
    assert (args.service_name, args.service_type, args.values) == (
        "/executive/reset",
        "foresight_interfaces/srv/Reset",
        "{}",
    )
    args = parser.parse_args(["topic", "echo", "/clock", "--once", "--qos-durability", "transient_local"])
    assert args.once and args.qos_durability == "transient_local" and args.message_type is None
    args = parser.parse_args(["param", "set", "executive", "projection_runs", "4"])
    assert (args.node_name, args.parameter_name, args.value) == ("executive", "projection_runs", "4")
    for bad in [
        ["param", "get", "executive"],
        ["topic", "echo"],
        ["bag", "info"],
        ["topic", "echo", "/x", "--qos-durability", "forever"],
    ]:
        with pytest.raises(SystemExit) as exited:
            parser.parse_args(bad)
        assert exited.value.code == 2
