"""Object types as data: an object's shape and how the PR2 grasps it, from YAML.

One entry of a scenario's ``object_types`` (the built-in types are the same kind of entries, in
``data/object_types.yaml``)::

    jam:
      shape: cylinder           # box | cylinder (required)
      size: [0.035, 0.09]       # box [sx, sy, sz], cylinder [radius, height], m (required)
      mass: 0.3                 # kg (default 0.3)
      color: [0.6, 0.1, 0.2]    # RGB(A) in [0, 1] (default grey)
      grasps: [back, front]     # default: derived from the shape (default_grasps)
      effort: 35                # N when gripping (default 35, CRAM's)
      opening: 0.09             # m before grasping (default: the widest grasped extent + 2 cm)

A grasp is one of the standard names ``back``, ``front``, ``left-side``, ``right-side``, ``top``
or a mapping ``{name: str, approach: +x|-x|+y|-y|-z, pregrasp: m}``: ``approach`` is the
direction the gripper moves in the object frame (a standard name implies it: ``back`` is ``+x``,
``front`` ``-x``, ``left-side`` ``-y``, ``right-side`` ``+y``, ``top`` ``-z``), ``pregrasp`` how
far before the grasp pose the approach starts (default 0.15 m).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from . import pr2
from . import scenario_checks as check
from .scenario_checks import ScenarioError
from .scenario_yaml import read_yaml

__all__ = [
    "APPROACHES",
    "BUILTIN_TYPES_PATH",
    "DEFAULT_EFFORT",
    "GRASP_WIDTH_MAX",
    "MAX_EFFORT",
    "MAX_GRASPS",
    "MAX_OPENING",
    "MAX_PREGRASP",
    "OPENING_CLEARANCE",
    "PREGRASP_OFFSET",
    "RIM_RADIUS",
    "SIDE_GRASP_MIN_HEIGHT",
    "STANDARD_GRASPS",
    "Grasp",
    "ObjectType",
    "builtin_object_types",
    "default_grasps",
    "parse_object_types",
]

BUILTIN_TYPES_PATH = Path(__file__).parent / "data" / "object_types.yaml"
STANDARD_GRASPS: Mapping[str, str] = MappingProxyType(
    {"back": "+x", "front": "-x", "left-side": "-y", "right-side": "+y", "top": "-z"}
)
"""CRAM's object-relative grasp names and the approach direction each implies."""
APPROACHES = ("+x", "-x", "+y", "-y", "-z")
"""Directions a gripper may move in the object frame (the tool's x axis; not from below)."""
DEFAULT_EFFORT = 35.0
"""N, CRAM's default grip effort."""
PREGRASP_OFFSET = 0.15
"""m, CRAM's default distance of the pregrasp pose from the grasp pose."""
MAX_EFFORT = 200.0
"""N; the executive refuses a grip with more (twice CRAM's largest, 100 N)."""
MAX_OPENING = 0.10
"""m; CRAM's default opening, the executive refuses more (the PR2's fingers stop at 0.09 m)."""
MAX_PREGRASP = 0.5
"""m; farther than the PR2's forearm is long."""
MAX_GRASPS = 16
GRASP_WIDTH_MAX = pr2.GRIPPER_MAX_OPENING - 0.01
"""m; the widest extent a derived grasp closes the fingers on (1 cm less than they open)."""
OPENING_CLEARANCE = 0.02
"""m; a derived opening is this much wider than the widest extent grasped."""
SIDE_GRASP_MIN_HEIGHT = 0.05
"""m; lower objects get no derived side grasp (the hand would hit the surface they stand on)."""
RIM_RADIUS = 0.05
"""m; a ``top`` grasp pinches the rim of a cylinder wider than this (a bowl) instead of closing across it."""

_SIDES = ("back", "front", "left-side", "right-side")


def _half_extents(shape: str, size: tuple[float, ...]) -> tuple[float, float, float]:
    if shape == "box":
        return (size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
    return (size[0], size[0], size[1] / 2.0)


@dataclass(frozen=True)
class Grasp:
    """One way to grasp an object type."""

    name: str
    approach: str
    """Direction the gripper moves in the object frame, one of :data:`APPROACHES`."""
    pregrasp: float = PREGRASP_OFFSET
    """How far before the grasp pose the approach starts, m."""


@dataclass(frozen=True)
class ObjectType:
    """An object type: ``box`` size ``(sx, sy, sz)`` or ``cylinder`` ``(radius, height)``, and its grasps."""

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float
    color: tuple[float, float, float, float]
    grasps: tuple[Grasp, ...]
    """In the order the rules try them."""
    effort: float
    """Grip effort, N."""
    opening: float
    """Gripper opening before grasping, m."""

    @property
    def height(self) -> float:
        """Extent along the object's z axis."""
        return self.size[2] if self.shape == "box" else self.size[1]

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half extents of the bounding box in the object frame."""
        return _half_extents(self.shape, self.size)

    @property
    def grasp_names(self) -> tuple[str, ...]:
        """The grasps' names, in order."""
        return tuple(g.name for g in self.grasps)

    def grasp(self, name: str) -> Grasp:
        """The grasp called ``name``; ValueError if the type has none of that name."""
        for g in self.grasps:
            if g.name == name:
                return g
        raise ValueError(f"unknown grasp {name!r} for {self.name} (its grasps: {', '.join(self.grasp_names)})")


def _closing_width(shape: str, size: tuple[float, ...], approach: str) -> float | None:
    """Extent the fingers close on for a grasp along ``approach`` (None: a rim, any width fits)."""
    hx, hy, _ = _half_extents(shape, size)
    if approach == "-z" and shape == "cylinder" and hx > RIM_RADIUS:
        return None
    # The fingers close along the tool's y axis: the object's x for an approach along y, else its y.
    return 2.0 * (hx if approach in ("+y", "-y") else hy)


def default_grasps(shape: str, size: tuple[float, ...]) -> tuple[Grasp, ...]:
    """The grasps derived from a shape: the side grasps whose width fits the gripper, if the object
    is at least :data:`SIDE_GRASP_MIN_HEIGHT` high; otherwise ``top`` if it fits; else none.

    For the built-in types this gives CRAM's grasp names (cup and milk four sides, cereal
    ``back``/``front``, bowl and spoon ``top``).
    """
    if _half_extents(shape, size)[2] * 2.0 >= SIDE_GRASP_MIN_HEIGHT:
        sides = tuple(
            Grasp(n, STANDARD_GRASPS[n])
            for n in _SIDES
            if (_closing_width(shape, size, STANDARD_GRASPS[n]) or 0.0) <= GRASP_WIDTH_MAX
        )
        if sides:
            return sides
    width = _closing_width(shape, size, "-z")
    return (Grasp("top", "-z"),) if width is None or width <= GRASP_WIDTH_MAX else ()


def _default_opening(shape: str, size: tuple[float, ...], grasps: tuple[Grasp, ...]) -> float:
    widths = [_closing_width(shape, size, g.approach) for g in grasps]
    if any(w is None for w in widths):
        return pr2.GRIPPER_MAX_OPENING
    return min(pr2.GRIPPER_MAX_OPENING, max(w for w in widths if w is not None) + OPENING_CLEARANCE)


def _grasp(raw: Any, where: str) -> Grasp:
    if isinstance(raw, str):
        if raw not in STANDARD_GRASPS:
            raise ScenarioError(
                f"{where}: {check.show(raw)} is not a standard grasp ({', '.join(STANDARD_GRASPS)});"
                " give {name: ..., approach: ...}"
            )
        return Grasp(raw, STANDARD_GRASPS[raw])
    spec = check.mapping(raw, where, ("name", "approach", "pregrasp"))
    name = check.name(check.required(spec, "name", where), f"{where}.name")
    implied = STANDARD_GRASPS.get(name)
    approach = spec.get("approach", implied)
    if approach is None:
        raise ScenarioError(f"{where}: missing required key 'approach' ({name!r} is not a standard grasp)")
    if approach not in APPROACHES:
        raise ScenarioError(f"{where}.approach: expected one of {', '.join(APPROACHES)}, got {check.show(approach)}")
    if implied is not None and approach != implied:
        raise ScenarioError(
            f"{where}.approach: {name!r} approaches along {implied}; name a grasp along {approach} otherwise"
        )
    pregrasp = check.positive(spec.get("pregrasp", PREGRASP_OFFSET), f"{where}.pregrasp", MAX_PREGRASP, "m")
    return Grasp(name, str(approach), pregrasp)


def _object_type(name: str, raw: Any, where: str) -> ObjectType:
    spec = check.mapping(raw, where, ("shape", "size", "mass", "color", "grasps", "effort", "opening"))
    shape = check.required(spec, "shape", where)
    if shape not in ("box", "cylinder"):
        raise ScenarioError(f"{where}.shape: expected 'box' or 'cylinder', got {check.show(shape)}")
    size = check.sizes(check.required(spec, "size", where), 3 if shape == "box" else 2, f"{where}.size")
    mass = check.number(spec.get("mass", 0.3), f"{where}.mass", 1000.0)
    if mass <= 0:
        raise ScenarioError(f"{where}.mass: must be positive, got {mass:g}")
    color = check.color(spec.get("color", [0.5, 0.5, 0.5, 1.0]), f"{where}.color")
    if "grasps" in spec:
        entries = check.list_of(spec["grasps"], f"{where}.grasps", MAX_GRASPS)
        grasps = tuple(_grasp(g, f"{where}.grasps[{i}]") for i, g in enumerate(entries))
        if not grasps:
            raise ScenarioError(f"{where}.grasps: a type needs at least one grasp")
        names = [g.name for g in grasps]
        if len(set(names)) != len(names):
            raise ScenarioError(f"{where}.grasps: names must be unique")
    else:
        grasps = default_grasps(shape, size)
        if not grasps:
            raise ScenarioError(
                f"{where}: no grasp can be derived for this {shape} (the fingers close on at most"
                f" {GRASP_WIDTH_MAX:g} m); give its grasps"
            )
    effort = check.positive(spec.get("effort", DEFAULT_EFFORT), f"{where}.effort", MAX_EFFORT, "N")
    opening = (
        check.positive(spec["opening"], f"{where}.opening", MAX_OPENING, "m")
        if "opening" in spec
        else _default_opening(shape, size, grasps)
    )
    return ObjectType(name, shape, size, mass, color, grasps, effort, opening)


def parse_object_types(data: Any, base: Mapping[str, ObjectType], where: str = "object_types") -> dict[str, ObjectType]:
    """``base`` with the types of ``data`` (an ``object_types`` mapping) added or replaced (ScenarioError if bad)."""
    types = dict(base)
    for name, raw in check.mapping(data if data is not None else {}, where).items():
        w = check.at(where, name)
        check.name(name, w)
        types[name] = _object_type(name, raw, w)
    return types


@functools.cache
def _builtin() -> Mapping[str, ObjectType]:
    path = BUILTIN_TYPES_PATH
    try:
        data = check.mapping(read_yaml(path), "scenario", ("object_types",))
        return MappingProxyType(parse_object_types(check.required(data, "object_types", "scenario"), {}))
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None


def builtin_object_types() -> Mapping[str, ObjectType]:
    """The built-in types (milk, cup, cereal, bowl, spoon), read once from :data:`BUILTIN_TYPES_PATH`."""
    return _builtin()
