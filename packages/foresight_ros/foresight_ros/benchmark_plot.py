"""The benchmark's plot (the paper's Fig. 5), rendered from a benchmark document, with 95 % error bars."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .benchmark_figures import MODE_TITLES, MODES, WITH, WITHOUT

__all__ = ["plot_comparison"]


def _error(figures: Mapping[str, Any], key: str, scale: float) -> tuple[float, float]:
    """(below, above) the estimate of ``figures[key]``'s interval, scaled; (0, 0) without one."""
    interval = figures.get("intervals", {}).get(key)
    if not interval or interval["low"] is None or interval["high"] is None:
        return (0.0, 0.0)
    value = figures[key]
    return (max(0.0, (value - interval["low"]) * scale), max(0.0, (interval["high"] - value) * scale))


def plot_comparison(doc: Mapping[str, Any], path: Path) -> Path:
    """Fig. 5: success rate and failures per run, per object and in total, for each mode, each bar
    with its 95 % bootstrap interval; a PNG at ``path``."""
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
            figures = [doc[mode]["objects"][o] for o in names[:-1]] + [doc[mode]["total"]]
            values = [f[key] * scale for f in figures]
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
    runs = " / ".join(f"{doc[m]['runs']} run{'s' if doc[m]['runs'] != 1 else ''} {MODE_TITLES[m]}" for m in modes)
    fig.suptitle(f"{doc.get('scenario', 'scenario')}: {runs} (error bars: 95 % bootstrap intervals)", x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
