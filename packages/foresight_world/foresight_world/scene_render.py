"""Offscreen pictures of a scene: its shapes (:mod:`foresight_world.scene`) drawn by pybullet's TinyRenderer.

A scene from a recording needs no world: each box, cylinder and sphere becomes a visual-only
body in a private pybullet client, on a grey floor, seen from above like
:func:`foresight_world.render.overview_image`. Text labels are left out (TinyRenderer draws no
text) and translucent ghosts come out opaque in their colour.
"""

from __future__ import annotations

from collections.abc import Sequence

import pybullet as p

from .render import Image, overview_camera, render_client
from .scene import Shape

__all__ = ["Camera", "render_shapes"]

_FLOOR = (0.82, 0.82, 0.8, 1.0)


def _visual(client: int, shape: Shape) -> int | None:
    sx, sy, sz = shape.scale
    color = list(shape.color)
    if shape.kind == "box":
        return int(
            p.createVisualShape(
                p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, sz / 2], rgbaColor=color, physicsClientId=client
            )
        )
    if shape.kind == "cylinder":
        return int(
            p.createVisualShape(p.GEOM_CYLINDER, radius=sx / 2, length=sz, rgbaColor=color, physicsClientId=client)
        )
    if shape.kind == "sphere":  # an ellipsoid as the sphere of its mean radius
        return int(
            p.createVisualShape(p.GEOM_SPHERE, radius=(sx + sy + sz) / 6, rgbaColor=color, physicsClientId=client)
        )
    return None


Camera = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float], float]
"""Eye, target, up and vertical field of view (degrees)."""


def render_shapes(
    shapes: Sequence[Shape],
    size: tuple[int, int] = (640, 480),
    center: tuple[float, float] | None = None,
    camera: Camera | None = None,
) -> Image:
    """A bird's-eye picture of ``shapes``, centred on ``center`` (default: the middle of the shapes), seen
    by ``camera`` (default :func:`~foresight_world.render.overview_camera` of the centre)."""
    solid = [s for s in shapes if s.kind != "text"]
    if center is None:
        xs = [s.pose.position[0] for s in solid] or [0.0]
        ys = [s.pose.position[1] for s in solid] or [0.0]
        center = ((min(xs) + max(xs)) / 2.0, (min(ys) + max(ys)) / 2.0)
    client = p.connect(p.DIRECT)
    try:
        floor = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[20, 20, 0.005], rgbaColor=list(_FLOOR), physicsClientId=client
        )
        p.createMultiBody(0.0, -1, floor, [center[0], center[1], -0.005], physicsClientId=client)
        for shape in solid:
            visual = _visual(client, shape)
            if visual is not None:
                p.createMultiBody(
                    0.0, -1, visual, list(shape.pose.position), list(shape.pose.orientation), physicsClientId=client
                )
        eye, target, up, fov = camera or overview_camera(*center)
        return render_client(client, eye, target, up, size, fov)
    finally:
        p.disconnect(physicsClientId=client)
