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
from .process_module_client import BackendUnavailable, RosProcessModules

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
        client = self._sync[worker]
        if not client.service_is_ready() and not client.wait_for_service(timeout_sec=self._timeout):
            raise BackendUnavailable(f"projection worker {worker} is not available ({client.srv_name})")
        done = threading.Event()
        future = client.call_async(SyncBelief.Request(belief=belief_to_msg(belief)))
        future.add_done_callback(lambda _: done.set())
        if not done.wait(self._timeout):
            client.remove_pending_request(future)
            raise BackendUnavailable(f"projection worker {worker} did not sync within {self._timeout:.1f} s")
        response = future.result()
        if response is None or not response.success:
            message = "no response" if response is None else response.message
            raise BackendUnavailable(f"projection worker {worker} could not sync: {message}")
