"""Projection jobs and run trees survive their ROS messages exactly."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.designators import an_action, an_object
from foresight.geometry import Pose
from foresight.plans.transporting import transport
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight.testing import FakeProjection, make_fake_context
from foresight_interfaces.srv import Project
from foresight_ros.conversions import job_from_request, job_to_request, tree_from_snapshot, tree_to_snapshot


def _job() -> ProjectionJob:
    milk = an_object(type="milk", name="milk-1", location=Pose.from_xy_yaw(0.25, 3.6, -1.57, z=0.95))
    action = an_action(type="transporting", object=an_object(type="milk"), target="table")
    belief = BeliefState(
        robot_pose=Pose.from_xy_yaw(1.0, 2.8, 1.57),
        joint_positions={"torso_lift_joint": 0.3, "head_pan_joint": 0.1},
        objects={"milk-1": ObjectBelief("milk-1", "milk", Pose.from_xy_yaw(0.25, 3.6, -1.57, z=0.95))},
    )
    segment = Segment("fetch-and-deliver", {"object": milk.to_data(), "action": action.to_data()})
    return ProjectionJob(3, "projection/1-0/3", 12345, belief, segment, "transporting", action)


def test_a_job_crosses_its_request_unchanged() -> None:
    job = _job()
    back = job_from_request(job_to_request(job))
    assert back.run_index == 3 and back.tree_id == job.tree_id and back.seed == 12345
    assert back.segment == job.segment
    assert back.root_name == "transporting" and back.root_description == job.root_description
    assert back.belief.objects["milk-1"].pose.distance_to(job.belief.objects["milk-1"].pose) < 1e-12
    assert back.belief.joint_positions == job.belief.joint_positions
    assert back.reach_margin is None  # the worker's own
    assert job_from_request(job_to_request(replace(job, reach_margin=0.0))).reach_margin == 0.0


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("arguments_json", "{not json", "malformed"),
        ("arguments_json", "[1, 2]", "JSON object"),
        ("segment", "", "needs a segment"),
        ("root_name", "", "root_name"),
        ("root_description_json", '{"kind": "action"}', "malformed"),
        ("reach_margin", math.nan, "reach_margin"),
        ("reach_margin", 5.0, "reach_margin"),
    ],
)
def test_malformed_requests_are_refused_with_a_reason(field: str, value: object, reason: str) -> None:
    request: Project.Request = job_to_request(_job())
    setattr(request, field, value)
    with pytest.raises(ValueError, match=reason):
        job_from_request(request)


def test_a_projected_tree_crosses_its_snapshot_unchanged() -> None:
    ctx, _ = make_fake_context(seed=4, projection=FakeProjection(), runs=2, perception_noise=0.005)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    for tree in [result.tree, *(r.tree for r in result.runs)]:
        snapshot = tree_to_snapshot(tree)
        assert len(snapshot.tasks) == len(tree)
        assert tree_from_snapshot(snapshot) == tree
