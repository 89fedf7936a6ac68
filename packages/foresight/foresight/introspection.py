"""Performance introspection: the predicates of Table III as generators over a task tree.

Each predicate yields its bindings (none when it does not hold), so queries compose like the
paper's Prolog rules; they work on live trees and on trees loaded from events alike.
``subtree_path`` ``None`` or ``""`` means the whole tree; otherwise the strict subtree below
that task. :func:`successful_fetch_and_deliver_params`, :func:`fetch_and_deliver_parameters`
and :func:`pick_best_parameters_by_distance` are built only from the predicates (Section V).
:func:`failed_tasks`, :func:`transported_object_type` and :func:`projection_runs` answer the
questions a recording is asked (``task_tree failures`` / ``projections``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

from .designators import Designator
from .geometry import Pose
from .ids import REAL_PREFIX
from .render import format_value, printable, short_value
from .task_tree import TaskNode, TaskStatus, TaskTree

__all__ = [
    "FETCH_AND_DELIVER_PARAMETERS",
    "PROJECTING",
    "PUTTING_BACK",
    "FetchAndDeliverParams",
    "MalformedTask",
    "ProjectionRow",
    "action_subtask",
    "action_task_next_sibling",
    "action_task_previous_sibling",
    "failed_tasks",
    "fetch_and_deliver_parameters",
    "pick_best_parameters_by_distance",
    "projection_runs",
    "successful_fetch_and_deliver_params",
    "task",
    "task_created_at",
    "task_ended_at",
    "task_failure",
    "task_outcome",
    "task_path",
    "task_started_at",
    "transported_object_type",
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


# --- queries over recorded trees ---------------------------------------------------------
class MalformedTask(ValueError):
    """A task's recorded parameters are not what the plans write (a hostile or broken recording)."""


def failed_tasks(tree: TaskTree, path: str | None = None) -> list[TaskNode]:
    """Failed tasks of ``tree``, or of the task at ``path`` and below, depth first (KeyError: no such task)."""
    nodes = tree.walk(tree.get(path)) if path else iter(tree)
    return [n for n in nodes if n.status == TaskStatus.FAILED]


def transported_object_type(node: TaskNode | None) -> str:
    """The type of the object designator of ``node``'s action or of its nearest ancestor's ("" if none)."""
    while node is not None:
        action = node.action
        if action is not None:
            obj = action.get("object")
            if isinstance(obj, Designator) and obj.get("type"):
                return str(obj.get("type"))
        node = node.parent
    return ""


PROJECTING = "projecting"
"""The task under which a plan records its projection: ``runs``, ``chosen-run``, candidates."""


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
    """Fetch-and-deliver parameters found by introspection over the run's own tree."""
    recorded: bool
    """Whether the run's own tree is known."""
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
        raise MalformedTask(f"{where}: expected an integer, got {printable(short_value(value), 60)}")
    return int(value)


def _run_row(real_id: str, node: TaskNode, r: Any, trees: Mapping[str, TaskTree]) -> ProjectionRow:
    """One entry of a ``projecting`` task's ``runs`` parameter as a row (MalformedTask if malformed)."""
    task = f"tree {printable(real_id)!r}: task {printable(node.path, 80)!r}"
    where = f"{task}: runs"
    chosen = node.parameters.get("chosen-run")
    if not isinstance(r, dict):
        raise MalformedTask(f"{where}: an entry is not an object")
    run = _run_int(r.get("run", 0), f"{where}.run")
    run_tree = trees.get(str(r.get("tree_id", "")))
    params: dict[str, Any] = {}
    if run_tree is not None and run_tree.roots:
        try:
            params = fetch_and_deliver_parameters(run_tree, run_tree.roots[0].path) or {}
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            raise MalformedTask(f"{where}: run {run}: its tree does not answer the query ({e})") from None
    elif isinstance(r.get("parameters"), dict):
        params = dict(r["parameters"])
    cost = r.get("cost")
    if cost is not None and (isinstance(cost, bool) or not isinstance(cost, int | float)):
        raise MalformedTask(f"{where}: run {run}: cost is not a number")
    failures = r.get("failures", [])
    if not isinstance(failures, list):
        raise MalformedTask(f"{where}: run {run}: failures is not a list")
    return ProjectionRow(
        real_tree=real_id,
        projecting_path=node.path,
        object_type=transported_object_type(node),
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


def projection_runs(trees: Mapping[str, TaskTree], object_type: str | None = None) -> list[ProjectionRow]:
    """Every projection run of every ``projecting`` task in the real trees of ``trees`` (by id; optionally
    only those transporting ``object_type``).

    Outcome, cost and the chosen run come from the ``projecting`` task; the parameters are
    recomputed with :func:`fetch_and_deliver_parameters` on the run's own tree when ``trees`` holds it.
    Raises :class:`MalformedTask` for a ``runs`` parameter that is not what the plans write.
    """
    rows: list[ProjectionRow] = []
    for real_id, tree in trees.items():
        if not real_id.startswith(REAL_PREFIX):
            continue
        for node in tree:
            if node.name != PROJECTING or "runs" not in node.parameters:
                continue
            if object_type and transported_object_type(node) != object_type:
                continue
            runs = node.parameters.get("runs") or []
            if isinstance(runs, list):
                rows.extend(_run_row(real_id, node, r, trees) for r in runs)
    return rows
