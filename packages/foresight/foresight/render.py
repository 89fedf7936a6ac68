"""Readable renderings of task trees and parameters (for the example and the ROS CLI)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .designators import Designator
from .geometry import Pose
from .task_tree import TaskNode, TaskStatus, TaskTree

__all__ = ["format_value", "render_parameters", "render_tree"]

_MARKS = {
    TaskStatus.CREATED: "·",
    TaskStatus.RUNNING: "…",
    TaskStatus.SUCCEEDED: "✓",
    TaskStatus.FAILED: "✗",
    TaskStatus.EVAPORATED: "~",
}


def format_value(value: Any) -> str:
    """Short text for a parameter value (poses as ``x y yaw``)."""
    if isinstance(value, Pose):
        x, y, _ = value.position
        return f"({x:.2f}, {y:.2f}, yaw {value.yaw:.2f})"
    if isinstance(value, Designator):
        return str(value)
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)


def _label(node: TaskNode, show_paths: bool) -> str:
    name = node.path.rsplit("/", 1)[-1] if not show_paths else node.path
    text = f"{_MARKS[node.status]} {name} [{node.status}]"
    if node.duration is not None:
        text += f" {node.duration:.2f}s"
    if node.failure_type:
        text += f" — {node.failure_type}"
    action = node.grounded_description
    if action is not None:
        shown = [f"{k}={format_value(action.get(k))}" for k in ("arm", "grasp") if k in action]
        if shown:
            text += "  (" + ", ".join(shown) + ")"
    return text


def render_tree(tree: TaskTree, *, show_paths: bool = False, max_depth: int | None = None) -> str:
    """The tree as indented unicode lines: status mark, name, status, duration, failure."""
    lines: list[str] = []

    def visit(node: TaskNode, prefix: str, last: bool, depth: int) -> None:
        connector = "" if depth == 0 else ("└─ " if last else "├─ ")
        lines.append(prefix + connector + _label(node, show_paths))
        if max_depth is not None and depth >= max_depth:
            return
        child_prefix = prefix + ("" if depth == 0 else ("   " if last else "│  "))
        for i, child in enumerate(node.children):
            visit(child, child_prefix, i == len(node.children) - 1, depth + 1)

    for root in tree.roots:
        visit(root, "", True, 0)
    return "\n".join(lines)


def render_parameters(parameters: Mapping[str, Any]) -> str:
    """``name: value`` lines."""
    if not parameters:
        return "(none)"
    width = max(len(k) for k in parameters)
    return "\n".join(f"{k.ljust(width)}  {format_value(v)}" for k, v in parameters.items())
