"""The executive's projection context: projection runs on ``projection_world`` worker nodes.

Implements :class:`foresight.projection.ProjectionContext` over ROS: each run takes a free
worker, syncs the belief into it (``/projection/<w>/sync_belief``) and drives it through
``/projection/<w>/pr2/...`` and ``/projection/<w>/perception/...``. Nothing here touches a real
channel, so the robot cannot sleepwalk. Workers are ordinary nodes on the same ROS domain: they
may run on other hosts.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

from foresight.belief import BeliefState
from foresight.process_modules import ProcessModules
from foresight_interfaces.srv import SyncBelief
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from .channels import PROJECTION_PREFIX, projection_channels
from .conversions import belief_to_msg
from .process_module_client import BackendUnavailable, RosProcessModules, call_service

__all__ = ["RosProjection"]


class RosProjection:
    """A pool of projection workers; at most one run per worker at a time."""

    def __init__(
        self,
        node: Node,
        workers: Sequence[str],
        timeout: float,
        callback_group: CallbackGroup,
        refresh: Callable[[BeliefState], BeliefState] | None = None,
    ) -> None:
        if not workers:
            raise ValueError("at least one projection worker is needed")
        self._timeout = timeout
        self._refresh = refresh
        self._free: queue.Queue[str] = queue.Queue()
        self._modules: dict[str, RosProcessModules] = {}
        self._sync = {}
        for worker in workers:
            self._free.put(worker)
            self._modules[worker] = RosProcessModules(node, projection_channels(worker), timeout, callback_group)
            self._sync[worker] = node.create_client(
                SyncBelief, f"{PROJECTION_PREFIX}/{worker}/sync_belief", callback_group=callback_group
            )
        self._names = list(workers)
        self._lock = threading.Lock()
        self.assignments: dict[int, str] = {}
        """Run index → worker of the latest projection."""

    @property
    def workers(self) -> int:
        """How many runs may execute at once."""
        return len(self._names)

    @property
    def requests(self) -> int:
        """Motion and perception requests sent to all workers so far."""
        return sum(m.requests for m in self._modules.values())

    @contextmanager
    def projection_run(self, run_index: int, belief: BeliefState) -> Iterator[ProcessModules]:
        """Take a free worker, reset it to ``belief`` and give its process modules."""
        try:
            worker = self._free.get(timeout=self._timeout)
        except queue.Empty as e:
            raise BackendUnavailable(f"no projection worker became free within {self._timeout:.1f} s") from e
        try:
            self._reset(worker, self._refresh(belief) if self._refresh else belief)
            with self._lock:
                self.assignments[run_index] = worker
            yield self._modules[worker]
        finally:
            self._free.put(worker)

    def _reset(self, worker: str, belief: BeliefState) -> None:
        try:
            response = call_service(self._sync[worker], SyncBelief.Request(belief=belief_to_msg(belief)), self._timeout)
        except BackendUnavailable as e:
            raise BackendUnavailable(f"projection worker {worker}: {e}") from e
        if not response.success:
            raise BackendUnavailable(f"projection worker {worker} could not sync: {response.message}")
