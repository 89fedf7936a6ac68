"""The one ``PlanFailure`` hierarchy: Table I of the paper plus the high-level failures.

Every failure has a kebab-case ``name`` (the paper's spelling), which is what crosses
process boundaries (ROS results, task-tree events, MCAP); :func:`failure_from_name`
turns it back into the class.
"""

from __future__ import annotations

__all__ = [
    "FAILURE_TYPES",
    "DesignatorGroundingFailed",
    "GripperClosedCompletely",
    "GripperFailure",
    "HighLevelFailure",
    "LookingFailure",
    "ManipulationFailure",
    "ManipulationGoalNotReached",
    "ManipulationPoseInCollision",
    "ManipulationPoseUnreachable",
    "NavigationFailure",
    "NavigationGoalNotReached",
    "NavigationPoseInCollision",
    "NavigationPoseUnreachable",
    "NeckGoalUnreachable",
    "ObjectNowhereToBeFound",
    "ObjectUndeliverable",
    "ObjectUnfetchable",
    "PerceptionFailure",
    "PerceptionObjectNotFound",
    "PlanFailure",
    "failure_from_name",
]


class PlanFailure(Exception):
    """An expected failure of a plan or motion; plans handle these, faults are other exceptions."""

    name = "plan-failure"

    def __init__(self, message: str = "") -> None:
        super().__init__(message or self.name)
        self.message = message or self.name


class PerceptionFailure(PlanFailure):
    name = "perception-failure"


class PerceptionObjectNotFound(PerceptionFailure):
    """Perception system returned no matching object."""

    name = "perception-object-not-found"


class NavigationFailure(PlanFailure):
    name = "navigation-failure"


class NavigationPoseUnreachable(NavigationFailure):
    """Navigation trajectory is blocked."""

    name = "navigation-pose-unreachable"


class NavigationPoseInCollision(NavigationFailure):
    """Navigation goal results in a collision with the environment."""

    name = "navigation-pose-in-collision"


class NavigationGoalNotReached(NavigationFailure):
    """Navigation controller finished but goal was not reached."""

    name = "navigation-goal-not-reached"


class LookingFailure(PlanFailure):
    name = "looking-failure"


class NeckGoalUnreachable(LookingFailure):
    """Look goal tries to twist robot's neck."""

    name = "neck-goal-unreachable"


class ManipulationFailure(PlanFailure):
    name = "manipulation-failure"


class ManipulationPoseUnreachable(ManipulationFailure):
    """No IK solution exists for pose."""

    name = "manipulation-pose-unreachable"


class ManipulationGoalNotReached(ManipulationFailure):
    """Manipulation controller finished but goal was not reached."""

    name = "manipulation-goal-not-reached"


class ManipulationPoseInCollision(ManipulationFailure):
    """Manipulation trajectory generates a collision with the environment."""

    name = "manipulation-pose-in-collision"


class GripperFailure(PlanFailure):
    name = "gripper-failure"


class GripperClosedCompletely(GripperFailure):
    """Gripper closed completely although an object was expected to be grasped."""

    name = "gripper-closed-completely"


class HighLevelFailure(PlanFailure):
    name = "high-level-failure"


class ObjectUnfetchable(HighLevelFailure):
    """Fetching gave up after its retries."""

    name = "object-unfetchable"


class ObjectUndeliverable(HighLevelFailure):
    """Delivering gave up after its retries."""

    name = "object-undeliverable"


class ObjectNowhereToBeFound(HighLevelFailure):
    """Searching looked at every search location and found nothing."""

    name = "object-nowhere-to-be-found"


class DesignatorGroundingFailed(HighLevelFailure):
    """The reasoning rules have no (further) grounding for a description."""

    name = "designator-grounding-failed"


def _all_subclasses(cls: type[PlanFailure]) -> list[type[PlanFailure]]:
    out: list[type[PlanFailure]] = [cls]
    for sub in cls.__subclasses__():
        out.extend(_all_subclasses(sub))
    return out


FAILURE_TYPES: dict[str, type[PlanFailure]] = {c.name: c for c in _all_subclasses(PlanFailure)}


def failure_from_name(name: str, message: str = "") -> PlanFailure:
    """Rebuild a failure from its kebab-case name; unknown names give a plain ``PlanFailure``."""
    cls = FAILURE_TYPES.get(name)
    if cls is None:
        failure = PlanFailure(message or name)
        failure.name = name
        return failure
    return cls(message)
