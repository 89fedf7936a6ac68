"""Online projection over parallel projection_world workers (issue 6), with the real nodes.

The breakfast cup stands where the plan's first groundings in knowledge order (``candidate_order``
fixed: left arm, back grasp, the first sampled base) fail on it. These tests show the mechanism,
so reality is ``ideal`` (no noise, no mismatch): what projection predicts then happens. How much projection helps
when reality differs from the model is the benchmark's question (docs/results.md).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from foresight.task_tree import TaskTree
from foresight_interfaces.action import Transport
from foresight_world.scenario import scenario_path
from system import Client, RealChannelMonitor, running_system, wait_until

pytestmark = pytest.mark.system

MECHANISM = {"reality": "ideal", "candidate_order": "fixed"}
"""A reality equal to the model and knowledge-order candidates: each outcome is determined."""


def _values(pairs: Any) -> dict[str, Any]:
    return {kv.key: json.loads(kv.value) for kv in pairs}


def _runs(result: Transport.Result) -> list[tuple[Any, ...]]:
    """What each projection run came to: outcome, failures, cost and parameters."""
    # A failed run's cost is NaN, which equals nothing: compare it as None.
    return [
        (r.run, r.success, list(r.failures), None if math.isnan(r.cost) else r.cost, _values(r.parameters))
        for r in result.projection
    ]


@pytest.fixture(scope="module")
def projected_cup(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Transport.Result, RealChannelMonitor]]:
    """The cup transported with 4 projection runs on 2 workers, watched on every real channel.

    The system is stopped before the tests look at it, so they may start systems of their own.
    """
    with running_system(tmp_path_factory.mktemp("projected"), workers=2, projection_runs=4, seed=0, **MECHANISM) as (
        _,
        client,
    ):
        monitor = RealChannelMonitor(client)
        monitor.wait_for_publishers(projection_publishers=2)
        result = client.transport(object_type="cup", target_location="table")
        ids = {r.tree_id for r in result.projection}
        assert wait_until(lambda: ids <= set(monitor.windows), 10.0), "projected trees missing on /projection/task_tree"
    yield result, monitor


def _transport_cup(log_dir: Path, **system: Any) -> Transport.Result:
    with running_system(log_dir, seed=0, **MECHANISM, **system) as (_, client):
        return client.transport(object_type="cup", target_location="table")


def test_default_groundings_fail_on_the_cup(tmp_path: Path) -> None:
    result = _transport_cup(tmp_path, workers=1, projection_runs=0)
    assert result.success, result.message
    assert not result.projection
    assert result.failures >= 1, "the first default grounding was expected to fail on the cup"


def test_projection_chooses_the_grounding_that_succeeds_in_reality(projected_cup) -> None:
    """Without projection the first groundings fail on the cup (test above); the projected choice does not."""
    result, _ = projected_cup
    assert result.success, result.message
    chosen = [r for r in result.projection if r.chosen]
    assert len(chosen) == 1 and chosen[0].success
    params, picked = _values(result.parameters), _values(chosen[0].parameters)
    # Real execution used the chosen run's parameters and, reality being the model, succeeded at the first try.
    assert params == picked
    assert result.failures == 0, list(result.failure_types)
    # Every candidate is reported with its outcome and cost, not only the winner; some runs failed.
    assert len(result.projection) == 4 and not all(r.success for r in result.projection)
    assert all((r.cost == r.cost) == r.success for r in result.projection)  # NaN cost exactly for failed runs
    assert chosen[0].cost == min(r.cost for r in result.projection if r.success)
    assert result.projection_time > 0.0 and result.inference_time > 0.0


def test_parallel_workers_keep_independent_worlds_and_trees(projected_cup, tmp_path: Path) -> None:
    result, monitor = projected_cup
    assert {r.worker for r in result.projection} == {"w0", "w1"}
    ids = [r.tree_id for r in result.projection]
    assert len(set(ids)) == 4
    # Each run's tree was published on /projection/task_tree by its worker, rooted in its own run.
    for run in result.projection:
        tree = TaskTree.from_events(monitor.projection_events[run.tree_id])
        assert tree.roots[0].parameters["projection-run"] == run.run
        assert (tree.roots[0].status == "succeeded") == run.success
    # The same goal on one worker, run after run, projects exactly the same: no run saw another's world.
    alone = _transport_cup(tmp_path, workers=1, projection_runs=4)
    assert {r.worker for r in alone.projection} == {"w0"}
    assert _runs(alone) == _runs(result)


def test_no_sleepwalking_with_several_workers(projected_cup) -> None:
    _, monitor = projected_cup
    assert len(monitor.windows) >= 4, "the projected runs' trees were not seen"
    assert monitor.during_projection() == []


def test_when_every_run_fails_the_real_run_reasons_online(tmp_path: Path) -> None:
    """Workers whose map has a glass wall in front of the counter cannot fetch anything."""
    scenario = yaml.safe_load(scenario_path("breakfast").read_text())
    scenario["furniture"].append(
        {"name": "glass-wall", "size": [1.8, 0.02, 2.0], "position": [0.9, 3.33, 1.0], "color": [0.8, 0.9, 1, 0.3]}
    )
    blocked = tmp_path / "breakfast_glass_wall.yaml"
    blocked.write_text(yaml.safe_dump(scenario))
    result = _transport_cup(tmp_path, workers=2, projection_runs=3, worker_scenario=str(blocked))
    assert len(result.projection) == 3
    assert not any(r.success or r.chosen for r in result.projection)
    assert result.success, result.message  # reality has no glass wall: online reasoning finds a way
    assert {"arm", "grasp"} <= set(_values(result.parameters))


def test_runs_report_wall_and_worker_time(projected_cup) -> None:
    """The Transport result carries per-run wall and worker times (the benchmark's figures)."""
    result, _ = projected_cup
    for run in result.projection:
        assert 0.0 < run.worker_time <= run.wall_time


def test_a_worker_names_what_it_cannot_project(tmp_path: Path) -> None:
    from foresight_interfaces.srv import Project
    from foresight_ros.process_module_client import call_service

    with running_system(tmp_path, workers=1, projection_runs=1, seed=0) as (_, client):
        service = client.node.create_client(Project, "/projection/w0/project")
        answer = call_service(service, Project.Request(segment="juggling", root_name="x", tree_id="t"), 30.0)
        assert "unknown plan segment 'juggling'" in answer.error
        assert _client_still_served(client)


def _client_still_served(client: Client) -> bool:
    return client.transport(object_type="teapot", target_location="table").failure_type == "invalid-goal"
