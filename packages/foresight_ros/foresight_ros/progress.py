"""Transport feedback from the plan's progress: a real-tree listener and a projection-run callback."""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from typing import Any

from foresight.task_tree import TaskTree
from foresight_interfaces.action import Transport

__all__ = ["TransportProgress"]


class TransportProgress:
    """Sends a ``Transport.Feedback`` for every real task-tree event and every finished projection run.

    Args:
        runs: the most runs one projection makes (K × M), reported as ``projection_runs_total``.
        send: publishes one feedback message (the goal handle's, or SetTable's forwarder).
    """

    def __init__(self, runs: int, send: Callable[[Transport.Feedback], None]) -> None:
        self._runs = runs
        self._send = send
        self._done = 0
        self._lock = threading.Lock()

    def on_real_event(self, event: Mapping[str, Any]) -> None:
        """A real task-tree event (listener of the real tree)."""
        parts = str(event["path"]).split("/")
        phase = parts[1] if len(parts) > 1 else parts[0]
        self._emit(str(event["path"]), str(event["status"]), phase)

    def on_projection_done(self, tree: TaskTree) -> None:
        """A projection run finished with ``tree``."""
        with self._lock:
            self._done += 1
        root = tree.roots[0] if tree.roots else None
        status = str(root.status) if root is not None else "failed"
        self._emit(f"{tree.tree_id}:{root.path if root else ''}", status, "projecting")

    def _emit(self, path: str, status: str, phase: str) -> None:
        with self._lock:
            done = self._done
        self._send(
            Transport.Feedback(
                task_path=path, status=status, phase=phase, projection_runs_done=done, projection_runs_total=self._runs
            )
        )
