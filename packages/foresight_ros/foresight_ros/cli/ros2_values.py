"""What the ``ros2`` subset parses and prints, apart from ROS I/O: parameter values as YAML (the way
``ros2 param set`` reads them), messages to and from dictionaries and YAML (the way ``ros2 topic
echo`` prints and ``ros2 service call`` fills them), interface names to classes.

The conversions follow rosidl_runtime_py (message_to_ordereddict, message_to_yaml,
set_message_fields), which has no wheel for the pip environment.
"""

from __future__ import annotations

import array
import importlib
from collections import OrderedDict
from typing import Any

import numpy
import yaml
from rcl_interfaces.msg import ParameterType, ParameterValue
from rosidl_parser.definition import AbstractNestedType, NamespacedType  # type: ignore[import-untyped]


class CliError(Exception):
    """A one-line error for the user; ``code`` is the exit status."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


# ---------------------------------------------------------------- parameters


def parameter_value(text: str) -> ParameterValue:
    """``text`` as ``ros2 param set`` reads it: YAML bool, int, float or a homogeneous list of
    those or of strings; anything else (unparsable YAML included) is the string itself."""
    try:
        loaded = yaml.safe_load(text)
    except yaml.YAMLError:
        loaded = text
    value = ParameterValue()
    if isinstance(loaded, bool):
        value.type, value.bool_value = ParameterType.PARAMETER_BOOL, loaded
    elif isinstance(loaded, int):
        value.type, value.integer_value = ParameterType.PARAMETER_INTEGER, loaded
    elif isinstance(loaded, float):
        value.type, value.double_value = ParameterType.PARAMETER_DOUBLE, loaded
    elif isinstance(loaded, list) and all(isinstance(v, bool) for v in loaded):
        value.type, value.bool_array_value = ParameterType.PARAMETER_BOOL_ARRAY, loaded
    elif isinstance(loaded, list) and all(isinstance(v, int) and not isinstance(v, bool) for v in loaded):
        value.type, value.integer_array_value = ParameterType.PARAMETER_INTEGER_ARRAY, loaded
    elif isinstance(loaded, list) and all(isinstance(v, float) for v in loaded):
        value.type, value.double_array_value = ParameterType.PARAMETER_DOUBLE_ARRAY, loaded
    elif isinstance(loaded, list) and all(isinstance(v, str) for v in loaded):
        value.type, value.string_array_value = ParameterType.PARAMETER_STRING_ARRAY, loaded
    else:
        value.type = ParameterType.PARAMETER_STRING
        value.string_value = loaded if isinstance(loaded, str) else text
    return value


_LABELS = {
    ParameterType.PARAMETER_BOOL: ("Boolean value is:", "bool_value"),
    ParameterType.PARAMETER_INTEGER: ("Integer value is:", "integer_value"),
    ParameterType.PARAMETER_DOUBLE: ("Double value is:", "double_value"),
    ParameterType.PARAMETER_STRING: ("String value is:", "string_value"),
    ParameterType.PARAMETER_BYTE_ARRAY: ("Byte values are:", "byte_array_value"),
    ParameterType.PARAMETER_BOOL_ARRAY: ("Boolean values are:", "bool_array_value"),
    ParameterType.PARAMETER_INTEGER_ARRAY: ("Integer values are:", "integer_array_value"),
    ParameterType.PARAMETER_DOUBLE_ARRAY: ("Double values are:", "double_array_value"),
    ParameterType.PARAMETER_STRING_ARRAY: ("String values are:", "string_array_value"),
}


def describe_parameter(value: ParameterValue, hide_type: bool = False) -> str:
    """The line ``ros2 param get`` prints for ``value`` ("Integer value is: 4")."""
    if value.type not in _LABELS:
        raise CliError(f"Unknown parameter type '{value.type}'")
    label, field = _LABELS[value.type]
    shown = getattr(value, field)
    if isinstance(shown, (array.array, numpy.ndarray)):
        shown = shown.tolist()
    return str(shown) if hide_type else f"{label} {shown}"


def parameter_type_name(value: ParameterValue) -> str:
    """The type's word as ``ros2 param list --param-type`` shows it ("integer", "string array")."""
    names = {
        ParameterType.PARAMETER_NOT_SET: "not set",
        ParameterType.PARAMETER_BOOL: "boolean",
        ParameterType.PARAMETER_INTEGER: "integer",
        ParameterType.PARAMETER_DOUBLE: "double",
        ParameterType.PARAMETER_STRING: "string",
        ParameterType.PARAMETER_BYTE_ARRAY: "byte array",
        ParameterType.PARAMETER_BOOL_ARRAY: "boolean array",
        ParameterType.PARAMETER_INTEGER_ARRAY: "integer array",
        ParameterType.PARAMETER_DOUBLE_ARRAY: "double array",
        ParameterType.PARAMETER_STRING_ARRAY: "string array",
    }
    return names.get(value.type, f"unknown {value.type}")


# ---------------------------------------------------------------- names


def absolute_name(name: str) -> str:
    """A node, topic or service name with its leading slash."""
    return name if name.startswith("/") else "/" + name


def interface_class(name: str, kind: str) -> Any:
    """The class of interface ``name`` ("pkg/kind/Name" or "pkg/Name"), ``kind`` "msg", "srv" or "action"."""
    parts = name.strip("/").split("/")
    if len(parts) == 2:
        parts.insert(1, kind)
    if len(parts) != 3 or parts[1] != kind or not all(p.isidentifier() for p in parts):
        raise CliError(f"The passed {_KIND_WORDS[kind]} type is invalid: '{name}' (expected package/{kind}/Name)")
    package, _, type_name = parts
    try:
        module = importlib.import_module(f"{package}.{kind}")
    except ImportError:
        raise CliError(f"The passed {_KIND_WORDS[kind]} type is invalid: no interface package '{package}'") from None
    found = getattr(module, type_name, None)
    if found is None:
        raise CliError(f"The passed {_KIND_WORDS[kind]} type is invalid: '{package}' has no {kind} '{type_name}'")
    return found


_KIND_WORDS = {"msg": "message", "srv": "service", "action": "action"}


# ---------------------------------------------------------------- messages out


def convert_value(value: Any, truncate: int | None = None, no_arr: bool = False, no_str: bool = False) -> Any:
    """A field's value as plain data for YAML: arrays as lists, messages as OrderedDicts, long ones cut."""
    if isinstance(value, bytes):
        text = "".join(chr(c) for c in value)
        return text[:truncate] + "..." if truncate is not None and len(text) > truncate else text
    if isinstance(value, str):
        if no_str:
            return f"<string length: <{len(value)}>>"
        return value[:truncate] + "..." if truncate is not None and len(value) > truncate else value
    if isinstance(value, (array.array, numpy.ndarray)):
        if no_arr:
            code = value.typecode if isinstance(value, array.array) else value.dtype
            return f"<array type: {code}[{len(value)}]>"
        if truncate is not None and len(value) > truncate:
            return [*value[:truncate].tolist(), "..."]
        return value.tolist()
    if isinstance(value, (list, tuple)):
        if no_arr and value and not hasattr(value[0], "__slots__"):
            return f"<sequence type: {type(value[0]).__name__}, length: {len(value)}>"
        items = value[:truncate] if truncate is not None and len(value) > truncate else value
        converted = [convert_value(v, truncate, no_arr, no_str) for v in items]
        return [*converted, "..."] if len(items) < len(value) else converted
    if hasattr(value, "get_fields_and_field_types"):
        return message_to_ordereddict(value, truncate_length=truncate, no_arr=no_arr, no_str=no_str)
    return value


def message_to_ordereddict(
    msg: Any, *, truncate_length: int | None = None, no_arr: bool = False, no_str: bool = False
) -> OrderedDict[str, Any]:
    """The fields of ``msg`` in declaration order, nested messages as nested dictionaries."""
    return OrderedDict(
        (name, convert_value(getattr(msg, name), truncate_length, no_arr, no_str))
        for name in msg.get_fields_and_field_types()
    )


class _Dumper(yaml.SafeDumper):
    """Dumps OrderedDicts as plain mappings in their order."""


_Dumper.add_representer(
    OrderedDict, lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map", data.items())
)


def to_yaml(value: Any, flow_style: bool = False) -> str:
    """``value`` (a converted message) as the YAML ``ros2 topic echo`` prints."""
    return yaml.dump(value, Dumper=_Dumper, allow_unicode=True, width=1 << 30, default_flow_style=flow_style)


def message_to_yaml(
    msg: Any, *, truncate_length: int | None = 128, no_arr: bool = False, no_str: bool = False, flow_style: bool = False
) -> str:
    """``msg`` as YAML, long strings and arrays cut after ``truncate_length`` (None: never)."""
    return to_yaml(
        message_to_ordereddict(msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str), flow_style
    )


def select_field(msg: Any, path: str) -> Any:
    """The field ``path`` ("pose.position.x") of ``msg``, as ``ros2 topic echo --field`` shows it."""
    value = msg
    for part in path.split("."):
        if not hasattr(value, "get_fields_and_field_types") or part not in value.get_fields_and_field_types():
            raise CliError(f"Invalid field '{path}': no field '{part}' in {type(value).__name__}")
        value = getattr(value, part)
    return value


# ---------------------------------------------------------------- messages in


def parse_values(text: str) -> dict[str, Any]:
    """The YAML dictionary of a ``ros2 service call`` request ("{scenario: breakfast}")."""
    try:
        loaded = yaml.safe_load(text) if text.strip() else {}
    except yaml.YAMLError as e:
        raise CliError(f"The passed value is not valid YAML: {' '.join(str(e).split())}") from None
    if loaded is None:
        return {}
    if not isinstance(loaded, dict):
        raise CliError("The passed value needs to be a dictionary in YAML format")
    return loaded


def checked(msg_class: Any) -> Any:
    """A new ``msg_class`` whose setters check types and ranges (off by default in Jazzy)."""
    return msg_class(check_fields=True)


def set_message_fields(msg: Any, values: Any) -> None:
    """Fill ``msg`` (made by :func:`checked`) from the dictionary ``values``; unknown fields and
    values that do not fit raise :class:`CliError` naming the field."""
    try:
        _fill(msg, values, "")
    except CliError:
        raise
    except (AttributeError, TypeError, ValueError, AssertionError, OverflowError) as e:
        raise CliError(f"Failed to populate field: {' '.join(str(e).split())}") from None


def _fill(msg: Any, values: Any, prefix: str) -> None:
    if not isinstance(values, dict):
        where = f"'{prefix[:-1]}' " if prefix else ""
        raise CliError(f"Failed to populate field: {where}expects a dictionary, not {values!r}")
    fields = msg.get_fields_and_field_types()
    slot_types = dict(zip(fields, msg.SLOT_TYPES, strict=True))
    for name, given in values.items():
        if name not in fields:
            raise CliError(f"Failed to populate field: {type(msg).__name__} has no field '{prefix}{name}'")
        current = getattr(msg, name)
        value: Any
        try:
            if isinstance(current, array.array):
                value = array.array(current.typecode, given)
            elif isinstance(current, numpy.ndarray):
                value = numpy.array(given, dtype=current.dtype)
            elif type(given) is type(current):
                value = given
            elif hasattr(current, "get_fields_and_field_types"):
                value = checked(type(current))
                _fill(value, given, f"{prefix}{name}.")
            else:
                value = type(current)(given)
            slot = slot_types[name]
            if isinstance(slot, AbstractNestedType) and isinstance(slot.value_type, NamespacedType):
                element = _namespaced_class(slot.value_type)
                filled = []
                for index, item in enumerate(value):
                    sub = checked(element)
                    _fill(sub, item, f"{prefix}{name}[{index}].")
                    filled.append(sub)
                value = filled
            setattr(msg, name, value)
        except CliError:
            raise
        except (AttributeError, TypeError, ValueError, AssertionError, OverflowError) as e:
            raise CliError(f"Failed to populate field '{prefix}{name}': {' '.join(str(e).split())}") from None


def _namespaced_class(namespaced: NamespacedType) -> Any:
    module = importlib.import_module(".".join(namespaced.namespaces))
    return getattr(module, namespaced.name)
