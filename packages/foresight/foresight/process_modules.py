"""The process-module protocol: the only way plans reach motions and perception.

One implementation drives the real robot (here: the reality stand-in behind ``/pr2/...``),
one the projection world (teleporting, behind ``/projection/...``), one is a fast fake in
tests. Every method blocks until the motion is over and raises a Table I
:class:`~foresight.failures.PlanFailure` when it fails; anything else it raises is a fault.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from .belief import NO_COVARIANCE, Covariance, FlipHypotheses
from .geometry import Pose

__all__ = ["Detection", "ProcessModules"]


@dataclass(frozen=True)
class Detection:
    """One perceived object: unique name, type and (noisy) pose in ``map``, with its uncertainty.

    ``covariance``: the pose's 6×6 covariance as the perception model has it at that distance;
    ``flips``: for a box, the other axis hypotheses with their probabilities (empty: none given).
    """

    name: str
    type: str
    pose: Pose
    covariance: Covariance = NO_COVARIANCE
    flips: FlipHypotheses = ()


@runtime_checkable
class ProcessModules(Protocol):
    """Low-level motions and perception of a PR2, real or projected."""

    def navigate(self, pose: Pose) -> Pose:
        """Drive the base to ``pose`` (``base_footprint`` in ``map``); where it arrived (localization).

        Raises NavigationPoseInCollision, NavigationPoseUnreachable, NavigationGoalNotReached.
        """
        ...

    def move_torso(self, height: float) -> None:
        """Move ``torso_lift_joint`` to ``height`` metres (clamped to its limits)."""
        ...

    def look_at(self, target: Pose) -> None:
        """Point the head camera at ``target``'s position. Raises NeckGoalUnreachable."""
        ...

    def detect(self, object_type: str) -> list[Detection]:
        """Perceive objects of ``object_type`` in view (``""``: every object in view).

        Raises PerceptionObjectNotFound if none.
        """
        ...

    def park_arm(self, arm: str) -> None:
        """Move ``arm`` (``left``/``right``) to its tucked joint configuration, keeping what it holds."""
        ...

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Move the arm's tool frame through ``waypoints`` (tool-frame poses in ``map``).

        Held objects move along. Raises ManipulationPoseUnreachable (no IK),
        ManipulationPoseInCollision, ManipulationGoalNotReached.
        """
        ...

    def set_gripper(self, arm: str, opening: float) -> None:
        """Open the gripper to ``opening`` metres; an object it held is released."""
        ...

    def grip(self, arm: str, effort: float) -> None:
        """Close the gripper with ``effort`` N and hold whatever is between the fingers.

        Raises GripperClosedCompletely when there was nothing to grasp.
        """
        ...
