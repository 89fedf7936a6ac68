"""Delivering: go to a base pose for reaching the target, look, place; CRAM's failure handling.

A failure of navigating, looking or placing relocates the base for the same target (up to
:data:`RELOCATION_RETRIES`), then takes the next target location (up to
:data:`TARGET_LOCATION_RETRIES`, relocations counted afresh). When the rules find no base pose
at all for a target they move on to the next target by themselves; that costs one of
:data:`OUTER_TARGET_RETRIES`. Then delivering gives up with ``object-undeliverable``.

Soft constraints (``prefer``: the base and target a projection chose) are tried first and
relaxed in :data:`RELAXATION` order on the same counters, so a projected delivering has exactly
the attempts of an unprojected one.
"""

from __future__ import annotations

from ..designators import Designator, an_action
from ..failures import (
    DesignatorGroundingFailed,
    GripperFailure,
    LookingFailure,
    ManipulationFailure,
    NavigationFailure,
    ObjectUndeliverable,
    PlanFailure,
)
from ..geometry import Pose
from ..language import RetryCounter, current_context, current_task, perform, plan, relaxed_groundings
from ..library import PlanRules
from ..rule_library import delivering_arm, held_grasp, target_location, target_robot_location

__all__ = [
    "DELIVERING_RULES",
    "OUTER_TARGET_RETRIES",
    "RELAXATION",
    "RELOCATION_RETRIES",
    "TARGET_LOCATION_RETRIES",
    "delivering",
]

OUTER_TARGET_RETRIES = 2
RELOCATION_RETRIES = 5
TARGET_LOCATION_RETRIES = 2
RELAXATION = (("robot-location",), ("target",))
"""The order in which delivering drops the soft constraints of its ``prefer`` description."""

DELIVERING_RULES: PlanRules = (
    ("target", target_location),
    ("robot-location", target_robot_location),
    ("arm", delivering_arm),
    ("grasp", held_grasp),
)
"""Delivering grounds the target pose, a base location to reach it, and the holding arm and grasp."""


@plan("delivering")
def delivering(action: Designator) -> Designator:
    """Deliver the held ``object`` to ``target``; returns its description at the target."""
    ctx = current_context()
    obj: Designator = action["object"]
    solutions = relaxed_groundings(action, RELAXATION)
    outer = RetryCounter("outer-target-location", OUTER_TARGET_RETRIES)
    relocations = RetryCounter("relocation", RELOCATION_RETRIES)
    targets = RetryCounter("target-location", TARGET_LOCATION_RETRIES)
    try:
        g = solutions.next()
    except DesignatorGroundingFailed as e:
        raise ObjectUndeliverable(f"no way to deliver {obj}") from e
    at: Pose | None = None
    while True:
        failure: PlanFailure
        try:
            base: Pose = g["robot-location"]
            if at != base:
                at = None
                perform(an_action(type="navigating", location=base))
                at = base
            perform(an_action(type="looking", target=g["target"]))
            perform(an_action(type="placing", object=obj, arm=g["arm"], grasp=g["grasp"], target=g["target"]))
            return obj.augmented(location=g["target"], held_by=None, grasp=None)
        except (NavigationFailure, LookingFailure, ManipulationFailure, GripperFailure) as f:
            failure = f
        except DesignatorGroundingFailed as f:
            failure = f
        previous_target = g["target"]
        try:
            if relocations.consume():
                g = solutions.next_different("robot-location")
                if g["target"] != previous_target and not outer.consume():
                    raise ObjectUndeliverable(f"no base location for any target: {failure.name}") from failure
            elif targets.consume():
                relocations.reset()
                g = solutions.next_different("target")
            else:
                raise ObjectUndeliverable(f"gave up delivering: {failure.name}") from failure
        except DesignatorGroundingFailed:
            raise ObjectUndeliverable(f"no further grounding after {failure.name}") from failure
        node = current_task()
        if node is not None:
            ctx.tree.update_parameters(
                node,
                {"relocations": relocations.used, "target-retries": targets.used, "outer-target-retries": outer.used},
            )
