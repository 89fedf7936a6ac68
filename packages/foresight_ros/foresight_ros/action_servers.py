"""Action servers whose finished goals survive a jump of the ROS clock."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import CallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

__all__ = ["retaining_action_server"]


class _SteadyClockNode:
    """``node`` as an :class:`~rclpy.action.ActionServer` sees it, with a steady clock of its own.

    rcl's action server keeps a finished goal ``result_timeout`` seconds of the clock it is given,
    and rclpy gives it the node's: with ``use_sim_time`` that is ``/clock``, which any participant
    may publish, so a forward jump (a restarted simulator, a replayed bag) erased every result at
    once. On a steady clock the retention is wall seconds; the goals' accept stamps (in the status
    and the goal response) are then steady time too.
    """

    def __init__(self, node: Node) -> None:
        self._node = node
        self._clock = Clock(clock_type=ClockType.STEADY_TIME)  # kept alive as long as the server

    def get_clock(self) -> Clock:
        return self._clock

    def __getattr__(self, name: str) -> Any:
        return getattr(self._node, name)  # handle, add_waitable, get_logger, ...: the node's own


def retaining_action_server(
    node: Node, action: Any, name: str, execute: Callable[[Any], Any], *, group: CallbackGroup, retention: float
) -> ActionServer:
    """An action server on ``node`` accepting every goal and cancel, which keeps a finished goal's
    result ``retention`` seconds of steady time (never erased by a jump of the node's clock)."""
    return ActionServer(
        _SteadyClockNode(node),  # type: ignore[arg-type]  # a Node in everything the server uses
        action,
        name,
        execute,
        goal_callback=lambda _: GoalResponse.ACCEPT,
        cancel_callback=lambda _: CancelResponse.ACCEPT,
        callback_group=group,
        result_timeout=retention,
    )
