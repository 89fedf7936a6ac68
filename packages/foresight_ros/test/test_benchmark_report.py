"""The benchmark's pure report logic: figures from hand-made rows, JSON layout, Markdown, plot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from foresight_ros.benchmark_report import (
    MODES,
    ObjectRow,
    ScenarioRun,
    aggregate,
    benchmark_document,
    distribution,
    machine_info,
    markdown_tables,
    plot_comparison,
    reaggregate,
    results_markdown,
    runs_from_document,
)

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
    total = figures["total"]
    assert figures["runs"] == 3
    assert figures["seeds"] == [5, 6, 7]
    # failures 3+5+1+0+2 over 3 runs (not over 5 object rows)
    assert total["failures_per_run"] == pytest.approx(11 / 3)
    assert total["failures_per_object"] == pytest.approx(11 / 3 / 2)
    # 4 delivered of 3 runs × 2 objects due; the cup the third run never attempted counts as not delivered
    assert total["success_rate"] == pytest.approx(4 / 6)
    assert (total["delivered"], total["attempted"], total["due"]) == (4, 5, 6)
    # runtime per scenario run: (10+30, 20+40, 60) averaged over the runs
    assert total["runtime_s"] == pytest.approx((40 + 60 + 60) / 3)
    assert (total["runtime_min_s"], total["runtime_max_s"]) == (40.0, 60.0)
    # projection / inference times: mean per object attempt (5 rows: 3.4), not per run (5.67), not the
    # mean of the object means (3.5)
    assert total["projection_time_s"] == pytest.approx(17.0 / 5)
    assert total["inference_time_s"] == pytest.approx(1.7 / 5)
    assert total["projection_time_per_run_s"] == pytest.approx(17.0 / 3)
    assert (total["projection_successes"], total["projection_runs"]) == (13, 20)
    assert total["arms"] == {"left": 3, "right": 1, "none": 1}
    assert total["failure_types"] == {"a": 3, "b": 8}
    assert figures["errors"] == [{"run": 3, "seed": 7, "error": "no answer"}]
    assert figures["repeated"] == [{"run": 3, "seed": 7, "errors": ["lost goal"]}]
    assert figures["wall_time_s"] == pytest.approx(24.0)


def test_object_figures_divide_failures_by_runs_and_times_by_attempts() -> None:
    objects = aggregate(_with_projection(), ORDER)["objects"]
    assert list(objects) == ["milk", "cup"]
    milk, cup = objects["milk"], objects["cup"]
    assert milk["failures_per_run"] == pytest.approx(6 / 3)
    assert milk["success_rate"] == pytest.approx(1.0)
    assert milk["runtime_s"] == pytest.approx(30.0)
    assert milk["projection_time_s"] == pytest.approx(3.0)
    assert milk["inference_time_s"] == pytest.approx(0.3)
    assert (milk["projection_successes"], milk["projection_runs"]) == (10, 12)
    assert milk["grasps"] == {"front": 2, "back": 1}
    # the cup: 5 failures over 3 runs, 1 of 3 due deliveries, times over its 2 attempts
    assert cup["failures_per_run"] == pytest.approx(5 / 3)
    assert cup["success_rate"] == pytest.approx(1 / 3)
    assert cup["runtime_s"] == pytest.approx(35.0)
    assert cup["projection_time_s"] == pytest.approx(4.0)
    assert cup["inference_time_s"] == pytest.approx(0.4)
    assert cup["arms"] == {"none": 1, "left": 1}
    assert set(milk) == set(cup)
    assert set(milk) >= FIGURES


def test_repeated_object_types_are_due_once_per_occurrence() -> None:
    runs = [ScenarioRun("with_projection", 0, 0, (_row("cup", True, 0, 1.0), _row("cup", False, 2, 1.0)))]
    figures = aggregate(runs, ("cup", "cup"))
    assert figures["objects"]["cup"]["success_rate"] == pytest.approx(0.5)
    assert figures["total"]["success_rate"] == pytest.approx(0.5)
    assert figures["objects"]["cup"]["failures_per_run"] == pytest.approx(2.0)


def test_manipulation_failures_are_counted_by_type() -> None:
    types = ("manipulation-pose-unreachable", "perception-object-not-found", "gripper-closed-completely")
    runs = [ScenarioRun("with_projection", i, i, (_row("milk", True, 3, 1.0, failure_types=types),)) for i in range(2)]
    total = aggregate(runs, ("milk",))["total"]
    assert total["failures_per_run"] == pytest.approx(3.0)
    assert total["manipulation_failures_per_run"] == pytest.approx(2.0)


def test_reaggregate_recomputes_figures_from_raw_rows() -> None:
    doc = json.loads(json.dumps(benchmark_document(_with_projection(), ORDER, 5.0, command="x", machine={"a": 1})))
    stale = {**doc, "with_projection": {"runs": 99}}
    again = reaggregate(stale)
    assert json.loads(json.dumps(again)) == doc


def test_aggregate_needs_runs() -> None:
    with pytest.raises(ValueError, match="no scenario runs"):
        aggregate([], ORDER)


def test_document_layout_is_json_and_round_trips() -> None:
    runs = _without_projection() + _with_projection()
    doc = benchmark_document(runs, ORDER, 123.4, command="scripts/benchmark --runs 2", machine={"cpu_count": 2})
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
    assert runs_from_document(doc) == runs


def test_document_with_one_mode_only() -> None:
    doc = benchmark_document(_with_projection(), ORDER, 1.0)
    assert "without_projection" not in doc
    assert "with_projection" in doc
    text = markdown_tables(doc)
    assert "Table VII" in text
    assert "Table V)" not in text


def test_distribution_most_used_first() -> None:
    assert distribution({"right": 3, "left": 7}) == "left 7 / right 3"
    assert distribution({"b": 1, "a": 1}) == "a 1 / b 1"
    assert distribution({}) == "-"


def test_markdown_has_the_papers_tables_and_rows() -> None:
    doc = benchmark_document(_without_projection() + _with_projection(), ORDER, 60.0)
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
    # the comparison: 19 vs 3.67 failures per run is 5.2×, short of the 20× target
    assert "| Failures per run | 19.00 | 3.67 |" in text
    assert "5.2× | missed |" in text
    assert (
        "Failures per run, without / with projection: 5.2×; manipulation failures only: - (no failures at all)." in text
    )
    assert "| with projection | 3 | 7 | 1 of 2 | 2 | 60.0 | 9.0 | 0.0 | no answer; system error, repeated 1× |" in text


def test_comparison_without_failures_with_projection() -> None:
    on = [ScenarioRun("with_projection", 0, 0, (_row("milk", True, 0, 5.0), _row("cup", True, 0, 5.0)))]
    doc = benchmark_document(_without_projection() + on, ORDER, 1.0)
    text = markdown_tables(doc)
    assert "∞ (no failures with projection) | met |" in text
    assert "| success ≥ 99% with projection | 100% | met |" in text
    assert "10.0 s vs 120.0 s | met |" in text


def test_results_markdown_names_machine_command_and_plot() -> None:
    doc = benchmark_document(
        _without_projection() + _with_projection(),
        ORDER,
        61.5,
        command="scripts/benchmark",
        date="2024-01-01T00:00:00+00:00",
        machine={"cpu_count": 2, "cpu_model": "Test CPU", "python": "3.11.9", "platform": "Linux"},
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
    assert "repeated on fresh nodes" in text
    assert "run 3 (seed 7): lost goal" in text
    assert "seeds 5–7" in text


def test_plot_writes_a_png(tmp_path: Path) -> None:
    doc = benchmark_document(_without_projection() + _with_projection(), ORDER, 1.0)
    path = plot_comparison(json.loads(json.dumps(doc)), tmp_path / "out" / "results.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000


def test_machine_info_reads_the_cpu_model(tmp_path: Path) -> None:
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nmodel name\t: Example CPU @ 2.0GHz\n")
    info = machine_info(cpuinfo)
    assert info["cpu_model"] == "Example CPU @ 2.0GHz"
    assert info["python"].startswith("3.")
    assert isinstance(info["cpu_count"], int)
    assert machine_info(tmp_path / "missing")["cpu_model"]
