"""CPU time of processes from ``/proc``: what each node of a configuration spends while its goals run.

:class:`CpuMeter` reads ``/proc/<pid>/stat`` (user + system time, the process's threads
included) of named processes and ``/proc/stat`` (every core's busy time) at the start and the
end of an interval; the difference is a :class:`~projection_bench_figures.CpuUse`. Linux only;
elsewhere every figure is 0.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from pathlib import Path

from projection_bench_figures import CpuUse

__all__ = ["CpuMeter", "machine_busy", "process_cpu"]

_TICK = float(os.sysconf("SC_CLK_TCK")) if hasattr(os, "sysconf") else 100.0


def process_cpu(pid: int, proc: Path = Path("/proc")) -> float:
    """CPU seconds (user + system) the process ``pid`` has used so far; 0 when it is gone or unknown."""
    try:
        text = (proc / str(pid) / "stat").read_text()
    except OSError:
        return 0.0
    fields = text.rsplit(")", 1)[1].split()  # after the command name, which may hold spaces
    return (int(fields[11]) + int(fields[12])) / _TICK  # utime, stime (fields 14 and 15 of stat)


def machine_busy(proc: Path = Path("/proc")) -> float:
    """CPU seconds every core of the machine has been busy so far (all but idle and iowait)."""
    try:
        first = (proc / "stat").read_text().splitlines()[0].split()
    except (OSError, IndexError):
        return 0.0
    values = [int(v) for v in first[1:]]
    idle = values[3] + (values[4] if len(values) > 4 else 0)
    return (sum(values[:8]) - idle) / _TICK  # user nice system idle iowait irq softirq steal


class CpuMeter:
    """The CPU of named processes (name → pid) from :meth:`start` to :meth:`stop`."""

    def __init__(self, pids: Mapping[str, int]) -> None:
        self._pids = dict(pids)
        self._started = 0.0
        self._start: dict[str, float] = {}
        self._machine = 0.0

    def start(self) -> None:
        """Begin the interval."""
        self._start = {name: process_cpu(pid) for name, pid in self._pids.items()}
        self._machine = machine_busy()
        self._started = time.monotonic()

    def stop(self) -> CpuUse:
        """End the interval: each process's CPU seconds in it."""
        elapsed = time.monotonic() - self._started
        used = {name: max(0.0, process_cpu(pid) - self._start[name]) for name, pid in self._pids.items()}
        return CpuUse(elapsed, used, max(0.0, machine_busy() - self._machine))
