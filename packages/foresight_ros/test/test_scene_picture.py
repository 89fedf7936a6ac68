"""task_tree render's picture: a top-down view whose axes and scale bar are the map's metres, with title and legend."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from foresight.geometry import Pose
from foresight_ros.scene_picture import top_down_view, write_scene_png
from foresight_world.scene import Shape

RED = (1.0, 0.0, 0.0, 1.0)
BLUE = (0.0, 0.0, 1.0, 1.0)
GREY = (0.8, 0.8, 0.7, 1.0)


def _scene() -> list[Shape]:
    """A long wall turned by 90° (its footprint is 0.1 × 4 m), a red and a blue tile, and a label."""
    return [
        Shape("furniture", 0, "box", Pose.from_xy_yaw(-1.0, 0.0, math.pi / 2, 1.0), (4.0, 0.1, 2.0), GREY),
        Shape("objects", 0, "box", Pose.from_xy_yaw(1.0, 1.0, 0.0, 0.005), (0.3, 0.3, 0.01), RED),
        Shape("robot", 0, "box", Pose.from_xy_yaw(0.0, -1.5, 0.0, 0.005), (0.3, 0.3, 0.01), BLUE),
        Shape("objects/labels", 0, "text", Pose.from_xy_yaw(1.0, 1.3, 0.0, 0.5), (0.1, 0.1, 0.1), RED, "milk-1"),
    ]


def _centroid(image: np.ndarray, color: tuple[float, ...]) -> tuple[float, float]:
    target = np.array([round(255 * c) for c in color[:3]])
    rows, cols = np.nonzero(np.all(np.abs(image.astype(int) - target) < 60, axis=2))
    assert rows.size > 20, f"no {color} pixels"
    return float(cols.mean()), float(rows.mean())


def test_the_top_down_view_maps_the_floor_linearly_onto_the_image() -> None:
    from foresight_world.scene_render import render_shapes

    size = (400, 300)
    shapes = _scene()
    view = top_down_view(shapes, size)
    left, right, bottom, top = view.extent
    assert (right - left) / (top - bottom) == pytest.approx(size[0] / size[1])  # square pixels
    assert left < -1.05 and right > 1.15 and bottom < -2.0 and top > 2.0  # the turned wall's 4 m run along y
    image = render_shapes(shapes, size, center=view.center, camera=view.camera)
    for (x, y), color in (((1.0, 1.0), RED), ((0.0, -1.5), BLUE)):
        col, row = _centroid(image, color)
        mapped = (left + (col + 0.5) / size[0] * (right - left), top - (row + 0.5) / size[1] * (top - bottom))
        metres_per_pixel = (right - left) / size[0]
        assert mapped == pytest.approx((x, y), abs=2 * metres_per_pixel), color  # where the axes say it is


def test_the_png_has_a_title_a_legend_and_the_labels(tmp_path: Path) -> None:
    import matplotlib.image

    out = tmp_path / "scene.png"
    write_scene_png(out, _scene(), (640, 480), "real/1: final world state (milk)", "succeeded, 12.0 s")
    pixels = matplotlib.image.imread(out)[:, :, :3]
    assert pixels.shape == (480, 640, 3)
    dark = np.all(pixels < 0.3, axis=2)
    assert dark[: int(0.08 * 480)].sum() > 50, "a title above the picture"
    legend = pixels[:, int(0.74 * 640) :]
    for color in (RED, BLUE):
        assert np.all(np.abs(legend - np.array(color[:3])) < 0.1, axis=2).sum() > 20, f"{color} in the legend"
    assert dark[int(0.86 * 480) :].sum() > 50, "axis labels and ticks below the picture"
