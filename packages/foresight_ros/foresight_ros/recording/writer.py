"""Writing rosbag2-compatible MCAP files and bag directories, directly or from a queue drained by a thread.

:class:`McapRecorder` follows what rosbag2 writes (DESIGN §4): profile ``ros2``, message
encoding ``cdr``, schemas ``pkg/msg/Type`` with encoding ``ros2msg`` and the full definition
text (:func:`~foresight_ros.recording.schema.message_definition`), and per channel
``offered_qos_profiles`` (and ``topic_type_hash``) metadata. Chunks are ZSTD-compressed and
small, and :meth:`McapRecorder.flush` ends the chunk in progress, so a recorder killed with
``kill -9`` leaves every flushed message readable. :class:`BagRecorder` writes the same file into a
rosbag2 bag directory (:mod:`~foresight_ros.recording.bag`) and rewrites its ``metadata.yaml`` at
every flush and at close, so a killed recorder's bag lists what its file holds.

:class:`QueuedRecorder` is what a recording node needs: its subscription callbacks only
:meth:`~QueuedRecorder.put` the raw CDR bytes; a thread writes them and ends a chunk every
``flush_interval`` seconds, so a kill loses at most that much.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import IO

from mcap.writer import CompressionType, Writer
from rclpy.qos import QoSProfile

from .bag import BagInfo, BagTopic, bag_file_name, write_metadata
from .records import RecordingError
from .schema import SCHEMA_ENCODING, message_definition, qos_profiles_yaml, type_hash

__all__ = ["METADATA_NAME", "BagRecorder", "McapRecorder", "QueuedRecorder"]

METADATA_NAME = "foresight"
"""Name of the MCAP metadata record with seed, scenario and version."""


class McapRecorder:
    """One rosbag2-compatible MCAP file; not thread-safe (one writer thread owns it).

    Args:
        path: the file to create (parent folders are made).
        metadata: written as the ``foresight`` metadata record (seed, scenario, version, ...).
        chunk_size: bytes after which a chunk is ended anyway.
    """

    def __init__(self, path: str | os.PathLike[str], metadata: Mapping[str, str], chunk_size: int = 64 * 1024) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 — closed in close()
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="foresight task_tree_recorder")
        self.metadata = {str(k): str(v) for k, v in metadata.items()}
        self._writer.add_metadata(METADATA_NAME, self.metadata)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._topics: dict[str, BagTopic] = {}
        self._first_ns: int | None = None
        self._last_ns: int | None = None
        self.messages = 0
        self.closed = False

    def add_topic(self, topic: str, type_name: str, qos: QoSProfile) -> int:
        """Register ``topic`` of ``type_name`` offered with ``qos``; returns the channel id."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding=SCHEMA_ENCODING, data=message_definition(type_name).encode()
            )
        metadata = {"offered_qos_profiles": qos_profiles_yaml(qos)}
        digest = type_hash(type_name)
        if digest:
            metadata["topic_type_hash"] = digest
        channel = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name], metadata=metadata
        )
        self._channels[topic] = channel
        self._sequence[channel] = 0
        self._topics[topic] = BagTopic(topic, type_name, qos, digest or "")
        return channel

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Write CDR bytes received on ``topic`` (registered with :meth:`add_topic`)."""
        channel = self._channels[topic]
        self._writer.add_message(
            channel_id=channel,
            log_time=log_time_ns,
            data=data,
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=self._sequence[channel],
        )
        self._sequence[channel] += 1
        self.messages += 1
        self._first_ns = log_time_ns if self._first_ns is None else min(self._first_ns, log_time_ns)
        self._last_ns = log_time_ns if self._last_ns is None else max(self._last_ns, log_time_ns)

    def bag_info(self) -> BagInfo:
        """What has been written so far, as a bag's ``metadata.yaml`` describes it."""
        topics = [replace(t, messages=self._sequence[self._channels[name]]) for name, t in self._topics.items()]
        return BagInfo(self.path.name, topics, self._first_ns, self._last_ns, self.metadata)

    def flush(self) -> None:
        """End the chunk in progress and push it to the OS: it survives a kill -9 from here on."""
        self._writer.flush()

    def close(self, *, finish: bool = True) -> None:
        """Write the summary and footer and close the file (idempotent; the file is closed even
        when writing the summary fails, e.g. on a full disk, and that error is raised).

        ``finish=False`` only closes it: after a failed write to it the file is left unfinished,
        as a kill would leave it (``task_tree repair`` makes it complete), not given a summary
        that may follow a partial record.
        """
        if self.closed:
            return
        self.closed = True
        try:
            if finish:
                self._writer.finish()
        finally:
            self._file.close()


class BagRecorder(McapRecorder):
    """A rosbag2 bag directory: ``<directory>/<name>_0.mcap`` and its ``metadata.yaml``.

    ``metadata.yaml`` is written at once (an empty bag), rewritten atomically at every
    :meth:`flush` (a kill -9 leaves it as of the last flush, matching the flushed messages) and at
    :meth:`close`. ``task_tree repair`` rebuilds it from the file.
    """

    def __init__(
        self, directory: str | os.PathLike[str], metadata: Mapping[str, str], chunk_size: int = 64 * 1024
    ) -> None:
        self.directory = Path(directory)
        super().__init__(self.directory / bag_file_name(self.directory), metadata, chunk_size)
        write_metadata(self.directory, self.bag_info())

    def flush(self) -> None:
        """End the chunk in progress and rewrite ``metadata.yaml`` to match."""
        super().flush()
        write_metadata(self.directory, self.bag_info())

    def close(self, *, finish: bool = True) -> None:
        """Finish the file (see :meth:`McapRecorder.close`), then write the final ``metadata.yaml``
        (not after a failed write: the file is unfinished, the last flush's metadata stays)."""
        if self.closed:
            return
        super().close(finish=finish)
        if finish:
            write_metadata(self.directory, self.bag_info())


_STOP = object()


class _NewTopic(tuple[str, str, QoSProfile]):
    """A topic found while recording: registered by the writer thread before its first message."""


class QueuedRecorder:
    """A writer thread that drains received messages into a :class:`McapRecorder`.

    Args:
        recorder: the file, its topics registered (:meth:`McapRecorder.add_topic`).
        flush_interval: seconds between chunk flushes (what a kill -9 may lose at most).
        on_error: called once, from the thread that met it, when writing fails (a full disk, a
            closed file, a topic whose type has no definition; in :meth:`close` too): the thread
            then stops writing, later messages are dropped (still counted in :attr:`received`),
            the process stays up, and :attr:`error` holds the error.
    """

    def __init__(
        self,
        recorder: McapRecorder,
        flush_interval: float,
        on_error: Callable[[BaseException], None] | None = None,
    ) -> None:
        self.recorder = recorder
        self._flush_interval = flush_interval
        self._on_error = on_error
        self._queue: queue.SimpleQueue[tuple[str, bytes, int] | object] = queue.SimpleQueue()
        self.received = 0
        self.error: BaseException | None = None
        recorder.flush()  # the header, schemas and channels are on disk before the first message
        self._thread = threading.Thread(target=self._write_loop, name="mcap-writer", daemon=True)
        self._thread.start()

    def add_topic(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        """Register a topic while recording (safe from any thread; its messages may follow at once)."""
        self._queue.put(_NewTopic((topic, type_name, qos)))

    def put(self, topic: str, data: bytes, log_time_ns: int | None = None) -> None:
        """Queue CDR bytes received on ``topic`` (default log time: now); safe from any thread."""
        self.received += 1
        if self.error is None:  # after a write error nobody drains the queue
            self._queue.put((topic, data, time.time_ns() if log_time_ns is None else log_time_ns))

    def _write_loop(self) -> None:
        last_flush = time.monotonic()
        pending = 0
        try:
            while True:
                timeout = max(0.0, self._flush_interval - (time.monotonic() - last_flush))
                try:
                    item = self._queue.get(timeout=timeout)
                except queue.Empty:
                    item = None
                if item is _STOP:
                    return
                if isinstance(item, _NewTopic):
                    self.recorder.add_topic(*item)
                elif isinstance(item, tuple):
                    topic, data, stamp = item
                    self.recorder.write(topic, data, stamp)
                    pending += 1
                if pending and time.monotonic() - last_flush >= self._flush_interval:
                    self.recorder.flush()
                    pending = 0
                if time.monotonic() - last_flush >= self._flush_interval:
                    last_flush = time.monotonic()
        # A full disk, a closed file, a type without definition: say so, keep the process up.
        except _WRITE_ERRORS as e:
            self._failed(e)

    def _failed(self, error: BaseException) -> None:
        if self.error is None:
            self.error = error
            if self._on_error is not None:
                self._on_error(error)

    def close(self, timeout: float = 30.0) -> None:
        """Write what is queued, then finish the file with its summary (idempotent).

        A write error here (the summary on a full disk) is reported like one in the writer
        thread (:attr:`error`, ``on_error`` once), not raised.
        """
        self._queue.put(_STOP)
        self._thread.join(timeout=timeout)
        if not self.recorder.closed:
            try:
                # After the file itself failed (a full disk) no summary is written after a partial
                # record; after another error (a type without definition) the file is sound.
                self.recorder.close(finish=not isinstance(self.error, OSError))
            except _WRITE_ERRORS as e:
                self._failed(e)


_WRITE_ERRORS = (OSError, ValueError, RecordingError)
"""What writing a recording may raise that is the disk's or the input's fault, not a bug."""
