"""The benchmark CLI: input errors, scenario plans, and one small run of the real system."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
import yaml
from foresight_ros.benchmark_report import ObjectRow
from foresight_ros.cli.benchmark import _system_error, main, scenario_plan
from foresight_world.scenario import SCENARIO_DIR, ScenarioError

if TYPE_CHECKING:
    from conftest import Processes


def _usage_error(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main(list(args))
    assert exit_info.value.code == 2
    return capsys.readouterr().err


def test_bad_input_is_refused_with_a_reason(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert "no scenario file" in _usage_error(capsys, "--scenario", str(tmp_path / "nowhere.yaml"))
    assert "no scenario named 'nope' (shipped: breakfast, island_kitchen" in _usage_error(capsys, "--scenario", "nope")
    (tmp_path / "bad.yaml").write_text("name: bad\nobjects: 3\n")
    assert "bad.yaml" in _usage_error(capsys, "--scenario", str(tmp_path / "bad.yaml"))
    assert "--runs must be at least 1, not 0" in _usage_error(capsys, "--runs", "0")
    assert "--projection-runs must be 1..64" in _usage_error(capsys, "--projection-runs", "0")
    assert "--workers must be at least 1" in _usage_error(capsys, "--workers", "-2")
    assert "--seed must be" in _usage_error(capsys, "--seed", "-1")
    assert "--objects: toast not in scenario breakfast" in _usage_error(capsys, "--objects", "milk,toast")
    assert "--objects: give at least one" in _usage_error(capsys, "--objects", ",")
    assert "--retries must be 0 or more" in _usage_error(capsys, "--retries", "-1")
    assert "invalid int value" in _usage_error(capsys, "--runs", "many")
    (tmp_path / "file").write_text("")
    assert "is not a folder" in _usage_error(capsys, "--output-dir", str(tmp_path / "file"))
    assert "cannot read" in _usage_error(capsys, "--from-json", str(tmp_path / "missing.json"))


def test_scenario_plans_come_from_the_scenario_file(tmp_path: Path) -> None:
    breakfast = scenario_plan("breakfast")
    assert breakfast.order == ("milk", "cup", "cereal", "bowl", "spoon")
    assert set(breakfast.targets.values()) == {"table"}
    assert breakfast.node_arg == "breakfast"
    island = scenario_plan(str(SCENARIO_DIR / "island_kitchen.yaml"))
    assert set(island.targets.values()) == {"island"}
    assert Path(island.node_arg).is_absolute()
    data = yaml.safe_load((SCENARIO_DIR / "breakfast.yaml").read_text())
    del data["targets"]["cup-1"]
    broken = tmp_path / "no_cup_target.yaml"
    broken.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match="cup-1 has no entry under targets"):
        scenario_plan(str(broken))


def test_system_errors_are_told_apart_from_plan_failures() -> None:
    order = ("milk", "cup")
    delivered = ObjectRow("milk", True, 2)
    undeliverable = ObjectRow("cup", False, 9, failure_type="object-undeliverable")
    assert _system_error([delivered, undeliverable], order, "not delivered: cup") == ""
    assert _system_error([delivered], order, "x") == "the executive ended after 1 of 2 objects: x"
    assert _system_error([], order, "executive-busy: another goal is running").startswith("the executive ended after 0")
    busy = ObjectRow("cup", False, 0, failure_type="backend-unavailable")
    assert _system_error([delivered, busy], order, "") == "cup: backend-unavailable"


@pytest.mark.system
def test_one_run_per_mode_writes_every_output(processes: Processes, tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = processes.python(
        "benchmark",
        "-m",
        "foresight_ros.cli.benchmark",
        "--runs",
        "1",
        "--projection-runs",
        "2",
        "--workers",
        "1",
        "--seed",
        "3",
        "--objects",
        "cereal,cup",
        "--json",
        str(out / "r.json"),
        "--output-dir",
        str(out),
        "--run-dir",
        str(tmp_path / "runs"),
    )
    try:
        code = proc.wait(timeout=150)
    except subprocess.TimeoutExpired:
        pytest.fail(f"benchmark did not finish; output in {tmp_path / 'benchmark.log'}")
    log = (tmp_path / "benchmark.log").read_text()
    assert code == 0, log
    assert "[without projection] run 1/1 seed 3:" in log
    assert "[with projection] run 1/1 seed 3:" in log
    doc = json.loads((out / "r.json").read_text())
    for mode in ("without_projection", "with_projection"):
        assert doc[mode]["runs"] == 1
        assert doc[mode]["seeds"] == [3]
        assert list(doc[mode]["objects"]) == ["cereal", "cup"]
        assert doc[mode]["total"]["runtime_s"] > 0
    assert doc["without_projection"]["total"]["projection_time_s"] == 0.0
    assert doc["with_projection"]["total"]["projection_time_s"] > 0.0
    assert 0 < doc["with_projection"]["total"]["projection_runs"] <= 2 * 2
    assert [o["object_type"] for o in doc["raw"][0]["objects"]] == ["cereal", "cup"]
    assert doc["wall_time_s"] > 0
    assert (out / "results.png").read_bytes()[:4] == b"\x89PNG"
    text = (out / "results.md").read_text()
    assert "(Table VI)" in text
    assert "](results.png)" in text
