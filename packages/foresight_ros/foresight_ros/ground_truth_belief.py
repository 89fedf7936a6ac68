"""The perfect-model belief: what projection starts from when its model is reality itself (evaluation only).

The perfect-model bound of the benchmark builds the projection worlds from the reality
stand-in's true state instead of the executive's belief: the true base pose and joints, every
object at its true pose with no uncertainty (no covariance, no axis hypotheses), what each
gripper truly holds and every furniture piece where it truly stands. :class:`GroundTruthBelief`
asks the stand-in for it (``/reality/get_ground_truth``, the service the perception stub sees
through) with an observation of no duration, so the robot's clock does not move.

Object names are the stand-in's, and they are the executive's too: the perception stub reports
each detection under the true object's name (:mod:`foresight_world.perception`).

A robot never does this. The client is made at the first use only, so an executive that never
evaluates the bound has no client of the ground truth at all.
"""

from __future__ import annotations

import threading

from foresight.belief import BeliefState
from foresight_interfaces.srv import GroundTruth
from rclpy.callback_groups import CallbackGroup
from rclpy.client import Client
from rclpy.node import Node

from .channels import GROUND_TRUTH_SERVICE
from .conversions import belief_from_msg, furniture_from_msgs
from .process_module_client import BackendUnavailable, call_service

__all__ = ["GroundTruthBelief"]


class GroundTruthBelief:
    """``belief → the stand-in's true state as a belief`` for the perfect-model bound.

    Args:
        node: the node the client belongs to; its executor must spin in other threads than the
            caller's (the executive's goal thread calls, as for every backend).
        timeout: seconds the stand-in may take to answer (the wait for the service included).
        callback_group: the client's group (one that the goal thread does not hold).
    """

    def __init__(self, node: Node, timeout: float, callback_group: CallbackGroup | None = None) -> None:
        self._node = node
        self.timeout = timeout
        """Seconds the stand-in may take to answer (settable at run time)."""
        self._callback_group = callback_group
        self._client: Client | None = None
        self._lock = threading.Lock()

    def _truth_client(self) -> Client:
        with self._lock:
            if self._client is None:
                self._client = self._node.create_client(
                    GroundTruth, GROUND_TRUTH_SERVICE, callback_group=self._callback_group
                )
            return self._client

    def available(self, timeout: float = 0.0) -> bool:
        """Whether the stand-in's ground truth is served (waiting up to ``timeout`` s); makes the client."""
        client = self._truth_client()
        return client.service_is_ready() or (timeout > 0.0 and client.wait_for_service(timeout_sec=timeout))

    def __call__(self, belief: BeliefState) -> BeliefState:
        """The perfect-model belief, whatever ``belief`` says: the stand-in's true state right now.

        Raises :class:`~foresight_ros.process_module_client.BackendUnavailable` when the stand-in
        does not answer within :attr:`timeout`.
        """
        del belief  # a perfect model needs nothing the robot believes
        client = self._truth_client()
        read = GroundTruth.Request(duration=0.0)  # no robot time passes: a read without effect
        try:
            # The read itself is the probe: a request to a restarted stand-in that is not yet
            # matched would be lost, an answered probe proves the way both ways.
            answer = call_service(client, read, self.timeout, probe=read)
        except BackendUnavailable as e:
            raise BackendUnavailable(
                f"the perfect-model bound needs the reality stand-in's ground truth ({client.service_name}): {e}"
            ) from e
        truth = belief_from_msg(answer.truth)
        return BeliefState(
            robot_pose=truth.robot_pose,
            joint_positions=truth.joint_positions,
            objects=truth.objects,
            held=truth.held,
            furniture=furniture_from_msgs(answer.furniture),
        )

    def destroy(self) -> None:
        """Destroy the client, if one was made."""
        with self._lock:
            if self._client is not None:
                self._node.destroy_client(self._client)
                self._client = None
