"""Running a node process: init, multi-threaded spin, and a clean stop on SIGINT/SIGTERM.

A node that cannot start (a bad scenario file, a parameter of the wrong type or out of its
range, malformed ``--ros-args``, an output file it cannot create) prints one line
``<node>: <reason>`` to stderr and its process exits with :data:`STARTUP_ERROR_EXIT` instead of
a traceback. Every node's ``use_sim_time`` is read-only once it runs (see
:func:`~foresight_ros.parameters.freeze_use_sim_time`).
"""

from __future__ import annotations

import faulthandler
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import Executor, ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

from .parameters import freeze_use_sim_time

__all__ = ["SHUTDOWN_GRACE", "STARTUP_ERRORS", "STARTUP_ERROR_EXIT", "YieldingExecutor", "run_node", "startup_message"]

SHUTDOWN_GRACE = 3.0
"""Seconds the teardown may take after the spin ended (the system tests allow 5 s in all)."""

STARTUP_ERROR_EXIT = 2
"""Exit code of a node that cannot start."""

STARTUP_ERRORS: tuple[type[BaseException], ...] = (
    ValueError,  # ScenarioError, a constructor's own checks of its parameters
    OSError,  # a file the node needs cannot be read or created
    ParameterException,  # rclpy: a parameter of the wrong type, out of range, not set
    NameValidationException,  # rclpy: an invalid node name, namespace or topic
    _rclpy.RCLError,  # rcl: malformed --ros-args
)
"""What a node may raise while it starts that is the user's input, not a bug (those keep their traceback)."""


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

    If init or ``factory`` raise one of :data:`STARTUP_ERRORS`, one line ``<node>: <reason>``
    goes to stderr (``<node>`` is the executable's name) and the result is
    :data:`STARTUP_ERROR_EXIT`.
    """
    argv = list(args) if args is not None else sys.argv
    name = Path(argv[0]).name if argv and not argv[0].startswith("-") else "node"
    try:
        rclpy.init(args=argv)
    except STARTUP_ERRORS as e:
        print(startup_message(name, e), file=sys.stderr)
        return STARTUP_ERROR_EXIT
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # `kill -USR1 <pid>`: where is every thread?
    _exit_after_shutdown(SHUTDOWN_GRACE)
    node: Node | None = None
    try:
        try:
            node = factory()
        except STARTUP_ERRORS as e:
            print(startup_message(name, e), file=sys.stderr)
            return STARTUP_ERROR_EXIT
        freeze_use_sim_time(node)  # the time base is chosen at start, on every node
        # One thread: no pool to hand callbacks to (a one-thread pool pays a hand-off per callback).
        executor: Executor = SingleThreadedExecutor() if threads == 1 else YieldingExecutor(num_threads=threads)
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


def startup_message(name: str, error: BaseException) -> str:
    """``<name>: <reason>`` on one line, control characters escaped, at most 500 characters."""
    reason = " ".join(str(error).split()) or type(error).__name__
    if isinstance(error, OSError) and error.strerror:
        reason = f"{error.strerror}: {error.filename}" if error.filename else error.strerror
    reason = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in reason)
    if len(reason) > 500:
        reason = reason[:499] + "…"
    return f"{name}: {reason}"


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
