"""Task trees to MCAP and back, without DDS: the plan language's fake backend produces the events."""

from __future__ import annotations

import io
import shutil
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from foresight.introspection import failed_tasks
from foresight.plans.transporting import transport
from foresight.render import render_tree, tree_to_dot
from foresight.task_tree import TaskTree
from foresight.testing import FakeProjection, make_fake_context
from foresight_ros.channels import PROJECTION_TASK_TREE_TOPIC as _PROJECTED
from foresight_ros.channels import TASK_TREE_TOPIC as _REAL
from foresight_ros.channels import resolve
from foresight_ros.conversions import event_to_msg
from foresight_ros.recording import (
    EVENT_TYPE,
    METADATA_NAME,
    McapRecorder,
    QueuedRecorder,
    RecordingError,
    message_definition,
    playback_schedule,
    projection_rows,
    qos_from_yaml,
    qos_profiles_yaml,
    read_recording,
)
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.serialization import serialize_message

META = {"seed": "3", "scenario": "fake-kitchen", "version": "test"}
TASK_TREE_TOPIC, PROJECTION_TASK_TREE_TOPIC = resolve(_REAL), resolve(_PROJECTED)
"""The task-tree topics as a recording names them (resolved: absolute)."""


def _run_scenario(seed: int = 3, runs: int = 4, objects: tuple[str, ...] = ("milk",)) -> tuple[list, dict, list]:
    """Transport with projection; returns (events as (topic, event)), live trees by id, projection log."""
    events: list[tuple[str, dict[str, Any]]] = []
    trees: dict[str, TaskTree] = {}

    def attach(tree: TaskTree) -> None:
        trees[tree.tree_id] = tree
        tree.add_listener(lambda e: events.append((PROJECTION_TASK_TREE_TOPIC, e)))

    projection = FakeProjection(workers=2, on_tree=attach)
    ctx, _ = make_fake_context(seed=seed, projection=projection, runs=runs, perception_noise=0.005)
    ctx.tree.tree_id = "real/1"
    trees["real/1"] = ctx.tree
    ctx.projection = replace(ctx.projection, tree_prefix="projection/1-1")
    ctx.tree.add_listener(lambda e: events.append((TASK_TREE_TOPIC, e)))
    outcomes = []
    for obj in objects:
        outcomes += transport(ctx, obj, search_location="counter", target_location="table").projections
    return events, trees, outcomes


def _write(path: Path, events: list, *, close: bool = True, flush_every: int = 0) -> McapRecorder:
    recorder = McapRecorder(path, META, chunk_size=16 * 1024)
    recorder.add_topic(TASK_TREE_TOPIC, EVENT_TYPE, TASK_TREE_QOS)
    recorder.add_topic(PROJECTION_TASK_TREE_TOPIC, EVENT_TYPE, TASK_TREE_QOS)
    for i, (topic, event) in enumerate(events):
        recorder.write(resolve(topic), serialize_message(event_to_msg(event)), 1_000_000_000 + i * 1000)
        if flush_every and (i + 1) % flush_every == 0:
            recorder.flush()
    if close:
        recorder.close()
    return recorder


@pytest.fixture(scope="module")
def scenario(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    events, trees, log = _run_scenario()
    path = tmp_path_factory.mktemp("rec") / "task_trees.mcap"
    _write(path, events)
    return {"events": events, "trees": trees, "log": log, "path": path}


def test_rebuilt_trees_equal_the_live_ones(scenario: dict[str, Any]) -> None:
    rec = read_recording(scenario["path"])
    assert rec.complete and not rec.error
    live = scenario["trees"]
    assert set(rec.tree_ids()) == set(live) and len(live) == 5  # the real tree and 4 projection runs
    assert rec.tree_ids()[0] == "real/1"
    for tree_id, tree in live.items():
        rebuilt = rec.tree(tree_id)
        assert rebuilt == tree, tree_id
        assert [n.path for n in rebuilt] == [n.path for n in tree]
        pairs = zip(rebuilt, tree, strict=True)
        times = [((r.created_at, r.started_at, r.ended_at), (n.created_at, n.started_at, n.ended_at)) for r, n in pairs]
        assert all(a == b for a, b in times)
        assert rec.gaps(tree_id) == []
    assert rec.event_topics["real/1"] == TASK_TREE_TOPIC
    assert rec.event_topics["projection/1-1/0"] == PROJECTION_TASK_TREE_TOPIC
    assert rec.metadata[METADATA_NAME] == META


def test_queued_recorder_flushes_while_running_and_finishes_on_close(scenario: dict[str, Any], tmp_path: Path) -> None:
    """The writer thread of the recorder node, through the package API: every put message is on disk
    (readable, file unfinished) within a few flush intervals, and close() finishes the file."""
    path = tmp_path / "queued.mcap"
    recorder = McapRecorder(path, META, chunk_size=1024 * 1024)  # chunks end by flushing, not by size
    for topic in (TASK_TREE_TOPIC, PROJECTION_TASK_TREE_TOPIC):
        recorder.add_topic(topic, EVENT_TYPE, TASK_TREE_QOS)
    errors: list[BaseException] = []
    writer = QueuedRecorder(recorder, flush_interval=0.05, on_error=errors.append)
    for i, (topic, event) in enumerate(scenario["events"]):
        writer.put(topic, serialize_message(event_to_msg(event)), 1_000_000_000 + i * 1000)
    assert writer.received == len(scenario["events"])
    deadline = time.monotonic() + 30.0
    while True:
        running = read_recording(path)
        if sum(len(e) for e in running.events.values()) == len(scenario["events"]) or time.monotonic() > deadline:
            break
        time.sleep(0.05)
    assert not running.complete and running.trees() == scenario["trees"]
    writer.close()
    writer.close()  # idempotent
    done = read_recording(path)
    assert done.complete and done.trees() == scenario["trees"] and not errors
    assert recorder.messages == len(scenario["events"])


def test_a_topic_that_cannot_be_registered_is_a_write_error_not_a_dead_thread(tmp_path: Path) -> None:
    """A type without definition found while recording reaches on_error; later messages are dropped."""
    recorder = McapRecorder(tmp_path / "bad.mcap", META)
    errors: list[BaseException] = []
    writer = QueuedRecorder(recorder, flush_interval=0.05, on_error=errors.append)
    writer.add_topic("/projection/w0/scene", "no_such_pkg/msg/Nothing", TASK_TREE_QOS)
    deadline = time.monotonic() + 10.0
    while not errors and time.monotonic() < deadline:
        time.sleep(0.01)
    assert len(errors) == 1 and isinstance(errors[0], RecordingError) and writer.error is errors[0]
    assert "no_such_pkg" in str(errors[0])
    writer.put("/projection/w0/scene", b"\0\1\0\0")
    assert writer.received == 1 and writer._queue.empty()  # nothing piles up
    writer.close()
    assert read_recording(recorder.path).complete


def test_a_different_tree_is_not_equal(scenario: dict[str, Any]) -> None:
    rec = read_recording(scenario["path"])
    events = [e for _, e in scenario["events"] if e["tree_id"] == "real/1"]
    assert TaskTree.from_events(events[:-1], tree_id="real/1") != rec.tree("real/1")
    with pytest.raises(RecordingError, match="no tree 'real/9'"):
        rec.tree("real/9")


def test_mcap_reader_sees_rosbag2_schemas_encodings_and_qos(scenario: dict[str, Any]) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(scenario["path"], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == "ros2"
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == len(scenario["events"])
        assert summary.statistics.chunk_count > 1  # small chunks
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        (schema,) = summary.schemas.values()
        assert schema.name == EVENT_TYPE and schema.encoding == "ros2msg"
        text = schema.data.decode()
        assert text.startswith("# One state change") and "=" * 80 + "\nMSG: builtin_interfaces/Time\n" in text
        assert {c.topic for c in summary.channels.values()} == {TASK_TREE_TOPIC, PROJECTION_TASK_TREE_TOPIC}
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
            qos = qos_from_yaml(channel.metadata["offered_qos_profiles"])
            assert qos.depth == 10000 and qos.reliability == ReliabilityPolicy.RELIABLE
        (meta,) = list(reader.iter_metadata())
        assert meta.name == METADATA_NAME and meta.metadata["scenario"] == "fake-kitchen"
        # mcap_ros2 decodes from the definition text alone: it must be complete.
        decoded = [m for _, _, _, m in reader.iter_decoded_messages()]
    assert len(decoded) == len(scenario["events"])
    first = scenario["events"][0][1]
    assert decoded[0].tree_id == first["tree_id"] and decoded[0].path == first["path"]


def test_robot_state_is_recorded_with_the_qos_its_publisher_offers() -> None:
    """pr2_motion and the executive use ROBOT_STATE_QOS; ``ros2 bag play`` replays what the metadata says."""
    from foresight_ros.channels import REAL, ROBOT_STATE_QOS
    from foresight_ros.nodes.task_tree_recorder import CONTEXT_TOPICS

    for name in ("joint_states", "base_pose"):
        offered = qos_from_yaml(qos_profiles_yaml(CONTEXT_TOPICS[f"{REAL.motion}/{name}"][1]))
        assert (offered.durability, offered.reliability, offered.depth) == (
            ROBOT_STATE_QOS.durability,
            ROBOT_STATE_QOS.reliability,
            ROBOT_STATE_QOS.depth,
        ), name


def test_rosbags_reads_the_bare_mcap(scenario: dict[str, Any]) -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import QosDurability, QosReliability
    from rosbags.rosbag2 import Reader

    with Reader(scenario["path"]) as reader:  # a bare .mcap, no metadata.yaml
        assert reader.message_count == len(scenario["events"])
        for conn in reader.connections:
            assert conn.msgtype == EVENT_TYPE
            assert conn.ext.serialization_format == "cdr"
            (qos,) = conn.ext.offered_qos_profiles
            assert qos.reliability == QosReliability.RELIABLE and qos.durability == QosDurability.VOLATILE
            assert qos.depth == 10000
    with AnyReader([scenario["path"]]) as reader:  # types registered from the recorded definitions
        msgs = [reader.deserialize(raw, conn.msgtype) for conn, _, raw in reader.messages()]
    assert [(m.tree_id, m.sequence) for m in msgs] == [(e["tree_id"], e["sequence"]) for _, e in scenario["events"]]


def test_a_file_without_summary_keeps_every_flushed_chunk(tmp_path: Path) -> None:
    events, trees, _ = _run_scenario(seed=5, runs=2)
    path = tmp_path / "killed.mcap"
    recorder = _write(path, events, close=False, flush_every=50)
    flushed = (len(events) // 50) * 50
    # As if killed: the file ends after the last flushed chunk, no summary or footer.
    rec = read_recording(path)
    assert not rec.complete and rec.error
    assert sum(len(v) for v in rec.events.values()) == flushed
    # Cut in the middle of the last chunk too: the chunks before it survive.
    data = path.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) * 3 // 5])
    cut = read_recording(tmp_path / "cut.mcap")
    assert 0 < sum(len(v) for v in cut.events.values()) < flushed
    recorder.close()
    done = read_recording(path)
    assert done.complete and done.trees() == trees


def test_missing_and_corrupt_files_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="no such file"):
        read_recording(tmp_path / "nope.mcap")
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(RecordingError, match="not a readable MCAP"):
        read_recording(tmp_path / "junk.mcap")


def test_projection_rows_match_the_live_projection(scenario: dict[str, Any]) -> None:
    rec = read_recording(scenario["path"])
    rows = projection_rows(rec, "milk")
    (outcome,) = scenario["log"]
    assert len(rows) == len(outcome.records) == 4
    assert [r.chosen for r in rows].count(True) == (1 if outcome.chosen_run is not None else 0)
    for row, record in zip(rows, outcome.records, strict=True):
        assert row.object_type == "milk" and row.recorded
        assert row.tree_id == record.tree.tree_id
        assert (row.outcome, row.cost, row.failures) == (record.outcome, record.cost, record.failures)
        assert row.parameters == record.parameters  # recomputed by introspection on the rebuilt run tree
        assert row.chosen == (record.run_index == outcome.chosen_run)
    assert projection_rows(rec, "cup") == []


def test_failures_render_and_dot(scenario: dict[str, Any]) -> None:
    rec = read_recording(scenario["path"])
    trees = rec.trees()
    all_failed = [(tid, n.path) for tid, t in trees.items() for n in t if n.status == "failed"]
    found = [(tid, n.path) for tid, t in trees.items() for n in failed_tasks(t)]
    assert found == all_failed
    real = trees["real/1"]
    assert failed_tasks(real, "transporting/projecting") == []
    with pytest.raises(KeyError):
        failed_tasks(real, "nowhere")
    with pytest.raises(KeyError):
        render_tree(real, "nowhere")
    text = render_tree(real, "transporting/fetching", depth=1)
    assert text.splitlines()[0].startswith("✓ fetching [succeeded]")
    assert "picking-up" in text and "reaching" not in text  # depth 1
    assert "  runs: [" in render_tree(real, depth=1)  # the projecting task's parameters
    dot = tree_to_dot([real])
    assert dot.startswith("digraph") and '"real/1:transporting" -> "real/1:transporting/fetching"' in dot
    assert dot.count("->") == len(real) - 1


def test_playback_schedule_scales_recorded_timing(tmp_path: Path, scenario: dict[str, Any]) -> None:
    rec = read_recording(scenario["path"], keep_messages=True)
    times = [t for t, _, _ in playback_schedule(rec, rate=2.0)]
    assert times[0] == 0.0 and times == sorted(times)
    assert times[-1] == pytest.approx((len(scenario["events"]) - 1) * 1e-6 / 2.0)
    only_real = list(playback_schedule(rec, topics=[TASK_TREE_TOPIC]))
    assert {topic for _, topic, _ in only_real} == {TASK_TREE_TOPIC}
    with pytest.raises(ValueError):
        list(playback_schedule(rec, rate=0))


def test_definitions_and_qos_text() -> None:
    text = message_definition("foresight_interfaces/msg/BeliefState")
    deps = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert deps == [
        "MSG: builtin_interfaces/Time",
        "MSG: geometry_msgs/Pose",
        "MSG: foresight_interfaces/ObjectState",
        "MSG: geometry_msgs/Point",
        "MSG: geometry_msgs/Quaternion",
    ]
    with pytest.raises(RecordingError):
        message_definition("foresight_interfaces/msg/NoSuchType")
    from foresight_ros.nodes.task_tree_recorder import CONTEXT_TOPICS

    latched = CONTEXT_TOPICS["reality/ground_truth"][1]
    back = qos_from_yaml(qos_profiles_yaml(latched))
    assert back.durability == DurabilityPolicy.TRANSIENT_LOCAL and back.depth == 1
    assert "durability: transient_local" in qos_profiles_yaml(latched)


def test_copy_of_a_growing_file_reads(tmp_path: Path) -> None:
    """A reader may open the file while the recorder still writes (e.g. task_tree show on a live run)."""
    events, _, _ = _run_scenario(seed=7, runs=1)
    path = tmp_path / "live.mcap"
    recorder = _write(path, events[:40], close=False, flush_every=40)
    copy = tmp_path / "copy.mcap"
    shutil.copyfile(path, copy)
    assert sum(len(v) for v in read_recording(copy).events.values()) == 40
    recorder.close()
    assert io.BytesIO(path.read_bytes()).getvalue().endswith(b"\x89MCAP0\r\n")
