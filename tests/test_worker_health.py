"""A dead or hung projection worker is routed around (issue 16): the goal proceeds, a cancel is prompt.

Workers are hung with SIGSTOP (a process that no longer answers, as a wedged or partitioned
worker would) and resumed at the end. The executive's request timeout is its default, 10 s.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import send_goal
from system import Client, running_system, wait_until

pytestmark = pytest.mark.system


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[dict[str, Any], Client]]:
    with running_system(tmp_path_factory.mktemp("health"), workers=2, projection_runs=4) as (nodes, client):
        workers = {n.name.rsplit("_", 1)[1]: n for n in nodes.nodes if n.name.startswith("projection_world")}
        try:
            yield workers, client
        finally:
            for worker in workers.values():
                worker.signal(signal.SIGCONT)


def test_a_hung_worker_is_taken_out_and_the_goal_succeeds_with_projection(system) -> None:
    workers, client = system
    workers["w1"].signal(signal.SIGSTOP)
    result = client.transport(object_type="cup", target_location="table", projection_runs=4)
    assert result.success, result.message
    assert len(result.projection) == 4 and any(r.chosen for r in result.projection)
    assert {r.worker for r in result.projection} == {"w0"}
    assert "without projection" not in result.message
    # The hung worker stays out of the pool: the next goal does not wait for it.
    started = time.monotonic()
    again = client.transport(object_type="milk", target_location="table", projection_runs=4)
    assert again.success and {r.worker for r in again.projection} == {"w0"}
    assert time.monotonic() - started < 10.0, "the next goal waited for the hung worker again"


def test_a_cancel_while_the_only_healthy_worker_hangs_ends_canceled_within_a_second(system) -> None:
    workers, client = system
    workers["w0"].signal(signal.SIGSTOP)  # w1 still hung and out of the pool
    handles: list[Any] = []
    results: list[Any] = []
    projecting = threading.Event()

    def feedback(f: Transport.Feedback) -> None:
        if f.phase == "projecting":
            projecting.set()

    def run() -> None:
        goal = Transport.Goal(object_type="cereal", target_location="table", projection_runs=4)
        results.append(
            send_goal(
                client.node,
                Transport,
                "/executive/transport",
                goal,
                timeout=60,
                on_accepted=handles.append,
                feedback=feedback,
            )
        )

    thread = threading.Thread(target=run)
    thread.start()
    assert projecting.wait(60), "the goal never started projecting"
    time.sleep(1.0)  # the run is now waiting on the hung worker
    asked = time.monotonic()
    handles[0].cancel_goal_async()
    assert wait_until(lambda: bool(results), 5.0)
    took = time.monotonic() - asked
    thread.join(10)
    assert results[0].failure_type == "canceled", results[0].message
    assert took < 1.0, f"the cancel took {took:.2f} s"


def test_a_killed_worker_is_routed_around(system) -> None:
    workers, client = system
    workers["w0"].signal(signal.SIGCONT)  # the cancel above released w0: it is in the pool again
    workers["w1"].signal(signal.SIGKILL)
    assert workers["w1"].wait(5.0) is not None
    result = client.transport(object_type="bowl", target_location="table", projection_runs=4)
    assert result.success, result.message
    assert "without projection" not in result.message
    assert {r.worker for r in result.projection} == {"w0"} and any(r.chosen for r in result.projection)


def test_with_no_healthy_worker_the_goal_runs_without_projection_and_says_so(system) -> None:
    workers, client = system
    workers["w0"].signal(signal.SIGSTOP)  # w1 is dead
    result = client.transport(object_type="spoon", target_location="table", projection_runs=4)
    assert result.success, result.message
    assert "without projection" in result.message and "no healthy projection worker" in result.message
    assert not any(r.chosen for r in result.projection)
