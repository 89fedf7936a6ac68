"""Sending Transport / SetTable goals and following their feedback (shared by the CLIs and tests)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import rclpy
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

__all__ = [
    "LOST_BOUND",
    "GoalInterrupted",
    "GoalLost",
    "GoalRejected",
    "GoalTimeout",
    "LockedActionClient",
    "send_goal",
    "spinning_node",
]

_ANSWER_WAIT = 10.0
"""Seconds to wait for a goal response before sending the goal again. Long enough that a slow
answer on a loaded machine is not mistaken for a lost request: the resend of a goal that did
arrive is refused as ``executive-busy`` (seen with 3 s in a benchmark on a loaded machine)."""
_SETTLE = 0.5
"""Seconds a new client waits after it sees the server, before its first goal."""
_POLL = 0.25
"""Seconds between looks at the server's presence and the context while a goal runs."""
LOST_BOUND = 25.0
"""Seconds after the action server's process dies within which :func:`send_goal` raises
:class:`GoalLost`: a killed participant leaves the graph when its Fast DDS lease expires (20 s,
``config/fastdds_loopback.xml``), then one :data:`_POLL` and the grace for a last result, with
margin for a loaded machine. A server that ends in order (SIGINT, SIGTERM) leaves at once."""
_GRACE = 0.5
"""Seconds a result may still arrive after the server's endpoints left (an orderly end)."""


class GoalRejected(RuntimeError):
    """The action server rejected the goal."""


class GoalTimeout(TimeoutError):
    """No server, no answer or no result in time."""


class GoalLost(GoalTimeout):
    """The action server that accepted the goal is gone (its process died) before the goal's result.

    A :class:`GoalTimeout` so every caller that handles one (the demo, the transport CLI, the
    benchmark) reports it and exits non-zero; it comes within :data:`LOST_BOUND` s of the death
    instead of at the end of the whole timeout.
    """


class GoalInterrupted(GoalTimeout):
    """The ROS context was shut down (rclpy's SIGINT / SIGTERM handler) while waiting for the goal."""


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
def spinning_node(name: str, args: Sequence[str] | None = None) -> Iterator[Node]:
    """rclpy initialised (with ``args``' ``--ros-args``; None: the process's) and a node spun in a
    background thread; all of it shut down on exit."""
    rclpy.init(args=None if args is None else list(args))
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
    :class:`GoalTimeout`: :class:`GoalLost` within :data:`LOST_BOUND` s when the server that
    accepted the goal dies, :class:`GoalInterrupted` within a fraction of a second when the
    node's context is shut down (rclpy's handler of SIGINT and SIGTERM does that), so a signal
    ends the wait. ``on_accepted`` gets the goal handle (e.g. to cancel it). A relative ``name``
    is the action in ``node``'s namespace (``--ros-args -r __ns:=/robot1``).
    """
    name = node.resolve_topic_name(name)  # the full name, in messages too
    client, fresh = _client(node, action_type, name)
    if not client.wait_for_server(timeout_sec=server_timeout):
        _check_context(node, name)
        raise GoalTimeout(f"no action server {name} after {server_timeout:.0f} s")
    if fresh:
        # Seeing the server proves only our side of discovery. A goal sent before the server has
        # matched our response reader is accepted and run, but its answer is lost; the resend
        # is then refused as busy. Discovery has no completion signal, so give it a moment.
        time.sleep(_SETTLE)
    handle = _send(client, goal, feedback, server_timeout)
    if not handle.accepted:
        raise GoalRejected(f"{name} rejected the goal")
    # The server that accepted the goal, by its status publishers (its own goal's status comes on
    # that topic); a killed predecessor still in the graph and a restarted successor are other
    # endpoints, so neither hides the departure of this one.
    status_topic = f"{name}/_action/status"
    servers = _publisher_gids(node, status_topic)
    done = threading.Event()
    if on_accepted is not None:
        on_accepted(handle)
    result_future = handle.get_result_async()
    result_future.add_done_callback(lambda _: done.set())
    end = time.monotonic() + timeout
    while not done.wait(_POLL):
        _check_context(node, name)
        gone = not (servers & _publisher_gids(node, status_topic)) if servers else not client.server_is_ready()
        if gone and not done.wait(_GRACE):
            raise GoalLost(f"{name}: the action server is gone (its process ended); the goal's result is lost")
        if time.monotonic() >= end:
            handle.cancel_goal_async()
            raise GoalTimeout(f"{name} gave no result within {timeout:.0f} s")
    return result_future.result().result


def _publisher_gids(node: Node, topic: str) -> set[bytes]:
    return {bytes(info.endpoint_gid) for info in node.get_publishers_info_by_topic(topic)}


def _check_context(node: Node, name: str) -> None:
    """Raise :class:`GoalInterrupted` once the node's context is shut down (a signal, or the caller)."""
    if not node.context.ok():
        raise GoalInterrupted(f"stopped waiting for {name}: the ROS context was shut down (SIGINT or SIGTERM)")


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
        resend = time.monotonic() + min(_ANSWER_WAIT, max(0.1, end - time.monotonic()))
        while not done.wait(_POLL):
            _check_context(client._node, client._action_name)
            if time.monotonic() >= resend:
                break
        else:
            handle = sent.result()
            if handle is None:
                raise GoalRejected("the goal request failed")
            return handle
        if time.monotonic() >= end:
            raise GoalTimeout(f"{client._action_name} did not answer the goal request")
