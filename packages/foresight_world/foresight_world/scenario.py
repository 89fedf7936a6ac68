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
    object_types:                  # optional: add types or replace built-in ones (object_types.py)
      jam: {shape: box|cylinder, size: [sx, sy, sz] | [radius, height], mass: kg, color: [...],
            grasps: [...], effort: N, opening: m}   # grasps, effort, opening: derived when left out
    objects:                       # initial configuration, resting on a location
      - {name: milk-1, type: milk, location: counter, xy: [x, y], yaw: rad}
    targets:                       # constant target pose per object (name → pose on a location)
      milk-1: {location: table, xy: [x, y], yaw: rad}

Every bad file is a :class:`ScenarioError` whose message names the offending key path
(``objects[2].location: unknown location 'sofa'``), never another exception. The loader
refuses what the schema does not say and what would exhaust the machine:

- a file larger than :data:`MAX_FILE_BYTES`, not UTF-8, not YAML, several documents, duplicate
  keys, nesting deeper than :data:`MAX_NESTING`, more than :data:`MAX_ALIASES` aliases
  (billion laughs), unknown keys;
- wrong types anywhere (numbers must be YAML numbers, not strings or booleans), NaN or
  infinite numbers, coordinates beyond ±:data:`MAX_COORDINATE` m, sizes that are not positive
  or larger than :data:`MAX_MAP_EXTENT`, colours outside [0, 1], masses that are not positive,
  grasps that are not standard and have no approach, efforts, openings and pregrasp offsets
  out of range, a type too large for any derived grasp;
- a map larger than :data:`MAX_MAP_EXTENT` × :data:`MAX_MAP_EXTENT` m (navigation plans on a
  0.1 m grid of the map: 50 m × 50 m is 251 001 cells), a robot outside the map, a torso outside
  the PR2's range, more than :data:`MAX_ENTRIES` furniture, locations, types, objects or targets,
  names longer than :data:`MAX_NAME_LENGTH`;
- a location that is not on its furniture's top, objects and targets outside their location.

The checks of plain values live in :mod:`.scenario_checks`, the safe YAML reader in
:mod:`.scenario_yaml`, object types and their grasps in :mod:`.object_types`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foresight.geometry import Pose

from . import pr2
from . import scenario_checks as check
from .object_types import ObjectType, builtin_object_types, parse_object_types
from .scenario_checks import (
    MAX_COORDINATE,
    MAX_DESCRIPTION_LENGTH,
    MAX_ENTRIES,
    MAX_MAP_EXTENT,
    MAX_NAME_LENGTH,
    ScenarioError,
)
from .scenario_yaml import MAX_ALIASES, MAX_FILE_BYTES, MAX_NESTING, read_yaml

__all__ = [
    "MAX_ALIASES",
    "MAX_COORDINATE",
    "MAX_ENTRIES",
    "MAX_FILE_BYTES",
    "MAX_MAP_EXTENT",
    "MAX_NAME_LENGTH",
    "MAX_NESTING",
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
    """Path of a shipped scenario (``breakfast``, ``breakfast_jam``, ``galley_kitchen``, ``island_kitchen``)."""
    return SCENARIO_DIR / f"{name}.yaml"


_FURNITURE_KEYS = ("name", "size", "position", "yaw", "color")
_LOCATION_KEYS = ("furniture", "x", "y")
_OBJECT_KEYS = ("name", "type", "location", "xy", "yaw")
_TARGET_KEYS = ("location", "xy", "yaw")
_TOP_KEYS = (
    "name", "description", "seed", "map", "robot", "furniture", "locations", "object_types", "objects", "targets",
)  # fmt: skip


def _furniture(data: Any) -> list[Furniture]:
    furniture: list[Furniture] = []
    for i, raw in enumerate(check.list_of(check.required(data, "furniture", "scenario"), "furniture")):
        w = f"furniture[{i}]"
        f = check.mapping(raw, w, _FURNITURE_KEYS)
        size = check.sizes(check.required(f, "size", w), 3, f"{w}.size")
        pos = check.floats(check.required(f, "position", w), 3, f"{w}.position")
        furniture.append(
            Furniture(
                check.name(check.required(f, "name", w), f"{w}.name"),
                (size[0], size[1], size[2]),
                (pos[0], pos[1], pos[2]),
                check.number(f.get("yaw", 0.0), f"{w}.yaw"),
                check.color(f.get("color", [0.7, 0.65, 0.55, 1.0]), f"{w}.color"),
            )
        )
    names = [f.name for f in furniture]
    if len(set(names)) != len(names):
        raise ScenarioError("furniture: names must be unique")
    return furniture


_ON_TOP_TOLERANCE = 0.01
"""m a location may reach beyond its furniture's top (rounding in hand-written files)."""


def _locations(data: Any, furniture: list[Furniture]) -> dict[str, Location]:
    by_name = {f.name: f for f in furniture}
    locations: dict[str, Location] = {}
    for lname, raw in check.mapping(check.required(data, "locations", "scenario"), "locations").items():
        w = check.at("locations", lname)
        check.name(lname, w)
        spec = check.mapping(raw, w, _LOCATION_KEYS)
        fname = check.required(spec, "furniture", w)
        if not isinstance(fname, str) or fname not in by_name:
            raise ScenarioError(f"{w}.furniture: unknown furniture {check.show(fname)}")
        piece = by_name[fname]
        x = check.range_of(check.required(spec, "x", w), f"{w}.x")
        y = check.range_of(check.required(spec, "y", w), f"{w}.y")
        # The top's axis-aligned bounding box (the piece may be turned by its yaw).
        c, s = abs(math.cos(piece.yaw)), abs(math.sin(piece.yaw))
        hx = (c * piece.size[0] + s * piece.size[1]) / 2.0 + _ON_TOP_TOLERANCE
        hy = (s * piece.size[0] + c * piece.size[1]) / 2.0 + _ON_TOP_TOLERANCE
        px, py = piece.position[0], piece.position[1]
        if x[0] < px - hx or x[1] > px + hx or y[0] < py - hy or y[1] > py + hy:
            raise ScenarioError(f"{w}: region x {list(x)}, y {list(y)} is not on the top of {fname!r}")
        locations[lname] = Location(lname, fname, x, y, piece.top)
    return locations


def _placed(
    spec: Mapping[str, Any], where: str, locations: dict[str, Location], types: dict[str, ObjectType], type_name: str
) -> tuple[str, Pose]:
    loc_name = check.required(spec, "location", where)
    if not isinstance(loc_name, str) or loc_name not in locations:
        raise ScenarioError(
            f"{where}.location: unknown location {check.show(loc_name)} (known: {check.show(sorted(locations))})"
        )
    loc = locations[loc_name]
    x, y = check.floats(check.required(spec, "xy", where), 2, f"{where}.xy")
    if not loc.contains(x, y):
        raise ScenarioError(f"{where}.xy: ({x}, {y}) is outside location {loc_name!r}")
    z = loc.z + types[type_name].height / 2.0
    return loc_name, Pose.from_xy_yaw(x, y, check.number(spec.get("yaw", 0.0), f"{where}.yaw"), z)


def _objects(data: Any, locations: dict[str, Location], types: dict[str, ObjectType]) -> list[ObjectSpec]:
    objects: list[ObjectSpec] = []
    for i, raw in enumerate(check.list_of(check.required(data, "objects", "scenario"), "objects")):
        w = f"objects[{i}]"
        o = check.mapping(raw, w, _OBJECT_KEYS)
        tname = check.required(o, "type", w)
        if not isinstance(tname, str) or tname not in types:
            raise ScenarioError(
                f"{w}.type: unknown object type {check.show(tname)} (known: {check.show(sorted(types))})"
            )
        name = check.name(check.required(o, "name", w), f"{w}.name")
        loc, pose = _placed(o, w, locations, types, tname)
        objects.append(ObjectSpec(name, tname, loc, pose))
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        raise ScenarioError("objects: names must be unique")
    return objects


def _robot(data: Any, map_x: tuple[float, float], map_y: tuple[float, float]) -> tuple[Pose, float]:
    robot = check.mapping(data.get("robot", {}), "robot", ("pose", "torso"))
    rpose = check.mapping(robot.get("pose", {"xy": [0.0, 0.0]}), "robot.pose", ("xy", "yaw"))
    rx, ry = check.floats(check.required(rpose, "xy", "robot.pose"), 2, "robot.pose.xy")
    if not (map_x[0] <= rx <= map_x[1] and map_y[0] <= ry <= map_y[1]):
        raise ScenarioError(f"robot.pose.xy: ({rx}, {ry}) is outside the map")
    yaw = check.number(rpose.get("yaw", 0.0), "robot.pose.yaw")
    torso = check.number(robot.get("torso", 0.1), "robot.torso")
    lo, hi = pr2.TORSO_LIMITS
    if not lo <= torso <= hi:
        raise ScenarioError(f"robot.torso: {torso:g} is outside the torso's range [{lo}, {hi}]")
    return Pose.from_xy_yaw(rx, ry, yaw), torso


def _map(data: Any) -> tuple[tuple[float, float], tuple[float, float]]:
    m = check.mapping(check.required(data, "map", "scenario"), "map", ("x", "y"))
    ranges = []
    for axis in ("x", "y"):
        lo, hi = check.range_of(check.required(m, axis, "map"), f"map.{axis}")
        if hi - lo > MAX_MAP_EXTENT:
            raise ScenarioError(f"map.{axis}: {hi - lo:g} m is larger than the maximum {MAX_MAP_EXTENT:g} m")
        ranges.append((lo, hi))
    return ranges[0], ranges[1]


def parse_scenario(data: Any, path: Path | None = None) -> Scenario:
    """Validate plain data (as loaded from YAML) and build a :class:`Scenario` (ScenarioError if bad)."""
    d = check.mapping(data, "scenario", _TOP_KEYS)
    name = check.name(check.required(d, "name", "scenario"), "name")
    description = check.text(d.get("description", ""), "description", MAX_DESCRIPTION_LENGTH)
    seed = check.seed(d.get("seed", 0), "seed")
    map_x, map_y = _map(d)
    robot_pose, torso = _robot(d, map_x, map_y)
    furniture = _furniture(d)
    locations = _locations(d, furniture)
    types = parse_object_types(d.get("object_types"), builtin_object_types())
    objects = _objects(d, locations, types)
    onames = [o.name for o in objects]
    targets: dict[str, ObjectSpec] = {}
    raw_targets = d.get("targets", {})
    for oname, spec in check.mapping(raw_targets if raw_targets is not None else {}, "targets").items():
        w = check.at("targets", oname)
        if oname not in onames:
            raise ScenarioError(f"{w}: no object named {check.show(oname)}")
        tname = objects[onames.index(oname)].type
        loc, pose = _placed(check.mapping(spec, w, _TARGET_KEYS), w, locations, types, tname)
        targets[oname] = ObjectSpec(oname, tname, loc, pose)
    return Scenario(
        name=name,
        description=description,
        seed=seed,
        map_x=map_x,
        map_y=map_y,
        robot_pose=robot_pose,
        torso=torso,
        furniture=tuple(furniture),
        locations=locations,
        object_types=types,
        objects=tuple(objects),
        targets=targets,
        path=path,
    )


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a YAML path or a shipped scenario's name (ScenarioError if bad)."""
    path = Path(source)
    if not path.suffix and not path.exists():
        path = scenario_path(str(source))
    if not path.is_file():
        raise ScenarioError(f"no scenario file {path}")
    try:
        return parse_scenario(read_yaml(path), path)
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
