"""The evaluation-only bounds over ROS: a robot's goals never read ground truth; a goal with a bound does,
and the clairvoyant's choice is what reality then does."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
from foresight_ros.channels import GROUND_TRUTH_SERVICE, REALITY_GET_STATE_SERVICE, REPLICA_NAMESPACE
from system import Client, running_system

pytestmark = pytest.mark.system

SEGMENT_PHASES = ("fetching", "delivering")
"""The phases of the projected segment (fetch and deliver): searching comes before projection."""


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Client]:
    log_dir = tmp_path_factory.mktemp("bounds")
    with running_system(log_dir, workers=2, seed=3, reality_replica=True) as (_, client):
        yield client


def _reads_of_reality(client: Client) -> set[str]:
    """The executive's clients that could read what a robot cannot know."""
    names = {name for name, _ in client.node.get_client_names_and_types_by_node("executive", "/")}
    assert names, "the graph query sees the executive's clients"
    secret = {f"/{GROUND_TRUTH_SERVICE}", f"/{REALITY_GET_STATE_SERVICE}"}
    return {n for n in names if n in secret or n.startswith(f"/{REPLICA_NAMESPACE}/")}


def test_a_robots_goal_has_no_way_to_ground_truth(system: Client) -> None:
    result = system.transport(object_type="cup", target_location="table")
    assert result.success, result.message
    assert all(r.replay_failures == -1 for r in result.projection)
    assert _reads_of_reality(system) == set()


def test_the_clairvoyant_chooses_the_fewest_real_failures_and_reality_then_meets_them(system: Client) -> None:
    overruled = 0
    for object_type in ("milk", "cereal", "bowl", "spoon"):
        result = system.transport(object_type=object_type, target_location="table", bound="clairvoyant")
        replayed = [r for r in result.projection if r.success]
        assert replayed, f"{object_type}: no projection run succeeded ({result.message})"
        assert all(r.replay_failures >= 0 for r in replayed)
        assert all(r.replay_failures == -1 for r in result.projection if not r.success)
        chosen = [r for r in result.projection if r.chosen]
        assert len(chosen) == 1 and chosen[0].replay_failures == min(r.replay_failures for r in replayed)
        fewest = [r for r in replayed if r.replay_failures == chosen[0].replay_failures]
        assert not math.isnan(chosen[0].cost) and chosen[0].cost == min(r.cost for r in fewest)
        overruled += chosen[0].cost > min(r.cost for r in replayed)
        # The real run with the chosen parameters met exactly what its replay on the copy met.
        segment = [p for p in result.failure_phases if p in SEGMENT_PHASES]
        assert len(segment) == chosen[0].replay_failures, (object_type, result.failure_types, result.failure_phases)
    assert overruled, "no replay overruled the cost: the test would not see a clairvoyant that just takes the cheapest"
    reads = _reads_of_reality(system)
    assert f"/{REALITY_GET_STATE_SERVICE}" in reads and any(n.startswith(f"/{REPLICA_NAMESPACE}/") for n in reads)


def test_a_perfect_model_goal_projects_on_ground_truth(system: Client) -> None:
    result = system.transport(object_type="cup", target_location="counter", bound="perfect-model")
    assert result.success, result.message
    assert len(result.projection) == 4 and all(r.replay_failures == -1 for r in result.projection)
    assert f"/{GROUND_TRUTH_SERVICE}" in _reads_of_reality(system)
