"""Projection wall times of a benchmark (no ROS): per object, per projected run, per scenario run.

The rows carry each transported object's projection wall time (all its runs, as the executive
waited for them) and how many runs it projected; :func:`projection_timing` sums them up per mode,
so that a benchmark document shows the projection's speed next to the robot's figures and it can
be followed from one benchmark to the next. These are wall-clock figures: they depend on the
machine and its load, never on what the robot decides, and nothing that compares rows for
"behaviour unchanged" (the behaviour fingerprint) looks at them.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

from .benchmark_figures import ScenarioRun

__all__ = ["projection_timing"]


def _quantile(values: Sequence[float], q: int) -> float:
    """The ``q``-th percentile (the value itself for one)."""
    return statistics.quantiles(values, n=100, method="inclusive")[q - 1] if len(values) > 1 else values[0]


def projection_timing(runs: Sequence[ScenarioRun]) -> dict[str, Any] | None:
    """The projection's wall times over the objects that projected in ``runs``; None when none did.

    ``per_object_s``: each projecting object's projection time (median, p90, max);
    ``per_projected_run_s``: those times over their runs (the mean per run of each object:
    median, p90); ``per_scenario_run_s``: each scenario run's projection time, in run order
    (index, seed, seconds), so that a slow run can be found.
    """
    objects = [o for r in runs for o in r.objects if o.projection_runs > 0]
    if not objects:
        return None
    per_object = [o.projection_time for o in objects]
    per_run = [o.projection_time / o.projection_runs for o in objects]
    return {
        "objects": len(objects),
        "projected_runs": sum(o.projection_runs for o in objects),
        "total_s": sum(per_object),
        "per_object_s": {
            "median": statistics.median(per_object),
            "p90": _quantile(per_object, 90),
            "max": max(per_object),
        },
        "per_projected_run_s": {"median": statistics.median(per_run), "p90": _quantile(per_run, 90)},
        "per_scenario_run_s": [
            {"index": r.index, "seed": r.seed, "seconds": sum(o.projection_time for o in r.objects)}
            for r in sorted(runs, key=lambda r: r.index)
            if any(o.projection_runs > 0 for o in r.objects)
        ],
    }
