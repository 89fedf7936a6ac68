"""The plan library as a value: a new plan, segment or cost function without touching the core."""

from collections.abc import Iterator, Mapping
from dataclasses import replace
from types import SimpleNamespace
from typing import Any

import pytest
from foresight.costs import expected_robot_time
from foresight.designators import Designator, an_action
from foresight.geometry import Pose
from foresight.introspection import pick_best_parameters_by_distance
from foresight.language import UnknownActionType, current_context, groundings, perform, plan
from foresight.library import UnknownName
from foresight.plans import default_library
from foresight.plans.set_table import set_table_plan
from foresight.plans.transporting import transport
from foresight.rules import Reasoning
from foresight.testing import FakeProjection, make_fake_context


def wipe_spots(action: Designator, bindings: Mapping[str, Any], reasoning: Reasoning) -> Iterator[Pose]:
    """A rule: the spots to wipe on the surface the action names (the knowledge's search points)."""
    yield from reasoning.knowledge.search_locations("", str(action["surface"]))


@plan("wiping")
def wiping(action: Designator) -> Pose:
    """A new plan: look at the first spot its rule grounds (the README's "add a plan" example)."""
    spot: Pose = groundings(action).next()["spot"]
    current_context().deps.process_modules.look_at(spot)
    return spot


def test_a_new_plan_registered_in_a_library_runs() -> None:
    library = default_library().with_plan(wiping, [("spot", wipe_spots)])
    ctx, pm = make_fake_context(seed=1, library=library)
    spot = perform(an_action(type="wiping", surface="table"), ctx)
    node = ctx.tree.get("wiping")
    assert node.status == "succeeded" and node.grounded_description is not None
    assert node.grounded_description["spot"] == spot and pm.calls[-1] == ("look_at", spot)
    # The default library is a value: extending it changed nothing there.
    plain, _ = make_fake_context(seed=1)
    with pytest.raises(UnknownActionType, match="wiping"):
        perform(an_action(type="wiping", surface="table"), plain)
    assert "wiping" not in default_library().plans and "wiping" not in default_library().rules.action_types()


def test_the_default_library_holds_every_plan_with_its_rules_and_both_cost_functions() -> None:
    library = default_library()
    assert {"transporting", "fetching", "delivering", "searching", "picking-up", "placing", "navigating"} <= set(
        library.plans
    )
    assert [p for p, _ in library.rules.rules_for("fetching")][:3] == ["robot-location", "arm", "grasp"]
    assert set(library.segments) == {"fetch-and-deliver"}
    assert library.costs == {
        "pick_best_parameters_by_distance": pick_best_parameters_by_distance,
        "expected_robot_time": expected_robot_time,
    }
    with pytest.raises(UnknownName, match="unknown cost_function 'cheapest'; known: expected_robot_time, pick_best"):
        library.cost("cheapest")


def _chosen(cost_function: str) -> Any:
    ctx, _ = make_fake_context(seed=0, projection=FakeProjection(arm_reach=0.75), runs=4, arm_reach=0.75)
    ctx.projection = replace(ctx.projection, cost_function=cost_function)
    result = transport(ctx, "milk", search_location="counter", target_location="table")
    assert result.success and result.projection is not None
    assert ctx.tree.get("transporting/projecting").parameters["cost-function"] == cost_function
    return result


def test_the_second_cost_function_changes_the_chosen_run() -> None:
    """The distance heuristic takes the shortest route even if projection needed many retries on it;
    the expected robot time counts every motion of the run, retries included."""
    by_distance, by_time = _chosen("pick_best_parameters_by_distance"), _chosen("expected_robot_time")
    assert [r.failures for r in by_distance.runs] == [r.failures for r in by_time.runs]  # the same runs
    assert by_distance.chosen_run != by_time.chosen_run
    times = [r.cost for r in by_time.runs]
    assert by_time.chosen_run == times.index(min(t for t in times if t is not None))
    chosen_d, chosen_t = by_distance.runs[by_distance.chosen_run], by_time.runs[by_time.chosen_run]
    assert len(chosen_t.failures) < len(chosen_d.failures)
    assert by_time.chosen_parameters != by_distance.chosen_parameters


def test_expected_robot_time_counts_the_motions_of_a_run() -> None:
    ctx, _ = make_fake_context(seed=0, projection=FakeProjection(), runs=1)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    run = result.runs[0]
    root = run.tree.roots[0].path
    start = Pose.from_xy_yaw(0.0, 0.0, 0.0)
    seconds = expected_robot_time(run.tree, root, start)
    assert seconds is not None and seconds > pick_best_parameters_by_distance(run.tree, root, start) / 0.5
    # Farther away from the first base pose, the same run takes longer.
    farther = expected_robot_time(run.tree, root, Pose.from_xy_yaw(-1.0, 0.0, 0.0))
    assert farther is not None and farther > seconds
    assert expected_robot_time(run.tree, root + "/nothing", start) is None


def test_set_table_plan_reads_order_and_targets_off_the_scenario() -> None:
    def spec(name: str, otype: str, location: str) -> SimpleNamespace:
        return SimpleNamespace(name=name, type=otype, location=location)

    objects = (spec("cup-1", "cup", "counter"), spec("milk-1", "milk", "counter"), spec("cup-2", "cup", "counter"))
    targets = {"cup-1": spec("cup-1", "cup", "island"), "cup-2": spec("cup-2", "cup", "island")}
    table = set_table_plan(SimpleNamespace(name="k", objects=objects, targets=targets))
    assert table.order == ("cup", "milk") and table.untargeted() == ["milk"]
    assert table.steps() == [("cup", "island"), ("milk", "table")] and table.steps(["milk"]) == [("milk", "table")]
    targets["cup-2"] = spec("cup-2", "cup", "table")
    with pytest.raises(ValueError, match="objects of type cup go to different locations"):
        set_table_plan(SimpleNamespace(name="k", objects=objects, targets=targets))
