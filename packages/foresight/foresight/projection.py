"""``with_projected_task_tree``: think ahead, then act.

The body runs ``runs`` times in projection (each run: a projection world reset to the current
belief, its own process modules, task tree ``<prefix>/<run>``, belief copy and random source),
the cost function rates every run's tree, and the body runs once more in the real context with
the cheapest successful run's parameters bound. When every run fails, the real run gets no
bindings (online reasoning). With ``projection.workers > 1`` runs execute concurrently.
The whole projection is recorded in the real tree as a ``projecting`` task whose parameters
list every run with its outcome, failures and cost, and the chosen run.

Two kinds of projection context: a :class:`ProjectionContext` lends process modules and the
body runs in this process; a :class:`RemoteProjectionContext` sends a :class:`ProjectionJob`
(the body as a named :class:`~foresight.segments.Segment`) to a worker that runs it with
:func:`run_projection_job` and returns the run's tree.
"""

from __future__ import annotations

import contextvars
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar, runtime_checkable

from .belief import BeliefState
from .context import BeliefHolder, PlanContext
from .designators import Designator
from .failures import PlanFailure
from .geometry import Pose
from .introspection import (
    FETCH_AND_DELIVER_PARAMETERS,
    fetch_and_deliver_parameters,
    pick_best_parameters_by_distance,
)
from .knowledge import WorldKnowledge
from .language import current_context, current_task, run_task, task, use_context
from .plain import PlainData, to_plain
from .process_modules import ProcessModules
from .segments import Segment, segment_body
from .task_tree import TaskTree, leaf_failures

__all__ = [
    "FETCH_AND_DELIVER_PARAMETERS",
    "UNAVAILABLE",
    "CostFunction",
    "ParameterExtractor",
    "ProjectionContext",
    "ProjectionJob",
    "ProjectionOutcome",
    "ProjectionRecord",
    "ProjectionUnavailable",
    "ProjectionWorld",
    "RemoteProjectionContext",
    "fetch_and_deliver_parameters",
    "pick_best_parameters_by_distance",
    "run_projection_job",
    "with_projected_task_tree",
]

T = TypeVar("T")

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
) -> tuple[TaskTree, PlanFailure | None]:
    """The worker's side of a remote run: ``job``'s segment against these process modules.

    The world behind ``process_modules`` must already be reset to ``job.belief``. The tree keeps
    no event log (its nodes hold the final states). Raises ``KeyError``/``ValueError`` for an
    unknown segment or bad arguments.
    """
    body = segment_body(job.segment)
    tree = TaskTree(job.tree_id, clock, record_events=False)
    run_ctx = PlanContext(
        process_modules=process_modules,
        knowledge=knowledge,
        belief=BeliefHolder(job.belief),
        tree=tree,
        seed=job.seed,
        clock=clock,
        projection=None,
        is_projection=True,
        candidate_order=job.candidate_order,
    )
    return tree, _run_root(run_ctx, job.run_index, job.root_name, job.root_description, body)


def _run_root(
    run_ctx: PlanContext,
    run_index: int,
    root_name: str,
    root_description: Designator | None,
    body: Callable[[Mapping[str, Any]], Any],
) -> PlanFailure | None:
    """Run ``body({})`` as the root task of ``run_ctx.tree``; the PlanFailure it ended with, if any."""
    with use_context(run_ctx):
        try:
            run_task(root_name, lambda: body({}), root_description, {"projection-run": run_index})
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

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (the tree by its id)."""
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

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (as recorded on the ``projecting`` task)."""
        return {
            "parameters": list(self.parameters),
            "runs": [r.to_data() for r in self.records],
            "chosen-run": self.chosen_run,
            "chosen-parameters": to_plain(self.chosen_parameters),
            "projection-time": self.projection_time,
            "inference-time": self.inference_time,
            "cost-function": self.cost_function,
            **({"unavailable": self.unavailable} if self.unavailable else {}),
        }


def _project_once(
    ctx: PlanContext,
    *,
    projection: ProjectionContext | RemoteProjectionContext,
    run_index: int,
    seed: int,
    belief: BeliefState,
    body: Callable[[Mapping[str, Any]], Any],
    segment: Segment | None,
    root_name: str,
    root_description: Designator | None,
) -> tuple[TaskTree, str, PlanFailure | None, float, str]:
    """One run: its tree, root path, failure, wall time, and why it could not be made ("" if it was)."""
    started = time.perf_counter()
    tree_id = f"{ctx.projection_tree_prefix}/{run_index}"
    failure: PlanFailure | None = None
    tree: TaskTree | None = None
    try:
        if isinstance(projection, RemoteProjectionContext):
            if segment is None:
                raise TypeError("a remote projection context needs the body as a registered segment")
            job = ProjectionJob(
                run_index, tree_id, seed, belief, segment, root_name, root_description, ctx.candidate_order
            )
            tree, failure = projection.project(job)
        else:
            with projection.projection_run(run_index, belief) as world:
                if isinstance(world, ProjectionWorld):
                    run_ctx = ctx.for_projection_run(run_index, world.process_modules, world.knowledge, seed)
                else:
                    run_ctx = ctx.for_projection_run(run_index, world, None, seed)
                tree = run_ctx.tree
                if ctx.on_projection_tree is not None:
                    ctx.on_projection_tree(tree)
                failure = _run_root(run_ctx, run_index, root_name, root_description, body)
    except PlanFailure as f:  # e.g. the world could not be reset: a failed run, not a fault
        failure = f
    except ProjectionUnavailable as e:  # no worker could make the run: it is missing, not failed
        return TaskTree(tree_id, ctx.clock), "", None, time.perf_counter() - started, str(e)
    if tree is None:
        return TaskTree(tree_id, ctx.clock), "", failure, 0.0, ""
    if ctx.on_projection_done is not None:
        ctx.on_projection_done(tree)
    root_path = tree.roots[0].path if tree.roots else ""
    return tree, root_path, failure, time.perf_counter() - started, ""


def with_projected_task_tree(
    parameters: Sequence[str],
    runs: int,
    cost: CostFunction,
    body: Callable[[Mapping[str, Any]], T],
    projection: ProjectionContext | RemoteProjectionContext | None = None,
    *,
    segment: Segment | None = None,
    extract: ParameterExtractor = fetch_and_deliver_parameters,
    ctx: PlanContext | None = None,
) -> T:
    """Project ``body`` ``runs`` times, bind the best run's ``parameters``, run ``body`` for real.

    ``body(bindings)`` gets ``{}`` in projection and the chosen parameters (names from
    ``parameters``) in the real run; without ``projection`` or with ``runs < 1`` it just runs.
    ``segment`` names the same body for remote projection contexts (required by them).
    Failed runs are recorded, not fatal; faults and cancellation propagate.
    """
    ctx = ctx or current_context()
    if projection is None or runs < 1:
        return body({})
    parent = current_task()
    root_name = parent.name if parent is not None else "projected"
    root_description = parent.description if parent is not None else None
    belief = ctx.belief.state
    start = belief.robot_pose
    base_seed = ctx.random.getrandbits(32)
    outcome = ProjectionOutcome(list(parameters), cost_function=getattr(cost, "__name__", "cost"))
    with task("projecting", {"parameters": list(parameters), "runs": runs}) as node:
        t0 = time.perf_counter()

        def run(i: int) -> tuple[TaskTree, str, PlanFailure | None, float, str]:
            # A fresh contextvars.Context per run: runs never see each other's task or context.
            return contextvars.Context().run(
                _project_once,
                ctx,
                projection=projection,
                run_index=i,
                seed=base_seed + i,
                belief=belief,
                body=body,
                segment=segment,
                root_name=root_name,
                root_description=root_description,
            )

        workers = max(1, min(int(projection.workers), runs))
        if workers == 1:
            results = [run(i) for i in range(runs)]
        else:
            with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="projection") as pool:
                results = list(pool.map(run, range(runs)))
        t1 = time.perf_counter()
        best: float | None = None
        for i, (tree, root_path, failure, duration, unavailable) in enumerate(results):
            if unavailable:
                outcome.records.append(
                    ProjectionRecord(i, UNAVAILABLE, UNAVAILABLE, [], None, {}, tree, duration, unavailable)
                )
                continue
            params = extract(tree, root_path) if failure is None else None
            run_cost = cost(tree, root_path, start) if params is not None else None
            outcome.records.append(
                ProjectionRecord(
                    run_index=i,
                    outcome="failed" if failure is not None else "succeeded",
                    failure="" if failure is None else failure.name,
                    failures=leaf_failures(tree),
                    cost=run_cost,
                    parameters=params or {},
                    tree=tree,
                    duration=duration,
                )
            )
            if run_cost is not None and (best is None or run_cost < best):
                best, outcome.chosen_run = run_cost, i
        if all(r.outcome == UNAVAILABLE for r in outcome.records):
            outcome.unavailable = outcome.records[0].note if outcome.records else ""
        if outcome.chosen_run is not None:
            chosen = outcome.records[outcome.chosen_run].parameters
            outcome.chosen_parameters = {k: chosen[k] for k in parameters if k in chosen}
        outcome.projection_time = t1 - t0
        outcome.inference_time = time.perf_counter() - t1
        ctx.tree.update_parameters(node, outcome.to_data())
    ctx.projection_log.append(outcome)
    return body(dict(outcome.chosen_parameters))
