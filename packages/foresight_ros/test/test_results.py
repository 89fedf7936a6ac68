"""One result row type: an object's transport outcome as ObjectRow, its messages and its JSON."""

from __future__ import annotations

import json
from dataclasses import replace

from foresight.failure_origins import failure_origins
from foresight.plans.transporting import transport
from foresight.task_tree import leaf_failures
from foresight.testing import FakeProjection, make_fake_context
from foresight_interfaces.msg import ObjectResult
from foresight_ros.conversions import (
    object_row_from_msg,
    object_row_to_msg,
    set_table_result_to_msg,
    transport_result_to_msg,
)
from foresight_ros.results import STORED_FIELDS, ObjectRow, object_row
from rclpy.serialization import deserialize_message, serialize_message


def _row(seed: int = 3, fail_grips: int = 1) -> ObjectRow:
    ctx, pm = make_fake_context(seed=seed, projection=FakeProjection(workers=2), runs=4, perception_noise=0.005)
    pm.fail_grips = fail_grips  # reality differs from the projection: a failure in the real tree
    result = transport(ctx, "milk", search_location="counter", target_location="table")
    failures = leaf_failures(ctx.tree, result.task_path)
    row = object_row("milk", result, failure_types=failures, execution_time=12.5, message="delivered")
    assert row.success == result.success and row.failures == len(failures) == len(row.failure_types)
    assert row.projection_runs == len(result.runs) > 0
    assert row.projection_successes == sum(r.outcome == "succeeded" for r in result.runs)
    assert row.arm == result.parameters["arm"] and row.grasp == result.parameters["grasp"]
    origins = failure_origins(ctx.tree, result.task_path)
    assert row.failure_actions == tuple(o.action for o in origins)
    assert row.failure_phases == tuple(o.phase for o in origins)
    return row


def test_each_failure_of_a_row_has_its_action_and_phase() -> None:
    row = _row()
    wire = deserialize_message(serialize_message(object_row_to_msg(row)), ObjectResult)  # as DDS carries it
    assert object_row_from_msg(wire) == row and tuple(wire.failure_phases) == row.failure_phases
    assert row.failures == len(row.failure_types) == len(row.failure_actions) == len(row.failure_phases) > 0
    assert ("gripper-closed-completely", "gripping", "fetching") in set(
        zip(row.failure_types, row.failure_actions, row.failure_phases, strict=True)
    )
    assert set(row.failure_phases) <= {"searching", "fetching", "delivering"}


def test_failure_types_counted_otherwise_leave_the_origins_empty_and_the_counts_as_given() -> None:
    ctx, pm = make_fake_context(seed=3, projection=FakeProjection(), runs=2)
    pm.fail_grips = 1
    result = transport(ctx, "milk", search_location="counter", target_location="table")
    given = ("navigation-pose-in-collision",)
    row = object_row("milk", result, failure_types=given, execution_time=1.0, message="")
    assert (row.failures, row.failure_types, row.failure_actions, row.failure_phases) == (1, given, (), ())


def test_a_row_stored_before_the_failure_origins_reads_with_none() -> None:
    row = _row()
    old = {k: v for k, v in row.to_json().items() if k not in ("failure_actions", "failure_phases")}
    again = ObjectRow.from_json(json.loads(json.dumps(old)))
    assert again == replace(row, failure_actions=(), failure_phases=())
    assert again.failures == row.failures and again.failure_types == row.failure_types


def test_a_row_survives_its_message_and_its_json() -> None:
    row = _row()
    msg = object_row_to_msg(row)
    again = object_row_from_msg(msg)
    assert again == row
    # parameters travel as plain data (a pose as its data), the names as they are
    assert again.parameters["arm"] == row.arm and isinstance(again.parameters["fetch-robot-location"], dict)
    assert again.failure_actions == row.failure_actions and again.failure_phases == row.failure_phases
    data = json.loads(json.dumps(row.to_json()))
    assert list(data) == list(STORED_FIELDS)
    assert data["failure_phases"] == list(row.failure_phases)
    assert ObjectRow.from_json(data) == row


def test_transport_and_set_table_results_are_made_from_rows() -> None:
    row = _row()
    result = transport_result_to_msg(row, tree_id="real/1", recording="r.mcap")
    assert (result.success, result.failures, list(result.failure_types)) == (
        True,
        row.failures,
        list(row.failure_types),
    )
    assert {kv.key for kv in result.parameters} == set(row.parameters)
    assert (result.execution_time, result.tree_id, result.recording) == (12.5, "real/1", "r.mcap")
    failed = ObjectRow("cup", False, 0, failure_type="invalid-goal", message="unknown object type")
    table = set_table_result_to_msg(
        [row, failed], success=False, message="not delivered: cup", wall_time=3.0, recording=""
    )
    assert [o.object_type for o in table.objects] == ["milk", "cup"]
    assert table.execution_time == 12.5 and table.objects[1].failure_type == "invalid-goal"
    assert object_row_from_msg(table.objects[1]) == failed
