"""Fetching: go to a base pose for reaching, look, re-perceive, pick up; CRAM's failure handling.

Next grounding on a failure: a manipulation failure takes the next grounding (next grasp,
then next arm, then next base location); a navigation, looking or perception failure the next
base location. Every change of base location after a failure is a relocation; after
:data:`RELOCATION_RETRIES` of them fetching gives up with ``object-unfetchable``. A gripper
failure (nothing grasped) is retried :data:`REGRASP_RETRIES` time with the same grounding
after re-perceiving. A ``relocations`` property sets another budget (e.g. a few attempts where
projection found the object infeasible as perceived).

Soft constraints (``prefer``: the arm, grasp and base a projection chose) are tried first and
relaxed in :data:`RELAXATION` order — base location, then arm and grasp — on the same counters:
a projected fetching has exactly the attempts of an unprojected one.

Re-projection (issue 14): when the preferred grounding fails and the enclosing plan can replan
(:func:`~foresight.language.replanning`), fetching re-perceives the object from where it stands
and asks for new soft constraints before relaxing; the groundings start again from them on the
same counters, and a re-projection counts as one relocation (it is refused when none is left),
so the real attempts never exceed what the counters give an unprojected fetching.
"""

from __future__ import annotations

from ..designators import Designator, an_action
from ..failures import (
    DesignatorGroundingFailed,
    GripperFailure,
    LookingFailure,
    ManipulationFailure,
    NavigationFailure,
    ObjectUnfetchable,
    PerceptionFailure,
    PlanFailure,
)
from ..geometry import Pose
from ..language import (
    RetryCounter,
    can_replan,
    current_context,
    current_task,
    perform,
    plan,
    relaxed_groundings,
    replan,
)
from ..library import PlanRules
from ..rule_library import robot_base_location
from .manipulation import PICKING_UP_RULES

__all__ = ["FETCHING_RULES", "REGRASP_RETRIES", "RELAXATION", "RELOCATION_RETRIES", "fetching"]

RELOCATION_RETRIES = 10
REGRASP_RETRIES = 1
RELAXATION = (("robot-location",), ("arm", "grasp"))
"""The order in which fetching drops the soft constraints of its ``prefer`` description."""

FETCHING_RULES: PlanRules = (("robot-location", robot_base_location), *PICKING_UP_RULES)
"""Fetching grounds a base location for reaching first, then what picking-up needs."""


@plan("fetching")
def fetching(action: Designator) -> Designator:
    """Fetch ``object``; returns its description with ``held-by`` and ``grasp``."""
    ctx = current_context()
    obj: Designator = action["object"]
    solutions = relaxed_groundings(action, RELAXATION)
    budget = int(action.get("relocations", RELOCATION_RETRIES))
    relocations = RetryCounter("relocation-for-ik", budget)
    regrasps = RetryCounter("regrasp", REGRASP_RETRIES)
    try:
        g = solutions.next()
    except DesignatorGroundingFailed as e:
        raise ObjectUnfetchable(f"no way to fetch {obj}") from e
    perceived_at: Pose | None = None
    reprojections = 0
    while True:
        failure: PlanFailure
        try:
            base: Pose = g["robot-location"]
            if perceived_at != base:
                perceived_at = None
                perform(an_action(type="navigating", location=base))
                perform(an_action(type="moving-torso", height=ctx.deps.torso_height))
                perform(an_action(type="looking", target=obj))
                obj = perform(an_action(type="detecting", object=obj))
                perceived_at = base
            perform(an_action(type="picking-up", object=obj, arm=g["arm"], grasp=g["grasp"]))
            return obj.augmented(held_by=g["arm"], grasp=g["grasp"], location=None)
        except GripperFailure as f:
            if regrasps.consume():
                perceived_at = None
                continue
            failure, different = f, None
        except (NavigationFailure, LookingFailure, PerceptionFailure) as f:
            failure, different = f, "robot-location"
        except ManipulationFailure as f:
            failure, different = f, None
        except DesignatorGroundingFailed as f:
            failure, different = f, None
        previous = g["robot-location"]
        if solutions.level == 0 and action.get("prefer") is not None and relocations.remaining > 0 and can_replan():
            obj = _reperceive(obj, perceived_at is not None)
            prefer = replan(obj)
            if prefer is not None:
                relocations.consume()
                reprojections += 1
                action = action.without("prefer").augmented(prefer=prefer)
                solutions = relaxed_groundings(action, RELAXATION)
                perceived_at = None
                node = current_task()
                if node is not None:
                    ctx.tree.update_parameters(node, {"relocations": relocations.used, "reprojections": reprojections})
                try:
                    g = solutions.next()
                except DesignatorGroundingFailed:
                    raise ObjectUnfetchable(f"no grounding after re-projecting: {failure.name}") from failure
                continue
        try:
            g = solutions.next() if different is None else solutions.next_different(different)
        except DesignatorGroundingFailed:
            raise ObjectUnfetchable(f"no further grounding after {failure.name}") from failure
        if g["robot-location"] != previous:
            if not relocations.consume():
                raise ObjectUnfetchable(f"gave up after {budget} relocations: {failure.name}") from failure
            node = current_task()
            if node is not None:
                ctx.tree.update_parameters(node, {"relocations": relocations.used})


def _reperceive(obj: Designator, at_base: bool) -> Designator:
    """Look at and detect ``obj`` again from where the robot stands (the belief follows); as it was on failure."""
    if not at_base:
        return obj
    try:
        perform(an_action(type="looking", target=obj))
        seen: Designator = perform(an_action(type="detecting", object=obj))
    except PlanFailure:
        return obj
    return seen
