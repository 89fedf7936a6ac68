"""One result row type: an object's transport outcome as ObjectRow, its messages and its JSON."""

from __future__ import annotations

import json

from foresight.plans.transporting import transport
from foresight.task_tree import leaf_failures
from foresight.testing import FakeProjection, make_fake_context
from foresight_ros.conversions import (
    object_row_from_msg,
    object_row_to_msg,
    set_table_result_to_msg,
    transport_result_to_msg,
)
from foresight_ros.results import STORED_FIELDS, ObjectRow, object_row


def _row(seed: int = 3) -> ObjectRow:
    ctx, _ = make_fake_context(seed=seed, projection=FakeProjection(workers=2), runs=4, perception_noise=0.005)
    result = transport(ctx, "milk", search_location="counter", target_location="table")
    failures = leaf_failures(ctx.tree, result.task_path)
    row = object_row("milk", result, failure_types=failures, execution_time=12.5, message="delivered")
    assert row.success == result.success and row.failures == len(failures) == len(row.failure_types)
    assert row.projection_runs == len(result.runs) > 0
    assert row.projection_successes == sum(r.outcome == "succeeded" for r in result.runs)
    assert row.arm == result.parameters["arm"] and row.grasp == result.parameters["grasp"]
    return row


def test_a_row_survives_its_message_and_its_json() -> None:
    row = _row()
    msg = object_row_to_msg(row)
    again = object_row_from_msg(msg)
    assert again == row
    # parameters travel as plain data (a pose as its data), the names as they are
    assert again.parameters["arm"] == row.arm and isinstance(again.parameters["fetch-robot-location"], dict)
    data = json.loads(json.dumps(row.to_json()))
    assert list(data) == list(STORED_FIELDS)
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
