"""Scene shapes as MarkerArrays and back (no DDS): every field survives, each array clears first."""

from __future__ import annotations

from dataclasses import replace

import pytest
from builtin_interfaces.msg import Time
from foresight.geometry import Pose
from foresight_ros.scene_markers import marker_array, shapes_from_markers
from foresight_world.scene import Shape, reality_scene
from foresight_world.world import World
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray


def test_a_reality_scene_survives_the_round_trip_through_cdr() -> None:
    world = World("breakfast")
    try:
        shapes = reality_scene(world.scenario, world.ground_truth(), world.furniture_poses())
    finally:
        world.close()
    msg = deserialize_message(serialize_message(marker_array(shapes, Time(sec=3))), MarkerArray)
    assert msg.markers[0].action == Marker.DELETEALL and msg.markers[0].ns == ""
    assert all(m.header.frame_id == "map" and m.header.stamp.sec == 3 for m in msg.markers)
    back = shapes_from_markers(msg)
    assert [replace(s, color=()) for s in back] == [replace(s, color=()) for s in shapes]
    for a, b in zip(back, shapes, strict=True):  # colours are float32 in std_msgs/ColorRGBA
        assert a.color == pytest.approx(b.color, abs=1e-6)
    kinds = {m.type for m in msg.markers[1:]}
    assert kinds == {Marker.CUBE, Marker.CYLINDER, Marker.TEXT_VIEW_FACING}


def test_clearing_only_the_namespaces_named() -> None:
    shape = Shape("run-1/0-end", 0, "sphere", Pose((1.0, 2.0, 3.0)), (0.1, 0.2, 0.3), (1.0, 0.0, 0.0, 0.5))
    msg = marker_array([shape], Time(), clear=["run-1/0-end", "run-1/label"])
    assert [(m.action, m.ns) for m in msg.markers] == [
        (Marker.DELETEALL, "run-1/0-end"),
        (Marker.DELETEALL, "run-1/label"),
        (Marker.ADD, "run-1/0-end"),
    ]
    assert msg.markers[2].type == Marker.SPHERE and msg.markers[2].color.a == 0.5
