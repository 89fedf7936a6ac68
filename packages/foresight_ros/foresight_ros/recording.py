"""Task trees in MCAP: writing rosbag2-compatible files, reading them back, queries over them.

Writing (:class:`McapRecorder`) follows what rosbag2 writes (DESIGN §4): profile ``ros2``,
message encoding ``cdr``, schemas ``pkg/msg/Type`` with encoding ``ros2msg`` and the full
definition text, and per channel ``offered_qos_profiles`` (and ``topic_type_hash``) metadata.
Chunks are ZSTD-compressed and small, and :meth:`McapRecorder.flush` ends the chunk in
progress, so a recorder killed with ``kill -9`` leaves every flushed message readable.

Reading (:func:`read_recording`) streams the records front to back, so a file without
summary or footer (a killed recorder's) still yields every complete chunk; ``complete`` tells
whether the file was finished. Trees are rebuilt with :meth:`TaskTree.from_events`.
"""

from __future__ import annotations

import importlib
import json
import os
import struct
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from foresight.designators import Designator
from foresight.introspection import fetch_and_deliver_parameters
from foresight.render import format_value
from foresight.task_tree import TaskNode, TaskStatus, TaskTree
from foresight_interfaces.msg import TaskTreeEvent
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from .conversions import event_from_msg

__all__ = [
    "EVENT_TYPE",
    "METADATA_NAME",
    "McapRecorder",
    "ProjectionRow",
    "Recording",
    "RecordingError",
    "TopicInfo",
    "failures_under",
    "message_class",
    "message_definition",
    "playback_schedule",
    "projection_rows",
    "qos_from_yaml",
    "qos_profiles_yaml",
    "read_recording",
    "render_task_tree",
    "tree_to_dot",
    "type_hash",
    "type_name_of",
]

EVENT_TYPE = "foresight_interfaces/msg/TaskTreeEvent"
METADATA_NAME = "foresight"
"""Name of the MCAP metadata record with seed, scenario and version."""
_SEPARATOR = "=" * 80


class RecordingError(Exception):
    """A recording cannot be read (missing, not MCAP, no task-tree events where needed)."""


# --- message types -----------------------------------------------------------------------
def type_name_of(msg_type: type) -> str:
    """``pkg/msg/Type`` of a generated message class."""
    package = msg_type.__module__.split(".", 1)[0]
    return f"{package}/msg/{msg_type.__name__}"


def message_class(type_name: str) -> type:
    """The generated class of ``pkg/msg/Type``."""
    package, _, name = type_name.split("/")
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
    """The first profile of an ``offered_qos_profiles`` string (history, depth, reliability, durability)."""
    values: dict[str, str] = {}
    for line in text.splitlines():
        key, _, value = line.strip().lstrip("- ").partition(":")
        if value.strip() and key in ("history", "depth", "reliability", "durability") and key not in values:
            values[key] = value.strip()
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if values.get("history") in ("keep_all", "2") else HistoryPolicy.KEEP_LAST,
        depth=int(values.get("depth", default_depth)) or default_depth,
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
    """What a file holds: metadata, topics, raw messages, and the task-tree events per tree."""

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

    def tree_ids(self) -> list[str]:
        """Real trees first, then projections, each in recorded order."""
        ids = list(self.events)
        return sorted(ids, key=lambda t: (not t.startswith("real"), ids.index(t)))

    def tree(self, tree_id: str) -> TaskTree:
        """The tree ``tree_id`` rebuilt from its events (RecordingError if unknown)."""
        if tree_id not in self.events:
            known = ", ".join(self.tree_ids()) or "none"
            raise RecordingError(f"no tree {tree_id!r} in {self.path} (trees: {known})")
        return TaskTree.from_events(self.events[tree_id], tree_id=tree_id)

    def trees(self) -> dict[str, TaskTree]:
        """All trees rebuilt, by id."""
        return {tree_id: self.tree(tree_id) for tree_id in self.tree_ids()}

    def gaps(self, tree_id: str) -> list[int]:
        """Sequence numbers missing in ``tree_id`` (lost events; empty when none)."""
        seqs = [int(e["sequence"]) for e in self.events.get(tree_id, [])]
        if not seqs:
            return []
        present = set(seqs)
        return [s for s in range(max(seqs) + 1) if s not in present]


def read_recording(path: str | os.PathLike[str], *, keep_messages: bool = False) -> Recording:
    """Read a recording front to back; a truncated file gives what its complete chunks hold."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    rec = Recording(path=path, complete=False)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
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
                        event = event_from_msg(deserialize_message(record.data, TaskTreeEvent))
                        rec.events.setdefault(event["tree_id"], []).append(event)
                        rec.event_topics.setdefault(event["tree_id"], channel.topic)
            rec.complete = True
        except (McapError, EOFError, ValueError, KeyError, OSError, struct.error) as e:
            if not schemas and not channels and not rec.metadata:
                raise RecordingError(f"{path}: not a readable MCAP file ({e})") from e
            rec.error = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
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
    for events in rec.events.values():
        events.sort(key=lambda e: int(e["sequence"]))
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
        }


def projection_rows(rec: Recording, object_type: str | None = None) -> list[ProjectionRow]:
    """Every projection run of every ``projecting`` task in the real trees (optionally of one object).

    Outcome, cost and the chosen run come from the ``projecting`` task; the parameters are
    recomputed with :func:`fetch_and_deliver_parameters` on the run's own recorded tree.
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
            chosen = node.parameters.get("chosen-run")
            for r in runs:
                run_tree = trees.get(str(r.get("tree_id", "")))
                params: dict[str, Any] = {}
                if run_tree is not None and run_tree.roots:
                    params = fetch_and_deliver_parameters(run_tree, run_tree.roots[0].path) or {}
                elif isinstance(r.get("parameters"), dict):
                    params = dict(r["parameters"])
                cost = r.get("cost")
                rows.append(
                    ProjectionRow(
                        real_tree=real_id,
                        projecting_path=node.path,
                        object_type=obj,
                        run=int(r.get("run", 0)),
                        tree_id=str(r.get("tree_id", "")),
                        outcome=str(r.get("outcome", "")),
                        failure=str(r.get("failure", "")),
                        failures=[str(x) for x in r.get("failures", [])],
                        cost=None if cost is None else float(cost),
                        chosen=chosen is not None and int(r.get("run", -1)) == int(chosen),
                        parameters=params,
                        recorded=run_tree is not None,
                    )
                )
    return rows


def _subtree(tree: TaskTree, path: str | None) -> list[TaskNode]:
    if not path:
        return list(tree)
    if path not in tree:
        raise RecordingError(f"no task {path!r} in tree {tree.tree_id!r}")
    return list(tree.walk(tree.get(path)))


def failures_under(tree: TaskTree, path: str | None = None) -> list[TaskNode]:
    """Failed tasks in ``tree`` (under ``path``), depth first."""
    return [n for n in _subtree(tree, path) if n.status == TaskStatus.FAILED]


_MARKS = {"created": "·", "running": "…", "succeeded": "✓", "failed": "✗", "evaporated": "~"}


def _short(value: Any, width: int = 100) -> str:
    text = format_value(value)
    if isinstance(value, list | dict):
        text = json.dumps(value, default=format_value)
    return text if len(text) <= width else text[: width - 1] + "…"


def render_task_tree(
    tree: TaskTree, path: str | None = None, *, depth: int | None = None, parameters: bool = True
) -> str:
    """Unicode tree: mark, name, status, duration, failure, and parameter lines (optional)."""
    if path and path not in tree:
        raise RecordingError(f"no task {path!r} in tree {tree.tree_id!r}")
    roots = [tree.get(path)] if path else list(tree.roots)
    lines: list[str] = []

    def visit(node: TaskNode, prefix: str, connector: str, child_prefix: str, level: int) -> None:
        text = f"{_MARKS[str(node.status)]} {node.path.rsplit('/', 1)[-1]} [{node.status}]"
        if node.duration is not None:
            text += f" {node.duration:.2f}s"
        if node.failure_type:
            text += f" — {node.failure_type}" + (f": {node.failure_message}" if node.failure_message else "")
        lines.append(prefix + connector + text)
        inner = prefix + child_prefix
        if parameters:
            for key, value in node.parameters.items():
                lines.append(f"{inner}{'│ ' if node.children else '  '} {key}: {_short(value)}")
        if depth is not None and level >= depth:
            return
        for i, child in enumerate(node.children):
            last = i == len(node.children) - 1
            visit(child, inner, "└─ " if last else "├─ ", "   " if last else "│  ", level + 1)

    for root in roots:
        visit(root, "", "", "", 0)
    return "\n".join(lines)


_COLORS = {"succeeded": "palegreen", "failed": "salmon", "running": "lightblue", "evaporated": "gray80"}


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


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
