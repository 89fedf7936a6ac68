"""Sending Transport / SetTable goals and following their feedback (shared by the CLIs and tests)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from rclpy.action import ActionClient
from rclpy.node import Node

__all__ = ["GoalRejected", "GoalTimeout", "send_goal"]


class GoalRejected(RuntimeError):
    """The action server rejected the goal."""


class GoalTimeout(TimeoutError):
    """No server, no answer or no result in time."""


def send_goal(
    node: Node,
    action_type: Any,
    name: str,
    goal: Any,
    *,
    timeout: float,
    server_timeout: float = 30.0,
    feedback: Callable[[Any], None] | None = None,
    on_accepted: Callable[[Any], None] | None = None,
) -> Any:
    """Send ``goal`` to ``name`` and block until its result; the node must be spun by another thread.

    Returns the result message (``.result``'s content) and raises :class:`GoalRejected` or
    :class:`GoalTimeout`; ``on_accepted`` gets the goal handle (e.g. to cancel it).
    """
    client = ActionClient(node, action_type, name)
    try:
        if not client.wait_for_server(timeout_sec=server_timeout):
            raise GoalTimeout(f"no action server {name} after {server_timeout:.0f} s")
        done = threading.Event()
        sent = client.send_goal_async(
            goal, feedback_callback=(lambda msg: feedback(msg.feedback)) if feedback else None
        )
        sent.add_done_callback(lambda _: done.set())
        if not done.wait(server_timeout):
            raise GoalTimeout(f"{name} did not answer the goal request")
        handle = sent.result()
        if handle is None or not handle.accepted:
            raise GoalRejected(f"{name} rejected the goal")
        if on_accepted is not None:
            on_accepted(handle)
        done.clear()
        result_future = handle.get_result_async()
        result_future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            handle.cancel_goal_async()
            raise GoalTimeout(f"{name} gave no result within {timeout:.0f} s")
        return result_future.result().result
    finally:
        client.destroy()
