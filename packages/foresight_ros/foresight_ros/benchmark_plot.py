"""The benchmark's plot (the paper's Fig. 5), rendered from a benchmark document, with 95 % error bars."""

from __future__ import annotations

import math
from pathlib import Path

from .benchmark_document import BenchmarkDocument
from .benchmark_figures import MODE_TITLES, WITH, WITHOUT, Figures

__all__ = ["plot_comparison"]


def _error(figures: Figures, key: str, scale: float) -> tuple[float, float]:
    """(below, above) the estimate of the interval of figure ``key``, scaled; (0, 0) without a finite one."""
    interval = figures.intervals.get(key)
    if interval is None or math.isinf(interval.low) or math.isinf(interval.high):
        return (0.0, 0.0)
    value = float(getattr(figures, key))
    return (max(0.0, (value - interval.low) * scale), max(0.0, (interval.high - value) * scale))


def plot_comparison(doc: BenchmarkDocument, path: Path) -> Path:
    """Fig. 5: success rate and failures per run, per object and in total, for each mode, each bar
    with its 95 % bootstrap interval; a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = list(doc.modes)
    if not modes:
        raise ValueError("the document has no mode to plot")
    names = [*doc.modes[modes[0]].objects, "total"]
    colors = {WITHOUT: "#c44e52", WITH: "#4c72b0"}
    width = 0.8 / len(modes)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    panels = (("success_rate", "Success rate (%)", 100.0), ("failures_per_run", "Failures per run", 1.0))
    for ax, (key, label, scale) in zip(axes, panels, strict=True):
        for i, mode in enumerate(modes):
            figures = [doc.modes[mode].objects[o] for o in names[:-1]] + [doc.modes[mode].total]
            values = [float(getattr(f, key)) * scale for f in figures]
            errors = [_error(f, key, scale) for f in figures]
            yerr = [[e[0] for e in errors], [e[1] for e in errors]]
            xs = [x + (i - (len(modes) - 1) / 2) * width for x in range(len(names))]
            bars = ax.bar(
                xs, values, width, yerr=yerr, capsize=3, label=MODE_TITLES[mode], color=colors[mode], ecolor="#333333"
            )
            # inside the bars, so the error bars stay readable
            ax.bar_label(
                bars, fmt="%.0f" if key == "success_rate" else "%.1f", fontsize=7, label_type="center", color="white"
            )
        ax.set_xticks(range(len(names)), names)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
        if key == "success_rate":
            ax.set_ylim(0, 110)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncols=len(modes), fontsize=9, frameon=False)
    runs = " / ".join(f"{f.runs} run{'s' if f.runs != 1 else ''} {MODE_TITLES[m]}" for m, f in doc.modes.items())
    fig.suptitle(f"{doc.info.scenario or 'scenario'}: {runs} (error bars: 95 % bootstrap intervals)", x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
