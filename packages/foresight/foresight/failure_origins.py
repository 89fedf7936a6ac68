"""Where the failures of a transport arose: the action each leaf failure happened in and the phase of the transport.

:func:`~foresight.task_tree.leaf_failures` names the failures of a real tree; :func:`failure_origins`
gives the same failures, in the same order, each with the action type of the task it happened in
(the nearest task, itself included, whose description is an action designator: ``reaching``,
``grasping``, ``lifting``, ``placing``, ``navigating``, ``detecting``, ...) and the phase of the
transport it was under: the sub-plan of ``transporting`` (``searching``, ``fetching``,
``delivering``). Putting the object back after a delivery failed for good is the delivery's own
recovery (:func:`foresight.plans.transporting.transport`), so it counts as ``delivering``.
Pure: reads a finished tree.
"""

from __future__ import annotations

from dataclasses import dataclass

from .introspection import PUTTING_BACK
from .task_tree import TaskNode, TaskStatus, TaskTree

__all__ = [
    "DELIVERING",
    "FETCHING",
    "PHASES",
    "SEARCHING",
    "FailureOrigin",
    "failure_action",
    "failure_origins",
    "failure_phase",
]

SEARCHING = "searching"
FETCHING = "fetching"
DELIVERING = "delivering"
PHASES: tuple[str, ...] = (SEARCHING, FETCHING, DELIVERING)
"""The sub-plans of the paper's ``transport``, in the order they run."""

_PHASE_OF_TASK = {SEARCHING: SEARCHING, FETCHING: FETCHING, DELIVERING: DELIVERING, PUTTING_BACK: DELIVERING}


@dataclass(frozen=True)
class FailureOrigin:
    """One leaf failure of a real tree and where it arose."""

    failure_type: str
    action: str
    """The action type of the nearest task with an action description ("" if none has one)."""
    phase: str
    """The transport's sub-plan it was under (:data:`PHASES`); "" when it was the transport's own failure."""
    path: str
    """The failed task's path."""


def failure_action(node: TaskNode) -> str:
    """The type of the nearest action description at or above ``node`` ("" if there is none)."""
    current: TaskNode | None = node
    while current is not None:
        description = current.description
        if description is not None and description.kind == "action":
            return str(description.get("type") or "")
        current = current.parent
    return ""


def failure_phase(node: TaskNode, under: str) -> str:
    """The phase of ``node`` in the transport whose task is at ``under``: the name of the transport's child
    it is under, mapped to :data:`PHASES` (another sub-task keeps its own name); "" for the transport itself
    or a task not under it."""
    current: TaskNode | None = node
    while current is not None and current.parent is not None and current.parent.path != under:
        current = current.parent
    if current is None or current.parent is None:
        return ""
    return _PHASE_OF_TASK.get(current.name, current.name)


def failure_origins(tree: TaskTree, under: str) -> list[FailureOrigin]:
    """The leaf failures at or below ``under`` (a transporting task), as and in the order
    :func:`~foresight.task_tree.leaf_failures` lists them, each with its action and phase."""
    prefix = under + "/"
    return [
        FailureOrigin(n.failure_type, failure_action(n), failure_phase(n, under), n.path)
        for n in tree
        if n.status == TaskStatus.FAILED
        and (n.path == under or n.path.startswith(prefix))
        and not any(c.status == TaskStatus.FAILED for c in n.children)
    ]
