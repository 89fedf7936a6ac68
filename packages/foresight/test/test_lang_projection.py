import threading
from collections.abc import Mapping
from typing import Any

import pytest
from foresight.geometry import Pose
from foresight.introspection import action_subtask
from foresight.language import current_context, run_task, use_context
from foresight.library import UnknownName
from foresight.plans import default_library
from foresight.plans.fetching import RELOCATION_RETRIES
from foresight.plans.transporting import transport
from foresight.projection import with_projected_task_tree
from foresight.projection_contract import ProjectionBackend, ProjectionJob, ProjectionRunResult
from foresight.projection_run import run_projection_job
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight.testing import (
    FakeKnowledge,
    FakeProcessModules,
    FakeProjection,
    FakeRemoteProjection,
    FakeWorld,
    make_fake_context,
)


def _choice_body(bound: Mapping[str, Any]) -> float:
    """Draws x from the run's rng and records it; in the real run returns the bound x."""
    ctx = current_context()
    x = bound["x"] if bound else ctx.random.random()
    run_task("choosing", lambda: None, parameters={"x": x})
    return float(x)


def _extract_x(tree: TaskTree, parent_path: str) -> dict[str, Any] | None:
    return {"x": tree.get(f"{parent_path}/choosing").parameters["x"]}


CHOOSE_X = Segment("choose-x")
LIBRARY = default_library().with_segment(CHOOSE_X.name, lambda arguments: _choice_body)
"""The default library with one more segment: what a user adds to project a new body."""


def test_picks_the_cheapest_successful_run() -> None:
    ctx, _ = make_fake_context(seed=7, library=LIBRARY)
    with use_context(ctx):
        run = run_task(
            "outer",
            lambda: with_projected_task_tree(
                ["x"],
                5,
                lambda t, p, s: _extract_x(t, p)["x"],
                CHOOSE_X,
                FakeProjection(library=LIBRARY),
                extract=_extract_x,
            ),
        )
    outcome, chosen = run.outcome, run.result()
    assert outcome is not None and run.projections == [outcome]
    costs = [r.cost for r in outcome.records]
    assert len(set(costs)) == 5  # every run sampled differently
    assert chosen == min(costs) and outcome.chosen_run == costs.index(min(costs))
    assert [r.tree.tree_id for r in outcome.records] == [f"projection/{i}" for i in range(5)]
    recorded = ctx.tree.get("outer/projecting").parameters
    assert recorded["chosen-run"] == outcome.chosen_run and [r["cost"] for r in recorded["runs"]] == costs
    assert ctx.tree.get("outer/choosing").parameters["x"] == chosen  # the real run, after projecting


def test_ties_go_to_the_first_run() -> None:
    ctx, _ = make_fake_context(seed=7, library=LIBRARY)
    with use_context(ctx):
        run = with_projected_task_tree(
            ["x"], 3, lambda t, p, s: 1.0, CHOOSE_X, FakeProjection(library=LIBRARY), extract=_extract_x
        )
    assert run.outcome is not None and run.outcome.chosen_run == 0


def test_transport_binds_the_chosen_parameters_in_the_real_run() -> None:
    ctx, pm = make_fake_context(seed=11, projection=FakeProjection(), runs=4)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success and len(result.runs) == 4
    ok = [r for r in result.runs if r.cost is not None]
    assert ok and result.chosen_run == min(ok, key=lambda r: r.cost).run_index
    chosen = result.chosen_parameters
    assert set(chosen) == {"fetch-robot-location", "arm", "grasp", "deliver-robot-location", "obj-target-location"}
    # The choice goes to the real run as soft constraints (``prefer``), not as hard ones.
    fetch = ctx.tree.get("transporting/fetching").description
    assert "arm" not in fetch and fetch["prefer"]["robot-location"] == chosen["fetch-robot-location"]
    assert (fetch["prefer"]["arm"], fetch["prefer"]["grasp"]) == (chosen["arm"], chosen["grasp"])
    deliver = ctx.tree.get("transporting/delivering").description
    assert deliver["prefer"]["robot-location"] == chosen["deliver-robot-location"]
    assert deliver["prefer"]["target"]["pose"] == chosen["obj-target-location"]
    assert result.parameters == chosen  # the suggestion worked in reality: nothing else was used
    # Sleepwalking: the real process modules moved only for the real tree's tasks.
    assert pm.count("navigate") == len(list(action_subtask(ctx.tree, "transporting", "navigating")))
    assert result.projection_time > 0 and result.inference_time >= 0


def test_all_runs_fail_then_the_real_run_is_unconstrained() -> None:
    ctx, _ = make_fake_context(seed=3, projection=FakeProjection(arm_reach=0.05), runs=3)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert [r.outcome for r in result.runs] == ["failed"] * 3
    assert all(r.failure == "object-unfetchable" and r.cost is None for r in result.runs)
    assert result.chosen_run is None and result.chosen_parameters == {}
    assert result.success
    fetch = ctx.tree.get("transporting/fetching").description
    assert "robot-location" not in fetch and "arm" not in fetch


def test_failed_suggestion_falls_back_to_online_reasoning() -> None:
    ctx, pm = make_fake_context(seed=11, projection=FakeProjection(), runs=2)
    pm.fail_grips = 2  # reality: the suggested grasp closes on nothing twice (one regrasp allowed)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success
    fetching = ctx.tree.get("transporting/fetching")
    assert fetching.status == "succeeded" and "transporting/fetching-2" not in ctx.tree
    # The same fetching relaxed the projected base pose (one relocation of its own budget).
    assert fetching.parameters["relocations"] == 1
    assert result.parameters["fetch-robot-location"] != result.chosen_parameters["fetch-robot-location"]


def _fetch_navigations(ctx: Any) -> int:
    return len(list(action_subtask(ctx.tree, "transporting/fetching", "navigating")))


@pytest.mark.parametrize("seed", [2, 9])
def test_equal_budgets_when_projection_predicts_nothing_useful(seed: int) -> None:
    """Reality reaches nothing, projection everything: both modes give up after the same attempts."""
    results = {}
    for runs in (0, 4):
        ctx, _ = make_fake_context(seed=seed, projection=FakeProjection(arm_reach=0.8), runs=runs, arm_reach=0.05)
        result = transport(ctx, "cup", search_location="counter", target_location="table")
        results[runs] = (result, _fetch_navigations(ctx), ctx.tree.get("transporting/fetching"))
    (base, base_navs, base_fetch), (proj, proj_navs, proj_fetch) = results[0], results[4]
    assert proj.chosen_parameters  # projection suggested something; reality could not use it
    assert base.failure is not None and proj.failure is not None
    assert base.failure.name == proj.failure.name == "object-unfetchable"
    assert base_navs == proj_navs == 1 + RELOCATION_RETRIES
    assert base_fetch.parameters["relocations"] == proj_fetch.parameters["relocations"] == RELOCATION_RETRIES
    assert "transporting/fetching-2" not in proj.tree


class BarrierProjection:
    """Every run's first navigation waits for all runs: passes only if runs are concurrent."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.barrier = threading.Barrier(workers, timeout=5)
        self.pms: dict[int, FakeProcessModules] = {}

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        barrier = self.barrier
        pm = FakeProcessModules(FakeWorld.from_belief(job.belief), grip_tolerance=0.05)
        navigate = pm.navigate

        def waiting_navigate(pose: Pose) -> Pose:
            if pm.count("navigate") == 0:
                barrier.wait()
            return navigate(pose)

        pm.navigate = waiting_navigate  # type: ignore[method-assign]
        self.pms[job.run_index] = pm
        return run_projection_job(job, default_library(), pm, FakeKnowledge(), record_events=True)


def test_concurrent_projected_runs_keep_separate_trees() -> None:
    projection = BarrierProjection(workers=3)
    assert isinstance(projection, ProjectionBackend)
    ctx, _ = make_fake_context(seed=5, projection=projection, runs=3)
    result = transport(ctx, "milk", search_location="counter", target_location="table")
    assert not projection.barrier.broken
    trees = [r.tree for r in result.runs]
    assert len({t.tree_id for t in trees}) == 3
    for i, tree in enumerate(trees):
        assert [r.path for r in tree.roots] == ["transporting"]
        assert [e["sequence"] for e in tree.events()] == list(range(len(tree.events())))
        assert {e["tree_id"] for e in tree.events()} == {f"projection/{i}"}
        navs = list(action_subtask(tree, "transporting", "navigating"))
        assert len(navs) == projection.pms[i].count("navigate")
    assert "transporting/projecting" in ctx.tree and "transporting/fetching" in ctx.tree


def _record_view(result) -> list[tuple[Any, ...]]:
    return [(r.outcome, r.failures, r.cost, r.parameters) for r in result.runs]


def test_remote_runs_project_the_same_as_in_process_runs() -> None:
    """The segment rebuilt from plain data on a 'worker' gives the runs the in-process body gives."""
    results = {}
    for name, projection in {"local": FakeProjection(workers=2), "remote": FakeRemoteProjection(workers=2)}.items():
        ctx, _ = make_fake_context(seed=5, projection=projection, runs=4, perception_noise=0.005)
        results[name] = transport(ctx, "milk", search_location="counter", target_location="table")
    local, remote = results["local"], results["remote"]
    assert remote.success and len(remote.runs) == 4
    assert _record_view(remote) == _record_view(local)
    assert remote.chosen_run == local.chosen_run and remote.chosen_parameters == local.chosen_parameters
    assert remote.parameters == local.parameters  # the real run used the same grounding


def test_remote_jobs_carry_the_segment_belief_and_tree_ids() -> None:
    projection = FakeRemoteProjection()
    ctx, _ = make_fake_context(seed=2, projection=projection, runs=3)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    jobs = sorted(projection.jobs, key=lambda j: j.run_index)
    assert [j.tree_id for j in jobs] == [r.tree.tree_id for r in result.runs] == [f"projection/{i}" for i in range(3)]
    assert {j.segment.name for j in jobs} == {"fetch-and-deliver"}
    assert len({j.seed for j in jobs}) == 3  # each run samples on its own
    assert all("cup-1" in j.belief.objects for j in jobs)  # the run starts from the belief after searching
    assert all(j.root_name == "transporting" for j in jobs)


def test_the_real_run_is_built_from_the_projected_segment() -> None:
    """Without a backend the segment still runs, once, for real: the body comes from the library."""
    ctx, _ = make_fake_context(seed=7, library=LIBRARY)
    with use_context(ctx):
        run = with_projected_task_tree(["x"], 3, lambda t, p, s: 1.0, CHOOSE_X, None, extract=_extract_x)
    assert run.projections == [] and run.failure is None
    assert ctx.tree.get("choosing").parameters["x"] == run.value
    plain, _ = make_fake_context(seed=7)  # the default library has no such segment
    with use_context(plain), pytest.raises(UnknownName, match="unknown plan segment 'choose-x'; known: fetch-and"):
        with_projected_task_tree(["x"], 3, lambda t, p, s: 1.0, CHOOSE_X, None, extract=_extract_x)


def test_unknown_segments_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown plan segment 'juggling'"):
        default_library().segment_body(Segment("juggling"))
    with pytest.raises(ValueError, match="needs designators"):
        default_library().segment_body(Segment("fetch-and-deliver", {"object": 3}))
