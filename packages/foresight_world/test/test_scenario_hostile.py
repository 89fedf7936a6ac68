"""Hostile and broken scenario files: each one is a one-line ScenarioError naming the key, fast and small.

The explicit cases cover every class of issue #16 (syntax, types, nesting, aliases, NaN and
infinite numbers, sizes, maps, poses, objects outside locations); the hypothesis tests feed
random structures, mutated valid scenarios and mutated YAML text to the loader, which must
answer with a ScenarioError or a valid scenario and nothing else.
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path
from typing import Any

import pytest
import yaml
from foresight_world.scenario import (
    MAX_ALIASES,
    MAX_FILE_BYTES,
    MAX_MAP_EXTENT,
    MAX_NESTING,
    Scenario,
    ScenarioError,
    load_scenario,
    parse_scenario,
    scenario_path,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.configuration import set_hypothesis_home_dir

set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "foresight-hypothesis")  # not .hypothesis/ in the checkout

BREAKFAST = scenario_path("breakfast").read_text()
BASE: dict[str, Any] = yaml.safe_load(BREAKFAST)

FUZZ = settings(
    max_examples=100,
    deadline=2000,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _with(path: str, value: Any, *, delete: bool = False) -> dict[str, Any]:
    """A copy of breakfast with the value at ``path`` (``a.b[2].c``) replaced or deleted."""
    data = copy.deepcopy(BASE)
    keys: list[str | int] = []
    for part in path.replace("[", ".[").split("."):
        keys.append(int(part[1:-1]) if part.startswith("[") else part)
    node: Any = data
    for key in keys[:-1]:
        node = node[key]
    if delete:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return data


def _yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False)


def _jam(**fields: Any) -> str:
    """Breakfast with a jam type whose fields are ``fields`` over the README's jam."""
    jam = {"shape": "cylinder", "size": [0.035, 0.09], "mass": 0.3, **fields}
    return _yaml({**BASE, "object_types": {"jam": jam}})


def _billion_laughs(levels: int = 9, width: int = 9) -> str:
    lines = ['a0: &a0 ["lol"]']
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    return "\n".join(lines) + f"\nname: *a{levels}\n"


# (case, file text, a fragment the one-line error must contain)
HOSTILE: list[tuple[str, str, str]] = [
    # YAML syntax and encoding
    ("unclosed flow", "name: [\n", "YAML: line"),
    ("bad indentation", "name: x\n  map: 3\n bad: 4\n", "YAML: line"),
    ("tab indentation", "name: x\nmap:\n\tx: [0, 1]\n", "YAML: line"),
    ("two documents", "name: a\n---\nname: b\n", "YAML: line"),
    ("unknown tag", "name: !!python/object:os.system ls\n", "YAML: line"),
    ("not utf-8", "name: caf\udcff\n", "not UTF-8"),
    ("control character", "name: a\x07b\n", "YAML"),
    ("undefined alias", "name: *nope\n", "YAML: line"),
    ("duplicate key", BREAKFAST + "seed: 8\n", "key 'seed' given twice"),
    ("empty file", "", "scenario: expected a mapping"),
    ("a list", "- 1\n- 2\n", "scenario: expected a mapping"),
    ("a scalar", "just text\n", "scenario: expected a mapping"),
    # limits of the loader
    ("billion laughs", _billion_laughs(), f"more than {MAX_ALIASES} aliases"),
    ("billion laughs in a list", _billion_laughs(4, 12), f"more than {MAX_ALIASES} aliases"),
    ("20k-deep lists", "name: " + "[" * 20000 + "]" * 20000 + "\n", f"deeper than {MAX_NESTING}"),
    ("20k-deep mappings", "name: " + "{a: " * 20000 + "1" + "}" * 20000 + "\n", f"deeper than {MAX_NESTING}"),
    ("huge file", "name: x\ndescription: '" + "x" * (MAX_FILE_BYTES + 10) + "'\n", f"larger than {MAX_FILE_BYTES}"),
    ("unknown top key", _yaml({**BASE, "robott": {}}), "robott: unknown key"),
    ("unknown nested key", _yaml(_with("objects[1].colour", [1, 0, 0])), "objects[1].colour: unknown key"),
    # wrong types anywhere
    ("name a list", _yaml(_with("name", [1, 2])), "name: expected a string"),
    ("name a number", _yaml(_with("name", 12)), "name: expected a string"),
    ("seed a string", _yaml(_with("seed", "seven")), "seed: expected an integer"),
    ("seed a float", _yaml(_with("seed", 7.5)), "seed: expected an integer"),
    ("seed huge", _yaml(_with("seed", 2**70)), "seed: expected an integer"),
    ("map a list", _yaml(_with("map", [0, 4])), "map: expected a mapping"),
    ("map.x a string", _yaml(_with("map.x", "0..4")), "map.x: expected a list"),
    ("map.x of strings", _yaml(_with("map.x", ["0", "4"])), "map.x[0]: expected a number"),
    ("map.x booleans", _yaml(_with("map.x", [False, True])), "map.x[0]: expected a number"),
    ("robot a string", _yaml(_with("robot", "pr2")), "robot: expected a mapping"),
    ("robot yaw a string", _yaml(_with("robot.pose.yaw", "north")), "robot.pose.yaw: expected a number"),
    ("furniture a mapping", _yaml(_with("furniture", {"a": 1})), "furniture: expected a list"),
    ("furniture entry a string", _yaml(_with("furniture[2]", "counter")), "furniture[2]: expected a mapping"),
    ("furniture name missing", _yaml(_with("furniture[0].name", None, delete=True)), "furniture[0]: missing"),
    ("furniture size of 2", _yaml(_with("furniture[3].size", [1, 2])), "furniture[3].size"),
    ("furniture colour a string", _yaml(_with("furniture[0].color", "red")), "furniture[0].color"),
    ("locations a list", _yaml(_with("locations", ["counter"])), "locations: expected a mapping"),
    ("location key a number", BREAKFAST.replace("  counter: {furniture", "  7: {furniture"), "keys must be strings"),
    ("location furniture a list", _yaml(_with("locations.table.furniture", ["t"])), "locations.table.furniture"),
    ("object type a list", _yaml(_with("objects[0].type", ["milk"])), "objects[0].type: unknown object type"),
    ("object xy a mapping", _yaml(_with("objects[0].xy", {"x": 1})), "objects[0].xy: expected a list"),
    ("object yaw a list", _yaml(_with("objects[4].yaw", [0])), "objects[4].yaw: expected a number"),
    ("targets a list", _yaml(_with("targets", [1])), "targets: expected a mapping"),
    ("target of no object", _yaml(_with("targets.ghost", {"location": "table", "xy": [0.5, 1.5]})), "targets.ghost"),
    ("object_types a list", _yaml({**BASE, "object_types": ["jam"]}), "object_types: expected a mapping"),
    ("object shape unknown", _yaml({**BASE, "object_types": {"jam": {"shape": "cone", "size": [1]}}}), "shape"),
    # object types' grasps
    ("grasp not standard", _jam(grasps=["handle"]), "object_types.jam.grasps[0]: 'handle' is not a standard grasp"),
    ("grasps a string", _jam(grasps="back"), "object_types.jam.grasps: expected a list"),
    ("no grasps", _jam(grasps=[]), "object_types.jam.grasps: a type needs at least one grasp"),
    ("grasp twice", _jam(grasps=["back", {"name": "back"}]), "object_types.jam.grasps: names must be unique"),
    ("20 grasps", _jam(grasps=[{"name": f"g{i}", "approach": "-z"} for i in range(20)]), "more than 16 entries"),
    ("grasp a number", _jam(grasps=[3]), "object_types.jam.grasps[0]: expected a mapping"),
    ("grasp without approach", _jam(grasps=[{"name": "lid"}]), "grasps[0]: missing required key 'approach'"),
    ("grasp approach +z", _jam(grasps=[{"name": "lid", "approach": "+z"}]), "grasps[0].approach: expected one of"),
    ("grasp approach not its name's", _jam(grasps=[{"name": "back", "approach": "-z"}]), "'back' approaches along +x"),
    ("grasp unknown key", _jam(grasps=[{"name": "top", "force": 3}]), "object_types.jam.grasps[0].force: unknown key"),
    ("grasp name empty", _jam(grasps=[{"name": "", "approach": "-z"}]), "grasps[0].name: a name must be non-empty"),
    ("pregrasp negative", _jam(grasps=[{"name": "top", "pregrasp": -0.1}]), "grasps[0].pregrasp: expected more than 0"),
    ("pregrasp 5 m", _jam(grasps=[{"name": "top", "pregrasp": 5}]), "grasps[0].pregrasp: expected more than 0"),
    ("effort 1000 N", _jam(effort=1000), "object_types.jam.effort: expected more than 0 and at most 200 N"),
    ("effort zero", _jam(effort=0), "object_types.jam.effort: expected more than 0"),
    ("effort a string", _jam(effort="strong"), "object_types.jam.effort: expected a number"),
    ("effort nan", _jam(effort=math.nan), "object_types.jam.effort: expected a finite number"),
    ("opening 0.5 m", _jam(opening=0.5), "object_types.jam.opening: expected more than 0 and at most 0.1 m"),
    ("opening infinite", _jam(opening=math.inf), "object_types.jam.opening: expected a finite number"),
    ("too wide to grasp", _jam(shape="box", size=[0.3, 0.3, 0.2]), "object_types.jam: no grasp can be derived"),
    # NaN, infinity and huge numbers
    ("nan robot x", BREAKFAST.replace("xy: [2.2, 1.6]", "xy: [.nan, 1.6]"), "robot.pose.xy[0]: expected a finite"),
    ("inf robot yaw", BREAKFAST.replace("yaw: 1.5708}", "yaw: .inf}"), "robot.pose.yaw: expected a finite"),
    ("nan torso", BREAKFAST.replace("torso: 0.15", "torso: .nan"), "robot.torso: expected a finite"),
    ("nan object yaw", _yaml(_with("objects[0].yaw", math.nan)), "objects[0].yaw: expected a finite"),
    ("inf target xy", _yaml(_with("targets.milk-1.xy", [math.inf, 1.3])), "targets.milk-1.xy[0]"),
    ("nan furniture size", _yaml(_with("furniture[0].size", [4.2, math.nan, 2.0])), "furniture[0].size[1]"),
    ("-inf position", _yaml(_with("furniture[1].position", [-math.inf, 0, 1])), "furniture[1].position[0]"),
    ("1e308 coordinate", _yaml(_with("furniture[1].position", [1e308, 0, 1])), "furniture[1].position[0]"),
    ("huge integer", _yaml(_with("objects[0].xy", [10**400, 1])), "objects[0].xy[0]"),
    ("nan colour", _yaml(_with("furniture[0].color", [math.nan, 0, 0, 1])), "furniture[0].color[0]"),
    ("colour 300", _yaml(_with("furniture[0].color", [300, 0, 0])), "furniture[0].color[0]"),
    # sizes, maps and poses
    ("negative furniture size", _yaml(_with("furniture[2].size", [1.8, -0.6, 0.9])), "sizes must be positive"),
    ("zero furniture size", _yaml(_with("furniture[2].size", [0, 0.6, 0.9])), "sizes must be positive"),
    ("furniture 1 km", _yaml(_with("furniture[2].size", [1000, 0.6, 0.9])), "furniture[2].size[0]"),
    ("negative object size", _yaml({**BASE, "object_types": {"milk": {"shape": "box", "size": [-1, 1, 1]}}}), "size"),
    ("zero mass", _yaml({**BASE, "object_types": {"jam": {"shape": "box", "size": [1, 1, 1], "mass": 0}}}), "mass"),
    ("empty map", _yaml(_with("map.x", [4.0, 0.0])), "map.x: empty range"),
    ("400 m map", _yaml(_with("map.x", [0.0, 400.0])), f"maximum {MAX_MAP_EXTENT:g} m"),
    ("4000 m map", _yaml(_with("map.y", [-2000.0, 2000.0])), "map.y[0]: -2000 is beyond ±1000"),
    ("infinite map", _yaml(_with("map.y", [-math.inf, math.inf])), "map.y[0]: expected a finite"),
    ("robot off the map", _yaml(_with("robot.pose.xy", [9.0, 1.0])), "robot.pose.xy: (9.0, 1.0) is outside the map"),
    ("torso 5 m", _yaml(_with("robot.torso", 5.0)), "robot.torso: 5 is outside"),
    ("torso negative", _yaml(_with("robot.torso", -0.5)), "robot.torso"),
    # objects outside locations, locations off their furniture
    ("object off its location", _yaml(_with("objects[1].xy", [3.0, 0.5])), "objects[1].xy: (3.0, 0.5) is outside"),
    ("target off its location", _yaml(_with("targets.cup-1.xy", [0.1, 0.1])), "targets.cup-1.xy"),
    ("unknown location", _yaml(_with("objects[2].location", "sofa")), "objects[2].location: unknown location 'sofa'"),
    ("location off its furniture", _yaml(_with("locations.table.x", [0.3, 3.0])), "is not on the top of 'table'"),
    ("duplicate object names", _yaml(_with("objects[1].name", "milk-1")), "objects: names must be unique"),
    ("empty name", _yaml(_with("objects[1].name", "")), "objects[1].name: a name must be non-empty"),
    ("escape in a name", _yaml(_with("objects[1].name", "cup\x1b[2J")), "objects[1].name: a name must be"),
    ("name of 10k characters", _yaml(_with("furniture[0].name", "w" * 10000)), "longer than"),
    (
        "300 objects",
        _yaml(_with("objects", [{**copy.deepcopy(BASE["objects"][0]), "name": f"o{i}"} for i in range(300)])),
        "more than 256",
    ),
]


_PROBE = textwrap.dedent(
    """
    import json, resource, sys, time
    from pathlib import Path
    from foresight_world.scenario import ScenarioError, load_scenario

    def vm_bytes():
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
        raise RuntimeError("no VmSize")

    # At most 200 MB more address space than after the imports: a bomb ends in MemoryError.
    cap = vm_bytes() + 200 * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    results = []
    for path in sys.argv[1:]:
        start, cpu = time.perf_counter(), time.process_time()
        try:
            load_scenario(path)
            outcome, message = "loaded", ""
        except ScenarioError as e:
            outcome, message = "ScenarioError", str(e)
        except BaseException as e:  # the test reports what escaped
            outcome, message = type(e).__name__, str(e)[:200]
        results.append({"path": path, "outcome": outcome, "message": message,
                        "seconds": time.perf_counter() - start, "cpu_seconds": time.process_time() - cpu,
                        "vm_growth": vm_bytes() - cap + 200 * 1024 * 1024})
    print(json.dumps(results))
    """
)


@pytest.fixture(scope="module")
def probed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    """Every hostile file loaded in one subprocess capped at +200 MB of address space."""
    folder = tmp_path_factory.mktemp("hostile")
    paths = []
    for i, (_, text, _) in enumerate(HOSTILE):
        path = folder / f"case{i:03d}.yaml"
        path.write_bytes(text.encode("utf-8", "surrogateescape"))
        paths.append(str(path))
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *paths], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    results = json.loads(done.stdout)
    return {case: result for (case, _, _), result in zip(HOSTILE, results, strict=True)}


@pytest.mark.parametrize(("case", "fragment"), [(case, fragment) for case, _, fragment in HOSTILE])
def test_each_hostile_file_is_one_line_naming_the_key(
    probed: dict[str, dict[str, Any]], case: str, fragment: str
) -> None:
    result = probed[case]
    assert result["outcome"] == "ScenarioError", result
    message = result["message"]
    assert message.startswith(Path(result["path"]).name + ": "), message
    assert fragment in message, message
    assert "\n" not in message and len(message) < 400, message
    # 2 s of the loader's own CPU time (load on a shared machine stretches the wall clock, not the
    # work), and ten times that on the wall clock for anything that waits without computing
    assert result["cpu_seconds"] < 2.0 and result["seconds"] < 20.0, result
    assert result["vm_growth"] < 200 * 1024 * 1024, result


def test_a_few_aliases_are_fine(tmp_path: Path) -> None:
    """Few aliases are fine (a shared colour); the limit is on the count, not on using them."""
    text = BREAKFAST.replace("color: [0.92, 0.92, 0.88, 1]}", "color: &wall [0.92, 0.92, 0.88, 1]}", 1)
    text = text.replace("color: [0.92, 0.92, 0.88, 1]}", "color: *wall}")
    path = tmp_path / "aliases.yaml"
    path.write_text(text)
    s = load_scenario(path)
    assert s.furniture[1].color == (0.92, 0.92, 0.88, 1.0)
    assert s.furniture == load_scenario("breakfast").furniture


@pytest.mark.parametrize("name", ["breakfast", "island_kitchen"])
def test_valid_scenarios_still_load(name: str) -> None:
    s = load_scenario(name)
    assert s.name == name and len(s.objects) == 5 and set(s.targets) == {o.name for o in s.objects}


def test_missing_and_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no scenario file"):
        load_scenario(tmp_path / "nowhere.yaml")
    folder = tmp_path / "a.yaml"
    folder.mkdir()
    with pytest.raises(ScenarioError, match="no scenario file"):
        load_scenario(folder)


def test_parse_scenario_refuses_recursive_and_odd_python_data() -> None:
    loop: list[Any] = []
    loop.append(loop)
    with pytest.raises(ScenarioError, match=r"map\.x"):
        parse_scenario(_with("map.x", loop))
    with pytest.raises(ScenarioError, match=r"objects\[0\]\.xy\[0\]"):
        parse_scenario(_with("objects[0].xy", [b"0.25", 3.6]))
    with pytest.raises(ScenarioError, match="keys must be strings"):
        parse_scenario(_with("locations", {("a",): {}}))


# --- fuzzing ---------------------------------------------------------------------------------
def _check_valid(s: Scenario) -> None:
    """What a loaded scenario guarantees."""
    assert s.map_x[1] - s.map_x[0] <= MAX_MAP_EXTENT and s.map_y[1] - s.map_y[0] <= MAX_MAP_EXTENT
    for f in s.furniture:
        assert all(math.isfinite(v) for v in (*f.size, *f.position, f.yaw)) and min(f.size) > 0
    for o in (*s.objects, *s.targets.values()):
        assert all(math.isfinite(v) for v in (*o.pose.position, *o.pose.orientation))
        assert s.locations[o.location].contains(o.pose.position[0], o.pose.position[1])
    assert all(math.isfinite(v) for v in s.robot_pose.position)


def _parse_or_refuse(data: Any) -> None:
    try:
        s = parse_scenario(data)
    except ScenarioError as e:
        assert "\n" not in str(e) and str(e)
        return
    _check_valid(s)


_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**80), max_value=2**80)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=8), inner, max_size=5),
    max_leaves=20,
)


_TOP_KEYS = ("description", "seed", "map", "robot", "furniture", "locations", "object_types", "objects", "targets")
_SCENARIO_LIKE = st.fixed_dictionaries(
    {"name": _VALUES}, optional={key: _VALUES | st.just(copy.deepcopy(BASE.get(key))) for key in _TOP_KEYS}
)


@FUZZ
@given(_VALUES | _SCENARIO_LIKE)
def test_fuzz_random_structures(data: Any) -> None:
    _parse_or_refuse(data)


def _paths(node: Any, prefix: str = "") -> list[str]:
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for key, value in items:
        path = f"{prefix}[{key}]" if isinstance(key, int) else (f"{prefix}.{key}" if prefix else str(key))
        out.append(path)
        out.extend(_paths(value, path))
    return out


PATHS = _paths(BASE)


_ODD = st.sampled_from([math.nan, math.inf, -1.0, 0.0, 1e9, "", [], {}])


@FUZZ
@given(st.sampled_from(PATHS), _VALUES | _ODD, st.booleans())
def test_fuzz_mutated_breakfast(path: str, value: Any, delete: bool) -> None:
    _parse_or_refuse(_with(path, value, delete=delete))


@FUZZ
@given(st.data())
def test_fuzz_mutated_yaml_text(tmp_path_factory: pytest.TempPathFactory, data: st.DataObject) -> None:
    raw = bytearray(BREAKFAST.encode())
    for _ in range(data.draw(st.integers(1, 6), label="edits")):
        at = data.draw(st.integers(0, len(raw) - 1), label="at")
        kind = data.draw(st.sampled_from(["flip", "insert", "delete", "truncate"]), label="kind")
        if kind == "flip":
            raw[at] ^= 1 << data.draw(st.integers(0, 7))
        elif kind == "insert":
            raw[at:at] = data.draw(st.sampled_from([b"&a ", b"*a", b"[", b"{", b":", b"- ", b"\t", b".nan", b"\x00"]))
        elif kind == "delete":
            del raw[at : at + data.draw(st.integers(1, 20))]
        else:
            del raw[at:]
        if not raw:
            raw = bytearray(b"x")
    path = tmp_path_factory.getbasetemp() / "mutated.yaml"
    path.write_bytes(bytes(raw))
    try:
        s = load_scenario(path)
    except ScenarioError as e:
        assert "\n" not in str(e) and str(e).startswith("mutated.yaml: ")
        return
    _check_valid(s)
