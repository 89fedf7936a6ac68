"""Picking up (set gripper → reach → grasp → grip → lift) and placing (reach → put → release → retract).

As in CRAM, a manipulation failure while lifting (the object is already in the gripper) or
retracting (it is already released) is recorded on that subtask but does not fail the action.

Recovery: when the last approach or the gripper fails (grasping, gripping; putting, releasing),
the hand backs out along its approach (``retreating``) before the failure goes up — picking up
opens the hand first, placing keeps its hold — so a failed attempt never leaves the hand
pressed against the object or closed beside it for the next attempt or the next goal. A
failed retreat is recorded and tolerated: the failure that caused it is the one reported.
"""

from __future__ import annotations

from contextlib import suppress

from ..designators import Designator, an_action
from ..failures import ManipulationFailure, PlanFailure
from ..geometry import Pose
from ..language import current_context, groundings, perform, plan
from ..library import PlanRules
from ..rule_library import (
    arm,
    delivering_arm,
    grasp_pose,
    grasping_force,
    gripper_opening,
    held_grasp,
    lifting_trajectory,
    putting_trajectory,
    reaching_trajectory,
    retracting_trajectory,
    target_location,
)

__all__ = ["PICKING_UP_RULES", "PLACING_RULES", "picking_up", "placing"]

PICKING_UP_RULES: PlanRules = (
    ("arm", arm),
    ("grasp", grasp_pose),
    ("gripper-opening", gripper_opening),
    ("reach-trajectory", reaching_trajectory),
    ("grasp-force", grasping_force),
    ("lift-trajectory", lifting_trajectory),
)
"""Table II: how picking-up grounds its arm, grasp, opening, trajectories and force."""
PLACING_RULES: PlanRules = (
    ("arm", delivering_arm),
    ("grasp", held_grasp),
    ("target", target_location),
    ("put-trajectory", putting_trajectory),
    ("retract-trajectory", retracting_trajectory),
)
"""Placing grounds the holding arm and grasp, the target pose and the put/retract trajectories."""


def _tolerated(action: Designator) -> None:
    # The failed subtask stays in the tree; the action's effect is already achieved.
    with suppress(ManipulationFailure):
        perform(action)


def _retreat(arm: str, approach: tuple[Pose, ...], opening: float | None) -> None:
    """Open the hand to ``opening`` (None: keep the hold) and back out through ``approach`` reversed.

    Each step is tried on its own: a hand that did not open still backs out.
    """
    if opening is not None:
        with suppress(PlanFailure):
            perform(an_action(type="setting-gripper", arm=arm, opening=opening))
    if approach:
        with suppress(PlanFailure):
            perform(an_action(type="retreating", arm=arm, trajectory=tuple(reversed(approach))))


@plan("picking-up")
def picking_up(action: Designator) -> Designator:
    """Grasp ``object`` with ``arm`` and ``grasp`` (grounded if not given); returns the grounding."""
    g = groundings(action).next()
    arm, grasp, obj = g["arm"], g["grasp"], g["object"]
    reach = tuple(g["reach-trajectory"])
    perform(an_action(type="setting-gripper", arm=arm, opening=g["gripper-opening"]))
    perform(an_action(type="reaching", arm=arm, trajectory=reach[:-1]))
    try:
        perform(an_action(type="grasping", arm=arm, trajectory=reach[-1:]))
        perform(an_action(type="gripping", arm=arm, effort=g["grasp-force"], object=obj, grasp=grasp))
    except PlanFailure:
        _retreat(arm, reach[:-1], g["gripper-opening"])
        raise
    _tolerated(an_action(type="lifting", arm=arm, trajectory=g["lift-trajectory"]))
    return g


@plan("placing")
def placing(action: Designator) -> Designator:
    """Put the held ``object`` down at ``target``; returns the grounding."""
    ctx = current_context()
    g = groundings(action).next()
    arm, obj, target = g["arm"], g["object"], g["target"]
    put = tuple(g["put-trajectory"])
    opening = ctx.deps.knowledge.gripper_opening(str(obj.type))
    perform(an_action(type="reaching", arm=arm, trajectory=put[:-1]))
    try:
        perform(an_action(type="putting", arm=arm, trajectory=put[-1:]))
        perform(an_action(type="releasing", arm=arm, opening=opening, object=obj, target=target))
    except PlanFailure:
        _retreat(arm, put[:-1], None)
        raise
    _tolerated(an_action(type="retracting", arm=arm, trajectory=g["retract-trajectory"]))
    return g
