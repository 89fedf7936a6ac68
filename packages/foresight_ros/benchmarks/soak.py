"""Soak: many ordinary transports in a row on one node set — does the robot ever stay stuck?

Run from the repository root (after ``source scripts/env.sh``)::

    python packages/foresight_ros/benchmarks/soak.py [--goals 150] [--workers 1] [--seed 0] [--json soak.json]
        [--record soak.mcap]   # every task tree, for `task_tree show` of a failed goal

Starts the whole system once (reality stand-in with the default ``mismatch``, perception, the
workers, the executive with its default projection) and sends ``--goals`` Transport goals one
after the other: the five breakfast objects to the table, then back to the counter, and so on.
After every goal it asks the stand-in for its true state (the soak may: it is a test harness,
not the robot) and counts objects that are neither in a hand nor resting on furniture; every
ten goals it reads each node's resident memory. It prints every failed goal, the longest run of
failed goals in a row, objects lost, nodes that died and the memory per node after warm-up, at
the end, its growth per goal over the second half of the goals and the goal after which it rose
most. Memory that only rises in steps, at the goals with the most failures (their trees are
the largest), is the allocators keeping a new peak, not a leak: it stays flat between such goals
and the second half's growth per goal falls as the run gets longer; a leak keeps a steady slope.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from dataclasses import asdict, dataclass
from itertools import pairwise
from pathlib import Path

from foresight.geometry import Pose
from foresight_interfaces.action import Transport
from foresight_interfaces.srv import GroundTruth
from foresight_ros.cli.action_client import GoalRejected, GoalTimeout, send_goal, spinning_node
from foresight_ros.cli.demo import start_system
from foresight_ros.conversions import belief_from_msg, furniture_from_msgs
from foresight_ros.launcher import NodeSet
from foresight_ros.nodes.pr2_motion import GROUND_TRUTH_SERVICE
from foresight_ros.process_module_client import BackendUnavailable, call_service
from foresight_world.scenario import Scenario, load_scenario
from rclpy.client import Client

OBJECTS = ("milk", "cup", "cereal", "bowl", "spoon")
TARGETS = ("table", "counter")
RSS_EVERY = 10
WARM_UP = 20
"""Goals after which a node's memory counts as warmed up (caches, pybullet worlds, DDS buffers)."""


@dataclass(frozen=True)
class GoalRow:
    """One goal of the soak."""

    index: int
    object_type: str
    target: str
    success: bool
    failure_type: str
    message: str
    failures: int
    wall_time: float
    robot_time: float
    off_surface: tuple[str, ...]
    """Objects neither held nor resting on furniture after the goal (the stand-in's truth)."""


def _on_furniture(pose: Pose, furniture: dict[str, Pose], scenario: Scenario) -> bool:
    """Whether ``pose`` rests on a piece of furniture's top (its true pose; 5 cm of slack around it)."""
    sizes = {f.name: f for f in scenario.furniture}
    x, y, z = pose.position
    for name, where in furniture.items():
        spec = sizes.get(name)
        if spec is None:
            continue
        local = where.inverse().compose(Pose((x, y, z))).position
        sx, sy, _ = spec.size
        if abs(local[0]) <= sx / 2 + 0.05 and abs(local[1]) <= sy / 2 + 0.05 and 0.0 <= z - spec.top <= 0.35:
            return True
    return False


def _off_surface(client: Client, scenario: Scenario) -> tuple[str, ...]:
    """Objects the stand-in has neither in a hand nor resting on furniture (a read: duration 0)."""
    read = GroundTruth.Request(duration=0.0)
    try:
        answer = call_service(client, read, 10.0, probe=read)
    except BackendUnavailable as error:
        return (f"<no ground truth: {error}>",)
    truth = belief_from_msg(answer.truth)
    furniture = furniture_from_msgs(answer.furniture)
    held = set(truth.held.values())
    return tuple(
        sorted(
            name
            for name, obj in truth.objects.items()
            if name not in held and not _on_furniture(obj.pose, furniture, scenario)
        )
    )


def _rss_kib(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def _second_half_slope(samples: list[tuple[int, int | None]]) -> float:
    """KiB per goal between the sample nearest the middle goal and the last one (NaN without both)."""
    known = [(goal, kib) for goal, kib in samples if kib is not None]
    if len(known) < 2:
        return float("nan")
    middle = min(known[:-1], key=lambda s: abs(s[0] - known[-1][0] / 2))
    return (known[-1][1] - middle[1]) / (known[-1][0] - middle[0])


def _largest_rise(samples: list[tuple[int, int | None]]) -> str:
    """``"31-36"``: the sample interval (goals) after warm-up in which the memory rose most."""
    known = [(goal, kib) for goal, kib in samples if kib is not None and goal > WARM_UP]
    steps = [(b[1] - a[1], f"{a[0] + 1}-{b[0]}") for a, b in pairwise(known)]
    return max(steps)[1] if steps else "-"


def _longest_failing_run(rows: list[GoalRow]) -> int:
    longest = current = 0
    for row in rows:
        current = 0 if row.success else current + 1
        longest = max(longest, current)
    return longest


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--goals", type=int, default=150, help="transport goals in a row (default 150)")
    parser.add_argument("--workers", type=int, default=1, help="projection workers (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the nodes (default 0)")
    parser.add_argument("--timeout", type=float, default=600.0, help="s one goal may take (default 600)")
    parser.add_argument("--json", type=Path, default=None, help="write every goal's row and the memory here")
    parser.add_argument("--record", type=Path, default=None, help="record every task tree to this MCAP file")
    args = parser.parse_args()
    if args.goals < 1 or args.workers < 1:
        parser.error("--goals and --workers must be at least 1")
    scenario = load_scenario("breakfast")
    rows: list[GoalRow] = []
    rss: dict[str, list[tuple[int, int | None]]] = {}
    with tempfile.TemporaryDirectory(prefix="foresight-soak-") as tmp:
        nodes = NodeSet(Path(tmp) / "logs")
        with nodes.running(), spinning_node("foresight_soak") as node:
            recording = None if args.record is None else args.record.resolve()
            start_system(nodes, "breakfast", args.workers, args.seed, 4, recording=recording)
            truth_client = node.create_client(GroundTruth, GROUND_TRUTH_SERVICE)
            if not truth_client.wait_for_service(timeout_sec=60.0):
                print(f"no {GROUND_TRUTH_SERVICE} after 60 s")
                return 1
            started = time.monotonic()
            for index in range(args.goals):
                object_type = OBJECTS[index % len(OBJECTS)]
                target = TARGETS[(index // len(OBJECTS)) % len(TARGETS)]
                began = time.monotonic()
                try:
                    result = send_goal(
                        node,
                        Transport,
                        "/executive/transport",
                        Transport.Goal(object_type=object_type, target_location=target),
                        timeout=args.timeout,
                    )
                except (GoalRejected, GoalTimeout) as error:  # lost, interrupted, timed out: report what ran
                    print(f"[{index + 1:3d}/{args.goals}] no result: {error}", flush=True)
                    break
                row = GoalRow(
                    index,
                    object_type,
                    target,
                    bool(result.success),
                    result.failure_type,
                    result.message[:160],
                    int(result.failures),
                    time.monotonic() - began,
                    float(result.execution_time),
                    _off_surface(truth_client, scenario),
                )
                rows.append(row)
                mark = "ok " if row.success else "FAIL"
                print(
                    f"[{index + 1:3d}/{args.goals}] {mark} {object_type:>6} -> {target:<7} failures {row.failures:2d}"
                    f"  {row.wall_time:5.1f} s wall"
                    + ("" if row.success else f"  {row.failure_type}: {row.message[:90]}")
                    + (f"  OFF A SURFACE: {', '.join(row.off_surface)}" if row.off_surface else ""),
                    flush=True,
                )
                if index % RSS_EVERY == 0 or index == args.goals - 1:
                    for proc in nodes.nodes:
                        rss.setdefault(proc.name, []).append((index + 1, _rss_kib(proc.popen.pid)))
                dead = [proc.name for proc in nodes.dead()]
                if dead:
                    print(f"nodes died: {', '.join(dead)}")
                    break
            elapsed = time.monotonic() - started
            dead = [proc.name for proc in nodes.dead()]
    failed = [r for r in rows if not r.success]
    lost = sorted({name for r in rows for name in r.off_surface})
    print()
    print(f"goals {len(rows)}, delivered {len(rows) - len(failed)}, failed {len(failed)}, {elapsed:.0f} s wall")
    print(f"longest run of failed goals in a row: {_longest_failing_run(rows)}")
    print(f"objects ever off a surface: {', '.join(lost) or 'none'}; nodes died: {', '.join(dead) or 'none'}")
    print(
        f"resident memory (MiB): node, after warm-up (goal > {WARM_UP}), at the end, growth;"
        " KiB per goal over the second half; the goals after warm-up in which it rose most"
    )
    for name, samples in rss.items():
        warm = next((kib for goal, kib in samples if goal > WARM_UP and kib is not None), None)
        last = samples[-1][1]
        if warm is not None and last is not None:
            print(
                f"  {name:<20} {warm / 1024:7.1f} {last / 1024:7.1f} {100 * (last - warm) / warm:+6.1f} %"
                f" {_second_half_slope(samples):+7.1f} KiB/goal  goal {_largest_rise(samples)}"
            )
    heavy = sorted(rows, key=lambda r: -r.failures)[:3]
    print("most failures: " + ", ".join(f"goal {r.index + 1} ({r.failures})" for r in heavy))
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {"goals": [asdict(r) for r in rows], "rss_kib": rss, "wall_time": elapsed, "dead": dead}, indent=1
            )
        )
    return 1 if dead or lost else 0


if __name__ == "__main__":
    raise SystemExit(main())
