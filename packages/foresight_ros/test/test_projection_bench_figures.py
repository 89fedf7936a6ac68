"""projection_bench's figures and JSON document (benchmarks/projection_bench_figures.py), and its /proc reader."""

from __future__ import annotations

import importlib
import json
import math
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
figures = importlib.import_module("projection_bench_figures")
cpu = importlib.import_module("projection_bench_cpu")


def _sample(wall: list[float], worker: list[float], per_object: list[float], cpu_use: object = None) -> object:
    return figures.Sample(
        wall=wall, worker=worker, projection_time=sum(per_object), runs=len(wall), per_object=per_object, cpu=cpu_use
    )


def _results() -> dict[str, tuple[object, object]]:
    one = _sample([0.10, 0.12, 0.11, 0.13], [0.09, 0.10, 0.10, 0.11], [0.23, 0.23])
    use = figures.CpuUse(0.3, {"executive": 0.04, "projection_world_w0": 0.2, "projection_world_w1": 0.2}, 0.5)
    two = _sample([0.12, 0.14, 0.12, 0.14], [0.10, 0.11, 0.10, 0.11], [0.15, 0.15], use)
    return {
        "in-process": (figures.Configuration("in-process", 1, None), _sample([0.08] * 4, [0.08] * 4, [0.16, 0.16])),
        "ROS, 1 worker": (figures.Configuration("ros", 1, None), one),
        "ROS, 2 workers": (figures.Configuration("ros", 2, None), two),
    }


def _document() -> dict[str, object]:
    return figures.bench_document(
        _results(),
        settings={"runs": 2, "rounds": 1, "workers": [1, 2]},
        cpus=2,
        load_start=[1.0, 0.5, 0.25],
        load_end=[1.5, 0.75, 0.3],
    )


def test_every_configuration_has_the_printed_figures() -> None:
    configs = {c["name"]: c for c in _document()["configurations"]}
    assert list(configs) == ["in-process", "ROS, 1 worker", "ROS, 2 workers"]
    two = configs["ROS, 2 workers"]
    assert (two["kind"], two["workers"], two["runs"]) == ("ros", 2, 4)
    assert two["wall_median_s"] == pytest.approx(0.13)
    assert two["worker_median_s"] == pytest.approx(0.105)
    assert two["messaging_median_s"] == pytest.approx(0.025)
    assert two["runs_per_s"] == pytest.approx(4 / 0.30)
    assert two["per_object"] == {"objects": 2, "median_s": 0.15, "p90_s": pytest.approx(0.15), "runs_per_object": 2.0}
    assert two["vs_1_worker"] == pytest.approx((4 / 0.30) / (4 / 0.46))
    assert configs["ROS, 1 worker"]["vs_1_worker"] == pytest.approx(1.0)
    assert configs["in-process"]["vs_1_worker"] == pytest.approx(1.0)  # its own kind's base
    assert "cpu" not in configs["ROS, 1 worker"]


def test_cpu_figures_are_per_projected_run_and_busy_cores() -> None:
    two = _document()["configurations"][2]["cpu"]
    assert two["elapsed_s"] == pytest.approx(0.3)
    assert two["busy_cores"] == pytest.approx(0.44 / 0.3)
    assert two["machine_busy_cores"] == pytest.approx(0.5 / 0.3)
    assert two["processes"]["executive"] == {"cpu_s": 0.04, "per_run_ms": pytest.approx(10.0)}
    assert list(two["processes"])[-1] == "executive"  # the busiest first


def test_a_configuration_without_its_one_worker_base_has_no_ratio() -> None:
    results = _results()
    del results["ROS, 1 worker"]
    configs = figures.bench_document(results, settings={}, cpus=2, load_start=[], load_end=[])["configurations"]
    assert configs[1]["vs_1_worker"] is None


def test_the_document_is_written_as_json_with_settings_and_machine(tmp_path: Path) -> None:
    document = _document()
    document["configurations"][0]["wall_p90_s"] = math.nan  # not JSON: written as null
    path = tmp_path / "bench.json"
    figures.write_json(path, document)
    data = json.loads(path.read_text())
    assert data["settings"] == {"runs": 2, "rounds": 1, "workers": [1, 2]}
    assert data["machine"] == {"cpus": 2, "load_average_start": [1.0, 0.5, 0.25], "load_average_end": [1.5, 0.75, 0.3]}
    assert data["configurations"][0]["wall_p90_s"] is None
    assert data["configurations"][2]["cpu"]["processes"]["projection_world_w0"]["per_run_ms"] == pytest.approx(50.0)
    assert "paired" not in data


def test_the_tables_are_rendered_from_the_document() -> None:
    text = figures.tables(_document())
    assert "| ROS, 2 workers | 4 | 0.130 |" in text
    assert "| in-process | 4 | 0.080 | 0.080 | 0.080 | 0.000 | 12.5 | - |" in text
    assert "1.53x" in text
    assert "| configuration | busy | machine | executive | projection_world_w0 | projection_world_w1 |" in text
    assert "| ROS, 2 workers | 1.47 | 1.67 | 10.0 | 50.0 | 50.0 |" in text


def test_scenes_off_and_on_are_put_side_by_side() -> None:
    off = _sample([0.10] * 2, [0.09] * 2, [0.2])
    on = _sample([0.11] * 2, [0.10] * 2, [0.22])
    results = {
        "ROS, 1 worker, scenes off": (figures.Configuration("ros", 1, False), off),
        "ROS, 1 worker, scenes on": (figures.Configuration("ros", 1, True), on),
    }
    text = figures.tables(figures.bench_document(results, settings={}, cpus=2, load_start=[], load_end=[]))
    assert "| ROS, 1 worker | 2 / 2 | 0.1000 | 0.1100 | 1.100 | 0.2000 | 0.2200 | 1.100 |" in text


def test_merged_samples_add_runs_and_cpu() -> None:
    a = _sample([0.1], [0.09], [0.1], figures.CpuUse(1.0, {"executive": 0.5}, 1.5))
    b = _sample([0.2], [0.19], [0.2], figures.CpuUse(2.0, {"executive": 0.25, "bench": 0.1}, 2.5))
    merged = a.merged(b)
    assert (merged.runs, merged.wall, merged.projection_time) == (2, [0.1, 0.2], pytest.approx(0.3))
    assert merged.cpu == figures.CpuUse(3.0, {"executive": 0.75, "bench": 0.1}, 4.0)
    assert a.merged(_sample([0.3], [0.3], [0.3])).cpu == a.cpu


def test_process_and_machine_cpu_are_read_from_proc(tmp_path: Path) -> None:
    tick = cpu._TICK
    (tmp_path / "42").mkdir()
    # the command name may hold spaces and parentheses; utime and stime are fields 14 and 15
    fields = ["S", *["0"] * 10, str(int(3 * tick)), str(int(tick)), *["0"] * 30]
    (tmp_path / "42" / "stat").write_text("42 (python3 (x) y) " + " ".join(fields) + "\n")
    assert cpu.process_cpu(42, tmp_path) == pytest.approx(4.0)
    assert cpu.process_cpu(43, tmp_path) == 0.0  # gone
    t = int(tick)
    (tmp_path / "stat").write_text(f"cpu  {t} 0 {t} {5 * t} {t} 0 0 0 0 0\ncpu0 1 2 3\n")
    assert cpu.machine_busy(tmp_path) == pytest.approx(2.0)


def test_the_schedule_bound_counts_the_idle_worker_at_each_objects_end() -> None:
    assert figures.makespan([0.1, 0.1, 0.1, 0.1], 2) == pytest.approx(0.2)
    assert figures.makespan([0.3, 0.1, 0.1, 0.1], 2) == pytest.approx(0.3)  # in order, to the first free one
    assert figures.makespan([0.1, 0.2], 4) == pytest.approx(0.2)
    assert figures.schedule_bound([[0.1] * 4, [0.3, 0.1, 0.1, 0.1]], 2) == pytest.approx(1.0 / 0.5)
    assert figures.schedule_bound([[0.3, 0.1, 0.1, 0.1]], 2) == pytest.approx(0.6 / 0.3)
    assert figures.schedule_bound([[0.4, 0.1, 0.1]], 2) == pytest.approx(0.6 / 0.4)
    assert figures.schedule_bound([], 2) is None


def test_one_worker_configurations_report_their_schedule_bound() -> None:
    results = _results()
    results["ROS, 1 worker"][1].object_runs = [[0.1, 0.1, 0.1, 0.1], [0.4, 0.1, 0.1]]
    document = figures.bench_document(results, settings={}, cpus=2, load_start=[], load_end=[])
    one = document["configurations"][1]
    assert one["schedule_bound_vs_1_worker"]["2"] == pytest.approx(1.0 / 0.6)
    assert one["schedule_bound_vs_1_worker"]["4"] == pytest.approx(1.0 / 0.5)
    assert "schedule_bound_vs_1_worker" not in document["configurations"][2]  # 2 workers
    assert "| ROS, 1 worker | 1.67x | 1.67x | 2.00x |" in figures.tables(document)
