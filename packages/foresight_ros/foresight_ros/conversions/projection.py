"""Projection jobs: a worker's ``Project`` request ↔ :class:`foresight.projection_contract.ProjectionJob`."""

from __future__ import annotations

import json
import math

from foresight.designators import Designator
from foresight.plain import from_plain, to_plain
from foresight.projection_contract import ProjectionJob
from foresight.rules import CANDIDATE_ORDERS
from foresight.segments import Segment
from foresight_interfaces.srv import Project

from .belief import belief_from_msg, belief_to_msg

MAX_REACH_MARGIN = 0.2
"""Metres: the largest reach margin a request may ask for (the projection_world parameter's range)."""

__all__ = [
    "MAX_REACH_MARGIN",
    "job_from_request",
    "job_to_request",
]


def job_to_request(job: ProjectionJob) -> Project.Request:
    """A projection job → the request of a worker's ``project`` service."""
    return Project.Request(
        run=job.run_index,
        tree_id=job.tree_id,
        seed=job.seed,
        belief=belief_to_msg(job.belief),
        segment=job.segment.name,
        arguments_json=json.dumps(dict(job.segment.arguments)),
        root_name=job.root_name,
        root_description_json="" if job.root_description is None else json.dumps(job.root_description.to_data()),
        candidate_order=job.candidate_order,
        sample_belief=job.sample_seed is not None,
        sample_seed=0 if job.sample_seed is None else job.sample_seed,
        bindings_json="" if job.bindings is None else json.dumps(to_plain(job.bindings)),
        reach_margin=-1.0 if job.reach_margin is None else job.reach_margin,
    )


def job_from_request(request: Project.Request) -> ProjectionJob:
    """The request of a worker's ``project`` service → the job; ValueError when it is malformed."""
    try:
        arguments = json.loads(request.arguments_json or "{}")
        description = json.loads(request.root_description_json) if request.root_description_json else None
        root = None if description is None else Designator.from_data(description)
        belief = belief_from_msg(request.belief)
        bindings = (
            from_plain(json.loads(request.bindings_json), Designator.from_data) if request.bindings_json else None
        )
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise ValueError(f"malformed projection request: {error}") from None
    if not isinstance(arguments, dict):
        raise ValueError("arguments_json must be a JSON object")
    if bindings is not None and not isinstance(bindings, dict):
        raise ValueError("bindings_json must be a JSON object")
    if not request.segment or not request.root_name:
        raise ValueError("a projection request needs a segment and a root_name")
    margin = float(request.reach_margin)
    if math.isnan(margin) or margin > MAX_REACH_MARGIN:
        raise ValueError(f"reach_margin must be negative (the worker's own) or 0..{MAX_REACH_MARGIN} m, not {margin}")
    order = request.candidate_order or "sampled"
    if order not in CANDIDATE_ORDERS:
        raise ValueError(f"candidate_order must be one of {', '.join(CANDIDATE_ORDERS)}, not {order!r}")
    return ProjectionJob(
        run_index=int(request.run),
        tree_id=request.tree_id,
        seed=int(request.seed),
        belief=belief,
        segment=Segment(request.segment, arguments),
        root_name=request.root_name,
        root_description=root,
        candidate_order=order,
        sample_seed=int(request.sample_seed) if request.sample_belief else None,
        bindings=bindings,
        reach_margin=None if margin < 0 else margin,
    )
