"""Running a node process: init, multi-threaded spin, and a clean stop on SIGINT/SIGTERM."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node

__all__ = ["run_node"]


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None, threads: int = 4) -> int:
    """Create the node from ``factory`` and spin it until Ctrl-C or SIGTERM; returns the exit code.

    rclpy's signal handlers turn SIGINT and SIGTERM into a context shutdown, which ends the spin;
    the node is then destroyed (its ``destroy_node`` releases worlds, files, threads).
    """
    rclpy.init(args=list(args) if args is not None else sys.argv)
    node: Node | None = None
    try:
        node = factory()
        executor = MultiThreadedExecutor(num_threads=threads)
        executor.add_node(node)
        try:
            executor.spin()
        finally:
            executor.shutdown(timeout_sec=2.0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
