"""What rosbag2 writes about a topic: the ``ros2msg`` schema text, the type hash and the offered QoS.

:func:`message_definition` is the schema text of a channel (DESIGN §4): the root type's ``.msg``
text, then for each dependency once a line of 80 ``=``, ``MSG: pkg/Type`` and its text — what
``ros2 bag``, Foxglove and ``rosbags`` need to decode the CDR bytes. The texts come from the
installed packages (ament index), never from a module named by a recording.
"""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path

from foresight.render import printable
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .records import RecordingError

__all__ = [
    "EVENT_TYPE",
    "SCHEMA_ENCODING",
    "message_class",
    "message_definition",
    "qos_from_yaml",
    "qos_profiles_yaml",
    "type_hash",
]

EVENT_TYPE = "foresight_interfaces/msg/TaskTreeEvent"
SCHEMA_ENCODING = "ros2msg"
"""The schema encoding of every channel (with message encoding ``cdr``)."""
_SEPARATOR = "=" * 80
_TYPE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*")
_PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
    "int64", "uint64", "string", "wstring",
}  # fmt: skip


def message_class(type_name: str) -> type:
    """The generated class of ``pkg/msg/Type`` (only of a package in the ament index)."""
    if not _TYPE_NAME.fullmatch(type_name):
        raise RecordingError(f"{printable(type_name, 80)!r} is not a message type name (pkg/msg/Type)")
    package, _, name = type_name.split("/")
    _share(package)  # never import a module of that name that is not a ROS package
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)  # type: ignore[no-any-return]
    except (ImportError, AttributeError) as e:
        raise RecordingError(f"message type {type_name} is not installed") from e


def _share(package: str) -> Path:
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory(package))
    except PackageNotFoundError as e:
        raise RecordingError(f"package {package} is not in the ament index") from e


def _msg_text(type_name: str) -> str:
    package, _, name = type_name.split("/")
    path = _share(package) / "msg" / f"{name}.msg"
    try:
        return path.read_text()
    except OSError as e:
        raise RecordingError(f"no definition of {type_name} at {path}") from e


def _field_types(text: str, package: str) -> list[str]:
    """The non-primitive field types of a .msg text, as ``pkg/msg/Type``."""
    out = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or "=" in parts[1] or "=" in parts[0]:
            continue  # constants
        base = parts[0].split("[", 1)[0].split("<=", 1)[0]
        if base in _PRIMITIVES or base.startswith(("string<", "wstring<")):
            continue
        if base == "Header":
            base = "std_msgs/Header"
        pkg, _, name = base.rpartition("/")
        out.append(f"{pkg or package}/msg/{name}")
    return out


def message_definition(type_name: str) -> str:
    """The ``ros2msg`` schema text of ``pkg/msg/Type`` as rosbag2 writes it: root text, then each dependency once.

    Raises :class:`RecordingError` when the type or one of its dependencies is not installed.
    """
    package = type_name.split("/", 1)[0]
    root = _msg_text(type_name)
    parts = [root.rstrip("\n")]
    seen = {type_name}
    queue = _field_types(root, package)
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        text = _msg_text(dep)
        pkg, _, name = dep.split("/")
        parts.append(f"{_SEPARATOR}\nMSG: {pkg}/{name}\n{text.rstrip(chr(10))}")
        queue.extend(_field_types(text, pkg))
    return "\n".join(parts) + "\n"


def type_hash(type_name: str) -> str | None:
    """The RIHS01 type hash from the installed ``.json`` type description, if any."""
    package, _, name = type_name.split("/")
    try:
        data = json.loads((_share(package) / "msg" / f"{name}.json").read_text())
    except (OSError, ValueError, RecordingError):
        return None
    for entry in data.get("type_hashes", []):
        if entry.get("type_name") == type_name:
            return str(entry.get("hash_string"))
    return None


# --- QoS as rosbag2 writes it (Jazzy: names, infinite durations as max sec/nsec) ------------
_INFINITE = "    sec: 9223372036\n    nsec: 854775807"


def qos_profiles_yaml(qos: QoSProfile) -> str:
    """``offered_qos_profiles`` for one publisher with ``qos`` (a YAML list, like rosbag2)."""
    history = "keep_all" if qos.history == HistoryPolicy.KEEP_ALL else "keep_last"
    reliability = "best_effort" if qos.reliability == ReliabilityPolicy.BEST_EFFORT else "reliable"
    durability = "transient_local" if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL else "volatile"
    return (
        f"- history: {history}\n"
        f"  depth: {int(qos.depth)}\n"
        f"  reliability: {reliability}\n"
        f"  durability: {durability}\n"
        f"  deadline:\n{_INFINITE}\n"
        f"  lifespan:\n{_INFINITE}\n"
        "  liveliness: automatic\n"
        f"  liveliness_lease_duration:\n{_INFINITE}\n"
        "  avoid_ros_namespace_conventions: false\n"
    )


def qos_from_yaml(text: str, default_depth: int = 10) -> QoSProfile:
    """The first profile of an ``offered_qos_profiles`` string (history, depth, reliability, durability).

    Raises RecordingError for a depth that is not an integer in 0..100000.
    """
    values: dict[str, str] = {}
    for line in text.splitlines():
        key, _, value = line.strip().lstrip("- ").partition(":")
        if value.strip() and key in ("history", "depth", "reliability", "durability") and key not in values:
            values[key] = value.strip()
    raw_depth = values.get("depth", str(default_depth))
    if not raw_depth.isdigit() or int(raw_depth) > 100_000:
        raise RecordingError(f"offered_qos_profiles: bad depth {printable(raw_depth, 40)!r}")
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if values.get("history") in ("keep_all", "2") else HistoryPolicy.KEEP_LAST,
        depth=int(raw_depth) or default_depth,
        reliability=(
            ReliabilityPolicy.BEST_EFFORT
            if values.get("reliability") in ("best_effort", "2")
            else ReliabilityPolicy.RELIABLE
        ),
        durability=(
            DurabilityPolicy.TRANSIENT_LOCAL
            if values.get("durability") in ("transient_local", "1")
            else DurabilityPolicy.VOLATILE
        ),
    )
