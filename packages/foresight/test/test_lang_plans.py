import math
from collections.abc import Iterator
from dataclasses import replace

import pytest
from foresight.designators import an_action, an_object
from foresight.failures import ManipulationPoseInCollision, ObjectNowhereToBeFound, ObjectUnfetchable
from foresight.geometry import Pose
from foresight.introspection import action_subtask, action_task_previous_sibling
from foresight.language import TaskCanceled, perform, use_context
from foresight.plans.motions import BACK_OFF
from foresight.plans.transporting import transport
from foresight.task_tree import TaskStatus
from foresight.testing import FakeKnowledge, FakeProcessModules, make_fake_context


def test_fetching_relocates_ten_times_then_object_unfetchable(cup) -> None:
    ctx, pm = make_fake_context(seed=1, arm_reach=0.05)  # nothing is ever reachable
    with pytest.raises(ObjectUnfetchable):
        perform(an_action(type="fetching", object=cup(pm)), ctx)
    assert pm.count("navigate") == 11  # first base + 10 relocations
    fetch = ctx.tree.get("fetching")
    assert fetch.status == "failed" and fetch.failure_type == "object-unfetchable"
    assert fetch.parameters["relocations"] == 10
    picks = [t for t, _ in action_subtask(ctx.tree, "fetching", "picking-up")]
    assert len(picks) == 11 * 8  # every arm × grasp at every base
    assert all(t.failure_type == "manipulation-pose-unreachable" for t in picks)


def test_gripper_failure_regrasps_once_with_the_same_grounding(cup) -> None:
    ctx, pm = make_fake_context(seed=2)
    pm.fail_grips = 1
    perform(an_action(type="fetching", object=cup(pm), grasp="front"), ctx)
    picks = [a for _, a in action_subtask(ctx.tree, "fetching", "picking-up")]
    grips = [t for t, _ in action_subtask(ctx.tree, "fetching", "gripping")]
    assert [t.status for t in grips][-2:] == ["failed", "succeeded"]
    assert picks[-1]["arm"] == picks[-2]["arm"] and picks[-1]["grasp"] == picks[-2]["grasp"] == "front"
    assert ctx.belief.state.held == {picks[-1]["arm"]: "cup-1"}


def test_second_gripper_failure_takes_the_next_grounding(cup) -> None:
    ctx, pm = make_fake_context(seed=2)
    pm.fail_grips = 2
    perform(an_action(type="fetching", object=cup(pm), arm="left", grasp="front"), ctx)
    tree = ctx.tree
    gripped = [(t.parent, t.status) for t, _ in action_subtask(tree, "fetching", "gripping")]
    assert [s for _, s in gripped][-3:] == ["failed", "failed", "succeeded"]

    def base_before(pick):
        (nav,) = action_task_previous_sibling(tree, "fetching", pick, "navigating")
        return nav.action["location"]

    first, second, success = (base_before(p) for p, _ in gripped[-3:])
    assert first == second  # regrasp from the same base (re-perceived)
    assert success != second  # then the next grounding: relocation


class ManySearchPoints(FakeKnowledge):
    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        for i in range(50):
            yield Pose((1.7, -0.8 + 0.03 * i, 0.9))


def test_searching_retries_nine_times_then_nowhere_to_be_found() -> None:
    ctx, pm = make_fake_context(seed=1)
    ctx.deps = replace(ctx.deps, knowledge=ManySearchPoints())
    result = transport(ctx, "plate", search_location="counter", target_location="table")
    assert isinstance(result.failure, ObjectNowhereToBeFound)
    assert pm.count("detect") == 10
    looks = [a["target"] for _, a in action_subtask(ctx.tree, "transporting/searching", "looking")]
    assert len(set(p.position for p in looks)) == 10  # each retry looks somewhere else


class UnreachablePlacing(FakeKnowledge):
    def target_locations(self, object_type: str, location: str, rng) -> Iterator[Pose]:
        for i in range(10):  # along the table's edge, where base poses are plentiful
            yield Pose((-1.3, -0.5 + 0.1 * i, 0.8))

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        return [p.translated(dz=1.0) for p in super().putting_trajectory(object_type, arm, grasp, target_pose)]


def test_delivering_relocates_five_times_per_target_and_tries_two_more_targets() -> None:
    ctx, _ = make_fake_context(seed=1)
    ctx.deps = replace(ctx.deps, knowledge=UnreachablePlacing())
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.failure is not None and result.failure.name == "object-undeliverable"
    placings = [a for _, a in action_subtask(ctx.tree, "transporting/delivering", "placing")]
    assert len(placings) == 3 * 6
    assert len({p["target"] for p in placings}) == 3
    deliver = ctx.tree.get("transporting/delivering")
    assert deliver.parameters["target-retries"] == 2


def test_cancel_evaporates_running_tasks() -> None:
    ctx, pm = make_fake_context(seed=1)
    ctx.cancel = lambda: pm.count("navigate") >= 2
    with pytest.raises(TaskCanceled):
        transport(ctx, "cup", search_location="counter", target_location="table")
    assert ctx.tree.get("transporting").status == TaskStatus.EVAPORATED
    assert ctx.tree.get("transporting/fetching").status == TaskStatus.EVAPORATED
    assert pm.count("navigate") == 2 and pm.count("move_arm") == 0


def test_transport_succeeds_and_object_ends_at_target() -> None:
    ctx, pm = make_fake_context(seed=4)
    result = transport(ctx, "bowl", search_location="counter", target_location="table")
    assert result.success and result.failure is None
    target = result.parameters["obj-target-location"]
    _, true_pose = pm.world.objects["bowl-1"]
    assert true_pose.distance_to(target) < 1e-6
    assert ctx.belief.state.objects["bowl-1"].pose == target and ctx.belief.state.held == {}
    assert result.parameters["grasp"] == "top"


class UnreachableRetract(FakeKnowledge):
    def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put) -> list[Pose]:
        return [put[-1].translated(dz=2.0)]


def test_retract_failure_after_release_does_not_fail_placing() -> None:
    ctx, _ = make_fake_context(seed=4)
    ctx.deps = replace(ctx.deps, knowledge=UnreachableRetract())
    result = transport(ctx, "bowl", search_location="counter", target_location="table")
    assert result.success
    retract = ctx.tree.get("transporting/delivering/placing/retracting")
    assert retract.failure_type == "manipulation-pose-unreachable"
    assert ctx.tree.get("transporting/delivering/placing").status == "succeeded"


def test_a_delivery_that_fails_for_good_puts_the_object_back_and_the_next_goal_delivers_it() -> None:
    """Nothing lost (issue 16): an unreachable target leaves the cup where it was, not in the hand."""
    ctx, pm = make_fake_context(seed=4)
    start = pm.world.objects["cup-1"][1]
    failed = transport(ctx, "cup", search_location="counter", target_pose=Pose.from_xy_yaw(0.0, 0.0, 0.0, z=5.0))
    assert not failed.success and failed.failure is not None and failed.failure.name == "object-undeliverable"
    assert ctx.tree.get(f"{failed.task_path}/putting-back").status == "succeeded"
    assert ctx.belief.state.held == {} and pm.world.held == {}
    assert math.dist(pm.world.objects["cup-1"][1].position[:2], start.position[:2]) < 0.05
    believed = ctx.belief.state.objects["cup-1"].pose
    assert math.dist(believed.position[:2], start.position[:2]) < 0.05
    again = transport(ctx, "cup", search_location="counter", target_location="table")
    assert again.success


def test_an_object_already_in_the_hand_is_delivered_without_searching() -> None:
    ctx, pm = make_fake_context(seed=4)
    with use_context(ctx):
        found = perform(an_action(type="searching", object=an_object(type="cup"), location="counter"))
        perform(an_action(type="fetching", object=found))
    assert set(ctx.belief.state.held.values()) == {"cup-1"}
    result = transport(ctx, "cup", target_location="table")
    assert result.success, result.failure
    node = ctx.tree.get(result.task_path)
    assert [c.name for c in node.children] == ["delivering"]
    assert ctx.belief.state.held == {} and "cup-1" not in {n for n, _ in pm.world.held.values()}


def test_a_failed_grip_opens_the_hand_and_retreats_along_the_approach(cup) -> None:
    ctx, pm = make_fake_context(seed=2)
    pm.fail_grips = 1
    perform(an_action(type="fetching", object=cup(pm), grasp="front"), ctx)
    (grip,) = [t for t, _ in action_subtask(ctx.tree, "fetching", "gripping") if t.status == "failed"]
    pick = grip.parent
    (grounded,) = [a for t, a in action_subtask(ctx.tree, "fetching", "picking-up") if t is pick]
    assert pick.status == "failed"
    kinds = [a.type for _, a in action_subtask(ctx.tree, pick.path)]
    assert kinds[-3:] == ["gripping", "setting-gripper", "retreating"]
    (reach,) = [a for _, a in action_subtask(ctx.tree, pick.path, "reaching")]
    (retreat,) = [a for _, a in action_subtask(ctx.tree, pick.path, "retreating")]
    assert tuple(retreat["trajectory"]) == tuple(reversed(reach["trajectory"]))
    opened = [c for c in pm.calls if c[0] == "set_gripper"]
    assert opened[1] == ("set_gripper", (grounded["arm"], grounded["gripper-opening"]))


class TuckingCollidesUntilBackedOff(FakeProcessModules):
    """An arm cannot tuck until the base drove away from where it stands (a held object at the furniture)."""

    def __init__(self, world, **kwargs) -> None:
        super().__init__(world, **kwargs)
        self.blocked_at: Pose | None = None

    def park_arm(self, arm: str) -> None:
        if arm == "left" and self.blocked_at is not None and self.world.robot_pose == self.blocked_at:
            raise ManipulationPoseInCollision("left arm parking collides: milk-1/counter")
        super().park_arm(arm)


def test_an_arm_that_cannot_tuck_backs_the_base_off_and_tucks() -> None:
    ctx, _ = make_fake_context(seed=1)
    pm = TuckingCollidesUntilBackedOff(ctx.deps.process_modules.world)
    ctx = replace(ctx, deps=replace(ctx.deps, process_modules=pm))
    start = pm.world.robot_pose
    pm.blocked_at = start
    goal = Pose.from_xy_yaw(0.0, 0.5, 0.0)
    perform(an_action(type="navigating", location=goal), ctx)
    drives = [pose for name, pose in pm.calls if name == "navigate"]
    assert drives[0] == start.compose(Pose((-BACK_OFF, 0.0, 0.0))) and drives[-1] == goal
    assert [c for c in pm.calls if c[0] == "park_arm"][-2:] == [("park_arm", "left"), ("park_arm", "right")]


class TuckingAlwaysCollides(FakeProcessModules):
    def park_arm(self, arm: str) -> None:
        raise ManipulationPoseInCollision(f"{arm} arm parking collides: milk-1/counter")


def test_an_arm_that_cannot_tuck_anywhere_backs_off_once_and_names_the_collision() -> None:
    ctx, _ = make_fake_context(seed=1)
    pm = TuckingAlwaysCollides(ctx.deps.process_modules.world)
    ctx = replace(ctx, deps=replace(ctx.deps, process_modules=pm))
    with pytest.raises(ManipulationPoseInCollision, match="milk-1/counter"):
        perform(an_action(type="navigating", location=Pose.from_xy_yaw(0.0, 0.5, 0.0)), ctx)
    assert pm.count("navigate") == 1  # the one back-off, never the goal
