"""Declaring node parameters with descriptors (description, ranges) in one line each.

Parameters are read-only unless declared through :class:`RuntimeParameters`: those accept
``ros2 param set`` (the SetParameters service) when a check passes, and are then applied.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

__all__ = ["Check", "RuntimeParameters", "declare"]

Check = Callable[[Any], str | None]
"""A parameter check: the reason a value is refused, or None when it is fine."""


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
    """Declare ``name`` with a descriptor and return its value (the YAML's or ``default``)."""
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if int_range is not None:
        descriptor.integer_range = [IntegerRange(from_value=int_range[0], to_value=int_range[1], step=1)]
    if float_range is not None:
        descriptor.floating_point_range = [FloatingPointRange(from_value=float_range[0], to_value=float_range[1])]
    return node.declare_parameter(name, default, descriptor).value


class RuntimeParameters:
    """Parameters of ``node`` that may change while it runs.

    rclpy itself refuses a read-only parameter, a value of another type and one outside the
    descriptor's range; :meth:`declare`'s ``check`` refuses the rest (the reason goes back to
    the caller of SetParameters), and ``apply`` takes an accepted value over.
    """

    def __init__(self, node: Node) -> None:
        self._node = node
        self._checks: dict[str, Check] = {}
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
        self._apply[name] = apply
        return value

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            check = self._checks.get(parameter.name)
            reason = check(parameter.value) if check is not None else None
            if reason is not None:
                return SetParametersResult(successful=False, reason=f"{parameter.name}: {reason}")
        return SetParametersResult(successful=True)

    def _applied(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            apply = self._apply.get(parameter.name)
            if apply is not None:
                apply(parameter.value)
                self._node.get_logger().info(f"parameter {parameter.name} set to {parameter.value!r}")
