"""Reading recordings back: every task-tree event and tree checked, within limits.

:func:`read_recording` streams the records front to back within the limits of
:mod:`foresight_ros.recording.records`, so a file without summary or footer (a killed
recorder's) still yields every complete chunk; ``complete`` tells whether the file was finished,
and :func:`~foresight_ros.recording.repair.repair_recording` rewrites such a file complete. Every
event and tree is checked (CDR, JSON depth, parents before children, no cycles or orphans,
depth): a malformed or hostile file is one :class:`RecordingError`. A tree that does not rebuild
only because a task's parent was never recorded while the tree has lost events (a recorder
started after the tree began; the task-tree topics are volatile) is set aside with the reason
(``Recording.unreadable``), and the file's other trees are read. Trees are rebuilt with
:meth:`TaskTree.from_events`; walks over them are iterative. Text for a terminal goes through
:func:`foresight.render.printable`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foresight.ids import REAL_PREFIX
from foresight.introspection import MalformedTask, ProjectionRow, projection_runs
from foresight.render import printable
from foresight.task_tree import TaskTree
from foresight_interfaces.msg import TaskTreeEvent
from mcap.records import Channel, Message, Metadata, Schema
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message

from ..conversions import event_from_msg
from .bag import recording_file
from .records import ReadStatus, RecordingError, iter_records
from .schema import EVENT_TYPE

__all__ = [
    "EVENT_BYTES",
    "MAX_EVENTS_BASE",
    "MAX_JSON_DEPTH",
    "MAX_TREE_DEPTH",
    "MissingParent",
    "Recording",
    "TopicInfo",
    "build_tree",
    "playback_schedule",
    "projection_rows",
    "read_recording",
]

MAX_TREE_DEPTH = 1000
"""Deepest task tree read (real ones are about 10 levels deep)."""
MAX_JSON_DEPTH = 64
"""Deepest nesting of a designator or parameter JSON value."""
MAX_EVENTS_BASE = 2000
"""A file may hold this many task-tree events, plus one per :data:`EVENT_BYTES` bytes of its size."""
EVENT_BYTES = 32
"""A recorded event takes about 100 bytes of file (ZSTD); fewer than 32 is a decompression bomb (an event
costs 50-170 µs to check, so this bounds the reading time by the file's size)."""


class MissingParent(RecordingError):
    """A task whose parent is not (or not yet) in its tree: an orphan or a child before its parent."""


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

    :func:`read_recording` has checked every tree: :meth:`tree` rebuilds it without errors. Trees
    left out (:attr:`unreadable`) have no events here; :meth:`tree` refuses them with the reason.
    """

    path: Path
    """The MCAP file."""
    complete: bool
    bag: Path | None = None
    """The bag directory it was read from (None: the file was named)."""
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
    unreadable: dict[str, str] = field(default_factory=dict)
    """Trees left out, by id: why each does not rebuild (a task's parent was among its lost events)."""
    _trees: dict[str, TaskTree] = field(default_factory=dict, repr=False, compare=False)

    def tree_ids(self) -> list[str]:
        """Real trees first, then projections, each in recorded order."""
        ids = list(self.events)
        order = {tree_id: i for i, tree_id in enumerate(ids)}
        return sorted(ids, key=lambda t: (not t.startswith(REAL_PREFIX), order[t]))

    def tree(self, tree_id: str) -> TaskTree:
        """The tree ``tree_id`` rebuilt from its events (RecordingError if unknown or left out)."""
        if tree_id in self.unreadable:
            raise RecordingError(f"{self.path}: {self.unreadable[tree_id]}")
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
    where = f"tree {printable(tree_id, 80)!r}"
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
            raise MissingParent(f"{task} comes before its parent {printable(parent, 80)!r}")
        else:
            raise MissingParent(f"{task} is an orphan: its parent {printable(parent, 80)!r} is not in the tree")
    try:
        return TaskTree.from_events(events, tree_id=tree_id)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, OverflowError) as e:
        raise RecordingError(f"{where}: an event does not rebuild a task ({type(e).__name__}: {e})") from None
    except RecursionError:
        raise RecordingError(f"{where}: a value is nested too deeply") from None


def _lost(missing: int, first: int) -> str:
    """``missing`` lost events of a tree whose first recorded event has sequence number ``first``."""
    if first == missing:
        return "its first event was" if first == 1 else f"its first {first} events were"
    counted = "1 of its events was" if missing == 1 else f"{missing} of its events were"
    return counted if not first else f"{counted} (the first {first} among them)"


def _check_tree(rec: Recording, tree_id: str) -> None:
    """Rebuild ``tree_id``: left out when a parent is missing and events were lost, else RecordingError."""
    try:
        rec._trees[tree_id] = build_tree(tree_id, rec.events[tree_id])
    except MissingParent as e:
        missing = rec.missing_events(tree_id)
        if not missing:
            raise RecordingError(f"{rec.path}: {e}") from None
        first = min(int(event["sequence"]) for event in rec.events[tree_id])
        rec.unreadable[tree_id] = f"{e} ({_lost(missing, first)} not recorded)"
        del rec.events[tree_id]
        rec.event_topics.pop(tree_id, None)
    except RecordingError as e:
        raise RecordingError(f"{rec.path}: {e}") from None


def read_recording(path: str | os.PathLike[str], *, keep_messages: bool = False) -> Recording:
    """Read a recording — a bag directory or an MCAP file — front to back and check it; an unfinished
    file gives what its complete records hold.

    Raises :class:`RecordingError` (message ``<path>: <reason>``) for a missing, malformed or
    hostile file (see :mod:`foresight_ros.recording.records` for the limits), bad task-tree events
    or a broken tree.
    """
    given = Path(path)
    path = recording_file(given)
    rec = Recording(path=path, complete=False, bag=given if given.is_dir() else None)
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
    for tree_id in list(rec.events):  # every tree checked now: later commands cannot fail on one
        _check_tree(rec, tree_id)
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


def projection_rows(rec: Recording, object_type: str | None = None) -> list[ProjectionRow]:
    """Every projection run of the recording's real trees (:func:`foresight.introspection.projection_runs`).

    RecordingError for a ``projecting`` task whose ``runs`` parameter is not what the plans write.
    """
    try:
        return projection_runs(rec.trees(), object_type)
    except MalformedTask as e:
        raise RecordingError(str(e)) from None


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
