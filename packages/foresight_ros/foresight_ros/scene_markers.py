"""Scene topics: plain scene shapes (:mod:`foresight_world.scene`) as ``visualization_msgs/MarkerArray``.

:class:`ScenePublisher` publishes a scene on a latched (transient-local) topic, only when it
changed, so a viewer or recorder that joins late sees the current scene and nothing is sent
in a loop. Each array starts with a ``DELETEALL`` of everything (namespace ``""``), so shapes
that went away (an object taken out of the belief) vanish, or of the namespaces its publisher
names (none: a worker's later run of one projection only adds). Frame ``map``.
"""

from __future__ import annotations

from collections.abc import Sequence

from builtin_interfaces.msg import Time
from foresight.geometry import Pose as ScenePose
from foresight_world.scene import Shape
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

__all__ = ["SCENE_QOS", "ScenePublisher", "marker_array", "shapes_from_markers"]

SCENE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Latched: the last scene for a viewer that joins late."""

_KINDS = {"box": Marker.CUBE, "cylinder": Marker.CYLINDER, "sphere": Marker.SPHERE, "text": Marker.TEXT_VIEW_FACING}
_SHAPES = {v: k for k, v in _KINDS.items()}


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
        self._publisher = node.create_publisher(MarkerArray, topic, qos) if enabled else None
        self._last: list[Shape] | None = None
        self.published = 0

    def publish(self, shapes: Sequence[Shape], stamp: Time, *, clear: Sequence[str] | None = None) -> bool:
        """Publish ``shapes`` unless they equal the last ones; whether it published."""
        if self._publisher is None:
            return False
        current = list(shapes)
        if current == self._last:
            return False
        self._publisher.publish(marker_array(current, stamp, clear=clear))
        self._last = current
        self.published += 1
        return True
