"""rosbag2 bag directories: one MCAP file plus the ``metadata.yaml`` that rosbag2 writes on Jazzy.

A bag directory ``task_trees/`` holds ``task_trees_0.mcap`` (what ``ros2 bag record -o task_trees``
names it) and ``metadata.yaml`` in rosbag2's format version 9: the storage (``mcap``), start and
duration, per topic its name, type, ``cdr``, the offered QoS profiles as a YAML list, the type hash
and its message count, the file list, ``custom_data`` (the recording's seed, scenario, version) and
``ros_distro``. Every key that rosbag2's Jazzy decoder reads is written, so ``ros2 bag info`` and
``rosbags`` (``rosbags.rosbag2.Reader``) open the directory as a bag.

:func:`metadata_yaml` writes the text, :func:`write_metadata` replaces the file atomically (a kill
never leaves half of it), :func:`bag_info` rebuilds it from the MCAP file (what ``task_tree
repair`` does, as ``ros2 bag reindex`` would), and :func:`recording_file` finds the MCAP file of a
directory or takes a file as it is.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from typing import Any

from foresight.render import printable
from mcap.records import Channel, Message, Metadata, Schema
from rclpy.qos import QoSProfile

from .records import ReadStatus, RecordingError, iter_records
from .schema import qos_from_yaml, qos_profiles_yaml

__all__ = [
    "BAG_METADATA",
    "BAG_VERSION",
    "MAX_METADATA_BYTES",
    "BagInfo",
    "BagTopic",
    "bag_file_name",
    "bag_info",
    "metadata_yaml",
    "recording_file",
    "write_metadata",
]

BAG_METADATA = "metadata.yaml"
BAG_VERSION = 9
"""rosbag2's metadata format on Jazzy (QoS profiles as a YAML list with named policies)."""
ROS_DISTRO = "jazzy"
MAX_METADATA_BYTES = 16 * 1024 * 1024
"""Largest ``metadata.yaml`` read (ours are a few kilobytes)."""
_EMPTY_START = 2**63 - 1
"""rosbag2's starting time of a bag without messages (the largest time point)."""
_PLAIN = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/")
_WORDS = frozenset({"true", "false", "yes", "no", "on", "off", "null", "y", "n"})
"""Plain scalars YAML reads as something other than a string."""


@dataclass(frozen=True)
class BagTopic:
    """One topic of a bag: what rosbag2 writes about it."""

    name: str
    type_name: str
    qos: QoSProfile | None
    """The offered QoS (None: unknown, written as an empty list)."""
    type_hash: str = ""
    messages: int = 0


@dataclass(frozen=True)
class BagInfo:
    """What ``metadata.yaml`` says of a bag of one MCAP file."""

    file: str
    """The MCAP file's name, relative to the bag directory."""
    topics: Sequence[BagTopic]
    start_ns: int | None
    """Log time of the first message (None: no messages)."""
    end_ns: int | None
    custom_data: Mapping[str, str] = field(default_factory=dict)

    @property
    def messages(self) -> int:
        """Messages in the bag."""
        return sum(t.messages for t in self.topics)


def bag_file_name(directory: str | os.PathLike[str]) -> str:
    """The MCAP file of bag ``directory``: ``<name>_0.mcap``, as ``ros2 bag record -o <name>`` names it."""
    return f"{Path(directory).name}_0.mcap"


def _quote(text: str) -> str:
    """``text`` as a YAML scalar: plain when it is a ROS name, else double-quoted with escapes."""
    if text and set(text) <= _PLAIN and not text[0].isdigit() and text.lower() not in _WORDS:
        return text
    out = ['"']
    for ch in text:
        code = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 0x20 <= code < 0x7F:
            out.append(ch)
        elif 0xD800 <= code <= 0xDFFF:
            out.append("\\ufffd")  # a lone surrogate is no character: YAML parsers refuse it
        elif code <= 0xFFFF:
            out.append(f"\\u{code:04x}")
        else:
            out.append(f"\\U{code:08x}")
    out.append('"')
    return "".join(out)


def _indented(text: str, spaces: int) -> list[str]:
    return [" " * spaces + line for line in text.splitlines()]


def metadata_yaml(info: BagInfo) -> str:
    """The ``metadata.yaml`` text of ``info``, as rosbag2 (Jazzy, version 9) writes it."""
    start = _EMPTY_START if info.start_ns is None else info.start_ns
    duration = 0 if info.start_ns is None or info.end_ns is None else max(0, info.end_ns - info.start_ns)
    timing = [f"starting_time:\n  nanoseconds_since_epoch: {start}", f"duration:\n  nanoseconds: {duration}"]
    lines = [
        "rosbag2_bagfile_information:",
        f"  version: {BAG_VERSION}",
        "  storage_identifier: mcap",
        f"  duration:\n    nanoseconds: {duration}",
        f"  starting_time:\n    nanoseconds_since_epoch: {start}",
        f"  message_count: {info.messages}",
        "  topics_with_message_count:" + ("" if info.topics else " []"),
    ]
    for topic in info.topics:
        lines += [
            "    - topic_metadata:",
            f"        name: {_quote(topic.name)}",
            f"        type: {_quote(topic.type_name)}",
            "        serialization_format: cdr",
        ]
        if topic.qos is None:
            lines.append("        offered_qos_profiles: []")
        else:
            lines += ["        offered_qos_profiles:", *_indented(qos_profiles_yaml(topic.qos), 10)]
        lines += [f"        type_description_hash: {_quote(topic.type_hash)}", f"      message_count: {topic.messages}"]
    lines += [
        '  compression_format: ""',
        '  compression_mode: ""',
        "  relative_file_paths:",
        f"    - {_quote(info.file)}",
        "  files:",
        f"    - path: {_quote(info.file)}",
        *_indented("\n".join(timing), 6),
        f"      message_count: {info.messages}",
        "  custom_data:" + ("" if info.custom_data else " ~"),
        *(f"    {_quote(str(k))}: {_quote(str(v))}" for k, v in info.custom_data.items()),
        f"  ros_distro: {ROS_DISTRO}",
    ]
    return "\n".join(lines) + "\n"


def write_metadata(directory: str | os.PathLike[str], info: BagInfo) -> Path:
    """Replace ``directory/metadata.yaml`` with ``info``'s, atomically (written beside it, then renamed)."""
    directory = Path(directory)
    target = directory / BAG_METADATA
    fd, temp_name = tempfile.mkstemp(prefix=f".{BAG_METADATA}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(metadata_yaml(info))
            os.fchmod(f.fileno(), 0o644)  # mkstemp's 0600 would hide the bag from other users
        os.replace(temp_name, target)
    finally:
        Path(temp_name).unlink(missing_ok=True)
    return target


def bag_info(path: str | os.PathLike[str], custom_name: str = "") -> BagInfo:
    """The metadata of MCAP file ``path`` rebuilt from its records (counts, times, topics in file order).

    ``custom_data`` comes from its metadata record ``custom_name`` (if given and present). Raises
    :class:`RecordingError` for a malformed file or a channel whose QoS cannot be read.
    """
    path = Path(path)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    custom: dict[str, str] = {}
    start: int | None = None
    end: int | None = None
    for record in iter_records(path, ReadStatus()):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
            start = record.log_time if start is None else min(start, record.log_time)
            end = record.log_time if end is None else max(end, record.log_time)
        elif isinstance(record, Metadata) and custom_name and record.name == custom_name:
            custom = dict(record.metadata)
    topics = []
    for channel in channels.values():
        schema = schemas.get(channel.schema_id)
        offered = channel.metadata.get("offered_qos_profiles", "")
        try:
            qos = qos_from_yaml(offered) if offered.strip() else None
        except RecordingError as e:
            raise RecordingError(f"topic {printable(channel.topic, 80)}: {e}") from None
        topics.append(
            BagTopic(
                name=channel.topic,
                type_name=schema.name if schema else "",
                qos=qos,
                type_hash=channel.metadata.get("topic_type_hash", ""),
                messages=counts.get(channel.id, 0),
            )
        )
    return BagInfo(file=path.name, topics=topics, start_ns=start, end_ns=end, custom_data=custom)


def _read_metadata(directory: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of ``directory/metadata.yaml``, checked for what we read."""
    import yaml

    where = directory / BAG_METADATA
    try:
        with where.open("rb") as f:
            data = f.read(MAX_METADATA_BYTES + 1)
    except OSError as e:
        raise RecordingError(f"{where}: cannot read: {e.strerror or e}") from None
    if len(data) > MAX_METADATA_BYTES:
        raise RecordingError(f"{where}: larger than {MAX_METADATA_BYTES} bytes")
    try:
        loaded = yaml.safe_load(data)
    except (yaml.YAMLError, RecursionError, UnicodeDecodeError) as e:
        raise RecordingError(f"{where}: not YAML ({type(e).__name__})") from None
    info = loaded.get("rosbag2_bagfile_information") if isinstance(loaded, dict) else None
    if not isinstance(info, dict):
        raise RecordingError(f"{where}: no rosbag2_bagfile_information")
    return info


def recording_file(path: str | os.PathLike[str]) -> Path:
    """The MCAP file to read: ``path`` itself, or the one file of bag directory ``path``.

    A directory's ``metadata.yaml`` names the file; without one (lost, never written) the
    directory's only ``*.mcap`` file is taken. Raises :class:`RecordingError` otherwise.
    """
    path = Path(path)
    if path.is_file():
        return path
    if not path.is_dir():
        raise RecordingError(f"{path}: no such file or bag directory")
    if not (path / BAG_METADATA).is_file():
        found = sorted(p for p in path.glob("*.mcap") if p.is_file())
        if len(found) == 1:
            return found[0]
        raise RecordingError(f"{path}: not a bag directory (no {BAG_METADATA}, {len(found)} .mcap files)")
    info = _read_metadata(path)
    storage = info.get("storage_identifier")
    if storage != "mcap":
        raise RecordingError(f"{path}: storage {printable(str(storage), 40)} is not read (only mcap)")
    files = info.get("relative_file_paths")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        raise RecordingError(f"{path / BAG_METADATA}: relative_file_paths is not a list of names")
    if len(files) != 1:
        raise RecordingError(f"{path}: a bag of {len(files)} files (only bags of one file are read)")
    file = path / PurePath(files[0]).name  # inside the bag, like rosbag2 and rosbags
    if not file.is_file():
        raise RecordingError(f"{path}: {BAG_METADATA} names {printable(file.name, 200)}, which is not in the bag")
    return file
