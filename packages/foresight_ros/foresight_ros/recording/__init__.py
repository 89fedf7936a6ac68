"""Task trees in MCAP: rosbag2 bag directories and files written, read back within limits, and repaired.

- :mod:`~foresight_ros.recording.schema`: what rosbag2 writes about a topic — the ``ros2msg``
  schema text (:func:`message_definition`, also what a Foxglove channel needs), the type hash,
  the offered QoS as YAML and back;
- :mod:`~foresight_ros.recording.bag`: a bag directory's ``metadata.yaml`` written, rebuilt
  (:func:`bag_info`) and read (:func:`recording_file`: the MCAP file of a directory or a file);
- :mod:`~foresight_ros.recording.writer`: :class:`McapRecorder` (one file), :class:`BagRecorder`
  (a bag directory) and :class:`QueuedRecorder` (the writer thread the ``task_tree_recorder`` uses);
- :mod:`~foresight_ros.recording.records`: MCAP records read within limits, :class:`RecordingError`;
- :mod:`~foresight_ros.recording.reader`: :func:`read_recording` (every event and tree checked),
  :func:`projection_rows`, :func:`playback_schedule`;
- :mod:`~foresight_ros.recording.throttle`: :class:`LatestThrottle` (one task-tree snapshot per period);
- :mod:`~foresight_ros.recording.repair`: :func:`repair_recording` (an unfinished file made complete)
  and :func:`repair_bag` (a bag's file and its ``metadata.yaml``).

Queries over the trees are :mod:`foresight.introspection`'s; renderings are :mod:`foresight.render`'s.
"""

from __future__ import annotations

from .bag import (
    BAG_METADATA,
    BagInfo,
    BagTopic,
    bag_file_name,
    bag_info,
    metadata_yaml,
    recording_file,
    write_metadata,
)
from .reader import (
    EVENT_BYTES,
    MAX_EVENTS_BASE,
    MAX_JSON_DEPTH,
    MAX_TREE_DEPTH,
    Recording,
    TopicInfo,
    build_tree,
    playback_schedule,
    projection_rows,
    read_recording,
)
from .records import ReadStatus, RecordingError, iter_records
from .repair import RepairResult, repair_bag, repair_recording
from .schema import (
    EVENT_TYPE,
    SCHEMA_ENCODING,
    message_class,
    message_definition,
    qos_from_yaml,
    qos_profiles_yaml,
    type_hash,
)
from .throttle import LatestThrottle
from .writer import METADATA_NAME, BagRecorder, McapRecorder, QueuedRecorder

__all__ = [
    "BAG_METADATA",
    "EVENT_BYTES",
    "EVENT_TYPE",
    "MAX_EVENTS_BASE",
    "MAX_JSON_DEPTH",
    "MAX_TREE_DEPTH",
    "METADATA_NAME",
    "SCHEMA_ENCODING",
    "BagInfo",
    "BagRecorder",
    "BagTopic",
    "LatestThrottle",
    "McapRecorder",
    "QueuedRecorder",
    "ReadStatus",
    "Recording",
    "RecordingError",
    "RepairResult",
    "TopicInfo",
    "bag_file_name",
    "bag_info",
    "build_tree",
    "iter_records",
    "message_class",
    "message_definition",
    "metadata_yaml",
    "playback_schedule",
    "projection_rows",
    "qos_from_yaml",
    "qos_profiles_yaml",
    "read_recording",
    "recording_file",
    "repair_bag",
    "repair_recording",
    "type_hash",
    "write_metadata",
]
