"""Validating Transport goals: every bad input gets a clear reason before anything moves."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from foresight.belief import ARMS
from foresight.bounds import parse_bound
from foresight.candidates import PROJECTION_RULES
from foresight.geometry import Pose
from foresight.projection_contract import FALLBACKS
from foresight_world.scenario import Location

from .conversions import pose_from_stamped
from .request_checks import MAX_NAME_LENGTH, InvalidRequest, checked_name

__all__ = [
    "MAX_BELIEF_SAMPLES",
    "MAX_FIELD_LENGTH",
    "MAX_PROJECTION_RUNS",
    "MAX_REPROJECTIONS",
    "TARGET_HEIGHT_RANGE",
    "InvalidGoal",
    "TransportRequest",
    "validate_transport",
]

MAX_PROJECTION_RUNS = 64
MAX_BELIEF_SAMPLES = 16
MAX_REPROJECTIONS = 8
MAX_FIELD_LENGTH = MAX_NAME_LENGTH
"""Characters of a goal's names (object type, locations, arm, grasp); longer ones are refused."""
TARGET_HEIGHT_RANGE = (0.0, 0.4)
"""Metres above a surface where a ``target_pose`` (the object's centre) may be."""


class InvalidGoal(ValueError):
    """A goal that cannot be executed; the message says why."""


@dataclass(frozen=True)
class TransportRequest:
    """A checked Transport goal in domain types (None = unconstrained / node default)."""

    object_type: str
    search_location: str | None
    target_location: str | None
    target_pose: Pose | None
    arm: str | None
    grasp: str | None
    projection_runs: int | None
    projection_rule: str | None = None
    """``best-run`` or ``robust`` (None: the node's ``projection_rule``)."""
    belief_samples: int | None = None
    """Belief samples per candidate, M (None: the node's ``belief_samples``)."""
    reprojections: int | None = None
    """Re-projections per segment after a failed prediction (None: the node's ``reprojections``)."""
    fallback: str | None = None
    """After a projection without a successful run: ``online``, ``widen`` or ``evidence`` (None: the node's)."""
    bound: frozenset[str] = frozenset()
    """Evaluation only: the bounds of projection to apply (:mod:`foresight.bounds`); empty for every robot use."""


def validate_transport(
    goal: object,
    object_types: Sequence[str],
    location_names: Sequence[str],
    grasps: Callable[[str], Sequence[str]],
    surfaces: Mapping[str, Location] | None = None,
) -> TransportRequest:
    """Check a ``Transport.Goal``; raises :class:`InvalidGoal` with the reason.

    With ``surfaces`` (the semantic map's locations) a ``target_pose`` must lie on one of them.
    """
    names = (
        "object_type",
        "search_location",
        "target_location",
        "arm",
        "grasp",
        "projection_rule",
        "fallback",
        "bound",
    )
    for name in names:
        _name(goal, name)  # every name is checked before any is looked up
    object_type = _name(goal, "object_type")
    if not object_type:
        raise InvalidGoal("object_type is empty")
    if object_type not in object_types:
        raise InvalidGoal(f"unknown object type {object_type!r}; known: {', '.join(object_types)}")
    search = _name(goal, "search_location") or None
    if search is not None and search not in location_names:
        raise InvalidGoal(f"unknown search location {search!r}; known: {', '.join(location_names)}")
    target = _name(goal, "target_location") or None
    target_pose = _target_pose(goal)
    if target_pose is not None and surfaces is not None:
        _on_a_surface(target_pose, surfaces)
    if target is None and target_pose is None:
        raise InvalidGoal("no target: give target_location (e.g. 'table') or target_pose")
    if target is not None and target not in location_names:
        raise InvalidGoal(f"unknown target location {target!r}; known: {', '.join(location_names)}")
    arm = _name(goal, "arm") or None
    if arm is not None and arm not in ARMS:
        raise InvalidGoal(f"unknown arm {arm!r}; use one of {', '.join(ARMS)} or leave it empty")
    grasp = _name(goal, "grasp") or None
    if grasp is not None and grasp not in grasps(object_type):
        raise InvalidGoal(f"grasp {grasp!r} is not a grasp for {object_type}: {', '.join(grasps(object_type))}")
    runs = int(getattr(goal, "projection_runs", -1))
    if runs < -1 or runs > MAX_PROJECTION_RUNS:
        raise InvalidGoal(f"projection_runs must be -1 (node default), 0 (off) or 1..{MAX_PROJECTION_RUNS}")
    rule = _name(goal, "projection_rule") or None
    if rule is not None and rule not in PROJECTION_RULES:
        raise InvalidGoal(f"projection_rule must be '' (node default) or one of {', '.join(PROJECTION_RULES)}")
    samples = int(getattr(goal, "belief_samples", -1))
    if samples != -1 and not 1 <= samples <= MAX_BELIEF_SAMPLES:
        raise InvalidGoal(f"belief_samples must be -1 (node default) or 1..{MAX_BELIEF_SAMPLES}")
    again = int(getattr(goal, "reprojections", -1))
    if again != -1 and not 0 <= again <= MAX_REPROJECTIONS:
        raise InvalidGoal(f"reprojections must be -1 (node default), 0 (off) or 1..{MAX_REPROJECTIONS}")
    fallback = _name(goal, "fallback") or None
    if fallback is not None and fallback not in FALLBACKS:
        raise InvalidGoal(f"fallback must be '' (node default) or one of {', '.join(FALLBACKS)}")
    try:
        bound = parse_bound(_name(goal, "bound"))
    except ValueError as error:
        raise InvalidGoal(str(error)) from None
    if bound and runs == 0:
        raise InvalidGoal(f"bound {_name(goal, 'bound')!r} bounds projection; projection_runs 0 has none")
    return TransportRequest(
        object_type,
        search,
        target,
        target_pose,
        arm,
        grasp,
        None if runs == -1 else runs,
        rule,
        None if samples == -1 else samples,
        None if again == -1 else again,
        fallback,
        bound,
    )


def _name(goal: object, field: str) -> str:
    """The goal's name ``field`` as given ("" = unset), or InvalidGoal.

    Names are exact, as ROS names are: surrounding whitespace is refused like another case
    (``"MILK"``), not stripped, so what a client sent is what the executive acts on and reports.
    """
    value = str(getattr(goal, field, ""))
    try:
        checked_name(value, field, empty=True)
    except InvalidRequest as error:
        raise InvalidGoal(str(error)) from None
    if value != value.strip():
        raise InvalidGoal(f"{field} {value!r} has leading or trailing whitespace (names are exact)")
    return value


def _target_pose(goal: object) -> Pose | None:
    stamped = getattr(goal, "target_pose", None)
    if stamped is None or not stamped.header.frame_id:
        return None
    if stamped.header.frame_id != "map":
        raise InvalidGoal(f"target_pose must be in frame 'map', not {stamped.header.frame_id!r}")
    pose = pose_from_stamped(stamped)
    values = (*pose.position, *pose.orientation)
    if not all(math.isfinite(v) for v in values):
        raise InvalidGoal("target_pose contains NaN or infinite values")
    norm = math.sqrt(sum(q * q for q in pose.orientation))
    if abs(norm - 1.0) > 1e-3:
        raise InvalidGoal(f"target_pose orientation is not a unit quaternion (norm {norm:.3f})")
    return pose


def _on_a_surface(pose: Pose, surfaces: Mapping[str, Location]) -> None:
    x, y, z = pose.position
    lo, hi = TARGET_HEIGHT_RANGE
    for location in surfaces.values():
        if location.contains(x, y) and lo <= z - location.z <= hi:
            return
    raise InvalidGoal(
        f"target_pose ({x:.2f}, {y:.2f}, {z:.2f}) is not on a known surface "
        f"({', '.join(surfaces)}; up to {hi} m above it)"
    )
