"""Benchmark figures (no ROS): scenario-run rows in, every figure of the report and its interval out.

The benchmark CLI (:mod:`foresight_ros.cli.benchmark`) collects one :class:`ScenarioRun` per
scenario run; :func:`benchmark_document` turns them into the JSON document (every figure, its
95 % bootstrap interval (:mod:`foresight_ros.benchmark_stats`) and the raw rows). The Markdown
(:mod:`foresight_ros.benchmark_report`) and the plot (:mod:`foresight_ros.benchmark_plot`) are
rendered from that document only, so a saved JSON file can be rendered again.
"""

from __future__ import annotations

import os
import platform
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path
from typing import Any

from .benchmark_stats import bootstrap_mean, paired_ratio

__all__ = [
    "MODES",
    "MODE_TITLES",
    "WITH",
    "WITHOUT",
    "ObjectRow",
    "ScenarioRun",
    "aggregate",
    "benchmark_document",
    "compare_modes",
    "is_manipulation",
    "layout_table",
    "machine_info",
    "reaggregate",
    "runs_from_document",
]

WITHOUT = "without_projection"
WITH = "with_projection"
MODES = (WITHOUT, WITH)
MODE_TITLES = {WITHOUT: "without projection", WITH: "with projection"}

MANIPULATION_PREFIXES = ("manipulation-", "gripper-")
"""Failure types the paper's Fig. 5 counts as manipulation failures (reaching, grasping, placing)."""


@dataclass(frozen=True)
class ObjectRow:
    """One object of one scenario run (a SetTable ``ObjectResult``); times in seconds."""

    object_type: str
    success: bool
    failures: int
    failure_type: str = ""
    failure_types: tuple[str, ...] = ()
    arm: str = ""
    grasp: str = ""
    projection_successes: int = 0
    projection_runs: int = 0
    projection_time: float = 0.0
    inference_time: float = 0.0
    execution_time: float = 0.0
    """Simulated robot time spent on this object."""
    message: str = ""
    """The executive's message for this object (e.g. why it was not delivered)."""


@dataclass(frozen=True)
class ScenarioRun:
    """One run of the whole scenario in one mode; ``error`` is set when the system itself failed."""

    mode: str
    index: int
    seed: int
    objects: tuple[ObjectRow, ...]
    wall_time: float = 0.0
    """Wall-clock seconds of the scenario run (its resets and its goal)."""
    message: str = ""
    error: str = ""
    plan_wall_time: float = 0.0
    """Wall-clock seconds the executive spent on the goal(s)."""
    retried: tuple[str, ...] = ()
    """System errors of earlier attempts of this run, discarded and repeated on restarted nodes."""
    layout_seed: int = -1
    """Seed of the run's random layout; -1 = the scenario's own layout."""
    reset_wall_time: float = 0.0
    """Wall-clock seconds of the run's resets (the stand-in builds the layout)."""

    @property
    def pair(self) -> tuple[int, int]:
        """(layout seed, seed): the runs of the two modes with the same pair are compared."""
        return (self.layout_seed, self.seed)

    @property
    def delivered(self) -> int:
        """Objects delivered in this run."""
        return sum(1 for o in self.objects if o.success)

    @property
    def failures(self) -> int:
        """Failures in the real task tree over all objects of this run."""
        return sum(o.failures for o in self.objects)

    @property
    def manipulation_failures(self) -> int:
        """Failures of the types the paper's Fig. 5 counts."""
        return sum(1 for o in self.objects for t in o.failure_types if is_manipulation(t))

    @property
    def runtime(self) -> float:
        """Simulated robot seconds of this run."""
        return sum(o.execution_time for o in self.objects)


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def is_manipulation(failure_type: str) -> bool:
    """Whether the paper's Fig. 5 counts ``failure_type`` (reaching, grasping, placing)."""
    return failure_type.startswith(MANIPULATION_PREFIXES)


def _figures(rows: Sequence[ObjectRow], runs: int, slots: int) -> dict[str, Any]:
    """Figures over ``rows``; ``slots`` is how many deliveries were due (runs × objects)."""
    failures = sum(r.failures for r in rows)
    manipulation = sum(1 for r in rows for t in r.failure_types if is_manipulation(t))
    delivered = sum(1 for r in rows if r.success)
    return {
        "failures_per_run": failures / runs,
        "manipulation_failures_per_run": manipulation / runs,
        "success_rate": delivered / slots if slots else 0.0,
        "projection_time_s": _mean([r.projection_time for r in rows]),
        "inference_time_s": _mean([r.inference_time for r in rows]),
        "failures": failures,
        "delivered": delivered,
        "attempted": len(rows),
        "due": slots,
        "projection_successes": sum(r.projection_successes for r in rows),
        "projection_runs": sum(r.projection_runs for r in rows),
        "arms": dict(Counter(r.arm or "none" for r in rows)),
        "grasps": dict(Counter(r.grasp or "none" for r in rows)),
        "failure_types": dict(Counter(t for r in rows for t in r.failure_types)),
    }


def _of_type(run: ScenarioRun, kind: str) -> float:
    return sum(1 for o in run.objects for t in o.failure_types if t == kind)


def _object_failures(run: ScenarioRun, object_type: str) -> float:
    return sum(o.failures for o in run.objects if o.object_type == object_type)


def _object_success(run: ScenarioRun, object_type: str, due: int) -> float:
    return sum(o.success for o in run.objects if o.object_type == object_type) / max(due, 1)


def _intervals(runs: Sequence[ScenarioRun], per_run: Mapping[str, Callable[[ScenarioRun], float]]) -> dict[str, Any]:
    """A bootstrap interval (resampling the scenario runs) of each per-run value."""
    return {name: bootstrap_mean([value(r) for r in runs]).to_json() for name, value in per_run.items()}


def aggregate(runs: Sequence[ScenarioRun], object_order: Sequence[str]) -> dict[str, Any]:
    """The figures of one mode: ``runs``, ``total`` and ``objects`` (type → same keys as ``total``).

    Every run is due to deliver every object of ``object_order`` (a type may repeat); an object a
    run did not get to (a system error) counts as not delivered. ``runtime_s`` is simulated robot
    time: per scenario run in ``total``, the mean per attempt in ``objects``; projection and
    inference times are means per object attempt. ``intervals`` hold the 95 % bootstrap interval
    of the per-run figures (in ``total``, in each object, and per failure type in ``total``).
    """
    if not runs:
        raise ValueError("no scenario runs to aggregate")
    n = len(runs)
    due = Counter(object_order)
    order = list(dict.fromkeys(object_order))
    order += sorted({o.object_type for r in runs for o in r.objects} - set(order))
    rows = [o for r in runs for o in r.objects]
    total = _figures(rows, n, n * len(object_order))
    runtimes = [r.runtime for r in runs]
    slots = len(object_order) or 1
    total |= {
        "runtime_s": _mean(runtimes),
        "runtime_min_s": min(runtimes),
        "runtime_max_s": max(runtimes),
        "failures_per_object": total["failures_per_run"] / len(object_order) if object_order else 0.0,
        "projection_time_per_run_s": sum(r.projection_time for r in rows) / n,
        "inference_time_per_run_s": sum(r.inference_time for r in rows) / n,
        "intervals": _intervals(
            runs,
            {
                "failures_per_run": lambda r: r.failures,
                "manipulation_failures_per_run": lambda r: r.manipulation_failures,
                "success_rate": lambda r: r.delivered / slots,
                "runtime_s": lambda r: r.runtime,
            },
        ),
        "failure_type_intervals": _intervals(
            runs, {kind: partial(_of_type, kind=kind) for kind in sorted(total["failure_types"])}
        ),
    }
    objects: dict[str, Any] = {}
    for object_type in order:
        mine = [o for o in rows if o.object_type == object_type]
        times = [o.execution_time for o in mine]
        objects[object_type] = _figures(mine, n, n * due[object_type]) | {
            "runtime_s": _mean(times),
            "runtime_min_s": min(times, default=0.0),
            "runtime_max_s": max(times, default=0.0),
            "intervals": _intervals(
                runs,
                {
                    "failures_per_run": partial(_object_failures, object_type=object_type),
                    "success_rate": partial(_object_success, object_type=object_type, due=due[object_type]),
                },
            ),
        }
    return {
        "runs": n,
        "seeds": [r.seed for r in runs],
        "layout_seeds": [r.layout_seed for r in runs],
        "errors": [
            {"run": r.index + 1, "seed": r.seed, "layout_seed": r.layout_seed, "error": r.error}
            for r in runs
            if r.error
        ],
        "repeated": [
            {"run": r.index + 1, "seed": r.seed, "layout_seed": r.layout_seed, "errors": list(r.retried)}
            for r in runs
            if r.retried
        ],
        "wall_time_s": sum(r.wall_time for r in runs),
        "plan_wall_time_s": sum(r.plan_wall_time for r in runs),
        "reset_wall_time_s": sum(r.reset_wall_time for r in runs),
        "total": total,
        "objects": objects,
    }


def _pairs(runs: Sequence[ScenarioRun]) -> tuple[list[tuple[ScenarioRun, ScenarioRun]], int]:
    """The (without, with) runs of the same (layout, seed) pair, and how many runs had no partner."""
    by_pair: dict[tuple[int, int], dict[str, list[ScenarioRun]]] = defaultdict(lambda: {WITHOUT: [], WITH: []})
    for run in runs:
        if run.mode in MODES:
            by_pair[run.pair][run.mode].append(run)
    pairs = [p for modes in by_pair.values() for p in zip(modes[WITHOUT], modes[WITH], strict=False)]
    return pairs, sum(1 for r in runs if r.mode in MODES) - 2 * len(pairs)


def compare_modes(runs: Sequence[ScenarioRun]) -> dict[str, Any]:
    """The without/with ratios of failures per run and manipulation failures per run, each with a
    paired bootstrap interval over the (layout, seed) pairs both modes ran (None: no such failure
    in either mode)."""
    pairs, unpaired = _pairs(runs)
    if not pairs:
        raise ValueError("no (layout, seed) pair was run in both modes")

    def ratio(count: Callable[[ScenarioRun], int]) -> dict[str, Any] | None:
        top, bottom = [count(a) for a, _ in pairs], [count(b) for _, b in pairs]
        return paired_ratio(top, bottom).to_json() if sum(top) or sum(bottom) else None

    return {
        "pairs": len(pairs),
        "unpaired_runs": unpaired,
        "failure_ratio": ratio(lambda r: r.failures),
        "manipulation_failure_ratio": ratio(lambda r: r.manipulation_failures),
    }


def layout_table(runs: Sequence[ScenarioRun], object_order: Sequence[str]) -> list[dict[str, Any]]:
    """Per layout (in order of first use): runs, failures per run and success rate of each mode."""
    due = len(object_order) or 1
    by_layout: dict[int, list[ScenarioRun]] = defaultdict(list)
    for run in runs:
        by_layout[run.layout_seed].append(run)
    table = []
    for layout_seed, mine in by_layout.items():
        entry: dict[str, Any] = {"layout_seed": layout_seed}
        for mode in MODES:
            these = [r for r in mine if r.mode == mode]
            if these:
                entry[mode] = {
                    "runs": len(these),
                    "failures_per_run": _mean([r.failures for r in these]),
                    "success_rate": _mean([r.delivered / due for r in these]),
                }
        table.append(entry)
    return table


def benchmark_document(
    runs: Iterable[ScenarioRun], object_order: Sequence[str], wall_time: float, **info: Any
) -> dict[str, Any]:
    """The JSON document: one :func:`aggregate` per mode that has runs, ``comparison`` (when both
    modes ran a common pair), ``layouts``, ``wall_time_s``, ``info`` (command, machine, protocol,
    ...) and ``raw`` (every scenario run with its object rows)."""
    runs = list(runs)
    doc: dict[str, Any] = {}
    for mode in MODES:
        mine = [r for r in runs if r.mode == mode]
        if mine:
            doc[mode] = aggregate(mine, object_order)
    if _pairs(runs)[0]:
        doc["comparison"] = compare_modes(runs)
    doc["layouts"] = layout_table(runs, object_order)
    doc["wall_time_s"] = wall_time
    doc["object_order"] = list(object_order)
    doc.update(info)
    doc["raw"] = [asdict(r) for r in runs]
    return doc


_COMPUTED = (*MODES, "comparison", "layouts", "wall_time_s", "object_order", "raw")


def reaggregate(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The document computed again from its raw rows (e.g. after a figure was added); the rest is kept."""
    info = {k: v for k, v in doc.items() if k not in _COMPUTED}
    return benchmark_document(runs_from_document(doc), doc.get("object_order", []), doc.get("wall_time_s", 0.0), **info)


def runs_from_document(doc: Mapping[str, Any]) -> list[ScenarioRun]:
    """The :class:`ScenarioRun` rows stored in a document's ``raw``."""
    runs = []
    for raw in doc.get("raw", []):
        objects = tuple(
            ObjectRow(**{**o, "failure_types": tuple(o.get("failure_types", ()))}) for o in raw.get("objects", [])
        )
        runs.append(ScenarioRun(**{**raw, "objects": objects, "retried": tuple(raw.get("retried", ()))}))
    return runs


def machine_info(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, Any]:
    """CPU count, CPU model (from ``/proc/cpuinfo``), Python version and platform of this machine."""
    model = platform.processor() or "unknown"
    try:
        for line in cpuinfo.read_text().splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu_count": os.cpu_count(),
        "cpu_model": model,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
