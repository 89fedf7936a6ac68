"""``task_tree``: list, show, query, export and replay recorded task trees; watch the live one.

    task_tree list FILE
    task_tree show FILE [--tree ID | --all] [--path PREFIX] [--depth N] [--no-parameters]
    task_tree projections FILE [--object milk] [--json]
    task_tree failures FILE [--tree ID] [--path PREFIX]
    task_tree export FILE --format json|dot|svg -o OUT [--tree ID]
    task_tree play FILE [--rate R] [--topics T ...]
    task_tree watch [--topic /executive/task_tree] [--duration S]
    task_tree repair FILE [-o OUT]
    task_tree render FILE [--tree ID] -o run.png

FILE is a rosbag2 bag directory (what the recorder writes: ``metadata.yaml`` and one MCAP file)
or an MCAP file.

Exit code 0 on success, 1 when the file, a tree or a task cannot be found or read (or
Graphviz is missing), 2 on usage errors. Every error is one line on stderr,
``task_tree: <file>: <reason>``; recorded text (names, failure messages, metadata) reaches the
terminal with its control characters escaped.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from foresight.ids import REAL_PREFIX
from foresight.introspection import failed_tasks
from foresight.render import format_value, printable, render_tree, tree_to_dot
from foresight.task_tree import TaskTree

from ..channels import TASK_TREE_TOPIC
from ..recording import Recording, RecordingError, projection_rows, read_recording, repair_bag, repair_recording
from .task_tree_list import list_recording
from .task_tree_live import UsageError, play, warn_incomplete, watch
from .task_tree_render import add_parser as add_render_parser
from .task_tree_render import render

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="task_tree", description="Recorded and live Foresight task trees.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("list", help="trees, topics and metadata of a recording")
    p.add_argument("file", type=Path)

    p = sub.add_parser("show", help="print trees with status, duration, parameters and failures")
    p.add_argument("file", type=Path)
    p.add_argument("--tree", help="tree id (default: every real tree)")
    p.add_argument("--all", action="store_true", help="every tree, projections included")
    p.add_argument("--path", help="only the subtree at this task path")
    p.add_argument("--depth", type=int, help="levels below the shown root")
    p.add_argument("--no-parameters", action="store_true", help="hide parameter lines")

    p = sub.add_parser("projections", help="projection runs: outcome, failures, cost, chosen, parameters")
    p.add_argument("file", type=Path)
    p.add_argument("--object", help="only projections of transporting this object type (e.g. milk)")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("failures", help="the failed tasks of a tree (under a path)")
    p.add_argument("file", type=Path)
    p.add_argument("--tree", help="tree id (default: every tree)")
    p.add_argument("--path", help="only under this task path")

    p = sub.add_parser("export", help="export trees as JSON, Graphviz DOT or SVG")
    p.add_argument("file", type=Path)
    p.add_argument("--format", required=True, choices=["json", "dot", "svg"])
    p.add_argument("-o", "--output", required=True, help="output file, - for stdout")
    p.add_argument("--tree", action="append", help="tree id (repeatable; default: every tree)")

    p = sub.add_parser("play", help="republish the recorded messages on their topics")
    p.add_argument("file", type=Path)
    p.add_argument("--rate", type=float, default=1.0, help="speed factor (2 = twice as fast)")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--wait", type=float, default=2.0, help="seconds to wait for subscribers first")

    p = sub.add_parser(
        "repair", help="rewrite an unfinished recording complete (reindex); a bag's metadata.yaml is rebuilt"
    )
    p.add_argument("file", type=Path)
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        help="the complete file (default: FILE with .repaired.mcap) or bag directory (default: the bag, in place)",
    )

    p = sub.add_parser("watch", help="print the live tree whenever it changes")
    p.add_argument("--topic", default=TASK_TREE_TOPIC)
    p.add_argument("--period", type=float, default=0.25, help="at most one redraw per period, seconds")
    p.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (0: never)")
    p.add_argument("--no-parameters", action="store_true", help="hide parameter lines")

    add_render_parser(sub)
    return parser


def _selected(rec: Recording, tree_ids: Sequence[str] | None, every: bool = True) -> list[TaskTree]:
    if tree_ids:
        return [rec.tree(t) for t in tree_ids]
    ids = rec.tree_ids()
    real = [t for t in ids if t.startswith(REAL_PREFIX)]
    return [rec.tree(t) for t in (ids if every or not real else real)]


def _check_path(tree: TaskTree, path: str | None) -> None:
    if path and path not in tree:
        raise RecordingError(f"no task {printable(path, 80)!r} in tree {printable(tree.tree_id)!r}")


def _cmd_show(args: argparse.Namespace) -> int:
    rec = read_recording(args.file)
    warn_incomplete(rec)
    trees = _selected(rec, [args.tree] if args.tree else None, every=args.all)
    if not trees:
        print(f"{args.file}: no task trees recorded", file=sys.stderr)
        return 1
    for i, tree in enumerate(trees):
        if i:
            print()
        print(f"── {printable(tree.tree_id, 80)} ──")
        _check_path(tree, args.path)
        print(render_tree(tree, args.path, depth=args.depth, parameters=not args.no_parameters))
    return 0


def _cmd_projections(args: argparse.Namespace) -> int:
    rec = read_recording(args.file)
    warn_incomplete(rec)
    rows = projection_rows(rec, args.object)
    if args.json:
        print(json.dumps([r.to_data() for r in rows], indent=2))
        return 0
    if not rows:
        what = f" of {printable(args.object, 80)}" if args.object else ""
        print(f"no projection runs{what} in {args.file}")
        return 0
    current = None
    trees = rec.trees()
    for index, row in enumerate(rows):
        if (row.real_tree, row.projecting_path) != current:
            current = (row.real_tree, row.projecting_path)
            where = f"{printable(row.real_tree, 80)} {printable(row.projecting_path, 200)}"
            print(f"{where} (transporting {printable(row.object_type, 80) or '?'})")
            print(f"  {'run':>3s}  {'tree':24s} {'outcome':22s} {'cost':>7s}  {'':6s}  failures")
        cost = "—" if row.cost is None else f"{row.cost:.3f}"
        outcome = printable(row.outcome, 40) + (f" ({printable(row.failure, 60)})" if row.failure else "")
        failures = ", ".join(f"{n}× {printable(name, 60)}" for name, n in Counter(row.failures).items()) or "none"
        mark = "chosen" if row.chosen else ""
        missing = "" if row.recorded else "  (tree not recorded)"
        tree_id = printable(row.tree_id, 80)
        print(f"  {row.run:3d}  {tree_id:24s} {outcome:22s} {cost:>7s}  {mark:6s}  {failures}{missing}")
        if row.candidate >= 0:
            print(f"         {'candidate, belief sample':24s} {row.candidate}, {row.sample}")
        for key, value in row.parameters.items():
            print(f"         {printable(str(key), 60):24s} {printable(format_value(value), 200)}")
        following = rows[index + 1] if index + 1 < len(rows) else None
        if following is None or (following.real_tree, following.projecting_path) != current:
            _print_candidates(trees[row.real_tree].get(row.projecting_path).parameters)
    return 0


def _print_candidates(parameters: dict[str, Any]) -> None:
    """A robust projection's candidates: per-sample outcomes and costs, success rate, expected cost."""
    candidates = parameters.get("candidates")
    if not isinstance(candidates, list) or not candidates:
        return
    rule = printable(str(parameters.get("rule", "")), 20)
    samples = printable(str(parameters.get("belief-samples", "")), 10)
    chosen = parameters.get("chosen-run")
    print(f"  candidates (rule {rule}, {samples} belief samples each, sample 0 the nominal belief):")
    for c in candidates:
        if not isinstance(c, dict) or not isinstance(c.get("samples"), list):
            continue
        outcomes = " ".join(
            f"{s.get('sample')}:{'ok' if s.get('outcome') == 'succeeded' else 'x'}"
            + (f"({s['cost']:.2f})" if isinstance(s.get("cost"), int | float) else "")
            for s in c["samples"]
            if isinstance(s, dict)
        )
        rate, cost = c.get("success-rate"), c.get("expected-cost")
        rate_text = f"{rate:.0%}" if isinstance(rate, int | float) else "?"
        cost_text = f"{cost:.3f}" if isinstance(cost, int | float) else "?"
        mark = "  chosen" if chosen is not None and c.get("nominal-run") == chosen else ""
        print(
            f"    #{printable(str(c.get('candidate')), 6)} from run {printable(str(c.get('nominal-run')), 6)}: "
            f"success {rate_text}, expected cost {cost_text}{mark}"
        )
        print(f"       {printable(outcomes, 400)}")


def _cmd_failures(args: argparse.Namespace) -> int:
    rec = read_recording(args.file)
    warn_incomplete(rec)
    found = 0
    for tree in _selected(rec, [args.tree] if args.tree else None):
        if args.path and not args.tree and args.path not in tree:
            continue  # searching every tree: those without the path have nothing under it
        _check_path(tree, args.path)
        for node in failed_tasks(tree, args.path):
            leaf = not any(c.status == "failed" for c in node.children)
            where = f"{printable(tree.tree_id, 80):24s} {printable(node.path, 200):56s}"
            print(f"{where} {printable(node.failure_type, 100)}{' (leaf)' if leaf else ''}")
            if node.failure_message:
                print(f"{'':24s}   {printable(node.failure_message, 2000)}")
            found += 1
    if not found:
        print("no failures")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    rec = read_recording(args.file)
    warn_incomplete(rec)
    trees = _selected(rec, args.tree)
    if args.format == "json":
        text = json.dumps(
            {"file": str(rec.path), "metadata": rec.metadata, "trees": [t.to_data() for t in trees]}, indent=1
        )
        data = (text + "\n").encode()
    else:
        dot = tree_to_dot(trees)
        if args.format == "dot":
            data = dot.encode()
        else:
            binary = shutil.which("dot")
            if binary is None:
                raise RecordingError("Graphviz is not installed (no `dot` on PATH): use --format dot, or install it")
            done = subprocess.run([binary, "-Tsvg"], input=dot.encode(), capture_output=True, timeout=120, check=False)
            if done.returncode != 0:
                raise RecordingError(f"dot failed: {done.stderr.decode().strip()}")
            data = done.stdout
    if args.output == "-":
        sys.stdout.buffer.write(data)
    else:
        Path(args.output).write_bytes(data)
        print(f"wrote {len(trees)} trees to {args.output}", file=sys.stderr)
    return 0


def _cmd_repair(args: argparse.Namespace) -> int:
    bag = args.file.is_dir()
    output = args.output if args.output is not None or bag else args.file.with_suffix(".repaired.mcap")
    if not bag and not args.file.is_file():
        raise RecordingError(f"{args.file}: no such file or bag directory")
    try:
        result = repair_bag(args.file, output) if bag else repair_recording(args.file, output)
    except RecordingError as e:
        raise RecordingError(f"{args.file}: {e}") from None
    except OSError as e:
        raise RecordingError(f"{output}: cannot write: {e.strerror or e}") from None
    if result.was_complete:
        state = "was already complete; rewritten"
    elif result.tail_offset is not None:
        state = f"dropped a truncated tail of {result.tail_bytes} bytes at offset {result.tail_offset}"
    else:
        state = "no truncated tail (the file stopped between records)"
    target = (output or args.file) if bag else output
    print(
        f"{printable(str(args.file))} -> {printable(str(target))}: recovered {result.messages} messages on "
        f"{result.channels} channels ({result.schemas} schemas, {result.metadata} metadata, "
        f"{result.attachments} attachments); {state}" + ("; metadata.yaml rebuilt" if bag else "")
    )
    return 0


_COMMANDS = {
    "list": list_recording,
    "show": _cmd_show,
    "projections": _cmd_projections,
    "failures": _cmd_failures,
    "export": _cmd_export,
    "play": play,
    "watch": watch,
    "repair": _cmd_repair,
    "render": render,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point."""
    raw = list(argv if argv is not None else sys.argv)
    try:
        from rclpy.utilities import remove_ros_args

        raw = remove_ros_args(raw)
    except ImportError:  # reading files needs no ROS arguments
        pass
    try:
        args = _parser().parse_args(raw[1:])
    except SystemExit as e:
        return int(e.code or 0)
    try:
        return _COMMANDS[args.command](args)
    except UsageError as e:
        print(f"task_tree: {printable(str(e), 2000)}", file=sys.stderr)
        return 2
    except RecordingError as e:
        print(f"task_tree: {printable(str(e), 2000)}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. piped into head
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
