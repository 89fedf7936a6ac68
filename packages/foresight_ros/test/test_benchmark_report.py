"""The benchmark's pure report logic: figures and intervals from hand-made rows, JSON layout, Markdown, plot."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foresight_ros.benchmark_comparison import LayoutFigures, compare_modes, layout_table
from foresight_ros.benchmark_document import (
    Ablations,
    AblationVariant,
    BenchmarkDocument,
    Machine,
    Protocol,
    Restart,
    RunInfo,
    Tuning,
    machine_info,
)
from foresight_ros.benchmark_figures import MODES, ScenarioRun, aggregate
from foresight_ros.benchmark_plot import plot_comparison
from foresight_ros.benchmark_protocol import protocol_text
from foresight_ros.benchmark_report import ablation_table, results_markdown, targets_table
from foresight_ros.benchmark_stats import Interval, bootstrap_mean, paired_ratio
from foresight_ros.benchmark_tables import distribution, markdown_tables
from foresight_ros.results import ObjectRow

ORDER = ("milk", "cup")
FIGURES = {"failures_per_run", "success_rate", "runtime_s", "projection_time_s", "inference_time_s"}


def _row(object_type: str, success: bool, failures: int, time: float, **kw: Any) -> ObjectRow:
    return ObjectRow(object_type=object_type, success=success, failures=failures, execution_time=time, **kw)


def _with_projection() -> list[ScenarioRun]:
    """Three runs; the third lost its cup to a system error, so objects have unequal attempts."""
    return [
        ScenarioRun(
            "with_projection",
            0,
            5,
            (
                _row("milk", True, 3, 10.0, arm="left", grasp="front", projection_successes=2, projection_runs=4,
                     projection_time=1.0, inference_time=0.1, failure_types=("a", "a", "b")),
                _row("cup", False, 5, 30.0, failure_type="object-unfetchable", projection_successes=0,
                     projection_runs=4, projection_time=2.0, inference_time=0.2, failure_types=("b",) * 5),
            ),
            wall_time=7.0,
        ),
        ScenarioRun(
            "with_projection",
            1,
            6,
            (
                _row("milk", True, 1, 20.0, arm="right", grasp="front", projection_successes=4, projection_runs=4,
                     projection_time=3.0, inference_time=0.3, failure_types=("a",)),
                _row("cup", True, 0, 40.0, arm="left", grasp="top", projection_successes=3, projection_runs=4,
                     projection_time=6.0, inference_time=0.6),
            ),
            wall_time=8.0,
        ),
        ScenarioRun(
            "with_projection",
            2,
            7,
            (
                _row("milk", True, 2, 60.0, arm="left", grasp="back", projection_successes=4, projection_runs=4,
                     projection_time=5.0, inference_time=0.5, failure_types=("b", "b")),
            ),
            wall_time=9.0,
            error="no answer",
            retried=("lost goal",),
        ),
    ]  # fmt: skip


def _without_projection() -> list[ScenarioRun]:
    return [
        ScenarioRun(
            "without_projection",
            i,
            5 + i,
            (_row("milk", True, 10 * (i + 1), 50.0, arm="left", grasp="back"), _row("cup", i == 0, 4, 70.0)),
            wall_time=10.0,
            message="" if i == 0 else "not delivered: cup",
        )
        for i in range(2)
    ]


def test_total_figures_average_per_scenario_run_and_per_object_attempt() -> None:
    figures = aggregate(_with_projection(), ORDER)
    total = figures.total
    assert figures.runs == 3
    assert figures.seeds == [5, 6, 7]
    # failures 3+5+1+0+2 over 3 runs (not over 5 object rows)
    assert total.failures_per_run == pytest.approx(11 / 3)
    assert total.failures_per_object == pytest.approx(11 / 3 / 2)
    # 4 delivered of 3 runs × 2 objects due; the cup the third run never attempted counts as not delivered
    assert total.success_rate == pytest.approx(4 / 6)
    assert (total.delivered, total.attempted, total.due) == (4, 5, 6)
    # runtime per scenario run: (10+30, 20+40, 60) averaged over the runs
    assert total.runtime_s == pytest.approx((40 + 60 + 60) / 3)
    assert (total.runtime_min_s, total.runtime_max_s) == (40.0, 60.0)
    # projection / inference times: mean per object attempt (5 rows: 3.4), not per run (5.67), not the
    # mean of the object means (3.5)
    assert total.projection_time_s == pytest.approx(17.0 / 5)
    assert total.inference_time_s == pytest.approx(1.7 / 5)
    assert total.projection_time_per_run_s == pytest.approx(17.0 / 3)
    assert (total.projection_successes, total.projection_runs) == (13, 20)
    assert total.arms == {"left": 3, "right": 1, "none": 1}
    assert total.failure_types == {"a": 3, "b": 8}
    data = figures.to_json()
    assert data["errors"] == [{"run": 3, "seed": 7, "layout_seed": -1, "error": "no answer"}]
    assert data["repeated"] == [{"run": 3, "seed": 7, "layout_seed": -1, "errors": ["lost goal"]}]
    # intervals of the per-run figures: the estimates are the figures, the bounds bracket them
    intervals = total.intervals
    assert intervals["failures_per_run"].estimate == pytest.approx(11 / 3)
    assert intervals["success_rate"].estimate == pytest.approx(4 / 6)
    assert intervals["failures_per_run"].low == pytest.approx(1.0)  # resample of run 2 alone: 1 failure
    assert intervals["failures_per_run"].high == pytest.approx(8.0)  # run 1 alone: 8 failures
    assert total.failure_type_intervals["b"].estimate == pytest.approx(8 / 3)
    assert figures.wall_time_s == pytest.approx(24.0)


def test_object_figures_divide_failures_by_runs_and_times_by_attempts() -> None:
    objects = aggregate(_with_projection(), ORDER).objects
    assert list(objects) == ["milk", "cup"]
    milk, cup = objects["milk"], objects["cup"]
    assert milk.failures_per_run == pytest.approx(6 / 3)
    assert milk.success_rate == pytest.approx(1.0)
    assert milk.runtime_s == pytest.approx(30.0)
    assert milk.projection_time_s == pytest.approx(3.0)
    assert milk.inference_time_s == pytest.approx(0.3)
    assert (milk.projection_successes, milk.projection_runs) == (10, 12)
    assert milk.grasps == {"front": 2, "back": 1}
    # the cup: 5 failures over 3 runs, 1 of 3 due deliveries, times over its 2 attempts
    assert cup.failures_per_run == pytest.approx(5 / 3)
    assert cup.success_rate == pytest.approx(1 / 3)
    assert cup.runtime_s == pytest.approx(35.0)
    assert cup.projection_time_s == pytest.approx(4.0)
    assert cup.inference_time_s == pytest.approx(0.4)
    assert cup.arms == {"none": 1, "left": 1}
    assert set(milk.to_json()) == set(cup.to_json()) >= FIGURES


def test_repeated_object_types_are_due_once_per_occurrence() -> None:
    runs = [ScenarioRun("with_projection", 0, 0, (_row("cup", True, 0, 1.0), _row("cup", False, 2, 1.0)))]
    figures = aggregate(runs, ("cup", "cup"))
    assert figures.objects["cup"].success_rate == pytest.approx(0.5)
    assert figures.total.success_rate == pytest.approx(0.5)
    assert figures.objects["cup"].failures_per_run == pytest.approx(2.0)


def test_manipulation_failures_are_counted_by_type() -> None:
    types = ("manipulation-pose-unreachable", "perception-object-not-found", "gripper-closed-completely")
    runs = [ScenarioRun("with_projection", i, i, (_row("milk", True, 3, 1.0, failure_types=types),)) for i in range(2)]
    total = aggregate(runs, ("milk",)).total
    assert total.failures_per_run == pytest.approx(3.0)
    assert total.manipulation_failures_per_run == pytest.approx(2.0)


def _doc(runs: list[ScenarioRun], order: Any = ORDER, wall: float = 1.0, **info: Any) -> BenchmarkDocument:
    return BenchmarkDocument.build(runs, order, wall, RunInfo(**info))


def test_from_json_recomputes_figures_from_raw_rows() -> None:
    doc = json.loads(json.dumps(_doc(_with_projection(), ORDER, 5.0, command="x", machine=Machine(2)).to_json()))
    stale = {**doc, "with_projection": {"runs": 99}}
    again = BenchmarkDocument.from_json(stale)
    assert json.loads(json.dumps(again.to_json())) == doc
    assert again.info.machine == Machine(2) and again.info.command == "x"


def test_aggregate_needs_runs() -> None:
    with pytest.raises(ValueError, match="no scenario runs"):
        aggregate([], ORDER)


def test_document_layout_is_json_and_round_trips() -> None:
    runs = _without_projection() + _with_projection()
    doc = _doc(runs, ORDER, 123.4, command="scripts/benchmark --runs 2", machine=Machine(cpu_count=2)).to_json()
    doc = json.loads(json.dumps(doc))
    assert {"without_projection", "with_projection", "wall_time_s"} <= set(doc)
    assert doc["wall_time_s"] == pytest.approx(123.4)
    assert doc["command"] == "scripts/benchmark --runs 2"
    for mode in MODES:
        assert isinstance(doc[mode]["runs"], int)
        assert set(doc[mode]["total"]) >= FIGURES
        assert set(doc[mode]["objects"]) == set(ORDER)
        for figures in doc[mode]["objects"].values():
            assert set(figures) >= FIGURES
            assert 0.0 <= figures["success_rate"] <= 1.0
    assert doc["without_projection"]["runs"] == 2
    assert doc["without_projection"]["total"]["projection_time_s"] == 0.0
    assert doc["without_projection"]["total"]["inference_time_s"] == 0.0
    assert doc["without_projection"]["total"]["failures_per_run"] == pytest.approx((14 + 24) / 2)
    assert list(doc["raw"][0]["objects"][0]) == [
        "object_type", "success", "failures", "failure_type", "failure_types", "failure_actions", "failure_phases",
        "arm", "grasp", "projection_successes", "projection_runs", "projection_time", "inference_time",
        "execution_time", "message",
    ]  # fmt: skip
    assert BenchmarkDocument.from_json(doc).runs == tuple(runs)


def test_document_with_one_mode_only() -> None:
    doc = _doc(_with_projection(), ORDER, 1.0)
    assert list(doc.modes) == ["with_projection"]
    text = markdown_tables(doc)
    assert "Table VII" in text
    assert "Table V)" not in text


def test_distribution_most_used_first() -> None:
    assert distribution({"right": 3, "left": 7}) == "left 7 / right 3"
    assert distribution({"b": 1, "a": 1}) == "a 1 / b 1"
    assert distribution({}) == "-"


def test_markdown_has_the_papers_tables_and_rows() -> None:
    doc = _doc(_without_projection() + _with_projection(), ORDER, 60.0)
    text = markdown_tables(doc)
    for title in ("(Table IV)", "(Table V)", "(Table VI)", "(Table VII)", "(Fig. 5)"):
        assert title in text
    assert "| Object | milk | cup | Total | Per obj. |" in text
    # Table VII rows: failures per run, success rate, projection success k of N, arms
    assert "| Num. fail. (per run) | 2.00 | 1.67 | 3.67 | 1.83 |" in text
    assert "| Success rate | 100% | 33.3% | 66.7% | 66.7% |" in text
    assert "| Proj. success | 10 of 12 | 3 of 8 | 13 of 20 |  |" in text
    assert "| Arm used | left 2 / right 1 | left 1 / none 1 | left 3 / none 1 / right 1 |  |" in text
    # Table IV: the first run without projection
    assert "| Success | yes | yes | 2 of 2 |" in text
    assert "| Num. fail. | 10 | 4 | 14 |" in text
    # the comparison with intervals: 19 vs 3.67 failures per run; the paired ratio uses the pairs both
    # modes ran (seeds 5 and 6: 14 + 24 vs 8 + 1 failures), 4.2×, short of the 10× target
    assert "| Failures per run | 19.00 [14.00, 24.00] | 3.67 [1.00, 8.00] |" in text
    assert (
        "Failures per run, without / with projection: 4.2× [1.8×, 24.0×]; manipulation failures only: "
        "- (no failures in either mode) (paired bootstrap over the 2 (layout, seed) pairs both modes ran)." in text
    )
    assert (
        "| with projection | 3 | own | 7 | 1 of 2 | 2 | 60.0 | 9.0 | 0.0 | no answer; system error, repeated 1× |"
        in text
    )
    targets = "\n".join(targets_table(doc))
    assert "| ≥ 10× fewer failures per run with projection | 4.2× [1.8×, 24.0×] | missed |" in targets


def test_comparison_without_failures_with_projection() -> None:
    on = [
        ScenarioRun("with_projection", i, 5 + i, (_row("milk", True, 0, 5.0), _row("cup", True, 0, 5.0)))
        for i in range(2)
    ]
    doc = _doc(_without_projection() + on, ORDER, 1.0)
    targets = "\n".join(targets_table(doc))
    assert "| ≥ 10× fewer failures per run with projection | ∞ [∞, ∞] | met (the whole interval) |" in targets
    assert "| success ≥ 97% with projection | 100% [100%, 100%] | met (the whole interval) |" in targets
    assert "10.0 s vs 120.0 s per scenario run | met |" in targets
    assert "not measured (fewer than 30 runs per mode)" in targets
    # an interval that straddles the target is said so
    on[1] = replace(on[1], objects=(_row("milk", True, 3, 5.0), _row("cup", True, 0, 5.0)))
    doc = _doc(_without_projection() + on, ORDER, 1.0)
    assert "12.7× [8.0×, ∞] | met by the estimate; the interval reaches below the target |" in "\n".join(
        targets_table(doc)
    )


def test_results_markdown_names_machine_command_and_plot() -> None:
    doc = _doc(
        _without_projection() + _with_projection(),
        ORDER,
        61.5,
        command="scripts/benchmark",
        date="2024-01-01T00:00:00+00:00",
        machine=Machine(2, "Test CPU", "3.11.9", "Linux"),
        scenario="breakfast",
        projection_runs=4,
        workers=2,
    )
    text = results_markdown(doc, "results.png")
    assert "`scripts/benchmark`" in text
    assert "2 CPUs (Test CPU), Python 3.11.9" in text
    assert "2024-01-01T00:00:00+00:00" in text
    assert "61.5 s" in text
    assert "](results.png)" in text
    assert "run 3 (seed 7): no answer" in text
    assert "repeated on restarted nodes" in text
    assert "run 3 (seed 7): lost goal" in text
    assert "seeds 5–7" in text


def test_plot_writes_a_png(tmp_path: Path) -> None:
    doc = _doc(_without_projection() + _with_projection(), ORDER, 1.0)
    path = plot_comparison(BenchmarkDocument.from_json(json.loads(json.dumps(doc.to_json()))), tmp_path / "results.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000


def test_machine_info_reads_the_cpu_model(tmp_path: Path) -> None:
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nmodel name\t: Example CPU @ 2.0GHz\n")
    info = machine_info(cpuinfo)
    assert info.cpu_model == "Example CPU @ 2.0GHz"
    assert info.python.startswith("3.")
    assert isinstance(info.cpu_count, int)
    assert machine_info(tmp_path / "missing").cpu_model


# --- intervals -------------------------------------------------------------------------------


def test_bootstrap_intervals_cover_the_true_mean_about_95_percent_of_the_time() -> None:
    """Many synthetic samples of 30 scenario runs (Poisson failures, mean 6): the 95 % interval should
    contain 6 in roughly 95 % of them — not always (too wide) and not rarely (too narrow)."""
    data = np.random.default_rng(7)
    trials = 300
    covered = 0
    widths = []
    for trial in range(trials):
        sample = data.poisson(6.0, size=30)
        interval = bootstrap_mean(list(sample), resamples=2000, seed=trial)
        assert interval.estimate == pytest.approx(sample.mean())
        assert interval.low <= interval.estimate <= interval.high
        covered += interval.contains(6.0)
        widths.append(interval.high - interval.low)
    assert 0.90 <= covered / trials <= 0.985
    # the width is about 2 × 1.96 × sqrt(6 / 30) = 1.75
    assert 1.5 < float(np.mean(widths)) < 2.0


def test_bootstrap_is_reproducible_and_degenerate_samples_have_no_width() -> None:
    assert bootstrap_mean([1, 5, 2, 8]) == bootstrap_mean([1, 5, 2, 8])
    assert bootstrap_mean([3, 3, 3]) == Interval(3.0, 3.0, 3.0)
    assert bootstrap_mean([4]) == Interval(4.0, 4.0, 4.0)
    with pytest.raises(ValueError, match="no values"):
        bootstrap_mean([])


def test_paired_ratio_resamples_pairs_not_modes() -> None:
    """Hard and easy layouts: with = without / 4 in every pair. Resampling pairs keeps the ratio at
    exactly 4; breaking the pairing (shuffled partners) would give a wide interval."""
    without = [40.0, 4.0, 80.0, 12.0, 20.0, 60.0, 8.0, 100.0]
    with_ = [w / 4 for w in without]
    assert paired_ratio(without, with_) == Interval(4.0, 4.0, 4.0)
    shuffled = paired_ratio(without, list(reversed(with_)))
    assert shuffled.estimate == pytest.approx(4.0)
    assert shuffled.high - shuffled.low > 2.0
    # a noisy pairing: the interval contains the estimate and is finite
    noisy = paired_ratio(without, [w / 4 + (1 if i % 2 else -1) for i, w in enumerate(without)])
    assert noisy.low < noisy.estimate < noisy.high < 10


def test_paired_ratio_over_zero_is_infinite_and_json_has_no_infinity() -> None:
    ratio = paired_ratio([3, 5, 2], [0, 1, 0])
    assert ratio.estimate == pytest.approx(10.0)
    assert ratio.high == float("inf")
    data = ratio.to_json()
    assert data["high"] is None
    assert json.loads(json.dumps(data, allow_nan=False)) == data
    assert Interval.from_json(data) == ratio
    with pytest.raises(ValueError, match="unpaired"):
        paired_ratio([1, 2], [1])


def test_compare_modes_pairs_runs_by_layout_and_seed() -> None:
    def run(mode: str, layout: int, seed: int, failures: int) -> ScenarioRun:
        return ScenarioRun(mode, 0, seed, (_row("milk", True, failures, 1.0),), layout_seed=layout)

    runs = [
        run("without_projection", 1000, 1, 10),
        run("with_projection", 1000, 1, 1),
        run("without_projection", 1001, 2, 30),
        run("with_projection", 1001, 2, 3),
        run("with_projection", 1002, 2, 50),  # another layout: no partner
    ]
    comparison = compare_modes(runs)
    assert (comparison.pairs, comparison.unpaired_runs) == (2, 1)
    assert comparison.failure_ratio == Interval(10.0, 10.0, 10.0)
    assert comparison.manipulation_failure_ratio is None
    with pytest.raises(ValueError, match="no \\(layout, seed\\) pair"):
        compare_modes(runs[-1:])


def test_per_layout_table_groups_runs_by_layout_seed() -> None:
    def run(mode: str, index: int, layout: int, failures: int, delivered: bool) -> ScenarioRun:
        objects = (_row("milk", True, failures, 1.0), _row("cup", delivered, 0, 1.0))
        return ScenarioRun(mode, index, 100 + index, objects, layout_seed=layout)

    runs = [
        run("without_projection", 0, 7, 10, True),
        run("with_projection", 0, 7, 2, True),
        run("without_projection", 1, 8, 20, False),
        run("with_projection", 1, 8, 0, True),
        run("without_projection", 2, 7, 30, False),
        run("with_projection", 2, 7, 4, True),
    ]
    table = layout_table(runs, ORDER)
    assert [entry.layout_seed for entry in table] == [7, 8]
    assert table[0].modes["without_projection"] == LayoutFigures(2, 20.0, 0.75)
    assert table[0].modes["with_projection"] == LayoutFigures(2, 3.0, 1.0)
    assert table[1].to_json()["without_projection"] == {"runs": 1, "failures_per_run": 20.0, "success_rate": 0.5}
    text = markdown_tables(_doc(runs, ORDER, 1.0))
    assert "| 7 | 2 | 20.00 | 75% | 2 | 3.00 | 100% |" in text
    assert "| 8 | 1 | 20.00 | 50% | 1 | 0.00 | 100% |" in text


def test_rendering_from_the_json_file_gives_the_same_page(tmp_path: Path) -> None:
    """What --from-json does: the stored rows alone render the same document, page and plot."""
    runs = [replace(r, layout_seed=1000 + r.index) for r in _without_projection() + _with_projection()[:2]]
    doc = _doc(runs, ORDER, 33.0, command="scripts/benchmark", protocol=Protocol(reality="mismatch"))
    path = tmp_path / "results.json"
    path.write_text(json.dumps(doc.to_json(), allow_nan=False))
    stored = json.loads(path.read_text())
    again = BenchmarkDocument.from_json(
        {k: stored[k] for k in ("raw", "object_order", "wall_time_s", "command", "protocol")}
    )
    assert json.loads(json.dumps(again.to_json())) == stored
    assert again == doc
    assert results_markdown(again, "results.png") == results_markdown(doc, "results.png")
    assert again.runs == tuple(runs)
    assert plot_comparison(again, tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"


# --- protocol and ablations --------------------------------------------------------------------

TUNING = Tuning("breakfast", [-1], list(range(10)), "the costmap σ")


def _protocol_doc(layout_seed: int, seeds: range, **protocol: Any) -> BenchmarkDocument:
    runs = [
        ScenarioRun(
            mode, i, s, (_row("milk", True, 2 if mode == "with_projection" else 9, 1.0),), layout_seed=layout_seed
        )
        for i, s in enumerate(seeds)
        for mode in MODES
    ]
    info = Protocol(**({"reality": "mismatch", "candidate_order": "sampled", "tuning": TUNING} | protocol))
    return _doc(runs, ("milk",), 1.0, scenario="breakfast", protocol=info)


def test_protocol_names_baseline_reality_margin_tuning_and_restarts() -> None:
    doc = _protocol_doc(
        1000,
        range(1000, 1003),
        reach_margin_m=0.015,
        reach_margin_default_m=0.015,
        reality_parameters={"mismatch.furniture_xy_sigma": 0.015, "mismatch.furniture_yaw_sigma": 0.00872664626},
        restarts=[Restart("with_projection", 2, 1000, 1001, "no answer")],
    )
    text = "\n".join(protocol_text(doc))
    assert "seeded random order" in text
    assert "**Reality `mismatch`:**" in text and "mismatch: furniture_xy_sigma 1.5 cm, furniture_yaw_sigma 0.5°" in text
    assert "Reach margin** of the projection worlds: 1.5 cm" in text
    assert "used the `breakfast` scenario's own layout with seeds 0–9" in text
    assert "1 random layouts (layout seeds 1000), seeds 1000–1002" in text
    assert "No reported (layout, seed) pair was used for tuning." in text
    assert "Node restarts after a system error:** 1." in text
    assert "with projection, run 2 (layout 1000, seed 1001): no answer" in text
    assert "Warning" not in text


def test_protocol_warns_when_the_reported_runs_are_the_tuning_runs() -> None:
    text = "\n".join(protocol_text(_protocol_doc(-1, range(8, 12), candidate_order="fixed", reach_margin_m=0.0)))
    assert "**Warning:** 2 reported (layout, seed) pair(s) were used for tuning" in text
    assert "fixed order" in text and "an ablation, not the paper's baseline" in text
    assert "1.5 cm" not in text and "0.0 cm (off)" in text


def test_ablation_table_has_a_row_per_variant_and_checks_the_unaffected_mode() -> None:
    reference = _protocol_doc(1000, range(1000, 1004))
    no_margin = _protocol_doc(1000, range(1000, 1004))
    variants = [
        AblationVariant("reference", "reference", "mismatch", "sampled", 0.015, reference),
        AblationVariant("no-reach-margin", "reach margin off", "mismatch", "sampled", 0.0, no_margin),
        AblationVariant(
            "reality-ideal", "reality ideal", "ideal", "sampled", 0.015, _protocol_doc(1000, range(1000, 1004))
        ),
    ]
    ablations = Ablations(
        variants,
        command="scripts/benchmark --ablations",
        commit="abc1234",
        date="2026-01-01",
        wall_time_s=12.0,
        note="Fewer pairs than the headline's.",
    )
    assert Ablations.from_json(json.loads(json.dumps(ablations.to_json()))) == ablations
    text = "\n".join(ablation_table(ablations))
    row = "| 9.00 [9.00, 9.00] | 2.00 [2.00, 2.00] | 4.5× [4.5×, 4.5×] | 100% [100%, 100%] | 100% [100%, 100%] | 0 |"
    assert f"| reference | mismatch | 1.5 cm | sampled {row}" in text
    assert f"| reach margin off | mismatch | 0.0 cm | sampled {row}" in text
    assert "| reality ideal | ideal |" in text
    assert "rows of *reach margin off* without projection are identical to those of *reference*" in text
    assert "the same 4 (layout, seed) pairs" in text
    assert "95 % bootstrap intervals. Fewer pairs than the headline's." in text

    def with_second(document: BenchmarkDocument) -> Ablations:
        return replace(ablations, variants=[variants[0], replace(variants[1], document=document), variants[2]])

    jitter = [replace(r, objects=(_row("milk", True, 9 if r.mode == "without_projection" else 2, 1.0 + 1e-12),))
              for r in no_margin.runs]  # fmt: skip
    assert "are identical to" in "\n".join(ablation_table(with_second(_doc(jitter, ("milk",)))))  # last digits
    changed = [replace(r, objects=(_row("milk", True, 8, 1.0),)) for r in no_margin.runs]
    assert "are NOT identical to" in "\n".join(ablation_table(with_second(_doc(changed, ("milk",)))))
    page = results_markdown(reference, "results.png", ablations)
    assert "## Ablations" in page and "`scripts/benchmark --ablations` at abc1234" in page
    assert "## Ablations" in results_markdown(None, None, ablations)
    assert "Incomplete" not in page
    assert "*reference* and the headline run above share 8 scenario runs (same layout, seed and mode, on other " in page
    assert "8 of them have identical rows." in page
    partial = replace(ablations, complete=False, planned_variants=5)
    assert "**Incomplete:** 3 of 5 variants finished." in "\n".join(ablation_table(partial))


def test_projection_modes_are_paired_with_the_headline_by_layout_and_seed() -> None:
    from foresight_ros.benchmark_projection_modes import PROJECTION_MODES, projection_modes_table
    from foresight_ros.benchmark_report import targets_table

    def runs(mode: str, failures: list[int], delivered: int = 2) -> list[ScenarioRun]:
        return [
            ScenarioRun(
                mode,
                i,
                100 + i,
                (_row("milk", i < delivered, f, 1.0), _row("cup", True, 0, 1.0)),
                layout_seed=200 + i,
            )
            for i, f in enumerate(failures)
        ]

    headline = _doc(runs("without_projection", [8, 6, 4]) + runs("with_projection", [4, 3, 2]), ["milk", "cup"])
    # The robust mode ran two of the three pairs, with a quarter of the paper's failures.
    robust = _doc(runs("with_projection", [1, 0]), ["milk", "cup"], commit="abc")
    lines = projection_modes_table(headline, {"robust": BenchmarkDocument.from_json(robust.to_json())})
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    robust_row = rows[PROJECTION_MODES["robust"].title]
    assert "14.0× [8.0×, ∞] (2 pairs)" in robust_row  # (8 + 6) / (1 + 0), resampled pairs
    assert "7.0× [4.0×, ∞] (2 pairs)" in robust_row  # paper (4 + 3) / robust (1 + 0)
    assert " 2 |" in robust_row and any("Modes run at abc" in line for line in lines)
    assert PROJECTION_MODES["sampling"].title not in rows  # not run: no row
    assert robust_row.split(" | ")[6] == "-"  # no perfect-model row to compare with
    # With the perfect-model bound run, every row says how far it is from it: this / perfect model.
    perfect = _doc(runs("with_projection", [2, 0, 1]), ["milk", "cup"], commit="abc")
    modes = {"robust": robust, "perfect-model": perfect}
    lines = projection_modes_table(headline, {k: BenchmarkDocument.from_json(d.to_json()) for k, d in modes.items()})
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    assert rows[PROJECTION_MODES["paper"].title].split(" | ")[6].startswith("3.0× [")  # (4 + 3 + 2) / (2 + 0 + 1)
    assert rows[PROJECTION_MODES["robust"].title].split(" | ")[6].startswith("0.5× [")  # (1 + 0) / (2 + 0)
    assert rows[PROJECTION_MODES["perfect-model"].title].split(" | ")[6] == "-"
    targets = "\n".join(
        targets_table(headline, {k: BenchmarkDocument.from_json(d.to_json()) for k, d in modes.items()})
    )
    assert "| robust projection within 1.3× of the perfect-model bound's failures | 0.5× [" in targets
    assert "(2 pairs) | met" in targets
    assert "not measured (`scripts/benchmark --projection perfect-model` and `robust`)" in "\n".join(
        targets_table(headline, {"robust": robust})
    )
    # A mode whose every run was a system error has a row that says so, and the table is still made.
    broken = replace(robust, runs=[replace(r, error="nodes died") for r in robust.runs])
    lines = projection_modes_table(headline, {"clairvoyant": BenchmarkDocument.from_json(broken.to_json())})
    assert any(line.startswith(f"| {PROJECTION_MODES['clairvoyant'].title} | 0 | - |") for line in lines)
