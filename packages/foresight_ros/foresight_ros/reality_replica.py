"""The reality replica over ROS: an exact copy of the stand-in that an evaluation bound replays on.

:class:`RosRealityReplica` is :class:`foresight.projection_contract.RealityReplica` for a system
started with ``SystemOptions.reality_replica``: a second pr2_motion and perception_stub under
``replica/`` (:data:`~foresight_ros.channels.REPLICA`), started with ``replica`` so that they take
a foreign state. :meth:`~RosRealityReplica.copy_reality` reads reality's and perception's whole
state (``reality/get_state``, ``perception/get_state``: reading changes nothing there) and sets
it on the replica's; from then on the same motions and detections on the replica answer exactly
as they would on reality (the same noise draws and failures). Each copy is a new run of the
replica, so its answers name run ids of their own: they never pass for reality's, and only this
object's process modules (with a :class:`~foresight_ros.process_module_client.RunWatch` of their
own, taken afresh at every copy) accept them. Nothing here touches the real process modules or
the executive's robot state.
"""

from __future__ import annotations

import time

from foresight_interfaces.srv import BackendState
from rclpy.callback_groups import CallbackGroup, MutuallyExclusiveCallbackGroup
from rclpy.client import Client
from rclpy.node import Node

from .channels import (
    PERCEPTION_GET_STATE_SERVICE,
    PERCEPTION_SET_STATE_SERVICE,
    REALITY_GET_STATE_SERVICE,
    REALITY_SET_STATE_SERVICE,
    REPLICA,
    replica_name,
)
from .process_module_client import BackendUnavailable, RosProcessModules, call_service

__all__ = ["ReplicaCopyRefused", "RosRealityReplica"]


class ReplicaCopyRefused(BackendUnavailable):
    """The replica did not take reality's state (it is no replica, or its copy would not be exact)."""

    failure_type = "replica-copy-refused"


class RosRealityReplica:
    """An exact copy of reality to move and perceive in (evaluation only: the clairvoyant bound).

    Args:
        node: the node whose executor spins ``callback_group`` in another thread than the caller's.
        timeout: seconds each state service may take to answer (a copy replays reality's run
            since its beginning, so allow for that).
        callback_group: the group of every client here (None: a group of its own).
    """

    def __init__(self, node: Node, timeout: float, callback_group: CallbackGroup | None = None) -> None:
        self._node = node
        self.timeout = timeout
        group = callback_group or MutuallyExclusiveCallbackGroup()
        self._modules = RosProcessModules(node, REPLICA, timeout, group)
        names = {
            "reality/get": REALITY_GET_STATE_SERVICE,
            "perception/get": PERCEPTION_GET_STATE_SERVICE,
            "reality/set": replica_name(REALITY_SET_STATE_SERVICE),
            "perception/set": replica_name(PERCEPTION_SET_STATE_SERVICE),
        }
        self._clients: dict[str, Client] = {
            key: node.create_client(BackendState, name, callback_group=group) for key, name in names.items()
        }
        self.copies = 0
        """Copies made so far."""
        self.last_copy_seconds = 0.0
        """Wall time the last :meth:`copy_reality` took, s."""
        self.last_state_size = 0
        """Characters of reality's and perception's state JSON at the last copy."""

    @property
    def process_modules(self) -> RosProcessModules:
        """Motions and perception of the replica (``replica/pr2/...``, ``replica/perception/...``)."""
        return self._modules

    def copy_reality(self) -> None:
        """Make the replica an exact copy of reality and its perception as they are now.

        Raises :class:`~foresight_ros.process_module_client.BackendUnavailable` when a state
        service does not answer in time, :class:`ReplicaCopyRefused` when one refuses.
        """
        start = time.monotonic()
        reality = self._state("reality/get")
        perception = self._state("perception/get")
        self._set("reality/set", reality)
        self._set("perception/set", perception)
        # A copy is a new run of each replica backend: the answers from now on are of it.
        self._modules.runs.forget()
        self._modules.state_stamp = 0.0
        self.copies += 1
        self.last_state_size = len(reality) + len(perception)
        self.last_copy_seconds = time.monotonic() - start

    def available(self, timeout: float = 0.0) -> bool:
        """Whether reality's and the replica's state services are all there (waiting up to ``timeout``
        s in all); the replica's nodes serve their motions and perception beside them."""
        end = time.monotonic() + timeout
        for client in self._clients.values():
            if not client.service_is_ready() and not client.wait_for_service(
                timeout_sec=max(0.0, end - time.monotonic())
            ):
                return False
        return True

    def destroy(self) -> None:
        """Destroy every client."""
        self._modules.destroy()
        for client in self._clients.values():
            self._node.destroy_client(client)
        self._clients.clear()

    def _state(self, key: str) -> str:
        client = self._clients[key]
        response = call_service(client, BackendState.Request(), self.timeout)
        if not response.success:
            raise ReplicaCopyRefused(f"{client.service_name} refused: {response.message}")
        return str(response.state_json)

    def _set(self, key: str, state_json: str) -> None:
        client = self._clients[key]
        response = call_service(client, BackendState.Request(state_json=state_json), self.timeout)
        if not response.success:
            raise ReplicaCopyRefused(f"{client.service_name} refused the copy: {response.message}")
