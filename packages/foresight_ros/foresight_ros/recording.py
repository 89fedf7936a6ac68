"""Task trees in MCAP: writing rosbag2-compatible files, reading them back, queries over them.

Writing (:class:`McapRecorder`) follows what rosbag2 writes (DESIGN §4): profile ``ros2``,
message encoding ``cdr``, schemas ``pkg/msg/Type`` with encoding ``ros2msg`` and the full
definition text, and per channel ``offered_qos_profiles`` (and ``topic_type_hash``) metadata.
Chunks are ZSTD-compressed and small, and :meth:`McapRecorder.flush` ends the chunk in
progress, so a recorder killed with ``kill -9`` leaves every flushed message readable.

Reading (:func:`read_recording`) streams the records front to back within the limits of
:mod:`foresight_ros.mcap_records`, so a file without summary or footer (a killed recorder's)
still yields every complete chunk; ``complete`` tells whether the file was finished, and
:func:`repair_recording` rewrites such a file complete. Every event and tree is checked (CDR,
JSON depth, parents before children, no cycles or orphans, depth): a malformed or hostile file
is one :class:`RecordingError`. Trees are rebuilt with :meth:`TaskTree.from_events`; walks over
them are iterative. Text for a terminal goes through :func:`printable`.
"""

from __future__ import annotations

import importlib
import json
import os
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from foresight.designators import Designator
from foresight.introspection import fetch_and_deliver_parameters
from foresight.render import format_value
from foresight.task_tree import TaskNode, TaskStatus, TaskTree
from foresight_interfaces.msg import TaskTreeEvent
from mcap.records import Channel, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from .conversions import event_from_msg
from .mcap_records import ReadStatus, RecordingError, RepairResult, iter_records, repair_recording

__all__ = [
    "EVENT_BYTES",
    "EVENT_TYPE",
    "MAX_EVENTS_BASE",
    "MAX_JSON_DEPTH",
    "MAX_TREE_DEPTH",
    "METADATA_NAME",
    "McapRecorder",
    "ProjectionRow",
    "Recording",
    "RecordingError",
    "RepairResult",
    "TopicInfo",
    "build_tree",
    "failures_under",
    "message_class",
    "message_definition",
    "playback_schedule",
    "printable",
    "projection_rows",
    "qos_from_yaml",
    "qos_profiles_yaml",
    "read_recording",
    "render_task_tree",
    "repair_recording",
    "tree_to_dot",
    "type_hash",
    "type_name_of",
]

EVENT_TYPE = "foresight_interfaces/msg/TaskTreeEvent"
METADATA_NAME = "foresight"
"""Name of the MCAP metadata record with seed, scenario and version."""
_SEPARATOR = "=" * 80


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u061c\u200b-\u200f\u2028-\u202e\u2060-\u2069\ufeff]")
"""Characters a terminal acts on or that reorder text (escapes, bidi overrides, zero widths)."""


def printable(text: str, limit: int | None = None) -> str:
    """``text`` safe for a terminal: control and bidi characters as ``\\xNN``/``\\uNNNN``, cut at ``limit``."""
    if limit is not None and len(text) > limit:
        text = text[: limit - 1] + "…"
    return _CONTROL.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", text)


# --- message types -----------------------------------------------------------------------
def type_name_of(msg_type: type) -> str:
    """``pkg/msg/Type`` of a generated message class."""
    package = msg_type.__module__.split(".", 1)[0]
    return f"{package}/msg/{msg_type.__name__}"


_TYPE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*")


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


_PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
    "int64", "uint64", "string", "wstring",
}  # fmt: skip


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
    """Full ``ros2msg`` definition as rosbag2 writes it: root text, then each dependency once."""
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


# --- writing -----------------------------------------------------------------------------
class McapRecorder:
    """One rosbag2-compatible MCAP file; not thread-safe (one writer thread owns it).

    Args:
        path: the file to create (parent folders are made).
        metadata: written as the ``foresight`` metadata record (seed, scenario, version, ...).
        chunk_size: bytes after which a chunk is ended anyway.
    """

    def __init__(self, path: str | os.PathLike[str], metadata: Mapping[str, str], chunk_size: int = 64 * 1024) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 — closed in close()
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="foresight task_tree_recorder")
        self._writer.add_metadata(METADATA_NAME, {str(k): str(v) for k, v in metadata.items()})
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self.messages = 0
        self.closed = False

    def add_topic(self, topic: str, type_name: str, qos: QoSProfile) -> int:
        """Register ``topic`` of ``type_name`` offered with ``qos``; returns the channel id."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding="ros2msg", data=message_definition(type_name).encode()
            )
        metadata = {"offered_qos_profiles": qos_profiles_yaml(qos)}
        digest = type_hash(type_name)
        if digest:
            metadata["topic_type_hash"] = digest
        channel = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name], metadata=metadata
        )
        self._channels[topic] = channel
        self._sequence[channel] = 0
        return channel

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Write CDR bytes received on ``topic`` (registered with :meth:`add_topic`)."""
        channel = self._channels[topic]
        self._writer.add_message(
            channel_id=channel,
            log_time=log_time_ns,
            data=data,
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=self._sequence[channel],
        )
        self._sequence[channel] += 1
        self.messages += 1

    def flush(self) -> None:
        """End the chunk in progress and push it to the OS: it survives a kill -9 from here on."""
        self._writer.flush()

    def close(self) -> None:
        """Write the summary and footer and close the file (idempotent)."""
        if self.closed:
            return
        self.closed = True
        self._writer.finish()
        self._file.close()


# --- reading -----------------------------------------------------------------------------
MAX_TREE_DEPTH = 1000
"""Deepest task tree read (real ones are about 10 levels deep)."""
MAX_JSON_DEPTH = 64
"""Deepest nesting of a designator or parameter JSON value."""
MAX_EVENTS_BASE = 2000
"""A file may hold this many task-tree events, plus one per :data:`EVENT_BYTES` bytes of its size."""
EVENT_BYTES = 32
"""A recorded event takes about 100 bytes of file (ZSTD); fewer than 32 is a decompression bomb (an event
costs 50-170 µs to check, so this bounds the reading time by the file's size)."""


@dataclass(frozen=True)
class TopicInfo:
    """One recorded topic."""

    topic: str
    type_name: str
    schema_encoding: str
    message_encoding: str
    metadata: dict[str, str]
    messages: int


@dataclass
class Recording:
    """What a file holds: metadata, topics, raw messages, and the task-tree events per tree.

    :func:`read_recording` has checked every tree: :meth:`tree` rebuilds it without errors.
    """

    path: Path
    complete: bool
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    topics: dict[str, TopicInfo] = field(default_factory=dict)
    messages: list[tuple[str, int, bytes]] = field(default_factory=list)
    """(topic, log time ns, CDR bytes) in file order."""
    events: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    """Task-tree events per tree id, by sequence."""
    event_topics: dict[str, str] = field(default_factory=dict)
    """The topic each tree's events came on."""
    error: str = ""
    """Why the file is unfinished ("" when complete)."""
    tail_bytes: int = 0
    """Bytes of an incomplete last record that were not read."""
    _trees: dict[str, TaskTree] = field(default_factory=dict, repr=False, compare=False)

    def tree_ids(self) -> list[str]:
        """Real trees first, then projections, each in recorded order."""
        ids = list(self.events)
        order = {tree_id: i for i, tree_id in enumerate(ids)}
        return sorted(ids, key=lambda t: (not t.startswith("real"), order[t]))

    def tree(self, tree_id: str) -> TaskTree:
        """The tree ``tree_id`` rebuilt from its events (RecordingError if unknown)."""
        if tree_id not in self.events:
            known = ", ".join(self.tree_ids()[:20]) or "none"
            raise RecordingError(f"{self.path}: no tree {printable(tree_id, 80)!r} (trees: {printable(known, 400)})")
        if tree_id not in self._trees:
            try:
                self._trees[tree_id] = build_tree(tree_id, self.events[tree_id])
            except RecordingError as e:
                raise RecordingError(f"{self.path}: {e}") from None
        return self._trees[tree_id]

    def trees(self) -> dict[str, TaskTree]:
        """All trees rebuilt, by id."""
        return {tree_id: self.tree(tree_id) for tree_id in self.tree_ids()}

    def missing_events(self, tree_id: str) -> int:
        """How many sequence numbers below the highest one of ``tree_id`` have no event (lost events)."""
        seqs = {int(e["sequence"]) for e in self.events.get(tree_id, [])}
        return max(seqs) + 1 - len(seqs) if seqs else 0

    def gaps(self, tree_id: str, limit: int = 1000) -> list[int]:
        """The first ``limit`` sequence numbers missing in ``tree_id`` (empty when none)."""
        out: list[int] = []
        expected = 0
        for seq in sorted({int(e["sequence"]) for e in self.events.get(tree_id, [])}):
            while expected < seq and len(out) < limit:
                out.append(expected)
                expected += 1
            if len(out) >= limit:
                break
            expected = seq + 1
        return out


def _json_depth(value: Any) -> int:
    """Nesting depth of plain JSON data, without recursion."""
    deepest = 0
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        deepest = max(deepest, depth)
        if deepest > MAX_JSON_DEPTH:
            break
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, depth + 1) for v in item)
    return deepest


def _event(data: bytes, where: str) -> dict[str, Any]:
    """One TaskTreeEvent's CDR bytes as a checked plain-data event."""
    try:
        event = event_from_msg(deserialize_message(data, TaskTreeEvent))
    except _rclpy.RMWError:
        raise RecordingError(f"{where}: not a TaskTreeEvent (CDR does not deserialize)") from None
    except KeyError as e:
        raise RecordingError(f"{where}: unknown task status {e}") from None
    except RecursionError:
        raise RecordingError(f"{where}: JSON nested deeper than {MAX_JSON_DEPTH} levels") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise RecordingError(f"{where}: bad JSON in the event ({e})") from None
    for key in ("description", "grounded_description", "parameters"):
        value = event[key]
        if _json_depth(value) > MAX_JSON_DEPTH:
            raise RecordingError(f"{where}: {key} nested deeper than {MAX_JSON_DEPTH} levels")
        if key == "parameters" and not isinstance(value, dict):
            raise RecordingError(f"{where}: parameters are not a JSON object")
        if key != "parameters" and value is not None and not isinstance(value, dict):
            raise RecordingError(f"{where}: {key} is not a JSON object")
    return event


def _cycle(path: str, parents: Mapping[str, str]) -> bool:
    """Whether following the parents of ``path`` comes back to a task already passed."""
    seen = set()
    while path and path not in seen:
        seen.add(path)
        path = parents.get(path, "")
    return bool(path)


def build_tree(tree_id: str, events: Sequence[Mapping[str, Any]]) -> TaskTree:
    """The tree of ``events`` (by sequence), checked: RecordingError for a broken structure.

    Every task's parent must come before it; a task that is its own parent, a parent cycle, an
    orphan, a task that changes its parent or a tree deeper than :data:`MAX_TREE_DEPTH` is refused.
    """
    where = f"tree {printable(tree_id)!r}"
    parents: dict[str, str] = {}
    for event in events:
        parents.setdefault(str(event["path"]), str(event["parent_path"]))
    depth: dict[str, int] = {}
    for event in events:
        path, parent = str(event["path"]), str(event["parent_path"])
        task = f"{where}: task {printable(path, 80)!r}"
        if not path:
            raise RecordingError(f"{where}: a task with an empty path")
        if path == parent:
            raise RecordingError(f"{task} is its own parent")
        if path in depth:
            if parents[path] != parent:
                raise RecordingError(f"{task} changes its parent")
            continue
        if not parent:
            depth[path] = 1
        elif parent in depth:
            depth[path] = depth[parent] + 1
            if depth[path] > MAX_TREE_DEPTH:
                raise RecordingError(f"{where}: deeper than {MAX_TREE_DEPTH} levels")
        elif _cycle(path, parents):
            raise RecordingError(f"{task} is in a cycle of parents")
        elif parent in parents:
            raise RecordingError(f"{task} comes before its parent {printable(parent, 80)!r}")
        else:
            raise RecordingError(f"{task} is an orphan: its parent {printable(parent, 80)!r} is not in the tree")
    try:
        return TaskTree.from_events(events, tree_id=tree_id)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as e:
        raise RecordingError(f"{where}: an event does not rebuild a task ({type(e).__name__}: {e})") from None
    except RecursionError:
        raise RecordingError(f"{where}: a value is nested too deeply") from None


def read_recording(path: str | os.PathLike[str], *, keep_messages: bool = False) -> Recording:
    """Read a recording front to back and check it; an unfinished file gives what its complete records hold.

    Raises :class:`RecordingError` (message ``<path>: <reason>``) for a missing, malformed or
    hostile file (see :mod:`foresight_ros.mcap_records` for the limits), bad task-tree events
    or a broken tree.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    rec = Recording(path=path, complete=False)
    status = ReadStatus()
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    events = 0
    try:
        for record in iter_records(path, status):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Metadata):
                rec.metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Message):
                counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
                channel = channels[record.channel_id]
                schema = schemas.get(channel.schema_id)
                if keep_messages:
                    rec.messages.append((channel.topic, record.log_time, record.data))
                if schema is not None and schema.name == EVENT_TYPE:
                    events += 1
                    if events > MAX_EVENTS_BASE + status.size // EVENT_BYTES:
                        raise RecordingError(
                            f"more than {MAX_EVENTS_BASE} + 1 per {EVENT_BYTES} bytes task-tree events "
                            "(a decompression bomb?)"
                        )
                    where = f"message {counts[record.channel_id] - 1} on {printable(channel.topic, 80)}"
                    event = _event(record.data, where)
                    rec.events.setdefault(event["tree_id"], []).append(event)
                    rec.event_topics.setdefault(event["tree_id"], channel.topic)
        for events_of_tree in rec.events.values():
            events_of_tree.sort(key=lambda e: int(e["sequence"]))
    except RecordingError as e:
        raise RecordingError(f"{path}: {e}") from None
    for tree_id in rec.events:
        rec.tree(tree_id)  # every tree checked now: later commands cannot fail on one
    rec.complete = status.complete
    rec.error = status.error
    rec.tail_bytes = status.tail_bytes
    for channel in channels.values():
        schema = schemas.get(channel.schema_id)
        rec.topics[channel.topic] = TopicInfo(
            topic=channel.topic,
            type_name=schema.name if schema else "",
            schema_encoding=schema.encoding if schema else "",
            message_encoding=channel.message_encoding,
            metadata=dict(channel.metadata),
            messages=counts.get(channel.id, 0),
        )
    return rec


# --- queries -----------------------------------------------------------------------------
def _object_type(node: TaskNode | None) -> str:
    while node is not None:
        action = node.action
        if action is not None:
            obj = action.get("object")
            if isinstance(obj, Designator) and obj.get("type"):
                return str(obj.get("type"))
        node = node.parent
    return ""


@dataclass(frozen=True)
class ProjectionRow:
    """One projection run as the real tree's ``projecting`` task recorded it, checked on its tree."""

    real_tree: str
    projecting_path: str
    object_type: str
    run: int
    tree_id: str
    outcome: str
    failure: str
    failures: list[str]
    cost: float | None
    chosen: bool
    parameters: dict[str, Any]
    """Fetch-and-deliver parameters found by introspection over the run's rebuilt tree."""
    recorded: bool
    """Whether the run's own tree is in the file."""
    candidate: int = -1
    """Robust projection: the candidate this run projected on a belief sample (-1: a nominal run)."""
    sample: int = -1
    """... and on which drawn belief sample (-1: the nominal belief)."""
    projection: int = 0
    """0 for the first projection of the segment, n for its n-th re-projection."""

    def to_data(self) -> dict[str, Any]:
        """Plain data (parameters as their short text)."""
        return {
            "real_tree": self.real_tree,
            "projecting_path": self.projecting_path,
            "object": self.object_type,
            "run": self.run,
            "tree_id": self.tree_id,
            "outcome": self.outcome,
            "failure": self.failure,
            "failures": list(self.failures),
            "cost": self.cost,
            "chosen": self.chosen,
            "parameters": {k: format_value(v) for k, v in self.parameters.items()},
            "recorded": self.recorded,
            "candidate": self.candidate,
            "sample": self.sample,
            "projection": self.projection,
        }


def _run_int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | float) or not abs(value) <= 2**53:
        raise RecordingError(f"{where}: expected an integer, got {printable(_short(value), 60)}")
    return int(value)


def _run_row(real_id: str, node: TaskNode, r: Any, trees: Mapping[str, TaskTree]) -> ProjectionRow:
    """One entry of a ``projecting`` task's ``runs`` parameter as a row (RecordingError if malformed)."""
    task = f"tree {printable(real_id)!r}: task {printable(node.path, 80)!r}"
    where = f"{task}: runs"
    chosen = node.parameters.get("chosen-run")
    if not isinstance(r, dict):
        raise RecordingError(f"{where}: an entry is not an object")
    run = _run_int(r.get("run", 0), f"{where}.run")
    run_tree = trees.get(str(r.get("tree_id", "")))
    params: dict[str, Any] = {}
    if run_tree is not None and run_tree.roots:
        try:
            params = fetch_and_deliver_parameters(run_tree, run_tree.roots[0].path) or {}
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            raise RecordingError(f"{where}: run {run}: its tree does not answer the query ({e})") from None
    elif isinstance(r.get("parameters"), dict):
        params = dict(r["parameters"])
    cost = r.get("cost")
    if cost is not None and (isinstance(cost, bool) or not isinstance(cost, int | float)):
        raise RecordingError(f"{where}: run {run}: cost is not a number")
    failures = r.get("failures", [])
    if not isinstance(failures, list):
        raise RecordingError(f"{where}: run {run}: failures is not a list")
    return ProjectionRow(
        real_tree=real_id,
        projecting_path=node.path,
        object_type=_object_type(node),
        run=run,
        tree_id=str(r.get("tree_id", "")),
        outcome=str(r.get("outcome", "")),
        failure=str(r.get("failure", "")),
        failures=[str(x) for x in failures],
        cost=None if cost is None else float(cost),
        chosen=chosen is not None and run == _run_int(chosen, f"{task}: chosen-run"),
        parameters=params,
        recorded=run_tree is not None,
        candidate=_run_int(r.get("candidate", -1), f"{where}: run {run}: candidate"),
        sample=_run_int(r.get("sample", -1), f"{where}: run {run}: sample"),
        projection=_run_int(r.get("projection", 0), f"{where}: run {run}: projection"),
    )


def projection_rows(rec: Recording, object_type: str | None = None) -> list[ProjectionRow]:
    """Every projection run of every ``projecting`` task in the real trees (optionally of one object).

    Outcome, cost and the chosen run come from the ``projecting`` task; the parameters are
    recomputed with :func:`fetch_and_deliver_parameters` on the run's own recorded tree.
    RecordingError for a ``runs`` parameter that is not what the executive writes.
    """
    trees = rec.trees()
    rows: list[ProjectionRow] = []
    for real_id, tree in trees.items():
        if not real_id.startswith("real"):
            continue
        for node in tree:
            if node.name != "projecting" or "runs" not in node.parameters:
                continue
            obj = _object_type(node)
            if object_type and obj != object_type:
                continue
            runs = node.parameters.get("runs") or []
            if not isinstance(runs, list):
                continue
            rows.extend(_run_row(real_id, node, r, trees) for r in runs)
    return rows


def _subtree(tree: TaskTree, path: str | None) -> list[TaskNode]:
    if not path:
        return list(tree)
    if path not in tree:
        raise RecordingError(f"no task {printable(path, 80)!r} in tree {printable(tree.tree_id)!r}")
    return list(tree.walk(tree.get(path)))


def failures_under(tree: TaskTree, path: str | None = None) -> list[TaskNode]:
    """Failed tasks in ``tree`` (under ``path``), depth first."""
    return [n for n in _subtree(tree, path) if n.status == TaskStatus.FAILED]


_MARKS = {"created": "·", "running": "…", "succeeded": "✓", "failed": "✗", "evaporated": "~"}


def _short(value: Any, width: int = 100) -> str:
    text = format_value(value)
    if isinstance(value, list | dict):
        text = json.dumps(value, default=format_value)
    return printable(text, width)


def render_task_tree(
    tree: TaskTree, path: str | None = None, *, depth: int | None = None, parameters: bool = True
) -> str:
    """Unicode tree: mark, name, status, duration, failure, and parameter lines (optional).

    Iterative (a tree may be :data:`MAX_TREE_DEPTH` deep); every recorded text is :func:`printable`.
    """
    if path and path not in tree:
        raise RecordingError(f"no task {printable(path, 80)!r} in tree {printable(tree.tree_id)!r}")
    roots = [tree.get(path)] if path else list(tree.roots)
    lines: list[str] = []
    # (node, prefix, connector, child prefix, level), last pushed first out: children reversed.
    stack: list[tuple[TaskNode, str, str, str, int]] = [(root, "", "", "", 0) for root in reversed(roots)]
    while stack:
        node, prefix, connector, child_prefix, level = stack.pop()
        text = f"{_MARKS.get(str(node.status), '?')} {printable(node.path.rsplit('/', 1)[-1], 200)} [{node.status}]"
        if node.duration is not None:
            text += f" {node.duration:.2f}s"
        if node.failure_type:
            failure = printable(node.failure_type, 100)
            text += f" — {failure}" + (f": {printable(node.failure_message, 500)}" if node.failure_message else "")
        lines.append(prefix + connector + text)
        inner = prefix + child_prefix
        if parameters:
            for key, value in node.parameters.items():
                lines.append(f"{inner}{'│ ' if node.children else '  '} {printable(str(key), 100)}: {_short(value)}")
        if depth is not None and level >= depth:
            continue
        last = len(node.children) - 1
        for i, child in reversed(list(enumerate(node.children))):
            stack.append((child, inner, "└─ " if i == last else "├─ ", "   " if i == last else "│  ", level + 1))
    return "\n".join(lines)


_COLORS = {"succeeded": "palegreen", "failed": "salmon", "running": "lightblue", "evaporated": "gray80"}


def _dot_quote(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return '"' + printable(escaped) + '"'


def tree_to_dot(trees: Iterable[TaskTree]) -> str:
    """Graphviz DOT of one or more trees (a cluster each), nodes coloured by status."""
    lines = ["digraph task_trees {", "  rankdir=TB;", '  node [shape=box, style="rounded,filled", fontsize=10];']
    for i, tree in enumerate(trees):
        lines.append(f"  subgraph cluster_{i} {{")
        lines.append(f"    label={_dot_quote(tree.tree_id)};")
        for node in tree:
            label = f"{node.path.rsplit('/', 1)[-1]}\n{node.status}"
            if node.duration is not None:
                label += f" {node.duration:.2f}s"
            if node.failure_type:
                label += f"\n{node.failure_type}"
            color = _COLORS.get(str(node.status), "white")
            ident = _dot_quote(f"{tree.tree_id}:{node.path}")
            lines.append(f"    {ident} [label={_dot_quote(label)}, fillcolor={color}];")
        for node in tree:
            for child in node.children:
                parent_id, child_id = (_dot_quote(f"{tree.tree_id}:{p}") for p in (node.path, child.path))
                lines.append(f"    {parent_id} -> {child_id};")
        lines.append("  }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def playback_schedule(
    rec: Recording, rate: float = 1.0, topics: Sequence[str] | None = None
) -> Iterator[tuple[float, str, bytes]]:
    """(seconds after start, topic, CDR bytes) for replaying ``rec`` at ``rate`` (needs ``keep_messages``)."""
    if rate <= 0:
        raise ValueError("rate must be positive")
    selected = [m for m in rec.messages if topics is None or m[0] in topics]
    if not selected:
        return
    start = min(t for _, t, _ in selected)
    for topic, t, data in sorted(selected, key=lambda m: m[1]):
        yield (t - start) / 1e9 / rate, topic, data
