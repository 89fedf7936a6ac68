"""The protocol section of ``docs/results.md`` (no ROS): how the runs were made, so a reader can judge the numbers."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .benchmark_document import BenchmarkDocument, Protocol
from .benchmark_figures import MODE_TITLES

__all__ = ["REALITY_MODES", "layouts_text", "protocol_text", "seed_range"]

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


def seed_range(seeds: Sequence[int]) -> str:
    """Seeds as ``"1000–1029"`` when they are a range, else listed."""
    values = sorted(set(seeds))
    if not values:
        return "none"
    if values == list(range(values[0], values[-1] + 1)):
        return f"{values[0]}–{values[-1]}" if len(values) > 1 else str(values[0])
    return ", ".join(map(str, values))


def layouts_text(seeds: Sequence[int]) -> str:
    """Which layouts the layout seeds of some runs are (random ones, the scenario's own)."""
    random = sorted({s for s in seeds if s >= 0})
    own = any(s < 0 for s in seeds)
    parts = [f"{len(random)} random layouts (layout seeds {seed_range(random)})"] if random else []
    if own:
        parts.append("the scenario's own layout")
    return " and ".join(parts) or "none"


def _overlap(doc: BenchmarkDocument, protocol: Protocol) -> list[tuple[int, int]]:
    """The reported (layout seed, seed) pairs that the tuning used."""
    tuning = protocol.tuning
    if tuning is None or tuning.scenario != doc.info.scenario:
        return []
    used = {(ls, s) for ls in tuning.layout_seeds for s in tuning.seeds}
    return sorted({r.pair for r in doc.runs} & used)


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


def protocol_text(doc: BenchmarkDocument) -> list[str]:
    """The protocol a reader needs to judge the numbers, as Markdown lines."""
    protocol = doc.info.protocol or Protocol()
    runs = doc.runs
    reality = protocol.reality
    order = protocol.candidate_order
    margin = protocol.reach_margin_m
    default = protocol.reach_margin_default_m
    magnitudes = protocol.reality_parameters
    lines = [
        "## Protocol",
        "",
        "- **One node set serves every scenario run.** Before each run the benchmark resets the executive "
        "(`/executive/reset`: seed; its belief is cleared), then the reality stand-in (`/reality/reset`: layout, seed, "
        "reality mode; the clock restarts) and the perception stub (`/perception/reset`: seed + 1), then sends one "
        "SetTable goal, which first waits for the stand-in's reset pose and joints; "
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
    tuning = protocol.tuning
    if tuning:
        lines.append(
            f"- **Tuning** ({tuning.what}) used the `{tuning.scenario}` scenario's own "
            f"layout with seeds {seed_range(tuning.seeds)}."
        )
    lines.append(
        f"- **Reported:** {layouts_text([r.layout_seed for r in runs])}, seeds {seed_range([r.seed for r in runs])}; "
        f"run i uses layout i mod N and seed S + i."
    )
    overlap = _overlap(doc, protocol)
    if overlap:
        lines.append(
            f"- **Warning:** {len(overlap)} reported (layout, seed) pair(s) were used for tuning; these numbers are "
            "not a held-out result."
        )
    elif tuning:
        lines.append("- No reported (layout, seed) pair was used for tuning.")
    restarts = protocol.restarts
    lines.append(f"- **Node restarts after a system error:** {len(restarts)}.")
    lines += [
        f"  - {MODE_TITLES.get(r.mode, r.mode)}, run {r.run} (layout {r.layout_seed}, seed {r.seed}): {r.reason}"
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
