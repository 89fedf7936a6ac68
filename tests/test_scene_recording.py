"""Recordings you can look at (issue 15): the demo's recorder keeps the scenes and the robot model.

The system is started as ``scripts/demo`` starts it (``start_system`` with a recording, two
workers); one projected transport later its MCAP must hold every scene topic (found as the
workers appear) and ``/pr2/robot_description`` with full ``ros2msg`` schemas, readable by the
``mcap`` and ``rosbags`` libraries, and ``task_tree render`` must draw a run from it.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from foresight_ros.channels import (
    BELIEF_SCENE_TOPIC,
    REALITY_SCENE_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    projection_scene_topic,
    resolve,
)
from foresight_ros.cli import task_tree
from foresight_ros.recording import read_recording
from foresight_world import pr2
from system import running_system, wait_until
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.system

MARKERS = "visualization_msgs/msg/MarkerArray"
SCENES = {
    resolve(REALITY_SCENE_TOPIC): MARKERS,
    resolve(BELIEF_SCENE_TOPIC): MARKERS,
    resolve(projection_scene_topic("w0")): MARKERS,
    resolve(projection_scene_topic("w1")): MARKERS,
    resolve(ROBOT_DESCRIPTION_TOPIC): "std_msgs/msg/String",
}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, object]]:
    """A demo-style session with its recording: the milk transported with 4 runs on 2 workers."""
    root = tmp_path_factory.mktemp("recorded")
    path = root / "task_trees.mcap"
    with running_system(root / "logs", workers=2, projection_runs=4, seed=0, recording=path) as (_, client):
        # The executive itself waits for the recorder before a goal's first event (recording is set).
        ghosts: list[MarkerArray] = []
        for worker in ("w0", "w1"):
            client.node.create_subscription(MarkerArray, resolve(projection_scene_topic(worker)), ghosts.append, 64)
        time.sleep(2.0)  # this node's ghost subscriptions are matched
        result = client.transport(object_type="milk", target_location="table")
        # A worker sends its ghosts once it is idle (ProjectionScene.IDLE): the last projection's may
        # still be on their way when the goal ends; stopping the nodes then would lose them.
        assert wait_until(lambda: len(ghosts) >= len(result.projection), 30.0), (len(ghosts), len(result.projection))
        time.sleep(1.0)  # and the recorder has written what this node has seen
    # The nodes are stopped: the recorder has finished the file.
    yield path, result


def test_the_recording_holds_every_scene_topic_with_full_schemas(recorded) -> None:
    from mcap.reader import make_reader

    path, result = recorded
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        channels = {c.topic: c for c in summary.channels.values()}
        for topic, type_name in SCENES.items():
            assert topic in channels, f"{topic} not recorded"
            schema = summary.schemas[channels[topic].schema_id]
            assert schema.name == type_name and schema.encoding == "ros2msg"
            assert channels[topic].message_encoding == "cdr"
            assert summary.statistics.channel_message_counts.get(channels[topic].id, 0) >= 1, topic
        marker_schema = summary.schemas[channels[resolve(REALITY_SCENE_TOPIC)].schema_id].data.decode()
        for dependency in ("MSG: visualization_msgs/Marker", "MSG: geometry_msgs/Pose", "MSG: std_msgs/ColorRGBA"):
            assert dependency in marker_schema  # the full definition, every dependency included
    from mcap_ros2.decoder import DecoderFactory

    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        ghosts = [m for _, channel, _, m in reader.iter_decoded_messages() if channel.topic.startswith("/projection/w")]
    assert len(ghosts) >= len(result.projection)
    # A projection's first run clears the worker's ghosts (DELETEALL of namespace ""); no other clear.
    assert any(m.markers and m.markers[0].action == 3 and m.markers[0].ns == "" for m in ghosts)
    assert all(marker.action != 3 or marker.ns == "" for m in ghosts for marker in m.markers)


def test_rosbags_reads_the_scene_topics(recorded) -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import QosDurability

    path, _ = recorded
    with AnyReader([path]) as reader:  # types registered from the recorded definitions
        connections = {c.topic: c for c in reader.connections}
        for topic, type_name in SCENES.items():
            assert connections[topic].msgtype == type_name
            (qos,) = connections[topic].ext.offered_qos_profiles
            assert qos.durability == QosDurability.TRANSIENT_LOCAL, topic
        wanted = [connections[resolve(REALITY_SCENE_TOPIC)], connections[resolve(ROBOT_DESCRIPTION_TOPIC)]]
        decoded = {c.topic: reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=wanted)}
    assert decoded[resolve(ROBOT_DESCRIPTION_TOPIC)].data == pr2.URDF_PATH.read_text()
    scene = decoded[resolve(REALITY_SCENE_TOPIC)]
    assert {m.ns for m in scene.markers} >= {"robot", "furniture", "objects"}
    assert all(m.header.frame_id == "map" for m in scene.markers)


def _png_pixels(path: Path) -> np.ndarray:
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return (matplotlib.image.imread(path)[:, :, :3] * 255).round().astype(np.uint8)


def test_task_tree_render_draws_a_real_and_a_projected_run(recorded, tmp_path: Path, capsys) -> None:
    path, result = recorded
    rec = read_recording(path)
    assert not rec.unreadable, rec.unreadable  # the executive waited for its recorder
    real = [t for t in rec.tree_ids() if t.startswith("real")][-1]
    projected = result.projection[0].tree_id
    pictures = {}
    for tree_id in (real, projected):
        out = tmp_path / f"{tree_id.replace('/', '_')}.png"
        assert task_tree.main(["task_tree", "render", str(path), "--tree", tree_id, "-o", str(out)]) == 0
        pixels = _png_pixels(out)
        assert pixels.shape == (480, 640, 3)
        assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20, "a picture, not a blank"
        pictures[tree_id] = pixels
    assert not np.array_equal(pictures[real], pictures[projected])
    # A tree the file has no scene of is one error line.
    assert task_tree.main(["task_tree", "render", str(path), "--tree", "nope", "-o", str(tmp_path / "x.png")]) == 1
    assert "no tree 'nope'" in capsys.readouterr().err


def test_a_real_run_s_final_scene_is_the_stand_in_s_state_after_its_last_motion(recorded) -> None:
    """The stand-in publishes each motion's scene before it answers, so the last scene before the
    tree's last event is the state after the last motion: here the file's last reality scene (no
    motion follows the one goal). A scene published later (e.g. from a timer) gives the one before."""
    from foresight_ros.scene_markers import shapes_from_markers
    from foresight_ros.scene_recording import run_scene
    from rclpy.serialization import deserialize_message

    path, _ = recorded
    rec = read_recording(path, keep_messages=True)
    assert not rec.unreadable, rec.unreadable  # the executive waited for its recorder
    real = [t for t in rec.tree_ids() if t.startswith("real")][-1]
    scenes = [data for topic, _, data in rec.messages if topic == resolve(REALITY_SCENE_TOPIC)]
    assert len(scenes) >= 2, "a scene per motion"
    assert run_scene(rec, real) == shapes_from_markers(deserialize_message(scenes[-1], MarkerArray))
