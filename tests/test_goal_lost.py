"""A client waiting for a goal learns that the executive died, and a signal ends its wait.

Both through the ``transport`` CLI, as a user runs it (``foresight_ros.cli.action_client.send_goal``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from conftest import Processes
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import LOST_BOUND
from foresight_ros.launcher import executable
from rclpy.action import ActionServer
from rclpy.callback_groups import ReentrantCallbackGroup
from spun import SpunContext
from system import running_system, wait_until

pytestmark = pytest.mark.system


def _transport(processes: Processes, name: str) -> subprocess.Popen[bytes]:
    return processes.start(name, [str(executable("transport")), "milk", "--to", "table", "--timeout", "300"])


def _running(log: Path, cli: subprocess.Popen[bytes]) -> bool:
    """The CLI printed feedback: its goal was accepted and runs."""
    assert cli.poll() is None, f"the CLI ended early ({cli.returncode}): {log.read_text()[-2000:]}"
    return log.exists() and "[" in log.read_text()


def _exit_within(cli: subprocess.Popen[bytes], seconds: float) -> int | None:
    try:
        return cli.wait(seconds)
    except subprocess.TimeoutExpired:
        return None


def test_a_goal_whose_executive_is_killed_is_reported_lost_within_the_bound(
    tmp_path: Path, processes: Processes
) -> None:
    # At the robot's pace the goal runs for minutes: it is surely in the middle when the executive dies.
    with running_system(tmp_path, workers=1, projection_runs=0, real_time_factor=1.0) as (nodes, _client):
        cli = _transport(processes, "transport_cli")
        log = tmp_path / "transport_cli.log"
        assert wait_until(lambda: _running(log, cli), 120.0), f"no feedback: {log.read_text()[-2000:]}"
        executive = next(n for n in nodes.nodes if n.name == "executive")
        executive.signal(signal.SIGKILL)
        killed = time.monotonic()
        assert executive.wait(10.0) is not None
        code = _exit_within(cli, LOST_BOUND + 10.0)
        took = time.monotonic() - killed
        print(f"the CLI ended {took:.1f} s after the executive was killed")
        assert code is not None, f"the CLI still waits {took:.0f} s after the executive died"
        last = log.read_text().strip().splitlines()[-1]
        assert code == 2, f"exit {code}: {last}"
        assert took < LOST_BOUND, f"reported after {took:.1f} s, bound {LOST_BOUND} s: {last}"
        assert "/executive/transport" in last and "gone" in last, last


def test_a_signal_ends_a_client_waiting_for_its_goal(tmp_path: Path, processes: Processes) -> None:
    # A stand-in executive whose goals run until the test ends: only the client's wait is tested.
    release = threading.Event()
    started: list[float] = []
    ended: list[float] = []

    def execute(handle: Any) -> Transport.Result:
        started.append(time.monotonic())
        release.wait(120.0)
        handle.abort()
        ended.append(time.monotonic())
        return Transport.Result()

    with SpunContext("slow_executive", threads=4) as server:
        action = ActionServer(
            server.node, Transport, "/executive/transport", execute, callback_group=ReentrantCallbackGroup()
        )
        try:
            for sig in (signal.SIGTERM, signal.SIGINT):
                name = f"transport_{sig.name}"
                cli = _transport(processes, name)
                log = tmp_path / f"{name}.log"
                goals = len(started)
                assert wait_until(lambda c=cli, lg=log, n=goals: _alive(lg, c) and len(started) > n, 60.0), name
                time.sleep(0.5)  # in send_goal's wait for the result
                os.killpg(cli.pid, sig)
                asked = time.monotonic()
                code = _exit_within(cli, 10.0)
                took = time.monotonic() - asked
                assert code is not None, f"{sig.name} did not end the waiting CLI: {log.read_text()[-1000:]}"
                assert code == 130 and took < 3.0, f"{sig.name}: exit {code} after {took:.1f} s"
        finally:
            release.set()
            wait_until(lambda: len(ended) == len(started), 10.0)
            action.destroy()


def _alive(log: Path, cli: subprocess.Popen[bytes]) -> bool:
    assert cli.poll() is None, f"the CLI ended early ({cli.returncode}): {log.read_text()[-2000:]}"
    return True
