"""Benchmark figures and reports (no ROS): scenario-run rows in, the paper's Tables IV–VII and Fig. 5 out.

The benchmark CLI (:mod:`foresight_ros.cli.benchmark`) collects one :class:`ScenarioRun` per
scenario run; :func:`benchmark_document` turns them into the JSON document (every figure plus the
raw rows), and the Markdown tables and the plot are rendered from that document only, so a
saved JSON file can be rendered again.
"""

from __future__ import annotations

import os
import platform
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "MODES",
    "MODE_TITLES",
    "ObjectRow",
    "ScenarioRun",
    "aggregate",
    "benchmark_document",
    "distribution",
    "machine_info",
    "markdown_tables",
    "plot_comparison",
    "reaggregate",
    "results_markdown",
    "runs_from_document",
]

WITHOUT = "without_projection"
WITH = "with_projection"
MODES = (WITHOUT, WITH)
MODE_TITLES = {WITHOUT: "without projection", WITH: "with projection"}

MANIPULATION_PREFIXES = ("manipulation-", "gripper-")
"""Failure types the paper's Fig. 5 counts as manipulation failures (reaching, grasping, placing)."""

FAILURE_RATIO_TARGET = 20.0
SUCCESS_TARGET = 0.99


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


@dataclass(frozen=True)
class ScenarioRun:
    """One run of the whole scenario in one mode; ``error`` is set when the system itself failed."""

    mode: str
    index: int
    seed: int
    objects: tuple[ObjectRow, ...]
    wall_time: float = 0.0
    """Wall-clock seconds of the whole scenario run, node start and stop included."""
    message: str = ""
    error: str = ""
    plan_wall_time: float = 0.0
    """Wall-clock seconds the executive spent on the goal(s)."""
    retried: tuple[str, ...] = ()
    """System errors of earlier attempts of this run, discarded and repeated on fresh nodes."""

    @property
    def delivered(self) -> int:
        """Objects delivered in this run."""
        return sum(1 for o in self.objects if o.success)

    @property
    def failures(self) -> int:
        """Failures in the real task tree over all objects of this run."""
        return sum(o.failures for o in self.objects)

    @property
    def runtime(self) -> float:
        """Simulated robot seconds of this run."""
        return sum(o.execution_time for o in self.objects)


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def distribution(counts: Mapping[str, int]) -> str:
    """``{"left": 7, "right": 3}`` as ``"left 7 / right 3"`` (most used first); ``"-"`` when empty."""
    items = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
    return " / ".join(f"{name} {n}" for name, n in items) or "-"


def _is_manipulation(failure_type: str) -> bool:
    return failure_type.startswith(MANIPULATION_PREFIXES)


def _figures(rows: Sequence[ObjectRow], runs: int, slots: int) -> dict[str, Any]:
    """Figures over ``rows``; ``slots`` is how many deliveries were due (runs × objects)."""
    failures = sum(r.failures for r in rows)
    manipulation = sum(1 for r in rows for t in r.failure_types if _is_manipulation(t))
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


def aggregate(runs: Sequence[ScenarioRun], object_order: Sequence[str]) -> dict[str, Any]:
    """The figures of one mode: ``runs``, ``total`` and ``objects`` (type → same keys as ``total``).

    Every run is due to deliver every object of ``object_order`` (a type may repeat); an object a
    run did not get to (a system error) counts as not delivered. ``runtime_s`` is simulated robot time: per scenario
    run in ``total``, the mean per attempt in ``objects``; projection and inference times are means
    per object attempt.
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
    total |= {
        "runtime_s": _mean(runtimes),
        "runtime_min_s": min(runtimes),
        "runtime_max_s": max(runtimes),
        "failures_per_object": total["failures_per_run"] / len(object_order) if object_order else 0.0,
        "projection_time_per_run_s": sum(r.projection_time for r in rows) / n,
        "inference_time_per_run_s": sum(r.inference_time for r in rows) / n,
    }
    objects: dict[str, Any] = {}
    for object_type in order:
        mine = [o for o in rows if o.object_type == object_type]
        times = [o.execution_time for o in mine]
        objects[object_type] = _figures(mine, n, n * due[object_type]) | {
            "runtime_s": _mean(times),
            "runtime_min_s": min(times, default=0.0),
            "runtime_max_s": max(times, default=0.0),
        }
    return {
        "runs": n,
        "seeds": [r.seed for r in runs],
        "errors": [{"run": r.index + 1, "seed": r.seed, "error": r.error} for r in runs if r.error],
        "repeated": [{"run": r.index + 1, "seed": r.seed, "errors": list(r.retried)} for r in runs if r.retried],
        "wall_time_s": sum(r.wall_time for r in runs),
        "plan_wall_time_s": sum(r.plan_wall_time for r in runs),
        "total": total,
        "objects": objects,
    }


def benchmark_document(
    runs: Iterable[ScenarioRun], object_order: Sequence[str], wall_time: float, **info: Any
) -> dict[str, Any]:
    """The JSON document: one :func:`aggregate` per mode that has runs, ``wall_time_s``, ``info``
    (command, machine, ...) and ``raw`` (every scenario run with its object rows)."""
    runs = list(runs)
    doc: dict[str, Any] = {}
    for mode in MODES:
        mine = [r for r in runs if r.mode == mode]
        if mine:
            doc[mode] = aggregate(mine, object_order)
    doc["wall_time_s"] = wall_time
    doc["object_order"] = list(object_order)
    doc.update(info)
    doc["raw"] = [asdict(r) for r in runs]
    return doc


def reaggregate(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The document computed again from its raw rows (e.g. after a figure was added); the rest is kept."""
    info = {k: v for k, v in doc.items() if k not in (*MODES, "wall_time_s", "object_order", "raw")}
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


# --- Markdown ------------------------------------------------------------------------------


def _pct(x: float) -> str:
    value = 100.0 * x
    return f"{value:.0f}%" if abs(value - round(value)) < 0.05 else f"{value:.1f}%"


def _num(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def _k_of_n(k: int, n: int) -> str:
    return f"{k} of {n}" if n else "off"


def _averaged_table(figures: Mapping[str, Any], projection: bool) -> list[str]:
    """Table V / VII: figures averaged over the runs of one mode, per object, total and per object."""
    objects: Mapping[str, Any] = figures["objects"]
    total = figures["total"]
    names = list(objects)
    per_obj = len(names) or 1

    def row(label: str, cell: Callable[[Mapping[str, Any]], str], total_cell: str, per_obj_cell: str) -> list[str]:
        return [label, *(cell(objects[o]) for o in names), total_cell, per_obj_cell]

    rows = [
        row(
            "Num. fail. (per run)",
            lambda f: _num(f["failures_per_run"]),
            _num(total["failures_per_run"]),
            _num(total["failures_per_object"]),
        ),
        row(
            "Success rate",
            lambda f: _pct(f["success_rate"]),
            _pct(total["success_rate"]),
            _pct(total["success_rate"]),
        ),
        row(
            "Runtime (s, simulated)",
            lambda f: _num(f["runtime_s"], 1),
            _num(total["runtime_s"], 1),
            _num(total["runtime_s"] / per_obj, 1),
        ),
        row("Arm used", lambda f: distribution(f["arms"]), distribution(total["arms"]), ""),
        row("Grasp used", lambda f: distribution(f["grasps"]), "", ""),
    ]
    if projection:
        rows += [
            row(
                "Proj. success",
                lambda f: _k_of_n(f["projection_successes"], f["projection_runs"]),
                _k_of_n(total["projection_successes"], total["projection_runs"]),
                "",
            ),
            row(
                "Proj. time (s)",
                lambda f: _num(f["projection_time_s"]),
                _num(total["projection_time_per_run_s"]),
                _num(total["projection_time_s"]),
            ),
            row(
                "Infer. time (s)",
                lambda f: _num(f["inference_time_s"], 4),
                _num(total["inference_time_per_run_s"], 4),
                _num(total["inference_time_s"], 4),
            ),
        ]
    return _table(["Object", *names, "Total", "Per obj."], rows)


def _single_run_table(run: ScenarioRun, object_order: Sequence[str], projection: bool) -> list[str]:
    """Table IV / VI: one scenario run, per object and in total."""
    cells = list(run.objects)  # in the order they were transported
    names = [c.object_type for c in cells]
    rows: list[list[str]] = []
    if projection:
        rows += [
            ["Proj. time (s)", *(_num(c.projection_time) for c in cells), _num(sum(c.projection_time for c in cells))],
            [
                "Infer. time (s)",
                *(_num(c.inference_time, 4) for c in cells),
                _num(sum(c.inference_time for c in cells), 4),
            ],
        ]
    rows += [
        ["Runtime (s, simulated)", *(_num(c.execution_time, 1) for c in cells), _num(run.runtime, 1)],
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
    return _table(["Object", *names, "Total"], rows)


def _ratio(without: float, with_: float) -> str:
    if with_ == 0:
        return "∞ (no failures with projection)" if without > 0 else "- (no failures at all)"
    return f"{without / with_:.1f}×"


def _comparison(doc: Mapping[str, Any]) -> list[str]:
    """Fig. 5 in numbers, and the targets of DESIGN §8 checked against them."""
    off, on = doc[WITHOUT]["total"], doc[WITH]["total"]
    rows = [
        ["Failures per run", _num(off["failures_per_run"]), _num(on["failures_per_run"])],
        [
            "Manipulation failures per run (Fig. 5 of the paper)",
            _num(off["manipulation_failures_per_run"]),
            _num(on["manipulation_failures_per_run"]),
        ],
        ["Failures per object", _num(off["failures_per_object"]), _num(on["failures_per_object"])],
        ["Success rate", _pct(off["success_rate"]), _pct(on["success_rate"])],
        ["Objects delivered", f"{off['delivered']} of {off['due']}", f"{on['delivered']} of {on['due']}"],
        [
            "Runtime per scenario run (s, simulated)",
            f"{_num(off['runtime_s'], 1)} ({_num(off['runtime_min_s'], 1)}–{_num(off['runtime_max_s'], 1)})",
            f"{_num(on['runtime_s'], 1)} ({_num(on['runtime_min_s'], 1)}–{_num(on['runtime_max_s'], 1)})",
        ],
        ["Projection time per object (s, wall)", _num(off["projection_time_s"]), _num(on["projection_time_s"])],
        ["Inference time per object (s, wall)", _num(off["inference_time_s"], 4), _num(on["inference_time_s"], 4)],
        [
            "Wall time of the mode (s)",
            _num(doc[WITHOUT]["wall_time_s"], 1),
            _num(doc[WITH]["wall_time_s"], 1),
        ],
        [
            "… of it in the executive's goals (s)",
            _num(doc[WITHOUT].get("plan_wall_time_s", 0.0), 1),
            _num(doc[WITH].get("plan_wall_time_s", 0.0), 1),
        ],
    ]
    lines = _table(["", MODE_TITLES[WITHOUT], MODE_TITLES[WITH]], rows)
    lines += [
        "",
        f"Failures per run, without / with projection: {_ratio(off['failures_per_run'], on['failures_per_run'])}; "
        "manipulation failures only: "
        f"{_ratio(off['manipulation_failures_per_run'], on['manipulation_failures_per_run'])}.",
    ]
    ratio = off["failures_per_run"] / on["failures_per_run"] if on["failures_per_run"] else float("inf")
    fewer = off["failures_per_run"] > 0 and ratio >= FAILURE_RATIO_TARGET
    faster = on["runtime_s"] < off["runtime_s"]
    checks = [
        [
            f"≥ {FAILURE_RATIO_TARGET:.0f}× fewer failures per run with projection",
            _ratio(off["failures_per_run"], on["failures_per_run"]),
            "met" if fewer else "missed",
        ],
        [
            f"success ≥ {_pct(SUCCESS_TARGET)} with projection",
            _pct(on["success_rate"]),
            "met" if on["success_rate"] >= SUCCESS_TARGET else "missed",
        ],
        [
            "simulated runtime lower with projection",
            f"{_num(on['runtime_s'], 1)} s vs {_num(off['runtime_s'], 1)} s",
            "met" if faster else "missed",
        ],
    ]
    return [*lines, "", "Targets (DESIGN §8):", "", *_table(["target", "measured", ""], checks)]


def _failure_types(doc: Mapping[str, Any]) -> list[str]:
    modes = [m for m in MODES if m in doc]
    kinds = sorted({k for m in modes for k in doc[m]["total"]["failure_types"]})
    if not kinds:
        return ["No failures in any run."]
    rows = [
        [kind, *(_num(doc[m]["total"]["failure_types"].get(kind, 0) / doc[m]["runs"]) for m in modes)] for kind in kinds
    ]
    return _table(["failure type (per run)", *(MODE_TITLES[m] for m in modes)], rows)


def _run_list(runs: Sequence[ScenarioRun], order_len: int) -> list[str]:
    rows = [
        [
            MODE_TITLES.get(r.mode, r.mode),
            str(r.index + 1),
            str(r.seed),
            f"{r.delivered} of {order_len}",
            str(r.failures),
            _num(r.runtime, 1),
            _num(r.wall_time, 1),
            _num(r.plan_wall_time, 1),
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
    header = ["mode", "run", "seed", "delivered", "failures", "runtime (s, sim.)", "wall (s)", "goal wall (s)", "note"]
    return _table(header, rows)


def markdown_tables(doc: Mapping[str, Any]) -> str:
    """The tables of a :func:`benchmark_document`: Tables IV–VII, the comparison, failure types, runs."""
    order = list(doc.get("object_order", []))
    runs = runs_from_document(doc)
    out: list[str] = []
    if WITHOUT in doc and WITH in doc:
        out += ["### With vs without projection (Fig. 5)", "", *_comparison(doc), ""]
    numbers = {WITHOUT: ("V", "IV"), WITH: ("VII", "VI")}
    for mode in MODES:
        if mode not in doc:
            continue
        averaged, single = numbers[mode]
        n = doc[mode]["runs"]
        out += [
            f"### Averaged over {n} scenario run{'s' if n != 1 else ''} {MODE_TITLES[mode]} (Table {averaged})",
            "",
            *_averaged_table(doc[mode], mode == WITH),
            "",
        ]
        first = next((r for r in runs if r.mode == mode), None)
        if first is not None:
            out += [
                f"### One scenario run {MODE_TITLES[mode]}: run 1, seed {first.seed} (Table {single})",
                "",
                *_single_run_table(first, order, mode == WITH),
                "",
            ]
    out += [
        "### Failure types",
        "",
        *_failure_types(doc),
        "",
        "### Every scenario run",
        "",
        *_run_list(runs, len(order)),
    ]
    return "\n".join(out) + "\n"


def results_markdown(doc: Mapping[str, Any], plot_name: str | None) -> str:
    """``docs/results.md``: what was run where, the plot (a path relative to the Markdown file) and the tables."""
    machine = doc.get("machine", {})
    modes = [m for m in MODES if m in doc]
    runs = ", ".join(f"{doc[m]['runs']} {MODE_TITLES[m]}" for m in modes)
    lines = [
        "# Breakfast benchmark: with and without projection",
        "",
        "Reproduces the evaluation of the paper's Section VI (Tables IV–VII, Fig. 5) on the reality stand-in "
        "(the `pr2_motion` node and its noise). Generated by `scripts/benchmark`; do not edit by hand.",
        "",
        f"- Command: `{doc.get('command', '?')}`",
        f"- Date: {doc.get('date', '?')}",
        f"- Commit: {doc.get('commit', '?')}",
        f"- Machine: {machine.get('cpu_count', '?')} CPUs ({machine.get('cpu_model', '?')}), "
        f"Python {machine.get('python', '?')}, {machine.get('platform', '?')}",
        f"- Scenario: `{doc.get('scenario', '?')}`; objects in order {', '.join(doc.get('object_order', []))}",
        f"- Scenario runs: {runs}; seeds {_seeds(doc)}; {doc.get('projection_runs', '?')} projection runs per "
        f"object on {doc.get('workers', '?')} projection worker(s)",
        f"- Wall time: {doc.get('wall_time_s', 0.0):.1f} s for the whole benchmark",
        "",
        "How it is measured: every scenario run starts a fresh set of nodes (the reality stand-in has no reset) "
        "with seed S+i for run i, the same seeds in both modes; without projection the executive runs with "
        "`projection_runs` 0. *Failures* are the failures in the real task tree while transporting an object "
        "(each one a backtrack of the robot); *runtime* is the simulated robot time; projection and inference "
        "times are wall-clock seconds of the executive per object; *proj. success* counts the successful "
        "projection runs; arm and grasp are those the real execution used (a count over the runs).",
        "",
    ]
    errors = [(m, e) for m in modes for e in doc[m].get("errors", [])]
    if errors:
        lines += ["**System errors** (objects not attempted count as not delivered):", ""]
        lines += [f"- {MODE_TITLES[m]}, run {e['run']} (seed {e['seed']}): {e['error']}" for m, e in errors]
        lines.append("")
    repeated = [(m, e) for m in modes for e in doc[m].get("repeated", [])]
    if repeated:
        lines += ["Scenario runs repeated on fresh nodes with the same seed after a system error (not counted):", ""]
        lines += [
            f"- {MODE_TITLES[m]}, run {e['run']} (seed {e['seed']}): {'; '.join(e['errors'])}" for m, e in repeated
        ]
        lines.append("")
    if plot_name:
        lines += [f"![Success rate and failures per run, with and without projection]({plot_name})", ""]
    return "\n".join(lines) + "\n" + markdown_tables(doc)


def _seeds(doc: Mapping[str, Any]) -> str:
    seeds = sorted({s for m in MODES if m in doc for s in doc[m]["seeds"]})
    if seeds and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}–{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])
    return ", ".join(map(str, seeds))


# --- plot ----------------------------------------------------------------------------------


def plot_comparison(doc: Mapping[str, Any], path: Path) -> Path:
    """Fig. 5: success rate and failures per run, per object and in total, for each mode; a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = [m for m in MODES if m in doc]
    if not modes:
        raise ValueError("the document has no mode to plot")
    names = [*doc[modes[0]]["objects"], "total"]
    colors = {WITHOUT: "#c44e52", WITH: "#4c72b0"}
    width = 0.8 / len(modes)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    panels = (("success_rate", "Success rate (%)", 100.0), ("failures_per_run", "Failures per run", 1.0))
    for ax, (key, label, scale) in zip(axes, panels, strict=True):
        for i, mode in enumerate(modes):
            values = [doc[mode]["objects"][o][key] * scale for o in names[:-1]] + [doc[mode]["total"][key] * scale]
            xs = [x + (i - (len(modes) - 1) / 2) * width for x in range(len(names))]
            bars = ax.bar(xs, values, width, label=MODE_TITLES[mode], color=colors[mode])
            ax.bar_label(bars, fmt="%.0f" if key == "success_rate" else "%.1f", fontsize=7, padding=1)
        ax.set_xticks(range(len(names)), names)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
        if key == "success_rate":
            ax.set_ylim(0, 110)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper right", ncols=len(modes), fontsize=9, frameon=False)
    runs = " / ".join(f"{doc[m]['runs']} run{'s' if doc[m]['runs'] != 1 else ''} {MODE_TITLES[m]}" for m in modes)
    fig.suptitle(f"{doc.get('scenario', 'scenario')}: {runs}", x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --- machine -------------------------------------------------------------------------------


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
