"""A projection worker's ghosts: the queue stays bounded when runs come back to back (it never idles),
a worker shows one projection at a time, and a new goal clears it."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import pytest
import rclpy
from foresight.belief import BeliefState
from foresight.geometry import Pose
from foresight.plans.transporting import transport
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight.testing import FakeProjection, make_fake_context
from foresight_ros.scenes import ProjectionScene, projection_key
from foresight_world.scenario import load_scenario
from foresight_world.scene import SceneFrame
from rclpy.context import Context
from rclpy.node import Node
from spun import TEST_DOMAIN
from visualization_msgs.msg import Marker, MarkerArray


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


class _Sent:
    """Stands in for the scene's publisher: keeps what goes out, and what a viewer would still show."""

    def __init__(self) -> None:
        self.messages: list[MarkerArray] = []
        self.live: dict[tuple[str, int], str] = {}
        """(namespace, id) → the marker's text, as RViz and Foxglove keep them (DELETEALL of "": all)."""

    def get_subscription_count(self) -> int:
        return 1  # a viewer: every scene goes out

    def publish(self, msg: MarkerArray) -> None:
        self.messages.append(msg)
        for m in msg.markers:
            if m.action == Marker.DELETEALL:
                self.live = {k: v for k, v in self.live.items() if m.ns and k[0] != m.ns}
            elif m.action == Marker.ADD:
                self.live[(m.ns, m.id)] = m.text

    def trees(self) -> set[str]:
        """The tree ids the live labels name."""
        return {line[5:] for text in self.live.values() for line in text.splitlines() if line.startswith("tree ")}


def _sent(scene: ProjectionScene) -> _Sent:
    sent = _Sent()
    scene._scene._publisher = sent  # type: ignore[assignment]
    return sent


def _run(scene: ProjectionScene, prefix: str, base: int, index: int) -> None:
    job = ProjectionJob(index, f"{prefix}/{index}", base + index, BeliefState(), Segment("fetch-and-deliver", {}), "x")
    scene.publish(job, TaskTree(job.tree_id), None, [SceneFrame(Pose((1.0, 2.0, 0.0)), {}, (), "end")])


def test_a_projection_replaces_every_ghost_of_the_worker(scene: ProjectionScene) -> None:
    """Four runs of one projection, then two of the next: only the two are left (before, runs 2 and 3 stayed)."""
    sent = _sent(scene)
    for index in range(4):
        _run(scene, "projection/1-1", 500, index)
    scene.flush(force=True)
    assert sent.trees() == {f"projection/1-1/{i}" for i in range(4)}
    for index in range(2):
        _run(scene, "projection/1-2", 900, index)
    scene.flush(force=True)
    assert sent.trees() == {"projection/1-2/0", "projection/1-2/1"}
    starts = [(msg.markers[0].action, msg.markers[0].ns) for msg in sent.messages]
    assert starts[0] == starts[4] == (Marker.DELETEALL, ""), "a projection's first run clears everything"
    assert all(m.action != Marker.DELETEALL for i in (1, 2, 3, 5) for m in sent.messages[i].markers), "no other clear"
    # A re-projection (same prefix, run indices going on, a new base seed) replaces them too.
    for index in (2, 3):
        _run(scene, "projection/1-2", 77, index)
    scene.flush(force=True)
    assert sent.trees() == {"projection/1-2/2", "projection/1-2/3"}


def test_a_new_goal_clears_the_ghosts_after_the_queued_runs(scene: ProjectionScene) -> None:
    sent = _sent(scene)
    for index in range(3):
        _run(scene, "projection/1-1", 500, index)
    scene.new_goal()
    assert scene.flush(force=True) == 4, "the queued runs still go out (a recording keeps them), then the clear"
    assert sent.live == {} and [(m.action, m.ns) for m in sent.messages[-1].markers] == [(Marker.DELETEALL, "")]
    scene.new_goal()
    scene.flush(force=True)
    assert len(sent.messages) == 4, "nothing shown since: no second clear"
    # After a reset the goal numbers and seeds repeat: the same projection key starts anew all the same.
    _run(scene, "projection/1-1", 500, 0)
    scene.flush(force=True)
    assert (sent.messages[-1].markers[0].action, sent.messages[-1].markers[0].ns) == (Marker.DELETEALL, "")
    assert sent.trees() == {"projection/1-1/0"}


def test_the_projection_key_tells_projections_apart_and_keeps_each_ones_runs_together() -> None:
    """The real projector's jobs (4 candidates x 2 belief samples, a re-projection): one key per projection."""
    backend = FakeProjection()
    ctx, pm = make_fake_context(seed=11, projection=backend, runs=4)
    ctx.projection = replace(ctx.projection, reprojections=2, rule="robust", belief_samples=2)
    pm.fail_grips = 2  # the projected grasp closes on nothing twice: a re-projection
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    projections = [result.projection, *result.reprojections]
    assert len(projections) >= 2
    by_run = {job.run_index: projection_key(job) for job in backend.jobs}
    keys = [{by_run[r.run_index] for r in outcome.records if r.run_index in by_run} for outcome in projections]
    assert all(len(k) == 1 for k in keys), keys
    assert len(set().union(*keys)) == len(projections)
    assert any(len(outcome.records) > 4 for outcome in projections), "no belief sample was projected"


def test_a_run_index_shown_again_starts_the_projection_anew(scene: ProjectionScene) -> None:
    """Cannot happen within one projection (its indices do not repeat); if it did, nothing stale would stay."""
    sent = _sent(scene)
    for index in (0, 1, 0):
        _run(scene, "projection/1-1", 500, index)
    scene.flush(force=True)
    assert [msg.markers[0].action == Marker.DELETEALL for msg in sent.messages] == [True, False, True]
    assert sent.trees() == {"projection/1-1/0"}
