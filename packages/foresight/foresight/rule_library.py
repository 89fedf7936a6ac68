"""The reasoning rules of the fetch-and-deliver plans (Table II and its siblings).

Each rule is a lazy generator of candidates (see :mod:`foresight.rules`). Property names of the
grounded descriptions: ``robot-location`` (base Pose), ``arm``, ``grasp``, ``gripper-opening``,
``reach-trajectory``, ``grasp-force``, ``lift-trajectory``, ``target`` (object Pose),
``put-trajectory``, ``retract-trajectory``, ``search-location`` (a point to look at),
``location`` (navigating), ``target`` (looking).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from .belief import ARMS
from .designators import Designator
from .geometry import Pose
from .rules import Reasoning

__all__ = [
    "arm",
    "delivering_arm",
    "grasp_pose",
    "grasping_force",
    "gripper_opening",
    "held_grasp",
    "lifting_trajectory",
    "location_pose",
    "look_target",
    "navigation_location",
    "object_pose",
    "putting_trajectory",
    "reaching_trajectory",
    "retracting_trajectory",
    "robot_base_location",
    "search_location",
    "search_robot_location",
    "target_location",
    "target_robot_location",
]

SIDE_OFFSET = 0.15
"""Metres beside the reference object for ``right-of`` / ``left-of`` locations."""


def location_pose(value: Any) -> Pose | None:
    """A Pose given directly or as ``a_location(pose=...)``."""
    if isinstance(value, Pose):
        return value
    if isinstance(value, Designator):
        pose = value.get("pose")
        return pose if isinstance(pose, Pose) else None
    return None


def object_pose(obj: Any, reasoning: Reasoning) -> Pose | None:
    """Where an object description says the object is, else where the belief has it."""
    if not isinstance(obj, Designator):
        return None
    pose = location_pose(obj.get("location"))
    if pose is not None:
        return pose
    name = obj.get("name")
    belief = reasoning.belief.state.objects.get(str(name)) if name is not None else None
    return None if belief is None else belief.pose


def _object_type(action: Designator) -> str:
    obj = action.get("object")
    return str(obj.type) if isinstance(obj, Designator) and obj.type else ""


# --- fetching / picking-up (Table II) ------------------------------------------------------
def robot_base_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """robot_base_location: the given ``robot-location``, else base poses to reach the object."""
    given = location_pose(action.get("robot-location"))
    if given is not None:
        yield given
        return
    pose = object_pose(action.get("object"), r)
    if pose is not None:
        yield from r.knowledge.robot_base_locations(pose, "reach", r.rng)


def arm(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[str]:
    """arm: the free arms (sampled or :data:`ARMS` order, see :meth:`Reasoning.ordered`), or the given one if free."""
    held = r.belief.state.held
    given = action.get("arm")
    for candidate in (str(given),) if given is not None else r.ordered(ARMS):
        if candidate not in held:
            yield candidate


def grasp_pose(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[str]:
    """grasp_pose: the object type's grasps (sampled or knowledge order), or the given one if known."""
    grasps = list(r.knowledge.grasps(_object_type(action)))
    given = action.get("grasp")
    if given is None:
        yield from r.ordered(grasps)
    elif str(given) in grasps:
        yield str(given)


def gripper_opening(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[float]:
    """gripper_opening: the given ``gripper-opening`` or the type's opening."""
    given = action.get("gripper-opening")
    yield float(given) if given is not None else r.knowledge.gripper_opening(_object_type(action))


def reaching_trajectory(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[tuple[Pose, ...]]:
    """reaching_trajectory: pregrasp and grasp poses for the bound arm and grasp."""
    pose = object_pose(action.get("object"), r)
    if pose is not None:
        yield tuple(r.knowledge.reaching_trajectory(_object_type(action), b["arm"], b["grasp"], pose))


def grasping_force(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[float]:
    """grasping_force: the given ``grasp-force`` or the type's effort."""
    given = action.get("grasp-force")
    yield float(given) if given is not None else r.knowledge.grasping_force(_object_type(action))


def lifting_trajectory(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[tuple[Pose, ...]]:
    """lifting_trajectory: lift poses from the end of the bound reaching trajectory."""
    reach = b["reach-trajectory"]
    yield tuple(r.knowledge.lifting_trajectory(_object_type(action), b["arm"], b["grasp"], reach))


# --- delivering / placing ----------------------------------------------------------------
def target_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """Object target poses: a given pose, ``on`` a named surface, or ``right-of``/``left-of`` an object."""
    target = action.get("target")
    pose = location_pose(target)
    if pose is not None:
        yield pose
        return
    if not isinstance(target, Designator):
        return
    surface = target.get("on")
    if surface is not None:
        yield from r.knowledge.target_locations(_object_type(action), str(surface), r.rng)
        return
    for key, sign in (("right-of", -1.0), ("left-of", 1.0)):
        ref = target.get(key)
        ref_belief = r.belief.state.objects.get(str(ref)) if ref is not None else None
        if ref_belief is not None:
            yield ref_belief.pose.translated(dy=sign * SIDE_OFFSET)
            return


def target_robot_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """Base poses to reach the bound target (or the given ``robot-location``)."""
    given = location_pose(action.get("robot-location"))
    if given is not None:
        yield given
        return
    yield from r.knowledge.robot_base_locations(b["target"], "reach", r.rng)


def delivering_arm(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[str]:
    """The arm that holds the object (given ``arm``, the object's ``held-by``, or the belief)."""
    obj = action.get("object")
    given = action.get("arm")
    if given is None and isinstance(obj, Designator):
        given = obj.get("held-by")
    held = r.belief.state.held
    if given is not None:
        if str(given) in held:
            yield str(given)
        return
    name = obj.get("name") if isinstance(obj, Designator) else None
    for candidate in ARMS:
        if candidate in held and (name is None or held[candidate] == name):
            yield candidate


def held_grasp(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[str]:
    """The grasp the object is held with (given, the object's, the belief's, or the type's first)."""
    obj = action.get("object")
    given = action.get("grasp") or (obj.get("grasp") if isinstance(obj, Designator) else None)
    given = given or r.belief.grasp_of(b["arm"])
    if given is not None:
        yield str(given)
        return
    grasps = list(r.knowledge.grasps(_object_type(action)))
    if grasps:
        yield grasps[0]


def putting_trajectory(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[tuple[Pose, ...]]:
    """Pre-put and put poses that set the object down at the bound target."""
    yield tuple(r.knowledge.putting_trajectory(_object_type(action), b["arm"], b["grasp"], b["target"]))


def retracting_trajectory(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[tuple[Pose, ...]]:
    """Poses that move the opened gripper away after putting."""
    put = b["put-trajectory"]
    yield tuple(r.knowledge.retracting_trajectory(_object_type(action), b["arm"], b["grasp"], put))


# --- searching / navigating / looking ----------------------------------------------------
def search_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """Points to look at for the object type (at the given ``location`` name or anywhere likely).

    Without a location, where the belief already has objects of the type (seen while looking
    for something else) comes first.
    """
    loc = action.get("location")
    pose = location_pose(loc)
    if pose is not None:
        yield pose
        return
    otype = _object_type(action)
    if loc is None:
        state = r.belief.state
        held = set(state.held.values())
        for obj in state.objects.values():
            if obj.type == otype and obj.name not in held:
                yield obj.pose
    name = loc.get("on") if isinstance(loc, Designator) else loc
    yield from r.knowledge.search_locations(otype, None if name is None else str(name))


def search_robot_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """Base poses from which the bound search location can be seen."""
    given = location_pose(action.get("robot-location"))
    if given is not None:
        yield given
        return
    yield from r.knowledge.robot_base_locations(b["search-location"], "see", r.rng)


def navigation_location(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """The base pose to drive to."""
    pose = location_pose(action.get("location"))
    if pose is not None:
        yield pose


def look_target(action: Designator, b: Mapping[str, Any], r: Reasoning) -> Iterator[Pose]:
    """The point to look at (a pose, a location, or an object's pose)."""
    target = action.get("target")
    pose = location_pose(target)
    if pose is None and isinstance(target, Designator) and target.kind == "object":
        pose = object_pose(target, r)
    if pose is not None:
        yield pose
