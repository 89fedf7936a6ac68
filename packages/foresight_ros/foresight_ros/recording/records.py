"""MCAP records read within limits: any file ends in records or one :class:`RecordingError`.

:func:`iter_records` reads a file front to back like ``mcap``'s ``StreamReader`` (whose record
parsers it uses), but checks every length before it allocates, so any file — truncated,
corrupt or hostile — ends in records or one :class:`RecordingError`, in bounded time and
memory. The limits (documented in ``docs/task_trees.md``):

- a record is at most :data:`MAX_RECORD_BYTES` (256 MiB) and never longer than what is left
  of the file; a chunk decompresses to at most :data:`MAX_CHUNK_BYTES` (256 MiB), exactly its
  declared size, with a matching CRC;
- a file decompresses to at most :data:`MAX_DECOMPRESSED_BYTES` (2 GiB) in all, and to at most
  :data:`MAX_COMPRESSION_RATIO` times its own size plus 1 MiB (a 13 KB file: 14 MB at most,
  where ZSTD would turn it into gigabytes);
- schema and channel ids are unique, a channel's schema and a message's channel are known.

A file that simply stops — after a record, or inside the last one (a recorder killed with
``kill -9``, a copy of a file still being written) — is *unfinished*: the records before the
break are returned, and :class:`ReadStatus` says where the tail starts and how many bytes it
has. Anything else is malformed and raises.

:func:`foresight_ros.recording.repair.repair_recording` rewrites an unfinished file into a
complete one.
"""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Footer, Header, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE

__all__ = [
    "MAGIC",
    "MAX_CHUNK_BYTES",
    "MAX_COMPRESSION_RATIO",
    "MAX_DECOMPRESSED_BYTES",
    "MAX_RECORD_BYTES",
    "ReadStatus",
    "RecordingError",
    "iter_records",
]

MAGIC = b"\x89MCAP0\r\n"
MAX_RECORD_BYTES = 256 * 1024 * 1024
"""Longest record accepted (a chunk's compressed bytes included)."""
MAX_CHUNK_BYTES = 256 * 1024 * 1024
"""Largest decompressed chunk."""
MAX_DECOMPRESSED_BYTES = 2 * 1024 * 1024 * 1024
"""Most bytes all chunks of one file may decompress to."""
MAX_COMPRESSION_RATIO = 1000
"""A file decompresses to at most this many times its own size (plus 1 MiB)."""
_RATIO_SLACK = 1024 * 1024
_PREFIX = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")
_CHUNK_HEAD = struct.Struct("<QQQII")


class RecordingError(Exception):
    """A recording cannot be read: missing, not MCAP, malformed, beyond a limit, or not a task-tree file."""


@dataclass
class ReadStatus:
    """How far :func:`iter_records` got; filled in while it runs."""

    size: int = 0
    """File size, bytes."""
    complete: bool = False
    """The footer and the closing magic were read."""
    error: str = ""
    """Why the file is unfinished ("" when complete)."""
    tail_offset: int | None = None
    """Where an incomplete last record starts (None: the file stops between records)."""
    tail_bytes: int = 0
    """Bytes of that incomplete record (dropped)."""
    decompressed: int = 0
    """Bytes decompressed so far."""


class _Truncated(Exception):
    """The file ends inside the record at ``offset``."""

    def __init__(self, offset: int) -> None:
        super().__init__(offset)
        self.offset = offset


def _parse(parser: Callable[[ReadDataStream], McapRecord], body: bytes) -> McapRecord:
    """One record body through ``mcap``'s parser; bounded, since it reads from ``body`` only."""
    return parser(ReadDataStream(io.BytesIO(body)))


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    """At most ``size + 1`` bytes of decompressed ``data`` (never what a frame header claims)."""
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard

        try:
            reader = zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data))
            parts: list[bytes] = []
            got = 0
            while got <= size:
                part = reader.read(size + 1 - got)
                if not part:
                    break
                parts.append(part)
                got += len(part)
            return b"".join(parts)
        except zstandard.ZstdError as e:
            raise RecordingError(f"zstd: {e}") from None
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        try:
            return bytes(lz4.frame.LZ4FrameDecompressor().decompress(data, max_length=size + 1))
        except RuntimeError as e:
            raise RecordingError(f"lz4: {e}") from None
    raise RecordingError(f"unknown compression {compression[:40]!r}")


class _Reader:
    """The validating state of one pass over a file."""

    def __init__(self, f: IO[bytes], status: ReadStatus) -> None:
        self.f = f
        self.status = status
        self.offset = 0
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.budget = min(MAX_DECOMPRESSED_BYTES, MAX_COMPRESSION_RATIO * status.size + _RATIO_SLACK)

    def frame(self) -> tuple[int, int, bytes] | None:
        """(opcode, offset, body) of the next top-level record; None at the end of the file."""
        start = self.offset
        prefix = self.f.read(_PREFIX.size)
        if not prefix:
            return None
        if len(prefix) < _PREFIX.size:
            raise _Truncated(start)
        opcode, length = _PREFIX.unpack(prefix)
        if length > MAX_RECORD_BYTES:
            raise RecordingError(
                f"record at offset {start} (opcode 0x{opcode:02x}) claims {length} bytes, "
                f"more than the limit of {MAX_RECORD_BYTES}"
            )
        if length > self.status.size - start - _PREFIX.size:
            raise _Truncated(start)
        body = self.f.read(length)
        if len(body) < length:  # the file shrank while being read
            raise _Truncated(start)
        self.offset = start + _PREFIX.size + length
        return opcode, start, body

    def schema(self, record: Schema, where: str) -> Schema | None:
        if record.id == 0:
            raise RecordingError(f"{where}: schema id 0 is reserved")
        known = self.schemas.get(record.id)
        if known is not None:
            if (known.name, known.encoding, known.data) != (record.name, record.encoding, record.data):
                raise RecordingError(f"{where}: schema {record.id} defined twice, differently")
            return None
        self.schemas[record.id] = record
        return record

    def channel(self, record: Channel, where: str) -> Channel | None:
        if record.schema_id != 0 and record.schema_id not in self.schemas:
            raise RecordingError(f"{where}: channel {record.id} refers to unknown schema {record.schema_id}")
        known = self.channels.get(record.id)
        if known is not None:
            same = (known.topic, known.schema_id, known.message_encoding, known.metadata)
            if same != (record.topic, record.schema_id, record.message_encoding, record.metadata):
                raise RecordingError(f"{where}: channel {record.id} defined twice, differently")
            return None
        self.channels[record.id] = record
        return record

    def message(self, body: bytes | memoryview, where: str) -> Message:
        if len(body) < _MESSAGE.size:
            raise RecordingError(f"{where}: message record of {len(body)} bytes is too short")
        channel_id, sequence, log_time, publish_time = _MESSAGE.unpack_from(body)
        if channel_id not in self.channels:
            raise RecordingError(f"{where}: message on unknown channel {channel_id}")
        return Message(
            channel_id=channel_id,
            sequence=sequence,
            log_time=log_time,
            publish_time=publish_time,
            data=bytes(body[_MESSAGE.size :]),
        )

    def chunk(self, body: bytes, where: str) -> Iterator[McapRecord]:
        """The schemas, channels and messages of one chunk record."""
        if len(body) < _CHUNK_HEAD.size:
            raise RecordingError(f"{where}: chunk record of {len(body)} bytes is too short")
        _, _, size, crc, name_length = _CHUNK_HEAD.unpack_from(body)
        at = _CHUNK_HEAD.size + name_length
        if at + 8 > len(body):
            raise RecordingError(f"{where}: chunk header longer than its record")
        try:
            compression = body[_CHUNK_HEAD.size : at].decode()
        except UnicodeDecodeError:
            raise RecordingError(f"{where}: chunk compression name is not UTF-8") from None
        (data_length,) = struct.unpack_from("<Q", body, at)
        if data_length != len(body) - at - 8:
            raise RecordingError(f"{where}: chunk says {data_length} data bytes, its record holds {len(body) - at - 8}")
        if size > MAX_CHUNK_BYTES:
            raise RecordingError(
                f"{where}: chunk claims {size} bytes decompressed, more than the limit {MAX_CHUNK_BYTES}"
            )
        data = body[at + 8 :]
        if compression:
            left = self.budget - self.status.decompressed
            if size > left:
                raise RecordingError(
                    f"{where}: chunk claims {size} bytes decompressed; the file may decompress to "
                    f"{self.budget} bytes in all ({MAX_COMPRESSION_RATIO}x its size + 1 MiB), {left} are left"
                )
            self.status.decompressed += size
        try:
            raw = _decompress(compression, data, size)
        except RecordingError as e:
            raise RecordingError(f"{where}: {e}") from None
        if len(raw) != size:
            raise RecordingError(f"{where}: chunk decompresses to {len(raw)} bytes, not the {size} it claims")
        if crc != 0 and zlib.crc32(raw) != crc:
            raise RecordingError(f"{where}: chunk CRC mismatch (corrupt data)")
        view = memoryview(raw)
        pos = 0
        while pos < len(view):
            inner = f"{where}, inner record at {pos}"
            if pos + _PREFIX.size > len(view):
                raise RecordingError(f"{inner}: truncated")
            opcode, length = _PREFIX.unpack_from(view, pos)
            start, pos = pos + _PREFIX.size, pos + _PREFIX.size + length
            if pos > len(view):
                raise RecordingError(f"{inner}: claims {length} bytes, the chunk has {len(view) - start} left")
            if opcode == Opcode.MESSAGE:
                yield self.message(view[start:pos], inner)
            elif opcode == Opcode.SCHEMA:
                schema = self.schema(_parse(Schema.read, bytes(view[start:pos])), inner)  # type: ignore[arg-type]
                if schema is not None:
                    yield schema
            elif opcode == Opcode.CHANNEL:
                channel = self.channel(_parse(Channel.read, bytes(view[start:pos])), inner)  # type: ignore[arg-type]
                if channel is not None:
                    yield channel
            # other record types have no place in a chunk: skipped, as the specification says

    def records(self) -> Iterator[McapRecord]:
        """Every data-section record of the file, chunks opened; fills in the status."""
        magic = self.f.read(MAGIC_SIZE)
        self.offset = len(magic)
        if magic != MAGIC:
            raise RecordingError("not a readable MCAP file (no MCAP magic at the start)")
        first = True
        in_summary = False
        while True:
            try:
                frame = self.frame()
            except _Truncated:
                if first:
                    raise RecordingError("the file ends inside its header record") from None
                raise
            if frame is None:
                if first:
                    raise RecordingError("the file ends after the magic, without a header record")
                self.status.error = "no footer: the recording was not finished"
                return
            opcode, offset, body = frame
            where = f"record at offset {offset}"
            if first and opcode != Opcode.HEADER:
                raise RecordingError(f"{where}: the first record is not a header")
            try:
                if opcode == Opcode.HEADER:
                    if not first:
                        raise RecordingError(f"{where}: a second header")
                    yield _parse(Header.read, body)  # type: ignore[arg-type]
                elif opcode == Opcode.FOOTER:
                    _parse(Footer.read, body)  # type: ignore[arg-type]
                    closing = self.f.read(MAGIC_SIZE)
                    if closing != MAGIC:
                        self.status.error = "no closing magic after the footer"
                        return
                    self.status.complete = True
                    return
                elif opcode == Opcode.DATA_END:
                    in_summary = True  # what follows repeats the data section's schemas and channels
                elif in_summary:
                    pass
                elif opcode == Opcode.CHUNK:
                    yield from self.chunk(body, f"chunk at offset {offset}")
                elif opcode == Opcode.MESSAGE:
                    yield self.message(body, where)
                elif opcode == Opcode.SCHEMA:
                    schema = self.schema(_parse(Schema.read, body), where)  # type: ignore[arg-type]
                    if schema is not None:
                        yield schema
                elif opcode == Opcode.CHANNEL:
                    channel = self.channel(_parse(Channel.read, body), where)  # type: ignore[arg-type]
                    if channel is not None:
                        yield channel
                elif opcode == Opcode.METADATA:
                    yield _parse(Metadata.read, body)  # type: ignore[arg-type]
                elif opcode == Opcode.ATTACHMENT:
                    yield _parse(Attachment.read, body)  # type: ignore[arg-type]
                # message indexes and unknown records: skipped
            except (McapError, struct.error, UnicodeDecodeError, ValueError) as e:
                raise RecordingError(
                    f"{where}: malformed {Opcode(opcode).name if opcode in _OPCODES else opcode}"
                    f" record ({type(e).__name__}: {e})"
                ) from None
            first = False


_OPCODES = {int(op) for op in Opcode}


def iter_records(path: str | os.PathLike[str], status: ReadStatus | None = None) -> Iterator[McapRecord]:
    """Header, schemas, channels, messages, metadata and attachments of ``path``, in file order.

    Chunks are opened; the summary section is skipped. Raises :class:`RecordingError` for a
    missing, malformed or hostile file; a file that stops early ends the iteration and
    ``status`` says so (``complete`` False, ``tail_offset``/``tail_bytes`` for a partial record).
    """
    status = status if status is not None else ReadStatus()
    path = Path(path)
    try:
        f = path.open("rb")
    except OSError as e:
        raise RecordingError(f"cannot open: {e.strerror or e}") from None
    with f:
        try:
            status.size = os.fstat(f.fileno()).st_size
            reader = _Reader(f, status)
            yield from reader.records()
        except _Truncated as t:
            status.tail_offset = t.offset
            status.tail_bytes = status.size - t.offset
            status.error = f"truncated: the last record (at offset {t.offset}, {status.tail_bytes} bytes) is incomplete"
        except OSError as e:
            raise RecordingError(f"read error: {e.strerror or e}") from None
