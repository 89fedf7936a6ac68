"""``docs/results.md`` (no ROS): what was run how and where, the protocol (:mod:`foresight_ros.benchmark_protocol`),
the project's targets, the tables of :mod:`foresight_ros.benchmark_tables` and the ablation table.

Everything is rendered from benchmark documents (:class:`~foresight_ros.benchmark_document.BenchmarkDocument`)
and the ablations (:class:`~foresight_ros.benchmark_document.Ablations`), so saved JSON files render
the same page again.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from foresight.bounds import PERFECT_MODEL

from .benchmark_document import Ablations, BenchmarkDocument, Protocol
from .benchmark_figures import MODE_TITLES, MODES, WITH, WITHOUT
from .benchmark_prediction import mode_prediction, prediction_section
from .benchmark_projection_modes import by_pair, failure_ratio, mode_figures, projection_modes_table
from .benchmark_protocol import layouts_text, protocol_text, seed_range
from .benchmark_tables import fmt_interval, fmt_ratio, markdown_tables, num, pct, table, times_interval
from .results import ORIGIN_FIELDS, WALL_CLOCK_FIELDS

__all__ = [
    "FAILURE_RATIO_TARGET",
    "PRECISION_TARGET",
    "SUCCESS_TARGET",
    "WALL_TARGET",
    "ablation_table",
    "results_markdown",
    "targets_table",
]

FAILURE_RATIO_TARGET = 10.0
"""Failures per run with projection at least this many times fewer than without."""
SUCCESS_TARGET = 0.97
"""The share of objects delivered."""
PRECISION_TARGET = 0.80
"""The share of chosen parameterizations that succeed in reality without a failure, best mode."""
LIMIT_TARGET = 1.3
"""The best mode's failures per run at most this many times the perfect-model bound's."""
WALL_TARGET = (30, 360.0)
"""30 + 30 scenario runs in at most 360 s wall time."""


def _status(estimate: float | None, low: float | None, target: float) -> str:
    est = float("inf") if estimate is None else estimate
    lo = float("inf") if low is None else low
    if lo >= target:
        return "met (the whole interval)"
    if est >= target:
        return "met by the estimate; the interval reaches below the target"
    return "missed"


def targets_table(doc: BenchmarkDocument, projection_modes: Mapping[str, BenchmarkDocument] | None = None) -> list[str]:
    """The project's targets against the measured figures (the robust ones with a robust run), each met or missed."""
    without, with_ = doc.modes[WITHOUT], doc.modes[WITH]
    off, on = without.total, with_.total
    rows = []
    ratio = doc.comparison.failure_ratio if doc.comparison is not None else None
    rows.append(
        [
            f"≥ {FAILURE_RATIO_TARGET:.0f}× fewer failures per run with projection",
            fmt_ratio(ratio),
            _status(ratio.estimate, ratio.low, FAILURE_RATIO_TARGET) if ratio else "not measured",
        ]
    )
    robust = (projection_modes or {}).get("robust")
    figures = mode_figures(doc, robust) if robust else None
    if figures is None:
        rows.append(
            [
                "robust projection ≥ 2× fewer failures than the paper's projection",
                "not measured (`scripts/benchmark --projection robust`)",
                "not evaluated",
            ]
        )
    else:
        for label, r, target in (
            (
                f"robust projection ≥ {FAILURE_RATIO_TARGET:.0f}× fewer failures per run than none",
                figures.versus_none,
                FAILURE_RATIO_TARGET,
            ),
            ("robust projection ≥ 2× fewer failures than the paper's projection", figures.versus_paper, 2.0),
        ):
            rows.append([label, times_interval(r), _status(r.estimate, r.low, target)])
        s = figures.success
        rows.append(
            [
                f"success ≥ {pct(SUCCESS_TARGET)} with robust projection",
                f"{pct(s.estimate)} [{pct(s.low)}, {pct(s.high)}]",
                _status(s.estimate, s.low, SUCCESS_TARGET),
            ]
        )
    rows.append(_limit_target(doc, robust, (projection_modes or {}).get(PERFECT_MODEL)))
    rows.append(_precision_target(robust))
    success = on.intervals.get("success_rate")
    rows.append(
        [
            f"success ≥ {pct(SUCCESS_TARGET)} with projection",
            fmt_interval(success, pct) if success else pct(on.success_rate),
            _status(on.success_rate, success.low if success else on.success_rate, SUCCESS_TARGET),
        ]
    )
    rows.append(
        [
            "simulated runtime lower with projection",
            f"{num(on.runtime_s, 1)} s vs {num(off.runtime_s, 1)} s per scenario run",
            "met" if on.runtime_s < off.runtime_s else "missed",
        ]
    )
    runs, limit = WALL_TARGET
    n = min(without.runs, with_.runs)
    wall = doc.wall_time_s
    measured = f"{num(wall, 1)} s for {without.runs} + {with_.runs} runs"
    rows.append(
        [
            f"{runs} + {runs} scenario runs in ≤ {limit / 60:.0f} min",
            measured,
            ("met" if wall <= limit else "missed") if n >= runs else f"not measured (fewer than {runs} runs per mode)",
        ]
    )
    return table(["target", "measured (95 % interval)", ""], rows)


def _precision_target(robust: BenchmarkDocument | None) -> list[str]:
    """The precision target's row, for the robust projection; rows without failure phases give bounds."""
    label = f"prediction precision ≥ {pct(PRECISION_TARGET)} with robust projection"
    runs = [r for r in robust.runs if r.mode == WITH and not r.error] if robust is not None else []
    if not runs:
        return [label, "not measured (`scripts/benchmark --projection robust`)", "not evaluated"]
    p = mode_prediction("robust", runs, projected=True).precision
    if p is None or not p.chosen:
        return [label, "no chosen parameterization", "not evaluated"]
    if p.overall is not None:
        return [label, fmt_interval(p.overall, pct), _status(p.overall.estimate, p.overall.low, PRECISION_TARGET)]
    low, high = p.low, p.high
    if low is None or high is None:
        return [label, "no chosen parameterization", "not evaluated"]
    measured = f"≥ {pct(low.estimate)}, ≤ {pct(high.estimate)} (rows without failure phases)"
    if high.estimate < PRECISION_TARGET:
        return [label, measured, "missed (even the upper bound)"]
    if low.estimate >= PRECISION_TARGET:
        return [label, measured, _status(low.estimate, low.low, PRECISION_TARGET) + " (the lower bound)"]
    return [label, measured, "not decided by these rows"]


def _comparable(doc: BenchmarkDocument, mode: str) -> dict[tuple[int, int], list[dict[str, Any]]]:
    """A mode's object rows per (layout, seed) pair without the wall-clock fields: what must repeat
    for the same pair (the simulated time to a µs; its float sums differ in the last digits). The
    failure origins are left out too: read from the tree afterwards, they decide nothing, and rows
    stored before them have none."""
    rows = {}
    for run in doc.runs:
        if run.mode == mode:
            rows[run.pair] = [
                {
                    k: round(v, 6) if k == "execution_time" else v
                    for k, v in o.to_json().items()
                    if k not in WALL_CLOCK_FIELDS and k not in ORIGIN_FIELDS
                }
                for o in run.objects
            ]
    return rows


def _same_rows(a: BenchmarkDocument, b: BenchmarkDocument) -> tuple[int, int]:
    """(scenario runs with identical rows, scenario runs of the same pair and mode in both documents)."""
    same = common = 0
    for mode in MODES:
        mine, theirs = _comparable(a, mode), _comparable(b, mode)
        for pair in mine.keys() & theirs.keys():
            common += 1
            same += mine[pair] == theirs[pair]
    return same, common


def ablation_table(ablations: Ablations | None) -> list[str]:
    """The ablation section: one row per variant, both modes with their intervals."""
    variants = ablations.variants if ablations is not None else []
    if ablations is None or not variants:
        return []
    rows = []
    for variant in variants:
        doc = variant.document
        if WITHOUT not in doc.modes or WITH not in doc.modes:
            continue
        off, on = doc.modes[WITHOUT].total, doc.modes[WITH].total
        margin = variant.reach_margin_m
        protocol = doc.info.protocol or Protocol()
        rows.append(
            [
                variant.title,
                variant.reality,
                "-" if margin is None else f"{margin * 100:.1f} cm",
                variant.candidate_order,
                fmt_interval(off.intervals["failures_per_run"]),
                fmt_interval(on.intervals["failures_per_run"]),
                fmt_ratio(doc.comparison.failure_ratio if doc.comparison is not None else None),
                fmt_interval(off.intervals["success_rate"], pct),
                fmt_interval(on.intervals["success_rate"], pct),
                str(len(protocol.restarts)),
            ]
        )
    header = [
        "variant",
        "reality",
        "reach margin",
        "order",
        "failures per run without",
        "failures per run with",
        "without / with",
        "success without",
        "success with",
        "restarts",
    ]
    first = variants[0].document.modes
    baseline = first.get(WITHOUT)
    lines = [
        "## Ablations",
        "",
        f"Generated by `{ablations.command}` at {ablations.commit} on "
        f"{ablations.date}; wall time {num(ablations.wall_time_s, 1)} s. Every variant ran "
        f"the same {baseline.runs if baseline else '?'} (layout, seed) pairs in both modes "
        f"({layouts_text(baseline.layout_seeds if baseline else [])}, seeds "
        f"{seed_range(baseline.seeds if baseline else [])}) on a fresh node set; everything not named in "
        "the row is as in the first row. 95 % bootstrap intervals."
        + (f" {ablations.note}" if ablations.note else "")
        + (
            f" **Incomplete:** {len(variants)} of {ablations.planned_variants or '?'} variants finished."
            if ablations.complete is False
            else ""
        ),
        "",
        *table(header, rows),
        "",
    ]
    reference = variants[0]
    for variant in variants[1:]:
        same = (variant.reality, variant.candidate_order) == (reference.reality, reference.candidate_order)
        if same and variant.reach_margin_m != reference.reach_margin_m:
            identical = _comparable(variant.document, WITHOUT) == _comparable(reference.document, WITHOUT)
            lines += [
                f"The reach margin plays no part without projection: the rows of *{variant.title}* without "
                f"projection are {'identical to' if identical else 'NOT identical to'} those of "
                f"*{reference.title}* (a check that a run after a reset repeats exactly).",
                "",
            ]
    return lines


def results_markdown(
    doc: BenchmarkDocument | None,
    plot_name: str | None,
    ablations: Ablations | None = None,
    projection_modes: Mapping[str, BenchmarkDocument] | None = None,
) -> str:
    """``docs/results.md``: what was run where, the protocol, targets, the plot (a path relative to the
    Markdown file), the tables and, with ``ablations``, the ablation table."""
    lines = [
        "# Benchmark: with and without projection",
        "",
        "Reproduces the evaluation of the paper's Section VI (Tables IV–VII, Fig. 5) on the reality stand-in "
        "(the `pr2_motion` node). Generated by `scripts/benchmark` (the ablation table by "
        "`scripts/benchmark --ablations`); do not edit by hand.",
        "",
    ]
    if doc is None:
        lines += ["No headline benchmark has been run yet (`scripts/benchmark`).", ""]
        return "\n".join(lines) + "\n" + "\n".join(ablation_table(ablations))
    info = doc.info
    machine = info.machine
    protocol = info.protocol or Protocol()
    counts = ", ".join(f"{figures.runs} {MODE_TITLES[m]}" for m, figures in doc.modes.items())
    lines += [
        f"- Command: `{_known(info.command)}`",
        f"- Date: {_known(info.date)}",
        f"- Commit: {_known(info.commit)}",
        (
            f"- Machine: {_known(machine.cpu_count)} CPUs ({machine.cpu_model}), Python {machine.python}, "
            f"{machine.platform}" + _kernels(machine.float_kernels)
            if machine is not None
            else "- Machine: ? CPUs (?), Python ?, ?"
        ),
        f"- Scenario: `{_known(info.scenario)}`; objects in order {', '.join(doc.object_order)}",
        f"- Scenario runs: {counts}; {_known(info.projection_runs)} projection runs per object on "
        f"{_known(info.workers)} projection worker(s)",
        f"- Wall time: {doc.wall_time_s:.1f} s for the whole benchmark"
        + (f" (of it {sum(protocol.startup_wall_s):.1f} s starting node sets)" if protocol.startup_wall_s else ""),
        "",
        *protocol_text(doc),
    ]
    errors = [(m, e) for m, figures in doc.modes.items() for e in figures.errors]
    if errors:
        lines += ["**System errors** (objects not attempted count as not delivered):", ""]
        lines += [f"- {MODE_TITLES[m]}, run {e.run} (seed {e.seed}): {e.errors[0]}" for m, e in errors]
        lines.append("")
    repeated = [(m, e) for m, figures in doc.modes.items() for e in figures.repeated]
    if repeated:
        lines += [
            "Scenario runs repeated on restarted nodes after a system error (the failed attempt not counted):",
            "",
        ]
        lines += [f"- {MODE_TITLES[m]}, run {e.run} (seed {e.seed}): {'; '.join(e.errors)}" for m, e in repeated]
        lines.append("")
    both = WITHOUT in doc.modes and WITH in doc.modes
    if both:
        lines += ["## Results", "", *targets_table(doc, projection_modes), ""]
    if plot_name:
        lines += [f"![Success rate and failures per run, with and without projection]({plot_name})", ""]
    text = "\n".join(lines) + "\n" + markdown_tables(doc)
    if projection_modes and both:
        text += "\n" + "\n".join(projection_modes_table(doc, projection_modes)) + "\n"
    if both:
        text += "\n" + "\n".join(prediction_section(doc, projection_modes)) + "\n"
    if ablations is not None:
        text += "\n" + "\n".join(ablation_table(ablations)) + "\n"
        if ablations.variants:
            reference = ablations.variants[0]
            same, common = _same_rows(doc, reference.document)
            text += (
                f"\nThe ablations' *{reference.title}* and the headline run above share {common} scenario runs "
                f"(same layout, seed and mode, on other node sets): {same} of them have identical rows.\n"
            )
    return text


def _known(value: object) -> str:
    return "?" if value is None else str(value)


def _kernels(kernels: Mapping[str, Any] | None) -> str:
    """The float kernels a document was measured with, as ``; float kernels: numpy X86_V3, OpenBLAS Haswell``."""
    if not kernels:
        return ""
    simd = ", ".join(kernels.get("numpy_simd", [])) or "baseline"
    return f"; float kernels: numpy {simd}, OpenBLAS {kernels.get('openblas_core', '?')}"


def _limit_target(
    doc: BenchmarkDocument, robust: BenchmarkDocument | None, perfect: BenchmarkDocument | None
) -> list[str]:
    """Robust projection's failures per run against the perfect-model bound's, paired by (layout, seed)."""
    label = f"robust projection within {LIMIT_TARGET:g}× of the perfect-model bound's failures"
    if robust is None or perfect is None:
        return [label, "not measured (`scripts/benchmark --projection perfect-model` and `robust`)", "not evaluated"]
    paired = failure_ratio(by_pair(robust.runs, WITH), by_pair(perfect.runs, WITH), over=True)
    if paired is None:
        return [label, "no common (layout, seed) pairs", "not evaluated"]
    r, pairs = paired
    status = (
        "met (the whole interval)"
        if r.high <= LIMIT_TARGET
        else ("met by the estimate; the interval reaches above the target" if r.estimate <= LIMIT_TARGET else "missed")
    )
    return [label, f"{times_interval(r)} ({pairs} pairs)", status]
