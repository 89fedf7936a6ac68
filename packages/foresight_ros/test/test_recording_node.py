"""The task_tree_recorder node in its own process: no event lost, SIGINT finishes the bag, SIGKILL keeps the
flushed part, and ``task_tree repair`` makes a killed recorder's bag one that rosbags opens."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import rclpy
from foresight_interfaces.msg import TaskTreeEvent, TaskTreeSnapshot
from foresight_ros.channels import (
    PROJECTION_TASK_TREE_TOPIC,
    ROBOT_STATE_QOS,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    resolve,
)
from foresight_ros.cli.task_tree import main as task_tree
from foresight_ros.conversions import event_to_msg
from foresight_ros.dds import dds_environment
from foresight_ros.recording import METADATA_NAME, qos_from_yaml, read_recording
from foresight_ros.task_tree_publisher import SNAPSHOT_QOS, TASK_TREE_QOS
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError
from sensor_msgs.msg import JointState
from spun import TEST_DOMAIN


def _sibling(name: str) -> ModuleType:
    # Test modules are imported by path (importlib mode), so the sibling is loaded the same way.
    spec = importlib.util.spec_from_file_location(f"foresight_ros_{name}", Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_run_scenario = _sibling("test_recording")._run_scenario
ROOT = Path(os.environ.get("FORESIGHT_ROOT", Path(__file__).resolve().parents[3]))
RECORDER = ROOT / "install/foresight_ros/lib/foresight_ros/task_tree_recorder"
DOMAIN = str(TEST_DOMAIN)
_STARTED: list[subprocess.Popen[bytes]] = []


@pytest.fixture()
def env() -> Iterator[dict[str, str]]:
    """The recorder's environment; a recorder a failed test left running is killed afterwards."""
    if not RECORDER.exists():
        pytest.skip(f"{RECORDER} not built (run scripts/setup)")
    os.environ["ROS_DOMAIN_ID"] = DOMAIN
    yield dds_environment(os.environ)
    while _STARTED:
        proc = _STARTED.pop()
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)


@pytest.fixture()
def publisher_node() -> Iterator[tuple[Node, Any, Any, Any]]:
    context = Context()
    rclpy.init(context=context, domain_id=int(DOMAIN))
    node = Node("recorder_test_publisher", context=context)
    real = node.create_publisher(TaskTreeEvent, TASK_TREE_TOPIC, TASK_TREE_QOS)
    projected = node.create_publisher(TaskTreeEvent, PROJECTION_TASK_TREE_TOPIC, TASK_TREE_QOS)
    joints = node.create_publisher(JointState, "/pr2/joint_states", ROBOT_STATE_QOS)  # as pr2_motion
    try:
        yield node, real, projected, joints
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def _start(env: dict[str, str], path: Path, *extra: str) -> subprocess.Popen[bytes]:
    args = [str(RECORDER), "--ros-args", "-p", f"output:={path}", "-p", "seed:=11", "-p", "scenario:=fake-kitchen"]
    args += [a for e in extra for a in ("-p", e)]
    proc = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    _STARTED.append(proc)
    return proc


def _wait_matched(node: Node, publishers: list[Any], proc: subprocess.Popen[bytes], timeout: float = 20.0) -> None:
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    while any(p.get_subscription_count() < 1 for p in publishers):
        assert proc.poll() is None, proc.stdout.read().decode() if proc.stdout else "recorder died"
        assert time.monotonic() < deadline, "the recorder never subscribed"
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(node)


def _publish(real: Any, projected: Any, events: list[tuple[str, dict[str, Any]]]) -> None:
    for topic, event in events:
        (real if topic == resolve(TASK_TREE_TOPIC) else projected).publish(event_to_msg(event))


def _stop(proc: subprocess.Popen[bytes], sig: int) -> str:
    proc.send_signal(sig)
    try:
        out, _ = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=5)
    return out.decode()


def _load(events: list[tuple[str, dict[str, Any]]], copies: int) -> list[tuple[str, dict[str, Any]]]:
    """The scenario's events ``copies`` times, each copy under its own tree ids (a burst of trees)."""
    out = []
    for k in range(copies):
        for topic, event in events:
            out.append((topic, {**event, "tree_id": f"{event['tree_id']}#{k}" if k else event["tree_id"]}))
    return out


def _record_count(path: Path) -> int:
    return sum(len(v) for v in read_recording(path).events.values()) if path.exists() else 0


def test_sigint_gives_a_complete_file_with_every_event(
    env: dict[str, str], publisher_node: tuple[Node, Any, Any, Any], tmp_path: Path
) -> None:
    node, real, projected, joints = publisher_node
    events, trees, _ = _run_scenario(seed=3, runs=4)
    load = _load(events, 5)
    path = tmp_path / "session" / "task_trees"  # a bag directory, as the demo records
    proc = _start(env, path, "flush_interval:=0.1")
    _wait_matched(node, [real, projected, joints], proc)
    started = time.perf_counter()
    _publish(real, projected, load)
    joints.publish(JointState(name=["torso_lift_joint"], position=[0.3]))
    # Wait until every event is on disk before SIGINT: a loaded machine (seen once in a full suite
    # with other sessions' benchmarks) needed more than the 20 s this wait used to allow.
    deadline = time.monotonic() + 90
    while _record_count(path) < len(load) and time.monotonic() < deadline:
        time.sleep(0.25)
    elapsed = time.perf_counter() - started
    out = _stop(proc, signal.SIGINT)
    assert proc.returncode == 0, out
    assert "recording /executive/task_tree, /projection/task_tree, /pr2/joint_states" in out
    rec = read_recording(path)
    assert rec.complete, rec.error
    assert sum(len(v) for v in rec.events.values()) == len(load), f"lost events ({len(load)} in {elapsed:.2f}s)"
    for tree_id, tree in trees.items():
        assert rec.tree(tree_id) == tree
        assert rec.tree(f"{tree_id}#4") != tree  # other id, otherwise equal
        assert rec.gaps(f"{tree_id}#4") == []
    assert rec.topics["/pr2/joint_states"].messages == 1
    offered = qos_from_yaml(rec.topics["/pr2/joint_states"].metadata["offered_qos_profiles"])
    assert offered.durability == ROBOT_STATE_QOS.durability and offered.depth == ROBOT_STATE_QOS.depth
    assert rec.metadata[METADATA_NAME]["seed"] == "11"
    assert rec.metadata[METADATA_NAME]["scenario"] == "fake-kitchen"
    from mcap.reader import make_reader

    with open(path / "task_trees_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == len(load) + 1
    with Reader(path) as bag:  # the directory is a rosbag2 bag: its metadata.yaml lists every message
        assert bag.message_count == len(load) + 1
        counts = {c.topic: c.msgcount for c in bag.connections}
        assert counts["/pr2/joint_states"] == 1 and counts[resolve(TASK_TREE_TOPIC)] > 0
        assert {"/clock", "/executive/task_tree_snapshot"} <= set(counts)  # recorded by default
    print(f"\n{len(load)} events recorded in {elapsed:.2f} s ({len(load) / elapsed:.0f}/s), {path.stat().st_size} B")


def test_sigkill_mid_run_leaves_the_flushed_events_readable(
    env: dict[str, str], publisher_node: tuple[Node, Any, Any, Any], tmp_path: Path
) -> None:
    node, real, projected, _ = publisher_node
    events, trees, _ = _run_scenario(seed=4, runs=2)
    path = tmp_path / "killed"
    proc = _start(env, path, "flush_interval:=0.1", "record_context:=false")
    _wait_matched(node, [real, projected], proc)
    _publish(real, projected, events)
    deadline = time.monotonic() + 20
    while _record_count(path) < len(events) and time.monotonic() < deadline:
        time.sleep(0.1)
    more = _load(events, 3)[len(events) :]
    _publish(real, projected, more[: len(more) // 2])  # mid-run: the kill comes while events arrive
    _stop(proc, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    rec = read_recording(path)
    assert not rec.complete  # no summary, no footer
    for tree_id, tree in trees.items():
        assert rec.tree(tree_id) == tree
    kept = sum(len(v) for v in rec.events.values())
    assert len(events) <= kept <= len(events) + len(more) // 2
    with pytest.raises(ReaderError):
        Reader(path).open()  # an unfinished MCAP file: rosbags needs the summary
    assert task_tree(["task_tree", "repair", str(path)]) == 0
    with Reader(path) as bag:
        assert bag.message_count == kept == sum(1 for _ in bag.messages())
    assert read_recording(path).complete


def test_snapshots_are_kept_one_per_period_and_the_last_one_always(
    env: dict[str, str], publisher_node: tuple[Node, Any, Any, Any], tmp_path: Path
) -> None:
    node = publisher_node[0]
    snapshots = node.create_publisher(TaskTreeSnapshot, TASK_TREE_SNAPSHOT_TOPIC, SNAPSHOT_QOS)
    path = tmp_path / "snapshots"
    proc = _start(env, path, "flush_interval:=0.1", "snapshot_period:=60.0")
    _wait_matched(node, [snapshots], proc)
    for k in range(20):
        snapshots.publish(TaskTreeSnapshot(tree_id=f"real/{k}"))
        time.sleep(0.02)
    time.sleep(1.0)  # the last one has arrived (latched, reliable)
    out = _stop(proc, signal.SIGINT)
    assert proc.returncode == 0, out
    rec = read_recording(path, keep_messages=True)
    kept = [
        deserialize_message(data, TaskTreeSnapshot).tree_id
        for topic, _, data in rec.messages
        if topic == resolve(TASK_TREE_SNAPSHOT_TOPIC)
    ]
    assert 1 <= len(kept) <= 2 and kept[-1] == "real/19", kept  # the first one passed, the last one kept
