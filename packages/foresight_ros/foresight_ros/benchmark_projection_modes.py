"""The projection modes side by side (issue 14): no projection, the paper's, robust with re-projection, ablations.

The headline benchmark runs without projection and with the paper's projection; each other
projection mode (``scripts/benchmark --projection robust``, ...) runs the same (layout, seed)
pairs with projection only, into ``docs/projection_modes.json``. This module pairs their runs
with the headline's by (layout, seed) and renders one table with bootstrap intervals; pure, no ROS.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .benchmark_figures import WITH, WITHOUT, ScenarioRun, runs_from_document
from .benchmark_stats import Interval, bootstrap_mean, paired_ratio
from .benchmark_tables import fmt_interval, num, pct, table

__all__ = ["PROJECTION_MODES", "mode_figures", "projection_modes_table"]

PROJECTION_MODES: dict[str, dict[str, Any]] = {
    "paper": {"title": "the paper's projection (4 runs, best run)", "rule": "best-run", "samples": 1, "reproj": 0},
    "robust": {
        "title": "robust projection with re-projection (4 × 4, 2 re-projections)",
        "rule": "robust",
        "samples": 4,
        "reproj": 2,
    },
    "sampling": {
        "title": "ablation: sampling without re-projection (4 × 4)",
        "rule": "robust",
        "samples": 4,
        "reproj": 0,
    },
    "reprojection": {
        "title": "ablation: re-projection without sampling (4 runs, 2 re-projections)",
        "rule": "best-run",
        "samples": 1,
        "reproj": 2,
    },
}
"""What ``--projection`` selects: the SetTable goal's ``projection_rule``, ``belief_samples``, ``reprojections``."""


def _times(x: float) -> str:
    return "∞" if math.isinf(x) else f"{x:.1f}×"


def _by_pair(runs: Sequence[ScenarioRun], mode: str) -> dict[tuple[int, int], ScenarioRun]:
    return {r.pair: r for r in runs if r.mode == mode and not r.error}


def _row(
    title: str,
    mine: dict[tuple[int, int], ScenarioRun],
    base: dict[tuple[int, int], ScenarioRun],
    paper: dict[tuple[int, int], ScenarioRun],
    due: int,
) -> list[str]:
    runs = list(mine.values())
    failures = bootstrap_mean([r.failures for r in runs]).to_json()
    success = bootstrap_mean([r.delivered / due for r in runs]).to_json()

    def ratio(reference: dict[tuple[int, int], ScenarioRun]) -> str:
        common = [p for p in mine if p in reference]
        if not common or reference is mine:
            return "-"
        r = paired_ratio([reference[p].failures for p in common], [mine[p].failures for p in common])
        return f"{_times(r.estimate)} [{_times(r.low)}, {_times(r.high)}] ({len(common)} pairs)"

    projection_time = [o.projection_time for r in runs for o in r.objects]
    per_object = sum(projection_time) / len(projection_time) if projection_time else 0.0
    return [
        title,
        str(len(runs)),
        fmt_interval(failures),
        fmt_interval(success, pct),
        ratio(base),
        ratio(paper),
        num(per_object),
    ]


def mode_figures(headline: Mapping[str, Any], doc: Mapping[str, Any]) -> dict[str, Interval] | None:
    """A projection mode's success rate and its paired failure ratios against no projection (``none``)
    and the paper's projection (``paper``), over the pairs it shares with the headline; None without any."""
    runs = runs_from_document(headline)
    base, paper = _by_pair(runs, WITHOUT), _by_pair(runs, WITH)
    mine = _by_pair(runs_from_document(doc), WITH)
    common = [p for p in mine if p in base and p in paper]
    if not common:
        return None
    due = len(headline.get("object_order", [])) or 1
    return {
        "none": paired_ratio([base[p].failures for p in common], [mine[p].failures for p in common]),
        "paper": paired_ratio([paper[p].failures for p in common], [mine[p].failures for p in common]),
        "success": bootstrap_mean([mine[p].delivered / due for p in common]),
    }


def projection_modes_table(headline: Mapping[str, Any], modes: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The section's lines: one row per mode, paired ratios against no projection and the paper's."""
    runs = runs_from_document(headline)
    base, paper = _by_pair(runs, WITHOUT), _by_pair(runs, WITH)
    due = len(headline.get("object_order", [])) or 1
    rows = [
        _row("no projection", base, base, paper, due),
        _row(PROJECTION_MODES["paper"]["title"], paper, base, paper, due),
    ]
    for name, spec in PROJECTION_MODES.items():
        doc = modes.get(name)
        if name == "paper" or doc is None:
            continue
        rows.append(_row(spec["title"], _by_pair(runs_from_document(doc), WITH), base, paper, due))
    commits = sorted({str(d.get("commit", "?")) for d in modes.values()})
    return [
        "## Projection modes side by side (issue 14)",
        "",
        "Robust projection: each of the K = 4 nominal runs (the paper's) that succeeds proposes a candidate, "
        "tested with its parameters bound on M − 1 = 3 more beliefs drawn from the belief's uncertainty (object "
        "poses from their covariance, one axis hypothesis per box, the base from its localization covariance); "
        "the candidate most likely to succeed wins, ties by expected cost. Re-projection: when the chosen "
        "parameters fail in reality, fetching re-perceives and projects again from the updated belief (at most "
        "2 times), each time spending one relocation of the same CRAM counter, so no mode gets more real "
        "attempts than the baseline.",
        "",
        "Each projection mode ran the headline's (layout, seed) pairs with projection only, on the same "
        f"reality; ratios are paired over the pairs both ran (95 % bootstrap). Modes run at {', '.join(commits)}.",
        "",
        *table(
            [
                "mode",
                "runs",
                "failures per run",
                "success",
                "no projection / this",
                "paper's / this",
                "proj. time per object (s)",
            ],
            rows,
        ),
        "",
    ]
