"""The clock of the real task tree: robot time when the node follows /clock (``use_sim_time``).

With ``use_sim_time`` on, a node's ROS clock is the last /clock message it received; the robot's
backend (pr2_motion for the stand-in, a simulator or nothing for a real robot) publishes it. The
answer of a motion and the /clock message after it travel on separate channels, so the clock
may not have caught up when the plan moves on: :func:`tree_clock` is never earlier than the
robot-state stamp the backend reported with its last answer. Without sim time it is the system
clock (seconds since the epoch), as before.
"""

from __future__ import annotations

from collections.abc import Callable

from rclpy.clock import ROSClock
from rclpy.node import Node

__all__ = ["tree_clock"]


def tree_clock(node: Node, floor: Callable[[], float] = lambda: 0.0) -> Callable[[], float]:
    """Seconds on ``node``'s ROS clock; with sim time at least ``floor()`` (the last reported robot stamp)."""
    clock = node.get_clock()

    def now() -> float:
        seconds = clock.now().nanoseconds * 1e-9
        if isinstance(clock, ROSClock) and clock.ros_time_is_active:
            return max(seconds, floor())
        return seconds

    return now
