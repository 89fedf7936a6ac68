"""Declaring node parameters with descriptors (description, ranges) in one line each.

Parameters are read-only unless declared through :class:`RuntimeParameters`: those accept
``ros2 param set`` (the SetParameters service) when a check passes, and are then applied.

Two checks rclpy leaves out are made here, at start and on every set: a floating-point range
is exact (rclpy accepts a value within a relative 1e-6 of a bound, so 600.0000001 passes a
maximum of 600), and a string (or string array) with control characters is refused, so no
name is stored otherwise than it was given. (A NUL cannot cross a ROS string at all: the
sender's serialization ends the string there; only a value given in the same process arrives
whole.) :func:`freeze_use_sim_time` makes rclpy's own ``use_sim_time`` read-only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from .request_checks import has_control_characters

__all__ = ["USE_SIM_TIME", "Check", "RuntimeParameters", "control_characters", "declare", "freeze_use_sim_time"]

USE_SIM_TIME = "use_sim_time"

Check = Callable[[Any], str | None]
"""A parameter check: the reason a value is refused, or None when it is fine."""


def control_characters(value: object) -> str | None:
    """The reason a string (or each string of a list) is refused: it has control characters; else None."""
    texts = value if isinstance(value, (list, tuple)) else [value]
    for text in texts:
        if isinstance(text, str) and has_control_characters(text):
            return f"{text[:64]!r} contains control characters"  # repr escapes them: the reason survives the wire
    return None


def _out_of_range(value: object, bounds: tuple[float, float] | None) -> str | None:
    """The reason ``value`` lies outside ``bounds`` (compared exactly, unlike rclpy); else None."""
    if bounds is None or not isinstance(value, float):
        return None
    lo, hi = bounds
    if not lo <= value <= hi:  # NaN too
        return f"{value!r} is out of range {lo:g}..{hi:g}"
    return None


def _refusal(value: object, bounds: tuple[float, float] | None) -> str | None:
    return control_characters(value) or _out_of_range(value, bounds)


def freeze_use_sim_time(node: Node) -> None:
    """Make ``use_sim_time`` read-only: a node's time base is chosen at start (``-p use_sim_time:=true``).

    rclpy declares it settable on every node, so any participant could switch a node between
    robot and wall time mid-run (even the /clock source onto its own clock).
    """
    if not node.has_parameter(USE_SIM_TIME):
        return
    current = node.describe_parameter(USE_SIM_TIME)  # rclpy's own object: not changed in place
    if current.read_only:
        return
    descriptor = ParameterDescriptor(
        type=current.type,
        description="Follow /clock (robot time); read-only: set it at start with -p use_sim_time:=true",
        read_only=True,
    )
    node.set_descriptor(USE_SIM_TIME, descriptor)


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    int_range: tuple[int, int] | None = None,
    float_range: tuple[float, float] | None = None,
    read_only: bool = True,
) -> Any:
    """Declare ``name`` with a descriptor and return its value (the YAML's or ``default``).

    ValueError (a start-up error) for a value out of ``float_range`` (exactly) or with control characters.
    """
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if int_range is not None:
        descriptor.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1], step=1)]
    if float_range is not None:
        descriptor.floating_point_range = [FloatingPointRange(from_value=float_range[0], to_value=float_range[1])]
    value = node.declare_parameter(name, default, descriptor).value
    reason = _refusal(value, float_range)
    if reason is not None:
        raise ValueError(f"parameter {name}: {reason}")
    return value


class RuntimeParameters:
    """Parameters of ``node`` that may change while it runs.

    rclpy itself refuses a read-only parameter, a value of another type and one outside the
    descriptor's range; :meth:`declare`'s ``check`` refuses the rest (the reason goes back to
    the caller of SetParameters), and ``apply`` takes an accepted value over.
    """

    def __init__(self, node: Node) -> None:
        self._node = node
        self._checks: dict[str, Check] = {}
        self._ranges: dict[str, tuple[float, float] | None] = {}
        self._apply: dict[str, Callable[[Any], None]] = {}
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._applied)

    def declare(
        self,
        name: str,
        default: Any,
        description: str,
        apply: Callable[[Any], None],
        *,
        check: Check | None = None,
        int_range: tuple[int, int] | None = None,
        float_range: tuple[float, float] | None = None,
    ) -> Any:
        """Declare a settable ``name``; its start value must pass ``check`` too (else ValueError)."""
        value = declare(
            self._node,
            name,
            default,
            f"{description} (settable at run time)",
            int_range=int_range,
            float_range=float_range,
            read_only=False,
        )
        reason = check(value) if check is not None else None
        if reason is not None:
            raise ValueError(f"{name}: {reason}")
        self._checks[name] = check or (lambda _v: None)
        self._ranges[name] = float_range
        self._apply[name] = apply
        return value

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name not in self._checks:
                continue  # another callback's (rclpy's own checks come first)
            reason = _refusal(parameter.value, self._ranges[parameter.name]) or self._checks[parameter.name](
                parameter.value
            )
            if reason is not None:
                return SetParametersResult(successful=False, reason=f"{parameter.name}: {reason}")
        return SetParametersResult(successful=True)

    def _applied(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            apply = self._apply.get(parameter.name)
            if apply is not None:
                apply(parameter.value)
                self._node.get_logger().info(f"parameter {parameter.name} set to {parameter.value!r}")
