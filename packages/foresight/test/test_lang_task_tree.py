import json
import threading

import pytest
from foresight.designators import an_action
from foresight.failures import ManipulationPoseUnreachable, PlanFailure
from foresight.geometry import Pose
from foresight.language import TaskCanceled, perform, run_task, task, use_context
from foresight.task_tree import EVENT_FIELDS, TaskStatus, TaskTree


class Ticks:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        self.t += 1.0
        return self.t


def test_paths_statuses_and_timestamps() -> None:
    tree = TaskTree("t", Ticks())
    root = tree.create("transporting", description=an_action(type="transporting"))
    f = tree.create("fetching", root)
    n1, n2, n3 = (tree.create("navigating", f) for _ in range(3))
    assert [n.path for n in (n1, n2, n3)] == [
        "transporting/fetching/navigating",
        "transporting/fetching/navigating-2",
        "transporting/fetching/navigating-3",
    ]
    assert tree.create("transporting").path == "transporting-2"
    assert n2.parent is f and f.children == [n1, n2, n3] and n3.child_index == 2
    tree.start(n1)
    tree.succeed(n1)
    tree.start(n2)
    tree.fail(n2, ManipulationPoseUnreachable("no IK"))
    assert n1.status == TaskStatus.SUCCEEDED and n2.status == TaskStatus.FAILED and n3.status == TaskStatus.CREATED
    assert n1.created_at < n1.started_at < n1.ended_at
    assert n2.failure_type == "manipulation-pose-unreachable" and n2.failure_message == "no IK"


def test_events_schema_sequence_listener_and_round_trip() -> None:
    tree = TaskTree("t", Ticks())
    seen = []
    remove = tree.add_listener(seen.append)
    root = tree.create("transporting", description=an_action(type="transporting"), parameters={"p": Pose()})
    tree.start(root)
    tree.set_grounded(root, root.description.augmented(arm="left"))
    child = tree.create("navigating", root, an_action(type="navigating", location=Pose.from_xy_yaw(1, 2, 3)))
    tree.start(child)
    tree.fail(child, PlanFailure("x"))
    tree.update_parameters(root, {"runs": [1, 2], "cost": None})
    tree.succeed(root)
    events = tree.events()
    assert seen == events and len(events) == 8
    assert [e["sequence"] for e in events] == list(range(8))
    assert all(tuple(e) == EVENT_FIELDS for e in events)
    assert events[0]["parent_path"] == "" and events[3]["parent_path"] == "transporting"
    assert events[-1]["status"] == "succeeded" and events[-1]["grounded_description"]["properties"]["arm"] == "left"
    rebuilt = TaskTree.from_events(json.loads(json.dumps(events)))
    assert rebuilt == tree and rebuilt.tree_id == "t"
    assert rebuilt.get("transporting/navigating") == child
    assert rebuilt.get("transporting").parameters["p"] == Pose()
    assert rebuilt.get("transporting/navigating").failure.name == "plan-failure"
    assert TaskTree.from_data(tree.to_data()) == tree
    remove()
    tree.create("x")
    assert len(seen) == 8 and len(tree.events()) == 9


def test_tree_equality_detects_differences() -> None:
    a, b = TaskTree("t", Ticks()), TaskTree("t", Ticks())
    for t in (a, b):
        t.start(t.create("x"))
    assert a == b
    b.succeed(b.get("x"))
    assert a != b


def test_concurrent_creation_is_thread_safe() -> None:
    tree = TaskTree("t")
    root = tree.create("root")

    def work() -> None:
        for _ in range(200):
            n = tree.create("step", root)
            tree.start(n)
            tree.succeed(n)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    paths = [c.path for c in root.children]
    assert len(paths) == 800 == len(set(paths))
    assert [e["sequence"] for e in tree.events()] == list(range(1 + 800 * 3))


def test_language_builds_tree_and_cancel_evaporates(fake) -> None:
    ctx, _ = fake
    cancel = threading.Event()
    ctx.cancel = cancel
    with use_context(ctx):
        with task("outer") as outer:
            run_task("inner", lambda: None)
        with pytest.raises(ManipulationPoseUnreachable):
            run_task("bad", lambda: (_ for _ in ()).throw(ManipulationPoseUnreachable()))

        def cancel_then_perform() -> None:
            cancel.set()
            perform(an_action(type="looking", target=Pose()))

        with pytest.raises(TaskCanceled):
            run_task("canceled", cancel_then_perform)
    assert outer.status == "succeeded" and ctx.tree.get("outer/inner").status == "succeeded"
    assert ctx.tree.get("bad").failure_type == "manipulation-pose-unreachable"
    assert ctx.tree.get("canceled").status == TaskStatus.EVAPORATED
    assert "canceled/looking" not in ctx.tree
