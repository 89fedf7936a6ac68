"""The task tree: one node per task, built automatically while plans run.

Paths: a task's path is its parent's path, ``/``, and its name; the k-th task of the same
name under one parent (k ≥ 2) gets ``-k``: ``transporting/fetching/navigating``, then
``transporting/fetching/navigating-2``. Top-level tasks have no prefix (``transporting``,
``transporting-2``).

Every change (create, start, ground, parameters, end) produces one event: a plain dict with
the full node state after the change (schema in :data:`EVENT_FIELDS`), numbered per tree from
0. Listeners are called synchronously on every change; :meth:`TaskTree.from_events` rebuilds an
equal tree. All methods are thread-safe.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from enum import StrEnum
from typing import Any

from .designators import Designator
from .failures import PlanFailure, failure_from_name
from .plain import PlainData, from_plain, to_plain

__all__ = ["EVENT_FIELDS", "TaskEvent", "TaskListener", "TaskNode", "TaskStatus", "TaskTree", "leaf_failures"]

TaskEvent = dict[str, Any]
"""One task-tree event (see :data:`EVENT_FIELDS`)."""

TaskListener = Callable[[TaskEvent], None]

EVENT_FIELDS: tuple[str, ...] = (
    "tree_id",
    "sequence",
    "stamp",
    "path",
    "parent_path",
    "child_index",
    "name",
    "status",
    "description",
    "grounded_description",
    "parameters",
    "failure_type",
    "failure_message",
    "created_at",
    "started_at",
    "ended_at",
)
"""Keys of an event, in the order of ``foresight_interfaces/msg/TaskTreeEvent``."""


class TaskStatus(StrEnum):
    """Life cycle of a task."""

    CREATED = "created"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    EVAPORATED = "evaporated"


class TaskNode:
    """A task: read it freely; change it only through its :class:`TaskTree`."""

    __slots__ = (
        "_name_counts",
        "child_index",
        "children",
        "created_at",
        "description",
        "ended_at",
        "failure",
        "failure_message",
        "failure_type",
        "grounded_description",
        "name",
        "parameters",
        "parent",
        "path",
        "started_at",
        "status",
    )

    def __init__(self, name: str, path: str, parent: TaskNode | None, child_index: int) -> None:
        self.name = name
        self.path = path
        self.parent = parent
        self.child_index = child_index
        self.children: list[TaskNode] = []
        self.status = TaskStatus.CREATED
        self.description: Designator | None = None
        self.grounded_description: Designator | None = None
        self.parameters: dict[str, Any] = {}
        self.failure: BaseException | None = None
        self.failure_type = ""
        self.failure_message = ""
        self.created_at: float | None = None
        self.started_at: float | None = None
        self.ended_at: float | None = None
        self._name_counts: dict[str, int] = {}

    @property
    def parent_path(self) -> str:
        """Path of the parent, ``""`` for a top-level task."""
        return "" if self.parent is None else self.parent.path

    @property
    def action(self) -> Designator | None:
        """The most specific action description: grounded if grounded, else the original."""
        return self.grounded_description or self.description

    @property
    def duration(self) -> float | None:
        """``ended_at - started_at`` when both are known."""
        if self.started_at is None or self.ended_at is None:
            return None
        return self.ended_at - self.started_at

    def state(self) -> dict[str, Any]:
        """The node's plain state (an event without ``tree_id``, ``sequence``, ``stamp``)."""
        return {
            "path": self.path,
            "parent_path": self.parent_path,
            "child_index": self.child_index,
            "name": self.name,
            "status": str(self.status),
            "description": None if self.description is None else self.description.to_data(),
            "grounded_description": None if self.grounded_description is None else self.grounded_description.to_data(),
            "parameters": to_plain(self.parameters),
            "failure_type": self.failure_type,
            "failure_message": self.failure_message,
            "created_at": self.created_at,
            "started_at": self.started_at,
            "ended_at": self.ended_at,
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TaskNode):
            return NotImplemented
        return self.state() == other.state() and [c.path for c in self.children] == [c.path for c in other.children]

    __hash__ = object.__hash__

    def __repr__(self) -> str:
        return f"TaskNode({self.path!r}, {self.status})"


class TaskTree:
    """A thread-safe tree of tasks with an event log and change listeners."""

    def __init__(
        self, tree_id: str = "real", clock: Callable[[], float] = time.time, *, record_events: bool = True
    ) -> None:
        self.tree_id = tree_id
        self.clock = clock
        self.record_events = record_events
        self.roots: list[TaskNode] = []
        self._nodes: dict[str, TaskNode] = {}
        self._root_counts: dict[str, int] = {}
        self._events: list[TaskEvent] = []
        self._sequence = 0
        self._listeners: list[TaskListener] = []
        self._lock = threading.RLock()

    # --- reading -----------------------------------------------------------------------
    def get(self, path: str) -> TaskNode:
        """The node at ``path`` (KeyError if none)."""
        return self._nodes[path]

    def __contains__(self, path: object) -> bool:
        return path in self._nodes

    def __len__(self) -> int:
        return len(self._nodes)

    def __iter__(self) -> Iterator[TaskNode]:
        """All nodes, depth first, in creation order among siblings."""
        with self._lock:
            roots = list(self.roots)
        for root in roots:
            yield from self.walk(root)

    def walk(self, node: TaskNode) -> Iterator[TaskNode]:
        """``node`` and its descendants, depth first."""
        stack = [node]
        while stack:
            n = stack.pop()
            yield n
            stack.extend(reversed(n.children))

    def events(self) -> list[TaskEvent]:
        """A copy of the event log (empty when ``record_events`` is off)."""
        with self._lock:
            return list(self._events)

    def add_listener(self, listener: TaskListener) -> Callable[[], None]:
        """Call ``listener(event)`` synchronously on every change; returns the remover."""
        with self._lock:
            self._listeners.append(listener)

        def remove() -> None:
            with self._lock:
                if listener in self._listeners:
                    self._listeners.remove(listener)

        return remove

    # --- changing ----------------------------------------------------------------------
    def create(
        self,
        name: str,
        parent: TaskNode | None = None,
        description: Designator | None = None,
        parameters: Mapping[str, Any] | None = None,
    ) -> TaskNode:
        """Add a task under ``parent`` (top level if None) with a unique path."""
        with self._lock:
            counts = self._root_counts if parent is None else parent._name_counts
            k = counts.get(name, 0) + 1
            counts[name] = k
            local = name if k == 1 else f"{name}-{k}"
            path = local if parent is None else f"{parent.path}/{local}"
            siblings = self.roots if parent is None else parent.children
            node = TaskNode(name, path, parent, len(siblings))
            node.description = description
            node.parameters = dict(parameters or {})
            node.created_at = self.clock()
            siblings.append(node)
            self._nodes[path] = node
            self._emit(node, node.created_at)
            return node

    def start(self, node: TaskNode) -> None:
        """Mark ``node`` running."""
        with self._lock:
            node.status = TaskStatus.RUNNING
            node.started_at = self.clock()
            self._emit(node, node.started_at)

    def set_grounded(self, node: TaskNode, grounded: Designator) -> None:
        """Record the grounded (augmented) description of ``node``."""
        with self._lock:
            node.grounded_description = grounded
            self._emit(node, self.clock())

    def update_parameters(self, node: TaskNode, parameters: Mapping[str, Any]) -> None:
        """Add or replace parameters of ``node`` (values must convert to plain data)."""
        with self._lock:
            node.parameters = {**node.parameters, **parameters}
            self._emit(node, self.clock())

    def succeed(self, node: TaskNode) -> None:
        """Mark ``node`` succeeded."""
        self._end(node, TaskStatus.SUCCEEDED, None)

    def fail(self, node: TaskNode, failure: BaseException) -> None:
        """Mark ``node`` failed with ``failure`` (a PlanFailure, or a fault)."""
        self._end(node, TaskStatus.FAILED, failure)

    def evaporate(self, node: TaskNode) -> None:
        """Mark ``node`` evaporated (canceled before it could end)."""
        self._end(node, TaskStatus.EVAPORATED, None)

    def _end(self, node: TaskNode, status: TaskStatus, failure: BaseException | None) -> None:
        with self._lock:
            node.status = status
            node.ended_at = self.clock()
            if failure is not None:
                node.failure = failure
                if isinstance(failure, PlanFailure):
                    node.failure_type, node.failure_message = failure.name, failure.message
                else:
                    node.failure_type, node.failure_message = type(failure).__name__, str(failure)
            self._emit(node, node.ended_at)

    def _emit(self, node: TaskNode, stamp: float) -> None:
        if not self.record_events and not self._listeners:
            self._sequence += 1
            return
        event: TaskEvent = {"tree_id": self.tree_id, "sequence": self._sequence, "stamp": stamp}
        event.update(node.state())
        self._sequence += 1
        if self.record_events:
            self._events.append(event)
        for listener in list(self._listeners):
            listener(event)

    # --- plain data --------------------------------------------------------------------
    def to_data(self) -> dict[str, PlainData]:
        """``{"tree_id": ..., "nodes": [node states, depth first]}``."""
        return {"tree_id": self.tree_id, "nodes": [n.state() for n in self]}

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> TaskTree:
        """Inverse of :meth:`to_data`."""
        return cls.from_events(data["nodes"], tree_id=str(data["tree_id"]))

    @classmethod
    def from_events(cls, events: Iterable[Mapping[str, Any]], tree_id: str | None = None) -> TaskTree:
        """Rebuild a tree from events (or node states); later events overwrite earlier ones."""
        tree = cls(tree_id or "", record_events=False)
        for event in events:
            if tree_id is None and not tree.tree_id:
                tree.tree_id = str(event.get("tree_id", ""))
            path = str(event["path"])
            node = tree._nodes.get(path)
            if node is None:
                parent_path = str(event["parent_path"])
                parent = tree._nodes[parent_path] if parent_path else None
                node = TaskNode(str(event["name"]), path, parent, int(event["child_index"]))
                siblings = tree.roots if parent is None else parent.children
                siblings.append(node)
                counts = tree._root_counts if parent is None else parent._name_counts
                counts[node.name] = counts.get(node.name, 0) + 1
                tree._nodes[path] = node
            _apply_state(node, event)
        return tree

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TaskTree):
            return NotImplemented
        return self.to_data() == other.to_data()

    __hash__ = object.__hash__


def _apply_state(node: TaskNode, event: Mapping[str, Any]) -> None:
    node.status = TaskStatus(event["status"])
    desc, grounded = event.get("description"), event.get("grounded_description")
    node.description = None if desc is None else Designator.from_data(desc)
    node.grounded_description = None if grounded is None else Designator.from_data(grounded)
    node.parameters = dict(from_plain(event.get("parameters") or {}, Designator.from_data))
    node.failure_type = str(event.get("failure_type") or "")
    node.failure_message = str(event.get("failure_message") or "")
    node.failure = failure_from_name(node.failure_type, node.failure_message) if node.failure_type else None
    node.created_at = event.get("created_at")
    node.started_at = event.get("started_at")
    node.ended_at = event.get("ended_at")


def leaf_failures(tree: TaskTree, under: str | None = None) -> list[str]:
    """Failure names where failures arose: failed tasks (at or below ``under``) none of whose children failed."""
    prefix = None if under is None else under + "/"
    return [
        n.failure_type
        for n in tree
        if n.status == TaskStatus.FAILED
        and (prefix is None or n.path == under or n.path.startswith(prefix))
        and not any(c.status == TaskStatus.FAILED for c in n.children)
    ]
