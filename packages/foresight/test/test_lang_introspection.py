import pytest
from foresight.geometry import Pose
from foresight.introspection import (
    action_subtask,
    action_task_next_sibling,
    action_task_previous_sibling,
    fetch_and_deliver_parameters,
    pick_best_parameters_by_distance,
    successful_fetch_and_deliver_params,
    task,
    task_created_at,
    task_ended_at,
    task_failure,
    task_outcome,
    task_path,
    task_started_at,
)
from foresight.plans.transporting import transport
from foresight.task_tree import TaskTree
from foresight.testing import make_fake_context


@pytest.fixture(params=["live", "loaded"])
def recorded(request):
    """A real run (no projection) whose first grip closes on nothing: picking-up fails once."""
    ctx, pm = make_fake_context(seed=5, candidate_order="fixed")
    pm.fail_grips = 1
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success
    tree = ctx.tree if request.param == "live" else TaskTree.from_events(ctx.tree.events())
    return tree, result


def test_task_and_task_path(recorded) -> None:
    tree, _ = recorded
    everything = list(task(tree))
    assert everything[0].path == "transporting" and len(everything) == len(tree)
    sub = list(task(tree, "transporting/fetching"))
    assert sub and all(next(task_path(t)).startswith("transporting/fetching/") for t in sub)
    assert list(task(tree, "no/such/path")) == []


def test_outcome_failure_and_timestamps(recorded) -> None:
    tree, _ = recorded
    picks = [t for t, _ in action_subtask(tree, "transporting/fetching", "picking-up")]
    # back grasp: approach from behind the cup, unreachable; front: closes on nothing once; regrasp.
    assert [next(task_outcome(t)) for t in picks] == ["failed", "failed", "succeeded"]
    assert [f.name for t in picks for f in task_failure(t)] == [
        "manipulation-pose-unreachable",
        "gripper-closed-completely",
    ]
    assert list(task_failure(picks[2])) == []
    for t in task(tree):
        (c,), (s,), (e,) = task_created_at(t), task_started_at(t), task_ended_at(t)
        assert c <= s <= e
    assert next(task_ended_at(picks[1])) <= next(task_started_at(picks[2]))


def test_action_subtask_gives_grounded_actions(recorded) -> None:
    tree, _ = recorded
    all_actions = list(action_subtask(tree, "transporting", None))
    assert {a.type for _, a in all_actions} >= {"searching", "fetching", "delivering", "navigating", "placing"}
    ((fetch_task, fetch_action),) = action_subtask(tree, "transporting", "fetching")
    assert fetch_task.path == "transporting/fetching" and fetch_action["arm"] in ("left", "right")
    original = fetch_task.description
    assert original is not None and "arm" not in original
    assert all(fetch_action[k] == v for k, v in original.properties.items())


def test_previous_and_next_siblings(recorded) -> None:
    tree, _ = recorded
    picks = [t for t, _ in action_subtask(tree, "transporting/fetching", "picking-up")]
    (nav,) = action_task_previous_sibling(tree, "transporting/fetching", picks[2], "navigating")
    assert nav.path == "transporting/fetching/navigating-2"  # the regrasp re-perceived from the same base
    (nav1,) = action_task_previous_sibling(tree, "transporting/fetching", picks[1], "navigating")
    assert nav1.path == "transporting/fetching/navigating"
    (nxt,) = action_task_next_sibling(tree, "transporting/fetching", picks[0], "picking-up")
    assert nxt is picks[1]
    assert list(action_task_next_sibling(tree, "transporting/fetching", picks[2], "picking-up")) == []
    assert list(action_task_previous_sibling(tree, "transporting/delivering", picks[2], "navigating")) == []


def test_successful_fetch_and_deliver_params_and_cost(recorded) -> None:
    tree, result = recorded
    (p,) = successful_fetch_and_deliver_params(tree, "transporting")
    assert p.pick_action.type == "picking-up" and p.place_action.type == "placing"
    params = fetch_and_deliver_parameters(tree, "transporting")
    assert params == result.parameters
    assert params["obj-target-location"] == p.place_action["target"]
    start = Pose()
    pick, place = params["fetch-robot-location"], params["deliver-robot-location"]
    expected = start.distance_to(pick) + start.angle_to(pick) + pick.distance_to(place) + pick.angle_to(place)
    assert pick_best_parameters_by_distance(tree, "transporting", start) == pytest.approx(expected)


def test_failed_delivery_gives_no_params() -> None:
    ctx, _ = make_fake_context(seed=5)
    result = transport(ctx, "cup", search_location="counter", target_location="nowhere")
    assert not result.success and result.failure.name == "object-undeliverable"
    assert list(successful_fetch_and_deliver_params(ctx.tree, result.task_path)) == []
    assert pick_best_parameters_by_distance(ctx.tree, result.task_path, Pose()) is None
