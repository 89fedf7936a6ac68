"""A run's final world state from a recording's scene topics (what ``task_tree render`` draws).

- a real tree: the last ``/reality/scene`` recorded before the tree's last event (the stand-in
  publishes its scene after every motion, before it answers);
- a projected tree: the last key frame of its ghosts (the ``/projection/<w>/scene`` message whose
  label names the tree), in the semantic map's furniture (the recording's scenario; if it cannot
  be loaded, the furniture of the last reality scene).

Only channels of type ``visualization_msgs/msg/MarkerArray`` are scenes; a scene message whose CDR
does not deserialize is a :class:`~foresight_ros.recording.RecordingError` (one line from the CLI).
"""

from __future__ import annotations

import re
from typing import TypeVar

from foresight.render import printable
from foresight_interfaces.msg import TaskTreeEvent
from foresight_world.scenario import ScenarioError, load_scenario
from foresight_world.scene import Shape, final_frame, furniture_shapes
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import MarkerArray

from .channels import PROJECTION_SCENE_PATTERN, REALITY_SCENE_TOPIC, any_namespace, resolve
from .recording import METADATA_NAME, Recording, RecordingError
from .scene_markers import shapes_from_markers

__all__ = ["SCENE_TYPE", "run_scene"]

SCENE_TYPE = "visualization_msgs/msg/MarkerArray"
"""The schema name of a scene channel; a scene topic recorded with another type is not read."""
_Msg = TypeVar("_Msg")
_GHOST_TOPIC = any_namespace(PROJECTION_SCENE_PATTERN)
"""A worker's scene topic (:data:`~foresight_ros.channels.PROJECTION_SCENE_PATTERN`)."""


def _scenes(rec: Recording, topic: re.Pattern[str]) -> list[tuple[str, int, list[Shape]]]:
    """The scenes on the topics ``topic`` matches, as shapes; a channel of another type is skipped."""
    scenes = {t for t, info in rec.topics.items() if topic.fullmatch(t) and info.type_name == SCENE_TYPE}
    return [
        (t, stamp, shapes_from_markers(_decode(rec, t, data, MarkerArray)))
        for t, stamp, data in rec.messages
        if t in scenes
    ]


def _decode(rec: Recording, topic: str, data: bytes, msg_type: type[_Msg]) -> _Msg:
    try:
        return deserialize_message(data, msg_type)
    except (_rclpy.RMWError, UnicodeDecodeError):
        where = f"{rec.path}: a message on {printable(topic, 80)}"
        raise RecordingError(f"{where}: not a {msg_type.__name__} (CDR does not deserialize)") from None


def _last_event_time(rec: Recording, tree_id: str) -> int:
    topic = rec.event_topics.get(tree_id)
    times = [
        stamp
        for t, stamp, data in rec.messages
        if t == topic and _decode(rec, t, data, TaskTreeEvent).tree_id == tree_id
    ]
    if not times:
        raise RecordingError(f"{rec.path}: no events of tree {printable(tree_id, 80)!r}")
    return max(times)


def _names_tree(shapes: list[Shape], tree_id: str) -> bool:
    return any(s.kind == "text" and f"tree {tree_id}" in s.text.splitlines() for s in shapes)


def run_scene(rec: Recording, tree_id: str) -> list[Shape]:
    """The shapes of tree ``tree_id``'s final world state; RecordingError when the file has no scene of it.

    ``rec`` must be read with ``keep_messages=True``.
    """
    rec.tree(tree_id)  # a known, readable tree
    reality = _scenes(rec, any_namespace(REALITY_SCENE_TOPIC))
    if not tree_id.startswith("projection"):
        end = _last_event_time(rec, tree_id)
        before = [shapes for _, stamp, shapes in reality if stamp <= end]
        if not before:
            raise RecordingError(
                f"{rec.path}: no {resolve(REALITY_SCENE_TOPIC)} recorded before tree {tree_id!r} ended"
            )
        return before[-1]
    ghosts = [shapes for _, _, shapes in _scenes(rec, _GHOST_TOPIC) if _names_tree(shapes, tree_id)]
    if not ghosts:
        raise RecordingError(
            f"{rec.path}: no ghost scene of tree {printable(tree_id, 80)!r} (recorded with projection_scene off?)"
        )
    scenario = rec.metadata.get(METADATA_NAME, {}).get("scenario", "")
    try:
        furniture = furniture_shapes(load_scenario(scenario).furniture, "map") if scenario else []
    except (ScenarioError, OSError):
        furniture = []
    if not furniture and reality:
        furniture = [s for s in reality[-1][2] if s.ns == "furniture"]
    return [*furniture, *final_frame(ghosts[-1])]
