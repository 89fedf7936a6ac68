"""``task_tree list FILE|BAG``: what a recording holds — the bag, metadata, topics and each tree with its roots.

A tree's line gives its whole span (the first root's start to the last root's end: a SetTable goal's
five transports, not only the first) and its overall status; under it, one line per top-level task,
named by the object it transports (:func:`foresight.introspection.transported_object_type`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass

from foresight.introspection import transported_object_type
from foresight.render import printable
from foresight.task_tree import TaskNode, TaskTree

from ..recording import Recording, read_recording
from .task_tree_live import warn_incomplete

__all__ = ["RootLine", "TreeSummary", "list_recording", "summarize"]

_ORDER = ("running", "created", "failed", "evaporated", "succeeded")
"""A tree's status is its roots' first in this order: one still running, else one failed, ..."""


@dataclass(frozen=True)
class RootLine:
    """One top-level task of a tree."""

    path: str
    object_type: str
    status: str
    duration: float | None


@dataclass(frozen=True)
class TreeSummary:
    """A tree as ``task_tree list`` shows it."""

    status: str
    span: float | None
    """Seconds from the first root's start (or creation) to the last root's end (None: a root has not ended)."""
    roots: tuple[RootLine, ...]


def _start(node: TaskNode) -> float | None:
    return node.started_at if node.started_at is not None else node.created_at


def summarize(tree: TaskTree) -> TreeSummary:
    """The status, whole span and per-object roots of ``tree``."""
    roots = tuple(
        RootLine(root.path, transported_object_type(root), str(root.status), root.duration) for root in tree.roots
    )
    statuses = {line.status for line in roots}
    status = next((s for s in _ORDER if s in statuses), "-")
    starts = [t for t in (_start(root) for root in tree.roots) if t is not None]
    ends = [root.ended_at for root in tree.roots]
    span = None
    if starts and ends and all(e is not None for e in ends):
        span = max(e for e in ends if e is not None) - min(starts)
    return TreeSummary(status, span, roots)


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f} s"


def list_recording(args: argparse.Namespace) -> int:
    """Print the bag or file, its metadata, topics and trees."""
    rec = read_recording(args.file)
    warn_incomplete(rec)
    state = "complete" if rec.complete else "unfinished"
    size = rec.path.stat().st_size
    if rec.bag is not None:
        print(f"{printable(str(rec.bag))}  (rosbag2 bag: {printable(rec.path.name)}, {state}, {size} bytes)")
    else:
        print(f"{printable(str(rec.path))}  ({state}, {size} bytes)")
    for name, values in rec.metadata.items():
        text = ", ".join(f"{k}={v}" for k, v in values.items())
        print(f"metadata {printable(name, 80)}: {printable(text, 2000)}")
    print("topics:")
    for info in rec.topics.values():
        print(f"  {printable(info.topic, 80):32s} {printable(info.type_name, 80):44s} {info.messages:6d} msgs")
    _print_trees(rec, rec.tree_ids())
    return 0


def _print_trees(rec: Recording, tree_ids: Sequence[str]) -> None:
    print("trees (duration: first start to last end of the top-level tasks):")
    for tree_id in tree_ids:
        tree = rec.tree(tree_id)
        summary = summarize(tree)
        missing = rec.missing_events(tree_id)
        lost = f"  MISSING {missing} events" if missing else ""
        events = len(rec.events[tree_id])
        if len(summary.roots) == 1:
            (root,) = summary.roots
            roots = f"{printable(root.path, 60)} {printable(root.object_type, 40) or '?'}"
        else:
            roots = f"{len(summary.roots)} top-level tasks"
        print(
            f"  {printable(tree_id, 80):28s} {len(tree):4d} tasks {events:5d} events  {summary.status:10s} "
            f"{_seconds(summary.span):>10s}  {roots}{lost}"
        )
        if len(summary.roots) > 1:
            for line in summary.roots:
                what = printable(line.object_type, 40) or "?"
                duration = _seconds(line.duration)
                print(f"      {printable(line.path, 60):26s} {what:12s} {line.status:10s} {duration:>10s}")
    for tree_id in rec.unreadable:
        print(f"  {printable(tree_id, 80):28s} left out: events it needs were not recorded (see the note)")
