"""A projection worker's ghost queue stays bounded when its runs come back to back (it never idles)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from foresight.belief import BeliefState
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight_ros.scenes import ProjectionScene
from foresight_world.scenario import load_scenario
from rclpy.context import Context
from rclpy.node import Node
from spun import TEST_DOMAIN


@pytest.fixture
def scene() -> Iterator[ProjectionScene]:
    context = Context()
    rclpy.init(context=context, domain_id=TEST_DOMAIN)
    node = Node("projection_scene_test", context=context)  # never spun: its flush timer never fires
    try:
        yield ProjectionScene(node, "queue_test", load_scenario("breakfast"))
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def _job(index: int) -> ProjectionJob:
    return ProjectionJob(index % 4, f"projection/{index}", 0, BeliefState(), Segment("fetch-and-deliver", {}), "x")


def test_runs_back_to_back_are_sent_once_the_queue_is_full(scene: ProjectionScene) -> None:
    sent = 0
    for index in range(3 * ProjectionScene.MAX_QUEUED - 1):
        with scene.running():
            sent += scene.flush()  # a timer tick during a run
        scene.publish(_job(index), TaskTree(), None, [])
        sent += scene.flush()  # and right after it: not idle yet
        assert len(scene._queue) < ProjectionScene.MAX_QUEUED
    assert sent == 2 * ProjectionScene.MAX_QUEUED, "only full queues are sent while busy"
    assert scene.flush() == 0, "the rest waits for the worker to idle"
    assert scene.flush(force=True) == ProjectionScene.MAX_QUEUED - 1


def test_an_idle_worker_sends_a_short_queue(scene: ProjectionScene) -> None:
    scene.publish(_job(0), TaskTree(), None, [])
    assert scene.flush() == 0
    scene._last_run -= ProjectionScene.IDLE
    assert scene.flush() == 1 and not scene._queue
