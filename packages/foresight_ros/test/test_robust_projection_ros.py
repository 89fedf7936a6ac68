"""Robust projection at the ROS seams: messages, worker requests, goal fields, the recording CLI."""

from __future__ import annotations

import importlib.util
import json
import math
from dataclasses import replace
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.belief_sampling import diagonal_covariance
from foresight.designators import an_object
from foresight.geometry import Pose
from foresight.plans.transporting import transport
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight.testing import FakeProjection, make_fake_context
from foresight_interfaces.action import Transport
from foresight_ros.channels import PROJECTION_TASK_TREE_TOPIC, TASK_TREE_TOPIC
from foresight_ros.cli.task_tree import main
from foresight_ros.conversions import belief_from_msg, belief_to_msg, job_from_request, job_to_request
from foresight_ros.goals import InvalidGoal, validate_transport
from foresight_ros.recording import projection_rows, read_recording
from foresight_ros.request_checks import InvalidRequest, checked_belief


def _sibling(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        f"foresight_ros_robust_{name}", Path(__file__).with_name(f"{name}.py")
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


BOX = ObjectBelief(
    "milk-1",
    "milk",
    Pose.from_xy_yaw(1.5, 0.2, 0.3, z=0.95),
    diagonal_covariance(x=0.02, y=0.02, z=0.002, yaw=0.03),
    ((math.pi, 0.05),),
)


def test_belief_uncertainty_survives_the_message() -> None:
    belief = BeliefState(
        robot_pose=Pose.from_xy_yaw(0.1, 0.2, 0.3),
        objects={"milk-1": BOX, "cup-1": ObjectBelief("cup-1", "cup", Pose((1.4, 0.0, 0.9)))},
        robot_covariance=diagonal_covariance(x=0.01, y=0.01, yaw=0.0087),
    )
    back = belief_from_msg(belief_to_msg(belief))
    assert back.objects["milk-1"].covariance == pytest.approx(BOX.covariance)
    assert back.objects["milk-1"].flips == BOX.flips
    assert back.objects["cup-1"].covariance == () and back.objects["cup-1"].flips == ()  # zeros: none
    assert back.robot_covariance == pytest.approx(belief.robot_covariance)


def test_a_sampled_job_with_bindings_round_trips_through_the_request() -> None:
    bindings = {"arm": "left", "grasp": "front", "fetch-robot-location": Pose.from_xy_yaw(0.6, 0.2, 0.0)}
    job = ProjectionJob(
        run_index=7,
        tree_id="projection/0-0/7",
        seed=42,
        belief=BeliefState(objects={"milk-1": BOX}),
        segment=Segment("fetch-and-deliver", {"object": an_object(type="milk").to_data()}),
        root_name="transporting",
        sample_seed=12345,
        bindings=bindings,
    )
    back = job_from_request(job_to_request(job))
    assert back.sample_seed == 12345 and back.bindings == bindings
    assert back.run_belief() == job.run_belief() != job.belief  # the worker draws the same world
    nominal = job_from_request(job_to_request(replace(job, sample_seed=None, bindings=None)))
    assert nominal.sample_seed is None and nominal.bindings is None and nominal.run_belief() == nominal.belief


@pytest.mark.parametrize(
    "obj",
    [
        replace(BOX, covariance=(math.nan,) * 36),
        replace(BOX, covariance=diagonal_covariance(x=2.0)),
        replace(BOX, covariance=tuple(-v for v in BOX.covariance)),
        replace(BOX, flips=((math.pi, 0.7), (math.pi / 2, 0.6))),
        replace(BOX, flips=((math.inf, 0.1),)),
    ],
)
def test_workers_refuse_nonsense_uncertainty(obj: ObjectBelief) -> None:
    with pytest.raises(InvalidRequest):
        checked_belief(BeliefState(objects={obj.name: obj}))
    checked_belief(BeliefState(objects={BOX.name: BOX}))


def _goal(**fields: Any) -> Any:
    goal = Transport.Goal(object_type="milk", target_location="table")
    for key, value in fields.items():
        setattr(goal, key, value)
    return goal


def test_goal_fields_select_the_projection_mode() -> None:
    def check(goal: Any) -> Any:
        return validate_transport(goal, ["milk"], ["table", "counter"], lambda t: ["front"])

    default = check(_goal())
    assert (default.projection_rule, default.belief_samples, default.reprojections) == (None, None, None)
    robust = check(_goal(projection_rule="robust", belief_samples=4, reprojections=2))
    assert (robust.projection_rule, robust.belief_samples, robust.reprojections) == ("robust", 4, 2)
    for bad in ({"projection_rule": "luck"}, {"belief_samples": 0}, {"belief_samples": 99}, {"reprojections": -2}):
        with pytest.raises(InvalidGoal):
            check(_goal(**bad))


def test_task_tree_projections_shows_candidates_samples_and_reprojections(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _write = _sibling("test_recording")._write  # the sibling's MCAP writer for in-process events
    events: list[tuple[str, dict[str, Any]]] = []
    projection = FakeProjection(
        workers=2, on_tree=lambda t: t.add_listener(lambda e: events.append((PROJECTION_TASK_TREE_TOPIC, e)))
    )
    ctx, pm = make_fake_context(seed=11, projection=projection, runs=3, perception_noise=0.005)
    ctx.projection = replace(
        ctx.projection, rule="robust", belief_samples=3, reprojections=2, tree_prefix="projection/1-1"
    )
    ctx.tree.tree_id = "real/1"
    pm.fail_grips = 2  # the chosen grasp closes on nothing twice: a re-projection follows
    ctx.tree.add_listener(lambda e: events.append((TASK_TREE_TOPIC, e)))
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and len(result.reprojections) == 1
    path = tmp_path / "robust.mcap"
    _write(path, events)
    rows = projection_rows(read_recording(path))
    assert {r.projecting_path for r in rows} == {"transporting/projecting", "transporting/fetching/projecting"}
    assert {r.projection for r in rows} == {0, 1}
    assert any(r.candidate >= 0 and r.sample >= 1 for r in rows)
    assert sum(r.chosen for r in rows) == 2  # one choice per projection
    assert main(["task_tree", "projections", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.count("candidates (rule robust, 3 belief samples each") == 2
    assert "chosen" in out and "candidate, belief sample" in out
    assert main(["task_tree", "projections", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {d["projection"] for d in data} == {0, 1}
