"""Shared fixtures for system tests: a private ROS domain and processes that are always stopped."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from foresight_ros.dds import dds_environment
from foresight_ros.launcher import die_with_parent
from spun import TEST_DOMAIN

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session", autouse=True)
def private_ros_domain() -> Iterator[str]:
    """Keep DDS on loopback and on a domain of this test run only."""
    domain = str(TEST_DOMAIN)
    os.environ["ROS_DOMAIN_ID"] = domain
    dds = dds_environment(os.environ)
    os.environ.clear()
    os.environ.update(dds)
    yield domain


class Processes:
    """Processes started by a test; each gets SIGINT, then SIGKILL after a deadline."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.procs: list[subprocess.Popen[bytes]] = []

    def start(self, name: str, args: list[str]) -> subprocess.Popen[bytes]:
        """Start ``args`` in its own process group, output to ``<log_dir>/<name>.log``; it dies with pytest."""
        log = open(self.log_dir / f"{name}.log", "wb")  # noqa: SIM115 - closed with the process
        proc = subprocess.Popen(
            die_with_parent(args), stdout=log, stderr=subprocess.STDOUT, start_new_session=True, cwd=ROOT
        )
        log.close()
        self.procs.append(proc)
        return proc

    def python(self, name: str, *args: str) -> subprocess.Popen[bytes]:
        """Start ``python *args`` with this interpreter."""
        return self.start(name, [sys.executable, *args])

    def stop(self, proc: subprocess.Popen[bytes], sig: int = signal.SIGINT, deadline: float = 5.0) -> int:
        """Signal ``proc``'s group and wait up to ``deadline`` s, then kill it; returns the exit code."""
        if proc.poll() is None:
            os.killpg(proc.pid, sig)
            try:
                proc.wait(deadline)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(5.0)
        return proc.returncode

    def stop_all(self) -> None:
        for proc in self.procs:
            self.stop(proc)


@pytest.fixture
def processes(tmp_path: Path) -> Iterator[Processes]:
    """Start processes in a test; all of them are stopped when it ends, whatever happens."""
    procs = Processes(tmp_path)
    try:
        yield procs
    finally:
        procs.stop_all()
