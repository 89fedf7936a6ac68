"""The executive's projection context: projection runs on ``projection_world`` worker nodes.

Implements :class:`foresight.projection.RemoteProjectionContext` over ROS: each run takes a
free worker and sends it the whole run as one ``/projection/<w>/project`` request (belief,
segment, seed); the worker answers with the run's task tree. One round trip per run keeps the
cost of a run in the worker's geometry, and runs on different workers execute in parallel
processes. Workers are ordinary nodes on the same ROS domain: they may run on other hosts.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence
from dataclasses import replace

from foresight.belief import BeliefState
from foresight.failures import PlanFailure, failure_from_name
from foresight.projection import ProjectionJob
from foresight.task_tree import TaskTree
from foresight_interfaces.srv import Project
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from .channels import project_service
from .conversions import job_to_request, tree_from_snapshot
from .process_module_client import BackendUnavailable, call_service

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
        self._clients = {}
        for worker in workers:
            self._free.put(worker)
            self._clients[worker] = node.create_client(Project, project_service(worker), callback_group=callback_group)
        self._names = list(workers)
        self._lock = threading.Lock()
        self.assignments: dict[int, str] = {}
        """Run index → worker of the latest projection."""
        self.worker_times: dict[int, float] = {}
        """Run index → seconds the worker spent on the latest projection's run."""

    @property
    def workers(self) -> int:
        """How many runs may execute at once."""
        return len(self._names)

    def project(self, job: ProjectionJob) -> tuple[TaskTree, PlanFailure | None]:
        """Run ``job`` on the next free worker; its tree and failure. Faults raise BackendUnavailable."""
        try:
            worker = self._free.get(timeout=self._timeout)
        except queue.Empty as e:
            raise BackendUnavailable(f"no projection worker became free within {self._timeout:.1f} s") from e
        try:
            belief = self._refresh(job.belief) if self._refresh else job.belief
            request = job_to_request(replace(job, belief=belief))
            try:
                response = call_service(self._clients[worker], request, self._timeout)
            except BackendUnavailable as e:
                raise BackendUnavailable(f"projection worker {worker}: {e}") from e
        finally:
            self._free.put(worker)
        if response.error:
            raise BackendUnavailable(f"projection worker {worker} could not project {job.tree_id}: {response.error}")
        with self._lock:
            self.assignments[job.run_index] = worker
            self.worker_times[job.run_index] = float(response.wall_time)
        failure = None if response.success else failure_from_name(response.failure_type, response.failure_message)
        return tree_from_snapshot(response.tree), failure
