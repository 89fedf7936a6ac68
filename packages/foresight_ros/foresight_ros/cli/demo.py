"""``demo``: bring up every node, set the breakfast table with projection, print the results.

Starts pr2_motion (the reality stand-in), perception_stub, W projection_world workers and the
executive as processes with their logs in a run folder, sends one SetTable goal, prints a
table like the paper's Table VI, stops every node and exits non-zero if an object was not
delivered.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path

from foresight.ids import REAL_PREFIX
from foresight_interfaces.action import SetTable

from ..channels import SET_TABLE_ACTION, tool_arguments
from ..conversions import object_row_from_msg
from ..launcher import NodeSet
from ..live_view import VIEW_STARTUP, wait_until_listening
from ..recording import RecordingError, read_recording
from ..results import ObjectRow
from ..system_nodes import DEFAULT_VIEWER_PORT, SystemOptions, system_nodes
from .action_client import GoalRejected, GoalTimeout, send_goal, spinning_node

__all__ = [
    "RECORDING_NAME",
    "TABLE_LEGEND",
    "TABLE_ROBOT_TIME",
    "demo_timeout",
    "main",
    "results_table",
    "start_system",
    "wait_for_recording",
]

RECORDING_NAME = "task_trees"
"""The run folder's recording: a rosbag2 bag directory (``task_trees/task_trees_0.mcap`` and ``metadata.yaml``)."""
UNPACED_TIMEOUT = 900.0
"""Seconds the demo waits for the table when pr2_motion runs as fast as it can."""
TABLE_ROBOT_TIME = 1200.0
"""Robot seconds a paced table may take: 2.7 times the slowest of docs/results.json's 60 tables
(452 s of execution, without projection; the median is 208 s)."""


def demo_timeout(timeout: float | None, real_time_factor: float | None) -> float:
    """``--timeout``, or by default :data:`UNPACED_TIMEOUT` plus a table's robot time at the robot's pace."""
    if timeout is not None:
        return timeout
    return UNPACED_TIMEOUT + (TABLE_ROBOT_TIME / real_time_factor if real_time_factor else 0.0)


def _port(text: str) -> int:
    """A viewer port the demo can print: 1..65535 (port 0, any free one, is the viewer node's own option)."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"port must be 1..65535, not {port}")
    return port


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="demo", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="breakfast", help="scenario name or YAML file")
    parser.add_argument("--projection-runs", type=int, default=4, help="projection runs per object (0 = off)")
    parser.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="projection_world workers (default: one per core)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the reality noise and the reasoning")
    parser.add_argument("--run-dir", type=Path, default=None, help="folder for logs (default runs/<time>)")
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        help=f"seconds to wait for the table to be set (default: {UNPACED_TIMEOUT:.0f}, plus "
        f"{TABLE_ROBOT_TIME:.0f} s of robot time at the --real-time-factor pace)",
    )
    parser.add_argument(
        "--reality",
        choices=("ideal", "noise", "mismatch"),
        default=None,
        help="how reality differs from the robot's model (default: the node's, mismatch)",
    )
    parser.add_argument(
        "--layout-seed",
        type=int,
        default=None,
        help="a random layout of the scenario's objects from this seed (default: the scenario's own layout)",
    )
    parser.add_argument(
        "--order",
        choices=("sampled", "fixed"),
        default=None,
        help="order of the rules' arm and grasp candidates (default: the executive's, sampled)",
    )
    parser.add_argument(
        "--reach-margin",
        type=float,
        default=None,
        help="reach margin of the projection worlds in metres, 0 = off (default: the workers')",
    )
    parser.add_argument(
        "--real-time-factor",
        type=float,
        default=None,
        help="the robot's pace: 0 = as fast as possible (the default), 1 = its own (to watch the live view)",
    )
    parser.add_argument(
        "--view",
        nargs="?",
        type=_port,
        const=DEFAULT_VIEWER_PORT,
        default=None,
        metavar="PORT",
        help=f"serve a live Foxglove view on ws://127.0.0.1:PORT (default port {DEFAULT_VIEWER_PORT}); "
        "on a terminal the nodes keep running after the results until Enter",
    )
    return parser


def start_system(
    nodes: NodeSet,
    scenario: str,
    workers: int,
    seed: int,
    projection_runs: int,
    *,
    recording: Path | None = None,
    worker_scenario: str | None = None,
    reality: str | None = None,
    layout_seed: int | None = None,
    candidate_order: str | None = None,
    reach_margin: float | None = None,
    real_time_factor: float | None = None,
    scenes: bool | None = None,
    viewer_port: int | None = None,
    use_sim_time: bool = True,
    namespace: str = "",
    params_file: Path | None = None,
    log_level: str | None = None,
    reality_replica: bool = False,
) -> None:
    """Start the reality stand-in, perception, ``workers`` projection worlds, the executive and,
    with ``recording``, the task-tree recorder writing that bag directory, with ``viewer_port`` the
    Foxglove viewer: the nodes of :func:`foresight_ros.system_nodes.system_nodes` (the launch
    file's too). ``worker_scenario`` gives the projection worlds another semantic map than the
    rest (e.g. one that is out of date).

    ``reality`` (pr2_motion and perception_stub), ``layout_seed`` (pr2_motion), ``candidate_order``
    (executive), ``reach_margin`` (projection_world) and ``real_time_factor`` (pr2_motion's pace)
    set those node parameters; None keeps the node's default. ``scenes`` switches every scene
    topic on or off (``reality_scene``, ``projection_scene``, ``belief_scene``). ``use_sim_time``:
    every node but pr2_motion follows its /clock. ``namespace`` (``/robot1``) puts every node there,
    ``params_file`` is a parameter file they read (the arguments override it), ``log_level`` theirs.
    ``reality_replica`` also starts the copy of reality that the clairvoyant bound replays on."""
    options = SystemOptions(
        scenario=scenario,
        workers=workers,
        seed=seed,
        projection_runs=projection_runs,
        recording=None if recording is None else str(recording),
        worker_scenario=worker_scenario,
        reality=reality,
        layout_seed=layout_seed,
        candidate_order=candidate_order,
        reach_margin=reach_margin,
        real_time_factor=real_time_factor,
        scenes=scenes,
        viewer_port=viewer_port,
        use_sim_time=use_sim_time,
        namespace=namespace,
        params_file=None if params_file is None else str(params_file),
        log_level=log_level,
        reality_replica=reality_replica,
    )
    for node in system_nodes(options):
        nodes.launch(node)


TABLE_LEGEND = (
    "delivered: the object is on its target; failures: failures the robot met in reality while transporting it "
    "(for a delivered object each one was recovered from, by a retry or another choice); projection: successful "
    "of all projected runs and their wall-clock seconds; robot time: simulated seconds of the transport."
)
"""What :func:`results_table`'s columns mean (printed under it)."""


def results_table(rows: Sequence[ObjectRow], execution_time: float) -> str:
    """The per-object results as a Markdown table (the paper's Table VI); ``execution_time``: the goal's robot time.

    Only the demo prints it; the benchmark's documents have their own tables (``benchmark_tables``).
    """
    lines = [
        "| object | delivered | failures | arm | grasp | projection runs ok | projection (s, wall) | robot time (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        proj = f"{row.projection_successes} of {row.projection_runs}" if row.projection_runs else "off"
        failures = f"{row.failures} recovered" if row.success and row.failures else str(row.failures)
        lines.append(
            f"| {row.object_type} | {'yes' if row.success else 'NO: ' + row.failure_type} | {failures} "
            f"| {row.arm or '-'} | {row.grasp or '-'} | {proj} | {row.projection_time:.2f} "
            f"| {row.execution_time:.1f} |"
        )
    met, recovered = sum(r.failures for r in rows), sum(r.failures for r in rows if r.success)
    total = f"{met} ({recovered} recovered)" if 0 < recovered < met else f"{met} recovered" if recovered else f"{met}"
    lines.append(
        f"| **total** | {sum(r.success for r in rows)} of {len(rows)} | {total} | | | "
        f"| {sum(r.projection_time for r in rows):.2f} | {execution_time:.1f} |"
    )
    return "\n".join(lines)


def wait_for_recording(recording: Path, objects: int, timeout: float = 10.0) -> bool:
    """Wait until ``recording`` holds the last real tree with ``objects`` ended top-level tasks; whether it did.

    The result can arrive before the recorder has taken the goal's last events (it records every
    topic in one queue, and the nodes are stopped right after the result): stopping it then would
    leave the last transport "running" in the recording.
    """
    deadline = time.monotonic() + timeout
    while True:
        try:
            rec = read_recording(recording)
            real = [t for t in rec.tree_ids() if t.startswith(REAL_PREFIX)]
            roots = rec.tree(real[-1]).roots if real else []
            if len(roots) >= objects and all(root.ended_at is not None for root in roots):
                return True
        except RecordingError:
            pass  # not written yet
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.25)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point."""
    parser = _parser()
    argv = list(argv) if argv is not None else sys.argv[1:]
    try:  # --ros-args -r __ns:=/robot1: the system and the client there
        rest, namespace = tool_arguments(argv)
    except ValueError as error:
        parser.error(str(error))
    args = parser.parse_args(rest)
    try:  # what the node table refuses, refused before any node starts
        SystemOptions(
            workers=args.workers, real_time_factor=args.real_time_factor, viewer_port=args.view, namespace=namespace
        )
    except ValueError as error:
        parser.error(str(error))
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0):
        parser.error(f"--timeout must be a positive number of seconds, not {args.timeout}")
    root = Path(os.environ.get("FORESIGHT_ROOT", "."))
    run_dir = args.run_dir or root / "runs" / datetime.now().strftime("%Y%m%d-%H%M%S")
    nodes = NodeSet(run_dir / "logs")
    started = time.monotonic()
    print(f"demo: run folder {run_dir}", flush=True)
    with nodes.running():
        recording = (run_dir / RECORDING_NAME).resolve()
        start_system(
            nodes,
            args.scenario,
            args.workers,
            args.seed,
            args.projection_runs,
            recording=recording,
            reality=args.reality,
            layout_seed=args.layout_seed,
            candidate_order=args.order,
            reach_margin=args.reach_margin,
            real_time_factor=args.real_time_factor,
            viewer_port=args.view,
            namespace=namespace,
        )
        if args.view is not None:
            # The URL only once the viewer accepts connections (it starts with the other nodes).
            if wait_until_listening("127.0.0.1", args.view, VIEW_STARTUP):
                print(
                    f"demo: live view on ws://127.0.0.1:{args.view} (Foxglove: Open connection -> Foxglove WebSocket; "
                    f"layout docs/foxglove/foresight.json)",
                    flush=True,
                )
            else:
                print(
                    f"demo: the live view does not accept connections on ws://127.0.0.1:{args.view} after "
                    f"{VIEW_STARTUP:.0f} s (see {nodes.log_dir}/viewer.log); the demo goes on without it",
                    flush=True,
                )
        current = [""]

        def progress(feedback: SetTable.Feedback) -> None:
            if feedback.object_type != current[0]:
                current[0] = feedback.object_type
                print(f"[{feedback.index + 1}/{feedback.total}] transporting {feedback.object_type} ...", flush=True)

        try:
            with spinning_node("demo", ["demo", *argv]) as node:
                result = send_goal(
                    node,
                    SetTable,
                    SET_TABLE_ACTION,
                    SetTable.Goal(projection_runs=args.projection_runs),
                    timeout=demo_timeout(args.timeout, args.real_time_factor),
                    server_timeout=60.0,
                    feedback=progress,
                )
        except (GoalRejected, GoalTimeout) as error:
            dead = ", ".join(n.name for n in nodes.dead())
            print(
                f"demo: {error}" + (f" (nodes that died: {dead}; see {nodes.log_dir})" if dead else ""), file=sys.stderr
            )
            return 2
        rows = [object_row_from_msg(r) for r in result.objects]
        named = Path(result.recording) if result.recording else None
        if named is not None and named.exists() and not wait_for_recording(named, len(rows)):
            print(f"demo: {result.recording} may lack the goal's last events (the recorder lags)", file=sys.stderr)
        print()
        print(results_table(rows, result.execution_time))
        print(TABLE_LEGEND)
        print()
        print(f"{result.message}; wall time {time.monotonic() - started:.1f} s; logs in {nodes.log_dir}")
        if result.recording:
            where = result.recording
            print(
                f"task trees: {where}, a rosbag2 bag (task_tree list {where}; "
                f"task_tree projections {where} --object milk)",
                flush=True,
            )
        else:  # the executive names a recording only while the recorder reports writing it
            print(f"task trees: not recorded, see task_tree_recorder.log in {nodes.log_dir}", flush=True)
        (run_dir / "results.json").write_text(json.dumps([r.to_json() for r in rows], indent=2) + "\n")
        if args.view is not None and sys.stdin.isatty():  # the results are out: now look at the view
            input("demo: the live view stays up until you press Enter ")
    return 0 if result.success else 1


if __name__ == "__main__":
    sys.exit(main())
