"""Projection workers without ROS: W :class:`ProjectionWorker` s in W processes of this machine.

:class:`ProcessWorkers` is a :class:`~foresight.projection_contract.ProjectionBackend` with W
workers: each job goes by pipe to a process that holds its own projection world, and its task
tree comes back as node states (as a ``projection_world`` node answers). It shows how projection
scales with workers when nothing but the geometry competes for the cores, and allows more
workers than the ROS configurations start.
"""

from __future__ import annotations

import multiprocessing
import queue
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from foresight.failures import failure_from_name
from foresight.projection_contract import ProjectionJob, ProjectionRunResult
from foresight.task_tree import TaskTree
from foresight_world.worker import ProjectionWorker

__all__ = ["ProcessWorkers"]

_WORKER: ProjectionWorker | None = None
"""The projection world of a pool process (made by :func:`_start`)."""


def _start(scenario: str) -> None:
    global _WORKER  # noqa: PLW0603 - one world per pool process
    _WORKER = ProjectionWorker(scenario, name=multiprocessing.current_process().name)


def _project(job: ProjectionJob) -> tuple[str, list[dict[str, Any]], str, str, str, float]:
    """Run ``job`` in this pool process's world: the tree as node states, the failure, worker and time."""
    assert _WORKER is not None, "the pool process has no world"
    result = _WORKER.project(job)
    tree = result.tree
    states = [{"tree_id": tree.tree_id, "sequence": i, **node.state()} for i, node in enumerate(tree)]
    failure = result.failure
    name, message = ("", "") if failure is None else (failure.name, failure.message)
    return tree.tree_id, states, name, message, result.worker, result.worker_time


class ProcessWorkers:
    """``workers`` projection worlds in as many processes; one job per process at a time."""

    def __init__(self, scenario: str, workers: int) -> None:
        context = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_start, initargs=(scenario,))
        self._workers = workers
        self.times: list[float] = []
        """Each job's wall time as this process saw it (pipe both ways and rebuilding the tree)."""
        self.worker_times: list[float] = []
        self._lock = threading.Lock()
        warm: queue.SimpleQueue[None] = queue.SimpleQueue()
        for future in [self._pool.submit(time.sleep, 0.5) for _ in range(workers)]:
            future.add_done_callback(lambda _f: warm.put(None))
        for _ in range(workers):
            warm.get()  # every process started and holds its world

    @property
    def workers(self) -> int:
        """How many runs may execute at once."""
        return self._workers

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        """Run ``job`` in a free pool process."""
        started = time.perf_counter()
        tree_id, states, name, message, worker, worker_time = self._pool.submit(_project, job).result()
        tree = TaskTree.from_events(states, tree_id=tree_id)
        failure = failure_from_name(name, message) if name else None
        with self._lock:
            self.times.append(time.perf_counter() - started)
            self.worker_times.append(worker_time)
        return ProjectionRunResult(tree, failure, worker, worker_time)

    def close(self) -> None:
        """Stop the pool processes."""
        self._pool.shutdown(wait=True, cancel_futures=True)
