"""Recordings as rosbag2 bag directories: the metadata.yaml rosbag2 writes on Jazzy, read by rosbags, repaired."""

from __future__ import annotations

import importlib.util
import re
import shutil
from dataclasses import replace
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml
from foresight.ids import projection_prefix
from foresight.plans.transporting import transport
from foresight.task_tree import TaskTree
from foresight.testing import FakeProjection, make_fake_context
from foresight_interfaces.msg import TaskTreeEvent
from foresight_ros.channels import CLOCK_TOPIC
from foresight_ros.cli.task_tree import main
from foresight_ros.conversions import event_from_msg, event_to_msg
from foresight_ros.recording import (
    BAG_METADATA,
    EVENT_TYPE,
    BagInfo,
    BagRecorder,
    BagTopic,
    RecordingError,
    metadata_yaml,
    read_recording,
    recording_file,
    type_hash,
)
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError
from rosgraph_msgs.msg import Clock

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
# What rosbag2's Jazzy decoder (rosbag2_storage/yaml.hpp, format version 9) reads, each key required.
BAG_KEYS = {
    "version", "storage_identifier", "duration", "starting_time", "message_count", "topics_with_message_count",
    "relative_file_paths", "compression_format", "compression_mode", "files", "custom_data", "ros_distro",
}  # fmt: skip
TOPIC_KEYS = {"name", "type", "serialization_format", "offered_qos_profiles", "type_description_hash"}
QOS_KEYS = {
    "history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
    "liveliness_lease_duration", "avoid_ros_namespace_conventions",
}  # fmt: skip


def _sibling(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"foresight_ros_bag_{name}", Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_support = _sibling("test_recording")


def _record(
    bag: Path, events: list[tuple[str, dict[str, Any]]], *, close: bool = True, flush_at: int = 0
) -> BagRecorder:
    """A bag of ``events`` and one /clock message per 10 events; flushed after ``flush_at`` events if given."""
    recorder = BagRecorder(bag, _support.META, chunk_size=4096)
    for topic in (_support.TASK_TREE_TOPIC, _support.PROJECTION_TASK_TREE_TOPIC):
        recorder.add_topic(topic, EVENT_TYPE, TASK_TREE_QOS)
    recorder.add_topic(CLOCK_TOPIC, CLOCK_TYPE, TASK_TREE_QOS)
    for i, (topic, event) in enumerate(events):
        stamp = 1_000_000_000 + i * 1000
        recorder.write(topic, serialize_message(event_to_msg(event)), stamp)
        if i % 10 == 0:
            recorder.write(CLOCK_TOPIC, serialize_message(Clock()), stamp)
        if flush_at and i + 1 == flush_at:
            recorder.flush()
    if close:
        recorder.close()
    return recorder


@pytest.fixture(scope="module")
def scenario() -> dict[str, Any]:
    """Two transports (milk, cup) with 2 projection runs each, under the executive's tree ids."""
    events: list[tuple[str, dict[str, Any]]] = []
    trees: dict[str, TaskTree] = {}

    def attach(tree: TaskTree) -> None:
        trees[tree.tree_id] = tree
        tree.add_listener(lambda e: events.append((_support.PROJECTION_TASK_TREE_TOPIC, e)))

    ctx, _ = make_fake_context(seed=5, projection=FakeProjection(workers=2, on_tree=attach), runs=2)
    ctx.tree.tree_id = "real/1"
    trees["real/1"] = ctx.tree
    ctx.tree.add_listener(lambda e: events.append((_support.TASK_TREE_TOPIC, e)))
    for k, obj in enumerate(("milk", "cup")):
        ctx.projection = replace(ctx.projection, tree_prefix=projection_prefix("real/1", k))
        assert transport(ctx, obj, search_location="counter", target_location="table").success
    return {"events": events, "trees": trees}


def _metadata(bag: Path) -> dict[str, Any]:
    loaded = yaml.safe_load((bag / BAG_METADATA).read_text())
    assert set(loaded) == {"rosbag2_bagfile_information"}
    info = loaded["rosbag2_bagfile_information"]
    assert isinstance(info, dict)
    return info


def test_a_bag_directory_has_the_metadata_rosbag2_writes_and_rosbags_reads_it(
    scenario: dict[str, Any], tmp_path: Path
) -> None:
    events = scenario["events"]
    bag = tmp_path / "task_trees"
    _record(bag, events)
    assert sorted(p.name for p in bag.iterdir()) == [BAG_METADATA, "task_trees_0.mcap"]
    assert (bag / BAG_METADATA).stat().st_mode & 0o777 == 0o644
    info = _metadata(bag)
    assert set(info) == BAG_KEYS
    clocks = (len(events) + 9) // 10
    assert (info["version"], info["storage_identifier"], info["ros_distro"]) == (9, "mcap", "jazzy")
    assert info["message_count"] == len(events) + clocks
    assert (info["compression_format"], info["compression_mode"]) == ("", "")
    assert info["starting_time"] == {"nanoseconds_since_epoch": 1_000_000_000}
    assert info["duration"] == {"nanoseconds": (len(events) - 1) * 1000}
    assert info["relative_file_paths"] == ["task_trees_0.mcap"]
    (file,) = info["files"]
    assert file == {
        "path": "task_trees_0.mcap",
        "starting_time": info["starting_time"],
        "duration": info["duration"],
        "message_count": info["message_count"],
    }
    assert info["custom_data"] == _support.META
    counts = {}
    for entry in info["topics_with_message_count"]:
        topic = entry["topic_metadata"]
        assert set(topic) == TOPIC_KEYS and topic["serialization_format"] == "cdr"
        (qos,) = topic["offered_qos_profiles"]  # version 9: a list of profiles with named policies
        assert set(qos) == QOS_KEYS
        assert (qos["history"], qos["depth"], qos["reliability"], qos["durability"]) == (
            "keep_last",
            TASK_TREE_QOS.depth,
            "reliable",
            "volatile",
        )
        assert qos["deadline"] == {"sec": 9223372036, "nsec": 854775807}  # rmw's infinite duration
        assert topic["type_description_hash"] == type_hash(topic["type"])
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", topic["type_description_hash"])
        counts[topic["name"]] = entry["message_count"]
    real = sum(1 for t, _ in events if t == _support.TASK_TREE_TOPIC)
    assert counts == {
        _support.TASK_TREE_TOPIC: real,
        _support.PROJECTION_TASK_TREE_TOPIC: len(events) - real,
        CLOCK_TOPIC: clocks,
    }

    with Reader(bag) as reader:  # the directory, through its metadata.yaml
        assert reader.message_count == len(events) + clocks
        assert reader.ros_distro == "jazzy"
        connections = {c.topic: c for c in reader.connections}
        assert {t: c.msgcount for t, c in connections.items()} == counts
        assert connections[CLOCK_TOPIC].msgtype == CLOCK_TYPE
        got = [(c.topic, raw) for c, _, raw in reader.messages()]
    wanted: list[tuple[str, Any]] = []
    for i, (topic, event) in enumerate(events):
        wanted.append((topic, (event["tree_id"], event["sequence"], event["path"], event["status"])))
        if i % 10 == 0:
            wanted.append((CLOCK_TOPIC, Clock()))
    decoded: list[tuple[str, Any]] = []
    for topic, raw in got:
        if topic == CLOCK_TOPIC:
            decoded.append((topic, deserialize_message(raw, Clock)))
        else:
            e = event_from_msg(deserialize_message(raw, TaskTreeEvent))
            decoded.append((topic, (e["tree_id"], e["sequence"], e["path"], e["status"])))
    assert decoded == wanted  # every message, in order

    rec = read_recording(bag)  # task_tree reads the directory like the file
    assert rec.bag == bag and rec.path == bag / "task_trees_0.mcap" and rec.complete
    assert {t: rec.tree(t) for t in rec.tree_ids()} == scenario["trees"]


def test_a_killed_recorder_leaves_a_bag_that_repair_completes(scenario: dict[str, Any], tmp_path: Path) -> None:
    """metadata.yaml follows each flush; what a kill -9 leaves (a copy while the recorder writes) opens after repair."""
    events = scenario["events"]
    flushed = len(events) // 2
    live = tmp_path / "task_trees"
    recorder = _record(live, events, close=False, flush_at=flushed)
    killed = tmp_path / "killed"
    shutil.copytree(live, killed)  # what the disk holds at this instant
    recorder.close()
    (killed / f".{BAG_METADATA}.abc123.tmp").write_text("half a metadata.yaml")  # killed while replacing it
    clocks = (flushed + 9) // 10
    assert _metadata(killed)["message_count"] == flushed + clocks  # as of the flush
    with pytest.raises(ReaderError):  # no summary, no footer: rosbags refuses the file
        Reader(killed).open()
    rec = read_recording(killed)
    kept = sum(len(v) for v in rec.events.values())
    assert not rec.complete and kept >= flushed  # chunks that filled up before the kill are on disk too

    assert main(["task_tree", "repair", str(killed)]) == 0
    assert sorted(p.name for p in killed.iterdir()) == [BAG_METADATA, "task_trees_0.mcap"]
    with Reader(killed) as reader:
        total = sum(1 for _ in reader.messages())
        assert reader.message_count == total >= flushed + clocks
        assert sum(c.msgcount for c in reader.connections if c.topic != CLOCK_TOPIC) == kept
    info = _metadata(killed)
    assert info["custom_data"] == _support.META and info["message_count"] == total
    repaired = read_recording(killed)
    assert repaired.complete and sum(len(v) for v in repaired.events.values()) == kept


def test_repair_rebuilds_a_lost_metadata_yaml_in_place_or_into_another_bag(
    scenario: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "task_trees"
    _record(bag, scenario["events"])
    before = _metadata(bag)
    (bag / BAG_METADATA).unlink()
    assert recording_file(bag) == bag / "task_trees_0.mcap"  # the only MCAP file of the directory
    with pytest.raises(FileNotFoundError):
        Reader(bag)
    copy = tmp_path / "copy"
    assert main(["task_tree", "repair", str(bag), "-o", str(copy)]) == 0
    assert "metadata.yaml rebuilt" in capsys.readouterr().out
    assert sorted(p.name for p in copy.iterdir()) == ["copy_0.mcap", BAG_METADATA]
    assert main(["task_tree", "repair", str(bag)]) == 0
    assert _metadata(bag) == before  # rebuilt from the file: the same as the recorder wrote
    for directory in (bag, copy):
        with Reader(directory) as reader:
            assert reader.message_count == before["message_count"]


@pytest.mark.parametrize(
    ("metadata", "files", "error"),
    [
        ("{not: [yaml", ["task_trees_0.mcap"], "metadata.yaml: not YAML"),
        ("just a string\n", ["task_trees_0.mcap"], "no rosbag2_bagfile_information"),
        ("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n", [], "storage sqlite3 is not read"),
        ("rosbag2_bagfile_information:\n  storage_identifier: mcap\n", [], "relative_file_paths is not a list"),
        (
            "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [a_0.mcap, a_1.mcap]\n",
            ["a_0.mcap", "a_1.mcap"],
            "a bag of 2 files",
        ),
        (
            "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [../../x.mcap]\n",
            [],
            "names x.mcap, which is not in the bag",
        ),
        (None, [], "not a bag directory (no metadata.yaml, 0 .mcap files)"),
        (None, ["a.mcap", "b.mcap"], "not a bag directory (no metadata.yaml, 2 .mcap files)"),
        ("[" * 100_000, ["task_trees_0.mcap"], "metadata.yaml: not YAML"),
    ],
)
def test_a_directory_that_is_no_bag_is_one_error_line(
    metadata: str | None, files: list[str], error: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "bag"
    bag.mkdir()
    for name in files:
        shutil.copy(_support_file(tmp_path), bag / name)
    if metadata is not None:
        (bag / BAG_METADATA).write_text(metadata)
    with pytest.raises(RecordingError, match=re.escape(error)):
        read_recording(bag)
    for command in ("list", "repair"):
        assert main(["task_tree", command, str(bag)]) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("task_tree: ") and error in err, err


def _support_file(tmp_path: Path) -> Path:
    path = tmp_path / "valid.mcap"
    if not path.exists():
        events, _, _ = _support._run_scenario(seed=1, runs=1)
        _support._write(path, events)
    return path


def test_metadata_text_is_yaml_whatever_the_recorded_strings() -> None:
    custom = {"scenario": 'a "quoted"\nname: with\ttabs', "emoji": "🥛 milk", "lone": "\udcff", "yes": "no", "0": ""}
    text = metadata_yaml(BagInfo("x_0.mcap", [BagTopic("/odd: topic", "pkg/msg/T", None)], None, None, custom))
    info = yaml.safe_load(text)["rosbag2_bagfile_information"]
    assert info["custom_data"] == {**custom, "lone": "\ufffd"}
    (topic,) = info["topics_with_message_count"]
    assert topic["topic_metadata"]["name"] == "/odd: topic" and topic["topic_metadata"]["offered_qos_profiles"] == []
    assert info["message_count"] == 0 and info["starting_time"]["nanoseconds_since_epoch"] == 2**63 - 1  # as rosbag2


def test_list_shows_each_tree_s_span_and_its_top_level_tasks_by_object(
    scenario: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "task_trees"
    _record(bag, scenario["events"])
    assert main(["task_tree", "list", str(bag)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith(f"{bag}  (rosbag2 bag: task_trees_0.mcap, complete, ")
    real = scenario["trees"]["real/1"]
    milk, cup = real.roots
    span = cup.ended_at - (milk.started_at or milk.created_at)
    assert span > milk.duration + cup.duration - 1e-9  # the whole tree, not its first root
    (line,) = [line for line in out.splitlines() if line.strip().startswith("real/1 ")]
    assert line.split()[-6:] == ["succeeded", f"{span:.2f}", "s", "2", "top-level", "tasks"], line
    below = out.splitlines()[out.splitlines().index(line) + 1 : out.splitlines().index(line) + 3]
    assert [row.split()[:3] for row in below] == [
        ["transporting", "milk", "succeeded"],
        ["transporting-2", "cup", "succeeded"],
    ]
    assert below[0].endswith(f"{milk.duration:.2f} s") and below[1].endswith(f"{cup.duration:.2f} s")
    projected = {line.split()[0]: line for line in out.splitlines() if line.strip().startswith("projection/")}
    assert set(projected) == {"projection/1-0/0", "projection/1-0/1", "projection/1-1/0", "projection/1-1/1"}
    assert all(line.endswith(" milk" if "/1-0/" in t else " cup") for t, line in projected.items())
