"""No silent change of behaviour: a few benchmark pairs decide as tests/data/behaviour_fingerprint.json says.

A change of what the robot decides fails here until the fingerprint is renewed on purpose
(``scripts/fingerprint --renew``, then ``scripts/benchmark`` for docs/results.*; README,
"Behaviour fingerprint")."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import behaviour_fingerprint as fp
import pytest
from foresight_ros.benchmark_figures import MODES
from foresight_ros.cli.benchmark_options import parse_options

RENEW = "scripts/fingerprint --renew (then scripts/benchmark for docs/results.*)"
FINGERPRINT_DEADLINE = 280.0
"""Seconds the fingerprint's own process may take (its 4 scenario runs take about 1 minute)."""


def _emulation(fingerprint: dict[str, Any]) -> dict[str, str]:
    """The environment with the fingerprint's float kernels here; skips where the machine cannot have them."""
    emulation = fp.kernel_emulation(fingerprint["float_kernels"])
    if emulation is None:
        pytest.skip(
            f"the fingerprint was made with the float kernels {fingerprint['float_kernels']}, this machine has "
            f"{fp.float_kernels()}: the robot's decisions depend on them (README, 'Behaviour fingerprint')"
        )
    return emulation


def test_a_machine_with_more_simd_targets_emulates_the_fingerprints_kernels() -> None:
    avx2 = {"numpy_simd": ["X86_V3"], "openblas_core": "Haswell"}
    avx512 = {"numpy_simd": ["X86_V3", "X86_V4", "AVX512_ICL"], "openblas_core": "Haswell"}
    assert fp.kernel_emulation(avx2, avx2) == {}
    assert fp.kernel_emulation(avx2, avx512) == {fp.EMULATION_VARIABLE: "X86_V4 AVX512_ICL"}
    assert fp.kernel_emulation(avx512, avx2) is None  # a target it lacks cannot be had
    assert fp.kernel_emulation(avx2, {**avx512, "openblas_core": "SkylakeX"}) is None


def test_the_fingerprint_is_of_the_benchmark_protocol_in_both_modes(tmp_path: Path) -> None:
    fingerprint = fp.load()
    benchmark = parse_options([], tmp_path)  # scripts/benchmark's defaults
    assert (
        benchmark.reality,
        benchmark.order,
        benchmark.projection,
        benchmark.projection_runs,
    ) == (fp.REALITY, fp.ORDER, fp.PROJECTION, fp.PROJECTION_RUNS)
    assert (benchmark.layout_seed, benchmark.seed, benchmark.plan.name) == (fp.LAYOUT_SEED, fp.SEED, fp.SCENARIO)
    assert fingerprint["protocol"] == fp.protocol(), f"the fingerprint is of another protocol: {RENEW}"
    assert fingerprint["errors"] == []
    expected = [(mode, fp.LAYOUT_SEED + k, fp.SEED + k) for k in fp.PAIRS for mode in MODES]
    assert [(r["mode"], r["layout_seed"], r["seed"]) for r in fingerprint["runs"]] == expected
    for run in fingerprint["runs"]:
        assert [o["object_type"] for o in run["objects"]] == list(benchmark.plan.order), fp.run_key(run)
        for entry in run["objects"]:
            assert set(entry) == {*fp.ROW_FIELDS, "parameters"}
            assert "projection_time" not in entry and "inference_time" not in entry  # wall clock
    with_projection = [o for r in fingerprint["runs"] if r["mode"] == "with_projection" for o in r["objects"]]
    assert all(o["projection_runs"] > 0 for o in with_projection)


def _run(mode: str, pair: int, arm: str) -> dict[str, Any]:
    """A fingerprint's run of two objects (made up: the test must not depend on the committed data)."""
    base = {"frame": "map", "orientation": [0.0, 0.0, 0.0, 1.0], "position": [1.4, 1.14, 0.0]}
    objects = [
        fp.object_entry(
            {
                "object_type": name,
                "success": True,
                "failures": 1,
                "failure_type": "",
                "failure_types": ["manipulation-pose-unreachable"],
                "arm": arm,
                "grasp": "top",
                "projection_runs": 4 if mode == "with_projection" else 0,
                "projection_successes": 3 if mode == "with_projection" else 0,
                "reprojections": 0,
                "message": "delivered",
                "execution_time": 30.25,
            },
            {"arm": arm, "grasp": "top", "fetch-robot-location": base},
        )
        for name in ("bowl", "spoon")
    ]
    return {"mode": mode, "layout_seed": 1000 + pair, "seed": 1000 + pair, "message": "table set", "objects": objects}


def test_differences_name_each_changed_decision() -> None:
    fingerprint = {"protocol": fp.protocol(), "runs": [_run(m, k, "left") for k in fp.PAIRS for m in MODES]}
    assert fp.differences(fingerprint, copy.deepcopy(fingerprint)) == []
    changed = copy.deepcopy(fingerprint)
    run = changed["runs"][1]
    bowl = run["objects"][0]
    bowl["arm"] = "right"
    bowl["failures"] = 2
    bowl["parameters"]["fetch-robot-location"]["position"] = [1.4, 1.15, 0.0]
    run["objects"][1]["execution_time"] += 0.5
    run["message"] = "not delivered: spoon"
    del changed["runs"][2]
    lines = fp.differences(fingerprint, changed)
    key = fp.run_key(run)
    assert lines == [
        f"{fp.run_key(fingerprint['runs'][2])}: not run",
        f"{key}: message 'table set' -> 'not delivered: spoon'",
        f"{key}: object 0 (bowl) failures: 1 -> 2",
        f"{key}: object 0 (bowl) arm: 'left' -> 'right'",
        f"{key}: object 0 (bowl) parameter fetch-robot-location: {{'frame': 'map', 'orientation': [0.0, 0.0, 0.0, 1.0],"
        " 'position': [1.4, 1.14, 0.0]} -> {'frame': 'map', 'orientation': [0.0, 0.0, 0.0, 1.0],"
        " 'position': [1.4, 1.15, 0.0]}",
        f"{key}: object 1 (spoon) execution_time: 30.25 -> 30.75",
    ]
    other = {**fingerprint, "protocol": fp.protocol((1,))}
    assert fp.differences(fingerprint, other)[0].startswith("protocol: ")
    # the last bits of floats are not behaviour: entries keep DIGITS decimals
    assert fp.object_entry({"execution_time": 56.40681836330066}) == fp.object_entry(
        {"execution_time": 56.406818363300715}
    )


def test_the_published_rows_are_the_fingerprints() -> None:
    """docs/results.json has the fingerprint's rows for its pairs: renewing it means re-running the benchmark."""
    fingerprint = fp.load()
    results = json.loads(fp.RESULTS.read_text())
    published, made_with = results["machine"].get("float_kernels"), fingerprint.get("float_kernels")
    if published is None:  # a document from before the kernels were recorded: the CPU model must do
        published, made_with = results["machine"]["cpu_model"], fingerprint.get("machine", {}).get("cpu_model")
    if published != made_with:
        pytest.skip(f"docs/results.json was measured with {published!r}, the fingerprint with {made_with!r}")
    workers = results["workers"]
    if workers != fp.WORKERS:
        pytest.skip(f"docs/results.json was measured with {workers} workers, the fingerprint with {fp.WORKERS}")
    rows = {(r["mode"], r["layout_seed"], r["seed"]): r for r in results["raw"]}
    for run in fingerprint["runs"]:
        key = (run["mode"], run["layout_seed"], run["seed"])
        assert key in rows, f"docs/results.json has no {fp.run_key(run)}: re-run scripts/benchmark"
        stored = [fp.object_entry(row) for row in rows[key]["objects"]]
        expected = [{k: v for k, v in o.items() if k in stored[i]} for i, o in enumerate(run["objects"])]
        published_run = {**run, "objects": stored, "message": rows[key]["message"]}
        lines = fp.differences({"runs": [{**run, "objects": expected}]}, {"runs": [published_run]})
        assert not lines, (
            "docs/results.json is not the fingerprint's behaviour; re-run scripts/benchmark:\n" + "\n".join(lines)
        )


@pytest.mark.system
def test_the_robot_decides_as_the_fingerprint_says(tmp_path: Path) -> None:
    fingerprint = fp.load()
    emulation = _emulation(fingerprint)
    if emulation:  # numpy is imported here already: measure in a process that starts with those kernels
        out = tmp_path / "measured.json"
        command = [sys.executable, str(Path(fp.__file__)), "--json", str(out), "--run-dir", str(tmp_path / "runs")]
        done = subprocess.run(command, env={**os.environ, **emulation}, timeout=FINGERPRINT_DEADLINE, check=False)
        assert out.is_file(), f"the fingerprint's process wrote nothing (exit code {done.returncode})"
        measured = json.loads(out.read_text())
        assert measured["float_kernels"] == fingerprint["float_kernels"], measured["float_kernels"]
    else:
        measured = fp.measure(fp.PAIRS, tmp_path / "runs")
        (tmp_path / "measured.json").write_text(json.dumps(measured, indent=1))
    assert measured["errors"] == [], f"system errors, nothing compared: {measured['errors']}"
    lines = fp.differences(fingerprint, measured)
    assert not lines, (
        f"the robot decides otherwise than {fp.FINGERPRINT.relative_to(fp.ROOT)} (made at {fingerprint['commit']}); "
        f"if that is on purpose: {RENEW}\n  " + "\n  ".join(lines)
    )
