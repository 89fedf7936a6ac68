"""Two Foresight systems, in /robot1 and /robot2, on one ROS domain: each delivers its own goal.

Each system has its own pr2_motion, perception, executive and projection worker. Neither system's
nodes take part in the other's goals, clock or transforms: every name a node uses is in its own
namespace (``/rosout`` and ``/parameter_events`` are global by ROS convention), robot1's goal
comes from a client node in /robot1 and robot2's from the ``transport`` command with
``--ros-args -r __ns:=/robot2``. The sleepwalking rule holds in a namespace too: robot1's
projection touches none of robot1's real channels.
"""

from __future__ import annotations

import json
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from foresight_interfaces.action import Transport
from foresight_interfaces.msg import TaskTreeEvent
from foresight_ros.channels import TASK_TREE_TOPIC, TRANSPORT_ACTION, resolve
from foresight_ros.cli.demo import start_system
from foresight_ros.launcher import NodeSet, executable
from foresight_ros.recording import Recording, read_recording
from foresight_ros.system_nodes import SystemOptions, system_nodes
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from rclpy.action import ActionClient
from rclpy.node import Node
from spun import ParameterClient, SpunContext
from system import REAL_SERVICES, Client, RealChannelMonitor, wait_until

pytestmark = pytest.mark.system

ROBOTS = ("/robot1", "/robot2")
GLOBAL = {"/rosout", "/parameter_events"}
"""Names every ROS node shares whatever its namespace."""
SYSTEM = {"reality": "ideal", "candidate_order": "fixed"}
CONFIG = Path(__file__).resolve().parents[1] / "packages" / "foresight_ros" / "config" / "foresight.yaml"


def _names_by_node(node: Node, namespace: str) -> dict[str, set[str]]:
    """Every topic and service name each node of ``namespace`` publishes, subscribes to or serves."""
    names: dict[str, set[str]] = {}
    for name, ns in node.get_node_names_and_namespaces():
        if ns != namespace:
            continue
        used = set()
        for query in (
            node.get_publisher_names_and_types_by_node,
            node.get_subscriber_names_and_types_by_node,
            node.get_service_names_and_types_by_node,
        ):
            used |= {topic for topic, _ in query(name, ns)}
        names[name] = used
    return names


@pytest.fixture(scope="module")
def two_robots(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, object]]:
    """Both systems up; robot1's cup by a client in /robot1 and robot2's milk by the transport
    command at the same time; what each robot's task-tree topic and graph showed, and robot2's
    recording (read once the systems have stopped)."""
    log_dir = tmp_path_factory.mktemp("namespaces")
    data = _run_two_robots(log_dir)
    data["recording"] = read_recording(log_dir / "robot2_trees")
    yield data


def _run_two_robots(log_dir: Path) -> dict[str, object]:
    systems = {ns: NodeSet(log_dir / ns.strip("/")) for ns in ROBOTS}
    recordings = {"/robot1": None, "/robot2": log_dir / "robot2_trees"}
    with systems["/robot1"].running(), systems["/robot2"].running():
        for ns, nodes in systems.items():
            start_system(nodes, "breakfast", 1, 0, 2, namespace=ns, recording=recordings[ns], **SYSTEM)  # type: ignore[arg-type]
        client = Client("robot1_client", namespace="/robot1")
        observer = SpunContext("namespace_observer")  # in the root namespace: sees the whole graph
        try:
            trees: dict[str, list[TaskTreeEvent]] = {ns: [] for ns in ROBOTS}
            for ns in ROBOTS:
                observer.node.create_subscription(
                    TaskTreeEvent, resolve(TASK_TREE_TOPIC, ns), trees[ns].append, TASK_TREE_QOS
                )
            for ns in ROBOTS:
                probe = ActionClient(observer.node, Transport, resolve(TRANSPORT_ACTION, ns))
                # not destroyed: destroying a client while its node spins can break the executor
                assert probe.wait_for_server(timeout_sec=90.0), f"no executive in {ns}; logs in {log_dir}"
            monitor = RealChannelMonitor(client)
            monitor.wait_for_publishers(projection_publishers=1)
            args = [str(executable("transport")), "milk", "--to", "table", "--json", "--timeout", "300"]
            with open(log_dir / "transport_robot2.log", "wb") as log:
                cli = subprocess.Popen([*args, "--ros-args", "-r", "__ns:=/robot2"], stdout=subprocess.PIPE, stderr=log)
            try:
                cup = client.transport(object_type="cup", target_location="table", timeout=300.0)
                out, _ = cli.communicate(timeout=330)
            finally:
                if cli.poll() is None:
                    cli.kill()
                    cli.wait(10)
            graph = {ns: _names_by_node(observer.node, ns) for ns in ROBOTS}
            root_nodes = {name for name, ns in observer.node.get_node_names_and_namespaces() if ns == "/"}
            clocks = {t: observer.node.count_publishers(t) for t in ("/clock", "/robot1/clock", "/robot2/clock")}
            ids = {r.tree_id for r in cup.projection}
            assert wait_until(lambda: ids <= set(monitor.windows), 10.0), "robot1's projected trees were not seen"
            return {
                "cup": cup,
                "milk": (cli.returncode, out.decode()),
                "trees": trees,
                "graph": graph,
                "root_nodes": root_nodes,
                "clocks": clocks,
                "monitor": monitor,
            }
        finally:
            observer.close()
            client.close()


def test_each_robot_delivers_its_own_goal(two_robots: dict[str, object]) -> None:
    cup = two_robots["cup"]
    assert cup.success, cup.message  # type: ignore[attr-defined]
    code, out = two_robots["milk"]  # type: ignore[misc]
    assert code == 0, out
    assert json.loads(out[out.index("\n{") + 1 :])["success"] is True  # after its progress lines
    trees: dict[str, list[TaskTreeEvent]] = two_robots["trees"]  # type: ignore[assignment]
    for ns, obj in (("/robot1", "cup"), ("/robot2", "milk")):
        # One goal per executive: the real tree real/1, and it carried this robot's object only.
        assert {e.tree_id for e in trees[ns]} == {"real/1"}, ns
        roots = [e for e in trees[ns] if not e.parent_path]
        assert roots and all(obj in e.description_json for e in roots), (ns, [e.description_json for e in roots])


def test_neither_robot_uses_the_others_names_or_clock(two_robots: dict[str, object]) -> None:
    graph: dict[str, dict[str, set[str]]] = two_robots["graph"]  # type: ignore[assignment]
    for ns in ROBOTS:
        names = graph[ns]
        assert {"pr2_motion", "perception_stub", "projection_world_w0", "executive"} <= set(names), names
        for node, used in names.items():
            outside = sorted(n for n in used - GLOBAL if not n.startswith(ns + "/"))
            assert outside == [], f"{ns}/{node} uses {outside}"
    # Each robot's clock has one source, its own pr2_motion; nothing publishes the global /clock.
    assert two_robots["clocks"] == {"/clock": 0, "/robot1/clock": 1, "/robot2/clock": 1}
    # No Foresight node outside a namespace (the root may hold test clients of this process).
    foresight_nodes = set(graph["/robot1"]) | set(graph["/robot2"])
    assert two_robots["root_nodes"] & foresight_nodes == set(), two_robots["root_nodes"]


def test_no_sleepwalking_in_a_namespace(two_robots: dict[str, object]) -> None:
    """robot1's projected runs happened, and none of robot1's real channels was used while they ran."""
    monitor: RealChannelMonitor = two_robots["monitor"]  # type: ignore[assignment]
    assert "/robot1/clock" in monitor.topics and "/robot1/pr2/joint_states" in monitor.topics
    assert len(monitor.windows) >= 2, "robot1's projected runs' trees were not seen"
    seen = {name for name, _ in monitor.real}
    assert seen & {resolve(name, "/robot1") for name in REAL_SERVICES}, seen  # the real calls were watched
    assert all(name.startswith("/robot1/") for name in seen), seen
    assert monitor.during_projection() == []


def test_a_namespaced_recording_names_the_robots_topics(two_robots: dict[str, object]) -> None:
    """robot2's recorder (in /robot2) recorded robot2's trees, scenes and clock under /robot2 only."""
    rec: Recording = two_robots["recording"]  # type: ignore[assignment]
    assert "real/1" in rec.tree_ids() and rec.unreadable == {}
    topics = set(rec.topics)
    assert {"/robot2/executive/task_tree", "/robot2/projection/task_tree", "/robot2/reality/scene"} <= topics
    assert "/robot2/clock" in topics  # /clock remapped: the recorder's clock is robot2's
    assert all(t.startswith("/robot2/") for t in topics), sorted(topics)


def test_a_namespaced_node_reads_the_parameter_file_and_log_level(tmp_path: Path) -> None:
    """The shipped config's ``/**/executive`` section reaches /robot1/executive; the table's values
    override the file's; ``log_level`` debug makes it log at debug."""
    config = yaml.safe_load(CONFIG.read_text())
    config["/**/executive"]["ros__parameters"] |= {"request_timeout": 7.5, "projection_runs": 3}
    params_file = tmp_path / "foresight.yaml"
    params_file.write_text(yaml.safe_dump(config))
    options = SystemOptions(namespace="/robot1", params_file=str(params_file), log_level="debug")
    (executive,) = [n for n in system_nodes(options) if n.executable == "executive"]
    nodes = NodeSet(tmp_path / "logs")
    with nodes.running():
        process = nodes.launch(executive)
        caller = ParameterClient()
        try:
            assert caller.get("robot1/executive", "request_timeout") == 7.5  # the file's
            assert caller.get("robot1/executive", "projection_runs") == 4  # the table's, over the file's 3
            assert caller.get("robot1/executive", "localization_xy_sigma") == 0.01
        finally:
            caller.close()
    assert "[DEBUG]" in process.log_path.read_text(errors="replace")
