"""A scene as a readable picture: a top-down rendering with a title, a legend, labels, axes and a scale.

:func:`top_down_view` places a camera straight above the shapes, so the floor plane maps linearly
onto the image: the axes are the ``map`` frame's x and y in metres and the scale bar is exact at
floor level (tables, 0.75 m up, look about 5 % larger from the camera's 15 m). The shapes are drawn
by pybullet's TinyRenderer (:func:`foresight_world.scene_render.render_shapes`), which draws no
text; :func:`write_scene_png` adds the text with matplotlib (Agg, no display): the title, the
scene's text markers as labels at their place, a legend of the marker namespaces by colour, and a
scale bar.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

from foresight_world.scene import Shape
from foresight_world.scene_render import Camera

__all__ = ["CAMERA_HEIGHT", "TopDownView", "top_down_view", "write_scene_png"]

CAMERA_HEIGHT = 15.0
"""Metres above the floor (inside the renderer's 20 m far plane)."""
_MARGIN = 0.4
"""Metres of floor shown around the outermost shape."""


@dataclass(frozen=True)
class TopDownView:
    """A camera straight above ``center`` and the floor rectangle it sees (map metres)."""

    center: tuple[float, float]
    half_width: float
    half_height: float

    @property
    def camera(self) -> Camera:
        """Eye, target, up (+y is up in the image, +x right) and the vertical field of view, degrees."""
        cx, cy = self.center
        fov = math.degrees(2.0 * math.atan(self.half_height / CAMERA_HEIGHT))
        return (cx, cy, CAMERA_HEIGHT), (cx, cy, 0.0), (0.0, 1.0, 0.0), fov

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """Left, right, bottom, top of the image on the floor, map metres."""
        cx, cy = self.center
        return cx - self.half_width, cx + self.half_width, cy - self.half_height, cy + self.half_height


def _half_extents(shape: Shape) -> tuple[float, float]:
    """Half the shape's footprint along map x and y (a box turned by its yaw)."""
    qx, qy, qz, qw = shape.pose.orientation
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    sx, sy = shape.scale[0] / 2.0, shape.scale[1] / 2.0
    return c * sx + s * sy, s * sx + c * sy


def top_down_view(shapes: Sequence[Shape], size: tuple[int, int]) -> TopDownView:
    """The view that shows every solid shape of ``shapes`` in a picture of ``size`` pixels."""
    solid = [s for s in shapes if s.kind != "text"] or list(shapes)
    xs, ys = [0.0], [0.0]
    if solid:
        xs, ys = [], []
        for shape in solid:
            (x, y), (hx, hy) = shape.pose.position[:2], _half_extents(shape)
            xs += [x - hx, x + hx]
            ys += [y - hy, y + hy]
    width, height = size
    aspect = width / height
    half_w = (max(xs) - min(xs)) / 2.0 + _MARGIN
    half_h = (max(ys) - min(ys)) / 2.0 + _MARGIN
    half_w, half_h = max(half_w, half_h * aspect), max(half_h, half_w / aspect)
    return TopDownView(((max(xs) + min(xs)) / 2.0, (max(ys) + min(ys)) / 2.0), half_w, half_h)


def _scale_length(span: float) -> float:
    """A round bar length, about a fifth of ``span`` metres."""
    for length in (5.0, 2.0, 1.0, 0.5, 0.2, 0.1):
        if length <= span / 4.0:
            return length
    return 0.05


_NAMES = {"map": "furniture (semantic map)", "robot": "robot", "furniture": "furniture", "objects": "objects"}
"""Legend entries of the scene namespaces (a worker's ghosts are ``run-<i>/<frame>``)."""


def _legend(shapes: Sequence[Shape]) -> list[tuple[str, tuple[float, float, float]]]:
    """(namespace, colour) per marker namespace, in first-seen order; a ghost frame's ``run/j-end`` is one entry."""
    seen: dict[str, tuple[float, float, float]] = {}
    for s in shapes:
        if s.kind == "text":
            continue
        name = s.ns.split("/", 1)[0] or "(no namespace)"
        label = _NAMES.get(name, f"{name} (ghost)" if name.startswith("run") else name)
        seen.setdefault(label, (s.color[0], s.color[1], s.color[2]))
    return list(seen.items())


def write_scene_png(
    path: str | os.PathLike[str], shapes: Sequence[Shape], size: tuple[int, int], title: str, subtitle: str = ""
) -> None:
    """Render ``shapes`` from above into a ``size`` PNG with ``title``, labels, legend, axes and a scale bar."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from foresight_world.scene_render import render_shapes
    from matplotlib.patches import Patch

    width, height = size
    dpi = 100.0
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    try:
        ax = fig.add_axes((0.1, 0.1, 0.62, 0.76))
        box = ax.get_window_extent()
        pixels = (max(16, int(box.width)), max(16, int(box.height)))
        view = top_down_view(shapes, pixels)
        image = render_shapes(shapes, pixels, center=view.center, camera=view.camera)
        left, right, bottom, top = view.extent
        ax.imshow(image, extent=view.extent, origin="upper", interpolation="bilinear")
        ax.set_xlim(left, right)
        ax.set_ylim(bottom, top)
        ax.set_xlabel("x in map (m)", fontsize=8)
        ax.set_ylabel("y in map (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        for s in shapes:
            x, y = s.pose.position[0], s.pose.position[1]
            if s.kind == "text" and s.text and left <= x <= right and bottom <= y <= top:
                label = s.text.splitlines()[0][:40]
                ax.text(x, y, label, fontsize=5, ha="center", va="bottom", bbox={"fc": "white", "alpha": 0.5, "lw": 0})
        length = _scale_length(right - left)
        x0, y0 = left + 0.05 * (right - left), bottom + 0.06 * (top - bottom)
        ax.plot([x0, x0 + length], [y0, y0], color="black", lw=3, solid_capstyle="butt")
        ax.text(x0 + length / 2, y0 + 0.02 * (top - bottom), f"{length:g} m", fontsize=7, ha="center", va="bottom")
        handles = [Patch(facecolor=color, edgecolor="black", lw=0.3, label=name) for name, color in _legend(shapes)]
        if handles:
            fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.74, 0.5), fontsize=7, frameon=False)
        fig.suptitle(title, fontsize=9, y=0.97)
        if subtitle:
            fig.text(0.5, 0.905, subtitle, fontsize=7, ha="center", va="center")
        fig.savefig(path, dpi=dpi, format="png")
    finally:
        plt.close(fig)
