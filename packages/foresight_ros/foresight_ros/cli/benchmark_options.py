"""The ``benchmark`` command's options: defaults (the honest protocol), checks, and the scenario's plan."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import yaml
from foresight.plans.set_table import set_table_plan
from foresight_world.scenario import SCENARIO_DIR, ScenarioError, load_scenario, scenario_path

from ..benchmark_document import Tuning
from ..benchmark_figures import MODES
from ..benchmark_projection_modes import PROJECTION_MODES
from ..channels import tool_arguments
from ..goals import MAX_PROJECTION_RUNS
from ..system_nodes import SystemOptions
from .benchmark_runs import ScenarioPlan

__all__ = [
    "ABLATION_NOTE",
    "ABLATION_RUNS",
    "HEADLINE_RUNS",
    "MODE_CHOICES",
    "ORDERS",
    "REALITIES",
    "TUNING",
    "parse_options",
    "scenario_plan",
]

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
TUNING = Tuning(
    scenario="breakfast",
    layout_seeds=[-1],
    seeds=list(range(10)),
    what="the costmap σ, the reach margin, the table band, the spoon's target and the search order",
)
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
    missing = [o.name for o in scenario.objects if o.name not in scenario.targets]
    if missing:
        raise ScenarioError(f"{scenario.name}: object {missing[0]} has no entry under targets")
    try:
        table = set_table_plan(scenario)  # the order and targets the executive's SetTable uses
    except ValueError as error:
        raise ScenarioError(str(error)) from None
    if not scenario.objects:
        raise ScenarioError(f"{scenario.name}: no objects to transport")
    return ScenarioPlan(scenario.name, node_arg, table.order, dict(table.targets))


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


def parse_options(arguments: Sequence[str], root: Path) -> argparse.Namespace:
    """The options with their defaults applied and, unless ``--from-json``, checked, with the
    scenario's plan in ``plan``; bad input exits with code 2 and the reasons."""
    parser = _parser(root)
    try:  # --ros-args -r __ns:=/robot1: the systems start there
        rest, namespace = tool_arguments(arguments)
        SystemOptions(namespace=namespace)
    except ValueError as error:
        parser.error(str(error))
    args = parser.parse_args(rest)
    args.parser = parser
    args.namespace = namespace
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
