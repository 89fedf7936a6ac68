"""What the task_tree_recorder reports of itself: whether it is writing a given recording right now.

The executive names a recording in a result only while the recorder writes it (its latched
status on ``RECORDER_STATUS_TOPIC``, see ``nodes/task_tree_recorder.py``): the bag directory the
recorder reports as its ``path`` — what a user opens — or the MCAP ``file`` in it.
"""

from __future__ import annotations

import threading
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from .channels import RECORDER_STATUS_QOS, RECORDER_STATUS_TOPIC

__all__ = ["RecorderWatch"]


class RecorderWatch:
    """The task_tree_recorder's state as its latched status reports it (see ``RECORDER_STATUS_TOPIC``)."""

    def __init__(self, node: Node, group: CallbackGroup) -> None:
        self._latest: DiagnosticStatus | None = None
        self._arrived = threading.Event()
        self._subscription = node.create_subscription(
            DiagnosticStatus, RECORDER_STATUS_TOPIC, self._on_status, RECORDER_STATUS_QOS, callback_group=group
        )

    def _on_status(self, status: DiagnosticStatus) -> None:
        self._latest = status
        self._arrived.set()

    def session(self, recording: str, timeout: float = 0.0) -> DiagnosticStatus | None:
        """The recorder's status if it is alive and writing the file ``recording`` (waiting up to
        ``timeout`` s for a first status), else None; equal statuses are one recording session."""
        if timeout > 0:
            self._arrived.wait(timeout)
        status = self._latest
        if status is None or status.level != DiagnosticStatus.OK or self._subscription.get_publisher_count() == 0:
            return None  # never heard, failed, or gone (a latched status outlives its recorder)
        values = {v.key: v.value for v in status.values}
        named = Path(recording).absolute()
        written = [Path(values[key]) for key in ("path", "file") if values.get(key)]
        return status if named in written else None
