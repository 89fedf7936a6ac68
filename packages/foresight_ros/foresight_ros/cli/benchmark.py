"""``benchmark``: the scenario R times without and R times with projection, on the real system.

Each scenario run starts a fresh set of nodes (pr2_motion with its noise as the reality
stand-in, perception_stub, W projection_world workers, the executive) exactly like ``demo``,
sets the table and stops the nodes: the reality stand-in has no reset. Run i uses seed S+i in
both modes. The figures go to a JSON file, the paper's Tables IV–VII and a plot like its Fig. 5
to ``results.md`` / ``results.png`` (see :mod:`foresight_ros.benchmark_report`).

Exit code 0 when every scenario run completed (whatever it delivered), 1 when a run ended with a
system error (a node died, no answer), 2 on bad input, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml
from foresight_interfaces.action import SetTable
from foresight_world.scenario import SCENARIO_DIR, ScenarioError, load_scenario, scenario_path

from ..benchmark_report import (
    MODE_TITLES,
    MODES,
    ObjectRow,
    ScenarioRun,
    benchmark_document,
    machine_info,
    markdown_tables,
    plot_comparison,
    reaggregate,
    results_markdown,
)
from ..goals import MAX_PROJECTION_RUNS
from ..launcher import NodeSet
from .action_client import GoalRejected, GoalTimeout, send_goal, spinning_node
from .demo import start_system

__all__ = ["ScenarioPlan", "main", "scenario_plan"]

MAX_SEED = 2**31 - 1
"""The nodes' seed parameters are limited to 0..2^31-1 (perception uses seed + 1)."""

MODE_CHOICES = {"both": MODES, "without": (MODES[0],), "with": (MODES[1],)}

SYSTEM_FAILURES = ("executive-busy", "backend-unavailable", "canceled")
"""Object failure types that are faults of the system, not of the robot's plan."""

Say = Callable[[str], None]


@dataclass(frozen=True)
class ScenarioPlan:
    """What a scenario run does: the objects in order and where each type goes."""

    name: str
    node_arg: str
    """The ``scenario`` parameter given to the nodes (a name or an absolute YAML path)."""
    order: tuple[str, ...]
    targets: dict[str, str]
    """Object type → target location."""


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


def _parser(root: Path) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="benchmark",
        description="Run a table-setting scenario R times without and R times with projection and report "
        "the paper's Tables IV-VII and Fig. 5.",
    )
    parser.add_argument("--scenario", default="breakfast", help="scenario name or YAML file (default: breakfast)")
    parser.add_argument(
        "--objects",
        default=None,
        metavar="TYPE,...",
        help="transport only these object types, in this order (default: all of the scenario's, in its order)",
    )
    parser.add_argument("--runs", type=int, default=10, help="scenario runs per mode (default: 10)")
    parser.add_argument(
        "--projection-runs", type=int, default=4, help="projection runs per object with projection (default: 4)"
    )
    parser.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="projection_world workers (default: one per core)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed S; run i uses S+i in both modes (default: 0)")
    parser.add_argument(
        "--modes", choices=sorted(MODE_CHOICES), default="both", help="which modes to run (default: both)"
    )
    parser.add_argument(
        "--json", type=Path, default=root / "docs" / "results.json", help="JSON output (default: docs/results.json)"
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
        "fresh nodes with the same seed (default: 2); the errors are reported",
    )
    parser.add_argument("--record", action="store_true", help="record each scenario run's task trees to MCAP")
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
    if args.retries < 0:
        problems.append(f"--retries must be 0 or more, not {args.retries}")
    if not args.timeout > 0:
        problems.append(f"--timeout must be positive, not {args.timeout}")
    for label, path in (("--output-dir", args.output_dir), ("--json", args.json.parent)):
        if path.exists() and not path.is_dir():
            problems.append(f"{label}: {path} exists and is not a folder")
    if args.json.is_dir():
        problems.append(f"--json: {args.json} is a folder; give a file name")
    return problems


def _object_row(result: Any) -> ObjectRow:
    """A SetTable ``ObjectResult`` as a report row."""
    return ObjectRow(
        object_type=result.object_type,
        success=bool(result.success),
        failures=int(result.failures),
        failure_type=result.failure_type,
        failure_types=tuple(result.failure_types),
        arm=result.arm,
        grasp=result.grasp,
        projection_successes=int(result.projection_successes),
        projection_runs=int(result.projection_runs),
        projection_time=float(result.projection_time),
        inference_time=float(result.inference_time),
        execution_time=float(result.execution_time),
    )


def _set_table(
    node: Any, plan: ScenarioPlan, runs: int, timeout: float, *, rows: list[ObjectRow], say: Say | None
) -> tuple[str, float]:
    """One SetTable goal; its rows are appended to ``rows``. Returns the message and the executive's wall time."""
    current = [-1]

    def progress(feedback: SetTable.Feedback) -> None:
        if say is not None and feedback.index != current[0]:
            current[0] = feedback.index
            say(f"    [{feedback.index + 1}/{feedback.total}] {feedback.object_type}")

    result = send_goal(
        node,
        SetTable,
        "/executive/set_table",
        SetTable.Goal(object_types=list(plan.order), projection_runs=runs),
        timeout=timeout,
        server_timeout=60.0,
        feedback=progress,
    )
    rows.extend(_object_row(r) for r in result.objects)
    return str(result.message), float(result.wall_time)


@dataclass(frozen=True)
class _Settings:
    plan: ScenarioPlan
    workers: int
    projection_runs: int
    timeout: float
    record: bool


def _system_error(rows: Sequence[ObjectRow], order: Sequence[str], message: str) -> str:
    """Why a completed goal does not measure the robot ("" when it does)."""
    for row in rows:
        if row.failure_type in SYSTEM_FAILURES:
            return f"{row.object_type}: {row.failure_type}"
    if len(rows) < len(order):
        return f"the executive ended after {len(rows)} of {len(order)} objects: {message}"
    return ""


def _run_scenario(
    mode: str, index: int, seed: int, settings: _Settings, *, log_dir: Path, say: Say | None
) -> ScenarioRun:
    """Start a fresh system, set the table once, stop every node."""
    runs = settings.projection_runs if mode == MODES[1] else 0
    nodes = NodeSet(log_dir)
    rows: list[ObjectRow] = []
    message, plan_wall, error = "", 0.0, ""
    started = time.monotonic()
    recording = (log_dir / "task_trees.mcap").resolve() if settings.record else None
    with nodes.running():
        start_system(nodes, settings.plan.node_arg, settings.workers, seed, runs, recording=recording)
        try:
            with spinning_node("benchmark") as node:
                message, plan_wall = _set_table(node, settings.plan, runs, settings.timeout, rows=rows, say=say)
            error = _system_error(rows, settings.plan.order, message)
        except (GoalRejected, GoalTimeout) as failure:
            error = str(failure)
        if error:
            dead = ", ".join(n.name for n in nodes.dead())
            error += (f" (nodes that died: {dead})" if dead else "") + f"; logs in {log_dir}"
    return ScenarioRun(
        mode=mode,
        index=index,
        seed=seed,
        objects=tuple(rows),
        wall_time=time.monotonic() - started,
        message=message,
        error=error,
        plan_wall_time=plan_wall,
    )


def _repeated_run(
    mode: str, index: int, seed: int, settings: _Settings, *, log_dir: Path, retries: int, say: Say | None
) -> ScenarioRun:
    """:func:`_run_scenario`, repeated on fresh nodes while it ends in a system error (up to ``retries`` times).

    The errors of discarded attempts stay in ``retried``; the wall time includes them.
    """
    errors: list[str] = []
    spent = 0.0
    for attempt in range(retries + 1):
        folder = log_dir if attempt == 0 else log_dir.with_name(f"{log_dir.name}-repeat{attempt}")
        run = _run_scenario(mode, index, seed, settings, log_dir=folder, say=say)
        spent += run.wall_time
        if not run.error or attempt == retries:
            break
        errors.append(run.error)
        print(f"    system error: {run.error}; repeating run {index + 1} on fresh nodes", flush=True)
    return replace(run, retried=tuple(errors), wall_time=spent)


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    return f"{minutes}:{secs:02d}"


def _git_commit(root: Path) -> str:
    """HEAD of the repository at ``root``, marked when the working tree has changes; "" outside git."""

    def git(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=False)

    try:
        head = git("rev-parse", "--short", "HEAD")
        status = git("status", "--porcelain", "--untracked-files=no")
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


def _write_reports(doc: dict[str, Any], json_path: Path | None, output_dir: Path) -> tuple[Path, Path]:
    """Write the JSON (unless ``json_path`` is None), ``results.png`` and ``results.md``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(doc, indent=2) + "\n")
    png = plot_comparison(doc, output_dir / "results.png")
    md = output_dir / "results.md"
    md.write_text(results_markdown(doc, png.name))
    return md, png


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point."""
    arguments = list(argv) if argv is not None else sys.argv[1:]
    root = Path(os.environ.get("FORESIGHT_ROOT", "."))
    parser = _parser(root)
    args = parser.parse_args(arguments)
    if args.from_json is not None:
        try:
            doc = json.loads(args.from_json.read_text())
        except (OSError, json.JSONDecodeError) as error:
            parser.error(f"--from-json: cannot read {args.from_json}: {error}")
        try:
            doc = reaggregate(doc)
        except (KeyError, TypeError, ValueError) as error:
            parser.error(f"--from-json: {args.from_json} is not a benchmark result: {error!r}")
        md, png = _write_reports(doc, args.json, args.output_dir)
        print(f"benchmark: wrote {args.json}, {md} and {png} from the rows in {args.from_json}")
        return 0
    problems = _check(args)
    try:
        plan = scenario_plan(args.scenario)
        if args.objects is not None:
            plan = _only(plan, args.objects)
    except ScenarioError as error:
        problems.append(f"--scenario: {error}")
    except ValueError as error:
        problems.append(f"--objects: {error}")
    if problems:
        parser.error("; ".join(problems))
    modes = MODE_CHOICES[args.modes]
    run_dir = args.run_dir or root / "runs" / datetime.now().strftime("benchmark-%Y%m%d-%H%M%S")
    settings = _Settings(plan, args.workers, args.projection_runs, args.timeout, args.record)
    command = os.environ.get("FORESIGHT_BENCHMARK_COMMAND") or shlex.join(["benchmark", *arguments])
    say: Say | None = None if args.quiet else (lambda line: print(line, flush=True))
    targets = ", ".join(sorted(set(plan.targets.values())))
    print(
        f"benchmark: scenario {plan.name} ({', '.join(plan.order)} → {targets}); {args.runs} run(s) × "
        f"{' and '.join(MODE_TITLES[m] for m in modes)}; seeds {args.seed}..{args.seed + args.runs - 1}; "
        f"{args.projection_runs} projection runs on {args.workers} worker(s); logs in {run_dir}",
        flush=True,
    )
    started = time.monotonic()
    date = datetime.now().astimezone().isoformat(timespec="seconds")
    commit = _git_commit(root)  # the nodes run the working tree as it is when each starts
    results: list[ScenarioRun] = []
    try:
        for mode in modes:
            for i in range(args.runs):
                seed = args.seed + i
                run = _repeated_run(
                    mode, i, seed, settings, log_dir=run_dir / f"{mode}-{i + 1:02d}", retries=args.retries, say=say
                )
                results.append(run)
                status = f"ERROR: {run.error}" if run.error else run.message
                print(
                    f"[{MODE_TITLES[mode]}] run {i + 1}/{args.runs} seed {seed}: "
                    f"{run.delivered} of {len(plan.order)} delivered, {run.failures} failures, "
                    f"robot {run.runtime:.1f} s, wall {run.wall_time:.1f} s, "
                    f"elapsed {_clock(time.monotonic() - started)} — {status}",
                    flush=True,
                )
    except KeyboardInterrupt:
        print(f"\nbenchmark: interrupted after {len(results)} scenario run(s); nodes stopped, nothing written")
        return 130
    wall = time.monotonic() - started
    doc = benchmark_document(
        results,
        plan.order,
        wall,
        command=command,
        date=date,
        commit=_commits(commit, _git_commit(root)),
        machine=machine_info(),
        scenario=plan.name,
        scenario_source=plan.node_arg,
        projection_runs=args.projection_runs,
        workers=args.workers,
        seed=args.seed,
        ros_domain_id=os.environ.get("ROS_DOMAIN_ID", ""),
        log_dir=str(run_dir),
    )
    md, png = _write_reports(doc, args.json, args.output_dir)
    print()
    print(markdown_tables(doc))
    print(f"benchmark: wall time {wall:.1f} s; wrote {args.json}, {md}, {png}; logs in {run_dir}")
    return 1 if any(r.error for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
