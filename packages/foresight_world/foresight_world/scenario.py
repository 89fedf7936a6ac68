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

Every bad file is a :class:`ScenarioError` whose message names the offending key path
(``objects[2].location: unknown location 'sofa'``), never another exception. The loader
refuses what the schema does not say and what would exhaust the machine:

- a file larger than :data:`MAX_FILE_BYTES`, not UTF-8, not YAML, several documents, duplicate
  keys, nesting deeper than :data:`MAX_NESTING`, more than :data:`MAX_ALIASES` aliases
  (billion laughs), unknown keys;
- wrong types anywhere (numbers must be YAML numbers, not strings or booleans), NaN or
  infinite numbers, coordinates beyond ±:data:`MAX_COORDINATE` m, sizes that are not positive
  or larger than :data:`MAX_MAP_EXTENT`, colours outside [0, 1], masses that are not positive;
- a map larger than :data:`MAX_MAP_EXTENT` × :data:`MAX_MAP_EXTENT` m (navigation plans on a
  0.1 m grid of the map: 50 m × 50 m is 251 001 cells), a robot outside the map, a torso outside
  the PR2's range, more than :data:`MAX_ENTRIES` furniture, locations, types, objects or targets,
  names longer than :data:`MAX_NAME_LENGTH`;
- a location that is not on its furniture's top, objects and targets outside their location.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from foresight.geometry import Pose

from . import pr2

__all__ = [
    "DEFAULT_OBJECT_TYPES",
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

MAX_FILE_BYTES = 1024 * 1024
"""Largest scenario file read (the shipped ones are about 4 KB)."""
MAX_NESTING = 32
"""Deepest YAML nesting accepted (the schema needs 4 levels)."""
MAX_ALIASES = 32
"""Most YAML aliases (``*name``) in one file: enough to reuse a colour, too few for billion laughs."""
MAX_MAP_EXTENT = 50.0
"""Largest side of the map, m; also the largest size of a piece of furniture or an object."""
MAX_COORDINATE = 1000.0
"""Largest absolute coordinate, m."""
MAX_ENTRIES = 256
"""Most furniture pieces, locations, object types, objects or targets."""
MAX_NAME_LENGTH = 128
"""Longest name of a scenario, furniture piece, location, object type or object."""
MAX_DESCRIPTION_LENGTH = 10_000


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


# --- validating plain data -------------------------------------------------------------------
_REPR = reprlib.Repr()
"""Bounded ``repr`` for error messages (a value may be huge or refer to itself)."""
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 60, 60
_REPR.maxtuple = _REPR.maxlist = _REPR.maxdict = _REPR.maxset = 6


def _show(value: Any) -> str:
    return _REPR.repr(value)


def _at(where: str, key: Any) -> str:
    """The key path of ``key`` under ``where``; odd keys (long, not printable) in ``repr`` form."""
    if isinstance(key, str) and key.isprintable() and 0 < len(key) <= 40:
        return key if where == "scenario" else f"{where}.{key}"
    return f"{where}[{_show(key)}]"


def _mapping(value: Any, where: str, keys: tuple[str, ...] | None = None) -> Mapping[str, Any]:
    """``value`` as a mapping with string keys (only ``keys``, when given)."""
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{where}: expected a mapping, got {type(value).__name__}")
    if len(value) > MAX_ENTRIES:
        raise ScenarioError(f"{where}: more than {MAX_ENTRIES} entries")
    for key in value:
        if not isinstance(key, str):
            raise ScenarioError(f"{where}: keys must be strings, got {_show(key)}")
        if keys is not None and key not in keys:
            raise ScenarioError(f"{_at(where, key)}: unknown key (known: {', '.join(keys)})")
    return value


def _list(value: Any, where: str) -> list[Any]:
    """``value`` as a list (``None`` is an empty one) of at most :data:`MAX_ENTRIES` entries."""
    if value is None:
        return []
    if not isinstance(value, list | tuple):
        raise ScenarioError(f"{where}: expected a list, got {type(value).__name__}")
    if len(value) > MAX_ENTRIES:
        raise ScenarioError(f"{where}: more than {MAX_ENTRIES} entries")
    return list(value)


def _req(d: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in d:
        raise ScenarioError(f"{where}: missing required key {key!r}")
    return d[key]


def _number(value: Any, where: str, limit: float = MAX_COORDINATE) -> float:
    """A finite YAML number (not a string or boolean) with ``|value| <= limit``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"{where}: expected a number, got {_show(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ScenarioError(f"{where}: expected a finite number, got {_show(value)}")
    if abs(number) > limit:
        raise ScenarioError(f"{where}: {number:g} is beyond ±{limit:g}")
    return number


def _floats(value: Any, n: int | None, where: str, limit: float = MAX_COORDINATE) -> tuple[float, ...]:
    if not isinstance(value, list | tuple) or (n is not None and len(value) != n) or len(value) > 16:
        raise ScenarioError(f"{where}: expected a list of {n if n is not None else 'some'} numbers, got {_show(value)}")
    return tuple(_number(v, f"{where}[{i}]", limit) for i, v in enumerate(value))


def _sizes(value: Any, n: int, where: str) -> tuple[float, ...]:
    size = _floats(value, n, where, MAX_MAP_EXTENT)
    if min(size) <= 0:
        raise ScenarioError(f"{where}: sizes must be positive, got {_show(value)}")
    return size


def _range(value: Any, where: str) -> tuple[float, float]:
    lo, hi = _floats(value, 2, where)
    if lo >= hi:
        raise ScenarioError(f"{where}: empty range {_show(value)}")
    return (lo, hi)


def _text(value: Any, where: str, limit: int = MAX_NAME_LENGTH) -> str:
    if not isinstance(value, str):
        raise ScenarioError(f"{where}: expected a string, got {_show(value)}")
    if len(value) > limit:
        raise ScenarioError(f"{where}: longer than {limit} characters")
    return value


def _name(value: Any, where: str) -> str:
    """A non-empty printable name of at most :data:`MAX_NAME_LENGTH` characters."""
    text = _text(value, where)
    if not text or not text.isprintable():
        raise ScenarioError(f"{where}: a name must be non-empty and printable, got {_show(value)}")
    return text


def _color(value: Any, where: str) -> tuple[float, float, float, float]:
    c = _floats(value, None, where, 1.0)
    if len(c) == 3:
        c = (*c, 1.0)
    if len(c) != 4:
        raise ScenarioError(f"{where}: a colour has 3 or 4 components")
    if min(c) < 0.0:
        raise ScenarioError(f"{where}: colour components lie in [0, 1]")
    return (c[0], c[1], c[2], c[3])


def _seed(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 2**31 - 1:
        raise ScenarioError(f"{where}: expected an integer in [0, 2147483647], got {_show(value)}")
    return value


_TYPE_KEYS = ("shape", "size", "mass", "color")
_FURNITURE_KEYS = ("name", "size", "position", "yaw", "color")
_LOCATION_KEYS = ("furniture", "x", "y")
_OBJECT_KEYS = ("name", "type", "location", "xy", "yaw")
_TARGET_KEYS = ("location", "xy", "yaw")
_TOP_KEYS = (
    "name", "description", "seed", "map", "robot", "furniture", "locations", "object_types", "objects", "targets",
)  # fmt: skip


def _object_types(data: Any) -> dict[str, ObjectType]:
    types = dict(DEFAULT_OBJECT_TYPES)
    for name, raw in _mapping(data if data is not None else {}, "object_types").items():
        w = _at("object_types", name)
        _name(name, w)
        spec = _mapping(raw, w, _TYPE_KEYS)
        shape = _req(spec, "shape", w)
        if shape not in ("box", "cylinder"):
            raise ScenarioError(f"{w}.shape: expected 'box' or 'cylinder', got {_show(shape)}")
        size = _sizes(_req(spec, "size", w), 3 if shape == "box" else 2, f"{w}.size")
        mass = _number(spec.get("mass", 0.3), f"{w}.mass", 1000.0)
        if mass <= 0:
            raise ScenarioError(f"{w}.mass: must be positive, got {mass:g}")
        color = _color(spec.get("color", [0.5, 0.5, 0.5, 1.0]), f"{w}.color")
        types[name] = ObjectType(name, shape, size, mass, color)
    return types


def _furniture(data: Any) -> list[Furniture]:
    furniture: list[Furniture] = []
    for i, raw in enumerate(_list(_req(data, "furniture", "scenario"), "furniture")):
        w = f"furniture[{i}]"
        f = _mapping(raw, w, _FURNITURE_KEYS)
        size = _sizes(_req(f, "size", w), 3, f"{w}.size")
        pos = _floats(_req(f, "position", w), 3, f"{w}.position")
        furniture.append(
            Furniture(
                _name(_req(f, "name", w), f"{w}.name"),
                (size[0], size[1], size[2]),
                (pos[0], pos[1], pos[2]),
                _number(f.get("yaw", 0.0), f"{w}.yaw"),
                _color(f.get("color", [0.7, 0.65, 0.55, 1.0]), f"{w}.color"),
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
    for lname, raw in _mapping(_req(data, "locations", "scenario"), "locations").items():
        w = _at("locations", lname)
        _name(lname, w)
        spec = _mapping(raw, w, _LOCATION_KEYS)
        fname = _req(spec, "furniture", w)
        if not isinstance(fname, str) or fname not in by_name:
            raise ScenarioError(f"{w}.furniture: unknown furniture {_show(fname)}")
        piece = by_name[fname]
        x, y = _range(_req(spec, "x", w), f"{w}.x"), _range(_req(spec, "y", w), f"{w}.y")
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
    loc_name = _req(spec, "location", where)
    if not isinstance(loc_name, str) or loc_name not in locations:
        raise ScenarioError(f"{where}.location: unknown location {_show(loc_name)} (known: {_show(sorted(locations))})")
    loc = locations[loc_name]
    x, y = _floats(_req(spec, "xy", where), 2, f"{where}.xy")
    if not loc.contains(x, y):
        raise ScenarioError(f"{where}.xy: ({x}, {y}) is outside location {loc_name!r}")
    z = loc.z + types[type_name].height / 2.0
    return loc_name, Pose.from_xy_yaw(x, y, _number(spec.get("yaw", 0.0), f"{where}.yaw"), z)


def _objects(data: Any, locations: dict[str, Location], types: dict[str, ObjectType]) -> list[ObjectSpec]:
    objects: list[ObjectSpec] = []
    for i, raw in enumerate(_list(_req(data, "objects", "scenario"), "objects")):
        w = f"objects[{i}]"
        o = _mapping(raw, w, _OBJECT_KEYS)
        tname = _req(o, "type", w)
        if not isinstance(tname, str) or tname not in types:
            raise ScenarioError(f"{w}.type: unknown object type {_show(tname)} (known: {_show(sorted(types))})")
        name = _name(_req(o, "name", w), f"{w}.name")
        loc, pose = _placed(o, w, locations, types, tname)
        objects.append(ObjectSpec(name, tname, loc, pose))
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        raise ScenarioError("objects: names must be unique")
    return objects


def _robot(data: Any, map_x: tuple[float, float], map_y: tuple[float, float]) -> tuple[Pose, float]:
    robot = _mapping(data.get("robot", {}), "robot", ("pose", "torso"))
    rpose = _mapping(robot.get("pose", {"xy": [0.0, 0.0]}), "robot.pose", ("xy", "yaw"))
    rx, ry = _floats(_req(rpose, "xy", "robot.pose"), 2, "robot.pose.xy")
    if not (map_x[0] <= rx <= map_x[1] and map_y[0] <= ry <= map_y[1]):
        raise ScenarioError(f"robot.pose.xy: ({rx}, {ry}) is outside the map")
    yaw = _number(rpose.get("yaw", 0.0), "robot.pose.yaw")
    torso = _number(robot.get("torso", 0.1), "robot.torso")
    lo, hi = pr2.TORSO_LIMITS
    if not lo <= torso <= hi:
        raise ScenarioError(f"robot.torso: {torso:g} is outside the torso's range [{lo}, {hi}]")
    return Pose.from_xy_yaw(rx, ry, yaw), torso


def _map(data: Any) -> tuple[tuple[float, float], tuple[float, float]]:
    m = _mapping(_req(data, "map", "scenario"), "map", ("x", "y"))
    ranges = []
    for axis in ("x", "y"):
        lo, hi = _range(_req(m, axis, "map"), f"map.{axis}")
        if hi - lo > MAX_MAP_EXTENT:
            raise ScenarioError(f"map.{axis}: {hi - lo:g} m is larger than the maximum {MAX_MAP_EXTENT:g} m")
        ranges.append((lo, hi))
    return ranges[0], ranges[1]


def parse_scenario(data: Any, path: Path | None = None) -> Scenario:
    """Validate plain data (as loaded from YAML) and build a :class:`Scenario` (ScenarioError if bad)."""
    d = _mapping(data, "scenario", _TOP_KEYS)
    name = _name(_req(d, "name", "scenario"), "name")
    description = _text(d.get("description", ""), "description", MAX_DESCRIPTION_LENGTH)
    seed = _seed(d.get("seed", 0), "seed")
    map_x, map_y = _map(d)
    robot_pose, torso = _robot(d, map_x, map_y)
    furniture = _furniture(d)
    locations = _locations(d, furniture)
    types = _object_types(d.get("object_types"))
    objects = _objects(d, locations, types)
    onames = [o.name for o in objects]
    targets: dict[str, ObjectSpec] = {}
    raw_targets = d.get("targets", {})
    for oname, spec in _mapping(raw_targets if raw_targets is not None else {}, "targets").items():
        w = _at("targets", oname)
        if oname not in onames:
            raise ScenarioError(f"{w}: no object named {_show(oname)}")
        tname = objects[onames.index(oname)].type
        loc, pose = _placed(_mapping(spec, w, _TARGET_KEYS), w, locations, types, tname)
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


# --- reading YAML safely ----------------------------------------------------------------------
class _LimitedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with limits on nesting and aliases, refusing duplicate keys."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        """Compose one node, counting aliases and nesting (the composer recurses)."""
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
                raise ScenarioError(f"line {line}: more than {MAX_ALIASES} aliases")
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
                raise ScenarioError(f"line {line}: nested deeper than {MAX_NESTING} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        """A mapping; a key given twice is an error (YAML would keep the last silently)."""
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = self.construct_object(key_node, deep=False)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:
                    continue  # unhashable: the base class reports it
                if duplicate:
                    line = key_node.start_mark.line + 1
                    raise ScenarioError(f"line {line}: key {_show(key)} given twice")
        return super().construct_mapping(node, deep=deep)


def _yaml_error(e: yaml.YAMLError) -> str:
    """One line for a YAML error: what and where."""
    if isinstance(e, yaml.MarkedYAMLError):
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        what = " ".join(part for part in (e.context, e.problem) if part)
        return f"{where}{what}"
    return " ".join(str(e).split())


def _read_yaml(path: Path) -> Any:
    """The single YAML document of ``path`` as plain data, within the limits."""
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ScenarioError(f"cannot read: {e.strerror or e}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(f"larger than {MAX_FILE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(f"not UTF-8 text (byte {e.start})") from None
    loader: _LimitedLoader | None = None
    try:
        loader = _LimitedLoader(text)  # its reader already refuses control characters
        return loader.get_single_data()
    except yaml.YAMLError as e:
        raise ScenarioError(f"YAML: {_yaml_error(e)}") from None
    except RecursionError:  # not reached with MAX_NESTING; a last guard for the constructor
        raise ScenarioError(f"nested deeper than {MAX_NESTING} levels") from None
    finally:
        if loader is not None:
            loader.dispose()


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a YAML path or a shipped scenario's name (ScenarioError if bad)."""
    path = Path(source)
    if not path.suffix and not path.exists():
        path = scenario_path(str(source))
    if not path.is_file():
        raise ScenarioError(f"no scenario file {path}")
    try:
        return parse_scenario(_read_yaml(path), path)
    except ScenarioError as e:
        raise ScenarioError(f"{path.name}: {e}") from None
