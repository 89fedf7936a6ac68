"""A demo-like session (every node, the recorder and the viewer, as ``scripts/demo --view`` starts them).

- One time base: with use_sim_time the real task tree runs on the robot's /clock, so a
  transport's duration in the recording and in ``task_tree show`` is the demo's robot time (the
  sum of the backends' motion and detection durations), not the executive's wall-clock time.
- The live view: a Foxglove WebSocket client subscribes to the scene channels and decodes them.
- The recording is a rosbag2 bag directory that ``rosbags`` opens, with /clock and the task-tree
  snapshot in it.
"""

from __future__ import annotations

import re
import socket
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.msg import TaskTreeSnapshot
from foresight_ros.channels import (
    CLOCK_TOPIC,
    REALITY_SCENE_TOPIC,
    TASK_TREE_SNAPSHOT_TOPIC,
    TF_STATIC_TOPIC,
    TF_TOPIC,
    projection_scene_topic,
    resolve,
)
from foresight_ros.cli.task_tree import main as task_tree
from foresight_ros.recording import Recording, read_recording
from foxglove_client import FoxgloveClient
from rclpy.serialization import deserialize_message
from system import running_system
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.system

OBJECTS = ("milk", "cup")
TOLERANCE = 1e-3
"""Seconds: the stamps are the one simulated clock; only float sums of durations differ."""


@dataclass
class Session:
    result: Any
    recording: Path
    trees: Recording
    viewer: FoxgloveClient


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Session]:
    run_dir = tmp_path_factory.mktemp("demo_session")
    recording = run_dir / "task_trees"  # a bag directory, as the demo records
    port = _free_port()
    with running_system(run_dir / "logs", workers=1, projection_runs=2, recording=recording, viewer_port=port) as (
        _nodes,
        client,
    ):
        viewer = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout=30.0)
        try:
            viewer.wait_for_channel(resolve(REALITY_SCENE_TOPIC), timeout=30.0)
            viewer.subscribe(resolve(REALITY_SCENE_TOPIC))
            result = client.set_table(object_types=list(OBJECTS), projection_runs=2, timeout=400.0)
            for topic in (resolve(projection_scene_topic("w0")), resolve(TASK_TREE_SNAPSHOT_TOPIC)):
                viewer.wait_for_channel(topic, timeout=30.0)
                viewer.subscribe(topic)
            viewer.receive_for(3.0)  # latched replays and the last snapshot (at most 1 s old)
        except BaseException:
            viewer.close()
            raise
    yield Session(result, recording, read_recording(recording), viewer)
    viewer.close()


def test_task_tree_durations_are_robot_time(session: Session, capsys: pytest.CaptureFixture[str]) -> None:
    rows = {row.object_type: row for row in session.result.objects}
    assert set(rows) == set(OBJECTS)
    assert all(row.execution_time > 5.0 for row in rows.values()), "a transport takes robot seconds"
    assert not session.trees.unreadable, session.trees.unreadable  # the executive waited for its recorder
    (tree_id,) = [t for t in session.trees.tree_ids() if t.startswith("real/")]
    roots = session.trees.tree(tree_id).roots
    assert [root.name for root in roots] == ["transporting"] * len(OBJECTS)
    for root, object_type in zip(roots, OBJECTS, strict=True):
        assert root.duration == pytest.approx(rows[object_type].execution_time, abs=TOLERANCE), object_type

    assert task_tree(["task_tree", "show", str(session.recording), "--tree", tree_id, "--depth", "0"]) == 0
    shown = [float(s) for s in re.findall(r"transporting(?:-\d+)? \[\w+\] ([0-9.]+)s", capsys.readouterr().out)]
    assert shown == pytest.approx([rows[o].execution_time for o in OBJECTS], abs=0.006)  # 2 decimals


def test_the_viewer_serves_the_scenes_and_the_tree(session: Session) -> None:
    viewer = session.viewer
    for topic in (resolve(REALITY_SCENE_TOPIC), resolve(projection_scene_topic("w0"))):
        channel = viewer.channels[topic]
        assert (channel["encoding"], channel["schemaEncoding"]) == ("cdr", "ros2msg")
        scene = deserialize_message(viewer.wait_for_message(topic), MarkerArray)
        assert scene.markers and all(m.header.frame_id == "map" for m in scene.markers), topic
    ghosts = [
        deserialize_message(d, MarkerArray) for t, _, d in viewer.messages if t == resolve(projection_scene_topic("w0"))
    ]
    assert any(m.text.startswith("run ") for g in ghosts for m in g.markers)  # labelled runs

    snapshots = [
        deserialize_message(d, TaskTreeSnapshot)
        for t, _, d in viewer.messages
        if t == resolve(TASK_TREE_SNAPSHOT_TOPIC)
    ]
    assert snapshots, "no task-tree snapshot"
    last = snapshots[-1]
    (tree_id,) = [t for t in session.trees.tree_ids() if t.startswith("real/")]
    recorded = session.trees.tree(tree_id)
    assert last.tree_id == tree_id
    assert {(t.path, t.status) for t in last.tasks} == {(n.path, _STATUS[str(n.status)]) for n in recorded}


_STATUS = {"created": 0, "running": 1, "succeeded": 2, "failed": 3, "evaporated": 4}


def test_rosbags_opens_the_recording_as_a_bag_with_the_clock_and_the_snapshot(session: Session) -> None:
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    assert session.result.recording == str(session.recording)  # the result names the bag directory
    assert sorted(p.name for p in session.recording.iterdir()) == ["metadata.yaml", "task_trees_0.mcap"]
    clock, snapshot = resolve(CLOCK_TOPIC), resolve(TASK_TREE_SNAPSHOT_TOPIC)
    with Reader(session.recording) as bag:
        connections = {c.topic: c for c in bag.connections}
        assert connections[clock].msgtype == "rosgraph_msgs/msg/Clock"
        assert connections[snapshot].msgtype == "foresight_interfaces/msg/TaskTreeSnapshot"
        assert connections[clock].msgcount > 10 and connections[snapshot].msgcount >= 1
        for topic in (TF_TOPIC, TF_STATIC_TOPIC):  # what places the robot model in a replay
            assert connections[resolve(topic)].msgtype == "tf2_msgs/msg/TFMessage"
            assert connections[resolve(topic)].msgcount >= 1, topic
        typestore = get_typestore(Stores.ROS2_JAZZY)
        stamps = [
            typestore.deserialize_cdr(raw, c.msgtype).clock
            for c, _, raw in bag.messages(connections=[connections[clock]])
        ]
        last = [raw for _, _, raw in bag.messages(connections=[connections[snapshot]])][-1]
        counts = {t: c.msgcount for t, c in connections.items()}
    seconds = [s.sec + s.nanosec * 1e-9 for s in stamps]
    assert seconds == sorted(seconds) and seconds[-1] > 5.0  # robot time, as the stand-in ran it
    tree = deserialize_message(last, TaskTreeSnapshot)
    (tree_id,) = [t for t in session.trees.tree_ids() if t.startswith("real/")]
    assert tree.tree_id == tree_id
    recorded = session.trees.tree(tree_id)  # the last snapshot kept is the tree's final state
    assert {(t.path, t.status) for t in tree.tasks} == {(n.path, _STATUS[str(n.status)]) for n in recorded}
    total = sum(counts.values())
    print(f"\nrecorded {total} messages: /clock {counts[clock]}, snapshot {counts[snapshot]}, {counts}")
    assert counts[clock] < total / 4  # one per motion: not a bag that is mostly clock
