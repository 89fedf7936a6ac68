"""Start Foresight nodes as processes and always stop them (used by the demo, benchmarks, tests).

On a ROS install ``ros2 run foresight_ros <node>`` or a launch file does this; the pip
environment has no ``ros2`` CLI, so this finds the same executables through the ament index.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from ament_index_python.packages import get_package_prefix

from .dds import dds_environment
from .system_nodes import STATE_FILES, NodeLaunch, ros_args

__all__ = ["NodeProcess", "NodeSet", "die_with_parent", "executable"]

_SETPRIV = shutil.which("setpriv")


def die_with_parent(args: Sequence[str]) -> list[str]:
    """``args`` run so that the process gets SIGTERM when the thread that started it ends.

    The kernel's parent-death signal follows the starting *thread*: start nodes from the main
    thread (every caller does), not from a worker thread that ends while they should run.

    Nodes run in their own session (a Ctrl-C in the terminal reaches only the launcher, which
    stops them in order), so killing the launcher's process group does not reach them; without
    this a killed demo, benchmark or test run leaves its nodes serving on its ROS domain.
    util-linux's ``setpriv --pdeathsig`` sets the kernel's parent-death signal and then execs
    ``args`` (same pid); a ``preexec_fn`` would do the same but is unsafe in a process with
    threads, as every rclpy process is. A starter killed in the instant before ``setpriv`` sets
    the signal still leaves the process running. Without ``setpriv`` the args run unchanged.
    """
    if _SETPRIV is None:
        return list(args)
    return [_SETPRIV, "--pdeathsig", "TERM", "--", *args]


def executable(name: str, package: str = "foresight_ros") -> Path:
    """The installed executable ``name`` of ``package`` (what ``ros2 run`` would start)."""
    path = Path(get_package_prefix(package)) / "lib" / package / name
    if not path.exists():
        raise FileNotFoundError(f"{package} has no executable {name!r} at {path}; rebuild with scripts/setup")
    return path


class NodeProcess:
    """One node process, its output in ``<log_dir>/<name>.log``; SIGTERM when its starting thread ends.

    ``runner`` goes before ``args`` and must exec them in its own process (``ip netns exec far``:
    the node in that network namespace), so that the signals reach the node itself.
    """

    def __init__(
        self,
        name: str,
        args: Sequence[str],
        log_dir: Path,
        env: dict[str, str] | None = None,
        runner: Sequence[str] = (),
    ) -> None:
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        with open(self.log_path, "wb") as log:
            # Loopback-only DDS whatever the caller's shell set up, unless env says FORESIGHT_DDS=network.
            self.popen = subprocess.Popen(
                die_with_parent([*runner, *args]),
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                env=dds_environment(os.environ if env is None else env),
            )

    @property
    def alive(self) -> bool:
        """Whether the process is still running."""
        return self.popen.poll() is None

    def signal(self, sig: int) -> None:
        """Send ``sig`` to the node's process group (if it still runs)."""
        if self.alive:
            os.killpg(self.popen.pid, sig)

    def wait(self, timeout: float) -> int | None:
        """Wait up to ``timeout`` s; the exit code, or None if it still runs."""
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None


def _prefix(namespace: str) -> str:
    """``robot1.`` for ``/robot1`` (``a.b.`` for ``/a/b``); ``""`` for the root."""
    names = namespace.strip("/")
    return names.replace("/", ".") + "." if names else ""


class NodeSet:
    """Several node processes that are stopped together: SIGINT, then SIGKILL after a deadline.

    ``env`` is their environment (None: this process's), ``runner`` what each is started under
    (see :class:`NodeProcess`; empty: directly).
    """

    def __init__(self, log_dir: Path, env: dict[str, str] | None = None, runner: Sequence[str] = ()) -> None:
        self.log_dir = log_dir
        self.env = env
        self.runner = tuple(runner)
        self.nodes: list[NodeProcess] = []
        log_dir.mkdir(parents=True, exist_ok=True)

    def start(self, executable_name: str, name: str | None = None, ros_args: Sequence[str] = ()) -> NodeProcess:
        """Start a foresight_ros executable; ``ros_args`` go after ``--ros-args``."""
        args = [str(executable(executable_name))]
        if ros_args:
            args += ["--ros-args", *ros_args]
        node = NodeProcess(name or executable_name, args, self.log_dir, self.env, self.runner)
        self.nodes.append(node)
        return node

    def launch(self, node: NodeLaunch) -> NodeProcess:
        """Start one node of :func:`foresight_ros.system_nodes.system_nodes` (what the launch file starts):
        in its namespace, with its remappings, parameter file and log level.

        A node that keeps its state (:data:`~foresight_ros.system_nodes.STATE_FILES`) gets its
        ``state_file`` in the run folder, so a restart (:meth:`start` with :meth:`state_file`) goes
        on in the same world; a launch begins a run, so a file left by an earlier run is removed.
        A node in a namespace is named (process, log file, state file) with it: ``robot1.executive``,
        so one set can hold two robots' systems.
        """
        if node.executable in STATE_FILES and "state_file" not in node.parameters:
            path = self.state_file(node.executable, node.namespace)
            path.unlink(missing_ok=True)
            node = replace(node, parameters={**node.parameters, "state_file": str(path)})
        return self.start(node.executable, name=_prefix(node.namespace) + node.name, ros_args=ros_args(node))

    def state_file(self, executable_name: str, namespace: str = "") -> Path:
        """Where a node of this set (in ``namespace``) keeps its state (see :meth:`launch`)."""
        return (self.log_dir / (_prefix(namespace) + STATE_FILES[executable_name])).resolve()

    def stop(self, sig: int = signal.SIGINT, deadline: float = 5.0) -> dict[str, int | None]:
        """Stop every node; returns each one's exit code (None where SIGKILL was needed)."""
        for node in self.nodes:
            node.signal(sig)
        end = time.monotonic() + deadline
        codes: dict[str, int | None] = {}
        for node in self.nodes:
            codes[node.name] = node.wait(max(0.0, end - time.monotonic()))
            if codes[node.name] is None:
                node.signal(signal.SIGKILL)
                node.wait(5.0)
        return codes

    def dead(self) -> list[NodeProcess]:
        """Nodes that exited on their own."""
        return [node for node in self.nodes if not node.alive]

    @contextmanager
    def running(self) -> Iterator[NodeSet]:
        """Context manager: the nodes are stopped on exit, whatever happens."""
        try:
            yield self
        finally:
            self.stop()
