"""Performance introspection: the predicates of Table III as generators over a task tree.

Each predicate yields its bindings (none when it does not hold), so queries compose like the
paper's Prolog rules; they work on live trees and on trees loaded from events alike.
``subtree_path`` ``None`` or ``""`` means the whole tree; otherwise the strict subtree below
that task. :func:`successful_fetch_and_deliver_params`, :func:`fetch_and_deliver_parameters`
and :func:`pick_best_parameters_by_distance` are built only from the predicates (Section V).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

from .designators import Designator
from .geometry import Pose
from .task_tree import TaskNode, TaskStatus, TaskTree

__all__ = [
    "FETCH_AND_DELIVER_PARAMETERS",
    "PUTTING_BACK",
    "FetchAndDeliverParams",
    "action_subtask",
    "action_task_next_sibling",
    "action_task_previous_sibling",
    "fetch_and_deliver_parameters",
    "pick_best_parameters_by_distance",
    "successful_fetch_and_deliver_params",
    "task",
    "task_created_at",
    "task_ended_at",
    "task_failure",
    "task_outcome",
    "task_path",
    "task_started_at",
]

FETCH_AND_DELIVER_PARAMETERS: tuple[str, ...] = (
    "fetch-robot-location",
    "arm",
    "grasp",
    "deliver-robot-location",
    "obj-target-location",
)
"""The five parameters the paper's transport plan infers by projection."""

_ENDED = (TaskStatus.SUCCEEDED, TaskStatus.FAILED, TaskStatus.EVAPORATED)


def task(tree: TaskTree, subtree_path: str | None = None) -> Iterator[TaskNode]:
    """task(-, Task) / task(SubtreePath, Task): every task of the tree or of the subtree."""
    if not subtree_path:
        yield from tree
        return
    if subtree_path not in tree:
        return
    root = tree.get(subtree_path)
    walk = tree.walk(root)
    next(walk)
    yield from walk


def task_path(t: TaskNode) -> Iterator[str]:
    """task_path(Task, Path)."""
    yield t.path


def task_outcome(t: TaskNode) -> Iterator[str]:
    """task_outcome(Task, Outcome): ``succeeded``, ``failed`` or ``evaporated`` once ended."""
    if t.status in _ENDED:
        yield str(t.status)


def task_failure(t: TaskNode) -> Iterator[BaseException]:
    """task_failure(Task, Failure): the failure object of a failed task."""
    if t.status == TaskStatus.FAILED and t.failure is not None:
        yield t.failure


def task_created_at(t: TaskNode) -> Iterator[float]:
    """task_created_at(Task, Time)."""
    if t.created_at is not None:
        yield t.created_at


def task_started_at(t: TaskNode) -> Iterator[float]:
    """task_started_at(Task, Time)."""
    if t.started_at is not None:
        yield t.started_at


def task_ended_at(t: TaskNode) -> Iterator[float]:
    """task_ended_at(Task, Time)."""
    if t.ended_at is not None:
        yield t.ended_at


def _action_type(t: TaskNode) -> str | None:
    d = t.description
    return d.type if d is not None and d.kind == "action" else None


def action_subtask(
    tree: TaskTree, subtree_path: str | None, action_type: str | None = None
) -> Iterator[tuple[TaskNode, Designator]]:
    """action_subtask(SubtreePath, ActionType, Task, Action): action tasks (of the type) and their descriptions.

    The description is the grounded one when the task was grounded.
    """
    for t in task(tree, subtree_path):
        kind = _action_type(t)
        if kind is not None and (action_type is None or kind == action_type):
            action = t.action
            assert action is not None
            yield t, action


def _in_subtree(t: TaskNode, subtree_path: str | None) -> bool:
    return not subtree_path or t.path.startswith(subtree_path + "/")


def action_task_previous_sibling(
    tree: TaskTree, subtree_path: str | None, t: TaskNode, action_type: str
) -> Iterator[TaskNode]:
    """action_task_previous_sibling: the closest earlier sibling action task of ``action_type``."""
    if t.parent is None and subtree_path:
        return
    if not _in_subtree(t, subtree_path):
        return
    siblings = tree.roots if t.parent is None else t.parent.children
    for s in reversed(siblings[: t.child_index]):
        if _action_type(s) == action_type:
            yield s
            return


def action_task_next_sibling(
    tree: TaskTree, subtree_path: str | None, t: TaskNode, action_type: str
) -> Iterator[TaskNode]:
    """action_task_next_sibling: the closest later sibling action task of ``action_type``."""
    if not _in_subtree(t, subtree_path):
        return
    siblings = tree.roots if t.parent is None else t.parent.children
    for s in siblings[t.child_index + 1 :]:
        if _action_type(s) == action_type:
            yield s
            return


class FetchAndDeliverParams(NamedTuple):
    """One binding of :func:`successful_fetch_and_deliver_params`."""

    pick_nav_action: Designator
    pick_action: Designator
    place_nav_action: Designator
    place_action: Designator


PUTTING_BACK = "putting-back"
"""The task under which transporting sets an object down after a delivery failed for good."""


def successful_fetch_and_deliver_params(tree: TaskTree, parent_path: str | None) -> Iterator[FetchAndDeliverParams]:
    """The paper's query: navigating/picking-up and navigating/placing of a successful fetch and deliver."""
    for fetch_task, _ in action_subtask(tree, parent_path, "fetching"):
        for fetch_path in task_path(fetch_task):
            for pick_task, pick_action in action_subtask(tree, fetch_path, "picking-up"):
                if "succeeded" not in task_outcome(pick_task):
                    continue
                for pick_nav_task in action_task_previous_sibling(tree, fetch_path, pick_task, "navigating"):
                    for nav_task, pick_nav_action in action_subtask(tree, fetch_path, "navigating"):
                        if nav_task is not pick_nav_task:
                            continue
                        yield from _deliver_params(tree, parent_path, pick_nav_action, pick_action)


def _deliver_params(
    tree: TaskTree, parent_path: str | None, pick_nav_action: Designator, pick_action: Designator
) -> Iterator[FetchAndDeliverParams]:
    for deliver_task, _ in action_subtask(tree, parent_path, "delivering"):
        if "succeeded" not in task_outcome(deliver_task) or _putting_back(deliver_task):
            continue
        for deliver_path in task_path(deliver_task):
            for place_task, place_action in action_subtask(tree, deliver_path, "placing"):
                if "succeeded" not in task_outcome(place_task):
                    continue
                for place_nav_task in action_task_previous_sibling(tree, deliver_path, place_task, "navigating"):
                    for nav_task, place_nav_action in action_subtask(tree, deliver_path, "navigating"):
                        if nav_task is place_nav_task:
                            yield FetchAndDeliverParams(pick_nav_action, pick_action, place_nav_action, place_action)


def _putting_back(t: TaskNode) -> bool:
    """Whether ``t`` sets an undeliverable object down again (under a ``putting-back`` task): not a delivery."""
    node: TaskNode | None = t.parent
    while node is not None:
        if node.name == PUTTING_BACK:
            return True
        node = node.parent
    return False


def fetch_and_deliver_parameters(tree: TaskTree, parent_path: str | None) -> dict[str, Any] | None:
    """The five transport parameters of the first successful fetch and deliver, or None."""
    for p in successful_fetch_and_deliver_params(tree, parent_path):
        return {
            "fetch-robot-location": p.pick_nav_action.get("location"),
            "arm": p.pick_action.get("arm"),
            "grasp": p.pick_action.get("grasp"),
            "deliver-robot-location": p.place_nav_action.get("location"),
            "obj-target-location": p.place_action.get("target"),
        }
    return None


def _leg(a: Pose, b: Pose) -> float:
    return 1.0 * a.distance_to(b) + 1.0 * abs(a.angle_to(b))


def pick_best_parameters_by_distance(tree: TaskTree, parent_path: str | None, start: Pose) -> float | None:
    """Cost of a run: route ``start`` → pick base → place base (distance + |angle| per leg).

    None when the run has no successful fetch and deliver (no poses); the minimum wins.
    """
    for p in successful_fetch_and_deliver_params(tree, parent_path):
        pick, place = p.pick_nav_action.get("location"), p.place_nav_action.get("location")
        if isinstance(pick, Pose) and isinstance(place, Pose):
            return _leg(start, pick) + _leg(pick, place)
    return None
