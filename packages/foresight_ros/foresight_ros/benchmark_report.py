"""``docs/results.md`` (no ROS): what was run how and where, the protocol, the targets of DESIGN §8,
the tables of :mod:`foresight_ros.benchmark_tables` and the ablation table.

Everything is rendered from benchmark documents (:func:`foresight_ros.benchmark_figures.benchmark_document`)
and the ablation document, so saved JSON files render the same page again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from typing import Any

from .benchmark_figures import MODE_TITLES, MODES, WITH, WITHOUT, runs_from_document
from .benchmark_projection_modes import mode_figures, projection_modes_table
from .benchmark_stats import Interval
from .benchmark_tables import fmt_interval, fmt_ratio, markdown_tables, num, pct, table

__all__ = [
    "FAILURE_RATIO_TARGET",
    "REALITY_MODES",
    "SUCCESS_TARGET",
    "WALL_TARGET",
    "ablation_table",
    "protocol_text",
    "results_markdown",
    "targets_table",
]

FAILURE_RATIO_TARGET = 10.0
"""DESIGN §8: failures per run with projection at least this many times fewer than without."""
SUCCESS_TARGET = 0.99
WALL_TARGET = (30, 600.0)
"""DESIGN §8: 30 + 30 scenario runs in at most 600 s wall time."""

REALITY_MODES = {
    "ideal": "reality is the robot's own model: no noise and no mismatch (projection should predict it exactly)",
    "noise": "the robot's own model plus Gaussian noise of motion and perception (the earlier benchmarks' reality)",
    "mismatch": "noise plus the ways a real kitchen differs from the robot's model: every furniture piece displaced "
    "from the map, a localization estimate off the true base pose, arm-control error, perception flips that "
    "persist for a viewpoint",
}

_ORDERS = {
    "sampled": "the rules yield arm and grasp candidates in a seeded random order (the paper's baseline: the robot "
    "samples an arm and a grasp), in both modes; projection samples from the same generators",
    "fixed": "the rules yield arm and grasp candidates in their fixed order (left arm and the first grasp first), in "
    "both modes — an ablation, not the paper's baseline",
}


def _status(estimate: float | None, low: float | None, target: float) -> str:
    est = float("inf") if estimate is None else estimate
    lo = float("inf") if low is None else low
    if lo >= target:
        return "met (the whole interval)"
    if est >= target:
        return "met by the estimate; the interval reaches below the target"
    return "missed"


def _times_interval(r: Interval) -> str:
    def t(x: float) -> str:
        return "∞" if math.isinf(x) else f"{x:.1f}×"

    return f"{t(r.estimate)} [{t(r.low)}, {t(r.high)}]"


def targets_table(doc: Mapping[str, Any], projection_modes: Mapping[str, Mapping[str, Any]] | None = None) -> list[str]:
    """The targets of DESIGN §8 (and issue 14's with a robust run) against the measured figures, each met or missed."""
    off, on = doc[WITHOUT]["total"], doc[WITH]["total"]
    rows = []
    ratio = doc.get("comparison", {}).get("failure_ratio")
    rows.append(
        [
            f"≥ {FAILURE_RATIO_TARGET:.0f}× fewer failures per run with projection",
            fmt_ratio(ratio),
            _status(ratio["estimate"], ratio["low"], FAILURE_RATIO_TARGET) if ratio else "not measured",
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
        for label, key, target in (
            (
                f"robust projection ≥ {FAILURE_RATIO_TARGET:.0f}× fewer failures per run than none",
                "none",
                FAILURE_RATIO_TARGET,
            ),
            ("robust projection ≥ 2× fewer failures than the paper's projection", "paper", 2.0),
        ):
            r = figures[key]
            rows.append([label, _times_interval(r), _status(r.estimate, r.low, target)])
        s = figures["success"]
        rows.append(
            [
                f"success ≥ {pct(SUCCESS_TARGET)} with robust projection",
                f"{pct(s.estimate)} [{pct(s.low)}, {pct(s.high)}]",
                _status(s.estimate, s.low, SUCCESS_TARGET),
            ]
        )
    success = on.get("intervals", {}).get("success_rate")
    rows.append(
        [
            f"success ≥ {pct(SUCCESS_TARGET)} with projection",
            fmt_interval(success, pct) if success else pct(on["success_rate"]),
            _status(on["success_rate"], success["low"] if success else on["success_rate"], SUCCESS_TARGET),
        ]
    )
    rows.append(
        [
            "simulated runtime lower with projection",
            f"{num(on['runtime_s'], 1)} s vs {num(off['runtime_s'], 1)} s per scenario run",
            "met" if on["runtime_s"] < off["runtime_s"] else "missed",
        ]
    )
    runs, limit = WALL_TARGET
    n = min(doc[WITHOUT]["runs"], doc[WITH]["runs"])
    wall = doc.get("wall_time_s", 0.0)
    measured = f"{num(wall, 1)} s for {doc[WITHOUT]['runs']} + {doc[WITH]['runs']} runs"
    rows.append(
        [
            f"{runs} + {runs} scenario runs in ≤ {limit / 60:.0f} min",
            measured,
            ("met" if wall <= limit else "missed") if n >= runs else f"not measured (fewer than {runs} runs per mode)",
        ]
    )
    return table(["target (DESIGN §8)", "measured (95 % interval)", ""], rows)


def _seed_range(seeds: Sequence[int]) -> str:
    values = sorted(set(seeds))
    if not values:
        return "none"
    if values == list(range(values[0], values[-1] + 1)):
        return f"{values[0]}–{values[-1]}" if len(values) > 1 else str(values[0])
    return ", ".join(map(str, values))


def _layouts(seeds: Sequence[int]) -> str:
    random = sorted({s for s in seeds if s >= 0})
    own = any(s < 0 for s in seeds)
    parts = [f"{len(random)} random layouts (layout seeds {_seed_range(random)})"] if random else []
    if own:
        parts.append("the scenario's own layout")
    return " and ".join(parts) or "none"


def _overlap(doc: Mapping[str, Any]) -> list[tuple[int, int]]:
    """The reported (layout seed, seed) pairs that the tuning used."""
    tuning = doc.get("protocol", {}).get("tuning")
    if not tuning or tuning.get("scenario") != doc.get("scenario"):
        return []
    used = {(ls, s) for ls in tuning.get("layout_seeds", []) for s in tuning.get("seeds", [])}
    return sorted({r.pair for r in runs_from_document(doc)} & used)


def _magnitude(name: str, value: float) -> str:
    if "yaw" in name or "angle" in name:
        return f"{math.degrees(value):.3g}°"
    if "probability" in name:
        return f"{value:g}"
    if "joint" in name:
        return f"{value:g} rad"
    return f"{value * 100:.3g} cm"


def _magnitudes(values: Mapping[str, float]) -> str:
    """``{"mismatch.joint_sigma": 0.003, ...}`` as ``"mismatch: joint_sigma 0.003 rad, ..."``."""
    parts: dict[str, list[str]] = {}
    for key, value in values.items():
        part, _, name = key.rpartition(".")
        parts.setdefault(part, []).append(f"{name} {_magnitude(name, value)}")
    return "; ".join(f"{part}: {', '.join(items)}" if part else ", ".join(items) for part, items in parts.items())


def protocol_text(doc: Mapping[str, Any]) -> list[str]:
    """The protocol a reader needs to judge the numbers, as Markdown lines."""
    protocol = doc.get("protocol", {})
    runs = runs_from_document(doc)
    reality = protocol.get("reality", "?")
    order = protocol.get("candidate_order", "?")
    margin = protocol.get("reach_margin_m")
    default = protocol.get("reach_margin_default_m")
    magnitudes = protocol.get("reality_parameters", {})
    lines = [
        "## Protocol",
        "",
        "- **One node set serves every scenario run.** Before each run the benchmark resets the reality stand-in "
        "(`/reality/reset`: layout, seed, reality mode; the clock restarts), the perception stub (`/perception/reset`: "
        "seed + 1) and the executive (`/executive/reset`: seed; its belief is cleared), then sends one SetTable goal; "
        "without projection the goal has `projection_runs` 0. Both modes run the same (layout, seed) pairs, "
        "interleaved per pair (without, then with), so the machine's load falls on both alike.",
        f"- **Baseline:** {_ORDERS.get(order, order)}. Base poses are sampled from the costmaps in both modes.",
        "- **Equal retry budgets:** both modes run under the same CRAM retry counters (DESIGN §5); a real run with "
        "projected parameters has the counters the baseline has, and relaxing constraints after a failed "
        "prediction continues them.",
        f"- **Reality `{reality}`:** {REALITY_MODES.get(reality, reality)}. Magnitudes: "
        + (_magnitudes(magnitudes) + "; " if magnitudes else "")
        + "see [`packages/foresight_world/README.md`](../packages/foresight_world/README.md). All of it is drawn "
        "from the run's seed.",
    ]
    if margin is not None:
        lines.append(
            f"- **Reach margin** of the projection worlds: {margin * 100:.1f} cm"
            + (" (off)" if margin == 0 else "")
            + (f"; the workers' default is {default * 100:.1f} cm" if default is not None and default != margin else "")
            + " — a projected waypoint must also be reachable with the base that much farther away."
        )
    tuning = protocol.get("tuning")
    if tuning:
        lines.append(
            f"- **Tuning** ({tuning.get('what', 'parameters')}) used the `{tuning.get('scenario')}` scenario's own "
            f"layout with seeds {_seed_range(tuning.get('seeds', []))}."
        )
    lines.append(
        f"- **Reported:** {_layouts([r.layout_seed for r in runs])}, seeds {_seed_range([r.seed for r in runs])}; "
        f"run i uses layout i mod N and seed S + i."
    )
    overlap = _overlap(doc)
    if overlap:
        lines.append(
            f"- **Warning:** {len(overlap)} reported (layout, seed) pair(s) were used for tuning; these numbers are "
            "not a held-out result."
        )
    elif tuning:
        lines.append("- No reported (layout, seed) pair was used for tuning.")
    restarts = protocol.get("restarts", [])
    lines.append(f"- **Node restarts after a system error:** {len(restarts)}.")
    lines += [
        f"  - {MODE_TITLES.get(r.get('mode', ''), r.get('mode', ''))}, run {r.get('run')} (layout "
        f"{r.get('layout_seed')}, seed {r.get('seed')}): {r.get('reason')}"
        for r in restarts
    ]
    lines += [
        "",
        "*Failures* are the failures in the real task tree while transporting an object (each one a backtrack of "
        "the robot); *runtime* is the simulated robot time; projection and inference times are wall-clock seconds "
        "of the executive per object; *proj. success* counts the successful projection runs; arm and grasp are "
        "those the real execution used. Intervals are 95 % percentile-bootstrap intervals (10 000 resamples of the "
        "scenario runs, fixed seed); the without/with ratio resamples the (layout, seed) pairs.",
        "",
    ]
    return lines


def _comparable(doc: Mapping[str, Any], mode: str) -> dict[tuple[int, int], list[dict[str, Any]]]:
    """A mode's object rows per (layout, seed) pair without the wall-clock fields: what must repeat
    for the same pair (the simulated time to a µs; its float sums differ in the last digits)."""
    rows = {}
    for run in runs_from_document(doc):
        if run.mode == mode:
            rows[run.pair] = [
                {
                    k: round(v, 6) if k == "execution_time" else v
                    for k, v in o.items()
                    if k not in ("projection_time", "inference_time")
                }
                for o in asdict(run)["objects"]
            ]
    return rows


def _same_rows(a: Mapping[str, Any], b: Mapping[str, Any]) -> tuple[int, int]:
    """(scenario runs with identical rows, scenario runs of the same pair and mode in both documents)."""
    same = common = 0
    for mode in MODES:
        mine, theirs = _comparable(a, mode), _comparable(b, mode)
        for pair in mine.keys() & theirs.keys():
            common += 1
            same += mine[pair] == theirs[pair]
    return same, common


def ablation_table(ablations: Mapping[str, Any]) -> list[str]:
    """The ablation section: one row per variant, both modes with their intervals."""
    variants = ablations.get("variants", [])
    if not variants:
        return []
    rows = []
    for variant in variants:
        doc = variant["document"]
        if WITHOUT not in doc or WITH not in doc:
            continue
        off, on = doc[WITHOUT]["total"], doc[WITH]["total"]
        margin = variant.get("reach_margin_m")
        rows.append(
            [
                variant["title"],
                variant.get("reality", "?"),
                "-" if margin is None else f"{margin * 100:.1f} cm",
                variant.get("candidate_order", "?"),
                fmt_interval(off["intervals"]["failures_per_run"]),
                fmt_interval(on["intervals"]["failures_per_run"]),
                fmt_ratio(doc.get("comparison", {}).get("failure_ratio")),
                fmt_interval(off["intervals"]["success_rate"], pct),
                fmt_interval(on["intervals"]["success_rate"], pct),
                str(len(doc.get("protocol", {}).get("restarts", []))),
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
    first = variants[0]["document"]
    runs = {m: first[m]["runs"] for m in MODES if m in first}
    lines = [
        "## Ablations",
        "",
        f"Generated by `{ablations.get('command', '?')}` at {ablations.get('commit', '?')} on "
        f"{ablations.get('date', '?')}; wall time {num(ablations.get('wall_time_s', 0.0), 1)} s. Every variant ran "
        f"the same {runs.get(WITHOUT, '?')} (layout, seed) pairs in both modes "
        f"({_layouts(first.get(WITHOUT, {}).get('layout_seeds', []))}, seeds "
        f"{_seed_range(first.get(WITHOUT, {}).get('seeds', []))}) on a fresh node set; everything not named in "
        "the row is as in the first row. 95 % bootstrap intervals."
        + (f" {note}" if (note := ablations.get("note")) else "")
        + (
            f" **Incomplete:** {len(variants)} of {ablations.get('planned_variants', '?')} variants finished."
            if ablations.get("complete") is False
            else ""
        ),
        "",
        *table(header, rows),
        "",
    ]
    reference = variants[0]["document"]
    for variant in variants[1:]:
        same = variant.get("reality") == variants[0].get("reality") and variant.get("candidate_order") == variants[
            0
        ].get("candidate_order")
        if same and variant.get("reach_margin_m") != variants[0].get("reach_margin_m"):
            identical = _comparable(variant["document"], WITHOUT) == _comparable(reference, WITHOUT)
            lines += [
                f"The reach margin plays no part without projection: the rows of *{variant['title']}* without "
                f"projection are {'identical to' if identical else 'NOT identical to'} those of "
                f"*{variants[0]['title']}* (a check that a run after a reset repeats exactly).",
                "",
            ]
    return lines


def results_markdown(
    doc: Mapping[str, Any] | None,
    plot_name: str | None,
    ablations: Mapping[str, Any] | None = None,
    projection_modes: Mapping[str, Mapping[str, Any]] | None = None,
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
        return "\n".join(lines) + "\n" + "\n".join(ablation_table(ablations or {}))
    machine = doc.get("machine", {})
    modes = [m for m in MODES if m in doc]
    counts = ", ".join(f"{doc[m]['runs']} {MODE_TITLES[m]}" for m in modes)
    lines += [
        f"- Command: `{doc.get('command', '?')}`",
        f"- Date: {doc.get('date', '?')}",
        f"- Commit: {doc.get('commit', '?')}",
        f"- Machine: {machine.get('cpu_count', '?')} CPUs ({machine.get('cpu_model', '?')}), "
        f"Python {machine.get('python', '?')}, {machine.get('platform', '?')}",
        f"- Scenario: `{doc.get('scenario', '?')}`; objects in order {', '.join(doc.get('object_order', []))}",
        f"- Scenario runs: {counts}; {doc.get('projection_runs', '?')} projection runs per object on "
        f"{doc.get('workers', '?')} projection worker(s)",
        f"- Wall time: {doc.get('wall_time_s', 0.0):.1f} s for the whole benchmark"
        + (
            f" (of it {sum(doc['protocol']['startup_wall_s']):.1f} s starting node sets)"
            if doc.get("protocol", {}).get("startup_wall_s")
            else ""
        ),
        "",
        *protocol_text(doc),
    ]
    errors = [(m, e) for m in modes for e in doc[m].get("errors", [])]
    if errors:
        lines += ["**System errors** (objects not attempted count as not delivered):", ""]
        lines += [f"- {MODE_TITLES[m]}, run {e['run']} (seed {e['seed']}): {e['error']}" for m, e in errors]
        lines.append("")
    repeated = [(m, e) for m in modes for e in doc[m].get("repeated", [])]
    if repeated:
        lines += [
            "Scenario runs repeated on restarted nodes after a system error (the failed attempt not counted):",
            "",
        ]
        lines += [
            f"- {MODE_TITLES[m]}, run {e['run']} (seed {e['seed']}): {'; '.join(e['errors'])}" for m, e in repeated
        ]
        lines.append("")
    if WITHOUT in doc and WITH in doc:
        lines += ["## Results", "", *targets_table(doc, projection_modes), ""]
    if plot_name:
        lines += [f"![Success rate and failures per run, with and without projection]({plot_name})", ""]
    text = "\n".join(lines) + "\n" + markdown_tables(doc)
    if projection_modes and WITHOUT in doc and WITH in doc:
        text += "\n" + "\n".join(projection_modes_table(doc, projection_modes)) + "\n"
    if ablations:
        text += "\n" + "\n".join(ablation_table(ablations)) + "\n"
        variants = ablations.get("variants", [])
        if variants:
            same, common = _same_rows(doc, variants[0]["document"])
            text += (
                f"\nThe ablations' *{variants[0]['title']}* and the headline run above share {common} scenario runs "
                f"(same layout, seed and mode, on other node sets): {same} of them have identical rows.\n"
            )
    return text
