"""Hostile and broken recordings, ``task_tree repair``, and node start-up errors.

Every malformed MCAP file of issue #16's classes (and more) must end the ``task_tree`` CLI with
one line ``task_tree: <file>: <reason>`` and exit code 1, within 2 s of CPU time and 200 MB; files that are
odd but valid (a huge sequence number, escape sequences, a deep tree) are shown with their
control characters escaped. The hypothesis tests feed random bytes and mutated valid
recordings (flips, truncations, length-field edits) to the reader, which must answer with a
RecordingError or a recording whose every tree renders, and nothing else. ``task_tree repair``
output must open in ``mcap``'s normal readers and ``rosbags``. The last tests start nodes with
bad parameters: one line on stderr and exit code 2.
"""

from __future__ import annotations

import json
import math
import os
import random
import struct
import subprocess
import sys
import tempfile
import textwrap
import zlib
from pathlib import Path
from typing import Any

import pytest
import zstandard
from foresight.render import printable, render_tree
from foresight.task_tree import TaskTree
from foresight_interfaces.msg import TaskTreeEvent
from foresight_ros.channels import PROJECTION_TASK_TREE_TOPIC, TASK_TREE_TOPIC
from foresight_ros.cli.task_tree import main
from foresight_ros.conversions import event_to_msg
from foresight_ros.dds import dds_environment
from foresight_ros.recording import (
    EVENT_TYPE,
    MAX_JSON_DEPTH,
    MAX_TREE_DEPTH,
    McapRecorder,
    RecordingError,
    message_definition,
    projection_rows,
    qos_profiles_yaml,
    read_recording,
    repair_recording,
)
from foresight_ros.recording.records import MAGIC, MAX_CHUNK_BYTES, MAX_RECORD_BYTES, ReadStatus, iter_records
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.configuration import set_hypothesis_home_dir
from rclpy.serialization import serialize_message
from spun import TEST_DOMAIN
from std_msgs.msg import String

set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "foresight-hypothesis")  # not .hypothesis/ in the checkout

ROOT = Path(os.environ.get("FORESIGHT_ROOT", Path(__file__).resolve().parents[3]))
BIN = ROOT / "install/foresight_ros/lib/foresight_ros"
FUZZ = settings(
    max_examples=100,
    deadline=2000,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)


# --- building MCAP files byte by byte ------------------------------------------------------------
def _s(text: str | bytes) -> bytes:
    data = text.encode() if isinstance(text, str) else text
    return struct.pack("<I", len(data)) + data


def _map(values: dict[str, str]) -> bytes:
    body = b"".join(_s(k) + _s(v) for k, v in values.items())
    return struct.pack("<I", len(body)) + body


def rec(opcode: int, body: bytes, length: int | None = None) -> bytes:
    """One record; ``length`` overrides the length field (a hostile one)."""
    return struct.pack("<BQ", opcode, len(body) if length is None else length) + body


def header() -> bytes:
    return rec(0x01, _s("ros2") + _s("hostile"))


DEFINITION = message_definition(EVENT_TYPE).encode()
QOS = {"offered_qos_profiles": qos_profiles_yaml(TASK_TREE_QOS)}


def schema(schema_id: int = 1, name: str = EVENT_TYPE, data: bytes = DEFINITION) -> bytes:
    return rec(0x03, struct.pack("<H", schema_id) + _s(name) + _s("ros2msg") + struct.pack("<I", len(data)) + data)


def channel(channel_id: int = 0, schema_id: int = 1, topic: str = TASK_TREE_TOPIC) -> bytes:
    return rec(0x04, struct.pack("<HH", channel_id, schema_id) + _s(topic) + _s("cdr") + _map(QOS))


def message(data: bytes, channel_id: int = 0, sequence: int = 0, log_time: int = 10**18) -> bytes:
    return rec(0x05, struct.pack("<HIQQ", channel_id, sequence, log_time, log_time) + data)


def chunk(
    records: bytes,
    compression: str = "zstd",
    size: int | None = None,
    crc: int | None = None,
    data_length: int | None = None,
) -> bytes:
    data = zstandard.ZstdCompressor().compress(records) if compression == "zstd" else records
    body = struct.pack(
        "<QQQI",
        0,
        0,
        len(records) if size is None else size,
        zlib.crc32(records) if crc is None else crc,
    )
    body += _s(compression) + struct.pack("<Q", len(data) if data_length is None else data_length) + data
    return rec(0x06, body)


def metadata(name: str, values: dict[str, str]) -> bytes:
    return rec(0x0C, _s(name) + _map(values))


def footer() -> bytes:
    return rec(0x0F, struct.pack("<I", 0)) + rec(0x02, struct.pack("<QQI", 0, 0, 0)) + MAGIC


def event(**fields: Any) -> bytes:
    """CDR of a TaskTreeEvent: a running root task ``t`` of tree ``real/1`` unless ``fields`` say otherwise."""
    msg = TaskTreeEvent()
    msg.tree_id, msg.path, msg.name, msg.status = "real/1", "t", "t", 1
    msg.created_at = msg.started_at = msg.ended_at = math.nan
    msg.parameters_json = "{}"
    for key, value in fields.items():
        setattr(msg, key, value)
    return bytes(serialize_message(msg))


def events_file(events: list[bytes], *, finished: bool = True, chunked: bool = True, extra: bytes = b"") -> bytes:
    """A task-tree recording of ``events`` (CDR), in one ZSTD chunk or as plain records."""
    messages = b"".join(message(e, sequence=i) for i, e in enumerate(events))
    body = chunk(schema() + channel() + messages) if chunked else schema() + channel() + messages
    return MAGIC + header() + extra + body + (footer() if finished else b"")


def tree_events(parents: list[tuple[str, str]], **fields: Any) -> list[bytes]:
    """One event per (path, parent path), sequence numbers in order."""
    return [
        event(path=p, parent_path=q, name=p.rsplit("/", 1)[-1] or "x", sequence=i, **fields)
        for i, (p, q) in enumerate(parents)
    ]


def _bomb_chunk(size: int) -> bytes:
    """A chunk record of zeros: a few KB that ZSTD turns into ``size`` bytes."""
    zeros = zstandard.ZstdCompressor(level=19).compress(b"\0" * size)
    body = struct.pack("<QQQI", 0, 0, size, 0) + _s("zstd") + struct.pack("<Q", len(zeros)) + zeros
    return rec(0x06, body)


def _many_events_bomb(count: int) -> bytes:
    """Tiny identical events (distinct paths cost bytes; one path repeated compresses to nothing)."""
    messages = b"".join(message(event(sequence=i), sequence=i) for i in range(count))
    return MAGIC + header() + chunk(schema() + channel() + messages) + footer()


def _deep_json(depth: int) -> str:
    return '{"a": ' * depth + "1" + "}" * depth


def _flipped_zstd() -> bytes:
    data = bytearray(events_file(tree_events([("t", ""), ("t/a", "t"), ("t/b", "t")] * 1)))
    start = data.index(b"zstd") + 4 + 8 + 10
    for i in range(start, start + 6):
        data[i] ^= 0x5A
    return bytes(data)


ESC = "\x1b]0;owned\x07\x1b[2J\x1b[31m"
MARKERS = "visualization_msgs/msg/MarkerArray"
STRING_CDR = bytes(serialize_message(String(data="x" * 50)))
CHAIN_5000 = [("n0", "")] + [(f"n{i}", f"n{i - 1}") for i in range(1, 5000)]
CHAIN_900 = [("n0", "")] + [(f"n{i}", f"n{i - 1}") for i in range(1, 900)]

# (case, file bytes, a fragment of the one-line error)
HOSTILE: list[tuple[str, bytes, str]] = [
    ("empty file", b"", "not a readable MCAP"),
    ("random bytes", random.Random(1).randbytes(4096), "not a readable MCAP"),
    ("magic only", MAGIC, "without a header record"),
    ("no header first", MAGIC + schema() + channel(), "the first record is not a header"),
    ("record of 2^62 bytes", MAGIC + header() + rec(0x06, b"\0" * 64, length=2**62), f"limit of {MAX_RECORD_BYTES}"),
    ("record of 1 TiB", MAGIC + header() + rec(0x05, b"\0" * 64, length=2**40), f"limit of {MAX_RECORD_BYTES}"),
    ("header of 2^64-1 bytes", MAGIC + rec(0x01, b"", length=2**64 - 1), "claims 18446744073709551615 bytes"),
    ("zstd chunk claiming 1 TiB", MAGIC + header() + chunk(schema(), size=2**40) + footer(), "claims 1099511627776"),
    (
        "zstd chunk claiming 2^62",
        MAGIC + header() + chunk(schema(), size=2**62) + footer(),
        "claims 4611686018427387904",
    ),
    ("chunk over the chunk limit", MAGIC + header() + chunk(schema(), size=MAX_CHUNK_BYTES + 1) + footer(), "limit"),
    ("zstd bomb 200 MB in 7 KB", MAGIC + header() + _bomb_chunk(200 * 2**20) + footer(), "may decompress to"),
    ("zstd bomb 3 x 40 MB", MAGIC + header() + _bomb_chunk(40 * 2**20) * 3 + footer(), "may decompress to"),
    ("many-events bomb", _many_events_bomb(40_000), "task-tree events"),
    (
        "chunk size lies (smaller)",
        MAGIC + header() + chunk(schema() + channel(), size=10) + footer(),
        "decompresses to",
    ),
    ("chunk size lies (larger)", MAGIC + header() + chunk(schema(), size=100_000) + footer(), "decompresses to"),
    ("flipped zstd bytes", _flipped_zstd(), "chunk at offset"),
    ("crc mismatch", MAGIC + header() + chunk(schema(), crc=12345) + footer(), "CRC mismatch"),
    ("chunk data length lies", MAGIC + header() + chunk(schema(), data_length=2**62) + footer(), "data bytes"),
    ("unknown compression", MAGIC + header() + chunk(schema(), compression="brotli") + footer(), "unknown compression"),
    ("inner record too long", MAGIC + header() + chunk(schema()[:-4], compression="") + footer(), "inner record"),
    ("inner length 2^63", MAGIC + header() + chunk(rec(0x03, b"x", length=2**63), compression="") + footer(), "claims"),
    ("message too short", MAGIC + header() + schema() + channel() + rec(0x05, b"\0\0\0") + footer(), "too short"),
    (
        "message on unknown channel",
        MAGIC + header() + schema() + channel() + message(event(), 7) + footer(),
        "unknown channel 7",
    ),
    ("channel of unknown schema", MAGIC + header() + schema() + channel(0, 9) + footer(), "unknown schema 9"),
    ("schema id 0", MAGIC + header() + schema(0) + footer(), "schema id 0"),
    ("schema redefined", MAGIC + header() + schema() + schema(1, "x/msg/Y") + footer(), "defined twice"),
    (
        "channel redefined",
        MAGIC + header() + schema() + channel() + channel(0, 1, "/other") + footer(),
        "defined twice",
    ),
    ("garbage in a schema", MAGIC + header() + rec(0x03, b"\x01\x00\xff\xff\xff\xff") + footer(), "malformed SCHEMA"),
    (
        "not UTF-8 topic",
        MAGIC + header() + schema() + rec(0x04, b"\0\0\1\0" + _s(b"\xff\xfe") + _s("cdr") + _map({})),
        "malformed",
    ),
    ("second header", MAGIC + header() + header() + footer(), "a second header"),
    ("garbage CDR", events_file([b"\x00\x01\x00\x00" + b"\xff" * 40]), "not a TaskTreeEvent"),
    ("truncated CDR", events_file([event()[:30]]), "not a TaskTreeEvent"),
    ("CDR string of 4 GiB", events_file([event()[:12] + b"\xf0\xff\xff\xff" + event()[16:]]), "not a TaskTreeEvent"),
    ("unknown status", events_file([event(status=7)]), "unknown task status"),
    ("bad JSON", events_file([event(parameters_json="{not json")]), "bad JSON"),
    ("JSON nested 100000 deep", events_file([event(parameters_json=_deep_json(100_000))]), "nested deeper"),
    (
        "JSON nested 500 deep",
        events_file([event(parameters_json=_deep_json(500))]),
        f"nested deeper than {MAX_JSON_DEPTH}",
    ),
    ("parameters a list", events_file([event(parameters_json="[1, 2]")]), "parameters are not a JSON object"),
    ("description a number", events_file([event(description_json="42")]), "description is not a JSON object"),
    ("description nonsense", events_file([event(description_json='{"type": 5, "x": [1]}')]), "does not rebuild a task"),
    ("tree 5000 deep", events_file(tree_events(CHAIN_5000), chunked=False), f"deeper than {MAX_TREE_DEPTH} levels"),
    ("its own parent", events_file(tree_events([("t", "t")])), "is its own parent"),
    ("a 2-cycle", events_file(tree_events([("a", "b"), ("b", "a")])), "cycle of parents"),
    ("a 3-cycle", events_file(tree_events([("r", ""), ("a", "c"), ("b", "a"), ("c", "b")])), "cycle of parents"),
    ("an orphan", events_file(tree_events([("t", ""), ("t/x/y", "t/x")])), "is an orphan"),
    ("child before parent", events_file(tree_events([("t/a", "t"), ("t", "")])), "comes before its parent"),
    (
        "parent changes",
        events_file(tree_events([("t", ""), ("u", ""), ("t/a", "t"), ("t/a", "u")])),
        "changes its parent",
    ),
    ("empty path", events_file(tree_events([("", "")])), "empty path"),
    ("escapes in an orphan's path", events_file(tree_events([("t", ""), (f"x{ESC}", f"p{ESC}")])), "is an orphan"),
]

# (case, file bytes, fragments stdout of `list` and `show --all` must contain) — odd but valid
ODD: list[tuple[str, bytes, list[str]]] = [
    ("sequence 2^63", events_file([event(sequence=0), event(sequence=2**63)]), ["MISSING 9223372036854775807 events"]),
    ("sequence 2^64-1", events_file([event(sequence=2**64 - 1)]), ["MISSING 18446744073709551615 events"]),
    (
        "escapes in failure, name, tree id",
        events_file(
            [
                event(
                    tree_id=f"real/{ESC}",
                    path=f"t{ESC}",
                    name="t",
                    status=3,
                    failure_type=f"f{ESC}",
                    failure_message=ESC,
                )
            ]
        ),
        ["\\x1b]0;owned\\x07\\x1b[2J"],
    ),
    (
        "escapes in metadata and topic",
        MAGIC
        + header()
        + metadata(f"m{ESC}", {"k": f"v{ESC}\u202e"})
        + schema()
        + channel(0, 1, f"/t{ESC}")
        + message(event())
        + footer(),
        ["v\\x1b]0;owned", "\\u202e"],
    ),
    ("tree 900 deep", events_file(tree_events(CHAIN_900), chunked=False), ["900 tasks"]),
    ("unfinished", events_file(tree_events([("t", ""), ("t/a", "t")]), finished=False), ["unfinished", "2 tasks"]),
    ("truncated tail", events_file([event()])[:-5], ["unfinished"]),
    (
        "record longer than the file",
        MAGIC + header() + schema() + channel() + message(event()) + rec(0x06, b"\0" * 10, length=10**6),
        ["unfinished"],
    ),
]

_PROBE = textwrap.dedent(
    """
    import contextlib, io, json, resource, sys, time
    from pathlib import Path
    from foresight_ros.cli.task_tree import main
    import zstandard, lz4.frame  # imported lazily by the reader: not part of a case's growth

    def vm_bytes():
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
        raise RuntimeError("no VmSize")

    # At most 200 MB more address space than after the imports: a bomb ends in MemoryError.
    base = vm_bytes()
    resource.setrlimit(resource.RLIMIT_AS, (base + 200 * 2**20, base + 200 * 2**20))
    results = []
    for path in sys.argv[2:]:
        for command in json.loads(sys.argv[1]):
            out, err = io.StringIO(), io.StringIO()
            start, cpu = time.perf_counter(), time.process_time()
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = main(["task_tree", *command, path])
            except BaseException as e:  # the test reports what escaped
                code = f"{type(e).__name__}: {str(e)[:300]}"
            results.append({"path": path, "command": command, "code": code, "stdout": out.getvalue()[-3000:],
                            "stderr": err.getvalue(), "seconds": time.perf_counter() - start,
                            "cpu_seconds": time.process_time() - cpu,
                            "vm_growth": vm_bytes() - base})
    print(json.dumps(results))
    """
)
COMMANDS = [["list"], ["show", "--all"], ["failures"], ["projections"]]


def _probe(folder: Path, cases: list[tuple[str, bytes]]) -> dict[str, list[dict[str, Any]]]:
    """Run every command on every file in one subprocess capped at +200 MB of address space."""
    paths = []
    for i, (_, data) in enumerate(cases):
        path = folder / f"case{i:03d}.mcap"
        path.write_bytes(data)
        paths.append(str(path))
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(COMMANDS), *paths],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads(done.stdout)
    by_case: dict[str, list[dict[str, Any]]] = {}
    for (case, _), path in zip(cases, paths, strict=True):
        by_case[case] = [r for r in results if r["path"] == path]
    return by_case


def _within_time(result: dict[str, Any]) -> bool:
    """2 s of the process's own CPU time (a shared, loaded machine stretches the wall clock, not
    the work), and a wall-clock bound ten times that for what waits without computing."""
    return result["cpu_seconds"] < 2.0 and result["seconds"] < 20.0


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict[str, Any]]]:
    return _probe(tmp_path_factory.mktemp("hostile"), [(case, data) for case, data, _ in HOSTILE])


@pytest.fixture(scope="module")
def odd(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict[str, Any]]]:
    return _probe(tmp_path_factory.mktemp("odd"), [(case, data) for case, data, _ in ODD])


@pytest.mark.parametrize(("case", "fragment"), [(case, fragment) for case, _, fragment in HOSTILE])
def test_each_hostile_recording_is_one_line_and_exit_1(
    hostile: dict[str, list[dict[str, Any]]], case: str, fragment: str
) -> None:
    for result in hostile[case]:
        where = (case, result["command"])
        assert result["code"] == 1, (where, result)
        lines = result["stderr"].splitlines()
        assert len(lines) == 1, (where, lines)
        assert lines[0].startswith(f"task_tree: {result['path']}: "), (where, lines)
        assert fragment in lines[0], (where, lines)
        assert "\x1b" not in result["stderr"] + result["stdout"]
        assert _within_time(result), (where, result["cpu_seconds"], result["seconds"])
        assert result["vm_growth"] < 200 * 2**20, (where, result["vm_growth"])


@pytest.mark.parametrize(("case", "fragments"), [(case, fragments) for case, _, fragments in ODD])
def test_odd_but_valid_recordings_are_shown_safely(
    odd: dict[str, list[dict[str, Any]]], case: str, fragments: list[str]
) -> None:
    results = odd[case]
    for result in results:
        where = (case, result["command"])
        assert result["code"] == 0, (where, result)
        assert "\x1b" not in result["stdout"] + result["stderr"] and "\u202e" not in result["stdout"], where
        assert _within_time(result), (where, result["cpu_seconds"], result["seconds"])
        assert result["vm_growth"] < 200 * 2**20, where
    listed = results[0]["stdout"] + results[1]["stdout"]
    assert all(f in listed for f in fragments), (case, listed[-1500:])


def _scene_file(topic: str, type_name: str, data: bytes, tree_id: str = "real/1") -> bytes:
    """One event of ``tree_id`` and, before it, one message of ``type_name`` on the scene topic ``topic``."""
    scene_schema = schema(2, type_name, message_definition(type_name).encode())
    scene_channel = rec(0x04, struct.pack("<HH", 1, 2) + _s(topic) + _s("cdr") + _map({}))
    records = schema() + channel() + scene_schema + scene_channel
    return MAGIC + header() + chunk(records + message(data, 1, log_time=1) + message(event(tree_id=tree_id))) + footer()


@pytest.mark.parametrize(
    ("topic", "type_name", "data", "tree_id", "fragment"),
    [
        ("/reality/scene", MARKERS, b"\x00\x01\x00\x00" + b"\xff" * 40, "real/1", "not a MarkerArray"),
        ("/reality/scene", MARKERS, b"\x00\x01\x00\x00\x05\x00\x00\x00", "real/1", "not a MarkerArray"),
        ("/projection/w0/scene", MARKERS, b"\x00\x01\x00\x00" + b"\xff" * 40, "projection/1-1/0", "not a MarkerArray"),
        ("/reality/scene", "std_msgs/msg/String", STRING_CDR, "real/1", "no /reality/scene recorded before"),
        ("/projection/w0/scene", "std_msgs/msg/String", STRING_CDR, "projection/1-1/0", "no ghost scene of tree"),
        ("/reality/scene_debug", MARKERS, b"\x00\x01\x00\x00" + b"\xff" * 40, "real/1", "no /reality/scene recorded"),
    ],
    ids=["garbage CDR", "truncated CDR", "garbage ghosts", "String scene", "String ghosts", "other topic"],
)
def test_render_of_a_corrupt_or_mistyped_scene_is_one_line_and_exit_1(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    topic: str,
    type_name: str,
    data: bytes,
    tree_id: str,
    fragment: str,
) -> None:
    """``task_tree render`` reads only MarkerArray channels as scenes; one that does not deserialize is an error."""
    path = tmp_path / "scene.mcap"
    path.write_bytes(_scene_file(topic, type_name, data, tree_id))
    assert main(["task_tree", "render", str(path), "--tree", tree_id, "-o", str(tmp_path / "x.png")]) == 1
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"task_tree: {path}: ") and fragment in lines[0], lines
    assert not (tmp_path / "x.png").exists()


def test_the_installed_cli_under_a_memory_cap(tmp_path: Path) -> None:
    """The real entry point in a process whose address space is capped: one line, exit 1, quickly."""
    exe = BIN / "task_tree"
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    cases = {
        "chunk2e62.mcap": MAGIC + header() + rec(0x06, b"\0" * 64, length=2**62),
        "bomb.mcap": MAGIC + header() + _bomb_chunk(200 * 2**20) + footer(),
        "cycle.mcap": events_file(tree_events([("a", "b"), ("b", "a")])),
    }
    for name, data in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        script = f"ulimit -v $(( $(ps -o vsz= -p $$) + 900000 )); exec {exe} list {path}"
        done = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=30, check=False)
        assert done.returncode == 1, (name, done.stderr)
        assert done.stderr.count("\n") == 1 and done.stderr.startswith(f"task_tree: {path}: "), done.stderr


# --- a valid recording and what repair makes of it -------------------------------------------------
def _small_run() -> tuple[list[tuple[str, dict[str, Any]]], dict[str, TaskTree]]:
    """A real tree and one projection tree, with parameters and failures: about 40 events."""
    clock = iter(range(1000))
    events: list[tuple[str, dict[str, Any]]] = []
    trees: dict[str, TaskTree] = {}
    for tree_id, topic in (("real/1", TASK_TREE_TOPIC), ("projection/1-1/0", PROJECTION_TASK_TREE_TOPIC)):
        tree = TaskTree(tree_id, clock=lambda: float(next(clock)))
        tree.add_listener(lambda e, topic=topic: events.append((topic, e)))
        root = tree.create("transporting")
        tree.start(root)
        for name in ("fetching", "delivering"):
            node = tree.create(name, root, parameters={"arm": "left", "tries": [1, 2, {"x": 0.5}]})
            tree.start(node)
            child = tree.create("navigating", node)
            tree.start(child)
            tree.fail(child, ValueError("blocked"))
            tree.succeed(node)
        runs = [{"run": 0, "tree_id": "projection/1-1/0", "outcome": "succeeded", "cost": 1.5, "failures": []}]
        projecting = tree.create("projecting", root, parameters={"runs": runs, "chosen-run": 0})
        tree.succeed(projecting)
        tree.succeed(root)
        trees[tree_id] = tree
    return events, trees


def _write(path: Path, events: list[tuple[str, dict[str, Any]]], *, close: bool = True, chunk_size: int = 2048) -> None:
    recorder = McapRecorder(path, {"seed": "1", "scenario": "hostile"}, chunk_size=chunk_size)
    recorder.add_topic(TASK_TREE_TOPIC, EVENT_TYPE, TASK_TREE_QOS)
    recorder.add_topic(PROJECTION_TASK_TREE_TOPIC, EVENT_TYPE, TASK_TREE_QOS)
    for i, (topic, e) in enumerate(events):
        recorder.write(topic, serialize_message(event_to_msg(e)), 10**18 + i * 1000)
        if (i + 1) % 10 == 0:
            recorder.flush()
    if close:
        recorder.close()


EVENTS, TREES = _small_run()


def _valid_file(folder: Path, name: str = "valid.mcap", **kwargs: Any) -> Path:
    path = folder / name
    _write(path, EVENTS, **kwargs)
    return path


def test_a_valid_recording_reads_back(tmp_path: Path) -> None:
    rec = read_recording(_valid_file(tmp_path))
    assert rec.complete and rec.trees() == TREES
    (row,) = projection_rows(rec)
    assert row.chosen and row.recorded and row.cost == 1.5


def test_a_tree_recorded_from_its_middle_is_left_out_and_the_others_are_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A recorder that joined late lost a tree's first events: that tree is set aside, not the file."""
    path = tmp_path / "late.mcap"
    _write(path, [(t, e) for t, e in EVENTS if not (e["tree_id"] == "real/1" and int(e["sequence"]) < 3)])
    rec = read_recording(path)
    assert rec.trees() == {"projection/1-1/0": TREES["projection/1-1/0"]}
    assert list(rec.unreadable) == ["real/1"] and "its first 3 events were not recorded" in rec.unreadable["real/1"]
    assert main(["task_tree", "list", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "projection/1-1/0" in out and "real/1" in out and "left out" in out
    assert err.count("\n") == 1 and "left out tree 'real/1'" in err
    assert main(["task_tree", "show", str(path), "--tree", "real/1"]) == 1
    err = capsys.readouterr().err
    assert err.endswith("(its first 3 events were not recorded)\n") and err.count("task_tree:") == 1
    # Without lost events a missing parent is a malformed file; with them, lost events explain only a
    # missing parent, not a cycle, a self-parent or a changed parent.
    path.write_bytes(events_file(tree_events([("t/a", "t"), ("t", "")])))
    with pytest.raises(RecordingError, match="comes before its parent"):
        read_recording(path)
    for parents, reason in (
        ([("r", ""), ("a", "b"), ("b", "a")], "cycle of parents"),
        ([("r", ""), ("t", "t")], "is its own parent"),
        ([("t", ""), ("u", ""), ("t/a", "t"), ("t/a", "u")], "changes its parent"),
    ):
        gapped = [event(path=p, parent_path=q, name="x", sequence=2 * i + 1) for i, (p, q) in enumerate(parents)]
        path.write_bytes(events_file(gapped))
        with pytest.raises(RecordingError, match=reason):
            read_recording(path)


def test_repair_makes_an_unfinished_recording_complete(tmp_path: Path) -> None:
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader

    unfinished = _valid_file(tmp_path, "killed.mcap", close=False)
    with open(unfinished, "rb") as f, pytest.raises(McapError):
        list(make_reader(f).iter_messages())  # what issue #16 found: the normal readers refuse it
    data = unfinished.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) - 100])  # kill -9 in the middle of writing the last chunk
    for source, dropped in ((unfinished, False), (cut, True)):
        before = read_recording(source)
        out = tmp_path / f"{source.stem}.fixed.mcap"
        code = main(["task_tree", "repair", str(source), "-o", str(out)])
        assert code == 0
        result = repair_recording(source, tmp_path / "again.mcap")
        assert (result.tail_offset is not None) == dropped and result.tail_bytes == (
            before.tail_bytes if dropped else 0
        )
        count = sum(len(v) for v in before.events.values())
        assert result.messages == count and result.channels == 2 and result.schemas == 1 and result.metadata == 1
        with open(out, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            assert summary is not None and summary.statistics is not None
            assert summary.statistics.message_count == count
            assert {c.topic for c in summary.channels.values()} == {TASK_TREE_TOPIC, PROJECTION_TASK_TREE_TOPIC}
            for c in summary.channels.values():
                assert c.metadata["offered_qos_profiles"] == QOS["offered_qos_profiles"]
                assert c.metadata["topic_type_hash"].startswith("RIHS01_")
            assert len(list(reader.iter_messages())) == count
            assert reader.get_header().profile == "ros2"
        with Reader(out) as bag:
            assert bag.message_count == count
        with AnyReader([out]) as bag:
            seqs = [bag.deserialize(raw, conn.msgtype).sequence for conn, _, raw in bag.messages()]
        assert len(seqs) == count
        after = read_recording(out)
        assert after.complete and after.trees() == before.trees() and after.metadata == before.metadata


def test_repair_in_place_and_of_a_complete_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _valid_file(tmp_path, "run.mcap", close=False)
    assert main(["task_tree", "repair", str(path)]) == 0
    out = capsys.readouterr().out
    assert "run.repaired.mcap" in out and "recovered" in out and "no truncated tail" in out
    assert main(["task_tree", "repair", str(path), "-o", str(path)]) == 0  # in place
    assert read_recording(path).complete
    assert main(["task_tree", "repair", str(path), "-o", str(path)]) == 0
    assert "was already complete" in capsys.readouterr().out
    (tmp_path / "junk.mcap").write_bytes(b"junk")
    assert main(["task_tree", "repair", str(tmp_path / "junk.mcap")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"task_tree: {tmp_path / 'junk.mcap'}: ")
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary file left behind


def test_malformed_projection_runs_fail_the_projections_command(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "runs.mcap"
    params = '{"runs": [1, "x"], "chosen-run": 0}'
    path.write_bytes(events_file([event(name="projecting", path="projecting", parameters_json=params)]))
    assert main(["task_tree", "list", str(path)]) == 0
    capsys.readouterr()
    assert main(["task_tree", "projections", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "runs: an entry is not an object" in err


def test_printable_escapes_what_a_terminal_acts_on() -> None:
    assert printable("ok ünïcode ✓") == "ok ünïcode ✓"
    assert printable("a\x1b[2Jb\nc\u202ed\x9b") == "a\\x1b[2Jb\\x0ac\\u202ed\\x9b"
    assert printable("x" * 50, 10) == "x" * 9 + "…"


# --- fuzzing -------------------------------------------------------------------------------------
def _exercise(path: Path) -> None:
    """Read ``path`` and use everything the CLI uses; only RecordingError may come out."""
    try:
        rec = read_recording(path, keep_messages=True)
        for tree_id in rec.tree_ids():
            tree = rec.tree(tree_id)
            render_tree(tree)
            rec.missing_events(tree_id)
            rec.gaps(tree_id, limit=10)
        projection_rows(rec)
    except RecordingError as e:
        assert "\n" not in str(e) and str(e)


_FOLDER = Path(tempfile.mkdtemp(prefix="foresight-fuzz-"))
VALID_CHUNKED = _valid_file(_FOLDER, "chunked.mcap").read_bytes()
VALID_PLAIN = events_file([serialize_message(event_to_msg(e)) for _, e in EVENTS], chunked=False)


def _offsets(data: bytes) -> list[int]:
    """Offsets of the top-level records of a well-formed file."""
    out, at = [], len(MAGIC)
    while at + 9 <= len(data):
        out.append(at)
        (length,) = struct.unpack_from("<Q", data, at + 1)
        at += 9 + length
    return out


def _fuzz_file(data: bytes) -> Path:
    path = _FOLDER / "fuzz.mcap"
    path.write_bytes(data)
    return path


@FUZZ
@given(st.binary(max_size=2048), st.booleans())
def test_fuzz_random_bytes(data: bytes, with_magic: bool) -> None:
    _exercise(_fuzz_file((MAGIC + header() if with_magic else b"") + data))


_BASES = st.sampled_from([VALID_CHUNKED, VALID_PLAIN])


@FUZZ
@given(_BASES, st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.integers(1, 255)), min_size=1, max_size=8))
def test_fuzz_flipped_bytes(base: bytes, flips: list[tuple[float, int]]) -> None:
    data = bytearray(base)
    for where, mask in flips:
        data[int(where * len(data))] ^= mask
    _exercise(_fuzz_file(bytes(data)))


@FUZZ
@given(_BASES, st.floats(0, 1))
def test_fuzz_truncated(base: bytes, where: float) -> None:
    _exercise(_fuzz_file(base[: int(where * len(base))]))


_LENGTHS = st.sampled_from([0, 1, 8, 21, 22, 2**31, 2**32 - 1, 2**62, 2**63, 2**64 - 1]) | st.integers(0, 2**64 - 1)


@FUZZ
@given(_BASES, st.data())
def test_fuzz_length_fields(base: bytes, data: st.DataObject) -> None:
    """Record lengths, and any 4- or 8-byte field inside a record (chunk sizes, string lengths)."""
    raw = bytearray(base)
    offsets = _offsets(base)
    at = data.draw(st.sampled_from(offsets), label="record")
    value = data.draw(_LENGTHS, label="value")
    if data.draw(st.booleans(), label="inner field"):
        (length,) = struct.unpack_from("<Q", raw, at + 1)
        field_at = at + 9 + data.draw(st.integers(0, max(0, length - 8)), label="field")
        size = data.draw(st.sampled_from([4, 8]), label="size")
        struct.pack_into("<Q" if size == 8 else "<I", raw, field_at, value % 2 ** (8 * size))
    else:
        struct.pack_into("<Q", raw, at + 1, value)
    _exercise(_fuzz_file(bytes(raw)))


@FUZZ
@given(st.lists(st.sampled_from(["t", "t/a", "t/b", "u", "t/a/c", ""]), min_size=1, max_size=12), st.data())
def test_fuzz_tree_structures(paths: list[str], data: st.DataObject) -> None:
    """Random parents (self, cycles, orphans, out of order): a checked tree or a RecordingError."""
    parents = [(p, data.draw(st.sampled_from(["", "t", "t/a", "u", p]), label="parent")) for p in paths]
    statuses = data.draw(st.lists(st.integers(0, 6), min_size=len(parents), max_size=len(parents)), label="status")
    events = [
        event(path=p, parent_path=q, name=p or "x", sequence=i, status=s)
        for i, ((p, q), s) in enumerate(zip(parents, statuses, strict=True))
    ]
    _exercise(_fuzz_file(events_file(events)))


def test_iter_records_reports_a_truncated_tail(tmp_path: Path) -> None:
    data = events_file([event()], finished=False)
    (tmp_path / "t.mcap").write_bytes(data[:-3])
    status = ReadStatus()
    records = list(iter_records(tmp_path / "t.mcap", status))
    assert (
        not status.complete
        and status.tail_offset is not None
        and status.tail_bytes == len(data) - 3 - status.tail_offset
    )
    assert [type(r).__name__ for r in records] == ["Header"]


# --- node start-up errors ------------------------------------------------------------------------
def _start(node: str, *ros_args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    exe = BIN / node
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    env = dds_environment({**os.environ, "ROS_DOMAIN_ID": str(TEST_DOMAIN)})
    return subprocess.run(
        [str(exe), "--ros-args", *ros_args], capture_output=True, text=True, timeout=timeout, check=False, env=env
    )


def _own_lines(stderr: str, node: str) -> list[str]:
    """stderr without pybullet's build banner and rcl's own log lines."""
    return [
        line
        for line in stderr.splitlines()
        if line and not line.startswith(("pybullet build time", "[ERROR] [", "[WARN] ["))
    ]


BAD_YAML = "name: [\n"


@pytest.mark.parametrize(
    ("node", "args", "fragment"),
    [
        ("perception_stub", ["-p", "scenario:={bad}"], "bad.yaml: YAML: line 2"),
        ("pr2_motion", ["-p", "scenario:={huge}"], "map.x: 400 m is larger than the maximum 50 m"),
        ("projection_world", ["-p", "scenario:=no_such_scenario"], "no scenario file"),
        ("pr2_motion", ["-p", "seed:=abc"], "expecting type 'INTEGER'"),
        ("perception_stub", ["-p", "seed:=-5"], "out of range"),
        ("perception_stub", ["-p", "seed:="], "failed to initialize rcl"),
        ("task_tree_recorder", ["-p", "output:=/proc/no/such/dir/x.mcap"], "No such file or directory"),
        (
            "task_tree_recorder",
            ["-p", "context_topics:=['/projection/*/scene:no_such_pkg/msg/X']"],
            "context topic /projection/*/scene: package no_such_pkg is not in the ament index",
        ),
        ("task_tree_recorder", ["-p", "context_topics:=['/x:std_msgs/msg/Nope']"], "Nope is not installed"),
    ],
)
def test_a_node_that_cannot_start_prints_one_line_and_exits_2(
    tmp_path: Path, node: str, args: list[str], fragment: str
) -> None:
    (tmp_path / "bad.yaml").write_text(BAD_YAML)
    (tmp_path / "huge.yaml").write_text("name: huge\nmap: {x: [0, 400], y: [0, 4]}\n")
    args = [a.format(bad=tmp_path / "bad.yaml", huge=tmp_path / "huge.yaml") for a in args]
    done = _start(node, *args)
    lines = _own_lines(done.stderr, node)
    assert done.returncode == 2, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert len(lines) == 1 and lines[0].startswith(f"{node}: ") and fragment in lines[0], lines


def test_startup_message_is_one_line() -> None:
    from foresight_ros.runtime import startup_message

    assert startup_message("n", ValueError("a\nb\x1bc")) == "n: a b\\x1bc"
    assert (
        startup_message("n", FileNotFoundError(2, "No such file or directory", "/x"))
        == "n: No such file or directory: /x"
    )
    assert len(startup_message("n", ValueError("x" * 5000))) <= 503
