"""Task-tree overhead per task (µs) and successful_fetch_and_deliver_params on a 10 000-task tree.

Run: ``python packages/foresight/benchmarks/task_tree_bench.py``
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from foresight.designators import an_action
from foresight.geometry import Pose
from foresight.introspection import successful_fetch_and_deliver_params
from foresight.language import run_task, use_context
from foresight.plans.transporting import transport
from foresight.task_tree import TaskTree
from foresight.testing import make_fake_context

REPEATS = 7


def _noop() -> None:
    return None


def overhead_per_task(n: int = 2000) -> tuple[float, float]:
    """Median µs per task of run_task (create, start, succeed, 3 events) minus a bare call."""
    ctx, _ = make_fake_context()
    action = an_action(type="navigating", location=Pose.from_xy_yaw(1.0, 2.0, 0.3))
    samples, bare = [], []
    for _ in range(REPEATS):
        ctx.tree = TaskTree("bench")
        with use_context(ctx):
            t0 = time.perf_counter()
            with_tree = run_task("root", lambda: [run_task("navigating", lambda: None, action) for _ in range(n)])
            t1 = time.perf_counter()
        del with_tree
        noop = _noop
        t2 = time.perf_counter()
        for _ in range(n):
            noop()
        t3 = time.perf_counter()
        samples.append((t1 - t0) / n * 1e6)
        bare.append((t3 - t2) / n * 1e6)
    return statistics.median(samples) - statistics.median(bare), statistics.median(samples)


def big_tree(target: int = 10_000) -> tuple[TaskTree, str]:
    """A real transport tree (fake backend), plus filler transports until ``target`` tasks."""
    ctx, _ = make_fake_context(seed=1)
    result = transport(ctx, "cup", search_location="counter", target_location="table")
    assert result.success
    with use_context(ctx):
        while len(ctx.tree) < target:
            run_task(
                "filler",
                lambda: [run_task("navigating", lambda: None, an_action(type="navigating")) for _ in range(99)],
            )
    return ctx.tree, result.task_path


def query_time(tree: TaskTree, path: str) -> tuple[float, float]:
    """Median ms of successful_fetch_and_deliver_params on the transporting subtree and on the whole tree."""
    sub, whole = [], []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        found = list(successful_fetch_and_deliver_params(tree, path))
        t1 = time.perf_counter()
        list(successful_fetch_and_deliver_params(tree, None))
        t2 = time.perf_counter()
        assert len(found) == 1
        sub.append((t1 - t0) * 1e3)
        whole.append((t2 - t1) * 1e3)
    return statistics.median(sub), statistics.median(whole)


def main() -> int:
    """Print the figures."""
    net, gross = overhead_per_task()
    print(f"task-tree overhead per task: {net:.1f} µs (run_task total {gross:.1f} µs, median of {REPEATS})")
    tree, path = big_tree()
    sub, whole = query_time(tree, path)
    print(
        f"successful_fetch_and_deliver_params on a {len(tree)}-task tree: "
        f"{sub:.2f} ms (transporting subtree), {whole:.2f} ms (whole tree as parent), median of {REPEATS}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
