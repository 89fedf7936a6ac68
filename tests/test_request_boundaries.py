"""No request ends a node: malformed motion and perception requests are refused with a reason (issue 16).

The real-side nodes run as processes; each malformed request must be answered with an
``invalid-request`` outcome, and the node must then serve a normal request.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest
from foresight_interfaces.srv import Detect, Gripper, LookAt, MoveArm, MoveTorso, Navigate
from foresight_ros.launcher import NodeSet
from foresight_ros.process_module_client import call_service
from geometry_msgs.msg import Point, PointStamped, Pose, PoseStamped, Quaternion
from std_msgs.msg import Header
from system import Client

pytestmark = pytest.mark.system

MAP = Header(frame_id="map")


def _stamped(x: float, y: float, z: float = 0.0, q: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0), frame: str = "map"):
    return PoseStamped(
        header=Header(frame_id=frame),
        pose=Pose(position=Point(x=x, y=y, z=z), orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])),
    )


INF, NAN = math.inf, math.nan

MALFORMED: list[tuple[str, Any, Any]] = [
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(INF, 1.0))),
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(1e308, 1.0))),
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(NAN, 1.0))),
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(1.0, 1.0, q=(0.0, 0.0, 0.0, 0.0)))),
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(1.0, 1.0, frame="odom"))),
    ("/pr2/move_torso", MoveTorso, MoveTorso.Request(height=NAN)),
    ("/pr2/move_torso", MoveTorso, MoveTorso.Request(height=-5.0)),
    ("/pr2/look_at", LookAt, LookAt.Request(target=PointStamped(header=MAP, point=Point(x=INF)))),
    ("/pr2/look_at", LookAt, LookAt.Request(target=PointStamped(header=Header(frame_id="x"), point=Point(x=1.0)))),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="third", configuration="park")),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="left")),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="left", configuration="dance")),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="left", waypoints=[_stamped(NAN, 0.0, 1.0)])),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="left", waypoints=[_stamped(1.0, 0.0, 1.0)] * 65)),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="left", command=7, opening=0.05)),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="left", command=Gripper.Request.OPEN, opening=NAN)),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="left", command=Gripper.Request.OPEN, opening=3.0)),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="left", command=Gripper.Request.GRIP, effort=-1.0)),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="", command=Gripper.Request.GRIP, effort=10.0)),
    ("/perception/detect", Detect, Detect.Request(object_type="x" * 1_000_000)),
    ("/perception/detect", Detect, Detect.Request(object_type="milk\x1b[2J")),
]

NORMAL: list[tuple[str, Any, Any]] = [
    ("/pr2/move_torso", MoveTorso, MoveTorso.Request(height=0.2)),
    ("/pr2/navigate", Navigate, Navigate.Request(goal=_stamped(2.2, 1.8, q=(0.0, 0.0, 0.7071068, 0.7071068)))),
    ("/pr2/look_at", LookAt, LookAt.Request(target=PointStamped(header=MAP, point=Point(x=1.0, y=3.6, z=0.95)))),
    ("/pr2/move_arm", MoveArm, MoveArm.Request(arm="left", configuration="park")),
    ("/pr2/gripper", Gripper, Gripper.Request(arm="left", command=Gripper.Request.OPEN, opening=0.05)),
    ("/perception/detect", Detect, Detect.Request(object_type="")),
]


@pytest.fixture(scope="module")
def real_side(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[NodeSet, Client]]:
    nodes = NodeSet(tmp_path_factory.mktemp("boundaries"))
    with nodes.running():
        nodes.start("pr2_motion", ros_args=["-p", "scenario:=breakfast"])
        nodes.start("perception_stub", ros_args=["-p", "scenario:=breakfast"])
        nodes.start("projection_world", ros_args=["-p", "scenario:=breakfast", "-p", "worker:=w0"])
        client = Client("boundary_client")
        try:
            yield nodes, client
        finally:
            client.close()


def _call(client: Client, service: str, srv: Any, request: Any) -> Any:
    ros_client = client.node.create_client(srv, service)
    try:
        return call_service(ros_client, request, timeout=20.0)
    finally:
        client.node.destroy_client(ros_client)


@pytest.mark.parametrize(
    ("service", "srv", "request_msg"), MALFORMED, ids=[f"{m[0]}-{i}" for i, m in enumerate(MALFORMED)]
)
def test_malformed_request_is_refused_and_the_node_serves_on(real_side, service, srv, request_msg) -> None:
    nodes, client = real_side
    response = _call(client, service, srv, request_msg)
    assert not response.outcome.success
    assert response.outcome.failure_type == "invalid-request", response.outcome.message
    assert len(response.outcome.message) < 300
    normal = next(n for n in NORMAL if n[0] == service)
    assert _call(client, *normal).outcome.success
    assert not nodes.dead(), [n.name for n in nodes.dead()]


def test_normal_requests_after_all_malformed_ones(real_side) -> None:
    nodes, client = real_side
    for service, srv, request in NORMAL:
        outcome = _call(client, service, srv, request).outcome
        assert outcome.success, f"{service}: {outcome.failure_type} {outcome.message}"
    assert not nodes.dead()


def test_a_projection_worker_refuses_a_nonsense_belief_and_serves_on(real_side) -> None:
    from foresight.belief import BeliefState, ObjectBelief
    from foresight.designators import a_location, an_action, an_object
    from foresight.geometry import Pose as DomainPose
    from foresight.projection_contract import ProjectionJob
    from foresight.segments import Segment
    from foresight_interfaces.srv import Project
    from foresight_ros.conversions import job_to_request

    nodes, client = real_side
    cup = DomainPose.from_xy_yaw(0.72, 3.52, 0.0, z=0.95)
    found = an_object(type="cup", name="cup-1", location=cup)
    action = an_action(type="transporting", object=an_object(type="cup"), target=a_location(on="table"))
    segment = Segment("fetch-and-deliver", {"object": found.to_data(), "action": action.to_data()})
    good = BeliefState(
        robot_pose=DomainPose.from_xy_yaw(2.2, 1.6, 1.57), objects={"cup-1": ObjectBelief("cup-1", "cup", cup)}
    )
    bad = BeliefState(robot_pose=DomainPose((math.nan, 1.6, 0.0)), joint_positions={"torso_lift_joint": 1e9})
    for belief, refused in ((bad, True), (good, False)):
        job = ProjectionJob(0, "projection/t/0", 7, belief, segment, "transporting", action)
        answer = _call(client, "/projection/w0/project", Project, job_to_request(job))
        assert bool(answer.error) == refused, answer.error
    assert not nodes.dead()
