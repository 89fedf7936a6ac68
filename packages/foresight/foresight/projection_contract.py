"""The projection contract: a :class:`ProjectionBackend` runs one :class:`ProjectionJob` and
returns its :class:`ProjectionRunResult`; ``with_projected_task_tree`` rates the runs
(:class:`ProjectionRecord`) and returns a :class:`ProjectionOutcome` per projection.

The job is data (the body as a named :class:`~foresight.segments.Segment`, the belief,
seeds, optionally a belief sample and hard bindings), so the same contract is served in this
process (``foresight_world.worker.ProjectionWorker``, ``foresight.testing.FakeProjection``) and
over ROS (``projection_world`` nodes behind ``foresight_ros.projection_client.RosProjection``).
The worker's side is :func:`foresight.projection_run.run_projection_job`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from .belief import BeliefState
from .belief_sampling import sample_belief
from .candidates import BEST_RUN, Candidate
from .designators import Designator
from .failures import PlanFailure
from .geometry import Pose
from .plain import PlainData, to_plain
from .process_modules import ProcessModules
from .segments import Segment
from .task_tree import TaskTree

__all__ = [
    "EVIDENCE",
    "FALLBACKS",
    "ONLINE",
    "UNAVAILABLE",
    "WIDEN",
    "WIDENED_REACH_MARGIN",
    "CostFunction",
    "HardBindings",
    "InfeasibleAsPerceived",
    "ParameterExtractor",
    "ProjectionBackend",
    "ProjectionJob",
    "ProjectionOutcome",
    "ProjectionRecord",
    "ProjectionRunResult",
    "ProjectionUnavailable",
    "RealityReplica",
]

ONLINE = "online"
"""When no projection run succeeded, the real run reasons online (the paper, CRAM)."""
WIDEN = "widen"
"""When no projection run succeeded, project again with :data:`WIDENED_REACH_MARGIN` (a wider candidate
set: a parameterization the margin refused may still work) and bind a run that succeeds then."""
EVIDENCE = "evidence"
"""As :data:`WIDEN`; and when the widened projection has no successful run either, that is evidence: the
real run makes only a few attempts (:class:`InfeasibleAsPerceived`) instead of the whole retry budget."""
FALLBACKS = (ONLINE, WIDEN, EVIDENCE)
WIDENED_REACH_MARGIN = 0.0
"""The reach margin of a widened projection's worlds: none."""

CostFunction = Callable[[TaskTree, str, Pose], float | None]
"""``cost(run_tree, parent_path, start_pose)``: a run's cost, None if it cannot be rated."""

ParameterExtractor = Callable[[TaskTree, str], dict[str, Any] | None]
"""``extract(run_tree, parent_path)``: the parameters a run used, None if it did not succeed."""


@dataclass(frozen=True)
class ProjectionJob:
    """One projection run as data, for a worker in this or another process."""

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
    reach_margin: float | None = None
    """The reach margin of the run's world, m (:data:`WIDENED_REACH_MARGIN` in a widened projection);
    None: the worker's own."""

    def run_belief(self) -> BeliefState:
        """The belief the run's world shows: ``belief``, or a sample of it when ``sample_seed`` is set."""
        return self.belief if self.sample_seed is None else sample_belief(self.belief, self.sample_seed)


@dataclass(frozen=True)
class ProjectionRunResult:
    """What a backend returns for one job: the run's finished tree, its failure, who made it and how long it took."""

    tree: TaskTree
    failure: PlanFailure | None
    """None when the run succeeded."""
    worker: str = ""
    """The worker that made the run ("" when the backend does not name its workers)."""
    worker_time: float = math.nan
    """Seconds the worker spent on the run (NaN when unknown)."""


@runtime_checkable
class ProjectionBackend(Protocol):
    """Runs projection jobs in a world reset to the job's belief: in this process or on worker nodes."""

    @property
    def workers(self) -> int:
        """How many runs may execute at the same time (≥ 1)."""
        ...

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        """Run ``job``; raises :class:`ProjectionUnavailable` when it cannot be made."""
        ...


@runtime_checkable
class RealityReplica(Protocol):
    """Evaluation only (the clairvoyant bound): an exact copy of reality to replay a candidate on.

    Only the physical limit of projection may read reality like this; a robot has no copy of its
    world. ``copy_reality`` makes the replica the world as it is now (true poses, clock, noise
    streams, perception), and ``process_modules`` move and perceive in the replica.
    """

    @property
    def process_modules(self) -> ProcessModules:
        """Motions and perception of the replica."""
        ...

    def copy_reality(self) -> None:
        """Make the replica an exact copy of reality as it is now."""
        ...


class InfeasibleAsPerceived(dict[str, Any]):
    """No bindings, and the evidence that none would do: every projected run (``runs`` of them, widened
    ones included) failed. The body tries only a few times in reality before it gives up (:data:`EVIDENCE`)."""

    def __init__(self, runs: int) -> None:
        super().__init__()
        self.runs = runs


class HardBindings(dict[str, Any]):
    """Bindings a body must use as they are (a candidate projected on a belief sample), not prefer."""


UNAVAILABLE = "unavailable"
"""Outcome of a projection run that no worker could make."""


class ProjectionUnavailable(RuntimeError):
    """Raised by a projection backend that cannot make a run (no healthy worker).

    Not a plan failure and not fatal: the run is recorded as :data:`UNAVAILABLE`, and when no run
    could be made the real run proceeds without projection (online reasoning).
    """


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
    worker: str = ""
    """The worker that made the run (see :class:`ProjectionRunResult`)."""
    worker_time: float = math.nan
    """Seconds the worker spent on the run (NaN when unknown)."""
    replay_failures: int = -1
    """The clairvoyant bound: failures of this run's parameters replayed on a copy of reality; -1 not replayed."""

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (the tree by its id); the robust-projection and bound fields only when they are set."""
        extra: dict[str, PlainData] = {}
        if self.projection:
            extra["projection"] = self.projection
        if self.candidate >= 0:
            extra.update({"candidate": self.candidate, "sample": self.sample})
        if self.replay_failures >= 0:
            extra["replay_failures"] = self.replay_failures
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
    widened: bool = False
    """Made with :data:`WIDENED_REACH_MARGIN` after the projection before it had no successful run."""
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
        if self.widened:
            extra["widened"] = True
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
