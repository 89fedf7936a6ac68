"""A goal's start clears every worker's ghosts: the executive's side (RosProjection.new_goal)."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
from foresight_ros.channels import clear_scene_service
from foresight_ros.projection_client import CLEAR_WAIT, RosProjection
from rclpy.callback_groups import ReentrantCallbackGroup
from spun import SpunContext
from std_srvs.srv import Trigger


@pytest.fixture()
def spun() -> Iterator[SpunContext]:
    nodes = SpunContext(threads=4)
    try:
        yield nodes
    finally:
        nodes.close()


class _Worker:
    """A worker's clear_scene: counts the calls; ``hold`` keeps the answer back until released."""

    def __init__(self, spun: SpunContext, name: str, *, hold: bool = False) -> None:
        self.calls = 0
        self.release = threading.Event()
        if not hold:
            self.release.set()
        node = spun.add_node(f"clear_{name}")
        node.create_service(Trigger, clear_scene_service(name), self._clear, callback_group=ReentrantCallbackGroup())

    def _clear(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.calls += 1
        self.release.wait(10.0)
        response.success = True
        return response


def _projection(spun: SpunContext, workers: list[str]) -> RosProjection:
    node = spun.add_node("executive_side")
    projection = RosProjection(node, workers, timeout=5.0, callback_group=ReentrantCallbackGroup())
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not projection._clear_clients[workers[0]].service_is_ready():
        time.sleep(0.05)
    return projection


def test_every_worker_that_is_there_is_asked_and_its_run_waits_for_the_answer(spun: SpunContext) -> None:
    w0, w1 = _Worker(spun, "w0"), _Worker(spun, "w1")
    projection = _projection(spun, ["w0", "w1", "w9"])  # w9 was never started
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not projection._clear_clients["w1"].service_is_ready():
        time.sleep(0.05)
    projection.new_goal()
    assert set(projection._clearing) == {"w0", "w1"}, "a worker that is not there is not waited for"
    answered = {w: pending[1] for w, pending in projection._clearing.items()}
    projection._cleared("w0")  # right away: it waits for the answer
    assert answered["w0"].is_set()
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and w1.calls == 0:
        time.sleep(0.05)
    assert (w0.calls, w1.calls) == (1, 1), "also a worker the goal may never use is asked"
    projection._cleared("w1")
    assert answered["w1"].is_set() and projection._clearing == {}
    projection._cleared("w9")  # nothing pending: returns at once
    projection.new_goal()  # the next goal asks again
    projection._cleared("w0")
    assert w0.calls == 2


def test_a_worker_that_does_not_answer_delays_its_run_by_clear_wait(spun: SpunContext) -> None:
    silent = _Worker(spun, "w0", hold=True)
    projection = _projection(spun, ["w0"])
    projection.new_goal()
    started = time.monotonic()
    projection._cleared("w0")  # returns: the run goes on without the answer
    assert time.monotonic() - started >= CLEAR_WAIT - 0.05
    assert projection._clear_clients["w0"]._pending_requests == {}, "the unanswered request is dropped"
    silent.release.set()
