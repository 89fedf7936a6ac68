"""The evaluation-only bounds of projection: the perfect model (``belief_source``) and the clairvoyant
choice (``replica``), on a toy segment whose real failures come from a reality with a noise stream."""

from __future__ import annotations

import copy
import random
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.context import ProjectionSettings
from foresight.failures import GripperClosedCompletely, ObjectUnfetchable
from foresight.geometry import Pose
from foresight.language import current_context, run_task, use_context
from foresight.plans import default_library
from foresight.plans.transporting import INFEASIBLE_RELOCATIONS, TransportResult, transport
from foresight.projection import ProjectedRun, with_projected_task_tree
from foresight.projection_contract import (
    EVIDENCE,
    ONLINE,
    WIDEN,
    WIDENED_REACH_MARGIN,
    ProjectionJob,
    ProjectionRunResult,
)
from foresight.segments import Segment
from foresight.task_tree import TaskTree, leaf_failures
from foresight.testing import FakeProcessModules, FakeProjection, default_world, make_fake_context

SUCCESS = {"A": 0.15, "B": 0.85}
"""How often a grip with each grasp holds in the toy reality; projection thinks both always hold."""
COSTS = {"A": 1.0, "B": 2.0}
ATTEMPTS = 4


class ToyReality(FakeProcessModules):
    """Fake process modules whose grips hold by a noise stream of their own (a copyable reality)."""

    def __init__(self, seed: int) -> None:
        super().__init__(default_world())
        self.noise = random.Random(seed)
        self.grips: list[str] = []

    def grip_with(self, grasp: str) -> bool:
        self.grips.append(grasp)
        return self.noise.random() < SUCCESS[grasp]


class ToyReplica:
    """The clairvoyant's copy of a :class:`ToyReality`."""

    def __init__(self, reality: ToyReality) -> None:
        self.reality = reality
        self.copies = 0
        self._copy = copy.deepcopy(reality)

    @property
    def process_modules(self) -> ToyReality:
        return self._copy

    def copy_reality(self) -> None:
        self.copies += 1
        self._copy = copy.deepcopy(self.reality)


def _body(bound: Mapping[str, Any]) -> str:
    """Nominal runs take grasp A or B by their seed's parity; in reality each attempt may slip."""
    ctx = current_context()
    grasp = str(bound["grasp"]) if bound else ("A", "B")[ctx.seed % 2]
    for attempt in range(ATTEMPTS):
        draw = ctx.random.random()

        def grasping(n: int = attempt, d: float = draw) -> None:
            pm = ctx.deps.process_modules
            # In reality a grip holds by reality's noise, and by the plan's own draw (a replay must draw the same).
            if not ctx.is_projection and not (isinstance(pm, ToyReality) and pm.grip_with(grasp) and d > 0.2):
                raise GripperClosedCompletely(f"grip {n} with {grasp} slipped ({d:.3f})")

        try:
            run_task("grasping", grasping, parameters={"grasp": grasp})
            return grasp
        except GripperClosedCompletely:
            continue
    raise GripperClosedCompletely(f"{grasp}: every attempt slipped")


def _extract(tree: TaskTree, parent_path: str) -> dict[str, Any] | None:
    return {"grasp": tree.get(f"{parent_path}/grasping").parameters["grasp"]}


def _cost(tree: TaskTree, parent_path: str, start: Pose) -> float:
    return COSTS[tree.get(f"{parent_path}/grasping").parameters["grasp"]]


TOY = Segment("toy-grasp")
LIBRARY = default_library().with_segment(TOY.name, lambda arguments: _body)


class BeliefRecordingProjection(FakeProjection):
    def __init__(self) -> None:
        super().__init__(library=LIBRARY)
        self.beliefs: list[BeliefState] = []

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        self.beliefs.append(job.belief)
        return super().project(job)


def _run(
    seed: int, *, clairvoyant: bool = False, **settings: Any
) -> tuple[ProjectedRun, Any, ToyReality, BeliefRecordingProjection, ToyReplica | None]:
    reality = ToyReality(seed)
    replica = ToyReplica(reality) if clairvoyant else None
    ctx, _ = make_fake_context(seed=seed, library=LIBRARY)
    ctx.deps = replace(ctx.deps, process_modules=reality)
    ctx.projection = replace(ctx.projection, replica=replica, **settings)
    projection = BeliefRecordingProjection()
    with use_context(ctx):
        run = run_task(
            "outer", lambda: with_projected_task_tree(["grasp"], 4, _cost, TOY, projection, extract=_extract)
        )
    return run, ctx, reality, projection, replica


def _segment_failures(ctx: Any) -> int:
    return len(leaf_failures(ctx.tree, "outer"))


def test_the_clairvoyant_chooses_the_fewest_real_failures_and_reality_then_does_what_the_replay_did() -> None:
    for seed in range(6):
        run, ctx, reality, _, replica = _run(seed, clairvoyant=True)
        outcome = run.outcome
        assert outcome is not None and replica is not None
        replayed = [r.replay_failures for r in outcome.records]
        assert min(replayed) >= 0 and replica.copies == len(replayed) == 4
        chosen = outcome.records[outcome.chosen_run or 0]
        assert chosen.replay_failures == min(replayed)
        assert chosen.cost == min(r.cost or 0.0 for r in outcome.records if r.replay_failures == min(replayed))
        # The real run met exactly what the chosen candidate's replay met.
        assert _segment_failures(ctx) == chosen.replay_failures
        # Reality saw only the real run's grips, and the real tree has no replay in it.
        assert len(reality.grips) == chosen.replay_failures + (1 if run.failure is None else 0)
        assert not any("replay" in n.path or "replay" in n.parameters for n in ctx.tree)
        assert outcome.to_data()["runs"][0]["replay_failures"] == replayed[0]  # type: ignore[index]


def test_the_clairvoyant_beats_the_papers_choice_where_the_cheap_grasp_slips() -> None:
    paper = clairvoyant = 0
    for seed in range(8):
        run, ctx, *_ = _run(seed)
        assert run.outcome is not None and run.outcome.chosen_parameters == {"grasp": "A"}  # the cheapest
        assert all(r.replay_failures == -1 for r in run.outcome.records)
        paper += _segment_failures(ctx)
        clairvoyant += _segment_failures(_run(seed, clairvoyant=True)[1])
    assert clairvoyant < paper


def test_the_perfect_model_projects_on_the_belief_it_is_given_and_keeps_the_executives() -> None:
    truth = BeliefState(objects={"box-1": ObjectBelief("box-1", "box", Pose.from_xy_yaw(1.5, 0.1, 0.0, z=0.9))})
    seen: list[BeliefState] = []

    def perfect(belief: BeliefState) -> BeliefState:
        seen.append(belief)
        return truth

    _, ctx, _, projection, _ = _run(3, belief_source=perfect)
    assert projection.beliefs == [truth] * 4
    assert seen == [ctx.belief.state]
    assert "box-1" not in ctx.belief.state.objects  # the executive's own belief is untouched
    assert ProjectionSettings().belief_source is None and ProjectionSettings().replica is None


class MarginProjection(FakeProjection):
    """Runs succeed only in a world without a reach margin (``reach_margin`` 0), as when the margin
    refuses the only parameterizations that work; remembers each job's margin."""

    def __init__(self) -> None:
        super().__init__(library=LIBRARY)
        self.margins: list[float | None] = []

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        self.margins.append(job.reach_margin)
        if job.reach_margin != WIDENED_REACH_MARGIN:
            return ProjectionRunResult(TaskTree(job.tree_id), GripperClosedCompletely("out of reach by the margin"))
        return super().project(job)


def _project_with_margin(fallback: str) -> tuple[ProjectedRun, Any, MarginProjection]:
    ctx, _ = make_fake_context(seed=4, library=LIBRARY)
    ctx.deps = replace(ctx.deps, process_modules=ToyReality(4))
    ctx.projection = replace(ctx.projection, fallback=fallback)
    projection = MarginProjection()
    with use_context(ctx):
        run = run_task(
            "outer", lambda: with_projected_task_tree(["grasp"], 4, _cost, TOY, projection, extract=_extract)
        )
    return run, ctx, projection


def test_a_projection_without_success_is_widened_only_when_asked_and_its_choice_is_bound() -> None:
    online, ctx, projection = _project_with_margin(ONLINE)
    assert projection.margins == [None] * 4 and len(online.projections) == 1
    assert online.outcome is not None and online.outcome.chosen_parameters == {}
    widened, ctx, projection = _project_with_margin(WIDEN)
    assert projection.margins == [None] * 4 + [WIDENED_REACH_MARGIN] * 4
    first, second = widened.projections
    assert not first.chosen_parameters and not first.widened
    assert second.widened and second.chosen_parameters == {"grasp": "A"}  # the cheapest widened run
    assert second.to_data()["widened"] is True
    assert [n.parameters.get("widened", False) for n in ctx.tree if n.name == "projecting"] == [False, True]
    assert widened.value == "A"  # the real run was told the widened choice
    with pytest.raises(ValueError, match="fallback"):
        ProjectionSettings(fallback="later")


class FailingProjection(FakeProjection):
    """Every run fails, widened or not: what projection says of an object out of the robot's reach."""

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        return ProjectionRunResult(TaskTree(job.tree_id), GripperClosedCompletely("nothing works here"))


def _transport_out_of_reach(fallback: str) -> TransportResult:
    ctx, _ = make_fake_context(seed=1, arm_reach=0.05)  # reality: no arm reaches anything from anywhere
    ctx.projection = replace(ctx.projection, backend=FailingProjection(), runs=4, fallback=fallback)
    return transport(ctx, "milk", target_location="table")


def test_evidence_of_an_infeasible_object_spends_a_few_real_attempts_not_the_whole_budget() -> None:
    online, evidence = _transport_out_of_reach(ONLINE), _transport_out_of_reach(EVIDENCE)
    assert not online.success and not evidence.success
    assert isinstance(online.failure, ObjectUnfetchable) and isinstance(evidence.failure, ObjectUnfetchable)
    assert "infeasible as perceived: none of 8 projected runs succeeded" in evidence.failure.message
    assert [len(p.records) for p in evidence.projections] == [4, 4] and evidence.projections[1].widened
    given_up, exhausted = (len(leaf_failures(r.tree, r.task_path)) for r in (evidence, online))
    assert 0 < given_up < exhausted / 3, (given_up, exhausted)
    relocations = [n.parameters.get("relocations", 0) for n in evidence.tree if n.name == "fetching"]
    assert relocations == [INFEASIBLE_RELOCATIONS]
