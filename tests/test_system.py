"""System tests: the real nodes as processes on a private ROS domain (see conftest.py)."""

from __future__ import annotations

import ipaddress
import math
import os
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from foresight_ros.launcher import NodeSet
from geometry_msgs.msg import PoseStamped
from system import Client, RealChannelMonitor, running_system, wait_until

pytestmark = pytest.mark.system

BREAKFAST = ["milk", "cup", "cereal", "bowl", "spoon"]


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[object, Client, RealChannelMonitor]]:
    log_dir = tmp_path_factory.mktemp("system")
    with running_system(log_dir, workers=2, projection_runs=4) as (nodes, client):
        monitor = RealChannelMonitor(client)
        monitor.wait_for_publishers(projection_publishers=2)
        yield nodes, client, monitor


@pytest.mark.parametrize(
    ("fields", "reason"),
    [
        ({"object_type": "teapot", "target_location": "table"}, "unknown object type"),
        ({"object_type": "milk", "target_location": ""}, "no target"),
        ({"object_type": "milk", "target_location": "roof"}, "unknown target location"),
        ({"object_type": "milk", "target_location": "table", "arm": "third"}, "unknown arm"),
    ],
)
def test_bad_goals_get_a_reason(system, fields, reason) -> None:
    _, client, _ = system
    result = client.transport(**fields)
    assert not result.success
    assert result.failure_type == "invalid-goal"
    assert reason in result.message


def test_a_clairvoyant_goal_without_a_reality_replica_is_refused_with_how_to_start_one(system) -> None:
    _, client, _ = system
    result = client.transport(object_type="milk", target_location="table", bound="clairvoyant")
    assert result.failure_type == "invalid-goal" and "reality_replica" in result.message, result.message


@pytest.mark.parametrize(("frame", "x", "reason"), [("map", math.nan, "NaN"), ("base_footprint", 1.0, "frame 'map'")])
def test_bad_target_pose_gets_a_reason(system, frame, x, reason) -> None:
    _, client, _ = system
    pose = PoseStamped()
    pose.header.frame_id = frame
    pose.pose.position.x = x
    result = client.transport(object_type="milk", target_location="table", target_pose=pose)
    assert result.failure_type == "invalid-goal" and reason in result.message


@pytest.mark.parametrize("object_type", BREAKFAST)
def test_transport_each_breakfast_object(system, object_type) -> None:
    _, client, monitor = system
    monitor.clear()  # judge this transport's traffic only, not an earlier test's
    result = client.transport(object_type=object_type, target_location="table")
    assert result.success, f"{object_type}: {result.failure_type}: {result.message}"
    assert len(result.projection) == 4
    assert any(r.chosen for r in result.projection)
    assert {kv.key for kv in result.parameters} >= {"arm", "grasp"}
    assert result.execution_time > 0.0
    # Sleepwalking: nothing on a real channel while any projected run was going on.
    assert monitor.windows, "no projected task tree was published"
    # ...and the monitor does see the real backends being asked (the check is not vacuous)
    assert "/pr2/move_arm" in {name for name, _ in monitor.real}
    assert monitor.during_projection() == []


def test_second_goal_while_one_runs_is_refused(system) -> None:
    _, client, _ = system
    from foresight_interfaces.action import Transport
    from foresight_ros.cli.action_client import send_goal

    first: list[object] = []
    running = threading.Event()

    def run() -> None:
        goal = Transport.Goal(object_type="cup", target_location="table", projection_runs=8)
        started = lambda _: running.set()  # noqa: E731 - the first feedback: the goal runs
        first.append(send_goal(client.node, Transport, "/executive/transport", goal, timeout=180, feedback=started))

    worker = threading.Thread(target=run)
    worker.start()
    assert running.wait(60), "the first goal sent no feedback"
    second = client.transport(object_type="milk", target_location="table")
    worker.join(180)
    assert second.failure_type == "executive-busy"
    assert first and first[0].failure_type != "executive-busy"  # type: ignore[attr-defined]


def test_cancel_mid_run(system) -> None:
    _, client, _ = system
    from foresight_interfaces.action import Transport
    from foresight_ros.cli.action_client import send_goal

    handles: list[object] = []
    result_box: list[Transport.Result] = []

    def run() -> None:
        result_box.append(
            send_goal(
                client.node,
                Transport,
                "/executive/transport",
                Transport.Goal(object_type="bowl", target_location="table", projection_runs=8),
                timeout=120,
                on_accepted=handles.append,
                feedback=lambda _: running.set(),
            )
        )

    running = threading.Event()
    worker = threading.Thread(target=run)
    worker.start()
    assert wait_until(lambda: bool(handles), 30) and running.wait(30)
    handles[0].cancel_goal_async()  # type: ignore[attr-defined]  (at the first progress: a transport takes ~1 s)
    worker.join(120)
    assert result_box and result_box[0].failure_type == "canceled"
    # ... and the executive keeps serving.
    assert client.transport(object_type="teapot", target_location="table").failure_type == "invalid-goal"


def _socket_addresses(pid: int, tables: tuple[str, ...] = ("udp", "tcp", "udp6", "tcp6")) -> list[str]:
    """Local IPv4/IPv6 addresses of every socket in ``tables`` the process holds (from /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    addresses = []
    for table in tables:
        for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[9] in inodes:
                host = fields[1].split(":")[0]
                raw = bytes.fromhex(host)
                if len(raw) == 4:
                    addresses.append(str(ipaddress.IPv4Address(raw[::-1])))
                else:
                    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
                    addresses.append(str(ipaddress.IPv6Address(words)))
    return addresses


def test_every_dds_socket_is_on_loopback(system, tmp_path: Path) -> None:
    """The shipped Fast DDS profile binds every socket to loopback (not only discovery): every node's,
    the recorder's and the viewer's (with its WebSocket server on port 0, any free port) too."""
    nodes, client, _ = system
    extra = NodeSet(tmp_path)
    with extra.running():
        extra.start("task_tree_recorder", ros_args=["-p", f"output:={tmp_path / 'trees.mcap'}"])
        extra.start("viewer", ros_args=["-p", "port:=0"])
        assert client.transport(object_type="cup", target_location="table", projection_runs=2).success
        # Both are up: subscribed to the task trees (DDS) and the viewer's WebSocket server listening.
        assert wait_until(lambda: client.node.count_subscribers("/executive/task_tree") >= 2, 60.0)
        assert wait_until(lambda: bool(_socket_addresses(extra.nodes[1].popen.pid, ("tcp", "tcp6"))), 30.0)
        pids = [n.popen.pid for n in nodes.nodes + extra.nodes] + [os.getpid()]
        _assert_on_loopback(pids)


def _assert_on_loopback(pids: list[int]) -> None:
    for pid in pids:
        addresses = _socket_addresses(pid)
        assert addresses, f"process {pid} holds no socket: not the DDS participant"
        outside = [
            a for a in addresses if not (ipaddress.ip_address(a).is_loopback or ipaddress.ip_address(a).is_multicast)
        ]
        assert outside == [], f"process {pid} binds {outside}"
