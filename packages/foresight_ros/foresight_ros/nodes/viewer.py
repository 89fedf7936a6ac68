"""``ros2 run foresight_ros viewer``: a live Foxglove view of the robot, its belief and its projections.

Serves the scene topics, the robot description, the joint states, the base pose, the transforms
(``/tf``, ``/tf_static``), ``/clock`` (the server's ``time``: Foxglove's timeline in robot time)
and the task trees (events and the latched snapshot) over a Foxglove WebSocket
(:mod:`foresight_ros.live_view`):
in the Foxglove app, "Open connection" → "Foxglove WebSocket" → ``ws://127.0.0.1:<port>``, then
import the layout ``docs/foxglove/foresight.json``. Loopback only unless ``host`` says otherwise
(the server has no authentication). Parameters: ``host``, ``port`` (0 = any free port),
``topics`` (names or fnmatch patterns), ``discovery_period``.
"""

from __future__ import annotations

import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from ..live_view import VIEWED_TOPICS, LiveView
from ..parameters import declare
from ..runtime import run_node
from ..system_nodes import DEFAULT_VIEWER_PORT

__all__ = ["ViewerNode", "main"]


class ViewerNode(Node):
    """Discovers the viewed topics every ``discovery_period`` s and serves them on a Foxglove WebSocket."""

    def __init__(self) -> None:
        super().__init__("viewer")
        host = declare(self, "host", "127.0.0.1", "Address the WebSocket server binds (loopback by default)")
        port = declare(self, "port", DEFAULT_VIEWER_PORT, "WebSocket port; 0 = any free port", int_range=(0, 65535))
        topics = declare(self, "topics", list(VIEWED_TOPICS), "Topics to serve: names or fnmatch patterns")
        period = declare(
            self, "discovery_period", 1.0, "Seconds between looks for new topics", float_range=(0.05, 60.0)
        )
        try:
            self._view = LiveView(self, topics, host=host, port=port)
        except RuntimeError as e:  # the SDK's error for a port in use or an address it cannot bind
            raise OSError(f"cannot serve ws://{host}:{port}: {e}") from e
        clock = "robot time from /clock" if self._view.robot_time else "wall time"
        self.get_logger().info(f"viewer: serving on ws://{host}:{self._view.port} (Foxglove: Open connection; {clock})")
        self._discover()
        # Steady: with use_sim_time the node clock stands still while the robot does.
        self.create_timer(period, self._discover, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def view(self) -> LiveView:
        """The WebSocket bridge."""
        return self._view

    def _discover(self) -> None:
        for topic in self._view.discover():
            served = self._view.topics[topic]
            latched = ", latched" if served.latched else ""
            self.get_logger().info(f"viewer: serving {topic} ({served.type_name}{latched})")

    def destroy_node(self) -> None:
        """Stop the WebSocket server."""
        self._view.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(ViewerNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
