"""The executive's side of the projection bounds (evaluation only): made for the first goal that asks.

A goal's ``bound`` (:mod:`foresight.bounds`) gives its projections a ground-truth belief
(``perfect-model``: :class:`~foresight_ros.ground_truth_belief.GroundTruthBelief`) or a copy of
reality to replay candidates on (``clairvoyant``: :class:`~foresight_ros.reality_replica.RosRealityReplica`).
Nothing is created before such a goal, so an executive that is never asked for a bound has no
client of ground truth or of the replica at all: a robot's own goals cannot read what it cannot know.
"""

from __future__ import annotations

from typing import Any

from foresight.bounds import CLAIRVOYANT, PERFECT_MODEL
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from .channels import GROUND_TRUTH_SERVICE, REPLICA
from .goals import InvalidGoal
from .ground_truth_belief import GroundTruthBelief
from .reality_replica import RosRealityReplica

__all__ = ["ProjectionBounds"]


class ProjectionBounds:
    """The ground-truth belief and the reality replica, each made when a goal first asks for its bound."""

    def __init__(self, node: Node, timeout: float, callback_group: CallbackGroup | None = None) -> None:
        self._node = node
        self._timeout = timeout
        self._group = callback_group
        self._truth: GroundTruthBelief | None = None
        self._replica: RosRealityReplica | None = None

    def check(self, bound: frozenset[str]) -> None:
        """Raise :class:`InvalidGoal` when a backend that ``bound`` needs does not answer."""
        if PERFECT_MODEL in bound and not self._ground_truth().available(self._timeout):
            raise InvalidGoal(f"bound {PERFECT_MODEL} needs the reality stand-in's {GROUND_TRUTH_SERVICE}: not there")
        if CLAIRVOYANT in bound and not self._reality_replica().available(self._timeout):
            raise InvalidGoal(
                f"bound {CLAIRVOYANT} needs a reality replica under {REPLICA.motion!r}: start the nodes with "
                "reality_replica (the benchmark does for its clairvoyant rows)"
            )

    def settings(self, bound: frozenset[str]) -> dict[str, Any]:
        """The :class:`~foresight.context.ProjectionSettings` fields of ``bound`` ({} for none)."""
        fields: dict[str, Any] = {}
        if PERFECT_MODEL in bound:
            fields["belief_source"] = self._ground_truth()
        if CLAIRVOYANT in bound:
            fields["replica"] = self._reality_replica()
        return fields

    def _ground_truth(self) -> GroundTruthBelief:
        if self._truth is None:
            self._truth = GroundTruthBelief(self._node, self._timeout, self._group)
        return self._truth

    def _reality_replica(self) -> RosRealityReplica:
        if self._replica is None:
            self._replica = RosRealityReplica(self._node, self._timeout, self._group)
        return self._replica
