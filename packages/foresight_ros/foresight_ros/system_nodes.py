"""The Foresight node set as data: which nodes run, under which names, with which parameters.

One table for every way the system is started: ``demo``, ``benchmark`` and the system tests
(through :func:`foresight_ros.cli.demo.start_system` and :mod:`foresight_ros.launcher`) and the
ROS launch file ``launch/foresight.launch.py`` (its arguments are :data:`LAUNCH_ARGUMENTS`, parsed
by :func:`options_from_launch`). Both read :func:`system_nodes`, so they cannot drift apart.
A system in a namespace (``/robot1``) has every node there; every node remaps ``/tf``,
``/tf_static`` and ``/clock`` to relative names (:data:`~foresight_ros.channels.NAMESPACED_REMAPS`:
the same names in the root namespace, the namespace's own in any other, whether the ``namespace``
argument or an including launch file's ``PushRosNamespace`` put it there), so several systems
share one ROS domain. Pure data and formatting: no launch, no node.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from .channels import NAMESPACED_REMAPS, REPLICA_NAMESPACE, normalized_namespace

__all__ = [
    "DEFAULT_VIEWER_PORT",
    "EXECUTIVE_REQUEST_TIMEOUT",
    "LAUNCH_ARGUMENTS",
    "LOG_LEVELS",
    "LONGEST_MOTION",
    "MIN_REAL_TIME_FACTOR",
    "PERCEPTION_REQUEST_TIMEOUT",
    "STATE_FILES",
    "LaunchArgument",
    "NodeLaunch",
    "ParameterValue",
    "SystemOptions",
    "options_from_launch",
    "paced_timeout",
    "parameter_text",
    "ros_args",
    "system_nodes",
]

ParameterValue = bool | int | float | str | Sequence[str]
DEFAULT_VIEWER_PORT = 8765
"""The Foxglove WebSocket port the viewer serves by default (the Foxglove app's default too)."""
EXECUTIVE_REQUEST_TIMEOUT = 10.0
"""s the executive lets a backend take to answer (its ``request_timeout`` default, config/foresight.yaml)."""
PERCEPTION_REQUEST_TIMEOUT = 5.0
"""s perception_stub lets the ground truth take (its ``request_timeout`` default)."""
LONGEST_MOTION = 60.0
"""Robot time (s) the longest single motion or observation takes, with a margin: a full torso
stroke is 24 s, a ground-truth observation at most pr2_motion's ``MAX_OBSERVATION``, 60 s."""
STATE_FILES = {"pr2_motion": "pr2_motion_state.json"}
"""Nodes that keep their state in a file of the run folder (``state_file``) and its name: the
stand-in's world survives a restart of its node, as a real kitchen does."""
MIN_REAL_TIME_FACTOR = 0.125
"""The slowest pace the table starts: at it the paced timeouts stay within the nodes' 600 s limit."""
LOG_LEVELS = ("debug", "info", "warn", "error", "fatal")
"""What ``--log-level`` takes (rcutils' severities)."""
_NAMESPACE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")
"""An absolute ROS namespace of one or more names (rcl's rule: no empty names, none beginning with a digit)."""


def paced_timeout(timeout: float, real_time_factor: float | None) -> float | None:
    """``timeout`` plus the wall time of the longest motion at pr2_motion's pace; None unpaced (the node's default).

    pr2_motion answers a motion only after its robot time has passed at ``real_time_factor``
    (a torso move of 11.5 s, at 0.5, after 23 s), so the executive's and perception's waits for an
    answer get :data:`LONGEST_MOTION` / ``real_time_factor`` more than their defaults.
    """
    if not real_time_factor:
        return None
    return timeout + LONGEST_MOTION / real_time_factor


@dataclass(frozen=True)
class SystemOptions:
    """What to start. None keeps a node's own default (``config/foresight.yaml``)."""

    scenario: str = "breakfast"
    workers: int = 1
    seed: int = 0
    projection_runs: int = 4
    recording: str | None = None
    """The task-tree recorder's bag directory (a name ending in ``.mcap``: one MCAP file); None: no recorder."""
    worker_scenario: str | None = None
    """Another semantic map for the projection worlds (e.g. one that is out of date)."""
    reality: str | None = None
    layout_seed: int | None = None
    candidate_order: str | None = None
    reach_margin: float | None = None
    real_time_factor: float | None = None
    """pr2_motion's pace: 0 as fast as possible, 1 the robot's own (to watch the live view)."""
    scenes: bool | None = None
    """Every scene topic on or off (``reality_scene``, ``projection_scene``, ``belief_scene``)."""
    viewer_port: int | None = None
    """Port of the Foxglove WebSocket viewer; None: no viewer."""
    use_sim_time: bool = True
    """Every node but the clock's source (pr2_motion) follows /clock: one time base."""
    namespace: str = ""
    """Namespace of every node (``/robot1``); ``""`` or ``/``: the root."""
    params_file: str | None = None
    """A ROS parameter file (``config/foresight.yaml``) every node reads; the options above override it."""
    log_level: str | None = None
    """Every node's log level (:data:`LOG_LEVELS`); None: info."""
    reality_replica: bool = False
    """Also a replica of reality (its pr2_motion and perception_stub under ``replica``) that an
    evaluation bound copies reality into and replays candidates on; never moved by a normal run."""

    def __post_init__(self) -> None:
        if self.workers < 1:  # the executive needs one (projection_runs 0 turns projection off)
            raise ValueError(f"workers must be at least 1 (projection off: projection_runs 0), not {self.workers}")
        rtf = self.real_time_factor
        if rtf is not None and rtf != 0.0 and not MIN_REAL_TIME_FACTOR <= rtf <= 100.0:
            raise ValueError(f"real_time_factor must be 0 or {MIN_REAL_TIME_FACTOR}..100, not {rtf}")
        if self.viewer_port is not None and not 0 <= self.viewer_port <= 65535:
            raise ValueError(f"viewer port must be 0..65535, not {self.viewer_port}")
        namespace = normalized_namespace(self.namespace)
        if namespace != "/" and not _NAMESPACE.fullmatch(namespace):
            raise ValueError(f"namespace must be names of letters, digits and _ (e.g. /robot1), not {self.namespace!r}")
        object.__setattr__(self, "namespace", "" if namespace == "/" else namespace)
        if self.log_level is not None and self.log_level.lower() not in LOG_LEVELS:
            raise ValueError(f"log level must be one of {', '.join(LOG_LEVELS)}, not {self.log_level!r}")


@dataclass(frozen=True)
class NodeLaunch:
    """One node to start: ``ros2 run foresight_ros <executable> --ros-args -r __node:=<name> -p ...``."""

    executable: str
    name: str
    parameters: Mapping[str, ParameterValue] = field(default_factory=dict)
    namespace: str = ""
    """``""``: the root namespace (or the one a launch file pushes); in :func:`system_nodes`'s
    table, relative to the system's namespace (``replica``: ``/replica``, ``/robot1/replica``)."""
    remappings: tuple[tuple[str, str], ...] = ()
    params_file: str | None = None
    """Read before ``parameters``, which override it."""
    log_level: str | None = None


def _set(params: dict[str, ParameterValue], name: str, value: ParameterValue | None) -> None:
    if value is not None:
        params[name] = value


def system_nodes(options: SystemOptions) -> list[NodeLaunch]:
    """The nodes of one Foresight system, in start order (the recorder first: it misses nothing)."""
    return [_placed(node, options) for node in _nodes(options)]


def _placed(node: NodeLaunch, options: SystemOptions) -> NodeLaunch:
    """``node`` in the options' namespace, with their parameter file and log level."""
    namespace = "/".join(n for n in (options.namespace, node.namespace) if n)
    return NodeLaunch(
        node.executable,
        node.name,
        node.parameters,
        namespace=namespace if not namespace or namespace.startswith("/") else "/" + namespace,
        remappings=NAMESPACED_REMAPS,  # in the root namespace the same names
        params_file=options.params_file,
        log_level=None if options.log_level is None else options.log_level.lower(),
    )


def _nodes(options: SystemOptions) -> list[NodeLaunch]:
    o = options
    sim: dict[str, ParameterValue] = {"use_sim_time": True} if o.use_sim_time else {}
    nodes: list[NodeLaunch] = []
    if o.recording is not None:
        nodes.append(
            NodeLaunch(
                "task_tree_recorder",
                "task_tree_recorder",
                {"scenario": o.scenario, "seed": o.seed, "output": o.recording, **sim},
            )
        )
    motion: dict[str, ParameterValue] = {"scenario": o.scenario, "seed": o.seed}
    _set(motion, "reality", o.reality)
    _set(motion, "layout_seed", o.layout_seed)
    _set(motion, "real_time_factor", o.real_time_factor)
    _set(motion, "reality_scene", o.scenes)
    nodes.append(NodeLaunch("pr2_motion", "pr2_motion", motion))  # publishes /clock: never follows it
    # The URDF's links on TF; it never follows /clock (each transform has its joint state's stamp).
    nodes.append(NodeLaunch("robot_state_publisher", "robot_state_publisher", {}))
    perception: dict[str, ParameterValue] = {"scenario": o.scenario, "seed": o.seed + 1}
    _set(perception, "reality", o.reality)
    _set(perception, "request_timeout", paced_timeout(PERCEPTION_REQUEST_TIMEOUT, o.real_time_factor))
    nodes.append(NodeLaunch("perception_stub", "perception_stub", {**perception, **sim}))
    if o.reality_replica:
        # Everything relative (and /clock, /tf remapped): the replica publishes only under replica/.
        # No state file: it holds whatever was last copied into it, nothing of its own to keep.
        copy: dict[str, ParameterValue] = {"replica": True, "state_file": "", "reality_scene": False}
        replica_motion = {k: v for k, v in motion.items() if k not in ("real_time_factor", "reality_scene")}
        nodes.append(NodeLaunch("pr2_motion", "pr2_motion", {**replica_motion, **copy}, namespace=REPLICA_NAMESPACE))
        nodes.append(
            NodeLaunch(
                "perception_stub",
                "perception_stub",
                {**perception, **sim, "replica": True},
                namespace=REPLICA_NAMESPACE,
            )
        )
    workers = [f"w{i}" for i in range(o.workers)]
    for worker in workers:
        params: dict[str, ParameterValue] = {"scenario": o.worker_scenario or o.scenario, "worker": worker}
        _set(params, "reach_margin", o.reach_margin)
        _set(params, "projection_scene", o.scenes)
        nodes.append(NodeLaunch("projection_world", f"projection_world_{worker}", {**params, **sim}))
    executive: dict[str, ParameterValue] = {
        "scenario": o.scenario,
        "seed": o.seed,
        "projection_runs": o.projection_runs,
        "projection_workers": workers,
    }
    _set(executive, "candidate_order", o.candidate_order)
    _set(executive, "request_timeout", paced_timeout(EXECUTIVE_REQUEST_TIMEOUT, o.real_time_factor))
    _set(executive, "recording", o.recording)
    _set(executive, "belief_scene", o.scenes)
    nodes.append(NodeLaunch("executive", "executive", {**executive, **sim}))
    if o.viewer_port is not None:
        nodes.append(NodeLaunch("viewer", "viewer", {"port": o.viewer_port, **sim}))
    return nodes


def parameter_text(value: ParameterValue) -> str:
    """``value`` as the right-hand side of ``-p name:=value`` (YAML, as ``--ros-args`` parses it)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if value == "":
        return "''"  # YAML's empty string: rcl refuses ``-p name:=`` with nothing after it
    if isinstance(value, int | str):
        return str(value)
    return "[" + ",".join(str(v) for v in value) + "]"


def ros_args(node: NodeLaunch) -> list[str]:
    """The node's ``--ros-args``: its namespace and remappings, its name (a remap where it differs),
    its parameter file, ``-p`` per parameter (they override the file) and its log level."""
    args = ["-r", f"__ns:={node.namespace}"] if node.namespace else []
    for source, target in node.remappings:
        args += ["-r", f"{source}:={target}"]
    if node.name != node.executable:
        args += ["-r", f"__node:={node.name}"]
    if node.params_file:
        args += ["--params-file", node.params_file]
    for name, value in node.parameters.items():
        args += ["-p", f"{name}:={parameter_text(value)}"]
    if node.log_level:
        args += ["--log-level", node.log_level]
    return args


# --- the launch file's arguments -------------------------------------------------------------
@dataclass(frozen=True)
class LaunchArgument:
    """One ``DeclareLaunchArgument`` of ``foresight.launch.py``; ``""`` means the node's default or off."""

    name: str
    default: str
    description: str


LAUNCH_ARGUMENTS: tuple[LaunchArgument, ...] = (
    LaunchArgument("scenario", "breakfast", "Scenario name or YAML path"),
    LaunchArgument("workers", "1", "Number of projection_world workers (w0, w1, ...)"),
    LaunchArgument("seed", "0", "Seed of the reality noise and the reasoning"),
    LaunchArgument("projection_runs", "4", "Projection runs per projected segment; 0 = off"),
    LaunchArgument("recording", "", "Bag directory for the task-tree recorder; empty = no recorder"),
    LaunchArgument("viewer", "false", "Serve a live Foxglove WebSocket view (true/false)"),
    LaunchArgument("viewer_port", str(DEFAULT_VIEWER_PORT), "Port of the Foxglove WebSocket viewer"),
    LaunchArgument("reality", "", "ideal | noise | mismatch; empty = the nodes' default"),
    LaunchArgument("layout_seed", "", "A random layout of the scenario's objects; empty = its own layout"),
    LaunchArgument("candidate_order", "", "sampled | fixed; empty = the executive's default"),
    LaunchArgument("reach_margin", "", "Reach margin of the projection worlds, m; empty = theirs"),
    LaunchArgument(
        "real_time_factor",
        "",
        "pr2_motion's pace: 0 = as fast as possible, 1 = the robot's own (the request timeouts grow by 60 s / it)",
    ),
    LaunchArgument("scenes", "", "Scene topics on or off (true/false); empty = the nodes' default (on)"),
    LaunchArgument("use_sim_time", "true", "Follow the robot's /clock (task-tree times in robot time)"),
    LaunchArgument("namespace", "", "Namespace of every node, e.g. /robot1 (/tf, /tf_static, /clock remapped into it)"),
    LaunchArgument(
        "params_file",
        "",
        "Parameter file of every node (the arguments above override it); empty = none"
        " (the launch file's default: the installed config/foresight.yaml)",
    ),
    LaunchArgument("log_level", "", f"Log level of every node ({', '.join(LOG_LEVELS)}); empty = info"),
    LaunchArgument(
        "reality_replica",
        "false",
        "Also start a replica of reality under replica/ for the clairvoyant bound (true/false)",
    ),
)


def _bool(name: str, text: str) -> bool:
    value = text.strip().lower()
    if value in ("true", "1", "yes", "on"):
        return True
    if value in ("false", "0", "no", "off"):
        return False
    raise ValueError(f"launch argument {name}: expected true or false, not {text!r}")


def _int(name: str, text: str) -> int:
    try:
        return int(text)
    except ValueError as e:
        raise ValueError(f"launch argument {name}: expected an integer, not {text!r}") from e


def _float(name: str, text: str | None) -> float | None:
    try:
        return None if text is None else float(text)
    except ValueError as e:
        raise ValueError(f"launch argument {name}: expected a number, not {text!r}") from e


def options_from_launch(values: Mapping[str, str]) -> SystemOptions:
    """The options the launch arguments ``values`` (name → text, as launch gives them) ask for."""
    known = {a.name for a in LAUNCH_ARGUMENTS}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"unknown launch arguments: {', '.join(unknown)}")
    v = {a.name: a.default for a in LAUNCH_ARGUMENTS} | dict(values)

    def optional(name: str) -> str | None:
        return v[name].strip() or None

    layout_seed = optional("layout_seed")
    return SystemOptions(
        scenario=v["scenario"],
        workers=_int("workers", v["workers"]),
        seed=_int("seed", v["seed"]),
        projection_runs=_int("projection_runs", v["projection_runs"]),
        recording=optional("recording"),
        reality=optional("reality"),
        layout_seed=None if layout_seed is None else _int("layout_seed", layout_seed),
        candidate_order=optional("candidate_order"),
        reach_margin=_float("reach_margin", optional("reach_margin")),
        real_time_factor=_float("real_time_factor", optional("real_time_factor")),
        scenes=None if optional("scenes") is None else _bool("scenes", v["scenes"]),
        viewer_port=_int("viewer_port", v["viewer_port"]) if _bool("viewer", v["viewer"]) else None,
        use_sim_time=_bool("use_sim_time", v["use_sim_time"]),
        namespace=v["namespace"].strip(),
        params_file=optional("params_file"),
        log_level=optional("log_level"),
        reality_replica=_bool("reality_replica", v["reality_replica"]),
    )
