"""Readable renderings of task trees and parameters: unicode text and Graphviz DOT.

Every text taken from a tree (names, failure messages, parameter values) goes through
:func:`printable`, so a recorded tree from an untrusted file cannot act on a terminal. Walks are
iterative: a tree may be far deeper than Python's recursion limit.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Mapping
from typing import Any

from .designators import Designator
from .geometry import Pose
from .task_tree import TaskNode, TaskTree

__all__ = ["format_value", "printable", "render_parameters", "render_tree", "short_value", "tree_to_dot"]

_MARKS = {"created": "·", "running": "…", "succeeded": "✓", "failed": "✗", "evaporated": "~"}
_COLORS = {"succeeded": "palegreen", "failed": "salmon", "running": "lightblue", "evaporated": "gray80"}

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u061c\u200b-\u200f\u2028-\u202e\u2060-\u2069\ufeff]")
"""Characters a terminal acts on or that reorder text (escapes, bidi overrides, zero widths)."""


def printable(text: str, limit: int | None = None) -> str:
    """``text`` safe for a terminal: control and bidi characters as ``\\xNN``/``\\uNNNN``, cut at ``limit``."""
    if limit is not None and len(text) > limit:
        text = text[: limit - 1] + "…"
    return _CONTROL.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", text)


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


def short_value(value: Any, width: int = 100) -> str:
    """A parameter value on one printable line of at most ``width`` characters (lists and dicts as JSON)."""
    text = format_value(value)
    if isinstance(value, list | dict):
        text = json.dumps(value, default=format_value)
    return printable(text, width)


def render_tree(tree: TaskTree, path: str | None = None, *, depth: int | None = None, parameters: bool = True) -> str:
    """The tree (or the subtree at ``path``) as unicode lines: mark, name, status, duration, failure,
    and a line per parameter (unless ``parameters`` is False); ``depth`` levels below the shown roots.

    Raises KeyError for a ``path`` that is not in the tree.
    """
    if path and path not in tree:
        raise KeyError(path)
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
                mark = "│ " if node.children else "  "
                lines.append(f"{inner}{mark} {printable(str(key), 100)}: {short_value(value)}")
        if depth is not None and level >= depth:
            continue
        last = len(node.children) - 1
        for i, child in reversed(list(enumerate(node.children))):
            stack.append((child, inner, "└─ " if i == last else "├─ ", "   " if i == last else "│  ", level + 1))
    return "\n".join(lines)


def render_parameters(parameters: Mapping[str, Any]) -> str:
    """``name: value`` lines."""
    if not parameters:
        return "(none)"
    width = max(len(k) for k in parameters)
    return "\n".join(f"{k.ljust(width)}  {format_value(v)}" for k, v in parameters.items())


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
