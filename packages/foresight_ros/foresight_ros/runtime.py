"""Running a node process: init, multi-threaded spin, and a clean stop on SIGINT/SIGTERM."""

from __future__ import annotations

import faulthandler
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node

__all__ = ["SHUTDOWN_GRACE", "YieldingExecutor", "run_node"]

SHUTDOWN_GRACE = 3.0
"""Seconds the teardown may take after the spin ended (the system tests allow 5 s in all)."""


class YieldingExecutor(MultiThreadedExecutor):
    """rclpy's MultiThreadedExecutor, yielding the CPU after every callback it hands to its pool.

    In rclpy 7.1.6 (the pinned Jazzy wheel) the spinning thread keeps the GIL and re-submits
    callbacks still queued in the pool, so thousands pile up and every service answer waits
    behind them (ros2/rclpy#1452; fixed upstream by the same yield). Measured here: a
    "looking" motion took 175 ms instead of 2 ms.
    """

    def _spin_once_impl(self, *args: Any, **kwargs: Any) -> None:
        super()._spin_once_impl(*args, **kwargs)
        os.sched_yield()


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None, threads: int = 4) -> int:
    """Create the node from ``factory`` and spin it until Ctrl-C or SIGTERM; returns the exit code.

    rclpy's signal handlers turn SIGINT and SIGTERM into a context shutdown, which ends the spin;
    the node is then destroyed (its ``destroy_node`` releases worlds, files, threads). Once the
    spin has ended the process is out within :data:`SHUTDOWN_GRACE` seconds: a watchdog ends it
    if the teardown (DDS, threads still in a callback) hangs. SIGUSR1 prints every thread's stack.
    """
    rclpy.init(args=list(args) if args is not None else sys.argv)
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # `kill -USR1 <pid>`: where is every thread?
    _exit_after_shutdown(SHUTDOWN_GRACE)
    node: Node | None = None
    try:
        node = factory()
        executor = YieldingExecutor(num_threads=threads)
        executor.add_node(node)
        try:
            executor.spin()
        finally:
            executor.shutdown(timeout_sec=2.0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        _exit_after(SHUTDOWN_GRACE)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _exit_after_shutdown(seconds: float) -> None:
    """Once SIGINT/SIGTERM has shut the context down, end the process after ``seconds`` at the latest.

    The spin normally ends at once and :func:`_exit_after` takes over; this covers a spin that
    does not wake up (a node once ignored SIGTERM for 5 s under load in a test run).
    """
    context = rclpy.get_default_context()

    def watch() -> None:
        while context.ok():
            time.sleep(0.1)
        _exit_after(seconds)

    threading.Thread(target=watch, name="shutdown-watch", daemon=True).start()


def _exit_after(seconds: float) -> None:
    """End the process after ``seconds`` unless it has exited by then (a daemon timer)."""

    def force() -> None:
        sys.stderr.write(f"shutdown took more than {seconds:.1f} s; exiting now. Threads still running:\n")
        faulthandler.dump_traceback(sys.stderr, all_threads=True)
        sys.stderr.flush()
        os._exit(0)

    timer = threading.Timer(seconds, force)
    timer.daemon = True
    timer.start()
