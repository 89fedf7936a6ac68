"""Scenarios as data: the kitchen, the objects and their targets, loaded from YAML.

Schema (see the package README for a commented example)::

    name: str                      # required
    description: str               # optional
    seed: int                      # optional, default 0
    map: {x: [min, max], y: [min, max]}      # navigable area of the base
    robot: {pose: {xy: [x, y], yaw: rad}, torso: m}
    furniture:                     # static boxes (mass 0)
      - {name: str, size: [sx, sy, sz], position: [x, y, z] (box centre), yaw: rad, color: [r, g, b, a]}
    locations:                     # named surfaces for searching and delivering
      counter: {furniture: str, x: [min, max], y: [min, max]}   # region on the furniture's top
    object_types:                  # optional: override or add types (defaults: DEFAULT_OBJECT_TYPES)
      milk: {shape: box|cylinder, size: [sx, sy, sz] | [radius, height], mass: kg, color: [...]}
    objects:                       # initial configuration, resting on a location
      - {name: milk-1, type: milk, location: counter, xy: [x, y], yaw: rad}
    targets:                       # constant target pose per object (name → pose on a location)
      milk-1: {location: table, xy: [x, y], yaw: rad}

Errors name the offending key path (``objects[2].location: unknown location 'sofa'``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from foresight.geometry import Pose

__all__ = [
    "DEFAULT_OBJECT_TYPES",
    "SCENARIO_DIR",
    "Furniture",
    "Location",
    "ObjectSpec",
    "ObjectType",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "parse_scenario",
    "scenario_path",
]

SCENARIO_DIR = Path(__file__).parent / "data" / "scenarios"


class ScenarioError(ValueError):
    """A scenario file that does not follow the schema."""


@dataclass(frozen=True)
class ObjectType:
    """Shape of an object type: ``box`` size ``(sx, sy, sz)`` or ``cylinder`` ``(radius, height)``."""

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float
    color: tuple[float, float, float, float]

    @property
    def height(self) -> float:
        """Extent along the object's z axis."""
        return self.size[2] if self.shape == "box" else self.size[1]

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half extents of the bounding box in the object frame."""
        if self.shape == "box":
            return (self.size[0] / 2.0, self.size[1] / 2.0, self.size[2] / 2.0)
        return (self.size[0], self.size[0], self.size[1] / 2.0)


DEFAULT_OBJECT_TYPES: dict[str, ObjectType] = {
    # Real items: a 1 l carton, a mug-sized cup, a 375 g cereal box, a cereal bowl, a spoon.
    "milk": ObjectType("milk", "box", (0.07, 0.07, 0.2), 0.5, (0.95, 0.95, 0.98, 1.0)),
    "cup": ObjectType("cup", "cylinder", (0.04, 0.1), 0.2, (0.2, 0.4, 0.85, 1.0)),
    "cereal": ObjectType("cereal", "box", (0.19, 0.07, 0.27), 0.4, (0.9, 0.65, 0.1, 1.0)),
    "bowl": ObjectType("bowl", "cylinder", (0.075, 0.06), 0.3, (0.85, 0.25, 0.25, 1.0)),
    "spoon": ObjectType("spoon", "box", (0.16, 0.03, 0.01), 0.05, (0.6, 0.6, 0.65, 1.0)),
}


@dataclass(frozen=True)
class Furniture:
    """A static box: centre position, yaw and size."""

    name: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0
    color: tuple[float, float, float, float] = (0.7, 0.65, 0.55, 1.0)

    @property
    def top(self) -> float:
        """Height of the top surface."""
        return self.position[2] + self.size[2] / 2.0


@dataclass(frozen=True)
class Location:
    """A named rectangular region (axis-aligned in map) on top of a piece of furniture."""

    name: str
    furniture: str
    x: tuple[float, float]
    y: tuple[float, float]
    z: float
    """Surface height."""

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether ``(x, y)`` is inside the region shrunk by ``margin``."""
        return self.x[0] + margin <= x <= self.x[1] - margin and self.y[0] + margin <= y <= self.y[1] - margin


@dataclass(frozen=True)
class ObjectSpec:
    """An object of the scenario with its initial or target pose."""

    name: str
    type: str
    location: str
    pose: Pose


@dataclass(frozen=True)
class Scenario:
    """A kitchen, a robot start, objects and their target poses."""

    name: str
    description: str
    seed: int
    map_x: tuple[float, float]
    map_y: tuple[float, float]
    robot_pose: Pose
    torso: float
    furniture: tuple[Furniture, ...]
    locations: dict[str, Location]
    object_types: dict[str, ObjectType]
    objects: tuple[ObjectSpec, ...]
    targets: dict[str, ObjectSpec] = field(default_factory=dict)
    path: Path | None = None

    def object(self, name: str) -> ObjectSpec:
        """The initial spec of object ``name``."""
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def furniture_named(self, name: str) -> Furniture:
        """The furniture ``name``."""
        for f in self.furniture:
            if f.name == name:
                return f
        raise KeyError(name)


def scenario_path(name: str) -> Path:
    """Path of a shipped scenario (``breakfast``, ``island_kitchen``)."""
    return SCENARIO_DIR / f"{name}.yaml"


def _floats(value: Any, n: int | None, where: str) -> tuple[float, ...]:
    if not isinstance(value, list | tuple) or (n is not None and len(value) != n):
        raise ScenarioError(f"{where}: expected a list of {n if n is not None else 'some'} numbers, got {value!r}")
    try:
        return tuple(float(v) for v in value)
    except (TypeError, ValueError) as e:
        raise ScenarioError(f"{where}: expected numbers, got {value!r}") from e


def _range(value: Any, where: str) -> tuple[float, float]:
    lo, hi = _floats(value, 2, where)
    if lo >= hi:
        raise ScenarioError(f"{where}: empty range {value!r}")
    return (lo, hi)


def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{where}: expected a mapping, got {type(value).__name__}")
    return value


def _req(d: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise ScenarioError(f"{where}: missing required key {key!r}")
    return d[key]


def _color(value: Any, where: str) -> tuple[float, float, float, float]:
    c = _floats(value, None, where)
    if len(c) == 3:
        c = (*c, 1.0)
    if len(c) != 4:
        raise ScenarioError(f"{where}: a colour has 3 or 4 components")
    return (c[0], c[1], c[2], c[3])


def _object_types(data: Any) -> dict[str, ObjectType]:
    types = dict(DEFAULT_OBJECT_TYPES)
    for name, raw in _mapping(data or {}, "object_types").items():
        w = f"object_types.{name}"
        spec = _mapping(raw, w)
        shape = str(_req(spec, "shape", w))
        if shape not in ("box", "cylinder"):
            raise ScenarioError(f"{w}.shape: expected 'box' or 'cylinder', got {shape!r}")
        size = _floats(_req(spec, "size", w), 3 if shape == "box" else 2, f"{w}.size")
        if min(size) <= 0:
            raise ScenarioError(f"{w}.size: sizes must be positive")
        color = _color(spec.get("color", [0.5, 0.5, 0.5, 1.0]), f"{w}.color")
        types[str(name)] = ObjectType(str(name), shape, size, float(spec.get("mass", 0.3)), color)
    return types


def _placed(
    spec: Mapping[str, Any], where: str, locations: dict[str, Location], types: dict[str, ObjectType], type_name: str
) -> tuple[str, Pose]:
    loc_name = str(_req(spec, "location", where))
    if loc_name not in locations:
        raise ScenarioError(f"{where}.location: unknown location {loc_name!r} (known: {sorted(locations)})")
    loc = locations[loc_name]
    x, y = _floats(_req(spec, "xy", where), 2, f"{where}.xy")
    if not loc.contains(x, y):
        raise ScenarioError(f"{where}.xy: ({x}, {y}) is outside location {loc_name!r}")
    z = loc.z + types[type_name].height / 2.0
    return loc_name, Pose.from_xy_yaw(x, y, float(spec.get("yaw", 0.0)), z)


def parse_scenario(data: Any, path: Path | None = None) -> Scenario:
    """Validate plain data (as loaded from YAML) and build a :class:`Scenario`."""
    d = _mapping(data, "scenario")
    name = str(_req(d, "name", "scenario"))
    m = _mapping(_req(d, "map", "scenario"), "map")
    robot = _mapping(d.get("robot", {}), "robot")
    rpose = _mapping(robot.get("pose", {"xy": [0.0, 0.0]}), "robot.pose")
    rx, ry = _floats(_req(rpose, "xy", "robot.pose"), 2, "robot.pose.xy")
    furniture: list[Furniture] = []
    for i, raw in enumerate(_req(d, "furniture", "scenario") or []):
        w = f"furniture[{i}]"
        f = _mapping(raw, w)
        size = _floats(_req(f, "size", w), 3, f"{w}.size")
        pos = _floats(_req(f, "position", w), 3, f"{w}.position")
        furniture.append(
            Furniture(
                str(_req(f, "name", w)),
                (size[0], size[1], size[2]),
                (pos[0], pos[1], pos[2]),
                float(f.get("yaw", 0.0)),
                _color(f.get("color", [0.7, 0.65, 0.55, 1.0]), f"{w}.color"),
            )
        )
    names = [f.name for f in furniture]
    if len(set(names)) != len(names):
        raise ScenarioError("furniture: names must be unique")
    locations: dict[str, Location] = {}
    for lname, raw in _mapping(_req(d, "locations", "scenario"), "locations").items():
        w = f"locations.{lname}"
        spec = _mapping(raw, w)
        fname = str(_req(spec, "furniture", w))
        if fname not in names:
            raise ScenarioError(f"{w}.furniture: unknown furniture {fname!r}")
        top = furniture[names.index(fname)].top
        locations[str(lname)] = Location(
            str(lname), fname, _range(_req(spec, "x", w), f"{w}.x"), _range(_req(spec, "y", w), f"{w}.y"), top
        )
    types = _object_types(d.get("object_types"))
    objects: list[ObjectSpec] = []
    for i, raw in enumerate(_req(d, "objects", "scenario") or []):
        w = f"objects[{i}]"
        o = _mapping(raw, w)
        tname = str(_req(o, "type", w))
        if tname not in types:
            raise ScenarioError(f"{w}.type: unknown object type {tname!r} (known: {sorted(types)})")
        loc, pose = _placed(o, w, locations, types, tname)
        objects.append(ObjectSpec(str(_req(o, "name", w)), tname, loc, pose))
    onames = [o.name for o in objects]
    if len(set(onames)) != len(onames):
        raise ScenarioError("objects: names must be unique")
    targets: dict[str, ObjectSpec] = {}
    for oname, spec in _mapping(d.get("targets", {}) or {}, "targets").items():
        w = f"targets.{oname}"
        if oname not in onames:
            raise ScenarioError(f"{w}: no object named {oname!r}")
        tname = objects[onames.index(oname)].type
        loc, pose = _placed(_mapping(spec, w), w, locations, types, tname)
        targets[str(oname)] = ObjectSpec(str(oname), tname, loc, pose)
    torso = float(robot.get("torso", 0.1))
    return Scenario(
        name=name,
        description=str(d.get("description", "")),
        seed=int(d.get("seed", 0)),
        map_x=_range(_req(m, "x", "map"), "map.x"),
        map_y=_range(_req(m, "y", "map"), "map.y"),
        robot_pose=Pose.from_xy_yaw(rx, ry, float(rpose.get("yaw", 0.0))),
        torso=torso,
        furniture=tuple(furniture),
        locations=locations,
        object_types=types,
        objects=tuple(objects),
        targets=targets,
        path=path,
    )


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a YAML path or a shipped scenario's name."""
    path = Path(source)
    if not path.suffix and not path.exists():
        path = scenario_path(str(source))
    if not path.is_file():
        raise ScenarioError(f"no scenario file {path}")
    with path.open() as f:
        data = yaml.safe_load(f)
    try:
        return parse_scenario(data, path)
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
