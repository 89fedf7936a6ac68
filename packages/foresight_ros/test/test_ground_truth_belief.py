"""GroundTruthBelief: the perfect-model belief from a running pr2_motion; no client of the truth until used."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.designators import a_location, an_action, an_object
from foresight.geometry import Pose
from foresight.introspection import fetch_and_deliver_parameters
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight_interfaces.srv import GroundTruth, Navigate, Project
from foresight_ros.conversions import (
    belief_from_msg,
    belief_to_msg,
    furniture_from_msgs,
    pose_from_msg,
    pose_to_stamped,
    tree_from_snapshot,
)
from foresight_ros.conversions.projection import job_from_request, job_to_request
from foresight_ros.ground_truth_belief import GroundTruthBelief
from foresight_ros.launcher import NodeSet
from foresight_ros.process_module_client import BackendUnavailable
from foresight_world.reality import build_world, reality_model
from foresight_world.scenario import load_scenario
from foresight_world.worker import ProjectionWorker
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from spun import SpunContext
from system import wait_until

SEED = 3
PICK_BASE = Pose.from_xy_yaw(1.05, 2.99, math.pi / 2)  # faces the breakfast counter
TRUTH = "/reality/get_ground_truth"


def _truth_clients(node: Node) -> list[str]:
    return [n for n, _ in node.get_client_names_and_types_by_node(node.get_name(), node.get_namespace()) if n == TRUTH]


def test_furniture_goes_both_ways_through_the_belief_message() -> None:
    furniture = {"counter": Pose.from_xy_yaw(0.91, 3.69, 0.01, 0.45), "table": Pose.from_xy_yaw(0.39, 1.61, 0.0, 0.37)}
    milk = ObjectBelief("milk-1", "milk", Pose.from_xy_yaw(1.0, 3.5, 0.3, 0.98))
    belief = BeliefState(robot_pose=Pose.from_xy_yaw(1.0, 2.9, 1.5), objects={"milk-1": milk}, furniture=furniture)
    msg = belief_to_msg(belief)
    assert [(m.name, m.type) for m in msg.furniture] == [("counter", "furniture"), ("table", "furniture")]
    assert belief_from_msg(msg) == belief
    plain = BeliefState(robot_pose=belief.robot_pose, objects=belief.objects)
    assert list(belief_to_msg(plain).furniture) == [] and belief_from_msg(belief_to_msg(plain)) == plain


def test_a_projection_request_carries_the_furniture_to_the_worker() -> None:

    furniture = {"table": Pose.from_xy_yaw(0.39, 1.61, 0.004, 0.37)}
    belief = BeliefState(robot_pose=Pose.from_xy_yaw(1.0, 2.9, 1.5), furniture=furniture)
    action = an_action(type="transporting")
    job = ProjectionJob(0, "projection/test/0", 3, belief, Segment("fetch-and-deliver", {}), "transporting", action)
    assert job_from_request(job_to_request(job)).belief.furniture == furniture


def test_no_answer_in_time_is_backend_unavailable() -> None:
    with SpunContext("ground_truth_nobody", namespace="/nobody") as spun:  # no stand-in in this namespace
        truth = GroundTruthBelief(spun.node, timeout=0.5, callback_group=MutuallyExclusiveCallbackGroup())
        assert not truth.available()
        with pytest.raises(BackendUnavailable, match="perfect-model bound needs the reality stand-in's ground truth"):
            truth(BeliefState())
        truth.destroy()


@pytest.mark.system
def test_the_perfect_model_belief_is_the_stand_ins_truth(nodes: NodeSet, spun: SpunContext) -> None:
    nodes.start("pr2_motion", ros_args=["-p", f"seed:={SEED}", "-p", "reality:=mismatch"])
    node = spun.add_node("ground_truth_test")
    truth = GroundTruthBelief(node, timeout=30.0, callback_group=MutuallyExclusiveCallbackGroup())
    assert truth.available(timeout=30.0)
    spun.call(Navigate, "/pr2/navigate", Navigate.Request(goal=pose_to_stamped(PICK_BASE)))
    direct = spun.call(GroundTruth, TRUTH, GroundTruth.Request())  # the stand-in's own answer, read alike
    believed = BeliefState(robot_pose=pose_from_msg(direct.estimated_robot_pose), robot_covariance=(0.1,) * 36)

    perfect = truth(believed)
    again = truth(believed)

    real = belief_from_msg(direct.truth)
    assert perfect.robot_pose == real.robot_pose != believed.robot_pose  # the true base, not the estimate
    assert perfect.robot_pose.distance_to(believed.robot_pose) > 1e-4
    assert perfect.joint_positions == real.joint_positions
    assert perfect.objects == real.objects and set(perfect.objects) == {
        o.name for o in load_scenario("breakfast").objects
    }
    assert all(not o.covariance and not o.flips for o in perfect.objects.values())
    assert perfect.robot_covariance == () and perfect.held == real.held
    # The true furniture: as the stand-in's world of this seed has it, and off the map.
    expected = build_world("breakfast", SEED, reality_model("mismatch"))
    try:
        true_furniture = expected.furniture_poses()
    finally:
        expected.close()
    assert perfect.furniture == furniture_from_msgs(direct.furniture)
    assert set(perfect.furniture) == set(true_furniture)
    for name, pose in perfect.furniture.items():
        assert pose.distance_to(true_furniture[name]) < 1e-9, name
    on_map = {f.name: f.position for f in load_scenario("breakfast").furniture}
    assert sum(math.dist(pose.position, on_map[n]) > 1e-4 for n, pose in perfect.furniture.items()) >= len(on_map) - 1
    # A read without effect: the robot's clock did not move.
    after = spun.call(GroundTruth, TRUTH, GroundTruth.Request())
    assert (after.truth.stamp.sec, after.truth.stamp.nanosec) == (direct.truth.stamp.sec, direct.truth.stamp.nanosec)
    assert again == perfect
    truth.destroy()


@pytest.mark.system
def test_a_node_that_never_asks_has_no_client_of_the_truth(nodes: NodeSet, spun: SpunContext) -> None:
    nodes.start("pr2_motion", ros_args=["-p", f"seed:={SEED}"])
    node = spun.add_node("ground_truth_graph_test")
    truth = GroundTruthBelief(node, timeout=30.0)
    assert wait_until(lambda: TRUTH in {n for n, _ in node.get_service_names_and_types()}, 30.0)
    assert _truth_clients(node) == []  # made, never used: nothing in the graph
    assert truth(BeliefState()).furniture
    assert wait_until(lambda: _truth_clients(node) == [TRUTH], 10.0)  # the check sees a client when there is one
    truth.destroy()
    assert wait_until(lambda: _truth_clients(node) == [], 10.0)


@pytest.mark.system
def test_a_projection_world_node_alternating_map_and_true_furniture_answers_as_fresh_workers(
    nodes: NodeSet, spun: SpunContext
) -> None:

    nodes.start("projection_world", ros_args=["-p", "worker:=wf", "-p", "projection_scene:=false"])
    spun.add_node("projection_furniture_test")
    truth_world = build_world("breakfast", 2, reality_model("mismatch"))
    try:
        truth, furniture = truth_world.ground_truth(), truth_world.furniture_poses()
    finally:
        truth_world.close()
    on_map = BeliefState(truth.robot_pose, truth.joint_positions, dict(truth.objects))
    perfect = replace(on_map, furniture=furniture)
    milk = an_object(type="milk", name="milk-1", location=truth.objects["milk-1"].pose)
    action = an_action(type="transporting", object=an_object(type="milk"), target=a_location(on="table"))
    segment = Segment("fetch-and-deliver", {"object": milk.to_data(), "action": action.to_data()})

    def job(belief: BeliefState) -> ProjectionJob:
        return ProjectionJob(0, "projection/test/4", 4, belief, segment, "transporting", action)

    def outcome(tree: TaskTree) -> tuple[object, ...]:
        statuses = [(n.path, str(n.status), n.failure_type) for n in tree]
        return statuses, fetch_and_deliver_parameters(tree, "transporting")

    def fresh(belief: BeliefState) -> tuple[object, ...]:
        worker = ProjectionWorker("breakfast")
        try:
            result = worker.project(job(belief))
        finally:
            worker.close()
        failure = "" if result.failure is None else result.failure.name
        return failure, *outcome(result.tree)

    expected = {"map": fresh(on_map), "true": fresh(perfect)}
    assert expected["map"] != expected["true"]
    for label in ("map", "true", "map", "true"):
        answer = spun.call(
            Project, "/projection/wf/project", job_to_request(job(on_map if label == "map" else perfect)), 60.0
        )
        assert not answer.error, answer.error
        assert (answer.failure_type, *outcome(tree_from_snapshot(answer.tree))) == expected[label], label
