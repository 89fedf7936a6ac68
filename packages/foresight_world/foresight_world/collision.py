"""Collision checks of the robot and what it holds against furniture and objects.

Contacts count when they penetrate deeper than a small tolerance, so resting contact (an
object on the counter, a held object set down) is not a collision. The hand of an arm that
holds nothing may touch the object between its fingers (CRAM's ``allow-hand`` when grasping).
A motion of one arm is checked for that arm's links and what it holds only (``arm``): a contact
elsewhere on the robot (the other hand left touching an object after a failed grasp) is not
the moving arm's to avoid and must not keep it from moving.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import pybullet as p
from foresight.belief import ARMS

from . import pr2
from .grasping import grip_zone_points, points_inside
from .world import World

__all__ = [
    "PENETRATION_TOLERANCE",
    "Collision",
    "arm_link_indices",
    "arm_motion_collisions",
    "base_collisions",
    "grasped_candidate",
    "robot_collisions",
]

PENETRATION_TOLERANCE = 0.004


@dataclass(frozen=True)
class Collision:
    """``a`` (a robot link or held object) penetrates ``b`` (furniture or object) by ``depth`` m."""

    a: str
    b: str
    depth: float


def _hand_links(world: World, arm: str) -> set[int]:
    prefix = pr2.arm_prefix(arm)
    names = (f"{prefix}_gripper_palm_link", f"{prefix}_gripper_l_finger_link", f"{prefix}_gripper_r_finger_link")
    return {world.link_index[n] for n in names}


def grasped_candidate(world: World, arm: str) -> str | None:
    """The object most inside ``arm``'s grip zone (what closing the fingers would hold)."""
    points = grip_zone_points(world.tool_pose(arm), max(world.gripper_opening(arm), 0.01))
    best, count = None, 0
    held = {h.name for h in world.held.values()}
    for name in world.object_names():
        if name in held:
            continue
        pose = world.object_pose(name)
        if pose.distance_to(world.tool_pose(arm)) > 0.4:
            continue
        n = points_inside(points, pose, world.object_type(world.types[name]))
        if n > count:
            best, count = name, n
    return best


def _body_name(world: World, body: int) -> str:
    for name, b in world.furniture.items():
        if b == body:
            return name
    return world.object_at_body(body) or f"body-{body}"


def arm_link_indices(world: World, arm: str) -> set[int]:
    """The pybullet link indices of ``arm``: shoulder to fingertips (every link named ``r_...``/``l_...``)."""
    prefix = f"{pr2.arm_prefix(arm)}_"
    return {i for name, i in world.link_index.items() if name.startswith(prefix)}


def robot_collisions(
    world: World, *, tolerance: float = PENETRATION_TOLERANCE, objects: bool = True, arm: str | None = None
) -> list[Collision]:
    """Collisions of robot links and held objects with furniture (and objects, if ``objects``).

    With ``arm``, only the collisions of that arm's links and of the object it holds.
    """
    c = world.client
    p.performCollisionDetection(physicsClientId=c)
    held = world.held_bodies()
    moving = arm_link_indices(world, arm) if arm is not None else None
    checked_held = held if arm is None else ({world.bodies[world.held[arm].name]} if arm in world.held else set())
    allowed: dict[int, set[int]] = {}
    for hand in ARMS:
        if hand not in world.held:
            cand = grasped_candidate(world, hand)
            if cand is not None:
                allowed.setdefault(world.bodies[cand], set()).update(_hand_links(world, hand))
    link_names = {i: n for n, i in world.link_index.items()}
    out: list[Collision] = []
    for contact in p.getContactPoints(bodyA=world.robot, physicsClientId=c):
        body, link, depth = contact[2], contact[3], contact[8]
        if depth > -tolerance or body == world.floor or body in held:
            continue
        if moving is not None and link not in moving:
            continue
        if body not in world.furniture_ids and (not objects or link in allowed.get(body, ())):
            continue
        out.append(Collision(link_names.get(link, str(link)), _body_name(world, body), -depth))
    for hb in checked_held:
        for contact in p.getContactPoints(bodyA=hb, physicsClientId=c):
            body, depth = contact[2], contact[8]
            if depth > -tolerance or body in (world.robot, world.floor) or body in held:
                continue
            if body not in world.furniture_ids and not objects:
                continue
            out.append(Collision(_body_name(world, hb), _body_name(world, body), -depth))
    return out


def arm_motion_collisions(
    world: World, arm: str, *, torso_moved: bool, before: Sequence[Collision] = ()
) -> list[Collision]:
    """The collisions that stop a motion of ``arm``: its own (the whole robot's if the torso moved too).

    A contact in ``before`` (what the start of the motion already touched) stops it only where
    it got deeper by more than the tolerance, so an arm can back out of a contact it is in.
    """
    start = {(c.a, c.b): c.depth for c in before}
    return [
        c
        for c in robot_collisions(world, arm=None if torso_moved else arm)
        if c.depth > start.get((c.a, c.b), -math.inf) + PENETRATION_TOLERANCE
    ]


def base_collisions(world: World, *, tolerance: float = PENETRATION_TOLERANCE) -> list[Collision]:
    """Collisions of the base (``base_link``) with furniture and objects."""
    return [col for col in robot_collisions(world, tolerance=tolerance) if col.a == "base_link"]
