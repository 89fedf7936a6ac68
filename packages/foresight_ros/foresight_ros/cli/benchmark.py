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

from ..benchmark_document import (
    Ablations,
    AblationVariant,
    BenchmarkDocument,
    Protocol,
    Restart,
    RunInfo,
    machine_info,
    read_json,
)
from ..benchmark_figures import MODE_TITLES, ScenarioRun
from ..benchmark_plot import plot_comparison
from ..benchmark_report import results_markdown
from ..benchmark_tables import markdown_tables
from .benchmark_options import ABLATION_NOTE, HEADLINE_RUNS, MODE_CHOICES, ORDERS, REALITIES, TUNING, parse_options
from .benchmark_runs import (
    NodeSetError,
    RunSettings,
    RunSpec,
    Say,
    ScenarioPlan,
    System,
    Variant,
    repeated_run,
    run_specs,
)

__all__ = ["ablation_variants", "main"]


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


def _protocol(job: _Job, system: System, args: argparse.Namespace) -> Protocol:
    variant = job.settings.variant
    default = _default_margin()
    return Protocol(
        reality=variant.reality,
        reality_parameters=_reality_parameters(variant.reality),
        candidate_order=variant.candidate_order,
        reach_margin_m=default if variant.reach_margin is None else variant.reach_margin,
        reach_margin_default_m=default,
        layouts=args.layouts,
        layout_seed=args.layout_seed if args.layouts else -1,
        seed=args.seed,
        runs=args.runs,
        interleaved=True,
        tuning=TUNING,
        restarts=list(system.restarts),
        startup_wall_s=list(system.startup_wall),
    )


def _document(
    results: list[ScenarioRun], job: _Job, system: System, args: argparse.Namespace, wall: float, **info: Any
) -> BenchmarkDocument:
    return BenchmarkDocument.build(
        results,
        job.settings.plan.order,
        wall,
        RunInfo(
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
        ),
    )


def _headline(path: Path) -> BenchmarkDocument | None:
    data = read_json(path)
    return BenchmarkDocument.from_json(data) if data is not None else None


def _projection_modes(path: Path) -> dict[str, BenchmarkDocument] | None:
    data = read_json(path)
    return {name: BenchmarkDocument.from_json(d) for name, d in data.items()} if data is not None else None


def _write_json(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2) + "\n")


def _write_reports(
    doc: BenchmarkDocument | None,
    json_path: Path | None,
    output_dir: Path,
    ablations: Ablations | None,
    modes: dict[str, BenchmarkDocument] | None = None,
) -> tuple[Path, Path | None]:
    """Write the JSON (unless ``json_path`` is None), ``results.png`` (with a document) and ``results.md``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    png = None
    if doc is not None:
        if json_path is not None:
            _write_json(json_path, doc.to_json())
        png = plot_comparison(doc, output_dir / "results.png")
    md = output_dir / "results.md"
    md.write_text(results_markdown(doc, png.name if png else None, ablations, modes))
    return md, png


def _write_ablations(
    args: argparse.Namespace, documents: list[tuple[Variant, BenchmarkDocument]], planned: int, **info: Any
) -> Path:
    """Write the ablations' JSON (the variants done so far) and results.md with the headline's JSON."""
    ablations = Ablations(
        variants=[
            AblationVariant(
                v.name, v.title, v.reality, v.candidate_order, (d.info.protocol or Protocol()).reach_margin_m, d
            )
            for v, d in documents
        ],
        machine=machine_info(),
        note=ABLATION_NOTE if args.runs < HEADLINE_RUNS else "",
        complete=len(documents) == planned,
        planned_variants=planned,
        **info,
    )
    _write_json(args.ablations_json, ablations.to_json())
    modes = _projection_modes(args.projection_modes_json)
    md, _ = _write_reports(_headline(args.json), None, args.output_dir, ablations, modes)
    return md


def _from_json(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    try:
        data = json.loads(args.from_json.read_text())
    except (OSError, json.JSONDecodeError) as error:
        parser.error(f"--from-json: cannot read {args.from_json}: {error}")
    try:
        doc = BenchmarkDocument.from_json(data)
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        parser.error(f"--from-json: {args.from_json} is not a benchmark result: {error!r}")
    try:
        ablations = _ablations_file(args.ablations_json)
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        parser.error(f"--ablations-json: {args.ablations_json} is not an ablation result: {error!r}")
    md, png = _write_reports(doc, args.json, args.output_dir, ablations, _projection_modes(args.projection_modes_json))
    print(f"benchmark: wrote {args.json}, {md} and {png} from the rows in {args.from_json}")
    return 0


def _ablations_file(path: Path) -> Ablations | None:
    stored = read_json(path)
    return Ablations.from_json(stored) if stored else None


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
    documents: list[tuple[Variant, BenchmarkDocument]] = []
    any_error = False
    try:
        for variant in variants:
            settings = RunSettings(
                plan, args.workers, args.projection_runs, args.timeout, args.record, variant, args.namespace
            )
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
                elapsed = time.monotonic() - started
                _write_ablations(
                    args, documents, len(variants), command=command, date=date, commit=commit, wall_time_s=elapsed
                )
    except KeyboardInterrupt:
        kept = f"; the finished variants are in {args.ablations_json}" if args.ablations and documents else ""
        print(f"\nbenchmark: interrupted after {time.monotonic() - started:.0f} s; nodes stopped{kept}")
        return 130
    wall = time.monotonic() - started
    commit = _commits(commit, _git_commit(root))
    if args.ablations:
        md = _write_ablations(
            args, documents, len(variants), command=command, date=date, commit=commit, wall_time_s=wall
        )
        print(f"benchmark: ablations wall time {wall:.1f} s; wrote {args.ablations_json} and {md}; logs in {run_dir}")
        return 1 if any_error else 0
    doc = replace(documents[0][1], wall_time_s=wall).with_info(commit=commit)
    if args.projection != "paper":  # another projection mode: beside the headline, not instead of it
        stored = read_json(args.projection_modes_json) or {}
        stored[args.projection] = doc.to_json()
        _write_json(args.projection_modes_json, stored)
        others = {name: BenchmarkDocument.from_json(d) for name, d in stored.items()}
        md, _ = _write_reports(
            _headline(args.json), None, args.output_dir, _ablations_file(args.ablations_json), others
        )
        print(f"benchmark: wall time {wall:.1f} s; wrote {args.projection_modes_json} and {md}; logs in {run_dir}")
        return 1 if any_error else 0
    md, png = _write_reports(
        doc,
        args.json,
        args.output_dir,
        _ablations_file(args.ablations_json),
        _projection_modes(args.projection_modes_json),
    )
    print()
    print(markdown_tables(doc))
    print(f"benchmark: wall time {wall:.1f} s; wrote {args.json}, {md}, {png}; logs in {run_dir}")
    return 1 if any_error else 0


if __name__ == "__main__":
    sys.exit(main())
