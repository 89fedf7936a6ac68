"""Projection speed: per-run wall time and throughput with 1 and 2 ``projection_world`` workers.

Run from the repository root (after ``source scripts/env.sh``)::

    python packages/foresight_ros/benchmarks/projection_bench.py [--runs 8] [--rounds 2] [--workers 1 2]
        [--processes 1 2 3 4]         # also W worker processes without ROS (how far more workers go)
        [--samples M --rule robust]   # robust projection: K = runs candidates x M belief samples
        [--scenes both]               # each ROS configuration with the scene topics off and on
        [--json FILE]                 # every figure as JSON (shape: projection_bench_figures)

For each worker count it starts the whole system (reality stand-in, perception, W workers,
executive) and transports every breakfast object ``rounds`` times with ``runs`` projection
runs each, then prints, side by side: the per-run wall time as the executive sees it (one
``/projection/<w>/project`` round trip; median and p90), the time inside the worker, the
difference (messaging: request, response with the whole tree, rebuilding it) and the
throughput (projected runs per second of projection time). Before that it times the
same runs in this process without ROS (the workers' :class:`ProjectionWorker`): the share
that is geometry and plan, not messaging; ``--processes`` adds W workers in W processes of this
machine, jobs sent by pipe (:mod:`projection_bench_processes`). A second table gives the projection
time per object (all K x M runs of one transport, as the executive waits for them): median and p90.
A one-worker configuration's runs also give the most W workers could gain on them (each object
waits for its last run, so a worker idles at its end). Over ROS, the CPU time of every node while
the executive projects (from each ``projecting`` task's start to its end, by the goal's feedback;
``/proc``, :mod:`projection_bench_cpu`) is put per projected run, with the cores the nodes and the
whole machine (other load included) kept busy. With ``--scenes both`` every ROS configuration runs
with the scene topics off and on (round by round, alternating, so that the machine's load hits
both alike) and a further table puts the medians side by side (scenes on must stay within 10 %
of off). The machine's CPU count and load average are printed and written with the figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from builtin_interfaces.msg import Time
from foresight.belief import BeliefState
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.plans import default_library
from foresight.plans.transporting import transport
from foresight.projection_contract import ProjectionJob, ProjectionRunResult
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import send_goal, spinning_node
from foresight_ros.cli.demo import start_system
from foresight_ros.launcher import NodeSet
from foresight_ros.scene_markers import marker_array
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.reality import RealityEngine
from foresight_world.scene import ghost_scene
from foresight_world.worker import ProjectionWorker
from foresight_world.world import World
from projection_bench_cpu import CpuMeter
from projection_bench_figures import Configuration, CpuUse, Sample, bench_document, load_average, tables, write_json
from projection_bench_processes import ProcessWorkers
from rclpy.serialization import serialize_message

OBJECTS = ("milk", "cup", "cereal", "bowl", "spoon")


class _TimedWorker(ProjectionWorker):
    """The workers' own projection, in this process, timing every run (the geometry floor).

    With ``key_frames`` it records each run's key frames as a worker with scenes on does, and
    times apart what a worker then does after the projection: the run's ghosts as a MarkerArray.
    """

    def __init__(self, scenario: str, *, key_frames: bool = False) -> None:
        super().__init__(scenario, key_frames=key_frames)
        self.times: list[float] = []
        self.ghost_times: list[float] = []

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        started = time.perf_counter()
        result = super().project(job)
        self.times.append(time.perf_counter() - started)
        if self.key_frames:
            started = time.perf_counter()
            shapes = ghost_scene(self.frames, self.world.scenario.object_types, "run", success=True, label="run")
            serialize_message(marker_array(shapes, Time()))
            self.ghost_times.append(time.perf_counter() - started)
        return result


class _PairedWorkers:
    """Two in-process workers, key frames off and on, that project every job one right after the other.

    The order alternates from job to job, so the machine's load (shared cores) hits both alike;
    the ratio of each pair's times is the cost of recording key frames, free of the load's drift.
    """

    def __init__(self, scenario: str) -> None:
        self.off, self.on = _TimedWorker(scenario), _TimedWorker(scenario, key_frames=True)
        self._flip = False

    @property
    def workers(self) -> int:
        """One run at a time."""
        return 1

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        self._flip = not self._flip
        first, second = (self.off, self.on) if self._flip else (self.on, self.off)
        a, b = first.project(job), second.project(job)
        return a if first is self.off else b

    def close(self) -> None:
        self.off.close()
        self.on.close()


def _round_context(scenario: str, seed: int, projection: ProjectionSettings) -> PlanContext:
    """A fresh in-process reality stand-in of ``seed`` and a plan context projecting with ``projection``."""
    real = World(scenario)
    return PlanContext(
        PlanDependencies(
            RealityEngine(real, rng=seed), GeometricKnowledge(World(scenario, objects=False)), default_library()
        ),
        belief=BeliefHolder(BeliefState(robot_pose=real.base_pose(), joint_positions=real.joint_positions())),
        seed=seed,
        projection=projection,
    )


def _set_table(ctx: PlanContext, sample: Sample) -> None:
    """Transport every breakfast object to the table; each one's projection figures go to ``sample``."""
    for obj in OBJECTS:
        result = transport(ctx, obj, target_location="table")
        sample.per_object.append(result.projection_time)
        sample.object_runs.append([run.duration for run in result.runs])
        sample.projection_time += result.projection_time
        sample.runs += len(result.runs)


def paired_in_process(scenario: str, runs: int, rounds: int, seed: int) -> tuple[list[float], list[float], list[float]]:
    """Per-run times with key frames off and on (paired, same jobs) and the ghosts' build times."""
    off: list[float] = []
    on: list[float] = []
    ghosts: list[float] = []
    for r in range(rounds):
        pair = _PairedWorkers(scenario)
        _set_table(_round_context(scenario, seed + r, ProjectionSettings(pair, runs)), Sample())
        off += pair.off.times
        on += pair.on.times
        ghosts += pair.on.ghost_times
        pair.close()
    return off, on, ghosts


def in_process(
    scenario: str,
    runs: int,
    rounds: int,
    seed: int,
    *,
    rule: str = "best-run",
    samples: int = 1,
    key_frames: bool = False,
    first_round: int = 0,
) -> Sample:
    """Project every object ``rounds`` times in this process (reality stand-in in-process too)."""
    sample = Sample()
    for r in range(first_round, first_round + rounds):
        projection = _TimedWorker(scenario, key_frames=key_frames)
        _set_table(_round_context(scenario, seed + r, ProjectionSettings(projection, runs, rule, samples)), sample)
        sample.wall += projection.times
        sample.worker += projection.times
        sample.ghosts += projection.ghost_times
    return sample


class _ProjectingMeter:
    """CPU of the nodes while the executive projects: from each ``projecting`` task's start to its end.

    The executive's feedback names every real task as it starts and ends (a few ms late); the
    intervals between a ``projecting`` task's ``running`` and its end add up.
    """

    def __init__(self, nodes: NodeSet) -> None:
        self._meter = CpuMeter({n.name: n.popen.pid for n in nodes.nodes} | {"bench": os.getpid()})
        self._running = False
        self.use: CpuUse | None = None

    def feedback(self, message: Transport.Feedback) -> None:
        """A feedback of the goal: start or stop at the ``projecting`` task."""
        if message.task_path.rsplit("/", 1)[-1].split("#")[0] != "projecting":
            return
        if message.status == "running" and not self._running:
            self._meter.start()
            self._running = True
        elif message.status in ("succeeded", "failed") and self._running:
            part = self._meter.stop()
            self.use = part if self.use is None else self.use.merged(part)
            self._running = False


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
    scenes: bool | None = None,
    first_round: int = 0,
) -> Sample:
    """Start the system with ``workers`` workers and transport every object ``rounds`` times."""
    sample = Sample()
    for r in range(first_round, first_round + rounds):
        nodes = NodeSet(log_root / f"w{workers}-r{r}-scenes-{scenes}")
        with nodes.running():
            start_system(nodes, "breakfast", workers, seed + r, runs, scenes=scenes)
            meter = _ProjectingMeter(nodes)
            with spinning_node(f"projection_bench_{workers}_{r}") as node:
                for obj in OBJECTS:
                    goal = Transport.Goal(object_type=obj, target_location="table", projection_runs=runs)
                    goal.projection_rule, goal.belief_samples, goal.reprojections = rule, samples, reprojections
                    result = send_goal(
                        node,
                        Transport,
                        "/executive/transport",
                        goal,
                        timeout=300,
                        server_timeout=60,
                        feedback=meter.feedback,
                    )
                    sample.per_object.append(result.projection_time)
                    sample.object_runs.append([p.wall_time for p in result.projection])
                    sample.projection_time += result.projection_time
                    sample.runs += len(result.projection)
                    sample.wall += [p.wall_time for p in result.projection]
                    sample.worker += [p.worker_time for p in result.projection]
        sample = sample.merged(Sample(cpu=meter.use))
    return sample


def in_processes(scenario: str, workers: int, runs: int, rounds: int, seed: int, *, first_round: int = 0) -> Sample:
    """Project every object ``rounds`` times with ``workers`` worker processes (no ROS)."""
    sample = Sample()
    for r in range(first_round, first_round + rounds):
        pool = ProcessWorkers(scenario, workers)
        try:
            _set_table(_round_context(scenario, seed + r, ProjectionSettings(pool, runs)), sample)
            sample.wall += pool.times
            sample.worker += pool.worker_times
        finally:
            pool.close()
    return sample


Results = dict[str, tuple[Configuration, Sample]]


def _add(results: Results, name: str, config: Configuration, part: Sample) -> None:
    """``part`` merged into the configuration ``name``'s sample."""
    results[name] = (config, results[name][1].merged(part) if name in results else part)


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8, help="projection runs per object")
    parser.add_argument("--rounds", type=int, default=2, help="set-table rounds per configuration (fresh system)")
    parser.add_argument("--workers", type=int, nargs="*", default=[1, 2], help="worker counts to compare over ROS")
    parser.add_argument(
        "--processes",
        type=int,
        nargs="*",
        default=[],
        help="worker counts to compare without ROS: W worker processes of this machine (e.g. 1 2 3 4)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--samples", type=int, default=1, help="belief samples per candidate (M); 1 = the paper")
    parser.add_argument("--rule", choices=("best-run", "robust"), default="best-run", help="projection rule")
    parser.add_argument("--reprojections", type=int, default=0, help="re-projections per segment (ROS only)")
    parser.add_argument("--skip-in-process", action="store_true", help="no in-process configuration")
    parser.add_argument(
        "--scenes", choices=("on", "off", "both"), default="on", help="scene topics in the ROS configurations"
    )
    parser.add_argument("--json", type=Path, help="also write every figure to this file (see projection_bench_figures)")
    return parser.parse_args()


def _measure(args: argparse.Namespace, modes: tuple[bool, ...]) -> Results:
    """Every configuration's sample, in measuring order."""
    results: Results = {}
    scenes_named = len(modes) > 1
    if not args.skip_in_process:
        for r in range(args.rounds):
            for scenes in modes:
                key = f"in-process, scenes {'on' if scenes else 'off'}" if scenes_named else "in-process"
                part = in_process(
                    "breakfast",
                    args.runs,
                    1,
                    args.seed,
                    rule=args.rule,
                    samples=args.samples,
                    key_frames=scenes,
                    first_round=r,
                )
                _add(results, key, Configuration("in-process", 1, scenes if scenes_named else None), part)
        print("  in-process done", flush=True)
    for w in args.processes:
        for r in range(args.rounds):
            part = in_processes("breakfast", w, args.runs, 1, args.seed, first_round=r)
            _add(results, f"{w} worker process{'es' if w > 1 else ''}", Configuration("processes", w, None), part)
        print(f"  {w} worker process(es) done", flush=True)
    with tempfile.TemporaryDirectory(prefix="projection-bench-") as logs:
        for w in args.workers:
            name = f"ROS, {w} worker{'s' if w > 1 else ''}"
            for r in range(args.rounds):  # alternating rounds: load drift hits every mode alike
                for scenes in modes:
                    key = f"{name}, scenes {'on' if scenes else 'off'}" if scenes_named else name
                    part = over_ros(
                        w,
                        args.runs,
                        1,
                        args.seed,
                        Path(logs),
                        rule=args.rule,
                        samples=args.samples,
                        reprojections=args.reprojections,
                        scenes=scenes,
                        first_round=r,
                    )
                    _add(results, key, Configuration("ros", w, scenes if scenes_named else None), part)
            print(f"  {w} worker(s) done", flush=True)
    return results


def _paired(args: argparse.Namespace) -> dict[str, float]:
    """Key frames off and on, paired run by run in this process (printed as it is measured)."""
    off, on, ghosts = paired_in_process("breakfast", args.runs, args.rounds, args.seed)
    paired = {
        "runs": len(off),
        "off_median_s": statistics.median(off),
        "on_median_s": statistics.median(on),
        "ratio_on_off_median": statistics.median(b / a for a, b in zip(off, on, strict=True)),
        "ghosts_median_s": statistics.median(ghosts),
    }
    print(
        f"  in-process, paired (each run with key frames off, then on, or the other way round): {len(off)} runs, "
        f"median {paired['off_median_s'] * 1000:.1f} ms off, {paired['on_median_s'] * 1000:.1f} ms on, "
        f"median ratio on / off {paired['ratio_on_off_median']:.3f}; ghosts of a run (built after it) "
        f"median {paired['ghosts_median_s'] * 1000:.1f} ms",
        flush=True,
    )
    return paired


def main() -> None:
    """Entry point."""
    args = _arguments()
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
    load_start = load_average()
    print(
        f"projection: {args.runs} runs x {args.samples} samples ({args.rule}) x {len(OBJECTS)} objects"
        f" x {args.rounds} rounds, cpus {os.cpu_count()}, load average {load_start[0]:.2f}"
    )
    modes = {"on": (True,), "off": (False,), "both": (False, True)}[args.scenes]
    paired = _paired(args) if args.scenes == "both" and not args.skip_in_process else None
    results = _measure(args, modes)
    settings = {
        key: getattr(args, key)
        for key in ("runs", "rounds", "samples", "rule", "reprojections", "workers", "processes", "scenes", "seed")
    }
    document = bench_document(
        results, settings=settings, cpus=os.cpu_count(), load_start=load_start, load_end=load_average(), paired=paired
    )
    print()
    print(tables(document))
    if args.json is not None:
        write_json(args.json, document)
        print(f"\nfigures written to {args.json}")


if __name__ == "__main__":
    main()
