"""Names of the real and projection channels (the sleepwalking rule lives here).

Every name is relative (``pr2/navigate``), so a node started in a namespace (``--ros-args -r
__ns:=/robot1``, or a launch file's ``namespace``) serves ``/robot1/pr2/navigate`` and two robots
share one ROS domain; :func:`resolve` gives the name a node in a namespace uses (the node
itself: ``Node.resolve_topic_name``, which applies remappings too). Only :data:`CLOCK_TOPIC`
(``/clock``), :data:`TF_TOPIC` and :data:`TF_STATIC_TOPIC` are absolute, by ROS convention; every
node of the system remaps them to relative names (:data:`NAMESPACED_REMAPS`), so they move with
its namespace.

Real motions are served under ``pr2``, real perception under ``perception``. Projection lives
under ``projection``: worker ``w`` serves whole projected runs on ``projection/<w>/project``
and every worker publishes its runs' trees on ``projection/task_tree`` and its runs' ghost
scenes on ``projection/<w>/scene``. The real robot's scene is ``reality/scene`` (the
stand-in's truth), the executive's belief ``executive/belief_scene``; neither ever shows a
projected run. The executive's real process modules are the only client of the real channels,
and no projection worker has a client of any: projecting cannot move the robot. In a namespace
all of these move together, so the rule holds per robot.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args

__all__ = [
    "BASE_POSE_TOPIC",
    "BELIEF_SCENE_TOPIC",
    "CLOCK_TOPIC",
    "EXECUTIVE_RESET_SERVICE",
    "GROUND_TRUTH_SERVICE",
    "GROUND_TRUTH_TOPIC",
    "JOINT_STATES_TOPIC",
    "LATCHED",
    "NAMESPACED_REMAPS",
    "ODOMETRY_TOPIC",
    "PERCEPTION_GET_STATE_SERVICE",
    "PERCEPTION_RESET_SERVICE",
    "PERCEPTION_RUN_TOPIC",
    "PERCEPTION_SET_STATE_SERVICE",
    "PROJECTION_PREFIX",
    "PROJECTION_SCENE_PATTERN",
    "PROJECTION_TASK_TREE_TOPIC",
    "REAL",
    "REALITY_GET_STATE_SERVICE",
    "REALITY_RESET_SERVICE",
    "REALITY_RUN_TOPIC",
    "REALITY_SCENE_TOPIC",
    "REALITY_SET_STATE_SERVICE",
    "RECORDER_NODE",
    "RECORDER_STATUS_QOS",
    "RECORDER_STATUS_TOPIC",
    "REPLICA",
    "REPLICA_NAMESPACE",
    "ROBOT_DESCRIPTION_TOPIC",
    "ROBOT_STATE_QOS",
    "SET_TABLE_ACTION",
    "TASK_TREE_SNAPSHOT_TOPIC",
    "TASK_TREE_TOPIC",
    "TF_STATIC_TOPIC",
    "TF_TOPIC",
    "TRANSPORT_ACTION",
    "Channels",
    "any_namespace",
    "clear_scene_service",
    "normalized_namespace",
    "project_service",
    "projection_scene_topic",
    "replica_name",
    "resolve",
    "ros_namespace",
    "tool_arguments",
]

PROJECTION_PREFIX = "projection"
TASK_TREE_TOPIC = "executive/task_tree"
RECORDER_NODE = "task_tree_recorder"
"""The recorder's node name: an executive with a ``recording`` waits for it before a goal's first event."""
RECORDER_STATUS_TOPIC = f"{RECORDER_NODE}/status"
"""Latched ``diagnostic_msgs/DiagnosticStatus``: OK while the recorder writes every message to the
file its ``path`` value names, ERROR from its first write error on (a full disk)."""
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""A latched state topic: a node that joins late gets the current value."""
RECORDER_STATUS_QOS = LATCHED
REALITY_RUN_TOPIC = "reality/run"
"""Latched ``std_msgs/String``: the stand-in's run id (a reset or a fresh world is a new run)."""
PERCEPTION_RUN_TOPIC = "perception/run"
"""Latched ``std_msgs/String``: the perception stub's run id."""
TASK_TREE_SNAPSHOT_TOPIC = "executive/task_tree_snapshot"
"""Latched: the latest state of every task of the real tree in progress (for viewers that join late)."""
PROJECTION_TASK_TREE_TOPIC = f"{PROJECTION_PREFIX}/task_tree"
REALITY_SCENE_TOPIC = "reality/scene"
BELIEF_SCENE_TOPIC = "executive/belief_scene"
ROBOT_DESCRIPTION_TOPIC = "pr2/robot_description"
PROJECTION_SCENE_PATTERN = f"{PROJECTION_PREFIX}/*/scene"
"""Every worker's scene topic (``*`` one worker name), e.g. for a recorder that finds them as they appear."""
ROBOT_STATE_QOS = QoSProfile(
    depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
"""``pr2/base_pose``, ``pr2/joint_states``, ``pr2/odom``: latched, so a node that joins late gets the current state."""
JOINT_STATES_TOPIC = "pr2/joint_states"
BASE_POSE_TOPIC = "pr2/base_pose"
ODOMETRY_TOPIC = "pr2/odom"
"""``nav_msgs/Odometry``, :data:`ROBOT_STATE_QOS`: the driver's ``odom → base_footprint`` with every
robot state (also on ``/tf``), what the executive's localization pairs its estimate with."""
GROUND_TRUTH_TOPIC = "reality/ground_truth"
"""Latched: the stand-in's true world state (for tests and the recorder; the executive never reads it)."""
GROUND_TRUTH_SERVICE = "reality/get_ground_truth"
REALITY_RESET_SERVICE = "reality/reset"
PERCEPTION_RESET_SERVICE = "perception/reset"
EXECUTIVE_RESET_SERVICE = "executive/reset"
REALITY_GET_STATE_SERVICE = "reality/get_state"
"""``BackendState``: the stand-in's whole true world as JSON (its history, poses, clock, noise streams);
reading it changes nothing. Every pr2_motion serves it."""
REALITY_SET_STATE_SERVICE = "reality/set_state"
"""``BackendState``: make this stand-in an exact copy of the one whose get_state answer the request
carries. Only a replica's pr2_motion (parameter ``replica``) serves it: a real robot's backend never
takes a foreign world."""
PERCEPTION_GET_STATE_SERVICE = "perception/get_state"
"""``BackendState``: the perception stub's noise stream, remembered flips and world copy as JSON."""
PERCEPTION_SET_STATE_SERVICE = "perception/set_state"
"""``BackendState``: take another perception stub's state; served only by a replica's."""
TRANSPORT_ACTION = "executive/transport"
SET_TABLE_ACTION = "executive/set_table"
CLOCK_TOPIC = "/clock"
"""Robot time (pr2_motion publishes it): absolute by ROS convention; the system's nodes remap it
(:data:`NAMESPACED_REMAPS`)."""
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"
"""The transforms: absolute by ROS convention (tf2's listeners), remapped like :data:`CLOCK_TOPIC`."""
NAMESPACED_REMAPS: tuple[tuple[str, str], ...] = (
    (TF_TOPIC, "tf"),
    (TF_STATIC_TOPIC, "tf_static"),
    (CLOCK_TOPIC, "clock"),
)
"""What every node of the system remaps (as Nav2 does): the same names in the root namespace, the
namespace's own in ``/robot1``, so two robots' clocks and transforms stay apart."""


@dataclass(frozen=True)
class Channels:
    """Where one robot — real or imagined — takes motion and perception requests."""

    motion: str
    perception: str

    def motion_service(self, name: str) -> str:
        """E.g. ``pr2/navigate``."""
        return f"{self.motion}/{name}"

    def perception_service(self, name: str) -> str:
        """E.g. ``perception/detect``."""
        return f"{self.perception}/{name}"


REAL = Channels(motion="pr2", perception="perception")
REPLICA_NAMESPACE = "replica"
"""Where the reality replica's nodes live (relative: ``/replica``, or ``/robot1/replica`` in a namespace)."""


def replica_name(name: str) -> str:
    """The replica's twin of a relative real name: ``pr2/navigate`` → ``replica/pr2/navigate``."""
    if name.startswith("/"):
        raise ValueError(
            f"{name!r} is absolute: the replica's names are the relative real ones under {REPLICA_NAMESPACE}/"
        )
    return f"{REPLICA_NAMESPACE}/{name}"


REPLICA = Channels(motion=replica_name(REAL.motion), perception=replica_name(REAL.perception))
"""The reality replica's motions and perception (``replica/pr2/...``, ``replica/perception/...``): an
exact copy of reality that only an evaluation bound moves, never a normal run."""


def project_service(worker: str) -> str:
    """The projection service of worker ``worker``, e.g. ``projection/w0/project``."""
    return f"{PROJECTION_PREFIX}/{worker}/project"


def projection_scene_topic(worker: str) -> str:
    """The ghost scene topic of worker ``worker``, e.g. ``projection/w0/scene``."""
    return f"{PROJECTION_PREFIX}/{worker}/scene"


def clear_scene_service(worker: str) -> str:
    """Worker ``worker``'s ``std_srvs/Trigger`` clearing its ghosts, e.g. ``projection/w0/clear_scene``."""
    return f"{PROJECTION_PREFIX}/{worker}/clear_scene"


def normalized_namespace(namespace: str) -> str:
    """``namespace`` as ROS spells it: ``""``, ``"/"`` → ``"/"``; ``robot1/`` → ``/robot1``."""
    return "/" + namespace.strip("/")


def resolve(name: str, namespace: str = "/") -> str:
    """``name`` as a node in ``namespace`` resolves it (an absolute name stays; no remapping).

    Also for the ``*`` patterns (:data:`PROJECTION_SCENE_PATTERN`) that ``Node.resolve_topic_name``
    refuses: e.g. ``resolve("projection/*/scene", "/robot1")`` is ``/robot1/projection/*/scene``.
    """
    if name.startswith("/"):
        return name
    namespace = normalized_namespace(namespace)
    return f"{namespace.rstrip('/')}/{name}"


def any_namespace(name: str) -> re.Pattern[str]:
    """A pattern of ``name`` (a relative name, ``*`` one name) in the root or any namespace, for full
    matches against recorded topics: ``reality/scene`` matches ``/reality/scene`` and
    ``/robot1/reality/scene``, not ``/reality/scene_debug``."""
    return re.compile("(?:/[^/]+)*/" + re.escape(name.lstrip("/")).replace(r"\*", "[^/]+"))


def ros_namespace(args: Sequence[str]) -> str:
    """The namespace a command line's ``--ros-args -r __ns:=/robot1`` asks for (the last one, as rcl
    takes it); ``""`` for none. How the tools that start a system (``demo``, ``benchmark``) learn
    where to start it: every tool takes the namespace as ``ros2`` tools do."""
    namespace, in_ros_args = "", False
    arguments = iter(args)
    for arg in arguments:
        if arg == "--ros-args":
            in_ros_args = True
        elif arg == "--":
            in_ros_args = False
        elif in_ros_args and arg in ("-r", "--remap"):
            rule = next(arguments, "")
            if rule.startswith("__ns:="):
                namespace = rule.removeprefix("__ns:=")
    return namespace


def tool_arguments(args: Sequence[str]) -> tuple[list[str], str]:
    """A command's arguments (without the program name) less their ``--ros-args`` part, and the
    namespace that part asks for (:func:`ros_namespace`); ValueError for ROS arguments rcl refuses."""
    try:
        rest = remove_ros_args(["tool", *args])[1:]
    except RuntimeError as error:  # rcl's RCLInvalidROSArgsError
        raise ValueError(f"bad --ros-args: {str(error).split(', at ')[0]}") from None
    return rest, ros_namespace(args)
