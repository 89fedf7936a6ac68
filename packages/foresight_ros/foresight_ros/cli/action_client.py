"""Sending Transport / SetTable goals and following their feedback (shared by the CLIs and tests)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import rclpy
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

__all__ = ["GoalRejected", "GoalTimeout", "LockedActionClient", "send_goal", "spinning_node"]

_ANSWER_WAIT = 10.0
"""Seconds to wait for a goal response before sending the goal again. Long enough that a slow
answer on a loaded machine is not mistaken for a lost request: the resend of a goal that did
arrive is refused as ``executive-busy`` (seen with 3 s in a benchmark on a loaded machine)."""
_SETTLE = 0.5
"""Seconds a new client waits after it sees the server, before its first goal."""


class GoalRejected(RuntimeError):
    """The action server rejected the goal."""


class GoalTimeout(TimeoutError):
    """No server, no answer or no result in time."""


class LockedActionClient(ActionClient):  # type: ignore[misc]
    """An ``ActionClient`` whose requests cannot lose their answers to the executor thread.

    rclpy 7.1.6 (Jazzy's newest) sends a goal, cancel or result request and only then records its
    sequence number. When the executor thread takes the answer in between, the answer is dropped
    ("Ignoring unexpected goal response") and the future never completes: ros2/rclpy#1123, fixed
    upstream by the same lock (ros2/rclpy#1308) but not in this release. Seen here as a goal that
    ran, sent feedback and never reported its acceptance, on a loaded machine.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._requests_lock = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal_async(self, *args: Any, **kwargs: Any) -> Any:
        with self._requests_lock:
            return super().send_goal_async(*args, **kwargs)

    def _cancel_goal_async(self, goal_handle: Any) -> Any:
        with self._requests_lock:
            return super()._cancel_goal_async(goal_handle)

    def _get_result_async(self, goal_handle: Any) -> Any:
        with self._requests_lock:
            return super()._get_result_async(goal_handle)

    async def execute(self, taken_data: dict[str, Any]) -> None:
        answers = {k: v for k, v in taken_data.items() if k in ("goal", "cancel", "result")}
        if answers:
            with self._requests_lock:  # the answers' bookkeeping awaits nothing: no await under the lock
                await super().execute(answers)
        rest = {k: v for k, v in taken_data.items() if k not in answers}
        if rest:
            await super().execute(rest)


@contextmanager
def spinning_node(name: str) -> Iterator[Node]:
    """rclpy initialised and a node spun in a background thread; all of it shut down on exit."""
    rclpy.init()
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        yield node
    finally:
        executor.shutdown()
        spinner.join(5.0)  # a spin thread still in rcl at interpreter exit aborts the process
        node.destroy_node()
        rclpy.try_shutdown()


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
    client, fresh = _client(node, action_type, name)
    if not client.wait_for_server(timeout_sec=server_timeout):
        raise GoalTimeout(f"no action server {name} after {server_timeout:.0f} s")
    if fresh:
        # Seeing the server proves only our side of discovery. A goal sent before the server has
        # matched our response reader is accepted and run, but its answer is lost; the resend
        # is then refused as busy. Discovery has no completion signal, so give it a moment.
        time.sleep(_SETTLE)
    handle = _send(client, goal, feedback, server_timeout)
    if not handle.accepted:
        raise GoalRejected(f"{name} rejected the goal")
    done = threading.Event()
    if on_accepted is not None:
        on_accepted(handle)
    result_future = handle.get_result_async()
    result_future.add_done_callback(lambda _: done.set())
    if not done.wait(timeout):
        handle.cancel_goal_async()
        raise GoalTimeout(f"{name} gave no result within {timeout:.0f} s")
    return result_future.result().result


_CLIENTS_LOCK = threading.Lock()


def _client(node: Node, action_type: Any, name: str) -> tuple[LockedActionClient, bool]:
    """One action client per node and action, kept on the node for its life; True if just created.

    Destroying a client while the node's executor spins in another thread can make that
    executor fail on the client's pending feedback, so clients are reused instead.
    """
    with _CLIENTS_LOCK:
        clients: dict[str, LockedActionClient] = node.__dict__.setdefault("_foresight_action_clients", {})
        fresh = name not in clients
        if fresh:
            clients[name] = LockedActionClient(node, action_type, name)
        return clients[name], fresh


def _send(client: LockedActionClient, goal: Any, feedback: Callable[[Any], None] | None, timeout: float) -> Any:
    """Send the goal; resend when no answer comes.

    ``wait_for_server`` only says the client sees the server; the server may not see the
    client's request writer yet, and a request sent then is lost. A resend gets a new goal id.
    """
    callback = (lambda msg: feedback(msg.feedback)) if feedback else None
    end = time.monotonic() + timeout
    while True:
        done = threading.Event()
        sent = client.send_goal_async(goal, feedback_callback=callback)
        sent.add_done_callback(lambda _, answered=done: answered.set())
        if done.wait(min(_ANSWER_WAIT, max(0.1, end - time.monotonic()))):
            handle = sent.result()
            if handle is None:
                raise GoalRejected("the goal request failed")
            return handle
        if time.monotonic() >= end:
            raise GoalTimeout(f"{client._action_name} did not answer the goal request")
