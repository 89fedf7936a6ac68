"""The behaviour fingerprint: what the robot decides in a few of the benchmark's scenario runs.

``scripts/fingerprint`` runs the pairs :data:`PAIRS` of the default benchmark protocol
(``scripts/benchmark``: breakfast, mismatch reality, sampled order, the paper's projection with 4
runs on 2 workers; pair k is layout seed and seed 1000 + k) without projection and with
projection, on one node set reset between runs, through the benchmark's own code
(``foresight_ros.cli.benchmark_runs``). Of each object it keeps what the robot decided and what
came of it — success, failure count and types, the chosen arm and grasp, the parameters the real
execution used (base poses, target pose), the projection's runs and successes, the message and
the robot time — and none of the wall-clock fields. ``tests/test_behaviour_fingerprint.py``
compares that with the committed :data:`FINGERPRINT` and lists every difference.

The decisions depend on the CPU's floating-point kernels (numpy's SIMD dispatch and OpenBLAS's
core, see :func:`float_kernels`): the same commit decided differently on an Intel Xeon with
AVX-512 and on an AMD EPYC without. A fingerprint is therefore compared only with its kernels: on
a machine whose numpy dispatches to more targets (e.g. AVX-512 besides the fingerprint's X86_V3)
the comparison runs with those targets turned off (``NPY_DISABLE_CPU_FEATURES``, see
:func:`kernel_emulation`), which gives the fingerprint's kernels bit for bit.

Renewing (``scripts/fingerprint --renew``) is for a change of behaviour made on purpose; the
benchmark is then re-run and ``docs/results.*`` regenerated (README, "Behaviour fingerprint").
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from foresight_ros.benchmark_document import machine_info
from foresight_ros.benchmark_figures import MODES
from foresight_ros.cli.benchmark_options import scenario_plan
from foresight_ros.cli.benchmark_runs import RunSettings, RunSpec, System, Variant, repeated_run
from foresight_ros.float_kernels import float_kernels
from foresight_ros.results import ORIGIN_FIELDS, STORED_FIELDS, WALL_CLOCK_FIELDS

ROOT = Path(__file__).resolve().parents[1]
FINGERPRINT = ROOT / "tests" / "data" / "behaviour_fingerprint.json"
RESULTS = ROOT / "docs" / "results.json"

PAIRS = (14, 20)
"""Benchmark pairs (run index k: layout seed and seed 1000 + k), each without and with projection.
Both have rows in both modes that moved between the CPUs above (docs/results.json at 9d3c7c2)."""
LAYOUT_SEED = SEED = 1000
"""As ``scripts/benchmark``'s defaults (``--layout-seed``, ``--seed``)."""
SCENARIO = "breakfast"
REALITY = "mismatch"
ORDER = "sampled"
PROJECTION = "paper"
PROJECTION_RUNS = 4
WORKERS = 2
"""The benchmark's default is one per core; fixed here so that every machine runs the same set."""
TIMEOUT = 300.0
RETRIES = 2
DIGITS = 6
"""Decimals kept of floats (robot time, poses): the simulated time's sums differ in the last bit."""

ROW_FIELDS = (
    *(name for name in STORED_FIELDS if name not in WALL_CLOCK_FIELDS and name not in ORIGIN_FIELDS),
    "reprojections",
)
"""What the fingerprint keeps of a benchmark row (``foresight_ros.results.ObjectRow``), besides its
``parameters``; the wall-clock fields (``projection_time``, ``inference_time``) are left out, and so are
the failure origins (``failure_actions``, ``failure_phases``): read from the real tree afterwards, they
decide nothing, and the fingerprint was made before rows had them."""


EMULATION_VARIABLE = "NPY_DISABLE_CPU_FEATURES"
"""numpy reads it once, at import: the SIMD targets it must not dispatch to."""


def kernel_emulation(expected: Mapping[str, Any], here: Mapping[str, Any] | None = None) -> dict[str, str] | None:
    """The environment that gives this machine the ``expected`` float kernels: ``{}`` if it has them,
    ``None`` if it cannot (another OpenBLAS core, or a numpy target the fingerprint has and it lacks)."""
    here = here if here is not None else float_kernels()
    if here == expected:
        return {}
    if here.get("openblas_core") != expected.get("openblas_core"):
        return None
    mine, theirs = list(here.get("numpy_simd", [])), list(expected.get("numpy_simd", []))
    if not set(theirs) <= set(mine) or "unknown" in mine:
        return None
    return {EMULATION_VARIABLE: " ".join(t for t in mine if t not in theirs)}


def _plain(value: Any) -> Any:
    """``value`` as JSON data, floats rounded to :data:`DIGITS` decimals."""
    if isinstance(value, float):
        return round(value, DIGITS) + 0.0 if math.isfinite(value) else str(value)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def object_entry(row: Mapping[str, Any], parameters: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """One object's entry from a row's fields (those it has) and the parameters its execution used."""
    entry = {name: _plain(row[name]) for name in ROW_FIELDS if name in row}
    if parameters is not None:
        entry["parameters"] = _plain(parameters)
    return entry


def run_key(run: Mapping[str, Any]) -> str:
    return f"{run['mode']} layout {run['layout_seed']} seed {run['seed']}"


def protocol(pairs: Sequence[int] = PAIRS) -> dict[str, Any]:
    return {
        "scenario": SCENARIO,
        "reality": REALITY,
        "candidate_order": ORDER,
        "projection": PROJECTION,
        "projection_runs": PROJECTION_RUNS,
        "workers": WORKERS,
        "pairs": [{"index": k, "layout_seed": LAYOUT_SEED + k, "seed": SEED + k} for k in pairs],
    }


def _commit() -> str:
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=False).stdout

    head = git("rev-parse", "--short", "HEAD").strip()
    dirty = git("status", "--porcelain", "--untracked-files=no", "--", "packages")
    return head + (" (with uncommitted changes in packages/)" if dirty.strip() else "")


def measure(pairs: Sequence[int] = PAIRS, log_dir: Path | None = None) -> dict[str, Any]:
    """Run ``pairs`` in both modes on one node set, as ``scripts/benchmark`` runs them; the fingerprint."""

    variant = Variant("reference", "reference", REALITY, ORDER, None, PROJECTION)
    settings = RunSettings(scenario_plan(SCENARIO), WORKERS, PROJECTION_RUNS, TIMEOUT, False, variant)
    system = System(settings, log_dir or ROOT / "runs" / time.strftime("fingerprint-%Y%m%d-%H%M%S"))
    runs: list[dict[str, Any]] = []
    errors: list[str] = []
    commit = _commit()
    try:
        system.start()
        for k in pairs:
            spec = RunSpec(k, LAYOUT_SEED + k, SEED + k)
            for mode in MODES:
                run = repeated_run(system, mode, spec, retries=RETRIES, say=None)
                entry = {
                    "mode": mode,
                    "layout_seed": spec.layout_seed,
                    "seed": spec.seed,
                    "message": run.message,
                    "objects": [
                        object_entry({name: getattr(row, name) for name in ROW_FIELDS}, row.parameters)
                        for row in run.objects
                    ],
                }
                runs.append(entry)
                if run.error:
                    errors.append(f"{run_key(entry)}: {run.error}")
                print(f"fingerprint: {run_key(entry)}: {run.failures} failures, {run.message}", flush=True)
    finally:
        system.stop()
    return {
        "commit": commit,
        "machine": {"cpu_model": machine_info().cpu_model},
        "float_kernels": float_kernels(),
        "protocol": protocol(pairs),
        "runs": runs,
        "errors": errors,
    }


def _object_differences(key: str, i: int, x: Mapping[str, Any], y: Mapping[str, Any]) -> list[str]:
    what = f"{key}: object {i} ({x.get('object_type')})"
    lines = [
        f"{what} {name}: {x.get(name)!r} -> {y.get(name)!r}"
        for name in [*ROW_FIELDS, *sorted((set(x) | set(y)) - {*ROW_FIELDS, "parameters"})]
        if x.get(name) != y.get(name)
    ]
    px, py = x.get("parameters") or {}, y.get("parameters") or {}
    lines += [
        f"{what} parameter {p}: {px.get(p)!r} -> {py.get(p)!r}"
        for p in sorted(set(px) | set(py))
        if px.get(p) != py.get(p)
    ]
    return lines


def differences(expected: Mapping[str, Any], actual: Mapping[str, Any], limit: int = 60) -> list[str]:
    """Readable lines, ``expected -> actual``, for every difference of two fingerprints' decisions."""
    lines: list[str] = []
    if expected.get("protocol") != actual.get("protocol"):
        lines.append(f"protocol: {expected.get('protocol')} -> {actual.get('protocol')}")
    old = {run_key(r): r for r in expected.get("runs", [])}
    new = {run_key(r): r for r in actual.get("runs", [])}
    lines += [f"{key}: not run" for key in old if key not in new]
    lines += [f"{key}: not in the fingerprint" for key in new if key not in old]
    for key in [k for k in old if k in new]:
        a, b = old[key], new[key]
        if a.get("message") != b.get("message"):
            lines.append(f"{key}: message {a.get('message')!r} -> {b.get('message')!r}")
        objects_a, objects_b = a.get("objects", []), b.get("objects", [])
        if len(objects_a) != len(objects_b):
            lines.append(f"{key}: {len(objects_a)} objects -> {len(objects_b)}")
        for i, (x, y) in enumerate(zip(objects_a, objects_b)):
            lines += _object_differences(key, i, x, y)
    if len(lines) > limit:
        lines = [*lines[:limit], f"... and {len(lines) - limit} more"]
    return lines


def load(path: Path = FINGERPRINT) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="scripts/fingerprint",
        description="Run the behaviour fingerprint's scenario runs and compare them with "
        f"{FINGERPRINT.relative_to(ROOT)} (exit 1 on any difference), or renew it.",
    )
    parser.add_argument(
        "--renew",
        action="store_true",
        help="write what the robot decides now as the fingerprint (a change of behaviour on purpose: then re-run "
        "scripts/benchmark so that docs/results.* show it too)",
    )
    parser.add_argument("--json", type=Path, help="also write the measured fingerprint to this file")
    parser.add_argument("--pairs", help="other pair indices, comma-separated, to look at (nothing is compared)")
    parser.add_argument("--run-dir", type=Path, help="folder for node logs (default: runs/fingerprint-<time>)")
    args = parser.parse_args(argv)
    if args.renew and args.pairs:
        parser.error("--renew measures the fingerprint's own pairs; leave out --pairs")
    pairs = tuple(int(p) for p in args.pairs.split(",")) if args.pairs else PAIRS
    if not args.renew and FINGERPRINT.is_file() and EMULATION_VARIABLE not in os.environ:
        emulation = kernel_emulation(load()["float_kernels"])
        if emulation:  # numpy is imported already: run again with the fingerprint's kernels
            print(f"fingerprint: its float kernels: {EMULATION_VARIABLE}={emulation[EMULATION_VARIABLE]!r}")
            sys.stdout.flush()
            again = list(argv) if argv is not None else sys.argv[1:]
            os.execve(sys.executable, [sys.executable, __file__, *again], {**os.environ, **emulation})
    started = time.monotonic()
    measured = measure(pairs, args.run_dir)
    print(f"fingerprint: {len(measured['runs'])} scenario runs in {time.monotonic() - started:.1f} s", flush=True)
    text = json.dumps(measured, indent=1) + "\n"
    if args.json:
        args.json.write_text(text)
    if measured["errors"]:
        print("fingerprint: system errors, nothing compared:\n  " + "\n  ".join(measured["errors"]))
        return 1
    if args.pairs:
        return 0
    if args.renew:
        FINGERPRINT.parent.mkdir(parents=True, exist_ok=True)
        FINGERPRINT.write_text(text)
        print(f"fingerprint: renewed {FINGERPRINT}; re-run scripts/benchmark to regenerate docs/results.*")
        return 0
    expected = load()
    if expected.get("float_kernels") != measured["float_kernels"]:
        print(
            f"fingerprint: made with the float kernels {expected.get('float_kernels')}, this machine has "
            f"{measured['float_kernels']}: not comparable here"
        )
        return 1
    lines = differences(expected, measured)
    print("fingerprint: the same decisions" if not lines else "fingerprint: other decisions:\n  " + "\n  ".join(lines))
    return 1 if lines else 0


if __name__ == "__main__":
    os.environ.setdefault("FORESIGHT_ROOT", str(ROOT))
    sys.exit(main())
