"""Projection worlds with the true furniture of a belief (the perfect-model bound), and back to the map."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import pytest
from foresight.belief import BeliefState
from foresight.designators import a_location, an_action, an_object
from foresight.geometry import Pose
from foresight.introspection import fetch_and_deliver_parameters
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight_world.costmaps import costmap
from foresight_world.reality import build_world, reality_model
from foresight_world.scenario import load_scenario
from foresight_world.worker import ProjectionWorker
from foresight_world.world import World

REALITY_SEED = 2
"""A run of the stand-in whose map error changes the milk's projected runs (checked below)."""
JOB_SEEDS = (1, 4)


@pytest.fixture(scope="module")
def beliefs() -> tuple[BeliefState, BeliefState]:
    """The stand-in's true robot and objects, with the map's furniture and with the true furniture."""
    truth_world = build_world("breakfast", REALITY_SEED, reality_model("mismatch"))
    try:
        truth, furniture = truth_world.ground_truth(), truth_world.furniture_poses()
    finally:
        truth_world.close()
    on_map = BeliefState(truth.robot_pose, truth.joint_positions, dict(truth.objects), dict(truth.held))
    return on_map, replace(on_map, furniture=furniture)


@pytest.fixture
def worker() -> Iterator[ProjectionWorker]:
    w = ProjectionWorker("breakfast")
    yield w
    w.close()


def _milk_job(seed: int, belief: BeliefState) -> ProjectionJob:
    found = an_object(type="milk", name="milk-1", location=belief.objects["milk-1"].pose)
    action = an_action(type="transporting", object=an_object(type="milk"), target=a_location(on="table"))
    segment = Segment("fetch-and-deliver", {"object": found.to_data(), "action": action.to_data()})
    return ProjectionJob(0, f"projection/test/{seed}", seed, belief, segment, "transporting", action)


def _outcome(worker: ProjectionWorker, job: ProjectionJob) -> tuple[object, ...]:
    result = worker.project(job)
    tree = result.tree
    return (
        repr(result.failure),
        [(n.path, str(n.status), n.failure_type) for n in tree],
        fetch_and_deliver_parameters(tree, tree.roots[0].path),
    )


def _fresh(job: ProjectionJob, scenario: object = "breakfast") -> tuple[object, ...]:
    worker = ProjectionWorker(scenario)  # type: ignore[arg-type]
    try:
        return _outcome(worker, job)
    finally:
        worker.close()


def test_one_worker_alternating_map_and_true_furniture_answers_as_fresh_workers(
    worker: ProjectionWorker, beliefs: tuple[BeliefState, BeliefState]
) -> None:
    on_map, perfect = beliefs
    for seed in JOB_SEEDS:
        expected = {"map": _fresh(_milk_job(seed, on_map)), "true": _fresh(_milk_job(seed, perfect))}
        assert expected["map"] != expected["true"], f"seed {seed}: the map error should change the run"
        for label in ("map", "true", "map", "true", "map"):
            belief = on_map if label == "map" else perfect
            assert _outcome(worker, _milk_job(seed, belief)) == expected[label], f"seed {seed}, {label} furniture"


def test_true_furniture_projects_as_a_map_that_has_it(
    worker: ProjectionWorker, beliefs: tuple[BeliefState, BeliefState]
) -> None:
    """Moving the pieces for a run gives the runs of a world built with them where they are."""
    on_map, perfect = beliefs
    map_scenario = load_scenario("breakfast")
    true_map = replace(
        map_scenario,
        furniture=tuple(
            replace(f, position=perfect.furniture[f.name].position, yaw=perfect.furniture[f.name].yaw)
            for f in map_scenario.furniture
        ),
    )
    for seed in JOB_SEEDS:
        _outcome(worker, _milk_job(seed, on_map))  # the worker served a map run before
        moved = _outcome(worker, _milk_job(seed, perfect))
        built = _fresh(_milk_job(seed, on_map), true_map)
        assert moved[:2] == built[:2]
        assert moved[2] == built[2]


def test_the_map_comes_back_bit_for_bit(empty_world: World, beliefs: tuple[BeliefState, BeliefState]) -> None:
    _, perfect = beliefs
    w = empty_world
    map_poses, map_scenario = w.furniture_poses(), w.scenario
    target = perfect.objects["milk-1"].pose
    map_cells = costmap(w.scenario, target, "reach")
    w.show_furniture(perfect.furniture)
    assert w.furniture_poses() != map_poses
    assert w.furniture_pose("counter").position[:2] == pytest.approx(perfect.furniture["counter"].position[:2])
    assert w.scenario.furniture_named("counter").position == perfect.furniture["counter"].position
    true_cells = costmap(w.scenario, target, "reach")
    assert true_cells is not map_cells and len(true_cells[0]) != len(map_cells[0])
    w.show_furniture({})
    assert w.furniture_poses() == map_poses
    assert w.scenario == map_scenario
    assert costmap(w.scenario, target, "reach") is map_cells  # the map's cached cells serve it again
    w.show_furniture(perfect.furniture)
    assert costmap(w.scenario, target, "reach") is true_cells


def test_a_belief_without_furniture_leaves_a_moved_world_alone_only_if_nothing_was_shown(empty_world: World) -> None:
    """Worlds whose furniture is moved otherwise (the perception stub's copy of reality) keep it."""
    w = empty_world
    moved = Pose.from_xy_yaw(0.95, 3.72, 0.01, 0.45)
    w.set_furniture_pose("counter", moved)
    w.apply_belief(BeliefState(robot_pose=w.base_pose()))
    assert w.furniture_pose("counter").position == pytest.approx(moved.position)


def test_a_piece_at_its_map_pose_is_not_moved_and_an_unknown_piece_is_refused(empty_world: World) -> None:
    w = empty_world
    before, scenario = w.furniture_poses(), w.scenario
    w.show_furniture({"table": before["table"]})
    assert w.furniture_poses() == before
    ideal = build_world("breakfast", REALITY_SEED, reality_model("ideal"))  # no map error: the map's poses
    try:
        w.show_furniture(ideal.furniture_poses())
    finally:
        ideal.close()
    assert w.furniture_poses() == before and w.scenario is scenario
    with pytest.raises(ValueError, match="no furniture 'sofa'"):
        w.show_furniture({"sofa": Pose(), "table": Pose.from_xy_yaw(0.5, 1.6, 0.0, 0.37)})
    with pytest.raises(ValueError, match="not finite"):
        w.show_furniture({"table": Pose.from_xy_yaw(0.5, 1.6, 0.0, 0.37), "counter": Pose((math.nan, 3.7, 0.45))})
    assert w.furniture_poses() == before
