"""The launch file and the demo's launcher start the same nodes: both read foresight_ros.system_nodes.

There is no ``launch`` wheel here, so the launch file runs against stand-ins of the few
``launch``/``launch_ros`` classes it uses, which record what it asks for.
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path
from typing import Any

import pytest
import yaml
from foresight_ros.channels import NAMESPACED_REMAPS
from foresight_ros.cli.demo import start_system
from foresight_ros.system_nodes import (
    EXECUTIVE_REQUEST_TIMEOUT,
    LAUNCH_ARGUMENTS,
    PERCEPTION_REQUEST_TIMEOUT,
    NodeLaunch,
    SystemOptions,
    options_from_launch,
    parameter_text,
    ros_args,
    system_nodes,
)

LAUNCH_FILE = Path(__file__).resolve().parents[1] / "launch" / "foresight.launch.py"
CONFIG_FILE = Path(__file__).resolve().parents[1] / "config" / "foresight.yaml"


class _Recorded:
    """A stand-in class that keeps its constructor's arguments."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration(_Recorded):
    def perform(self, context: dict[str, str]) -> str:
        return context[self.args[0]]


@pytest.fixture()
def launch_module(monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    """The launch file, imported with stand-ins for launch and launch_ros."""
    stubs = {
        "launch": {"LaunchDescription": type("LaunchDescription", (_Recorded,), {})},
        "launch.actions": {
            "DeclareLaunchArgument": type("DeclareLaunchArgument", (_Recorded,), {}),
            "OpaqueFunction": type("OpaqueFunction", (_Recorded,), {}),
        },
        "launch.substitutions": {"LaunchConfiguration": _LaunchConfiguration},
        "launch_ros": {},
        "launch_ros.actions": {"Node": type("Node", (_Recorded,), {})},
    }
    for name, attributes in stubs.items():
        module = types.ModuleType(name)
        for key, value in attributes.items():
            setattr(module, key, value)
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("foresight_launch", LAUNCH_FILE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _launched(module: types.ModuleType, values: dict[str, str]) -> tuple[list[_Recorded], list[Any]]:
    """The declared arguments and the Node actions the launch file makes for ``values`` (the
    declared defaults for the rest)."""
    description = module.generate_launch_description()
    (entities,) = description.args
    declared = [e for e in entities if type(e).__name__ == "DeclareLaunchArgument"]
    (opaque,) = [e for e in entities if type(e).__name__ == "OpaqueFunction"]
    context = {a.args[0]: a.kwargs["default_value"] for a in declared} | values
    return declared, opaque.kwargs["function"](context)


def _as_launch(nodes: list[NodeLaunch]) -> list[dict[str, Any]]:
    """The launch_ros Node arguments of ``nodes``: what a launch file must ask for to start them."""
    launched = []
    for n in nodes:
        node: dict[str, Any] = {
            "package": "foresight_ros",
            "executable": n.executable,
            "name": n.name,
            "parameters": [*([n.params_file] if n.params_file else []), dict(n.parameters)],
            "output": "screen",
        }
        if n.namespace:
            node["namespace"] = n.namespace.lstrip("/")
        if n.remappings:
            node["remappings"] = list(n.remappings)
        if n.log_level:
            node["ros_arguments"] = ["--log-level", n.log_level]
        launched.append(node)
    return launched


class _FakeNodeSet:
    """Records what start_system starts."""

    def __init__(self) -> None:
        self.started: list[NodeLaunch] = []

    def launch(self, node: NodeLaunch) -> None:
        self.started.append(node)


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"workers": "3", "projection_runs": "2", "seed": "7", "recording": "/tmp/t.mcap"},
        {"viewer": "true", "viewer_port": "9001", "reality": "ideal", "layout_seed": "5", "reach_margin": "0.02"},
        {"workers": "1", "use_sim_time": "false", "candidate_order": "fixed", "scenario": "/k/kitchen.yaml"},
        {"scenes": "false", "workers": "2", "real_time_factor": "1.0"},
        {"namespace": "/robot1", "params_file": "", "log_level": "debug", "workers": "2"},
        {"namespace": "robot2/", "params_file": "/k/mine.yaml", "recording": "/tmp/r.mcap", "viewer": "true"},
    ],
)
def test_launch_file_starts_what_the_demo_starts(launch_module: types.ModuleType, values: dict[str, str]) -> None:
    declared, launched = _launched(launch_module, values)
    assert [a.args[0] for a in declared] == [a.name for a in LAUNCH_ARGUMENTS]
    # What the launch file's declared defaults give (its params_file: the installed config).
    options = options_from_launch({a.args[0]: a.kwargs["default_value"] for a in declared} | values)
    demo = _FakeNodeSet()
    start_system(
        demo,  # type: ignore[arg-type]
        options.scenario,
        options.workers,
        options.seed,
        options.projection_runs,
        recording=None if options.recording is None else Path(options.recording),
        reality=options.reality,
        layout_seed=options.layout_seed,
        candidate_order=options.candidate_order,
        reach_margin=options.reach_margin,
        real_time_factor=options.real_time_factor,
        scenes=options.scenes,
        viewer_port=options.viewer_port,
        use_sim_time=options.use_sim_time,
        namespace=options.namespace,
        params_file=None if options.params_file is None else Path(options.params_file),
        log_level=options.log_level,
    )
    assert [n.kwargs for n in launched] == _as_launch(demo.started) == _as_launch(system_nodes(options))


def test_the_launch_file_reads_the_installed_config_by_default(launch_module: types.ModuleType) -> None:
    declared, launched = _launched(launch_module, {})
    (params_file,) = [a.kwargs["default_value"] for a in declared if a.args[0] == "params_file"]
    assert Path(params_file).name == "foresight.yaml" and Path(params_file).parent.name == "config"
    assert yaml.safe_load(Path(params_file).read_text()) == yaml.safe_load(CONFIG_FILE.read_text())  # installed
    assert all(n.kwargs["parameters"][0] == params_file for n in launched)
    assert all("namespace" not in n.kwargs for n in launched)
    # Remapped to relative names even so: a PushRosNamespace around this launch file moves them too.
    assert all(n.kwargs["remappings"] == list(NAMESPACED_REMAPS) for n in launched)


def test_a_namespaced_system_keeps_its_clock_and_transforms() -> None:
    """In /robot1 every node is there, /tf, /tf_static and /clock remapped into it (as Nav2 does)."""
    nodes = system_nodes(options_from_launch({"namespace": "/robot1", "workers": "2", "log_level": "WARN"}))
    assert {n.namespace for n in nodes} == {"/robot1"}
    assert NAMESPACED_REMAPS == (("/tf", "tf"), ("/tf_static", "tf_static"), ("/clock", "clock"))
    executive = next(n for n in nodes if n.executable == "executive")
    args = ros_args(executive)
    assert args[:8] == ["-r", "__ns:=/robot1", "-r", "/tf:=tf", "-r", "/tf_static:=tf_static", "-r", "/clock:=clock"]
    assert args[-2:] == ["--log-level", "warn"]
    worker = next(n for n in nodes if n.name == "projection_world_w1")
    args = ros_args(NodeLaunch(worker.executable, worker.name, worker.parameters, "/robot1", params_file="/p.yaml"))
    assert args[:6] == ["-r", "__ns:=/robot1", "-r", "__node:=projection_world_w1", "--params-file", "/p.yaml"]
    assert args.index("--params-file") < args.index("-p")  # the table's values override the file's
    assert all(n.namespace == "" for n in system_nodes(options_from_launch({"namespace": "/"})))


def test_the_config_file_sets_every_node_in_any_namespace() -> None:
    """Its sections are ``/**/<node>``: a bare ``executive:`` would not reach /robot1/executive."""
    config = yaml.safe_load(CONFIG_FILE.read_text())
    names = {n.name for n in system_nodes(SystemOptions(workers=2, recording="r.mcap", viewer_port=0))}
    assert set(config) == {f"/**/{name}" for name in names - {"task_tree_recorder"}}


def test_launch_arguments_select_nodes() -> None:
    names = [n.name for n in system_nodes(options_from_launch({"workers": "2"}))]
    assert names == [
        "pr2_motion",
        "robot_state_publisher",
        "perception_stub",
        "projection_world_w0",
        "projection_world_w1",
        "executive",
    ]
    names = [n.name for n in system_nodes(options_from_launch({"recording": "a.mcap", "viewer": "true"}))]
    assert names[0] == "task_tree_recorder" and names[-1] == "viewer"


def test_the_demo_starts_the_nodes_it_started_before_the_table() -> None:
    """The command lines of the hand-written start_system this table replaced, plus use_sim_time,
    robot_state_publisher and the remappings."""
    nodes = system_nodes(
        SystemOptions(workers=2, seed=3, projection_runs=4, recording="/r/t.mcap", reality="ideal", reach_margin=0.02)
    )
    sim = ["-p", "use_sim_time:=true"]
    # Every node remaps /tf, /tf_static and /clock to relative names (the same ones in the root namespace).
    remaps = ["-r", "/tf:=tf", "-r", "/tf_static:=tf_static", "-r", "/clock:=clock"]
    assert all(ros_args(n)[:6] == remaps for n in nodes)
    assert [(n.executable, ros_args(n)[6:]) for n in nodes] == [
        (
            "task_tree_recorder",
            ["-p", "scenario:=breakfast", "-p", "seed:=3", "-p", "output:=/r/t.mcap", *sim],
        ),
        ("pr2_motion", ["-p", "scenario:=breakfast", "-p", "seed:=3", "-p", "reality:=ideal"]),
        ("robot_state_publisher", []),  # never follows /clock
        ("perception_stub", ["-p", "scenario:=breakfast", "-p", "seed:=4", "-p", "reality:=ideal", *sim]),
        *(
            (
                "projection_world",
                [
                    *("-r", f"__node:=projection_world_{w}", "-p", "scenario:=breakfast", "-p", f"worker:={w}"),
                    *("-p", "reach_margin:=0.02", *sim),
                ],
            )
            for w in ("w0", "w1")
        ),
        (
            "executive",
            [
                *("-p", "scenario:=breakfast", "-p", "seed:=3", "-p", "projection_runs:=4"),
                *("-p", "projection_workers:=[w0,w1]", "-p", "recording:=/r/t.mcap", *sim),
            ],
        ),
    ]


def test_parameter_text() -> None:
    assert [parameter_text(v) for v in (True, False, 3, 0.015, "breakfast", ["w0", "w1"])] == [
        "true",
        "false",
        "3",
        "0.015",
        "breakfast",
        "[w0,w1]",
    ]


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"workers": "two"}, "workers: expected an integer"),
        ({"viewer": "maybe"}, "viewer: expected true or false"),
        ({"reach_margin": "far"}, "reach_margin: expected a number"),
        ({"viewer": "true", "viewer_port": "70000"}, "viewer port must be 0..65535"),
        ({"worker": "2"}, "unknown launch arguments: worker"),
        ({"workers": "0"}, "workers must be at least 1"),
        ({"real_time_factor": "0.01"}, "real_time_factor must be 0 or 0.125..100"),
        ({"real_time_factor": "-1"}, "real_time_factor must be 0 or 0.125..100"),
        ({"namespace": "/robot 1"}, "namespace must be names of letters"),
        ({"namespace": "/1robot"}, "namespace must be names of letters"),
        ({"namespace": "/a//b"}, "namespace must be names of letters"),
        ({"log_level": "loud"}, "log level must be one of debug, info, warn, error, fatal"),
    ],
)
def test_bad_launch_arguments_are_refused(values: dict[str, str], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        options_from_launch(values)


def _parameters(options: SystemOptions) -> dict[str, dict[str, object]]:
    return {n.name: dict(n.parameters) for n in system_nodes(options)}


@pytest.mark.parametrize(("factor", "executive", "perception"), [(1.0, 70.0, 65.0), (0.5, 130.0, 125.0)])
def test_a_paced_robot_gets_timeouts_that_cover_its_longest_motion(
    factor: float, executive: float, perception: float
) -> None:
    """At real_time_factor > 0 pr2_motion answers a motion after its robot time (a torso move:
    11.5 s); the executive's 10 s default gave up on it. Each wait grows by 60 s / factor."""
    nodes = _parameters(options_from_launch({"real_time_factor": str(factor)}))
    assert nodes["pr2_motion"]["real_time_factor"] == factor
    assert nodes["executive"]["request_timeout"] == executive
    assert nodes["perception_stub"]["request_timeout"] == perception
    assert executive > 11.5 / factor


@pytest.mark.parametrize("factor", [None, 0.0])
def test_an_unpaced_robot_keeps_the_nodes_default_timeouts(factor: float | None) -> None:
    nodes = _parameters(SystemOptions(real_time_factor=factor))
    assert "request_timeout" not in nodes["executive"] and "request_timeout" not in nodes["perception_stub"]


def test_the_base_timeouts_are_the_nodes_defaults() -> None:
    config = yaml.safe_load(CONFIG_FILE.read_text())
    assert config["/**/executive"]["ros__parameters"]["request_timeout"] == EXECUTIVE_REQUEST_TIMEOUT
    assert config["/**/perception_stub"]["ros__parameters"]["request_timeout"] == PERCEPTION_REQUEST_TIMEOUT


def test_no_projection_worker_is_refused() -> None:
    """The executive's projection needs a worker (RosProjection refuses none); projection off is projection_runs 0."""
    with pytest.raises(ValueError, match="workers must be at least 1"):
        SystemOptions(workers=0)
    assert _parameters(SystemOptions(workers=1, projection_runs=0))["executive"]["projection_runs"] == 0
