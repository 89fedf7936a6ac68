"""Scene topics: plain scene shapes (:mod:`foresight_world.scene`) as ``visualization_msgs/MarkerArray``.

:class:`ScenePublisher` publishes a scene on a latched (transient-local) topic, only when it
changed, so a viewer or recorder that joins late sees the current scene and nothing is sent
in a loop. Each array starts with a ``DELETEALL`` of everything (namespace ``""``), so shapes
that went away (an object taken out of the belief) vanish, or of the namespaces its publisher
names (none: a worker's later run of one projection only adds). Frame ``map``.

Nothing is built for nobody: while the topic has no subscriber a scene is kept as it was given
(a function that builds its shapes), and the last ``depth`` kept go out, built then, when the
first subscriber matches; a late joiner so gets what it would have got from the latched
history. Each shape's marker is built once and reused while the shape stays the same.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

from builtin_interfaces.msg import Time
from foresight.geometry import Pose as ScenePose
from foresight_world.scene import Shape
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

__all__ = ["SCENE_QOS", "ScenePublisher", "SceneShapes", "marker_array", "shapes_from_markers"]

SCENE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Latched: the last scene for a viewer that joins late."""

_KINDS = {"box": Marker.CUBE, "cylinder": Marker.CYLINDER, "sphere": Marker.SPHERE, "text": Marker.TEXT_VIEW_FACING}
_SHAPES = {v: k for k, v in _KINDS.items()}

SceneShapes = Sequence[Shape] | Callable[[], Sequence[Shape]]
"""A scene's shapes, or a function that builds them (called only when the scene goes out)."""


def _marker(shape: Shape, header: Header) -> Marker:
    # Field by field: twice as fast as nested keyword constructors (a ghost run has ~150 markers).
    m = Marker()
    m.header = header
    m.ns, m.id, m.type = shape.ns, shape.id, _KINDS[shape.kind]
    p, q = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = shape.pose.position
    q.x, q.y, q.z, q.w = shape.pose.orientation
    s, c = m.scale, m.color
    s.x, s.y, s.z = shape.scale
    c.r, c.g, c.b, c.a = shape.color
    if shape.text:
        m.text = shape.text
    return m


def marker_array(shapes: Sequence[Shape], stamp: Time, *, clear: Sequence[str] | None = None) -> MarkerArray:
    """The shapes as markers in ``map``; first a DELETEALL of each namespace in ``clear`` (None: of all)."""
    header = Header(stamp=stamp, frame_id="map")
    deletes = [Marker(header=header, action=Marker.DELETEALL, ns=ns) for ns in (clear if clear is not None else [""])]
    return MarkerArray(markers=[*deletes, *(_marker(s, header) for s in shapes)])


def shapes_from_markers(msg: MarkerArray) -> list[Shape]:
    """The shapes a MarkerArray adds (the inverse of :func:`marker_array`; other marker types are skipped)."""
    out = []
    for m in msg.markers:
        if m.action != Marker.ADD or m.type not in _SHAPES:
            continue
        p, q, c = m.pose.position, m.pose.orientation, m.color
        pose = ScenePose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), m.header.frame_id or "map")
        scale = (m.scale.x, m.scale.y, m.scale.z)
        out.append(Shape(m.ns, m.id, _SHAPES[m.type], pose, scale, (c.r, c.g, c.b, c.a), m.text))
    return out


class ScenePublisher:
    """One scene topic: publishes a scene when it differs from the last one (``enabled`` False: never)."""

    def __init__(self, node: Node, topic: str, *, enabled: bool = True, depth: int = 1) -> None:
        self.topic = topic
        self.enabled = enabled
        qos = QoSProfile(depth=depth, reliability=SCENE_QOS.reliability, durability=SCENE_QOS.durability)
        events = PublisherEventCallbacks(matched=self._matched)
        self._publisher = node.create_publisher(MarkerArray, topic, qos, event_callbacks=events) if enabled else None
        self._lock = threading.Lock()
        self._last: list[Shape] | None = None
        self._markers: dict[Shape, Marker] = {}
        """The last scene's markers by shape (reused while a shape stays)."""
        self._pending: deque[tuple[SceneShapes, Time, Sequence[str] | None]] = deque(maxlen=depth)
        self._dropped = False
        """Whether a kept scene was dropped (more than ``depth`` while nobody subscribed)."""
        self.published = 0

    def publish(self, shapes: SceneShapes, stamp: Time, *, clear: Sequence[str] | None = None) -> bool:
        """Publish ``shapes`` unless they equal the last ones (kept while nobody subscribes); whether it published."""
        if self._publisher is None:
            return False
        with self._lock:
            if self._publisher.get_subscription_count() == 0:
                self._dropped |= len(self._pending) == self._pending.maxlen
                self._pending.append((shapes, stamp, clear))
                return False
            self._send_pending()
            return self._send(shapes, stamp, clear)

    def _matched(self, status: Any) -> None:
        """A subscriber matched (rmw's matched status): the scenes kept for it go out."""
        if status.current_count_change > 0:
            with self._lock:
                self._send_pending()

    def _send_pending(self) -> None:
        while self._pending:
            shapes, stamp, clear = self._pending.popleft()
            # After a drop the first one sent clears everything: the dropped ones' clears never went out.
            if self._send(shapes, stamp, None if self._dropped else clear):
                self._dropped = False
        self._dropped = False

    def _send(self, shapes: SceneShapes, stamp: Time, clear: Sequence[str] | None) -> bool:
        assert self._publisher is not None
        current = list(shapes() if callable(shapes) else shapes)
        if current == self._last:
            return False
        self._publisher.publish(self._array(current, stamp, clear))
        self._last = current
        self.published += 1
        return True

    def _array(self, shapes: list[Shape], stamp: Time, clear: Sequence[str] | None) -> MarkerArray:
        """:func:`marker_array` with the markers of shapes the last scene had reused (their header renewed)."""
        header = Header(stamp=stamp, frame_id="map")
        deletes = [
            Marker(header=header, action=Marker.DELETEALL, ns=ns) for ns in (clear if clear is not None else [""])
        ]
        markers: dict[Shape, Marker] = {}
        for shape in shapes:
            marker = self._markers.get(shape)
            if marker is None:
                marker = _marker(shape, header)
            else:
                marker.header = header
            markers[shape] = marker
        self._markers = markers
        return MarkerArray(markers=[*deletes, *(markers[s] for s in shapes)])
