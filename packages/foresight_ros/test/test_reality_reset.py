"""pr2_motion and perception_stub as processes: the localization estimate, the true furniture, resets."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from typing import Any

import pytest
from foresight.geometry import Pose
from foresight_interfaces.srv import Detect, GroundTruth, LookAt, Navigate, Reset
from foresight_ros.conversions import (
    belief_from_msg,
    furniture_from_msgs,
    pose_from_msg,
    pose_from_stamped,
    pose_to_point_stamped,
    pose_to_stamped,
)
from foresight_ros.launcher import NodeSet
from foresight_ros.nodes.pr2_motion import LATCHED
from foresight_world.scenario import load_scenario
from geometry_msgs.msg import PoseStamped
from spun import SpunContext
from system import wait_until

PICK_BASE = Pose.from_xy_yaw(1.05, 2.99, math.pi / 2)  # faces the breakfast counter
SCENARIO = load_scenario("breakfast")


class _Client(SpunContext):
    """A test-side node that hears the base pose; every call is bounded by a deadline."""

    def __init__(self) -> None:
        super().__init__("reality_reset_test")
        self.base_poses: list[PoseStamped] = []
        self.node.create_subscription(PoseStamped, "/pr2/base_pose", self.base_poses.append, LATCHED)

    def truth(self, attempts: int = 1) -> GroundTruth.Response:
        return self.call(GroundTruth, "/reality/get_ground_truth", GroundTruth.Request(), attempts=attempts)

    def reset(self, service: str = "/reality/reset", **fields: Any) -> Reset.Response:
        return self.call(Reset, service, Reset.Request(**fields))

    def navigate(self, pose: Pose) -> Navigate.Response:
        response = self.call(Navigate, "/pr2/navigate", Navigate.Request(goal=pose_to_stamped(pose)))
        assert response.outcome.success, response.outcome.message
        return response


@pytest.fixture()
def client() -> Iterator[_Client]:
    c = _Client()
    try:
        yield c
    finally:
        c.close()


def _pr2_motion(nodes: NodeSet, name: str, **params: object) -> Any:
    args = [a for k, v in params.items() for a in ("-p", f"{k}:={v}")]
    return nodes.start("pr2_motion", name=name, ros_args=args)


def _same(a: Pose, b: Pose, tol: float = 1e-9) -> bool:
    return a.distance_to(b) <= tol and a.angle_to(b) <= max(tol, 1e-6)


def _state(answer: GroundTruth.Response) -> tuple:
    """Everything the stand-in says about the world, comparable."""
    truth = belief_from_msg(answer.truth)
    return (
        truth.robot_pose,
        tuple(sorted((k, round(v, 12)) for k, v in truth.joint_positions.items())),
        tuple(sorted((n, o.pose) for n, o in truth.objects.items())),
        pose_from_msg(answer.estimated_robot_pose),
        tuple(furniture_from_msgs(answer.furniture).items()),
        (answer.truth.stamp.sec, answer.truth.stamp.nanosec),
    )


def _stop(nodes: NodeSet, process: Any) -> None:
    process.signal(2)
    if process.wait(5.0) is None:
        process.signal(9)
        process.wait(5.0)
    nodes.nodes.remove(process)


def test_base_pose_is_the_estimate_and_furniture_is_off_the_map(nodes: NodeSet, client: _Client):
    _pr2_motion(nodes, "pr2_motion", seed=3)
    answer = client.truth()
    furniture = furniture_from_msgs(answer.furniture)
    assert set(furniture) == {f.name for f in SCENARIO.furniture}
    offsets = [math.dist(furniture[f.name].position[:2], f.position[:2]) for f in SCENARIO.furniture]
    assert max(offsets) < 0.1 and sum(o > 1e-4 for o in offsets) >= len(offsets) - 1
    reached = pose_from_stamped(client.navigate(PICK_BASE).reached)
    answer = client.truth()
    estimate, true = pose_from_msg(answer.estimated_robot_pose), pose_from_msg(answer.truth.robot_pose)
    assert _same(reached, estimate)
    assert 1e-4 < estimate.distance_to(true) < 0.06
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and not (
        client.base_poses and _same(pose_from_stamped(client.base_poses[-1]), estimate, 1e-7)
    ):
        time.sleep(0.05)
    assert client.base_poses and _same(pose_from_stamped(client.base_poses[-1]), estimate, 1e-7)


def test_a_reset_gives_the_truth_of_a_fresh_node(nodes: NodeSet, client: _Client):
    layout = 1 if _has_layouts() else -1
    first = _pr2_motion(nodes, "pr2_motion_used", seed=3)
    before = _state(client.truth())
    client.navigate(PICK_BASE)  # a used run: moved, clock advanced
    answer = client.reset(seed=5, layout_seed=layout)
    assert answer.success, answer.message
    after_reset = _state(client.truth())
    assert after_reset[-1] == (0, 0)  # the clock is back at 0
    assert after_reset[4] != before[4]  # another seed: another map error
    if layout >= 0:
        assert after_reset[2] != before[2]  # another layout
    moved_after_reset = pose_from_stamped(client.navigate(PICK_BASE).reached)
    _stop(nodes, first)
    heard = len(client.base_poses)
    _pr2_motion(nodes, "pr2_motion_fresh", seed=5, layout_seed=layout)
    # wait_for_service may still see the stopped node: a request sent before the fresh node is
    # discovered goes to no live server and is never answered (seen once in the fresh-clone loop).
    # The fresh node's latched start pose (its clock starts at 0) shows it has been discovered,
    # and the first read is retried in case its service was discovered a moment later.
    fresh = lambda: any(p.header.stamp.sec == p.header.stamp.nanosec == 0 for p in client.base_poses[heard:])  # noqa: E731
    assert wait_until(fresh, 60.0), "the fresh pr2_motion was never heard"
    assert _state(client.truth(attempts=3)) == after_reset
    assert _same(pose_from_stamped(client.navigate(PICK_BASE).reached), moved_after_reset)


def test_bad_resets_are_refused_and_the_node_serves_on(nodes: NodeSet, client: _Client):
    _pr2_motion(nodes, "pr2_motion", seed=3)
    before = _state(client.truth())
    for fields in ({"scenario": "no-such-kitchen"}, {"reality": "perfect"}, {"seed": -1}, {"layout_seed": -2}):
        answer = client.reset(**fields)
        assert not answer.success and answer.message, fields
    assert _state(client.truth()) == before
    client.navigate(PICK_BASE)
    # The ideal reality: the map is true, the estimate is the truth, the goal is reached exactly.
    assert client.reset(seed=3, reality="ideal").success
    answer = client.truth()
    for f in SCENARIO.furniture:
        true = furniture_from_msgs(answer.furniture)[f.name]
        assert _same(true, Pose.from_xy_yaw(f.position[0], f.position[1], f.yaw, f.position[2]), 1e-6)
    reached = pose_from_stamped(client.navigate(PICK_BASE).reached)
    assert _same(reached, pose_from_msg(client.truth().truth.robot_pose)) and _same(reached, PICK_BASE, 1e-6)


def test_perception_sees_through_the_estimate_and_resets(nodes: NodeSet, client: _Client):
    _pr2_motion(nodes, "pr2_motion", seed=2)
    nodes.start("perception_stub", ros_args=["-p", "seed:=0", "-p", "reality:=ideal"])
    client.navigate(PICK_BASE)
    cereal = SCENARIO.object("cereal-1").pose
    look = client.call(LookAt, "/pr2/look_at", LookAt.Request(target=pose_to_point_stamped(cereal)))
    assert look.outcome.success, look.outcome.message

    def detect() -> list[tuple[str, Pose]]:
        response = client.call(Detect, "/perception/detect", Detect.Request(object_type=""))
        assert response.outcome.success, response.outcome.message
        return sorted((d.name, pose_from_msg(d.pose)) for d in response.detections)

    found = detect()
    assert found
    answer = client.truth()
    truth = belief_from_msg(answer.truth)
    correction = pose_from_msg(answer.estimated_robot_pose).compose(truth.robot_pose.inverse())
    for name, pose in found:  # no perception noise: exactly estimate · true_base⁻¹ · true_object
        assert _same(pose, correction.compose(truth.objects[name].pose), 1e-6)
        assert pose.distance_to(truth.objects[name].pose) > 1e-4
    assert not client.reset("/perception/reset", reality="perfect").success
    assert detect() == found  # still serving, still ideal
    runs = []
    for _ in range(2):  # the same seed after a reset: the same noise
        answer = client.reset("/perception/reset", seed=4, reality="noise")
        assert answer.success, answer.message
        runs.append([detect(), detect()])
    assert runs[0] == runs[1] and runs[0][0] != found


def _has_layouts() -> bool:
    try:
        from foresight_world.layouts import random_layout  # noqa: F401
    except ImportError:
        return False
    return True
