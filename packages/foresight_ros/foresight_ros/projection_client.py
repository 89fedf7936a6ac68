"""The executive's projection context: projection runs on ``projection_world`` worker nodes.

Implements :class:`foresight.projection_contract.ProjectionBackend` over ROS: each run takes a
free worker and sends it the whole run as one ``/projection/<w>/project`` request (belief,
segment, seed); the worker answers with the run's task tree, which comes back as a
:class:`~foresight.projection_contract.ProjectionRunResult` naming the worker and its time.
One round trip per run keeps the cost of a run in the worker's geometry, and runs on different
workers execute in parallel processes. Workers are ordinary nodes on the same ROS domain: they may run on other hosts.
When a goal starts, :meth:`RosProjection.new_goal` has every worker clear its ghosts.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence

from foresight.failures import failure_from_name
from foresight.language import TaskCanceled
from foresight.projection_contract import ProjectionJob, ProjectionRunResult, ProjectionUnavailable
from foresight_interfaces.srv import Project
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from rclpy.task import Future
from std_srvs.srv import Trigger

from .channels import clear_scene_service, project_service
from .conversions import job_to_request, tree_from_snapshot
from .process_module_client import CANCEL_POLL, BackendUnavailable, call_service

__all__ = ["CLEAR_WAIT", "SUSPENSION", "RosProjection"]


SUSPENSION = 30.0
"""Seconds a worker that missed its deadline stays out of the pool before it is tried again."""
CLEAR_WAIT = 1.0
"""Seconds a worker's first run of a goal waits for the worker to answer the goal's clear (it
answers at once; after a lost answer the run goes on, and if the clear then comes after it, the
worker's ghosts of that run go with the clear)."""


class RosProjection:
    """A pool of projection workers; at most one run per worker at a time.

    A worker that does not answer within ``timeout`` (dead, hung, or gone from the network) is
    taken out of the pool for :data:`SUSPENSION` seconds and its run goes to another worker; with
    no healthy worker left a run raises :class:`~foresight.projection_contract.ProjectionUnavailable`, and
    the real run proceeds without projection.
    """

    def __init__(
        self,
        node: Node,
        workers: Sequence[str],
        timeout: float,
        callback_group: CallbackGroup,
        *,
        suspension: float = SUSPENSION,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not workers:
            raise ValueError("at least one projection worker is needed")
        self.timeout = timeout
        """Seconds a worker may take to answer a run (settable at run time)."""
        self._suspension = suspension
        self._clock = clock
        self._names = list(dict.fromkeys(workers))
        self._clients = {
            w: node.create_client(Project, project_service(w), callback_group=callback_group) for w in self._names
        }
        self._clear_clients = {
            w: node.create_client(Trigger, clear_scene_service(w), callback_group=callback_group) for w in self._names
        }
        self._clearing: dict[str, tuple[Future, threading.Event]] = {}
        """Worker → its unanswered clear of this goal (its next run waits for it)."""
        self._free = set(self._names)
        self._suspended: dict[str, tuple[float, str]] = {}
        """Worker → (time it may be tried again, why it was taken out)."""
        self._changed = threading.Condition()
        self.cancel: Callable[[], bool] | None = None
        """The running goal's cancellation check (a waiting run ends with TaskCanceled)."""
        self._logger = node.get_logger()

    @property
    def workers(self) -> int:
        """How many runs may execute at once."""
        return len(self._names)

    def healthy(self) -> list[str]:
        """Workers in the pool now (not suspended)."""
        with self._changed:
            return [w for w in self._names if not self._is_suspended(w)]

    def _is_suspended(self, worker: str) -> bool:
        until = self._suspended.get(worker)
        return until is not None and self._clock() < until[0]

    def _take(self, tried: set[str]) -> str | None:
        """A free healthy worker not in ``tried``; None when none is left.

        Waits while candidates are busy: each busy worker is released within its call's
        ``timeout`` (answered, or taken out of the pool), so the wait is bounded.
        """
        with self._changed:
            while True:
                candidates = [w for w in self._names if w not in tried and not self._is_suspended(w)]
                if not candidates:
                    return None
                free = [w for w in candidates if w in self._free]
                if free:
                    self._free.discard(free[0])
                    return free[0]
                if self.cancel is not None and self.cancel():
                    raise TaskCanceled("canceled while waiting for a projection worker")
                self._changed.wait(CANCEL_POLL)

    def _release(self, worker: str, failed: str = "") -> None:
        with self._changed:
            self._free.add(worker)
            if failed:
                self._suspended[worker] = (self._clock() + self._suspension, failed)
            else:
                self._suspended.pop(worker, None)
            self._changed.notify_all()

    def new_goal(self) -> None:
        """A goal starts: every worker that is there clears its ghosts (the last goal's), also one this
        goal will not use. Nothing waits here; a worker's next run waits (at most :data:`CLEAR_WAIT`)
        for its answer, so its clear comes before that run's ghosts."""
        with self._changed:
            for worker, client in self._clear_clients.items():
                stale = self._clearing.pop(worker, None)
                if stale is not None:
                    client.remove_pending_request(stale[0])
                if not client.service_is_ready():
                    continue  # not started (nothing shown) or gone
                done = threading.Event()
                future = client.call_async(Trigger.Request())
                future.add_done_callback(lambda _, done=done: done.set())
                self._clearing[worker] = (future, done)

    def _cleared(self, worker: str) -> None:
        """Wait (bounded) until ``worker`` answered this goal's clear, if it has not yet."""
        with self._changed:
            pending = self._clearing.pop(worker, None)
        if pending is not None and not pending[1].wait(CLEAR_WAIT):
            self._clear_clients[worker].remove_pending_request(pending[0])
            self._logger.warn(f"projection worker {worker} did not answer its clear_scene in {CLEAR_WAIT:g} s")

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        """Run ``job`` on a free healthy worker, on another one if it misses its deadline; its result.

        Raises ProjectionUnavailable when no healthy worker is left, TaskCanceled on cancellation.
        """
        tried: set[str] = set()
        reasons: list[str] = []
        while True:
            worker = self._take(tried)
            if worker is None:
                gone = "; ".join(reasons) or ", ".join(f"{w}: {self._suspended[w][1]}" for w in self._suspended)
                raise ProjectionUnavailable(f"no healthy projection worker ({gone})")
            tried.add(worker)
            failed = ""
            try:
                self._cleared(worker)
                request = job_to_request(job)
                response = call_service(self._clients[worker], request, self.timeout, cancel=self.cancel)
            except BackendUnavailable as e:
                failed = f"{worker}: {e}"
                reasons.append(failed)
                self._logger.warn(f"projection worker {worker} taken out for {self._suspension:.0f} s: {e}")
                continue
            finally:
                self._release(worker, failed)
            break
        if response.error:
            raise BackendUnavailable(f"projection worker {worker} could not project {job.tree_id}: {response.error}")
        failure = None if response.success else failure_from_name(response.failure_type, response.failure_message)
        return ProjectionRunResult(tree_from_snapshot(response.tree), failure, worker, float(response.wall_time))
