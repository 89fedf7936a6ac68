"""The benchmark CLI: options and their defaults, input errors, scenario plans, run pairs, ablation
variants, and one small run of the real system on one node set."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
import yaml
from foresight_ros.cli.benchmark import ablation_variants, main
from foresight_ros.cli.benchmark_options import TUNING, parse_options, scenario_plan
from foresight_ros.cli.benchmark_runs import RunSpec, Variant, run_specs, system_error
from foresight_ros.results import ObjectRow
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
    shipped = "shipped: breakfast, breakfast_jam, galley_kitchen, island_kitchen"
    assert f"no scenario named 'nope' ({shipped}" in _usage_error(capsys, "--scenario", "nope")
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
    assert "--layouts must be 0 (the scenario's own layout) or more, not -1" in _usage_error(capsys, "--layouts", "-1")
    assert "--layout-seed must be 0..2147483617" in _usage_error(capsys, "--layout-seed", "-5")
    assert "--reach-margin must be 0..0.2 m, not 0.5" in _usage_error(capsys, "--reach-margin", "0.5")
    assert "invalid choice: 'perfect'" in _usage_error(capsys, "--reality", "perfect")
    assert "invalid choice: 'random'" in _usage_error(capsys, "--order", "random")
    assert "--ablations runs both modes" in _usage_error(capsys, "--ablations", "--modes", "with")
    assert "--ablations-json: " in _usage_error(capsys, "--ablations-json", str(tmp_path))
    # several problems are reported together
    both = _usage_error(capsys, "--runs", "0", "--layouts", "-2")
    assert "--runs must be at least 1" in both and "--layouts must be 0" in both


def test_defaults_are_the_honest_protocol_on_seeds_nobody_tuned_on(tmp_path: Path) -> None:
    args = parse_options([], tmp_path)
    assert (args.runs, args.layouts) == (30, 30)
    assert (args.reality, args.order, args.reach_margin) == ("mismatch", "sampled", None)
    assert args.modes == "both"
    assert args.json == tmp_path / "docs" / "results.json"
    assert args.ablations_json == tmp_path / "docs" / "ablations.json"
    specs = run_specs(args.runs, args.layouts, args.layout_seed, args.seed)
    assert len({s.layout_seed for s in specs}) == 30
    tuned = {(ls, s) for ls in TUNING.layout_seeds for s in TUNING.seeds}
    assert not tuned & {(s.layout_seed, s.seed) for s in specs}
    assert min(s.seed for s in specs) > max(TUNING.seeds)
    ablations = parse_options(["--ablations"], tmp_path)
    assert ablations.runs < 30  # five variants × two modes; see ABLATION_RUNS
    assert parse_options(["--ablations", "--runs", "7"], tmp_path).runs == 7
    chosen = parse_options(
        ["--reality", "noise", "--order", "fixed", "--reach-margin", "0", "--layouts", "0", "--objects", "cup"],
        tmp_path,
    )
    assert (chosen.reality, chosen.order, chosen.reach_margin, chosen.layouts) == ("noise", "fixed", 0.0, 0)
    assert chosen.plan.order == ("cup",)


def test_run_i_uses_layout_i_mod_n_and_seed_s_plus_i() -> None:
    assert run_specs(5, 2, 100, 7) == [
        RunSpec(0, 100, 7),
        RunSpec(1, 101, 8),
        RunSpec(2, 100, 9),
        RunSpec(3, 101, 10),
        RunSpec(4, 100, 11),
    ]
    assert [s.layout_seed for s in run_specs(3, 0, 100, 0)] == [-1, -1, -1]


def test_ablation_variants_change_one_choice_each() -> None:
    reference = Variant("reference", "reference", "mismatch", "sampled", None)
    variants = ablation_variants(reference, 0.015)
    assert variants[0] == reference
    changes = {v.name: {k: getattr(v, k) for k in ("reality", "candidate_order", "reach_margin")} for v in variants[1:]}
    assert changes == {
        "reality-ideal": {"reality": "ideal", "candidate_order": "sampled", "reach_margin": None},
        "reality-noise": {"reality": "noise", "candidate_order": "sampled", "reach_margin": None},
        "no-reach-margin": {"reality": "mismatch", "candidate_order": "sampled", "reach_margin": 0.0},
        "order-fixed": {"reality": "mismatch", "candidate_order": "fixed", "reach_margin": None},
    }
    off = ablation_variants(Variant("reference", "reference", "ideal", "fixed", 0.0), 0.015)
    assert {v.name for v in off} == {"reference", "reality-noise", "reality-mismatch", "reach-margin", "order-sampled"}
    assert next(v for v in off if v.name == "reach-margin").reach_margin == 0.015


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
    assert system_error([delivered, undeliverable], order, "not delivered: cup") == ""
    assert system_error([delivered], order, "x") == "the executive ended after 1 of 2 objects: x"
    assert system_error([], order, "executive-busy: another goal is running").startswith("the executive ended after 0")
    busy = ObjectRow("cup", False, 0, failure_type="backend-unavailable")
    assert system_error([delivered, busy], order, "") == "cup: backend-unavailable"
    unprojected = ObjectRow("cup", True, 0, message="delivered (without projection: no healthy worker)")
    assert system_error([delivered, unprojected], order, "") == "cup: projection unavailable: no healthy worker"


@pytest.mark.system
def test_one_run_per_mode_writes_every_output(processes: Processes, tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = processes.python(
        "benchmark",
        "-m",
        "foresight_ros.cli.benchmark",
        "--runs",
        "2",
        "--projection-runs",
        "2",
        "--workers",
        "1",
        "--seed",
        "3",
        "--layouts",
        "2",
        "--layout-seed",
        "5000",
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
    for run, layout, seed in ((1, 5000, 3), (2, 5001, 4)):
        for mode in ("without projection", "with projection"):
            assert f"[{mode}] run {run}/2 layout {layout} seed {seed}:" in log
    assert (
        log.index("[without projection] run 1/2")
        < log.index("[with projection] run 1/2")
        < log.index("[without projection] run 2/2")
    )  # interleaved per pair
    doc = json.loads((out / "r.json").read_text())
    for mode in ("without_projection", "with_projection"):
        assert doc[mode]["runs"] == 2
        assert doc[mode]["seeds"] == [3, 4]
        assert doc[mode]["layout_seeds"] == [5000, 5001]
        assert list(doc[mode]["objects"]) == ["cereal", "cup"]
        assert doc[mode]["total"]["runtime_s"] > 0
        assert set(doc[mode]["total"]["intervals"]) >= {"failures_per_run", "success_rate"}
    assert doc["comparison"]["pairs"] == 2
    assert doc["without_projection"]["total"]["projection_time_s"] == 0.0
    assert doc["with_projection"]["total"]["projection_time_s"] > 0.0
    assert 0 < doc["with_projection"]["total"]["projection_runs"] <= 2 * 2 * 2
    assert [o["object_type"] for o in doc["raw"][0]["objects"]] == ["cereal", "cup"]
    assert doc["protocol"]["restarts"] == []
    assert len(doc["protocol"]["startup_wall_s"]) == 1  # one node set served all four runs
    assert doc["protocol"]["reality"] == "mismatch"
    assert doc["wall_time_s"] > 0
    assert (out / "results.png").read_bytes()[:4] == b"\x89PNG"
    text = (out / "results.md").read_text()
    assert "(Table VI)" in text
    assert "](results.png)" in text
    assert "Node restarts after a system error:** 0." in text
