"""``transport milk --to table``: send one Transport goal and show its progress.

To a system in a namespace as ``ros2`` tools do: ``transport milk --ros-args -r __ns:=/robot1``
(the goal goes to ``/robot1/executive/transport``).

Exit code 0 when the object was delivered, 1 when the transport failed, 2 on usage or
connection errors (an executive that died under the goal included: reported within
``action_client.LOST_BOUND`` s), 130 when SIGINT or SIGTERM ended the wait.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from foresight_interfaces.action import Transport

from ..channels import TRANSPORT_ACTION, tool_arguments
from .action_client import GoalInterrupted, GoalRejected, GoalTimeout, send_goal, spinning_node

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="transport",
        description="Send a Transport goal to executive/transport (in a namespace: --ros-args -r __ns:=/robot1).",
    )
    parser.add_argument("object_type", help="object type, e.g. milk, cup, cereal, bowl, spoon")
    parser.add_argument("--to", dest="target", default="table", help="target location (default: table)")
    parser.add_argument("--from", dest="search", default="", help="search location (default: anywhere likely)")
    parser.add_argument("--arm", default="", choices=["", "left", "right"], help="constrain the arm")
    parser.add_argument("--grasp", default="", help="constrain the grasp (back, front, left-side, right-side, top)")
    parser.add_argument("--runs", type=int, default=-1, help="projection runs (-1 node default, 0 off)")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds to wait for the result")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point."""
    argv = list(argv if argv is not None else sys.argv)
    parser = _parser()
    try:
        rest, _ = tool_arguments(argv[1:])
    except ValueError as error:
        parser.error(str(error))
    args = parser.parse_args(rest)
    goal = Transport.Goal(
        object_type=args.object_type,
        target_location=args.target,
        search_location=args.search,
        arm=args.arm,
        grasp=args.grasp,
        projection_runs=args.runs,
    )
    last = [""]

    def show(feedback: Transport.Feedback) -> None:
        line = f"[{feedback.phase}] {feedback.task_path} {feedback.status}"
        if feedback.projection_runs_total:
            line += f"  projection {feedback.projection_runs_done}/{feedback.projection_runs_total}"
        if line != last[0]:
            print(line, flush=True)
            last[0] = line

    try:
        with spinning_node("transport_cli", argv) as node:  # its --ros-args: e.g. the namespace
            result = send_goal(node, Transport, TRANSPORT_ACTION, goal, timeout=args.timeout, feedback=show)
    except GoalInterrupted:
        return 130
    except (GoalRejected, GoalTimeout) as error:
        print(f"transport: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    if args.json:
        print(json.dumps(_result_data(result), indent=2))
    else:
        status = "delivered" if result.success else f"FAILED ({result.failure_type}: {result.message})"
        print(f"{args.object_type}: {status}")
        for kv in result.parameters:
            print(f"  {kv.key} = {kv.value}")
        print(
            f"  projection {result.projection_time:.2f} s, inference {result.inference_time:.3f} s, "
            f"execution {result.execution_time:.1f} s (robot time), failures {result.failures}"
        )
    return 0 if result.success else 1


def _result_data(result: Transport.Result) -> dict[str, object]:
    return {
        "success": result.success,
        "failure_type": result.failure_type,
        "message": result.message,
        "parameters": {kv.key: json.loads(kv.value) for kv in result.parameters},
        "projection": [
            {"run": r.run, "worker": r.worker, "success": r.success, "cost": r.cost, "chosen": r.chosen}
            for r in result.projection
        ],
        "projection_time": result.projection_time,
        "inference_time": result.inference_time,
        "execution_time": result.execution_time,
        "failures": result.failures,
        "failure_types": list(result.failure_types),
        "tree_id": result.tree_id,
        "recording": result.recording,
    }


if __name__ == "__main__":
    sys.exit(main())
