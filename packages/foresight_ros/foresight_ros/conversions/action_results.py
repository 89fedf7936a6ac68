"""Results: parameters as KeyValues, :class:`~foresight_ros.results.ObjectRow` ↔ ObjectResult, Transport and
SetTable results."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from diagnostic_msgs.msg import KeyValue
from foresight.geometry import Pose
from foresight.plans.transporting import TransportResult
from foresight_interfaces.action import SetTable, Transport
from foresight_interfaces.msg import ObjectResult, ProjectionRun

from ..results import ObjectRow

__all__ = [
    "key_values",
    "object_row_from_msg",
    "object_row_to_msg",
    "projection_runs_to_msgs",
    "set_table_result_to_msg",
    "transport_result_to_msg",
]


def key_values(params: Mapping[str, Any] | Iterable[tuple[str, Any]]) -> list[KeyValue]:
    """Name/value pairs as diagnostic_msgs/KeyValue, values JSON-encoded (Pose as plain data)."""
    items = params.items() if isinstance(params, Mapping) else params
    out = []
    for name, value in items:
        plain = value.to_data() if isinstance(value, Pose) else value
        out.append(KeyValue(key=str(name), value=json.dumps(plain)))
    return out


def object_row_to_msg(row: ObjectRow) -> ObjectResult:
    """An object's result row → foresight_interfaces/ObjectResult."""
    return ObjectResult(
        object_type=row.object_type,
        success=row.success,
        failure_type=row.failure_type,
        message=row.message,
        parameters=key_values(row.parameters),
        failures=row.failures,
        failure_types=list(row.failure_types),
        failure_actions=list(row.failure_actions),
        failure_phases=list(row.failure_phases),
        arm=row.arm,
        grasp=row.grasp,
        projection_successes=row.projection_successes,
        projection_runs=row.projection_runs,
        reprojections=row.reprojections,
        projection_time=row.projection_time,
        inference_time=row.inference_time,
        execution_time=row.execution_time,
    )


def object_row_from_msg(msg: ObjectResult) -> ObjectRow:
    """foresight_interfaces/ObjectResult → the row (parameters as the plain data they were sent as)."""
    return ObjectRow(
        object_type=msg.object_type,
        success=bool(msg.success),
        failures=int(msg.failures),
        failure_type=msg.failure_type,
        failure_types=tuple(msg.failure_types),
        failure_actions=tuple(msg.failure_actions),
        failure_phases=tuple(msg.failure_phases),
        arm=msg.arm,
        grasp=msg.grasp,
        projection_successes=int(msg.projection_successes),
        projection_runs=int(msg.projection_runs),
        projection_time=float(msg.projection_time),
        inference_time=float(msg.inference_time),
        execution_time=float(msg.execution_time),
        message=str(msg.message),
        reprojections=int(msg.reprojections),
        parameters={kv.key: json.loads(kv.value) for kv in msg.parameters},
    )


def projection_runs_to_msgs(result: TransportResult) -> list[ProjectionRun]:
    """Every projection run of a transport (re-projections included) as ProjectionRun messages."""
    chosen = {p.records[p.chosen_run].run_index for p in result.projections if p.chosen_run is not None}
    return [
        ProjectionRun(
            run=record.run_index,
            worker=record.worker,
            tree_id=record.tree.tree_id,
            success=record.outcome == "succeeded",
            failures=list(record.failures),
            cost=math.nan if record.cost is None else float(record.cost),
            chosen=record.run_index in chosen,
            parameters=key_values(record.parameters),
            wall_time=record.duration,
            worker_time=record.worker_time,
            projection=record.projection,
            candidate=record.candidate,
            sample=record.sample,
            replay_failures=record.replay_failures,
        )
        for record in result.runs
    ]


def transport_result_to_msg(
    row: ObjectRow, projection: Sequence[ProjectionRun] = (), *, tree_id: str = "", recording: str = ""
) -> Transport.Result:
    """A transported object's row (and its projection runs) as the result of a Transport goal."""
    return Transport.Result(
        success=row.success,
        failure_type=row.failure_type,
        message=row.message,
        parameters=key_values(row.parameters),
        projection=list(projection),
        projection_time=row.projection_time,
        inference_time=row.inference_time,
        execution_time=row.execution_time,
        failures=row.failures,
        failure_types=list(row.failure_types),
        failure_actions=list(row.failure_actions),
        failure_phases=list(row.failure_phases),
        tree_id=tree_id,
        recording=recording,
    )


def set_table_result_to_msg(
    rows: Sequence[ObjectRow], *, success: bool, message: str, wall_time: float, recording: str
) -> SetTable.Result:
    """The rows of a SetTable goal as its result (robot time summed over the objects)."""
    return SetTable.Result(
        success=success,
        message=message,
        objects=[object_row_to_msg(r) for r in rows],
        execution_time=sum(r.execution_time for r in rows),
        wall_time=wall_time,
        recording=recording,
    )
