"""The projection bench's figures: per-configuration samples in, the printed tables and the JSON document out.

No ROS and no projection here: :class:`Sample` collects what one configuration measured,
:func:`configuration_figures` turns it into the figures the bench prints, and
:func:`bench_document` puts every configuration's figures, the settings and the machine into
one JSON document (``projection_bench.py --json FILE``)::

    {
      "settings": {"runs": 8, "rounds": 2, "samples": 1, "rule": "best-run", "workers": [1, 2], ...},
      "machine": {"cpus": 2, "load_average_start": [1.5, 1.2, 0.5], "load_average_end": [...]},
      "configurations": [
        {
          "name": "ROS, 2 workers", "kind": "ros", "workers": 2, "scenes": true,
          "runs": 80, "wall_median_s": 0.091, "wall_p90_s": 0.12, "worker_median_s": 0.076,
          "messaging_median_s": 0.010, "runs_per_s": 20.1, "vs_1_worker": 1.17,
          "per_object": {"objects": 10, "median_s": 0.4, "p90_s": 0.6, "runs_per_object": 8.0},
          "cpu": {"elapsed_s": 4.1, "busy_cores": 1.8, "machine_busy_cores": 1.95,
                  "processes": {"executive": {"cpu_s": 1.2, "per_run_ms": 15.0}, ...}}
        }, ...
      ],
      "paired": {...}   # only with --scenes both: key frames off and on, same jobs
    }

A one-worker configuration also has ``schedule_bound_vs_1_worker`` (``{"2": 1.8, "3": ..., "4": ...}``):
the most W workers could gain over one on its runs' durations, each object's runs handed out in
order to the first free worker (a worker idles at each object's end), nothing else on the cores.
``kind`` is ``in-process`` (one worker in the bench's process, no messaging), ``processes`` (W
workers in W processes of this machine, jobs sent by pipe: workers without ROS) or ``ros``.
``vs_1_worker`` is the throughput over that of the first configuration of the same kind with one
worker (null when there is none). ``cpu`` is there for configurations whose processes were
sampled: CPU seconds of each process while the goals ran (``/proc/<pid>/stat``), per projected
run, the cores they kept busy together, and the cores the whole machine was busy (other load
included). Times are seconds unless the name says otherwise.
"""

from __future__ import annotations

import json
import math
import os
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "SCHEDULED_WORKERS",
    "Configuration",
    "CpuUse",
    "Sample",
    "bench_document",
    "configuration_figures",
    "load_average",
    "makespan",
    "p90",
    "schedule_bound",
    "tables",
    "write_json",
]


SCHEDULED_WORKERS = (2, 3, 4)
"""Worker counts whose :func:`schedule_bound` a one-worker configuration reports."""


@dataclass
class CpuUse:
    """CPU seconds of named processes over an interval, and the whole machine's busy time in it."""

    elapsed: float = 0.0
    """Wall seconds of the interval."""
    processes: dict[str, float] = field(default_factory=dict)
    """Process name → CPU seconds (user + system) in the interval."""
    machine: float = 0.0
    """CPU seconds the machine's cores were busy in the interval (every process on it)."""

    def merged(self, other: CpuUse) -> CpuUse:
        """Both intervals together (CPU of the same process name summed)."""
        processes = dict(self.processes)
        for name, seconds in other.processes.items():
            processes[name] = processes.get(name, 0.0) + seconds
        return CpuUse(self.elapsed + other.elapsed, processes, self.machine + other.machine)


@dataclass
class Sample:
    """Per-run figures of one configuration."""

    wall: list[float] = field(default_factory=list)
    """Each projected run's wall time as the projecting side saw it, seconds."""
    worker: list[float] = field(default_factory=list)
    """Each run's time inside the worker, seconds."""
    projection_time: float = 0.0
    """Projection wall time summed over the transported objects."""
    runs: int = 0
    per_object: list[float] = field(default_factory=list)
    """Projection wall time of each transported object (every run of its projection), seconds."""
    ghosts: list[float] = field(default_factory=list)
    """In-process with key frames: seconds to build and serialize each run's ghost MarkerArray."""
    cpu: CpuUse | None = None
    """CPU of the configuration's processes while its goals ran (None: not sampled)."""
    object_runs: list[list[float]] = field(default_factory=list)
    """Each transported object's runs' wall times, in the order the runs were handed out."""

    def merged(self, other: Sample) -> Sample:
        """Both samples' runs together."""
        cpu = self.cpu if other.cpu is None else other.cpu if self.cpu is None else self.cpu.merged(other.cpu)
        return Sample(
            self.wall + other.wall,
            self.worker + other.worker,
            self.projection_time + other.projection_time,
            self.runs + other.runs,
            self.per_object + other.per_object,
            self.ghosts + other.ghosts,
            cpu,
            self.object_runs + other.object_runs,
        )


def makespan(runs: Sequence[float], workers: int) -> float:
    """Seconds until ``workers`` workers finish ``runs`` handed out in order, each to the first free worker."""
    free = [0.0] * max(1, workers)
    for duration in runs:
        first = min(range(len(free)), key=free.__getitem__)
        free[first] += duration
    return max(free)


def schedule_bound(object_runs: Sequence[Sequence[float]], workers: int) -> float | None:
    """The most ``workers`` workers could gain over one on these objects' runs (None without runs).

    Each object's runs go out in order to the first free worker and the object waits for its
    last run, so a worker idles at every object's end; nothing else competes for the cores.
    """
    one = sum(sum(runs) for runs in object_runs)
    many = sum(makespan(runs, workers) for runs in object_runs if runs)
    return one / many if many else None


def p90(values: Sequence[float]) -> float:
    """The 90th percentile (the value itself for one)."""
    return statistics.quantiles(values, n=10)[-1] if len(values) > 1 else values[0]


def _cpu_figures(cpu: CpuUse, runs: int) -> dict[str, Any]:
    elapsed = cpu.elapsed or float("nan")
    return {
        "elapsed_s": cpu.elapsed,
        "busy_cores": sum(cpu.processes.values()) / elapsed,
        "machine_busy_cores": cpu.machine / elapsed,
        "processes": {
            name: {"cpu_s": seconds, "per_run_ms": 1000.0 * seconds / runs if runs else None}
            for name, seconds in sorted(cpu.processes.items(), key=lambda item: -item[1])
        },
    }


def configuration_figures(
    name: str, sample: Sample, *, kind: str, workers: int, scenes: bool | None, base: float | None
) -> dict[str, Any]:
    """One configuration's figures; ``base`` is the throughput (runs/s) its ``vs_1_worker`` divides by."""
    throughput = sample.runs / sample.projection_time if sample.projection_time else 0.0
    figures: dict[str, Any] = {
        "name": name,
        "kind": kind,
        "workers": workers,
        "scenes": scenes,
        "runs": sample.runs,
        "wall_median_s": statistics.median(sample.wall),
        "wall_p90_s": p90(sample.wall),
        "worker_median_s": statistics.median(sample.worker),
        "messaging_median_s": statistics.median(w - k for w, k in zip(sample.wall, sample.worker, strict=True)),
        "runs_per_s": throughput,
        "vs_1_worker": throughput / base if base else None,
        "per_object": {
            "objects": len(sample.per_object),
            "median_s": statistics.median(sample.per_object),
            "p90_s": p90(sample.per_object),
            "runs_per_object": sample.runs / len(sample.per_object),
        },
    }
    if sample.object_runs and workers == 1:
        bounds = {str(w): schedule_bound(sample.object_runs, w) for w in SCHEDULED_WORKERS}
        figures["schedule_bound_vs_1_worker"] = bounds
    if sample.ghosts:
        figures["ghosts_median_s"] = statistics.median(sample.ghosts)
    if sample.cpu is not None:
        figures["cpu"] = _cpu_figures(sample.cpu, sample.runs)
    return figures


@dataclass(frozen=True)
class Configuration:
    """How a sample was measured (its key in the bench's results)."""

    kind: str
    workers: int
    scenes: bool | None


def bench_document(
    results: Mapping[str, tuple[Configuration, Sample]],
    *,
    settings: Mapping[str, Any],
    cpus: int | None,
    load_start: Sequence[float],
    load_end: Sequence[float],
    paired: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON document of a bench (shape: the module's docstring); configurations in measuring order."""
    bases: dict[tuple[str, bool | None], float] = {}
    for config, sample in results.values():
        if config.workers == 1 and sample.projection_time:
            bases.setdefault((config.kind, config.scenes), sample.runs / sample.projection_time)
    configurations = [
        configuration_figures(
            name,
            sample,
            kind=config.kind,
            workers=config.workers,
            scenes=config.scenes,
            base=bases.get((config.kind, config.scenes)),
        )
        for name, (config, sample) in results.items()
    ]
    document: dict[str, Any] = {
        "settings": dict(settings),
        "machine": {"cpus": cpus, "load_average_start": list(load_start), "load_average_end": list(load_end)},
        "configurations": configurations,
    }
    if paired is not None:
        document["paired"] = dict(paired)
    return document


def load_average() -> list[float]:
    """The machine's 1, 5 and 15 minute load averages."""
    return list(os.getloadavg())


def write_json(path: Path, document: Mapping[str, Any]) -> None:
    """Write ``document`` as indented JSON (NaN as null)."""
    path.write_text(json.dumps(_finite(document), indent=1) + "\n")


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _num(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def tables(document: Mapping[str, Any]) -> str:
    """The bench's Markdown tables, from its document: runs, per object, scenes off / on, CPU."""
    configs = document["configurations"]
    lines = [
        "| configuration | runs | wall median (s) | wall p90 (s) | worker median (s) | messaging median (s) "
        "| runs/s | vs 1 worker |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in configs:
        ratio = "-" if c["vs_1_worker"] is None or c["kind"] == "in-process" else f"{c['vs_1_worker']:.2f}x"
        lines.append(
            f"| {c['name']} | {c['runs']} | {c['wall_median_s']:.3f} | {c['wall_p90_s']:.3f} "
            f"| {c['worker_median_s']:.3f} | {c['messaging_median_s']:.3f} | {c['runs_per_s']:.1f} | {ratio} |"
        )
    lines += [
        "",
        "| configuration | objects | projection time per object, median (s) | p90 (s) | runs per object |",
        "|---|---|---|---|---|",
    ]
    for c in configs:
        o = c["per_object"]
        lines.append(
            f"| {c['name']} | {o['objects']} | {o['median_s']:.3f} | {o['p90_s']:.3f} | {o['runs_per_object']:.1f} |"
        )
    lines += _bound_lines(configs)
    lines += _scenes_lines(configs)
    lines += _cpu_lines(configs)
    return "\n".join(lines)


def _bound_lines(configs: Sequence[Mapping[str, Any]]) -> list[str]:
    """The most W workers could gain on each one-worker configuration's runs (their order and durations)."""
    bounded = [c for c in configs if "schedule_bound_vs_1_worker" in c]
    if not bounded:
        return []
    header = " | ".join(f"{w} workers" for w in SCHEDULED_WORKERS)
    lines = [
        "",
        "At most W workers over one on these runs (each object's runs handed out in order, the object waits "
        "for its last run; no other load):",
        "",
        f"| configuration | {header} |",
        "|---|" + "---|" * len(SCHEDULED_WORKERS),
    ]
    for c in bounded:
        cells = [_num(c["schedule_bound_vs_1_worker"][str(w)], 2) for w in SCHEDULED_WORKERS]
        lines.append(f"| {c['name']} | " + " | ".join(f"{x}x" for x in cells) + " |")
    return lines


def _scenes_lines(configs: Sequence[Mapping[str, Any]]) -> list[str]:
    """Scenes off and on side by side (configurations measured both ways)."""
    by_key = {(c["kind"], c["workers"], c["scenes"]): c for c in configs}
    pairs = [
        (c, by_key[(c["kind"], c["workers"], True)])
        for c in configs
        if c["scenes"] is False and (c["kind"], c["workers"], True) in by_key
    ]
    if not pairs:
        return []
    lines = [
        "",
        "| configuration | runs off / on | wall median off (s) | on (s) | on / off "
        "| per-object median off (s) | on (s) | on / off |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for off, on in pairs:
        name = off["name"].rsplit(", scenes", 1)[0]
        w_off, w_on = off["wall_median_s"], on["wall_median_s"]
        o_off, o_on = off["per_object"]["median_s"], on["per_object"]["median_s"]
        lines.append(
            f"| {name} | {off['runs']} / {on['runs']} | {w_off:.4f} | {w_on:.4f} | {w_on / w_off:.3f} "
            f"| {o_off:.4f} | {o_on:.4f} | {o_on / o_off:.3f} |"
        )
    ghosts = next((c for c in configs if c["kind"] == "in-process" and "ghosts_median_s" in c), None)
    if ghosts is not None:
        lines.append(
            f"\nghosts of one run (built and serialized after the projection, not in it): "
            f"median {ghosts['ghosts_median_s'] * 1000:.1f} ms"
        )
    return lines


def _cpu_lines(configs: Sequence[Mapping[str, Any]]) -> list[str]:
    """CPU per projected run of each process while the executive projected (configurations sampled)."""
    sampled = [c for c in configs if "cpu" in c]
    if not sampled:
        return []
    names = sorted({p for c in sampled for p in c["cpu"]["processes"]})
    lines = [
        "",
        "CPU per projected run while projecting (ms; busy: cores these processes kept busy, machine: all processes)",
        "",
        "| configuration | busy | machine | " + " | ".join(names) + " |",
        "|---|---|---|" + "---|" * len(names),
    ]
    for c in sampled:
        cpu = c["cpu"]
        cells = [_num(cpu["processes"].get(n, {}).get("per_run_ms"), 1) for n in names]
        lines.append(
            f"| {c['name']} | {cpu['busy_cores']:.2f} | {cpu['machine_busy_cores']:.2f} | " + " | ".join(cells) + " |"
        )
    return lines
