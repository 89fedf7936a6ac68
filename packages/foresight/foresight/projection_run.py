"""The worker's side of the projection contract: run one :class:`~foresight.projection_contract.ProjectionJob`.

A worker (``foresight_world.worker.ProjectionWorker``, a ``projection_world`` node, the fakes of
:mod:`foresight.testing`) resets its world to the job's belief and calls
:func:`run_projection_job` with its process modules, knowledge and plan library.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from .belief import BeliefState
from .context import BeliefHolder, PlanContext, PlanDependencies
from .failures import PlanFailure
from .knowledge import WorldKnowledge
from .language import run_task, use_context
from .library import PlanLibrary
from .process_modules import ProcessModules
from .projection_contract import HardBindings, ProjectionJob, ProjectionRunResult
from .task_tree import TaskTree

__all__ = ["run_projection_job"]


def run_projection_job(
    job: ProjectionJob,
    library: PlanLibrary,
    process_modules: ProcessModules,
    knowledge: WorldKnowledge,
    *,
    clock: Callable[[], float] = time.time,
    belief: BeliefState | None = None,
    worker: str = "",
    on_tree: Callable[[TaskTree], None] | None = None,
    record_events: bool = False,
) -> ProjectionRunResult:
    """Run ``job``'s segment (resolved by ``library``) against these process modules as the root task of a new tree.

    The world behind ``process_modules`` must already be reset to ``job.run_belief()`` (pass it
    as ``belief`` to spare drawing it again). The tree keeps no event log (its nodes hold the
    final states) unless ``record_events``; ``on_tree`` sees the tree before the run starts (e.g.
    to attach listeners). ``ValueError`` for an unknown segment or bad arguments.
    """
    started = time.perf_counter()
    body = library.segment_body(job.segment)
    tree = TaskTree(job.tree_id, clock, record_events=record_events)
    if on_tree is not None:
        on_tree(tree)
    run_ctx = PlanContext(
        PlanDependencies(process_modules, knowledge, library, clock, candidate_order=job.candidate_order),
        belief=BeliefHolder(belief if belief is not None else job.run_belief()),
        tree=tree,
        seed=job.seed,
        is_projection=True,
    )
    bound = {} if job.bindings is None else HardBindings(job.bindings)
    failure: PlanFailure | None = None
    with use_context(run_ctx):
        try:
            run_task(job.root_name, lambda: body(bound), job.root_description, {"projection-run": job.run_index})
        except PlanFailure as f:
            failure = f
    return ProjectionRunResult(tree, failure, worker, time.perf_counter() - started)
