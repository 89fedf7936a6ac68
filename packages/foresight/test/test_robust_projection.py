"""Robust projection (issue 14): belief samples, K candidates × M samples, rules, re-projection."""

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.belief_sampling import cholesky, diagonal_covariance, sample_belief
from foresight.candidates import Candidate, SampleResult, choose_candidate
from foresight.failures import ManipulationPoseUnreachable
from foresight.geometry import Pose, yaw_of
from foresight.introspection import action_subtask
from foresight.language import current_context, run_task, use_context
from foresight.plans import default_library
from foresight.plans.fetching import RELOCATION_RETRIES
from foresight.plans.transporting import transport
from foresight.projection import with_projected_task_tree
from foresight.projection_contract import HardBindings, ProjectionJob, ProjectionRunResult
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight.testing import FakeProjection, FakeRemoteProjection, make_fake_context

FLIPPED_BOX = ObjectBelief("box-1", "box", Pose.from_xy_yaw(1.5, 0.0, 0.0, z=0.9), flips=((math.pi, 0.5),))
COSTS = {"A": 1.0, "B": 2.0}


def _grasp_body(bound: Mapping[str, Any]) -> str:
    """Nominal runs take grasp A or B by their seed's parity; grasp A fails on a flipped box."""
    ctx = current_context()
    grasp = str(bound["grasp"]) if bound else ("A", "B")[ctx.seed % 2]
    flipped = _flipped(ctx.belief.state)

    def grasping() -> None:
        if grasp == "A" and flipped:
            raise ManipulationPoseUnreachable("grasp A on a flipped box")

    run_task("grasping", grasping, parameters={"grasp": grasp})
    return grasp


def _extract_grasp(tree: TaskTree, parent_path: str) -> dict[str, Any] | None:
    return {"grasp": tree.get(f"{parent_path}/grasping").parameters["grasp"]}


def _grasp_cost(tree: TaskTree, parent_path: str, start: Pose) -> float:
    return COSTS[tree.get(f"{parent_path}/grasping").parameters["grasp"]]


GRASP = Segment("grasp")
LIBRARY = default_library().with_segment(GRASP.name, lambda arguments: _grasp_body)


class RecordingProjection(FakeProjection):
    """Remembers the belief each run's world was built from."""

    def __init__(self) -> None:
        super().__init__(library=LIBRARY)
        self.beliefs: dict[int, BeliefState] = {}

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        self.beliefs[job.run_index] = job.run_belief()
        return super().project(job)


def _flipped(belief: BeliefState) -> bool:
    return abs(yaw_of(belief.objects["box-1"].pose.orientation)) > 1.0


def _project_grasps(rule: str, samples: int, seed: int = 2) -> tuple[str, Any, RecordingProjection, Any]:
    ctx, _ = make_fake_context(seed=seed, library=LIBRARY)
    ctx.belief.set(BeliefState(objects={"box-1": FLIPPED_BOX}))
    projection = RecordingProjection()
    with use_context(ctx):
        run = run_task(
            "outer",
            lambda: with_projected_task_tree(
                ["grasp"],
                4,
                _grasp_cost,
                GRASP,
                projection,
                extract=_extract_grasp,
                rule=rule,
                samples=samples,
            ),
        )
    return run.result(), run, projection, ctx


def test_robust_picks_the_grasp_that_survives_the_belief_and_best_run_the_cheapest() -> None:
    samples = 9
    robust, rrun, rprojection, rctx = _project_grasps("robust", samples)
    best, brun, bprojection, bctx = _project_grasps("best-run", samples)
    assert (robust, best) == ("B", "A")
    for run, projection, ctx in ((rrun, rprojection, rctx), (brun, bprojection, bctx)):
        outcome = run.outcome
        by_grasp = {c.parameters["grasp"]: c for c in outcome.candidates}
        assert set(by_grasp) == {"A", "B"}
        a, b = by_grasp["A"], by_grasp["B"]
        # B succeeds on every sample; A fails on the drawn samples that flip the box — half of them.
        assert b.success_rate == 1.0 and len(b.samples) == samples
        beliefs = projection.beliefs
        failed_a = [s.run_index for s in a.samples if not s.succeeded]
        assert failed_a == [s.run_index for s in a.samples if _flipped(beliefs[s.run_index])]
        assert len(failed_a) == (samples - 1) // 2  # this seed flips exactly half of the drawn samples
        assert not any(_flipped(beliefs[s.run_index]) for s in a.samples if s.sample == 0)
        assert all(s.failure == "manipulation-pose-unreachable" for s in a.samples if not s.succeeded)
        assert a.success_rate == pytest.approx(1 - len(failed_a) / samples)
        # Every candidate is recorded with its per-sample outcomes and costs on the projecting task.
        recorded = ctx.tree.get("outer/projecting").parameters
        assert recorded["rule"] in {"robust", "best-run"} and recorded["belief-samples"] == samples
        assert [len(c["samples"]) for c in recorded["candidates"]] == [samples] * 4  # every nominal run
        assert {r["candidate"] for r in recorded["runs"] if "candidate" in r} == {0, 1, 2, 3}
        # The drawn samples are the same worlds for every candidate: both A candidates fail alike.
        a_runs = [c for c in outcome.candidates if c.parameters["grasp"] == "A"]
        assert len(a_runs) == 2 and len({tuple(s.succeeded for s in c.samples) for c in a_runs}) == 1
    # The same seed gives the same samples: both rules saw the same outcomes, sample by sample.
    outcomes = [[[(s.sample, s.succeeded) for s in c.samples] for c in run.outcome.candidates] for run in (rrun, brun)]
    assert outcomes[0] == outcomes[1]


def test_one_sample_per_candidate_is_the_papers_projection() -> None:
    robust, rrun, _, _ = _project_grasps("robust", 1)
    best, _, _, bctx = _project_grasps("best-run", 1)
    assert robust == best == "A"
    assert len(rrun.outcome.records) == 4 and not rrun.outcome.candidates
    assert "candidates" not in bctx.tree.get("outer/projecting").parameters


def test_same_seed_same_samples_and_different_seeds_differ() -> None:
    box = ObjectBelief(
        "box-1", "box", Pose.from_xy_yaw(1.5, 0.0, 0.3, z=0.9), diagonal_covariance(x=0.02, y=0.02, yaw=0.05)
    )
    belief = BeliefState(
        robot_pose=Pose.from_xy_yaw(0.5, 0.1, 0.0),
        objects={"box-1": box},
        robot_covariance=diagonal_covariance(x=0.01, y=0.01, yaw=0.01),
    )
    assert sample_belief(belief, 12) == sample_belief(belief, 12)
    assert sample_belief(belief, 12) != sample_belief(belief, 13)
    drawn = [sample_belief(belief, s) for s in range(400)]
    xs = [d.objects["box-1"].pose.position[0] - 1.5 for d in drawn]
    bases = [d.robot_pose.position[1] - 0.1 for d in drawn]
    assert abs(sum(xs) / len(xs)) < 0.004 and 0.016 < math.sqrt(sum(x * x for x in xs) / len(xs)) < 0.024
    assert 0.008 < math.sqrt(sum(y * y for y in bases) / len(bases)) < 0.012
    # Without uncertainty a sample is the belief itself.
    plain = BeliefState(objects={"box-1": ObjectBelief("box-1", "box", Pose())})
    assert sample_belief(plain, 5) == plain


def test_remote_runs_get_the_same_sampled_beliefs_for_the_same_seed() -> None:
    beliefs = []
    for _ in range(2):
        remote = FakeRemoteProjection(workers=2)
        ctx, _ = make_fake_context(seed=21, projection=remote, runs=2)
        ctx.projection = replace(ctx.projection, rule="robust", belief_samples=3)
        ctx.belief.set(replace(ctx.belief.state, robot_covariance=diagonal_covariance(x=0.01, y=0.01, yaw=0.01)))
        result = transport(ctx, "cup", search_location="counter", target_location="table")
        assert result.success
        jobs = sorted(remote.jobs, key=lambda j: j.run_index)
        assert all((j.sample_seed is None) == (j.bindings is None) for j in jobs)
        beliefs.append([(j.run_index, j.sample_seed, j.run_belief()) for j in jobs])
        sampled = [j for j in jobs if j.sample_seed is not None]
        assert sampled and all(j.run_belief() != j.belief for j in sampled)
        assert all(j.bindings is not None and set(j.bindings) >= {"arm", "grasp"} for j in sampled)
    assert beliefs[0] == beliefs[1]


def test_cholesky_rejects_nonsense() -> None:
    with pytest.raises(ValueError):
        cholesky((1.0,) * 5)
    bad = list(diagonal_covariance(x=0.1))
    bad[0] = -1.0
    with pytest.raises(ValueError):
        cholesky(tuple(bad))


def test_choose_candidate_rule() -> None:
    a = Candidate(0, 0, 1.0, {"g": "A"}, [SampleResult(0, 0, True, 1.0), SampleResult(1, 4, False, None)])
    b = Candidate(1, 1, 2.0, {"g": "B"}, [SampleResult(0, 1, True, 2.0), SampleResult(1, 5, True, 2.5)])
    assert choose_candidate([a, b], "robust") is b and choose_candidate([a, b], "best-run") is a
    b.samples[1] = SampleResult(1, 5, False, None)  # no drawn sample succeeded: the cheapest nominal run
    assert choose_candidate([a, b], "robust") is a
    with pytest.raises(ValueError):
        choose_candidate([a], "luck")
    assert isinstance(HardBindings({"g": "A"}), dict)


def test_reprojection_after_a_failed_prediction_is_recorded_and_used() -> None:
    ctx, pm = make_fake_context(seed=11, projection=FakeProjection(), runs=2)
    ctx.projection = replace(ctx.projection, reprojections=2)
    pm.fail_grips = 2  # reality: the projected grasp closes on nothing twice (one regrasp allowed)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and len(result.reprojections) == 1
    again = ctx.tree.get("transporting/fetching/projecting")
    assert again.parameters["reprojection"] == 1 and again.parameters["chosen-run"] is not None
    first_ids = {r.tree.tree_id for r in result.projection.records}
    again_ids = {r.tree.tree_id for r in result.reprojections[0].records}
    assert len(first_ids | again_ids) == 4  # run indices continue: every run has its own tree
    fetching = ctx.tree.get("transporting/fetching")
    assert fetching.parameters["reprojections"] == 1 and fetching.parameters["relocations"] == 1
    # The real run went on with the re-projection's choice (for fetching and for delivering).
    chosen = result.reprojections[0].chosen_parameters
    assert result.parameters == chosen == result.chosen_parameters
    assert result.parameters["fetch-robot-location"] != result.projection.chosen_parameters["fetch-robot-location"]
    # It re-perceived before projecting again: at the first base for the grasp, the regrasp and
    # the re-projection, then at the new base.
    assert len(list(action_subtask(ctx.tree, "transporting/fetching", "detecting"))) == 4
    detections = [n.path for n, _ in action_subtask(ctx.tree, "transporting/fetching", "detecting")]
    assert (
        ctx.tree.get("transporting/fetching").children.index(again)
        > [ctx.tree.get("transporting/fetching").children.index(ctx.tree.get(p)) for p in detections][2]
    )


def test_no_reprojection_by_default_and_none_when_the_prediction_holds() -> None:
    ctx, pm = make_fake_context(seed=11, projection=FakeProjection(), runs=2)
    pm.fail_grips = 2
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and not result.reprojections and "transporting/fetching/projecting" not in ctx.tree
    ctx, _ = make_fake_context(seed=11, projection=FakeProjection(), runs=2)
    ctx.projection = replace(ctx.projection, reprojections=2)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and not result.reprojections


def _count(ctx: Any, name: str) -> int:
    return len(list(action_subtask(ctx.tree, "transporting/fetching", name)))


@pytest.mark.parametrize("seed", [2, 9])
def test_equal_budgets_with_reprojection(seed: int) -> None:
    """Reality reaches nothing, projection everything: re-projecting buys no extra real attempts."""
    counts = {}
    for runs in (0, 4):
        ctx, _ = make_fake_context(seed=seed, projection=FakeProjection(arm_reach=0.8), runs=runs, arm_reach=0.05)
        ctx.projection = replace(ctx.projection, reprojections=2, rule="robust", belief_samples=2)
        result = transport(ctx, "cup", search_location="counter", target_location="table")
        assert result.failure is not None and result.failure.name == "object-unfetchable"
        counts[runs] = (_count(ctx, "navigating"), _count(ctx, "picking-up"), len(result.reprojections))
        assert ctx.tree.get("transporting/fetching").parameters["relocations"] == RELOCATION_RETRIES
    (base_navs, base_picks, base_again), (navs, picks, again) = counts[0], counts[4]
    assert base_again == 0 and again == 2  # both re-projections happened
    assert base_navs == navs == 1 + RELOCATION_RETRIES
    assert 0 < picks <= base_picks


def test_a_reprojection_thinks_about_the_object_as_just_perceived() -> None:
    """With perception noise every detection differs: the re-projection plans on the newest one."""
    ctx, pm = make_fake_context(seed=11, projection=FakeProjection(), runs=2, perception_noise=0.01)
    ctx.projection = replace(ctx.projection, reprojections=2)
    pm.fail_grips = 2
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.reprojections
    detections = [a for _, a in action_subtask(ctx.tree, "transporting", "detecting")]
    seen = [d["object"]["location"] for d in detections]
    search_pose, reperceived = seen[0], seen[3]  # searching; fetching: base, regrasp, before re-projecting
    assert search_pose != reperceived
    for record in result.reprojections[0].records:
        root = record.tree.roots[0].path
        planned = record.tree.get(f"{root}/fetching").description["object"]["location"]
        assert planned == reperceived
