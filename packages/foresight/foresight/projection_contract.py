"""The projection contract: contexts, jobs, run records and outcomes of ``with_projected_task_tree``.

Two kinds of projection context: a :class:`ProjectionContext` lends process modules and the
body runs in this process; a :class:`RemoteProjectionContext` sends a :class:`ProjectionJob`
(the body as a named :class:`~foresight.segments.Segment`, optionally a belief sample and hard
bindings) to a worker that runs it with :func:`run_projection_job` and returns the run's tree.
:mod:`foresight.projection` re-exports everything here.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from .belief import BeliefState
from .belief_sampling import sample_belief
from .candidates import BEST_RUN, Candidate
from .context import BeliefHolder, PlanContext
from .designators import Designator
from .failures import PlanFailure
from .geometry import Pose
from .knowledge import WorldKnowledge
from .language import run_task, use_context
from .plain import PlainData, to_plain
from .process_modules import ProcessModules
from .segments import Segment, segment_body
from .task_tree import TaskTree

__all__ = [
    "UNAVAILABLE",
    "CostFunction",
    "HardBindings",
    "ParameterExtractor",
    "ProjectionContext",
    "ProjectionJob",
    "ProjectionOutcome",
    "ProjectionRecord",
    "ProjectionUnavailable",
    "ProjectionWorld",
    "RemoteProjectionContext",
    "run_projection_job",
    "run_root",
]

CostFunction = Callable[[TaskTree, str, Pose], float | None]
"""``cost(run_tree, parent_path, start_pose)``: a run's cost, None if it cannot be rated."""

ParameterExtractor = Callable[[TaskTree, str], dict[str, Any] | None]
"""``extract(run_tree, parent_path)``: the parameters a run used, None if it did not succeed."""


@dataclass(frozen=True)
class ProjectionWorld:
    """What a projection run gets: process modules, and knowledge if the run needs its own."""

    process_modules: ProcessModules
    knowledge: WorldKnowledge | None = None


@runtime_checkable
class ProjectionContext(Protocol):
    """Supplies projection worlds; implemented by the projection engine and the ROS layer."""

    @property
    def workers(self) -> int:
        """How many runs may execute at the same time (≥ 1)."""
        ...

    def projection_run(
        self, run_index: int, belief: BeliefState
    ) -> AbstractContextManager[ProcessModules | ProjectionWorld]:
        """Reset a projection world to ``belief`` and give its process modules for one run."""
        ...


@dataclass(frozen=True)
class ProjectionJob:
    """One projection run as data, for a worker in another process."""

    run_index: int
    tree_id: str
    seed: int
    belief: BeliefState
    segment: Segment
    root_name: str
    root_description: Designator | None = None
    candidate_order: str = "sampled"
    """How the run's rules order arms and grasps (:data:`foresight.rules.CANDIDATE_ORDERS`): the real run's."""
    sample_seed: int | None = None
    """Draw the run's world from ``belief``'s uncertainty with this seed (None: the nominal belief)."""
    bindings: dict[str, Any] | None = None
    """Parameters the run must use (hard bindings of a candidate), None: the run chooses its own."""

    def run_belief(self) -> BeliefState:
        """The belief the run's world shows: ``belief``, or a sample of it when ``sample_seed`` is set."""
        return self.belief if self.sample_seed is None else sample_belief(self.belief, self.sample_seed)


class HardBindings(dict[str, Any]):
    """Bindings a body must use as they are (a candidate projected on a belief sample), not prefer."""


UNAVAILABLE = "unavailable"
"""Outcome of a projection run that no worker could make."""


class ProjectionUnavailable(RuntimeError):
    """Raised by a projection context that cannot make a run (no healthy worker).

    Not a plan failure and not fatal: the run is recorded as :data:`UNAVAILABLE`, and when no run
    could be made the real run proceeds without projection (online reasoning).
    """


@runtime_checkable
class RemoteProjectionContext(Protocol):
    """Runs projection jobs elsewhere (e.g. ``projection_world`` nodes) and returns their trees."""

    @property
    def workers(self) -> int:
        """How many runs may execute at the same time (≥ 1)."""
        ...

    def project(self, job: ProjectionJob) -> tuple[TaskTree, PlanFailure | None]:
        """Run ``job`` in a world reset to ``job.belief``: its finished tree and failure (None if it succeeded)."""
        ...


def run_projection_job(
    job: ProjectionJob,
    process_modules: ProcessModules,
    knowledge: WorldKnowledge,
    *,
    clock: Callable[[], float] = time.time,
    belief: BeliefState | None = None,
) -> tuple[TaskTree, PlanFailure | None]:
    """The worker's side of a remote run: ``job``'s segment against these process modules.

    The world behind ``process_modules`` must already be reset to ``job.run_belief()`` (pass it
    as ``belief`` to spare drawing it again). The tree keeps no event log (its nodes hold the
    final states). Raises ``KeyError``/``ValueError`` for an unknown segment or bad arguments.
    """
    body = segment_body(job.segment)
    tree = TaskTree(job.tree_id, clock, record_events=False)
    run_ctx = PlanContext(
        process_modules=process_modules,
        knowledge=knowledge,
        belief=BeliefHolder(belief if belief is not None else job.run_belief()),
        tree=tree,
        seed=job.seed,
        clock=clock,
        projection=None,
        is_projection=True,
        candidate_order=job.candidate_order,
    )
    bound = None if job.bindings is None else HardBindings(job.bindings)
    return tree, run_root(run_ctx, job.run_index, job.root_name, job.root_description, body, bound=bound)


def run_root(
    run_ctx: PlanContext,
    run_index: int,
    root_name: str,
    root_description: Designator | None,
    body: Callable[[Mapping[str, Any]], Any],
    *,
    bound: HardBindings | None = None,
) -> PlanFailure | None:
    """Run ``body({})`` (or ``body(bound)``) as the root task of ``run_ctx.tree``; its PlanFailure, if any."""
    with use_context(run_ctx):
        try:
            run_task(
                root_name, lambda: body({} if bound is None else bound), root_description, {"projection-run": run_index}
            )
        except PlanFailure as f:
            return f
    return None


@dataclass
class ProjectionRecord:
    """One projection run: outcome, failures, cost and parameters, and its task tree."""

    run_index: int
    outcome: str
    failure: str
    failures: list[str]
    cost: float | None
    parameters: dict[str, Any]
    tree: TaskTree
    duration: float
    note: str = ""
    """Why the run could not be made (outcome :data:`UNAVAILABLE`), else ""."""
    projection: int = 0
    """Which projection of the segment made the run: 0 the first, 1.. re-projections."""
    candidate: int = -1
    """The candidate the run projected on a belief sample; -1 for a nominal run (it proposes one)."""
    sample: int = -1
    """The belief sample (≥ 1, drawn) the run projected its candidate on; -1 for a nominal run."""

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (the tree by its id); the robust-projection fields only when they are set."""
        extra: dict[str, PlainData] = {}
        if self.projection:
            extra["projection"] = self.projection
        if self.candidate >= 0:
            extra.update({"candidate": self.candidate, "sample": self.sample})
        return {
            "run": self.run_index,
            "outcome": self.outcome,
            "failure": self.failure,
            "failures": list(self.failures),
            "cost": self.cost,
            "parameters": to_plain(self.parameters),
            "tree_id": self.tree.tree_id,
            "duration": self.duration,
            **({"note": self.note} if self.note else {}),
            **extra,
        }


@dataclass
class ProjectionOutcome:
    """The result of one ``with_projected_task_tree``."""

    parameters: list[str]
    records: list[ProjectionRecord] = field(default_factory=list)
    chosen_run: int | None = None
    chosen_parameters: dict[str, Any] = field(default_factory=dict)
    projection_time: float = 0.0
    inference_time: float = 0.0
    cost_function: str = ""
    unavailable: str = ""
    """Why no run could be made (no projection worker answered): the real run went without projection."""
    rule: str = BEST_RUN
    samples: int = 1
    """Belief samples per candidate (M; sample 0 is the nominal belief)."""
    number: int = 0
    """0 for the first projection of the segment, n for its n-th re-projection."""
    candidates: list[Candidate] = field(default_factory=list)
    """The candidates with their per-sample outcomes (empty when ``samples`` is 1)."""

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (as recorded on the ``projecting`` task); robust fields only when used."""
        extra: dict[str, PlainData] = {}
        if self.samples > 1 or self.rule != BEST_RUN:
            extra.update(
                {
                    "rule": self.rule,
                    "belief-samples": self.samples,
                    "candidates": [c.to_data() for c in self.candidates],
                }
            )
        if self.number:
            extra["reprojection"] = self.number
        return {
            "parameters": list(self.parameters),
            "runs": [r.to_data() for r in self.records],
            "chosen-run": None if self.chosen_run is None else self.records[self.chosen_run].run_index,
            "chosen-parameters": to_plain(self.chosen_parameters),
            "projection-time": self.projection_time,
            "inference-time": self.inference_time,
            "cost-function": self.cost_function,
            **({"unavailable": self.unavailable} if self.unavailable else {}),
            **extra,
        }
