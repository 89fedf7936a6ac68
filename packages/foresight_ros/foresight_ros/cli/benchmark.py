"""``benchmark``: the scenario R times without and R times with projection, on the real system.

One node set (pr2_motion as the reality stand-in, perception_stub, W projection_world workers,
the executive; started like ``demo``) serves every scenario run. Run i uses layout i mod N
(a random layout from layout seed L + i mod N, or the scenario's own with ``--layouts 0``) and
seed S + i; it resets the stand-in (layout, seed, reality mode), the perception stub (seed + 1)
and the executive (seed), then sends one SetTable goal. Both modes run every (layout, seed)
pair, interleaved (without, then with). The nodes are restarted only after a system error (a
node died or did not answer, a lost goal), and every restart is reported.

``--ablations`` runs the same pairs under variants of the protocol (reality ideal / noise /
mismatch, reach margin off, the other candidate order), each on a fresh node set.

The figures go to a JSON file, the paper's Tables IV–VII, a plot like its Fig. 5 and the
protocol to ``results.md`` / ``results.png`` (:mod:`foresight_ros.benchmark_report`).

Exit code 0 when every scenario run completed (whatever it delivered), 1 when a run ended with a
system error even after restarting the nodes, 2 on bad input, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml
from foresight_world.scenario import SCENARIO_DIR, ScenarioError, load_scenario, scenario_path

from ..benchmark_figures import MODE_TITLES, MODES, ScenarioRun, benchmark_document, machine_info, reaggregate
from ..benchmark_plot import plot_comparison
from ..benchmark_projection_modes import PROJECTION_MODES
from ..benchmark_report import results_markdown
from ..benchmark_tables import markdown_tables
from ..goals import MAX_PROJECTION_RUNS
from .benchmark_runs import (
    NodeSetError,
    Restart,
    RunSettings,
    RunSpec,
    Say,
    ScenarioPlan,
    System,
    Variant,
    repeated_run,
    run_specs,
)

__all__ = ["ablation_variants", "main", "parse_options", "scenario_plan"]

MAX_SEED = 2**31 - 1
"""The nodes' seed parameters are limited to 0..2^31-1 (perception uses seed + 1)."""

MODE_CHOICES = {"both": MODES, "without": (MODES[0],), "with": (MODES[1],)}
REALITIES = ("ideal", "noise", "mismatch")
ORDERS = ("sampled", "fixed")
MAX_REACH_MARGIN = 0.2
"""The projection_world's ``reach_margin`` range is 0..0.2 m."""

HEADLINE_RUNS = 30
"""Scenario runs per mode of the headline run (DESIGN §8: at least 30)."""
ABLATION_RUNS = 15
"""Scenario runs per mode and variant of ``--ablations``: 30 + 30 runs took 526 s here, so five
variants × 2 modes × 30 runs would take about 44 min; 15 pairs keep them near 22 min."""
ABLATION_NOTE = (
    "Fewer pairs than the headline's 30 so that the ablations take about 20 min on this machine (30 + 30 runs took "
    "526 s, so 5 variants × 2 modes × 30 runs would take about 44 min); their intervals are wider accordingly."
)
DEFAULT_SEED = 1000
DEFAULT_LAYOUT_SEED = 1000
"""Seeds and layout seeds of the headline run: not the tuning set (TUNING)."""
TUNING = {
    "scenario": "breakfast",
    "layout_seeds": [-1],
    "seeds": list(range(10)),
    "what": "the costmap σ, the reach margin, the table band, the spoon's target and the search order",
}
"""What the project's tuning used: the breakfast scenario's own layout with seeds 0–9."""


def scenario_plan(source: str) -> ScenarioPlan:
    """Object order (the scenario's objects in file order) and target locations of a scenario.

    Raises :class:`ScenarioError` for a missing or malformed file or an object without a target.
    """
    path = Path(source)
    if not path.exists():
        if path.suffix or len(path.parts) > 1:
            raise ScenarioError(f"no scenario file {path}")
        if not scenario_path(source).is_file():
            shipped = ", ".join(sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml")))
            raise ScenarioError(f"no scenario named {source!r} (shipped: {shipped}) and no file of that name")
    try:
        scenario = load_scenario(source)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {error}") from None
    node_arg = str(path.resolve()) if path.exists() else source
    targets: dict[str, str] = {}
    for obj in scenario.objects:
        target = scenario.targets.get(obj.name)
        if target is None:
            raise ScenarioError(f"{scenario.name}: object {obj.name} has no entry under targets")
        if targets.setdefault(obj.type, target.location) != target.location:
            raise ScenarioError(
                f"{scenario.name}: objects of type {obj.type} go to different locations "
                f"({targets[obj.type]}, {target.location}); the executive transports by type"
            )
    if not scenario.objects:
        raise ScenarioError(f"{scenario.name}: no objects to transport")
    return ScenarioPlan(scenario.name, node_arg, tuple(o.type for o in scenario.objects), targets)


def _only(plan: ScenarioPlan, objects: str) -> ScenarioPlan:
    """``plan`` with only the comma-separated object types of ``objects``, in that order."""
    order = tuple(o.strip() for o in objects.split(",") if o.strip())
    if not order:
        raise ValueError("give at least one object type")
    unknown = [o for o in order if o not in plan.targets]
    if unknown:
        raise ValueError(f"{', '.join(unknown)} not in scenario {plan.name} (objects: {', '.join(plan.order)})")
    return replace(plan, order=order, targets={o: plan.targets[o] for o in order})


def ablation_variants(reference: Variant, default_margin: float) -> list[Variant]:
    """The reference and each change of one design choice: the other reality modes, the reach
    margin off (or on at ``default_margin`` when the reference has it off), the other order."""
    variants = [reference]
    for reality in REALITIES:
        if reality != reference.reality:
            variants.append(replace(reference, name=f"reality-{reality}", title=f"reality {reality}", reality=reality))
    margin = default_margin if reference.reach_margin is None else reference.reach_margin
    if margin > 0:
        variants.append(replace(reference, name="no-reach-margin", title="reach margin off", reach_margin=0.0))
    else:
        variants.append(replace(reference, name="reach-margin", title="reach margin on", reach_margin=default_margin))
    other = next(o for o in ORDERS if o != reference.candidate_order)
    variants.append(replace(reference, name=f"order-{other}", title=f"{other} order", candidate_order=other))
    return variants


def _default_margin() -> float:
    from foresight_world.projection import REACH_MARGIN

    return float(REACH_MARGIN)


def _reality_parameters(reality: str) -> dict[str, Any]:
    """The magnitudes of a reality mode (``foresight_world.reality.reality_model``), flat; {} if unknown."""
    try:
        from foresight_world.reality import reality_model  # type: ignore[attr-defined]

        model = asdict(reality_model(reality))
    except (ImportError, ValueError, TypeError):
        return {}
    return {
        f"{part}.{key}": value
        for part, values in model.items()
        if isinstance(values, dict)
        for key, value in values.items()
    }


def _parser(root: Path) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="benchmark",
        description="Run a table-setting scenario R times without and R times with projection over random layouts "
        "on one node set (reset between runs) and report the paper's Tables IV-VII and Fig. 5 with 95 % bootstrap "
        "intervals.",
    )
    parser.add_argument("--scenario", default="breakfast", help="scenario name or YAML file (default: breakfast)")
    parser.add_argument(
        "--objects",
        default=None,
        metavar="TYPE,...",
        help="transport only these object types, in this order (default: all of the scenario's, in its order)",
    )
    parser.add_argument(
        "--runs",
        type=int,
        default=None,
        help=f"scenario runs per mode (default: {HEADLINE_RUNS}; {ABLATION_RUNS} per variant with --ablations)",
    )
    parser.add_argument(
        "--layouts",
        type=int,
        default=HEADLINE_RUNS,
        help=f"random layouts generated from the scenario; run i uses layout i mod N; 0 = the scenario's own "
        f"fixed layout (default: {HEADLINE_RUNS})",
    )
    parser.add_argument(
        "--layout-seed",
        type=int,
        default=DEFAULT_LAYOUT_SEED,
        help=f"layout i uses layout seed L+i (default: {DEFAULT_LAYOUT_SEED}; tuning used the scenario's own layout)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=DEFAULT_SEED,
        help=f"seed S; run i uses S+i in both modes (default: {DEFAULT_SEED}; tuning used seeds 0-9)",
    )
    parser.add_argument(
        "--reality",
        choices=REALITIES,
        default="mismatch",
        help="how reality differs from the robot's model (default: mismatch)",
    )
    parser.add_argument(
        "--order",
        choices=ORDERS,
        default="sampled",
        help="order of the rules' arm and grasp candidates (default: sampled, the paper's baseline)",
    )
    parser.add_argument(
        "--reach-margin",
        type=float,
        default=None,
        metavar="M",
        help="reach margin of the projection worlds in metres, 0 = off (default: the workers' default)",
    )
    parser.add_argument(
        "--ablations",
        action="store_true",
        help="run the ablation variants (reality ideal/noise/mismatch, reach margin off, the other order) on the "
        "same pairs and write --ablations-json and the ablation table in results.md",
    )
    parser.add_argument(
        "--projection-runs", type=int, default=4, help="projection runs per object with projection (default: 4)"
    )
    parser.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="projection_world workers (default: one per core)"
    )
    parser.add_argument(
        "--modes", choices=sorted(MODE_CHOICES), default="both", help="which modes to run (default: both)"
    )
    parser.add_argument(
        "--json", type=Path, default=root / "docs" / "results.json", help="JSON output (default: docs/results.json)"
    )
    parser.add_argument(
        "--projection",
        choices=list(PROJECTION_MODES),
        default="paper",
        help="projection mode of the runs with projection (default: paper, the headline's); another mode runs "
        "with projection only over the same pairs and is stored in --projection-modes-json beside the headline",
    )
    parser.add_argument(
        "--projection-modes-json",
        type=Path,
        default=root / "docs" / "projection_modes.json",
        help="the other projection modes' JSON, written by --projection and read for results.md "
        "(default: docs/projection_modes.json)",
    )
    parser.add_argument(
        "--ablations-json",
        type=Path,
        default=root / "docs" / "ablations.json",
        help="the ablations' JSON, written by --ablations and read for results.md (default: docs/ablations.json)",
    )
    parser.add_argument(
        "--output-dir",
        type=Path,
        default=root / "docs",
        help="folder for results.md and results.png (default: docs/)",
    )
    parser.add_argument(
        "--run-dir", type=Path, default=None, help="folder for node logs (default: runs/benchmark-<time>)"
    )
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds one scenario run may take (default: 900)")
    parser.add_argument(
        "--retries",
        type=int,
        default=2,
        help="times a scenario run that hit a system error (a node not answering, a lost goal) is repeated on "
        "restarted nodes with the same layout and seed (default: 2); the restarts are reported",
    )
    parser.add_argument("--record", action="store_true", help="record the task trees of each node set to MCAP")
    parser.add_argument("--quiet", action="store_true", help="one line per scenario run, no per-object lines")
    parser.add_argument(
        "--from-json",
        type=Path,
        default=None,
        metavar="FILE",
        help="run nothing: compute the figures again from the rows of an earlier benchmark's JSON file and "
        "write the JSON (--json), results.md and results.png",
    )
    return parser


def _check(args: argparse.Namespace) -> list[str]:
    """Problems with the options, each a sentence."""
    problems = []
    if args.runs < 1:
        problems.append(f"--runs must be at least 1, not {args.runs}")
    if not 1 <= args.projection_runs <= MAX_PROJECTION_RUNS:
        problems.append(f"--projection-runs must be 1..{MAX_PROJECTION_RUNS}, not {args.projection_runs}")
    if args.workers < 1:
        problems.append(f"--workers must be at least 1, not {args.workers}")
    if args.seed < 0 or args.seed + max(args.runs, 1) > MAX_SEED:
        problems.append(f"--seed must be 0..{MAX_SEED - max(args.runs, 1)} (seeds S..S+R are used)")
    if args.layouts < 0:
        problems.append(f"--layouts must be 0 (the scenario's own layout) or more, not {args.layouts}")
    if args.layout_seed < 0 or args.layout_seed + max(args.layouts, 1) > MAX_SEED:
        problems.append(f"--layout-seed must be 0..{MAX_SEED - max(args.layouts, 1)} (layout seeds L..L+N-1 are used)")
    if args.reach_margin is not None and not 0.0 <= args.reach_margin <= MAX_REACH_MARGIN:
        problems.append(f"--reach-margin must be 0..{MAX_REACH_MARGIN} m, not {args.reach_margin}")
    if args.projection != "paper" and args.ablations:
        problems.append("--ablations varies the headline's design choices; run --projection on its own")
    if args.projection != "paper" and args.modes == "without":
        problems.append("--projection selects how the runs with projection project; --modes without has none")
    if args.ablations and args.modes != "both":
        problems.append("--ablations runs both modes; leave out --modes")
    if args.retries < 0:
        problems.append(f"--retries must be 0 or more, not {args.retries}")
    if not args.timeout > 0:
        problems.append(f"--timeout must be positive, not {args.timeout}")
    for label, path in (
        ("--output-dir", args.output_dir),
        ("--json", args.json.parent),
        ("--ablations-json", args.ablations_json.parent),
    ):
        if path.exists() and not path.is_dir():
            problems.append(f"{label}: {path} exists and is not a folder")
    for label, path in (("--json", args.json), ("--ablations-json", args.ablations_json)):
        if path.is_dir():
            problems.append(f"{label}: {path} is a folder; give a file name")
    return problems


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    return f"{minutes}:{secs:02d}"


def _git_commit(root: Path) -> str:
    """HEAD of the repository at ``root``, marked when the working tree has changes outside docs/; "" outside git."""

    def git(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=False)

    try:
        head = git("rev-parse", "--short", "HEAD")
        # The benchmark's own outputs (docs/) are not changes of the code that ran.
        status = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)docs")
    except (OSError, subprocess.TimeoutExpired):
        return ""
    if head.returncode != 0:
        return ""
    return head.stdout.strip() + (" (with uncommitted changes)" if status.stdout.strip() else "")


def _commits(at_start: str, at_end: str) -> str:
    """The commit the benchmark ran on, or both when the repository changed while it ran."""
    if at_start == at_end:
        return at_start
    return f"{at_start} at the start, {at_end} at the end (the repository changed during the benchmark)"


@dataclass(frozen=True)
class _Job:
    """Everything a benchmark of one variant needs besides the variant."""

    settings: RunSettings
    specs: list[RunSpec]
    modes: tuple[str, ...]
    retries: int
    say: Say | None
    run_dir: Path


def _run_variant(job: _Job, started: float) -> tuple[list[ScenarioRun], System]:
    """Every (layout, seed) pair of ``job`` in each mode, interleaved, on one node set."""
    system = System(job.settings, job.run_dir)
    results: list[ScenarioRun] = []
    n = len(job.specs)
    try:
        try:
            system.start()
        except NodeSetError as failure:
            system.restarts.append(Restart("", 0, -1, -1, f"first start: {failure}"))
            system.stop()
            system.start()
        for spec in job.specs:
            for mode in job.modes:
                run = repeated_run(system, mode, spec, retries=job.retries, say=job.say)
                results.append(run)
                status = f"ERROR: {run.error}" if run.error else run.message
                layout = "own layout" if spec.layout_seed < 0 else f"layout {spec.layout_seed}"
                print(
                    f"[{MODE_TITLES[mode]}] run {spec.index + 1}/{n} {layout} seed {spec.seed}: "
                    f"{run.delivered} of {len(job.settings.plan.order)} delivered, {run.failures} failures, "
                    f"robot {run.runtime:.1f} s, wall {run.wall_time:.1f} s, "
                    f"elapsed {_clock(time.monotonic() - started)} — {status}",
                    flush=True,
                )
    finally:
        system.stop()
    return results, system


def _protocol(job: _Job, system: System, args: argparse.Namespace) -> dict[str, Any]:
    variant = job.settings.variant
    default = _default_margin()
    return {
        "reality": variant.reality,
        "reality_parameters": _reality_parameters(variant.reality),
        "candidate_order": variant.candidate_order,
        "reach_margin_m": default if variant.reach_margin is None else variant.reach_margin,
        "reach_margin_default_m": default,
        "layouts": args.layouts,
        "layout_seed": args.layout_seed if args.layouts else -1,
        "seed": args.seed,
        "runs": args.runs,
        "interleaved": True,
        "tuning": TUNING,
        "restarts": [asdict(r) for r in system.restarts],
        "startup_wall_s": system.startup_wall,
    }


def _document(
    results: list[ScenarioRun], job: _Job, system: System, args: argparse.Namespace, wall: float, **info: Any
) -> dict[str, Any]:
    return benchmark_document(
        results,
        job.settings.plan.order,
        wall,
        scenario=job.settings.plan.name,
        scenario_source=job.settings.plan.node_arg,
        projection_runs=args.projection_runs,
        workers=args.workers,
        seed=args.seed,
        ros_domain_id=os.environ.get("ROS_DOMAIN_ID", ""),
        log_dir=str(job.run_dir),
        machine=machine_info(),
        protocol=_protocol(job, system, args),
        **info,
    )


def _read_json(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


def _reaggregate_ablations(ablations: dict[str, Any]) -> dict[str, Any]:
    return {**ablations, "variants": [{**v, "document": reaggregate(v["document"])} for v in ablations["variants"]]}


def _write_reports(
    doc: dict[str, Any] | None,
    json_path: Path | None,
    output_dir: Path,
    ablations: dict[str, Any] | None,
    modes: dict[str, Any] | None = None,
) -> tuple[Path, Path | None]:
    """Write the JSON (unless ``json_path`` is None), ``results.png`` (with a document) and ``results.md``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    png = None
    if doc is not None:
        if json_path is not None:
            json_path.parent.mkdir(parents=True, exist_ok=True)
            json_path.write_text(json.dumps(doc, indent=2) + "\n")
        png = plot_comparison(doc, output_dir / "results.png")
    md = output_dir / "results.md"
    md.write_text(results_markdown(doc, png.name if png else None, ablations, modes))
    return md, png


def _write_ablations(
    args: argparse.Namespace, documents: list[tuple[Variant, dict[str, Any]]], planned: int, info: dict[str, Any]
) -> Path:
    """Write the ablations' JSON (the variants done so far) and results.md with the headline's JSON."""
    ablations = {
        **info,
        "machine": machine_info(),
        "note": ABLATION_NOTE if args.runs < HEADLINE_RUNS else "",
        "complete": len(documents) == planned,
        "planned_variants": planned,
        "variants": [
            {
                "name": v.name,
                "title": v.title,
                "reality": v.reality,
                "candidate_order": v.candidate_order,
                "reach_margin_m": d["protocol"]["reach_margin_m"],
                "document": d,
            }
            for v, d in documents
        ],
    }
    args.ablations_json.parent.mkdir(parents=True, exist_ok=True)
    args.ablations_json.write_text(json.dumps(ablations, indent=2) + "\n")
    headline = _read_json(args.json)
    modes = _read_json(args.projection_modes_json)
    md, _ = _write_reports(reaggregate(headline) if headline else None, None, args.output_dir, ablations, modes)
    return md


def _from_json(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    try:
        doc = json.loads(args.from_json.read_text())
    except (OSError, json.JSONDecodeError) as error:
        parser.error(f"--from-json: cannot read {args.from_json}: {error}")
    try:
        doc = reaggregate(doc)
    except (KeyError, TypeError, ValueError) as error:
        parser.error(f"--from-json: {args.from_json} is not a benchmark result: {error!r}")
    ablations = _read_json(args.ablations_json)
    try:
        ablations = _reaggregate_ablations(ablations) if ablations else None
    except (KeyError, TypeError, ValueError) as error:
        parser.error(f"--ablations-json: {args.ablations_json} is not an ablation result: {error!r}")
    md, png = _write_reports(doc, args.json, args.output_dir, ablations, _read_json(args.projection_modes_json))
    print(f"benchmark: wrote {args.json}, {md} and {png} from the rows in {args.from_json}")
    return 0


def parse_options(arguments: Sequence[str], root: Path) -> argparse.Namespace:
    """The options with their defaults applied and, unless ``--from-json``, checked, with the
    scenario's plan in ``plan``; bad input exits with code 2 and the reasons."""
    parser = _parser(root)
    args = parser.parse_args(list(arguments))
    args.parser = parser
    if args.runs is None:
        args.runs = ABLATION_RUNS if args.ablations else HEADLINE_RUNS
    if args.from_json is not None:
        return args
    problems = _check(args)
    try:
        args.plan = scenario_plan(args.scenario)
        if args.objects is not None:
            args.plan = _only(args.plan, args.objects)
    except ScenarioError as error:
        problems.append(f"--scenario: {error}")
    except ValueError as error:
        problems.append(f"--objects: {error}")
    if problems:
        parser.error("; ".join(problems))
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point."""
    arguments = list(argv) if argv is not None else sys.argv[1:]
    root = Path(os.environ.get("FORESIGHT_ROOT", "."))
    args = parse_options(arguments, root)
    if args.from_json is not None:
        return _from_json(args, args.parser)
    plan: ScenarioPlan = args.plan
    # Another projection mode is compared with the headline's runs without projection: run it only.
    modes = MODE_CHOICES["with" if args.projection != "paper" else args.modes]
    run_dir = args.run_dir or root / "runs" / datetime.now().strftime("benchmark-%Y%m%d-%H%M%S")
    reference = Variant("reference", "reference", args.reality, args.order, args.reach_margin, args.projection)
    variants = ablation_variants(reference, _default_margin()) if args.ablations else [reference]
    specs = run_specs(args.runs, args.layouts, args.layout_seed, args.seed)
    command = os.environ.get("FORESIGHT_BENCHMARK_COMMAND") or shlex.join(["benchmark", *arguments])
    say: Say | None = None if args.quiet else (lambda line: print(line, flush=True))
    layouts = (
        f"{args.layouts} random layout(s) from layout seed {args.layout_seed}" if args.layouts else "its own layout"
    )
    print(
        f"benchmark: scenario {plan.name} ({', '.join(plan.order)}) on {layouts}; {args.runs} run(s) × "
        f"{' and '.join(MODE_TITLES[m] for m in modes)} per variant ({', '.join(v.title for v in variants)}); "
        f"seeds {args.seed}..{args.seed + args.runs - 1}; reality {args.reality}, {args.order} order; "
        f"{args.projection_runs} projection runs on {args.workers} worker(s); logs in {run_dir}",
        flush=True,
    )
    started = time.monotonic()
    date = datetime.now().astimezone().isoformat(timespec="seconds")
    commit = _git_commit(root)  # the nodes run the working tree as it is when each starts
    documents: list[tuple[Variant, dict[str, Any]]] = []
    any_error = False
    try:
        for variant in variants:
            settings = RunSettings(plan, args.workers, args.projection_runs, args.timeout, args.record, variant)
            job = _Job(settings, specs, modes, args.retries, say, run_dir / variant.name)
            if args.ablations:
                print(f"benchmark: variant {variant.title}", flush=True)
            variant_started = time.monotonic()
            results, system = _run_variant(job, started)
            any_error |= any(r.error for r in results)
            doc = _document(
                results,
                job,
                system,
                args,
                time.monotonic() - variant_started,
                command=command,
                date=date,
                commit=commit,
            )
            documents.append((variant, doc))
            if args.ablations:  # after each variant, so an interruption keeps the finished ones
                info = {"command": command, "date": date, "commit": commit, "wall_time_s": time.monotonic() - started}
                _write_ablations(args, documents, len(variants), info)
    except KeyboardInterrupt:
        kept = f"; the finished variants are in {args.ablations_json}" if args.ablations and documents else ""
        print(f"\nbenchmark: interrupted after {time.monotonic() - started:.0f} s; nodes stopped{kept}")
        return 130
    wall = time.monotonic() - started
    commit = _commits(commit, _git_commit(root))
    if args.ablations:
        info = {"command": command, "date": date, "commit": commit, "wall_time_s": wall}
        md = _write_ablations(args, documents, len(variants), info)
        print(f"benchmark: ablations wall time {wall:.1f} s; wrote {args.ablations_json} and {md}; logs in {run_dir}")
        return 1 if any_error else 0
    doc = {**documents[0][1], "wall_time_s": wall, "commit": commit}
    if args.projection != "paper":  # another projection mode: beside the headline, not instead of it
        stored = _read_json(args.projection_modes_json) or {}
        stored[args.projection] = doc
        args.projection_modes_json.parent.mkdir(parents=True, exist_ok=True)
        args.projection_modes_json.write_text(json.dumps(stored, indent=2) + "\n")
        headline = _read_json(args.json)
        md, _ = _write_reports(
            reaggregate(headline) if headline else None, None, args.output_dir, _read_json(args.ablations_json), stored
        )
        print(f"benchmark: wall time {wall:.1f} s; wrote {args.projection_modes_json} and {md}; logs in {run_dir}")
        return 1 if any_error else 0
    md, png = _write_reports(
        doc, args.json, args.output_dir, _read_json(args.ablations_json), _read_json(args.projection_modes_json)
    )
    print()
    print(markdown_tables(doc))
    print(f"benchmark: wall time {wall:.1f} s; wrote {args.json}, {md}, {png}; logs in {run_dir}")
    return 1 if any_error else 0


if __name__ == "__main__":
    sys.exit(main())
