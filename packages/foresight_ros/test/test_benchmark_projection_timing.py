"""The benchmark document's projection wall times (benchmark_projection_timing): tracked, never compared."""

from __future__ import annotations

import json

import pytest
from foresight_ros.benchmark_document import BenchmarkDocument
from foresight_ros.benchmark_figures import ScenarioRun
from foresight_ros.benchmark_projection_timing import projection_timing
from foresight_ros.benchmark_report import _comparable
from foresight_ros.results import STORED_FIELDS, WALL_CLOCK_FIELDS, ObjectRow

ORDER = ("milk", "cup")


def _run(mode: str, index: int, times: tuple[float, float], runs: int = 4) -> ScenarioRun:
    rows = tuple(
        ObjectRow(name, True, 0, projection_runs=runs, projection_successes=runs, projection_time=t, execution_time=9.0)
        for name, t in zip(ORDER, times, strict=True)
    )
    return ScenarioRun(mode, index, 100 + index, rows)


def _runs() -> list[ScenarioRun]:
    return [
        _run("without_projection", 0, (0.0, 0.0), runs=0),
        _run("with_projection", 1, (0.8, 1.2)),
        _run("with_projection", 0, (0.4, 0.6)),
    ]


def test_per_object_per_run_and_per_scenario_run() -> None:
    timing = projection_timing([r for r in _runs() if r.mode == "with_projection"])
    assert timing is not None
    assert (timing["objects"], timing["projected_runs"]) == (4, 16)
    assert timing["total_s"] == pytest.approx(3.0)
    assert timing["per_object_s"]["median"] == pytest.approx(0.7)
    assert timing["per_object_s"]["max"] == pytest.approx(1.2)
    assert timing["per_object_s"]["p90"] == pytest.approx(1.08)
    assert timing["per_projected_run_s"]["median"] == pytest.approx(0.7 / 4)
    assert timing["per_scenario_run_s"] == [
        {"index": 0, "seed": 100, "seconds": pytest.approx(1.0)},
        {"index": 1, "seed": 101, "seconds": pytest.approx(2.0)},
    ]


def test_no_projection_no_timing() -> None:
    assert projection_timing([r for r in _runs() if r.mode == "without_projection"]) is None
    assert projection_timing([]) is None


def test_the_document_carries_it_for_the_modes_that_projected() -> None:
    doc = BenchmarkDocument.build(_runs(), ORDER, 10.0)
    data = json.loads(json.dumps(doc.to_json(), allow_nan=False))
    assert list(data["projection_timing"]) == ["with_projection"]
    assert data["projection_timing"]["with_projection"]["objects"] == 4
    again = BenchmarkDocument.from_json(data)  # computed again from the rows, not read
    assert again.to_json()["projection_timing"] == data["projection_timing"]
    without = BenchmarkDocument.build(_runs()[:1], ORDER, 1.0).to_json()
    assert "projection_timing" not in without


def test_rows_are_compared_without_their_wall_clock_fields() -> None:
    assert set(WALL_CLOCK_FIELDS) == {"projection_time", "inference_time"} < set(STORED_FIELDS)
    fast = BenchmarkDocument.build(_runs(), ORDER, 10.0)
    slow_runs = [_run("with_projection", 1, (8.0, 12.0)), _run("with_projection", 0, (4.0, 6.0))]
    slow = BenchmarkDocument.build([_runs()[0], *slow_runs], ORDER, 10.0)
    assert _comparable(fast, "with_projection") == _comparable(slow, "with_projection")
