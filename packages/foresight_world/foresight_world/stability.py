"""Placement stability: the object must be supported under its centre and not move in a few physics steps."""

from __future__ import annotations

import pybullet as p
from foresight.geometry import Pose

from .world import World

__all__ = ["STABILITY_STEPS", "is_stable", "is_supported"]

STABILITY_STEPS = 5
_STEP = 1.0 / 60.0
_SUPPORT_MARGIN = 0.015
_MOVE_TOLERANCE = 0.01
_TURN_TOLERANCE = 0.1


def is_supported(world: World, name: str) -> bool:
    """Whether a surface lies right under the object's centre and around it (±1.5 cm, less for thin objects)."""
    body = world.bodies[name]
    lo, _ = p.getAABB(body, physicsClientId=world.client)
    x, y, _ = world.object_pose(name).position
    hx, hy, _ = world.object_type(world.types[name]).half_extents
    m = min(_SUPPORT_MARGIN, 0.6 * min(hx, hy))  # rays must start inside the object
    offsets = [(0.0, 0.0), (m, 0.0), (-m, 0.0), (0.0, m), (0.0, -m)]
    starts = [[x + dx, y + dy, lo[2] + 0.005] for dx, dy in offsets]  # inside: the object's own shape is not hit
    ends = [[x + dx, y + dy, lo[2] - 0.02] for dx, dy in offsets]
    # All-hits mode: a ray starting inside the object may or may not report the object itself.
    layers = [p.rayTestBatch(starts, ends, reportHitNumber=k, physicsClientId=world.client) for k in (0, 1)]
    return all(any(layer[i][0] not in (-1, body) for layer in layers) for i in range(len(starts)))


def is_stable(world: World, name: str, pose: Pose | None = None, steps: int = STABILITY_STEPS) -> bool:
    """Whether ``name`` (moved to ``pose`` if given) stays put; the world is left unchanged."""
    with world.saved():
        if pose is not None:
            world.set_object_pose(name, pose)
        if not is_supported(world, name):
            return False
        before = world.object_pose(name)
        p.setTimeStep(_STEP, physicsClientId=world.client)
        try:
            world.step(steps)
        finally:
            p.setTimeStep(1.0 / 240.0, physicsClientId=world.client)
        after = world.object_pose(name)
        moved = before.distance_to(after) > _MOVE_TOLERANCE or before.angle_to(after) > _TURN_TOLERANCE
        return not moved
