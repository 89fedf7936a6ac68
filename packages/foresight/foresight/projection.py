"""``with_projected_task_tree``: think ahead, then act.

The segment runs ``runs`` times in projection: each run is a :class:`ProjectionJob` that the
backend makes in a world reset to the current belief (task tree ``<prefix>/<run>``, own belief
copy and random source) and answers with a :class:`ProjectionRunResult`. The cost function rates
every run's tree, and the segment's body (built from the very same segment, so projected and
real code cannot diverge) runs once more in the real context with the cheapest successful run's
parameters bound. When every run fails, the real run gets no bindings (online reasoning), or as the
context's ``fallback`` says: the runs are made again widened, and if none succeeds then either, only
a few real attempts follow (:class:`~foresight.projection_contract.InfeasibleAsPerceived`). With
``backend.workers > 1`` runs execute concurrently. The whole projection is recorded in the real
tree as a ``projecting`` task whose parameters list every run with its outcome, failures and
cost, and the chosen run; the outcomes come back on the return path (:class:`ProjectedRun`).
Robust projection (K candidates × M belief samples, :mod:`foresight.candidates`) and
re-projection (:class:`ProjectedBindings`) are options of the same call.
"""

from __future__ import annotations

import contextvars
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

from .belief import BeliefState
from .candidates import BEST_RUN, PROJECTION_RULES, Candidate, SampleResult, choose_candidate
from .clairvoyant import choose_by_replay
from .context import PlanContext
from .designators import Designator
from .failures import PlanFailure
from .geometry import Pose
from .ids import projection_tree_id, run_seed, sample_seed
from .language import current_context, current_task, task
from .projection_contract import (
    EVIDENCE,
    UNAVAILABLE,
    WIDEN,
    WIDENED_REACH_MARGIN,
    CostFunction,
    InfeasibleAsPerceived,
    ParameterExtractor,
    ProjectionBackend,
    ProjectionJob,
    ProjectionOutcome,
    ProjectionRecord,
    ProjectionRunResult,
    ProjectionUnavailable,
    RealityReplica,
)
from .segments import Segment
from .task_tree import TaskTree, leaf_failures

__all__ = ["ProjectedBindings", "ProjectedRun", "with_projected_task_tree"]


@dataclass
class ProjectedRun:
    """What one ``with_projected_task_tree`` did: its projections and the real run's value or failure."""

    projections: list[ProjectionOutcome] = field(default_factory=list)
    """The first projection, then every re-projection (empty when nothing was projected)."""
    value: Any = None
    failure: PlanFailure | None = None
    """The real run's failure (None when it succeeded)."""

    @property
    def outcome(self) -> ProjectionOutcome | None:
        """The first projection's outcome."""
        return self.projections[0] if self.projections else None

    def result(self) -> Any:
        """The real run's value; raises its failure."""
        if self.failure is not None:
            raise self.failure
        return self.value


class ProjectedBindings(dict[str, Any]):
    """The chosen parameters the real body gets; a re-projection replaces them in place.

    ``reproject()`` (see :func:`with_projected_task_tree`) projects the segment again from the
    belief of that moment, at most ``remaining`` times; it returns True when a new choice was made.
    """

    def __init__(self, chosen: Mapping[str, Any], projector: _Projector | None, budget: int) -> None:
        super().__init__(chosen)
        self._projector = projector
        self.remaining = budget if projector is not None else 0
        self.reprojections = 0

    def reproject(self, segment: Segment | None = None) -> bool:
        """Project again from the current belief; True (and these bindings replaced) when a run succeeded.

        ``segment`` replaces the projected one from now on (e.g. built around the object as it
        was just perceived again).
        """
        if self._projector is None or self.remaining <= 0:
            return False
        if segment is not None:
            self._projector.segment = segment
        self.remaining -= 1
        self.reprojections += 1
        outcome = self._projector.project(self.reprojections)
        if not outcome.chosen_parameters:
            return False
        self.clear()
        self.update(outcome.chosen_parameters)
        return True


_RunResult = tuple[ProjectionRunResult, float, str]
"""One run's result, wall time, and why it could not be made ("" if it was)."""


@dataclass(frozen=True)
class _RunSpec:
    """One run to make: its index, reasoning seed, belief sample (seed) and hard bindings."""

    run_index: int
    seed: int
    sample_seed: int | None = None
    bindings: dict[str, Any] | None = None
    reach_margin: float | None = None


@dataclass
class _Projector:
    """Everything one ``with_projected_task_tree`` needs to project its segment (again)."""

    ctx: PlanContext
    backend: ProjectionBackend
    parameters: list[str]
    runs: int
    cost: CostFunction
    segment: Segment
    extract: ParameterExtractor
    rule: str
    samples: int
    root_name: str
    root_description: Designator | None
    next_index: int = 0
    """Run indices continue over re-projections, so every run of the segment has its own tree id."""
    outcomes: list[ProjectionOutcome] = field(default_factory=list)

    def _run_one(self, spec: _RunSpec, belief: BeliefState) -> _RunResult:
        started = time.perf_counter()
        tree_id = projection_tree_id(self.ctx.projection.tree_prefix, spec.run_index)
        job = ProjectionJob(
            spec.run_index,
            tree_id,
            spec.seed,
            belief,
            self.segment,
            self.root_name,
            self.root_description,
            self.ctx.deps.candidate_order,
            spec.sample_seed,
            spec.bindings,
            spec.reach_margin,
        )
        try:
            # A fresh contextvars.Context per run: runs never see each other's task or context.
            result = contextvars.Context().run(self.backend.project, job)
        except PlanFailure as f:  # e.g. the world could not be reset: a failed run, not a fault
            result = ProjectionRunResult(TaskTree(tree_id, self.ctx.deps.clock), f)
        except ProjectionUnavailable as e:  # no worker could make the run: it is missing, not failed
            empty = TaskTree(tree_id, self.ctx.deps.clock)
            return ProjectionRunResult(empty, None), time.perf_counter() - started, str(e)
        if self.ctx.projection.on_run_done is not None:
            self.ctx.projection.on_run_done(result.tree)
        return result, time.perf_counter() - started, ""

    def _run_pipelined(
        self, nominal: Sequence[_RunSpec], belief: BeliefState, start: Pose, number: int, base_seed: int
    ) -> tuple[list[ProjectionRecord], dict[tuple[int, int], ProjectionRecord]]:
        """The nominal runs, and each successful one's drawn samples as soon as it succeeded.

        No barrier between the two phases: a worker that finished a nominal run takes the samples
        of a candidate while slower nominal runs go on. Every run's index and seeds depend only
        on its place in the K × M grid, so the outcome is the same whatever the order of completion.
        """
        first, drawn = nominal[0].run_index, self.samples - 1

        def samples_of(k: int, record: ProjectionRecord) -> list[tuple[int, int, _RunSpec]]:
            if drawn <= 0 or record.cost is None:
                return []
            params = {p: record.parameters[p] for p in self.parameters if p in record.parameters}
            specs = []
            for j in range(1, self.samples):
                index = first + len(nominal) + k * drawn + j - 1
                seed = run_seed(base_seed, index - first)
                margin = nominal[k].reach_margin
                specs.append((k, j, _RunSpec(index, seed, sample_seed(base_seed, j), params, margin)))
            return specs

        records: dict[int, ProjectionRecord] = {}
        sampled: dict[tuple[int, int], ProjectionRecord] = {}
        workers = max(1, min(int(self.backend.workers), len(nominal) * self.samples))
        if workers == 1:
            for k, spec in enumerate(nominal):
                records[k] = self._record(self._run_one(spec, belief), spec, start, number)
            for k in range(len(nominal)):
                for _, j, spec in samples_of(k, records[k]):
                    sampled[(k, j)] = self._record(self._run_one(spec, belief), spec, start, number)
            return [records[k] for k in range(len(nominal))], sampled
        with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="projection") as pool:
            pending: dict[Future[_RunResult], tuple[int, int, _RunSpec]] = {
                pool.submit(self._run_one, spec, belief): (k, 0, spec) for k, spec in enumerate(nominal)
            }
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    k, j, spec = pending.pop(future)
                    record = self._record(future.result(), spec, start, number)
                    if j:
                        sampled[(k, j)] = record
                        continue
                    records[k] = record
                    for item in samples_of(k, record):
                        pending[pool.submit(self._run_one, item[2], belief)] = item
        return [records[k] for k in range(len(nominal))], sampled

    def _record(self, run: _RunResult, spec: _RunSpec, start: Pose, number: int) -> ProjectionRecord:
        result, duration, unavailable = run
        tree, failure = result.tree, result.failure
        if unavailable:
            return ProjectionRecord(
                spec.run_index, UNAVAILABLE, UNAVAILABLE, [], None, {}, tree, duration, unavailable, number
            )
        root_path = tree.roots[0].path if tree.roots else ""
        params = self.extract(tree, root_path) if failure is None else None
        return ProjectionRecord(
            run_index=spec.run_index,
            outcome="failed" if failure is not None else "succeeded",
            failure="" if failure is None else failure.name,
            failures=leaf_failures(tree),
            cost=self.cost(tree, root_path, start) if params is not None else None,
            parameters=params or {},
            tree=tree,
            duration=duration,
            projection=number,
            worker=result.worker,
            worker_time=result.worker_time,
        )

    def project(self, number: int, *, widened: bool = False) -> ProjectionOutcome:
        """Project from the belief of this moment; record a ``projecting`` task; the outcome.

        ``widened``: every run's world has :data:`~foresight.projection_contract.WIDENED_REACH_MARGIN`.
        """
        ctx = self.ctx
        source = ctx.projection.belief_source
        belief = ctx.belief.state if source is None else source(ctx.belief.state)
        start = belief.robot_pose
        base_seed = ctx.random.getrandbits(32)
        outcome = ProjectionOutcome(
            list(self.parameters),
            cost_function=getattr(self.cost, "__name__", "cost"),
            rule=self.rule,
            samples=self.samples,
            number=number,
            widened=widened,
        )
        task_parameters: dict[str, Any] = {"parameters": list(self.parameters), "runs": self.runs}
        if number:
            task_parameters["reprojection"] = number
        if widened:
            task_parameters["widened"] = True
        with task("projecting", task_parameters) as node:
            t0 = time.perf_counter()
            first = self.next_index
            margin = WIDENED_REACH_MARGIN if widened else None
            nominal = [_RunSpec(first + i, run_seed(base_seed, i), reach_margin=margin) for i in range(self.runs)]
            self.next_index += self.runs * self.samples
            outcome.records, sampled = self._run_pipelined(nominal, belief, start, number, base_seed)
            best: float | None = None
            for k, record in enumerate(outcome.records):
                if record.cost is not None and (best is None or record.cost < best):
                    best, outcome.chosen_run = record.cost, k
            if self.samples > 1:
                self._choose_candidate(outcome, sampled)
            if ctx.projection.replica is not None:
                self._replay(outcome, ctx.projection.replica)
            t1 = time.perf_counter()
            if all(r.outcome == UNAVAILABLE for r in outcome.records):
                outcome.unavailable = outcome.records[0].note if outcome.records else ""
            if outcome.chosen_run is not None:
                chosen = outcome.records[outcome.chosen_run].parameters
                outcome.chosen_parameters = {k: chosen[k] for k in self.parameters if k in chosen}
            outcome.projection_time = t1 - t0
            outcome.inference_time = time.perf_counter() - t1
            ctx.tree.update_parameters(node, outcome.to_data())
        self.outcomes.append(outcome)
        return outcome

    def _replay(self, outcome: ProjectionOutcome, replica: RealityReplica) -> None:
        """The clairvoyant bound (:func:`foresight.clairvoyant.choose_by_replay`)."""
        root = (self.root_name, self.root_description)
        choose_by_replay(self.ctx, outcome, replica, self.segment, self.parameters, root=root)

    def _choose_candidate(
        self, outcome: ProjectionOutcome, sampled: Mapping[tuple[int, int], ProjectionRecord]
    ) -> None:
        """Every successful nominal run is a candidate, scored on its samples; ``outcome.chosen_run`` by the rule.

        A drawn sample's cost is its run's, or — for a body that projects only the part of the
        segment a sample can change (see :class:`HardBindings`) — the candidate's nominal cost.
        """
        nominal = list(outcome.records)
        for k, record in enumerate(nominal):
            if record.cost is None:
                continue
            params = {p: record.parameters[p] for p in self.parameters if p in record.parameters}
            candidate = Candidate(len(outcome.candidates), record.run_index, record.cost, params)
            candidate.samples.append(SampleResult(0, record.run_index, True, record.cost))
            for j in range(1, self.samples):
                run = sampled[(k, j)]
                run.candidate, run.sample = candidate.index, j
                outcome.records.append(run)
                if run.outcome == UNAVAILABLE:
                    continue
                ok = run.outcome == "succeeded"
                cost = run.cost if run.cost is not None else (record.cost if ok else None)
                candidate.samples.append(SampleResult(j, run.run_index, ok, cost, run.failure))
            outcome.candidates.append(candidate)
        chosen = choose_candidate(outcome.candidates, self.rule)
        if chosen is not None:
            outcome.chosen_run = next(k for k, r in enumerate(nominal) if r.run_index == chosen.nominal_run)


def with_projected_task_tree(
    parameters: Sequence[str],
    runs: int,
    cost: CostFunction,
    segment: Segment,
    backend: ProjectionBackend | None = None,
    *,
    extract: ParameterExtractor,
    ctx: PlanContext | None = None,
    rule: str = BEST_RUN,
    samples: int = 1,
    reprojections: int = 0,
) -> ProjectedRun:
    """Project ``segment`` ``runs`` times on ``backend``, bind the chosen ``parameters``, run it for real.

    The body is the plan library's for ``segment``: ``body(bindings)`` gets ``{}`` in projection
    and the chosen parameters (names from ``parameters``, read from a run's tree by ``extract``)
    in the real run; without ``backend`` or with ``runs < 1`` it just runs. Failed runs are
    recorded, not fatal; the real run's PlanFailure is in the result (:meth:`ProjectedRun.result`
    raises it); faults and cancellation propagate.

    Robust projection (issue 14): with ``samples`` M > 1 every successful run's parameters (a
    candidate, K ≤ ``runs``) are projected as :class:`HardBindings` on M − 1 beliefs drawn from
    the belief's uncertainty (see :mod:`foresight.candidates`), and ``rule`` (``best-run`` or
    ``robust``) chooses. With ``reprojections`` > 0 the real body gets :class:`ProjectedBindings`
    whose ``reproject()`` projects again from the belief of that moment, up to that many times.
    """
    ctx = ctx or current_context()
    body = ctx.deps.library.segment_body(segment)
    if rule not in PROJECTION_RULES:
        raise ValueError(f"projection rule must be one of {', '.join(PROJECTION_RULES)}, not {rule!r}")
    bindings: dict[str, Any] = {}
    projector: _Projector | None = None
    if backend is not None and runs >= 1:
        parent = current_task()
        projector = _Projector(
            ctx,
            backend,
            list(parameters),
            runs,
            cost,
            segment,
            extract,
            rule,
            max(1, samples),
            parent.name if parent is not None else "projected",
            parent.description if parent is not None else None,
        )
        outcome = projector.project(0)
        fallback = ctx.projection.fallback
        if not outcome.chosen_parameters and not outcome.unavailable and fallback in (WIDEN, EVIDENCE):
            outcome = projector.project(0, widened=True)  # no run succeeded: is it the margin?
        chosen = outcome.chosen_parameters
        if not chosen and not outcome.unavailable and fallback == EVIDENCE:
            bindings = InfeasibleAsPerceived(sum(len(o.records) for o in projector.outcomes))
        else:
            bindings = ProjectedBindings(chosen, projector, reprojections) if reprojections > 0 else dict(chosen)
    run = ProjectedRun(projector.outcomes if projector is not None else [])
    try:
        run.value = body(bindings)
    except PlanFailure as failure:
        run.failure = failure
    return run
