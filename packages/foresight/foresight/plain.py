"""Plain (JSON-able) data for every value a designator or a task parameter may hold.

Tagged dicts keep the round trip exact: a :class:`~foresight.geometry.Pose` becomes
``{"__pose__": {...}}``, a designator ``{"__designator__": {...}}``, a tuple becomes a list.
Everything else must already be ``None``, ``bool``, ``int``, ``float``, ``str``, a list or a
dict with string keys.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from .geometry import Pose

__all__ = ["PlainData", "from_plain", "to_plain"]

PlainData = Any
"""A JSON-able value: None, bool, int, float, str, list, or dict with str keys."""

_POSE = "__pose__"
_DESIGNATOR = "__designator__"


def to_plain(value: object) -> PlainData:
    """Convert ``value`` to JSON-able plain data (see the module docstring)."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, Pose):
        return {_POSE: value.to_data()}
    to_data = getattr(value, "to_data", None)
    if getattr(value, "is_designator", False) and callable(to_data):
        return {_DESIGNATOR: to_data()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    raise TypeError(f"cannot convert {type(value).__name__} to plain data")


def from_plain(data: PlainData, designator: Callable[[Mapping[str, Any]], Any]) -> Any:
    """Inverse of :func:`to_plain` (lists come back as lists); ``designator`` decodes a designator's
    data (``Designator.from_data``: passed in, so this module needs no designators)."""
    if isinstance(data, list):
        return [from_plain(v, designator) for v in data]
    if isinstance(data, dict):
        if len(data) == 1 and _POSE in data:
            return Pose.from_data(data[_POSE])
        if len(data) == 1 and _DESIGNATOR in data:
            return designator(data[_DESIGNATOR])
        return {k: from_plain(v, designator) for k, v in data.items()}
    return data
