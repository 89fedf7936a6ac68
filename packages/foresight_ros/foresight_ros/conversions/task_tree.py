"""Task trees: TaskTreeEvent / TaskTreeSnapshot ↔ :mod:`foresight.task_tree` events and trees."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from foresight.task_tree import TaskTree
from foresight_interfaces.msg import TaskTreeEvent, TaskTreeSnapshot

from .geometry import seconds_to_stamp, stamp_to_seconds

__all__ = [
    "STATUS_CODES",
    "event_from_msg",
    "event_to_msg",
    "tree_from_snapshot",
    "tree_to_snapshot",
]

STATUS_CODES: dict[str, int] = {
    "created": TaskTreeEvent.STATUS_CREATED,
    "running": TaskTreeEvent.STATUS_RUNNING,
    "succeeded": TaskTreeEvent.STATUS_SUCCEEDED,
    "failed": TaskTreeEvent.STATUS_FAILED,
    "evaporated": TaskTreeEvent.STATUS_EVAPORATED,
}
_STATUS_NAMES = {code: name for name, code in STATUS_CODES.items()}


def _time_or_nan(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _nan_or_time(value: float) -> float | None:
    return None if math.isnan(value) else value


def event_to_msg(event: Mapping[str, Any]) -> TaskTreeEvent:
    """A task-tree event (plain data, see foresight.task_tree) → TaskTreeEvent."""
    return TaskTreeEvent(
        stamp=seconds_to_stamp(float(event["stamp"])),
        tree_id=event["tree_id"],
        sequence=int(event["sequence"]),
        path=event["path"],
        parent_path=event["parent_path"],
        child_index=int(event["child_index"]),
        name=event["name"],
        status=STATUS_CODES[event["status"]],
        description_json="" if event["description"] is None else json.dumps(event["description"]),
        grounded_description_json=(
            "" if event["grounded_description"] is None else json.dumps(event["grounded_description"])
        ),
        parameters_json=json.dumps(event["parameters"]),
        failure_type=event["failure_type"],
        failure_message=event["failure_message"],
        created_at=_time_or_nan(event["created_at"]),
        started_at=_time_or_nan(event["started_at"]),
        ended_at=_time_or_nan(event["ended_at"]),
    )


def event_from_msg(msg: TaskTreeEvent) -> dict[str, Any]:
    """TaskTreeEvent → the plain-data event it was made from (exact round trip)."""
    return {
        "tree_id": msg.tree_id,
        "sequence": int(msg.sequence),
        "stamp": stamp_to_seconds(msg.stamp),
        "path": msg.path,
        "parent_path": msg.parent_path,
        "child_index": int(msg.child_index),
        "name": msg.name,
        "status": _STATUS_NAMES[msg.status],
        "description": json.loads(msg.description_json) if msg.description_json else None,
        "grounded_description": json.loads(msg.grounded_description_json) if msg.grounded_description_json else None,
        "parameters": json.loads(msg.parameters_json) if msg.parameters_json else {},
        "failure_type": msg.failure_type,
        "failure_message": msg.failure_message,
        "created_at": _nan_or_time(msg.created_at),
        "started_at": _nan_or_time(msg.started_at),
        "ended_at": _nan_or_time(msg.ended_at),
    }


def tree_to_snapshot(tree: TaskTree) -> TaskTreeSnapshot:
    """A tree → the state of each of its tasks (depth first: parents before children)."""
    tasks = []
    for index, node in enumerate(tree):
        state = node.state()
        stamp = next((t for t in (node.ended_at, node.started_at, node.created_at) if t is not None), 0.0)
        tasks.append(event_to_msg({"tree_id": tree.tree_id, "sequence": index, "stamp": stamp, **state}))
    return TaskTreeSnapshot(tree_id=tree.tree_id, tasks=tasks)


def tree_from_snapshot(msg: TaskTreeSnapshot) -> TaskTree:
    """TaskTreeSnapshot → the tree (equal to the one it was taken of)."""
    return TaskTree.from_events((event_from_msg(t) for t in msg.tasks), tree_id=msg.tree_id)
