"""The reality replica over ROS: a copy answers every later motion and detection as reality does,
reading reality's state changes nothing there, only a replica takes a state, and the replica stays
off the real channels."""

from __future__ import annotations

import contextlib
import json
import statistics
import time
from collections.abc import Iterator
from typing import Any

import pytest
from foresight.belief import BeliefState
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.failures import PlanFailure
from foresight.geometry import Pose
from foresight.plans import default_library
from foresight.plans.transporting import transport
from foresight_interfaces.srv import BackendState
from foresight_ros.channels import (
    PERCEPTION_GET_STATE_SERVICE,
    PERCEPTION_RUN_TOPIC,
    PERCEPTION_SET_STATE_SERVICE,
    REAL,
    REALITY_GET_STATE_SERVICE,
    REALITY_RUN_TOPIC,
    REALITY_SET_STATE_SERVICE,
    REPLICA_NAMESPACE,
    replica_name,
)
from foresight_ros.launcher import NodeSet
from foresight_ros.process_module_client import MOTION, PERCEPTION, BackendUnavailable, RosProcessModules
from foresight_ros.reality_replica import ReplicaCopyRefused, RosRealityReplica
from foresight_ros.system_nodes import SystemOptions, system_nodes
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.world import World
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.qos import qos_profile_system_default
from spun import SpunContext
from std_msgs.msg import String
from system import REAL_TOPICS, wait_until

pytestmark = pytest.mark.system

TIMEOUT = 60.0
BACKENDS = ("pr2_motion", "perception_stub")
Answer = tuple[str, tuple[Any, ...], str, float, float]
"""A call, what it answered (its result or failure), the robot time it took and the state stamp after it."""


class _Recording:
    """Process modules that keep every call with its answer, to send the same calls elsewhere."""

    def __init__(self, modules: RosProcessModules) -> None:
        self.modules = modules
        self.answers: list[Answer] = []

    def __getattr__(self, name: str) -> Any:
        def call(*args: Any) -> Any:
            before = self.modules.robot_time
            try:
                out = getattr(self.modules, name)(*args)
            except PlanFailure as failure:
                self._keep(name, args, f"{failure.name}: {failure.message}", before)
                raise
            self._keep(name, args, repr(out), before)
            return out

        return call

    def _keep(self, name: str, args: tuple[Any, ...], answer: str, before: float) -> None:
        self.answers.append((name, args, answer, self.modules.robot_time - before, self.modules.state_stamp))


def _fetch(recording: _Recording, state: dict[str, Any], objects: tuple[str, ...]) -> None:
    """The transport plan for ``objects`` on ``recording``'s backend (its belief starts from the state's estimate)."""
    joints = {str(k): float(v) for k, v in state["state"]["joints"].items()}
    for name in objects:
        belief_world = World("breakfast", objects=False)
        belief = BeliefState(robot_pose=Pose.from_data(state["state"]["estimate"]), joint_positions=joints)
        ctx = PlanContext(
            PlanDependencies(recording, GeometricKnowledge(belief_world), default_library()),  # type: ignore[arg-type]
            belief=BeliefHolder(belief),
            seed=7,
            projection=ProjectionSettings(None, runs=0),
        )
        try:
            transport(ctx, name, target_location="table")
        except PlanFailure:
            pass  # a high-level failure is an outcome like any other
        finally:
            belief_world.close()


def _replay(modules: RosProcessModules, answers: list[Answer]) -> list[Answer]:
    replayed = _Recording(modules)
    for name, args, *_ in answers:
        with contextlib.suppress(PlanFailure):
            getattr(replayed, name)(*args)
    return replayed.answers


def _get(client: SpunContext, service: str) -> dict[str, Any]:
    response = client.call(BackendState, service, BackendState.Request(), timeout=TIMEOUT, attempts=3)
    assert response.success, response.message
    data: dict[str, Any] = json.loads(response.state_json)
    return data


def _without_run_id(state: dict[str, Any]) -> dict[str, Any]:
    """A pr2_motion state less what names the run (the replica's own run id, new at every copy)."""
    out = json.loads(json.dumps(state))
    out["state"]["identity"].pop("run_id")
    return out


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[NodeSet, SpunContext]]:
    """Reality's pr2_motion and perception_stub and the replica's, as the system starts them."""
    options = SystemOptions(workers=1, projection_runs=0, reality="mismatch", seed=3, reality_replica=True)
    launches = [n for n in system_nodes(options) if n.executable in BACKENDS]
    assert sorted((n.executable, n.namespace) for n in launches) == sorted(
        (b, ns) for b in BACKENDS for ns in ("", f"/{REPLICA_NAMESPACE}")
    )
    nodes = NodeSet(tmp_path_factory.mktemp("replica_logs"))
    with nodes.running(), SpunContext("replica_test", threads=4) as client:
        for launch in launches:
            nodes.launch(launch)
        for service in (REALITY_GET_STATE_SERVICE, PERCEPTION_GET_STATE_SERVICE):
            for name in (service, replica_name(service)):
                assert client.node.create_client(BackendState, name).wait_for_service(timeout_sec=TIMEOUT), name
        yield nodes, client
        assert not nodes.dead(), f"a node ended: {[n.name for n in nodes.dead()]}"


def test_a_copy_answers_every_later_motion_and_detection_as_reality_does(
    system: tuple[NodeSet, SpunContext],
) -> None:
    _, client = system
    group = ReentrantCallbackGroup()
    real = RosProcessModules(client.node, REAL, TIMEOUT, group)
    replica = RosRealityReplica(client.node, TIMEOUT, group)
    assert replica.available(TIMEOUT)
    recording = _Recording(real)
    replica.copy_reality()  # the replica idle from here on: the next copy only replays what came since
    _fetch(recording, _get(client, REALITY_GET_STATE_SERVICE), ("milk",))  # a history with a placement
    copy_ms: list[float] = []
    # Phase 0 copies onto the idle replica (it replays the new calls), phase 1 onto one that has
    # moved (it rebuilds its world and replays the whole run).
    for phase, objects in enumerate((("cup",), ("cereal", "bowl"))):
        replica.copy_reality()
        copy_ms.append(replica.last_copy_seconds * 1000.0)
        recording.answers.clear()
        _fetch(recording, _get(client, REALITY_GET_STATE_SERVICE), objects)
        answers = list(recording.answers)
        failures = [a for a in answers if a[2][:1] != "[" and ": " in a[2]]
        assert failures, f"phase {phase}: the sequence should hold motions that fail"
        assert {"navigate", "move_arm", "park_arm", "detect", "grip", "set_gripper"} <= {a[0] for a in answers}
        replayed = _replay(replica.process_modules, answers)
        for i, (want, got) in enumerate(zip(answers, replayed, strict=True)):
            assert got == want, f"phase {phase}, call {i} ({want[0]}): reality {want[2:]}, replica {got[2:]}"
        reality, copy = _get(client, REALITY_GET_STATE_SERVICE), _get(client, replica_name(REALITY_GET_STATE_SERVICE))
        assert _without_run_id(copy) == _without_run_id(reality), f"phase {phase}: the true worlds differ"
        assert copy["state"]["identity"]["run_id"] != reality["state"]["identity"]["run_id"]
        perceived = _get(client, PERCEPTION_GET_STATE_SERVICE)
        assert _get(client, replica_name(PERCEPTION_GET_STATE_SERVICE)) == perceived, f"phase {phase}: perception"
    # The replica's answers named runs of its own; the real modules only ever saw reality's.
    assert real.runs._known[MOTION] == reality["state"]["identity"]["run_id"]
    assert replica.process_modules.runs._known[MOTION] == copy["state"]["identity"]["run_id"]
    assert replica.process_modules.runs._known[PERCEPTION] != real.runs._known[PERCEPTION]
    # Copies after a move of the replica (a candidate replayed on it) rebuild its world and replay
    # reality's whole run; a copy right after a copy (the replica did not move) replays only what is new.
    rebuilt, mirrored = [], []
    for i in range(20):
        replica.process_modules.move_torso(0.1 + 0.01 * i)
        replica.copy_reality()
        rebuilt.append(replica.last_copy_seconds * 1000.0)
        replica.copy_reality()
        mirrored.append(replica.last_copy_seconds * 1000.0)
    reality, copy = _get(client, REALITY_GET_STATE_SERVICE), _get(client, replica_name(REALITY_GET_STATE_SERVICE))
    assert _without_run_id(copy) == _without_run_id(reality)
    print(
        f"copy_reality: median of 20 {statistics.median(rebuilt):.0f} ms after a replica move (rebuild),"
        f" {statistics.median(mirrored):.1f} ms right after a copy; the two in the test {copy_ms[0]:.0f},"
        f" {copy_ms[1]:.0f} ms; state JSON {replica.last_state_size} characters,"
        f" history {len(reality['history']['entries'])} entries"
    )
    replica.destroy()


def test_reading_the_state_changes_nothing_in_reality(system: tuple[NodeSet, SpunContext]) -> None:
    _, client = system
    heard: list[str] = []
    for topic, msg_type in {**REAL_TOPICS, REALITY_RUN_TOPIC: String, PERCEPTION_RUN_TOPIC: String}.items():
        client.node.create_subscription(
            msg_type, topic, lambda _m, t=topic: heard.append(t), qos_profile_system_default
        )
    time.sleep(1.0)  # latched values and the last motion's state arrive first
    before = (_get(client, REALITY_GET_STATE_SERVICE), _get(client, PERCEPTION_GET_STATE_SERVICE))
    heard.clear()
    for _ in range(10):
        again = (_get(client, REALITY_GET_STATE_SERVICE), _get(client, PERCEPTION_GET_STATE_SERVICE))
        assert again == before, "reading the state changed it (a clock, a noise stream, a run id)"
    time.sleep(0.5)
    assert heard == [], f"reading the state published {sorted(set(heard))}"


def test_only_a_replica_takes_a_state(system: tuple[NodeSet, SpunContext]) -> None:
    _, client = system
    node = client.node
    replica_services = {replica_name(REALITY_SET_STATE_SERVICE), replica_name(PERCEPTION_SET_STATE_SERVICE)}
    assert wait_until(
        lambda: replica_services <= {n.lstrip("/") for n, _ in node.get_service_names_and_types()}, TIMEOUT
    )
    names = {n.lstrip("/") for n, _ in node.get_service_names_and_types()}
    assert REALITY_SET_STATE_SERVICE not in names and PERCEPTION_SET_STATE_SERVICE not in names
    assert REALITY_GET_STATE_SERVICE in names and PERCEPTION_GET_STATE_SERVICE in names
    # The replica refuses what is not a copy, and says so as a typed fault.
    refused = client.call(
        BackendState, replica_name(REALITY_SET_STATE_SERVICE), BackendState.Request(state_json="{}"), TIMEOUT
    )
    assert not refused.success and "copy refused" in refused.message
    replica = RosRealityReplica(node, TIMEOUT)
    assert replica.available(TIMEOUT)
    with pytest.raises(ReplicaCopyRefused, match="refused the copy: copy refused: StateFileError"):
        replica._set("reality/set", json.dumps({"format": "foresight-reality-state/1"}))
    replica.destroy()
    # Where no reality answers (another namespace), a copy is a typed fault that names the service.
    with SpunContext("replica_elsewhere", namespace="/nowhere") as elsewhere:
        lost = RosRealityReplica(elsewhere.node, 1.0)
        assert not lost.available(0.5)
        with pytest.raises(BackendUnavailable, match="/nowhere/reality/get_state is not available"):
            lost.copy_reality()
        lost.destroy()


def test_nothing_of_the_replica_is_on_a_real_channel(system: tuple[NodeSet, SpunContext]) -> None:
    _, client = system
    node = client.node
    prefix = f"/{REPLICA_NAMESPACE}/"
    infrastructure = {"/rosout", "/parameter_events"}
    for backend in BACKENDS:
        assert wait_until(lambda b=backend: (b, f"/{REPLICA_NAMESPACE}") in node.get_node_names_and_namespaces(), 30)
        topics = [
            *node.get_publisher_names_and_types_by_node(backend, f"/{REPLICA_NAMESPACE}"),
            *node.get_subscriber_names_and_types_by_node(backend, f"/{REPLICA_NAMESPACE}"),
        ]
        services = node.get_service_names_and_types_by_node(backend, f"/{REPLICA_NAMESPACE}")
        clients = node.get_client_names_and_types_by_node(backend, f"/{REPLICA_NAMESPACE}")
        assert topics and services, backend
        outside = sorted(
            name
            for name, _ in (*topics, *services, *clients)
            if not name.startswith(prefix) and name not in infrastructure
        )
        assert outside == [], f"the replica's {backend} is on {outside}"
        # ... and the real backends are on none of the replica's.
        real = [
            *node.get_publisher_names_and_types_by_node(backend, "/"),
            *node.get_subscriber_names_and_types_by_node(backend, "/"),
            *node.get_service_names_and_types_by_node(backend, "/"),
            *node.get_client_names_and_types_by_node(backend, "/"),
        ]
        assert real and not [name for name, _ in real if name.startswith(prefix)], backend
    clock = [i.node_namespace for i in node.get_publishers_info_by_topic("/clock")]
    assert clock == ["/"], f"/clock publishers in {clock}"
