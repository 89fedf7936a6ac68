"""Benchmark figures (no ROS): scenario-run rows in, every figure of the report and its interval out.

The benchmark CLI (:mod:`foresight_ros.cli.benchmark`) collects one :class:`ScenarioRun` per
scenario run; :func:`aggregate` gives one mode's :class:`ModeFigures` (every figure with its 95 %
bootstrap interval, :mod:`foresight_ros.benchmark_stats`), :mod:`foresight_ros.benchmark_comparison` compares the modes.
:class:`~foresight_ros.benchmark_document.BenchmarkDocument` holds them with the raw rows; the
Markdown and the plot are rendered from it. Each type's ``to_json`` is its part of the JSON file.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any

from .benchmark_stats import Interval, bootstrap_mean
from .results import ObjectRow

__all__ = [
    "MODES",
    "MODE_TITLES",
    "WITH",
    "WITHOUT",
    "Figures",
    "ModeFigures",
    "RunNote",
    "ScenarioRun",
    "TotalFigures",
    "aggregate",
    "is_manipulation",
    "mean",
]

WITHOUT = "without_projection"
WITH = "with_projection"
MODES = (WITHOUT, WITH)
MODE_TITLES = {WITHOUT: "without projection", WITH: "with projection"}

MANIPULATION_PREFIXES = ("manipulation-", "gripper-")
"""Failure types the paper's Fig. 5 counts as manipulation failures (reaching, grasping, placing)."""


def is_manipulation(failure_type: str) -> bool:
    """Whether the paper's Fig. 5 counts ``failure_type`` (reaching, grasping, placing)."""
    return failure_type.startswith(MANIPULATION_PREFIXES)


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

    def to_json(self) -> dict[str, Any]:
        """The run as a document's ``raw`` entry."""
        return {
            "mode": self.mode,
            "index": self.index,
            "seed": self.seed,
            "objects": [o.to_json() for o in self.objects],
            "wall_time": self.wall_time,
            "message": self.message,
            "error": self.error,
            "plan_wall_time": self.plan_wall_time,
            "retried": list(self.retried),
            "layout_seed": self.layout_seed,
            "reset_wall_time": self.reset_wall_time,
        }

    @classmethod
    def from_json(cls, raw: Mapping[str, Any]) -> ScenarioRun:
        """The inverse of :meth:`to_json`."""
        objects = tuple(ObjectRow.from_json(o) for o in raw.get("objects", []))
        return cls(**{**raw, "objects": objects, "retried": tuple(raw.get("retried", ()))})


def _intervals_json(intervals: Mapping[str, Interval]) -> dict[str, Any]:
    return {name: interval.to_json() for name, interval in intervals.items()}


@dataclass(frozen=True)
class Figures:
    """The figures over object rows: one object's over the runs of a mode (the mode's total: :class:`TotalFigures`).

    Per-run figures divide by the runs, times are means per object attempt, ``success_rate``
    counts the deliveries due; ``intervals`` hold the 95 % bootstrap intervals of per-run figures.
    """

    failures_per_run: float
    manipulation_failures_per_run: float
    success_rate: float
    projection_time_s: float
    inference_time_s: float
    failures: int
    delivered: int
    attempted: int
    due: int
    projection_successes: int
    projection_runs: int
    arms: dict[str, int]
    grasps: dict[str, int]
    failure_types: dict[str, int]
    runtime_s: float
    """Simulated robot seconds: per scenario run in a total, per attempt for an object."""
    runtime_min_s: float
    runtime_max_s: float
    intervals: dict[str, Interval]

    def _counts_json(self) -> dict[str, Any]:
        names = (
            "failures_per_run", "manipulation_failures_per_run", "success_rate", "projection_time_s",
            "inference_time_s", "failures", "delivered", "attempted", "due", "projection_successes",
            "projection_runs", "arms", "grasps", "failure_types", "runtime_s", "runtime_min_s", "runtime_max_s",
        )  # fmt: skip
        return {name: getattr(self, name) for name in names}

    def to_json(self) -> dict[str, Any]:
        """The figures as JSON (intervals as ``{"estimate", "low", "high"}``)."""
        return {**self._counts_json(), "intervals": _intervals_json(self.intervals)}


@dataclass(frozen=True)
class TotalFigures(Figures):
    """A mode's figures over every object, with the per-object and per-run means and per failure type intervals."""

    failures_per_object: float = 0.0
    projection_time_per_run_s: float = 0.0
    inference_time_per_run_s: float = 0.0
    failure_type_intervals: dict[str, Interval] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The figures as JSON."""
        return {
            **self._counts_json(),
            "failures_per_object": self.failures_per_object,
            "projection_time_per_run_s": self.projection_time_per_run_s,
            "inference_time_per_run_s": self.inference_time_per_run_s,
            "intervals": _intervals_json(self.intervals),
            "failure_type_intervals": _intervals_json(self.failure_type_intervals),
        }


@dataclass(frozen=True)
class RunNote:
    """A scenario run that ended in a system error (``errors``), or was repeated after some (``errors`` of the
    discarded attempts)."""

    run: int
    """From 1."""
    seed: int
    layout_seed: int
    errors: tuple[str, ...]


@dataclass(frozen=True)
class ModeFigures:
    """The figures of one mode: ``total`` and per object type (in transport order)."""

    runs: int
    seeds: list[int]
    layout_seeds: list[int]
    errors: list[RunNote]
    """Runs that ended in a system error (one error each)."""
    repeated: list[RunNote]
    """Runs repeated on restarted nodes, with the discarded attempts' errors."""
    wall_time_s: float
    plan_wall_time_s: float
    reset_wall_time_s: float
    total: TotalFigures
    objects: dict[str, Figures]

    def to_json(self) -> dict[str, Any]:
        """The mode's part of a document."""
        return {
            "runs": self.runs,
            "seeds": self.seeds,
            "layout_seeds": self.layout_seeds,
            "errors": [
                {"run": e.run, "seed": e.seed, "layout_seed": e.layout_seed, "error": e.errors[0]} for e in self.errors
            ],
            "repeated": [
                {"run": e.run, "seed": e.seed, "layout_seed": e.layout_seed, "errors": list(e.errors)}
                for e in self.repeated
            ],
            "wall_time_s": self.wall_time_s,
            "plan_wall_time_s": self.plan_wall_time_s,
            "reset_wall_time_s": self.reset_wall_time_s,
            "total": self.total.to_json(),
            "objects": {name: figures.to_json() for name, figures in self.objects.items()},
        }


def mean(values: Sequence[float]) -> float:
    """The mean of ``values`` (0 for none)."""
    return sum(values) / len(values) if values else 0.0


def _counts(rows: Sequence[ObjectRow], runs: int, slots: int) -> dict[str, Any]:
    """The count figures over ``rows``; ``slots`` is how many deliveries were due (runs × objects)."""
    failures = sum(r.failures for r in rows)
    manipulation = sum(1 for r in rows for t in r.failure_types if is_manipulation(t))
    delivered = sum(1 for r in rows if r.success)
    return {
        "failures_per_run": failures / runs,
        "manipulation_failures_per_run": manipulation / runs,
        "success_rate": delivered / slots if slots else 0.0,
        "projection_time_s": mean([r.projection_time for r in rows]),
        "inference_time_s": mean([r.inference_time for r in rows]),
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


def _intervals(
    runs: Sequence[ScenarioRun], per_run: Mapping[str, Callable[[ScenarioRun], float]]
) -> dict[str, Interval]:
    """A bootstrap interval (resampling the scenario runs) of each per-run value."""
    return {name: bootstrap_mean([value(r) for r in runs]) for name, value in per_run.items()}


def aggregate(runs: Sequence[ScenarioRun], object_order: Sequence[str]) -> ModeFigures:
    """The figures of one mode's ``runs``.

    Every run is due to deliver every object of ``object_order`` (a type may repeat); an object a
    run did not get to (a system error) counts as not delivered.
    """
    if not runs:
        raise ValueError("no scenario runs to aggregate")
    n = len(runs)
    due = Counter(object_order)
    order = list(dict.fromkeys(object_order))
    order += sorted({o.object_type for r in runs for o in r.objects} - set(order))
    rows = [o for r in runs for o in r.objects]
    counts = _counts(rows, n, n * len(object_order))
    runtimes = [r.runtime for r in runs]
    slots = len(object_order) or 1
    total = TotalFigures(
        **counts,
        runtime_s=mean(runtimes),
        runtime_min_s=min(runtimes),
        runtime_max_s=max(runtimes),
        failures_per_object=counts["failures_per_run"] / len(object_order) if object_order else 0.0,
        projection_time_per_run_s=sum(r.projection_time for r in rows) / n,
        inference_time_per_run_s=sum(r.inference_time for r in rows) / n,
        intervals=_intervals(
            runs,
            {
                "failures_per_run": lambda r: r.failures,
                "manipulation_failures_per_run": lambda r: r.manipulation_failures,
                "success_rate": lambda r: r.delivered / slots,
                "runtime_s": lambda r: r.runtime,
            },
        ),
        failure_type_intervals=_intervals(
            runs, {kind: partial(_of_type, kind=kind) for kind in sorted(counts["failure_types"])}
        ),
    )
    objects: dict[str, Figures] = {}
    for object_type in order:
        mine = [o for o in rows if o.object_type == object_type]
        times = [o.execution_time for o in mine]
        objects[object_type] = Figures(
            **_counts(mine, n, n * due[object_type]),
            runtime_s=mean(times),
            runtime_min_s=min(times, default=0.0),
            runtime_max_s=max(times, default=0.0),
            intervals=_intervals(
                runs,
                {
                    "failures_per_run": partial(_object_failures, object_type=object_type),
                    "success_rate": partial(_object_success, object_type=object_type, due=due[object_type]),
                },
            ),
        )
    return ModeFigures(
        runs=n,
        seeds=[r.seed for r in runs],
        layout_seeds=[r.layout_seed for r in runs],
        errors=[RunNote(r.index + 1, r.seed, r.layout_seed, (r.error,)) for r in runs if r.error],
        repeated=[RunNote(r.index + 1, r.seed, r.layout_seed, r.retried) for r in runs if r.retried],
        wall_time_s=sum(r.wall_time for r in runs),
        plan_wall_time_s=sum(r.plan_wall_time for r in runs),
        reset_wall_time_s=sum(r.reset_wall_time for r in runs),
        total=total,
        objects=objects,
    )
