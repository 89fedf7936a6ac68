"""The result of transporting one object: the one row type of the executive, the demo and the benchmark.

The executive makes an :class:`ObjectRow` per transported object (:func:`object_row`), sends it
as a ``foresight_interfaces/ObjectResult`` (:mod:`foresight_ros.conversions`), and the demo and
the benchmark read it back from that message; no ROS here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from foresight.failure_origins import failure_origins
from foresight.plans.transporting import TransportResult

__all__ = ["ORIGIN_FIELDS", "STORED_FIELDS", "WALL_CLOCK_FIELDS", "ObjectRow", "object_row"]


@dataclass(frozen=True)
class ObjectRow:
    """One object of one SetTable goal (a row of the paper's Table VI); times in seconds."""

    object_type: str
    success: bool
    failures: int
    """Failures in the real task tree while transporting this object."""
    failure_type: str = ""
    failure_types: tuple[str, ...] = ()
    failure_actions: tuple[str, ...] = ()
    """For each of ``failure_types``: the action it happened in (:mod:`foresight.failure_origins`); empty
    when unknown (a row from before they were recorded)."""
    failure_phases: tuple[str, ...] = ()
    """For each of ``failure_types``: the transport's phase (``searching``, ``fetching``, ``delivering``)."""
    arm: str = ""
    grasp: str = ""
    projection_successes: int = 0
    projection_runs: int = 0
    projection_time: float = 0.0
    inference_time: float = 0.0
    execution_time: float = 0.0
    """Simulated robot time spent on this object."""
    message: str = ""
    """The executive's message for this object (e.g. why it was not delivered)."""
    reprojections: int = 0
    """Re-projections after a chosen parameterization failed in reality."""
    parameters: Mapping[str, Any] = field(default_factory=dict, compare=False)
    """The parameters the real execution used (domain values: poses, designators, names)."""

    def to_json(self) -> dict[str, Any]:
        """The row as the benchmark stores it and the demo writes it (:data:`STORED_FIELDS`)."""
        return {name: list(v) if isinstance(v := getattr(self, name), tuple) else v for name in STORED_FIELDS}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ObjectRow:
        """The inverse of :meth:`to_json` (missing fields take their defaults)."""
        known = {f.name for f in fields(cls)} - {"parameters"}
        values = {k: v for k, v in data.items() if k in known}
        return cls(**{**values, **{name: tuple(data.get(name, ())) for name in _TUPLE_FIELDS}})


STORED_FIELDS: tuple[str, ...] = (
    "object_type",
    "success",
    "failures",
    "failure_type",
    "failure_types",
    "failure_actions",
    "failure_phases",
    "arm",
    "grasp",
    "projection_successes",
    "projection_runs",
    "projection_time",
    "inference_time",
    "execution_time",
    "message",
)
"""The fields of a row in a benchmark document's ``raw`` rows and the demo's ``results.json``."""

ORIGIN_FIELDS: tuple[str, ...] = ("failure_actions", "failure_phases")
"""The stored fields that say where each failure arose: read from the real tree after the fact, they describe
the failures that ``failure_types`` lists and decide nothing."""

_TUPLE_FIELDS = ("failure_types", *ORIGIN_FIELDS)

WALL_CLOCK_FIELDS: tuple[str, ...] = ("projection_time", "inference_time")
"""The stored fields that are wall-clock times: they depend on the machine and its load, not on what the
robot decided, so every comparison of rows for "behaviour unchanged" leaves them out."""


def object_row(
    object_type: str,
    result: TransportResult,
    *,
    failure_types: Sequence[str],
    execution_time: float,
    message: str,
) -> ObjectRow:
    """The row of a finished transport: ``failure_types`` are the real tree's leaf failures under it.

    Each failure's action and phase are read from ``result.tree`` at ``result.task_path``; when the given
    ``failure_types`` are not that tree's leaf failures there (counted some other way), the row leaves them
    empty rather than pair them wrongly.
    """
    parameters = dict(result.parameters or result.chosen_parameters)
    runs = result.runs
    origins = failure_origins(result.tree, result.task_path)
    if [o.failure_type for o in origins] != list(failure_types):
        origins = []
    return ObjectRow(
        object_type=object_type,
        success=result.success,
        failures=len(failure_types),
        failure_type="" if result.failure is None else result.failure.name,
        failure_types=tuple(failure_types),
        failure_actions=tuple(o.action for o in origins),
        failure_phases=tuple(o.phase for o in origins),
        arm=str(parameters.get("arm") or ""),
        grasp=str(parameters.get("grasp") or ""),
        projection_successes=sum(1 for r in runs if r.outcome == "succeeded"),
        projection_runs=len(runs),
        projection_time=result.projection_time,
        inference_time=result.inference_time,
        execution_time=execution_time,
        message=message,
        reprojections=max((r.projection for r in runs), default=0),
        parameters=parameters,
    )
