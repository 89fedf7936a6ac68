"""Unfinished recordings rewritten complete (summary, indexes, footer): rosbag2 calls this reindexing.

The records come from :func:`~foresight_ros.recording.records.iter_records`, so a hostile file
is refused with a :class:`RecordingError` before anything is written, and the output replaces
its target only once it is complete. :func:`repair_bag` does it to a bag directory's file and then
rebuilds its ``metadata.yaml`` from the repaired file (counts, times and topics, like ``ros2 bag
reindex``), also where that file is missing.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from .bag import BAG_METADATA, bag_file_name, bag_info, recording_file, write_metadata
from .records import ReadStatus, RecordingError, iter_records
from .writer import METADATA_NAME

__all__ = ["RepairResult", "repair_bag", "repair_recording"]


@dataclass(frozen=True)
class RepairResult:
    """What :func:`repair_recording` recovered."""

    source: Path
    output: Path
    was_complete: bool
    messages: int
    schemas: int
    channels: int
    metadata: int
    attachments: int
    tail_offset: int | None
    """Where the dropped incomplete record started (None: nothing dropped)."""
    tail_bytes: int
    reason: str
    """Why the source was unfinished ("" when it was complete)."""


def repair_recording(source: str | os.PathLike[str], output: str | os.PathLike[str]) -> RepairResult:
    """Rewrite ``source`` (typically unfinished) into a complete MCAP file ``output``.

    Keeps the header's profile and library, every schema, every channel with its metadata
    (``offered_qos_profiles``, ``topic_type_hash``), metadata records, attachments and every
    complete message (sequence, log and publish time), written in ZSTD chunks followed by a
    summary with statistics, chunk and message indexes and a footer. An incomplete last record
    is dropped. ``output`` may equal ``source``: the new file replaces it only once it is
    complete. Raises :class:`RecordingError` for a file that is malformed, not just unfinished.
    """
    source, output = Path(source), Path(output)
    status = ReadStatus()
    records = iter_records(source, status)
    header = next(records, None)
    if not isinstance(header, Header):
        raise RecordingError("no header record: nothing to repair")
    output.parent.mkdir(parents=True, exist_ok=True)
    fd, temp_name = tempfile.mkstemp(prefix=f".{output.name}.", suffix=".tmp", dir=output.parent)
    temp = Path(temp_name)
    counts = {"messages": 0, "metadata": 0, "attachments": 0}
    schema_ids: dict[int, int] = {}
    channel_ids: dict[int, int] = {}
    try:
        with os.fdopen(fd, "wb") as f:
            writer = Writer(f, compression=CompressionType.ZSTD)
            writer.start(profile=header.profile, library=header.library)
            for record in records:
                if isinstance(record, Schema):
                    schema_ids[record.id] = writer.register_schema(record.name, record.encoding, record.data)
                elif isinstance(record, Channel):
                    channel_ids[record.id] = writer.register_channel(
                        topic=record.topic,
                        message_encoding=record.message_encoding,
                        schema_id=schema_ids.get(record.schema_id, 0),
                        metadata=dict(record.metadata),
                    )
                elif isinstance(record, Message):
                    writer.add_message(
                        channel_id=channel_ids[record.channel_id],
                        log_time=record.log_time,
                        data=record.data,
                        publish_time=record.publish_time,
                        sequence=record.sequence,
                    )
                    counts["messages"] += 1
                elif isinstance(record, Metadata):
                    writer.add_metadata(record.name, dict(record.metadata))
                    counts["metadata"] += 1
                elif isinstance(record, Attachment):
                    writer.add_attachment(
                        record.create_time, record.log_time, record.name, record.media_type, record.data
                    )
                    counts["attachments"] += 1
            writer.finish()
        os.replace(temp, output)
    finally:
        temp.unlink(missing_ok=True)
    return RepairResult(
        source=source,
        output=output,
        was_complete=status.complete,
        messages=counts["messages"],
        schemas=len(schema_ids),
        channels=len(channel_ids),
        metadata=counts["metadata"],
        attachments=counts["attachments"],
        tail_offset=status.tail_offset,
        tail_bytes=status.tail_bytes,
        reason=status.error,
    )


def repair_bag(source: str | os.PathLike[str], output: str | os.PathLike[str] | None = None) -> RepairResult:
    """Repair bag directory ``source`` in place, or into the new bag directory ``output``.

    Its MCAP file (named by ``metadata.yaml``, or the directory's only one) is rewritten complete
    (:func:`repair_recording`), then ``metadata.yaml`` is rebuilt from it; leftovers of a
    ``metadata.yaml`` being replaced when the recorder was killed are removed.
    """
    source = Path(source)
    file = recording_file(source)
    target = source if output is None else Path(output)
    target.mkdir(parents=True, exist_ok=True)
    same = target.resolve() == source.resolve()
    result = repair_recording(file, target / (file.name if same else bag_file_name(target)))
    write_metadata(target, bag_info(result.output, METADATA_NAME))
    for leftover in target.glob(f".{BAG_METADATA}.*.tmp"):
        leftover.unlink(missing_ok=True)
    return result
