"""Offscreen pictures of a world (TinyRenderer), written as PNG with the standard library."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet as p
from foresight.geometry import Pose

from . import pr2
from .kinematics import matrix_from_quaternion
from .world import World

__all__ = ["camera_image", "overview_camera", "overview_image", "render_client", "render_view", "write_png"]

Image = npt.NDArray[np.uint8]


def write_png(path: str | Path, rgb: Image) -> None:
    """Write an (H, W, 3) uint8 image as PNG."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[row].tobytes() for row in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


def render_view(  # noqa: PLR0917 - the camera's parameters
    world: World,
    eye: tuple[float, float, float],
    target: tuple[float, float, float],
    up: tuple[float, float, float] = (0.0, 0.0, 1.0),
    size: tuple[int, int] = (320, 240),
    fov_deg: float = 60.0,
) -> Image:
    """An RGB image from ``eye`` looking at ``target``."""
    return render_client(world.client, eye, target, up, size, fov_deg)


def render_client(  # noqa: PLR0917 - the camera's parameters
    client: int,
    eye: tuple[float, float, float],
    target: tuple[float, float, float],
    up: tuple[float, float, float] = (0.0, 0.0, 1.0),
    size: tuple[int, int] = (320, 240),
    fov_deg: float = 60.0,
) -> Image:
    """An RGB image of pybullet client ``client`` from ``eye`` looking at ``target`` (TinyRenderer, offscreen)."""
    w, h = size
    view = p.computeViewMatrix(eye, target, up, physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(fov_deg, w / h, 0.05, 20.0, physicsClientId=client)
    _, _, rgba, _, _ = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, shadow=0, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()


def camera_image(world: World, size: tuple[int, int] = (320, 240)) -> Image:
    """What the robot's head camera sees (57° vertical... horizontal FOV of DESIGN §6)."""
    cam = world.camera_pose()
    rot = matrix_from_quaternion(cam.orientation)
    eye = np.asarray(cam.position)
    target = eye + rot[:, 0]
    v_fov = np.degrees(pr2.CAMERA_FOV[1])
    return render_view(world, tuple(eye), tuple(target), tuple(rot[:, 2]), size, float(v_fov))


def overview_image(world: World, size: tuple[int, int] = (480, 360), center: Pose | None = None) -> Image:
    """A bird's-eye view of the kitchen (from above and slightly in front)."""
    s = world.scenario
    cx = (s.map_x[0] + s.map_x[1]) / 2.0 if center is None else center.position[0]
    cy = (s.map_y[0] + s.map_y[1]) / 2.0 if center is None else center.position[1]
    eye, target, up, fov = overview_camera(cx, cy)
    return render_view(world, eye, target, up, size, fov)


def overview_camera(
    cx: float, cy: float
) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float], float]:
    """Eye, target, up and field of view of the bird's-eye view centred on ``(cx, cy)``."""
    return (cx, cy - 1.5, 6.0), (cx, cy, 0.5), (0.0, 1.0, 0.0), 55.0
