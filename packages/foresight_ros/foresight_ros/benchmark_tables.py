"""Markdown tables of one benchmark document (no ROS): the paper's Tables IV–VII, Fig. 5 in
numbers with 95 % intervals, failure types, per object, per layout and every scenario run."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

from .benchmark_document import BenchmarkDocument
from .benchmark_figures import MODE_TITLES, WITH, WITHOUT, Figures, ModeFigures, ScenarioRun, TotalFigures
from .benchmark_stats import Interval

__all__ = [
    "distribution",
    "fmt_interval",
    "fmt_ratio",
    "layout_label",
    "markdown_tables",
    "num",
    "pct",
    "table",
    "times",
    "times_interval",
]


def pct(x: float) -> str:
    """A share as a percentage: ``0.5`` → ``"50%"``, ``0.333`` → ``"33.3%"``."""
    value = 100.0 * x
    return f"{value:.0f}%" if abs(value - round(value)) < 0.05 else f"{value:.1f}%"


def num(x: float, digits: int = 2) -> str:
    """``x`` with ``digits`` decimals."""
    return f"{x:.{digits}f}"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A Markdown table's lines."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def distribution(counts: Mapping[str, int]) -> str:
    """``{"left": 7, "right": 3}`` as ``"left 7 / right 3"`` (most used first); ``"-"`` when empty."""
    items = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
    return " / ".join(f"{name} {n}" for name, n in items) or "-"


def fmt_interval(interval: Interval | None, form: Callable[[float], str] = num) -> str:
    """``"3.40 [2.10, 4.90]"``; ``"-"`` without an interval."""
    if interval is None:
        return "-"
    return f"{form(interval.estimate)} [{form(interval.low)}, {form(interval.high)}]"


def times(x: float) -> str:
    """A ratio, ``"11.8×"``; ``"∞"`` for an infinite one."""
    return "∞" if math.isinf(x) else f"{x:.1f}×"


def times_interval(r: Interval) -> str:
    """A ratio with its interval, ``"11.8× [7.5×, 22.0×]"``."""
    return f"{times(r.estimate)} [{times(r.low)}, {times(r.high)}]"


def fmt_ratio(interval: Interval | None) -> str:
    """A ratio with its interval, ``"11.8× [7.5×, 22.0×]"``; an infinite bound is ``∞``; None: no failures."""
    if interval is None:
        return "- (no failures in either mode)"
    return times_interval(interval)


def _k_of_n(k: int, n: int) -> str:
    return f"{k} of {n}" if n else "off"


def _averaged_table(figures: ModeFigures, projection: bool) -> list[str]:
    """Table V / VII: figures averaged over the runs of one mode, per object, total and per object."""
    objects = figures.objects
    total = figures.total
    names = list(objects)
    per_obj = len(names) or 1

    def row(label: str, cell: Callable[[Figures], str], total_cell: str, per_obj_cell: str) -> list[str]:
        return [label, *(cell(objects[o]) for o in names), total_cell, per_obj_cell]

    rows = [
        row(
            "Num. fail. (per run)",
            lambda f: num(f.failures_per_run),
            num(total.failures_per_run),
            num(total.failures_per_object),
        ),
        row("Success rate", lambda f: pct(f.success_rate), pct(total.success_rate), pct(total.success_rate)),
        row(
            "Runtime (s, simulated)",
            lambda f: num(f.runtime_s, 1),
            num(total.runtime_s, 1),
            num(total.runtime_s / per_obj, 1),
        ),
        row("Arm used", lambda f: distribution(f.arms), distribution(total.arms), ""),
        row("Grasp used", lambda f: distribution(f.grasps), "", ""),
    ]
    if projection:
        rows += [
            row(
                "Proj. success",
                lambda f: _k_of_n(f.projection_successes, f.projection_runs),
                _k_of_n(total.projection_successes, total.projection_runs),
                "",
            ),
            row(
                "Proj. time (s)",
                lambda f: num(f.projection_time_s),
                num(total.projection_time_per_run_s),
                num(total.projection_time_s),
            ),
            row(
                "Infer. time (s)",
                lambda f: num(f.inference_time_s, 4),
                num(total.inference_time_per_run_s, 4),
                num(total.inference_time_s, 4),
            ),
        ]
    return table(["Object", *names, "Total", "Per obj."], rows)


def _single_run_table(run: ScenarioRun, object_order: Sequence[str], projection: bool) -> list[str]:
    """Table IV / VI: one scenario run, per object and in total."""
    cells = list(run.objects)  # in the order they were transported
    names = [c.object_type for c in cells]
    rows: list[list[str]] = []
    if projection:
        rows += [
            ["Proj. time (s)", *(num(c.projection_time) for c in cells), num(sum(c.projection_time for c in cells))],
            [
                "Infer. time (s)",
                *(num(c.inference_time, 4) for c in cells),
                num(sum(c.inference_time for c in cells), 4),
            ],
        ]
    rows += [
        ["Runtime (s, simulated)", *(num(c.execution_time, 1) for c in cells), num(run.runtime, 1)],
        ["Arm used", *(c.arm or "-" for c in cells), ""],
        ["Grasp used", *(c.grasp or "-" for c in cells), ""],
    ]
    if projection:
        rows.append(["Proj. success", *(_k_of_n(c.projection_successes, c.projection_runs) for c in cells), ""])
    rows += [
        [
            "Success",
            *("yes" if c.success else f"no ({c.failure_type or 'failed'})" for c in cells),
            f"{run.delivered} of {len(object_order)}",
        ],
        ["Num. fail.", *(str(c.failures) for c in cells), str(run.failures)],
    ]
    return table(["Object", *names, "Total"], rows)


def _comparison(doc: BenchmarkDocument) -> list[str]:
    """Fig. 5 in numbers: each figure of both modes with its 95 % interval, and the paired ratios."""
    without, with_ = doc.modes[WITHOUT], doc.modes[WITH]
    off, on = without.total, with_.total

    def interval(figures: TotalFigures, key: str, form: Callable[[float], str] = num) -> str:
        return fmt_interval(figures.intervals.get(key), form)

    rows = [
        ["Failures per run", interval(off, "failures_per_run"), interval(on, "failures_per_run")],
        [
            "Manipulation failures per run (Fig. 5 of the paper)",
            interval(off, "manipulation_failures_per_run"),
            interval(on, "manipulation_failures_per_run"),
        ],
        ["Failures per object", num(off.failures_per_object), num(on.failures_per_object)],
        ["Success rate", interval(off, "success_rate", pct), interval(on, "success_rate", pct)],
        ["Objects delivered", f"{off.delivered} of {off.due}", f"{on.delivered} of {on.due}"],
        [
            "Runtime per scenario run (s, simulated)",
            interval(off, "runtime_s", lambda x: num(x, 1)),
            interval(on, "runtime_s", lambda x: num(x, 1)),
        ],
        ["Projection time per object (s, wall)", num(off.projection_time_s), num(on.projection_time_s)],
        ["Inference time per object (s, wall)", num(off.inference_time_s, 4), num(on.inference_time_s, 4)],
        ["Wall time of the mode (s)", num(without.wall_time_s, 1), num(with_.wall_time_s, 1)],
        ["… of it in the executive's goals (s)", num(without.plan_wall_time_s, 1), num(with_.plan_wall_time_s, 1)],
        ["… of it in the resets (s)", num(without.reset_wall_time_s, 1), num(with_.reset_wall_time_s, 1)],
    ]
    lines = table(["", MODE_TITLES[WITHOUT], MODE_TITLES[WITH]], rows)
    comparison = doc.comparison
    if comparison is not None:
        lines += [
            "",
            f"Failures per run, without / with projection: {fmt_ratio(comparison.failure_ratio)}; manipulation "
            f"failures only: {fmt_ratio(comparison.manipulation_failure_ratio)} (paired bootstrap over the "
            f"{comparison.pairs} (layout, seed) pairs both modes ran).",
        ]
    return lines


def _failure_types(doc: BenchmarkDocument) -> list[str]:
    modes = list(doc.modes)
    kinds = sorted({k for m in modes for k in doc.modes[m].total.failure_types})
    if not kinds:
        return ["No failures in any run."]

    def cell(mode: str, kind: str) -> str:
        interval = doc.modes[mode].total.failure_type_intervals.get(kind)
        return fmt_interval(interval) if interval else num(0.0)

    rows = [[kind, *(cell(m, kind) for m in modes)] for kind in kinds]
    return table(["failure type (per run, 95 % interval)", *(MODE_TITLES[m] for m in modes)], rows)


def _per_object(doc: BenchmarkDocument) -> list[str]:
    modes = list(doc.modes)
    names = list(doc.modes[modes[0]].objects)
    rows = []
    for name in names:
        row = [name]
        for mode in modes:
            figures = doc.modes[mode].objects.get(name)
            intervals = figures.intervals if figures is not None else {}
            row += [fmt_interval(intervals.get("failures_per_run")), fmt_interval(intervals.get("success_rate"), pct)]
        rows.append(row)
    header = ["object"]
    for mode in modes:
        header += [f"failures per run, {MODE_TITLES[mode]}", f"success, {MODE_TITLES[mode]}"]
    return table(header, rows)


def _layout_name(seed: int) -> str:
    return "own" if seed < 0 else str(seed)


def layout_label(seed: int) -> str:
    """``"layout 1003"``, or ``"the scenario's own layout"`` for -1."""
    return "the scenario's own layout" if seed < 0 else f"layout {seed}"


def _per_layout(doc: BenchmarkDocument) -> list[str]:
    modes = list(doc.modes)
    rows = []
    for entry in doc.layouts:
        row = [_layout_name(entry.layout_seed)]
        for mode in modes:
            figures = entry.modes.get(mode)
            row += (
                [str(figures.runs), num(figures.failures_per_run), pct(figures.success_rate)]
                if figures
                else ["0", "-", "-"]
            )
        rows.append(row)
    header = ["layout seed (own: the scenario's)"]
    for mode in modes:
        header += [f"runs {MODE_TITLES[mode]}", "failures per run", "success"]
    return table(header, rows)


def _run_list(runs: Sequence[ScenarioRun], order_len: int) -> list[str]:
    rows = [
        [
            MODE_TITLES.get(r.mode, r.mode),
            str(r.index + 1),
            _layout_name(r.layout_seed),
            str(r.seed),
            f"{r.delivered} of {order_len}",
            str(r.failures),
            num(r.runtime, 1),
            num(r.wall_time, 1),
            num(r.plan_wall_time, 1),
            "; ".join(
                note
                for note in (
                    r.error or ("" if r.delivered == order_len else r.message),
                    f"system error, repeated {len(r.retried)}×" if r.retried else "",
                )
                if note
            ),
        ]
        for r in runs
    ]
    header = [
        "mode",
        "run",
        "layout",
        "seed",
        "delivered",
        "failures",
        "runtime (s, sim.)",
        "wall (s)",
        "goal wall (s)",
        "note",
    ]
    return table(header, rows)


def markdown_tables(doc: BenchmarkDocument) -> str:
    """The tables of a benchmark document: the comparison, Tables IV–VII, per object, failure
    types, per layout and every scenario run."""
    order = doc.object_order
    out: list[str] = []
    if WITHOUT in doc.modes and WITH in doc.modes:
        out += ["### With vs without projection (Fig. 5), 95 % bootstrap intervals", "", *_comparison(doc), ""]
    numbers = {WITHOUT: ("V", "IV"), WITH: ("VII", "VI")}
    for mode, figures in doc.modes.items():
        averaged, single = numbers[mode]
        n = figures.runs
        out += [
            f"### Averaged over {n} scenario run{'s' if n != 1 else ''} {MODE_TITLES[mode]} (Table {averaged})",
            "",
            *_averaged_table(figures, mode == WITH),
            "",
        ]
        first = next((r for r in doc.runs if r.mode == mode), None)
        if first is not None:
            out += [
                f"### One scenario run {MODE_TITLES[mode]}: run {first.index + 1}, "
                f"{layout_label(first.layout_seed)}, seed {first.seed} (Table {single})",
                "",
                *_single_run_table(first, order, mode == WITH),
                "",
            ]
    if doc.modes:
        out += ["### Per object, 95 % bootstrap intervals", "", *_per_object(doc), ""]
    out += ["### Failure types", "", *_failure_types(doc), ""]
    if doc.layouts:
        out += ["### Per layout", "", *_per_layout(doc), ""]
    out += ["### Every scenario run", "", *_run_list(doc.runs, len(order))]
    return "\n".join(out) + "\n"
