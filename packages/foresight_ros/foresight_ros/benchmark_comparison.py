"""How the two modes compare (no ROS): paired ratios over the (layout, seed) pairs both ran, and per layout."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .benchmark_figures import MODES, WITH, WITHOUT, ScenarioRun, mean
from .benchmark_stats import Interval, paired_ratio

__all__ = ["Comparison", "LayoutFigures", "LayoutRow", "compare_modes", "layout_table", "paired_runs"]


@dataclass(frozen=True)
class Comparison:
    """The without/with ratios over the (layout, seed) pairs both modes ran (None: no such failure in either)."""

    pairs: int
    unpaired_runs: int
    failure_ratio: Interval | None
    manipulation_failure_ratio: Interval | None

    def to_json(self) -> dict[str, Any]:
        """The document's ``comparison``."""
        return {
            "pairs": self.pairs,
            "unpaired_runs": self.unpaired_runs,
            "failure_ratio": None if self.failure_ratio is None else self.failure_ratio.to_json(),
            "manipulation_failure_ratio": (
                None if self.manipulation_failure_ratio is None else self.manipulation_failure_ratio.to_json()
            ),
        }


def paired_runs(runs: Sequence[ScenarioRun]) -> tuple[list[tuple[ScenarioRun, ScenarioRun]], int]:
    """The (without, with) runs of the same (layout, seed) pair, and how many runs had no partner."""
    by_pair: dict[tuple[int, int], dict[str, list[ScenarioRun]]] = defaultdict(lambda: {WITHOUT: [], WITH: []})
    for run in runs:
        if run.mode in MODES:
            by_pair[run.pair][run.mode].append(run)
    pairs = [p for modes in by_pair.values() for p in zip(modes[WITHOUT], modes[WITH], strict=False)]
    return pairs, sum(1 for r in runs if r.mode in MODES) - 2 * len(pairs)


def compare_modes(runs: Sequence[ScenarioRun]) -> Comparison:
    """The without/with ratios of failures and of manipulation failures per run, each with a paired bootstrap
    interval over the (layout, seed) pairs both modes ran."""
    pairs, unpaired = paired_runs(runs)
    if not pairs:
        raise ValueError("no (layout, seed) pair was run in both modes")

    def ratio(count: Callable[[ScenarioRun], int]) -> Interval | None:
        top, bottom = [count(a) for a, _ in pairs], [count(b) for _, b in pairs]
        return paired_ratio(top, bottom) if sum(top) or sum(bottom) else None

    return Comparison(len(pairs), unpaired, ratio(lambda r: r.failures), ratio(lambda r: r.manipulation_failures))


@dataclass(frozen=True)
class LayoutFigures:
    """One mode's runs on one layout."""

    runs: int
    failures_per_run: float
    success_rate: float


@dataclass(frozen=True)
class LayoutRow:
    """Per layout: each mode's :class:`LayoutFigures` (only the modes that ran it)."""

    layout_seed: int
    modes: dict[str, LayoutFigures]

    def to_json(self) -> dict[str, Any]:
        """An entry of the document's ``layouts``."""
        return {"layout_seed": self.layout_seed} | {mode: vars(f).copy() for mode, f in self.modes.items()}


def layout_table(runs: Sequence[ScenarioRun], object_order: Sequence[str]) -> list[LayoutRow]:
    """Per layout (in order of first use): runs, failures per run and success rate of each mode."""
    due = len(object_order) or 1
    by_layout: dict[int, list[ScenarioRun]] = defaultdict(list)
    for run in runs:
        by_layout[run.layout_seed].append(run)
    table = []
    for layout_seed, mine in by_layout.items():
        modes = {}
        for mode in MODES:
            these = [r for r in mine if r.mode == mode]
            if these:
                modes[mode] = LayoutFigures(
                    len(these), mean([r.failures for r in these]), mean([r.delivered / due for r in these])
                )
        table.append(LayoutRow(layout_seed, modes))
    return table
