"""Projection speed: per-run wall time and throughput with 1 and 2 ``projection_world`` workers.

Run from the repository root (after ``source scripts/env.sh``)::

    python packages/foresight_ros/benchmarks/projection_bench.py [--runs 8] [--rounds 2] [--workers 1 2]
        [--samples M --rule robust]   # robust projection: K = runs candidates x M belief samples

For each worker count it starts the whole system (reality stand-in, perception, W workers,
executive) and transports every breakfast object ``rounds`` times with ``runs`` projection
runs each, then prints, side by side: the per-run wall time as the executive sees it (one
``/projection/<w>/project`` round trip; median and p90), the time inside the worker, the
difference (messaging: request, response with the whole tree, rebuilding it) and the
throughput (projected runs per second of projection time). Before that it times the
same runs in this process without ROS (the workers' :class:`ProjectionWorker`): the share
that is geometry and plan, not messaging. A second table gives the projection time per object
(all K x M runs of one transport, as the executive waits for them): median and p90.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from foresight.belief import BeliefState
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.plans import default_library
from foresight.plans.transporting import transport
from foresight.projection_contract import ProjectionJob, ProjectionRunResult
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import send_goal, spinning_node
from foresight_ros.cli.demo import start_system
from foresight_ros.launcher import NodeSet
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.reality import RealityEngine
from foresight_world.worker import ProjectionWorker
from foresight_world.world import World

OBJECTS = ("milk", "cup", "cereal", "bowl", "spoon")


@dataclass
class Sample:
    """Per-run figures of one configuration."""

    wall: list[float] = field(default_factory=list)
    worker: list[float] = field(default_factory=list)
    projection_time: float = 0.0
    runs: int = 0
    per_object: list[float] = field(default_factory=list)
    """Projection wall time of each transported object (every run of its projection), seconds."""


def _p90(values: list[float]) -> float:
    return statistics.quantiles(values, n=10)[-1] if len(values) > 1 else values[0]


class _TimedWorker(ProjectionWorker):
    """The workers' own projection, in this process, timing every run (the geometry floor)."""

    def __init__(self, scenario: str) -> None:
        super().__init__(scenario)
        self.times: list[float] = []

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        started = time.perf_counter()
        result = super().project(job)
        self.times.append(time.perf_counter() - started)
        return result


def in_process(scenario: str, runs: int, rounds: int, seed: int, *, rule: str = "best-run", samples: int = 1) -> Sample:
    """Project every object ``rounds`` times in this process (reality stand-in in-process too)."""
    sample = Sample()
    for r in range(rounds):
        real = World(scenario)
        reality = RealityEngine(real, rng=seed + r)
        projection = _TimedWorker(scenario)
        ctx = PlanContext(
            PlanDependencies(reality, GeometricKnowledge(World(scenario, objects=False)), default_library()),
            belief=BeliefHolder(BeliefState(robot_pose=real.base_pose(), joint_positions=real.joint_positions())),
            seed=seed + r,
            projection=ProjectionSettings(projection, runs, rule, samples),
        )
        for obj in OBJECTS:
            result = transport(ctx, obj, target_location="table")
            sample.per_object.append(result.projection_time)
            sample.projection_time += result.projection_time
            sample.runs += len(result.runs)
        sample.wall += projection.times
        sample.worker += projection.times
    return sample


def over_ros(
    workers: int,
    runs: int,
    rounds: int,
    seed: int,
    log_root: Path,
    *,
    rule: str = "best-run",
    samples: int = 1,
    reprojections: int = 0,
) -> Sample:
    """Start the system with ``workers`` workers and transport every object ``rounds`` times."""
    sample = Sample()
    for r in range(rounds):
        nodes = NodeSet(log_root / f"w{workers}-r{r}")
        with nodes.running():
            start_system(nodes, "breakfast", workers, seed + r, runs)
            with spinning_node(f"projection_bench_{workers}_{r}") as node:
                for obj in OBJECTS:
                    goal = Transport.Goal(object_type=obj, target_location="table", projection_runs=runs)
                    goal.projection_rule, goal.belief_samples, goal.reprojections = rule, samples, reprojections
                    result = send_goal(node, Transport, "/executive/transport", goal, timeout=300, server_timeout=60)
                    sample.per_object.append(result.projection_time)
                    sample.projection_time += result.projection_time
                    sample.runs += len(result.projection)
                    sample.wall += [p.wall_time for p in result.projection]
                    sample.worker += [p.worker_time for p in result.projection]
    return sample


def main() -> None:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8, help="projection runs per object")
    parser.add_argument("--rounds", type=int, default=2, help="set-table rounds per configuration (fresh system)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts to compare")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--samples", type=int, default=1, help="belief samples per candidate (M); 1 = the paper")
    parser.add_argument("--rule", choices=("best-run", "robust"), default="best-run", help="projection rule")
    parser.add_argument("--reprojections", type=int, default=0, help="re-projections per segment (ROS only)")
    parser.add_argument("--skip-in-process", action="store_true", help="only the ROS configurations")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
    print(
        f"projection: {args.runs} runs x {args.samples} samples ({args.rule}) x {len(OBJECTS)} objects"
        f" x {args.rounds} rounds, cpus {os.cpu_count()}"
    )
    results: dict[str, Sample] = {}
    if not args.skip_in_process:
        results["in-process"] = in_process(
            "breakfast", args.runs, args.rounds, args.seed, rule=args.rule, samples=args.samples
        )
        print("  in-process done", flush=True)
    with tempfile.TemporaryDirectory(prefix="projection-bench-") as logs:
        for w in args.workers:
            name = f"ROS, {w} worker{'s' if w > 1 else ''}"
            results[name] = over_ros(
                w,
                args.runs,
                args.rounds,
                args.seed,
                Path(logs),
                rule=args.rule,
                samples=args.samples,
                reprojections=args.reprojections,
            )
            print(f"  {w} worker(s) done", flush=True)
    print()
    print(
        "| configuration | runs | wall median (s) | wall p90 (s) | worker median (s) | messaging median (s) "
        "| runs/s | vs 1 worker |"
    )
    print("|---|---|---|---|---|---|---|---|")
    base = None
    for name, s in results.items():
        throughput = s.runs / s.projection_time
        if name.startswith("ROS") and base is None:
            base = throughput
        ratio = f"{throughput / base:.2f}x" if name.startswith("ROS") and base else "-"
        messaging = statistics.median(w - k for w, k in zip(s.wall, s.worker, strict=True))
        print(
            f"| {name} | {s.runs} | {statistics.median(s.wall):.3f} | {_p90(s.wall):.3f} "
            f"| {statistics.median(s.worker):.3f} | {messaging:.3f} | {throughput:.1f} | {ratio} |"
        )

    print()
    print("| configuration | objects | projection time per object, median (s) | p90 (s) | runs per object |")
    print("|---|---|---|---|---|")
    for name, s in results.items():
        print(
            f"| {name} | {len(s.per_object)} | {statistics.median(s.per_object):.3f} | {_p90(s.per_object):.3f} "
            f"| {s.runs / len(s.per_object):.1f} |"
        )


if __name__ == "__main__":
    main()
