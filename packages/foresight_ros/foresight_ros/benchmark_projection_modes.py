"""The projection modes side by side: no projection, the paper's, robust with re-projection, ablations, bounds.

The headline benchmark runs without projection and with the paper's projection; each other
projection mode (``scripts/benchmark --projection robust``, ...) runs the same (layout, seed)
pairs with projection only, into ``docs/projection_modes.json``. This module pairs their runs
with the headline's by (layout, seed) and renders one table with bootstrap intervals; pure, no ROS.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from foresight.bounds import CLAIRVOYANT, PERFECT_MODEL
from foresight.projection_contract import EVIDENCE, WIDEN

from .benchmark_document import BenchmarkDocument
from .benchmark_figures import WITH, WITHOUT, ScenarioRun
from .benchmark_stats import Interval, bootstrap_mean, paired_ratio
from .benchmark_tables import fmt_interval, num, pct, table, times_interval

__all__ = [
    "PROJECTION_MODES",
    "ModeComparison",
    "ProjectionMode",
    "by_pair",
    "failure_ratio",
    "mode_figures",
    "projection_modes_table",
]


@dataclass(frozen=True)
class ProjectionMode:
    """How the runs with projection project: the SetTable goal's ``projection_rule``, ``belief_samples``,
    ``reprojections`` and (evaluation only) ``bound``."""

    title: str
    rule: str
    samples: int
    reprojections: int
    bound: str = ""
    """The physical limit this row measures (:mod:`foresight.bounds`); "" for a mode a robot can use."""
    fallback: str = ""
    """The goal's ``fallback`` after a projection without a successful run; "" the node's (online)."""


PROJECTION_MODES: dict[str, ProjectionMode] = {
    "paper": ProjectionMode("the paper's projection (4 runs, best run)", "best-run", 1, 0),
    "robust": ProjectionMode(
        "robust projection (4 × 4, 2 re-projections, widened when no run succeeds)", "robust", 4, 2, fallback=WIDEN
    ),
    "online-fallback": ProjectionMode(
        "ablation: robust without widening (online reasoning when no run succeeds, as the paper's)", "robust", 4, 2
    ),
    "sampling": ProjectionMode(
        "ablation: robust without re-projection (4 × 4, widened)", "robust", 4, 0, fallback=WIDEN
    ),
    "reprojection": ProjectionMode(
        "ablation: robust without sampling (4 runs, 2 re-projections, widened)", "best-run", 1, 2, fallback=WIDEN
    ),
    "evidence": ProjectionMode(
        "ablation: robust, then only one relocation when the widened runs fail too (infeasible as perceived)",
        "robust",
        4,
        2,
        fallback=EVIDENCE,
    ),
    "perfect-model": ProjectionMode(
        "bound: perfect model (the paper's 4 runs on reality's true geometry)", "best-run", 1, 0, PERFECT_MODEL
    ),
    "clairvoyant": ProjectionMode(
        "bound: clairvoyant (the paper's candidates replayed on a copy of reality, fewest real failures)",
        "best-run",
        1,
        0,
        CLAIRVOYANT,
    ),
    "limit": ProjectionMode("bound: perfect model + clairvoyant", "best-run", 1, 0, f"{PERFECT_MODEL}+{CLAIRVOYANT}"),
}
"""What ``--projection`` selects."""


@dataclass(frozen=True)
class ModeComparison:
    """A projection mode against the headline, over the (layout, seed) pairs it shares with it."""

    versus_none: Interval
    """Failures per run without projection / with this mode (paired)."""
    versus_paper: Interval
    """Failures per run with the paper's projection / with this mode (paired)."""
    success: Interval


def by_pair(runs: Sequence[ScenarioRun], mode: str) -> dict[tuple[int, int], ScenarioRun]:
    """A mode's runs without a system error, by (layout seed, seed)."""
    return {r.pair: r for r in runs if r.mode == mode and not r.error}


Runs = dict[tuple[int, int], ScenarioRun]
"""A mode's runs by (layout seed, seed)."""


@dataclass(frozen=True)
class _References:
    """What every mode's row is compared with: no projection, the paper's, the perfect model (maybe empty)."""

    base: Runs
    paper: Runs
    perfect: Runs
    due: int
    """Objects per scenario run."""


def failure_ratio(mine: Runs, reference: Runs, *, over: bool = False) -> tuple[Interval, int] | None:
    """Failures per run of ``reference`` / of ``mine`` (``over``: ``mine`` / ``reference``), paired over the
    pairs both ran (in ``mine``'s order), and how many; None without a common pair."""
    common = [p for p in mine if p in reference]
    if not common:
        return None
    theirs, ours = [reference[p].failures for p in common], [mine[p].failures for p in common]
    return (paired_ratio(ours, theirs) if over else paired_ratio(theirs, ours)), len(common)


def _row(title: str, mine: Runs, refs: _References) -> list[str]:
    base, paper, perfect, due = refs.base, refs.paper, refs.perfect, refs.due
    runs = list(mine.values())
    failures = bootstrap_mean([r.failures for r in runs])
    success = bootstrap_mean([r.delivered / due for r in runs])

    def ratio(reference: Runs, *, over: bool = False) -> str:
        paired = None if reference is mine else failure_ratio(mine, reference, over=over)
        return "-" if paired is None else f"{times_interval(paired[0])} ({paired[1]} pairs)"

    projection_time = [o.projection_time for r in runs for o in r.objects]
    per_object = sum(projection_time) / len(projection_time) if projection_time else 0.0
    return [
        title,
        str(len(runs)),
        fmt_interval(failures),
        fmt_interval(success, pct),
        ratio(base),
        ratio(paper),
        ratio(perfect, over=True),
        num(per_object),
    ]


def mode_figures(headline: BenchmarkDocument, doc: BenchmarkDocument) -> ModeComparison | None:
    """A projection mode's success rate and its paired failure ratios against no projection and the
    paper's projection, over the pairs it shares with the headline; None without any."""
    base, paper = by_pair(headline.runs, WITHOUT), by_pair(headline.runs, WITH)
    mine = by_pair(doc.runs, WITH)
    common = [p for p in mine if p in base and p in paper]
    if not common:
        return None
    due = len(headline.object_order) or 1
    return ModeComparison(
        versus_none=paired_ratio([base[p].failures for p in common], [mine[p].failures for p in common]),
        versus_paper=paired_ratio([paper[p].failures for p in common], [mine[p].failures for p in common]),
        success=bootstrap_mean([mine[p].delivered / due for p in common]),
    )


def projection_modes_table(headline: BenchmarkDocument, modes: Mapping[str, BenchmarkDocument]) -> list[str]:
    """The section's lines: one row per mode, paired ratios against no projection and the paper's."""
    base, paper = by_pair(headline.runs, WITHOUT), by_pair(headline.runs, WITH)
    perfect_doc = modes.get(PERFECT_MODEL)
    perfect = by_pair(perfect_doc.runs, WITH) if perfect_doc is not None else {}
    refs = _References(base, paper, perfect, len(headline.object_order) or 1)
    rows = [_row("no projection", base, refs), _row(PROJECTION_MODES["paper"].title, paper, refs)]
    for name, spec in PROJECTION_MODES.items():
        doc = modes.get(name)
        if name == "paper" or doc is None:
            continue
        mine = perfect if name == PERFECT_MODEL else by_pair(doc.runs, WITH)  # the same dict: no self-ratio
        if not mine:  # every run of it was a system error: nothing to say but that
            rows.append([spec.title, "0", *["-"] * 6])
            continue
        rows.append(_row(spec.title, mine, refs))
    commits = sorted({str(d.info.commit if d.info.commit is not None else "?") for d in modes.values()})
    return [
        "## Projection modes side by side, and the physical limit",
        "",
        "Robust projection: each of the K = 4 nominal runs (the paper's) that succeeds proposes a candidate, "
        "tested with its parameters bound on M − 1 = 3 more beliefs drawn from the belief's uncertainty (object "
        "poses from their covariance, one axis hypothesis per box, the base from its localization covariance); "
        "the candidate most likely to succeed wins, ties by expected cost. Re-projection: when the chosen "
        "parameters fail in reality, fetching re-perceives and projects again from the updated belief (at most "
        "2 times), each time spending one relocation of the same CRAM counter, so no mode gets more real "
        "attempts than the baseline."
        " Widened (part of robust projection): when no run of a projection succeeded, the segment is projected "
        "once more with the reach "
        "margin off (a wider candidate set: the margin may have refused the only parameterizations that work), "
        "and a run that succeeds then is bound; only if none does, the real run reasons online as the paper's."
        " Evidence (an ablation, not the default: it trades deliveries for failures): as robust, but when the "
        "widened runs fail too, the real fetching has one relocation (the first base pose and one more) instead "
        "of ten, then gives up: the object is infeasible as perceived.",
        "",
        "The bounds read every mode against the physical limit; only they read the reality stand-in's ground "
        "truth. Perfect model: the projection worlds are built from reality's true furniture, objects and base "
        "instead of the belief. Clairvoyant: each candidate of the paper's projection is replayed on an exact copy "
        "of reality (world, clock, every noise stream, perception), and the one with the fewest real failures is "
        "chosen (ties by cost); the real run then meets what its replay met. No robot can do either.",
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
                "this / perfect model",
                "proj. time per object (s)",
            ],
            rows,
        ),
        "",
    ]
