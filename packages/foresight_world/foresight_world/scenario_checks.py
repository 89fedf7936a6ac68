"""Validating the plain data of a scenario file: typed values or a :class:`ScenarioError` naming the key.

Every check takes the key path of the value (``objects[2].xy``) and puts it at the start of its
error message; values in messages are shown with a bounded ``repr`` (a value may be huge or
refer to itself).
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Mapping
from typing import Any

__all__ = [
    "MAX_COORDINATE",
    "MAX_DESCRIPTION_LENGTH",
    "MAX_ENTRIES",
    "MAX_MAP_EXTENT",
    "MAX_NAME_LENGTH",
    "ScenarioError",
    "at",
    "color",
    "floats",
    "list_of",
    "mapping",
    "name",
    "number",
    "positive",
    "range_of",
    "required",
    "seed",
    "show",
    "sizes",
    "text",
]

MAX_MAP_EXTENT = 50.0
"""Largest side of the map, m; also the largest size of a piece of furniture or an object."""
MAX_COORDINATE = 1000.0
"""Largest absolute coordinate, m."""
MAX_ENTRIES = 256
"""Most furniture pieces, locations, object types, objects or targets."""
MAX_NAME_LENGTH = 128
"""Longest name of a scenario, furniture piece, location, object type, grasp or object."""
MAX_DESCRIPTION_LENGTH = 10_000


class ScenarioError(ValueError):
    """A scenario file that does not follow the schema."""


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 60, 60
_REPR.maxtuple = _REPR.maxlist = _REPR.maxdict = _REPR.maxset = 6


def show(value: Any) -> str:
    """A bounded ``repr`` of ``value`` for an error message."""
    return _REPR.repr(value)


def at(where: str, key: Any) -> str:
    """The key path of ``key`` under ``where``; odd keys (long, not printable) in ``repr`` form."""
    if isinstance(key, str) and key.isprintable() and 0 < len(key) <= 40:
        return key if where == "scenario" else f"{where}.{key}"
    return f"{where}[{show(key)}]"


def mapping(value: Any, where: str, keys: tuple[str, ...] | None = None) -> Mapping[str, Any]:
    """``value`` as a mapping with string keys (only ``keys``, when given)."""
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{where}: expected a mapping, got {type(value).__name__}")
    if len(value) > MAX_ENTRIES:
        raise ScenarioError(f"{where}: more than {MAX_ENTRIES} entries")
    for key in value:
        if not isinstance(key, str):
            raise ScenarioError(f"{where}: keys must be strings, got {show(key)}")
        if keys is not None and key not in keys:
            raise ScenarioError(f"{at(where, key)}: unknown key (known: {', '.join(keys)})")
    return value


def list_of(value: Any, where: str, limit: int = MAX_ENTRIES) -> list[Any]:
    """``value`` as a list (``None`` is an empty one) of at most ``limit`` entries."""
    if value is None:
        return []
    if not isinstance(value, list | tuple):
        raise ScenarioError(f"{where}: expected a list, got {type(value).__name__}")
    if len(value) > limit:
        raise ScenarioError(f"{where}: more than {limit} entries")
    return list(value)


def required(d: Mapping[str, Any], key: str, where: str) -> Any:
    """``d[key]``; a missing key is an error."""
    if key not in d:
        raise ScenarioError(f"{where}: missing required key {key!r}")
    return d[key]


def number(value: Any, where: str, limit: float = MAX_COORDINATE) -> float:
    """A finite YAML number (not a string or boolean) with ``|value| <= limit``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"{where}: expected a number, got {show(value)}")
    try:
        result = float(value)
    except OverflowError:
        result = math.inf
    if not math.isfinite(result):
        raise ScenarioError(f"{where}: expected a finite number, got {show(value)}")
    if abs(result) > limit:
        raise ScenarioError(f"{where}: {result:g} is beyond ±{limit:g}")
    return result


def positive(value: Any, where: str, limit: float, unit: str) -> float:
    """A number in (0, ``limit``]."""
    result = number(value, where, math.inf)
    if not 0.0 < result <= limit:
        raise ScenarioError(f"{where}: expected more than 0 and at most {limit:g} {unit}, got {result:g}")
    return result


def floats(value: Any, n: int | None, where: str, limit: float = MAX_COORDINATE) -> tuple[float, ...]:
    """A list of ``n`` (any number up to 16 for ``None``) numbers."""
    if not isinstance(value, list | tuple) or (n is not None and len(value) != n) or len(value) > 16:
        raise ScenarioError(f"{where}: expected a list of {n if n is not None else 'some'} numbers, got {show(value)}")
    return tuple(number(v, f"{where}[{i}]", limit) for i, v in enumerate(value))


def sizes(value: Any, n: int, where: str) -> tuple[float, ...]:
    """``n`` positive sizes of at most :data:`MAX_MAP_EXTENT` m."""
    size = floats(value, n, where, MAX_MAP_EXTENT)
    if min(size) <= 0:
        raise ScenarioError(f"{where}: sizes must be positive, got {show(value)}")
    return size


def range_of(value: Any, where: str) -> tuple[float, float]:
    """A non-empty ``[min, max]``."""
    lo, hi = floats(value, 2, where)
    if lo >= hi:
        raise ScenarioError(f"{where}: empty range {show(value)}")
    return (lo, hi)


def text(value: Any, where: str, limit: int = MAX_NAME_LENGTH) -> str:
    """A string of at most ``limit`` characters."""
    if not isinstance(value, str):
        raise ScenarioError(f"{where}: expected a string, got {show(value)}")
    if len(value) > limit:
        raise ScenarioError(f"{where}: longer than {limit} characters")
    return value


def name(value: Any, where: str) -> str:
    """A non-empty printable name of at most :data:`MAX_NAME_LENGTH` characters."""
    result = text(value, where)
    if not result or not result.isprintable():
        raise ScenarioError(f"{where}: a name must be non-empty and printable, got {show(value)}")
    return result


def color(value: Any, where: str) -> tuple[float, float, float, float]:
    """An RGB or RGBA colour with components in [0, 1] (alpha 1 when left out)."""
    c = floats(value, None, where, 1.0)
    if len(c) == 3:
        c = (*c, 1.0)
    if len(c) != 4:
        raise ScenarioError(f"{where}: a colour has 3 or 4 components")
    if min(c) < 0.0:
        raise ScenarioError(f"{where}: colour components lie in [0, 1]")
    return (c[0], c[1], c[2], c[3])


def seed(value: Any, where: str) -> int:
    """An integer seed in [0, 2³¹ − 1]."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 2**31 - 1:
        raise ScenarioError(f"{where}: expected an integer in [0, 2147483647], got {show(value)}")
    return value
