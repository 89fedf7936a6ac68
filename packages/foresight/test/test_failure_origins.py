"""failure_origins on real trees of in-process transports: each leaf failure with its action and phase."""

from __future__ import annotations

import random
from collections.abc import Iterator
from dataclasses import replace

from foresight.designators import an_action, an_object
from foresight.failure_origins import FailureOrigin, failure_action, failure_origins, failure_phase
from foresight.geometry import Pose
from foresight.language import perform, use_context
from foresight.plans.transporting import TransportResult, transport
from foresight.task_tree import TaskTree, leaf_failures
from foresight.testing import FakeKnowledge, FakeProjection, make_fake_context


def _origins(result: TransportResult) -> list[FailureOrigin]:
    origins = failure_origins(result.tree, result.task_path)
    # the same failures as the executive counts, in the same order
    assert [o.failure_type for o in origins] == leaf_failures(result.tree, result.task_path)
    return origins


def test_gripper_and_reach_failures_are_fetching_with_their_actions() -> None:
    ctx, pm = make_fake_context(seed=2)
    pm.fail_grips = 2
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success
    origins = _origins(result)
    assert [(o.failure_type, o.action, o.phase) for o in origins] == [
        ("manipulation-pose-unreachable", "reaching", "fetching"),
        ("gripper-closed-completely", "gripping", "fetching"),
        ("gripper-closed-completely", "gripping", "fetching"),
        ("manipulation-pose-unreachable", "reaching", "fetching"),
        ("manipulation-pose-unreachable", "reaching", "fetching"),
        ("manipulation-pose-unreachable", "reaching", "fetching"),
    ]
    assert all(o.path.startswith("transporting/fetching/picking-up") for o in origins)


class LooksAwayFirst(FakeKnowledge):
    """The first two search points see nothing: searching fails twice, then finds the object."""

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        yield Pose((0.0, 1.4, 0.9))
        yield Pose((0.0, -1.4, 0.9))
        yield from super().search_locations(object_type, location)


def test_failures_while_searching_are_searching() -> None:
    ctx, _ = make_fake_context(seed=4)
    ctx.deps = replace(ctx.deps, knowledge=LooksAwayFirst())
    result = transport(ctx, "bowl", search_location="counter", target_location="table")
    assert result.success, result.failure
    origins = _origins(result)
    searching = [o for o in origins if o.phase == "searching"]
    assert len(searching) == 2
    assert {(o.failure_type, o.action) for o in searching} == {("perception-object-not-found", "detecting")}
    assert all(o.phase in ("fetching", "delivering") for o in origins if o not in searching)


class UnreachablePlacing(FakeKnowledge):
    def target_locations(self, object_type: str, location: str, rng: random.Random) -> Iterator[Pose]:
        for i in range(10):
            yield Pose((-1.3, -0.5 + 0.1 * i, 0.8))

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        return [p.translated(dz=1.0) for p in super().putting_trajectory(object_type, arm, grasp, target_pose)]


def test_placing_failures_are_delivering_and_putting_back_counts_as_delivering() -> None:
    ctx, _ = make_fake_context(seed=1)
    ctx.deps = replace(ctx.deps, knowledge=UnreachablePlacing())
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.failure is not None and result.failure.name == "object-undeliverable"
    origins = _origins(result)
    delivering = [o for o in origins if o.path.startswith("transporting/delivering/")]
    assert len(delivering) == 3 * 6  # every placing of every relocation and target failed
    assert {(o.action, o.phase) for o in delivering} == {("reaching", "delivering")}
    back = [o for o in origins if o.path.startswith("transporting/putting-back/")]
    assert back, "putting back (its trajectory is raised too) fails"
    assert {o.phase for o in back} == {"delivering"}


def test_a_tolerated_retract_failure_is_placing_s_retracting() -> None:
    class UnreachableRetract(FakeKnowledge):
        def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put: list[Pose]) -> list[Pose]:
            return [put[-1].translated(dz=2.0)]

    ctx, _ = make_fake_context(seed=4)
    ctx.deps = replace(ctx.deps, knowledge=UnreachableRetract())
    result = transport(ctx, "bowl", search_location="counter", target_location="table")
    assert result.success
    (origin,) = [o for o in _origins(result) if o.path.endswith("/retracting")]
    assert (origin.action, origin.phase) == ("retracting", "delivering")


def test_only_the_transport_at_the_path_counts_and_a_held_object_is_delivering() -> None:
    ctx, pm = make_fake_context(seed=4)
    with use_context(ctx):
        found = perform(an_action(type="searching", object=an_object(type="cup"), location="counter"))
        perform(an_action(type="fetching", object=found))
    first = transport(ctx, "cup", target_pose=Pose.from_xy_yaw(0.0, 0.0, 0.0, z=5.0))  # held: no search
    assert not first.success and first.task_path == "transporting"
    origins = _origins(first)
    assert origins and {o.phase for o in origins} == {"delivering"}
    pm.fail_grips = 1
    second = transport(ctx, "bowl", search_location="counter", target_location="table")
    assert second.task_path == "transporting-2"
    mine = _origins(second)
    assert all(o.path.startswith("transporting-2/") for o in mine)
    assert ("gripper-closed-completely", "gripping", "fetching") in {(o.failure_type, o.action, o.phase) for o in mine}


def test_with_projection_the_real_tree_s_failures_keep_their_phases() -> None:
    ctx, pm = make_fake_context(seed=2, projection=FakeProjection(), runs=3)
    pm.fail_grips = 1  # reality differs from projection: the chosen grasp fails once
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and result.projection is not None and result.chosen_parameters
    where = {(o.failure_type, o.action, o.phase) for o in _origins(result)}
    assert ("gripper-closed-completely", "gripping", "fetching") in where


def test_action_is_the_nearest_action_description_and_phase_the_transport_s_child() -> None:
    tree = TaskTree("t", lambda: 0.0)
    top = tree.create("transporting", description=an_action(type="transporting"))
    fetch = tree.create("fetching", top, an_action(type="fetching"))
    plain = tree.create("waiting", fetch)  # a task without a description
    other = tree.create("recovering", top)
    assert failure_action(plain) == "fetching" and failure_phase(plain, "transporting") == "fetching"
    assert failure_action(other) == "transporting" and failure_phase(other, "transporting") == "recovering"
    assert failure_phase(top, "transporting") == ""
    tree.fail(plain, RuntimeError("x"))
    tree.fail(fetch, RuntimeError("x"))
    tree.fail(top, RuntimeError("x"))
    assert failure_origins(tree, "transporting") == [
        FailureOrigin("RuntimeError", "fetching", "fetching", "transporting/fetching/waiting")
    ]
