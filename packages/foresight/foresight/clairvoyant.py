"""The clairvoyant bound (evaluation only): a candidate replayed on an exact copy of reality.

A robot cannot know what reality will do; the benchmark's clairvoyant row can, because its
reality is a simulation that can be copied (:class:`~foresight.projection_contract.RealityReplica`).
It reads every projection mode against this limit: of the candidates a projection proposed,
the one that really meets the fewest failures. A replay is the real body with the candidate's
parameters, in a context of its own: the replica's process modules, a copy of the belief and of
the random source the real run starts from, and a tree of its own (never the real one). The
real run with the chosen parameters therefore meets what its replay met.
"""

from __future__ import annotations

import contextlib
import random
from collections.abc import Mapping, Sequence
from dataclasses import replace
from functools import partial
from typing import Any

from .context import PlanContext
from .designators import Designator
from .failures import PlanFailure
from .language import run_task, use_context
from .projection_contract import ProjectionOutcome, RealityReplica
from .segments import Segment
from .task_tree import TaskTree, leaf_failures

__all__ = ["choose_by_replay", "copy_random", "replay_failures"]


def copy_random(source: random.Random) -> random.Random:
    """An independent random source in the same state (it draws the numbers ``source`` would)."""
    copy = random.Random()
    copy.setstate(source.getstate())
    return copy


def replay_failures(
    ctx: PlanContext,
    replica: RealityReplica,
    segment: Segment,
    parameters: Mapping[str, Any],
    *,
    root: tuple[str, Designator | None],
    tree_id: str,
) -> int:
    """Make ``replica`` a copy of reality, run ``segment``'s real body there with ``parameters``; its failures.

    ``ctx`` is the real context, which stays untouched: no motion on its process modules, no task
    in its tree, no number drawn from its random source, no change of its belief.
    """
    body = ctx.deps.library.segment_body(segment)
    replica.copy_reality()
    run = PlanContext(
        replace(ctx.deps, process_modules=replica.process_modules),
        belief=ctx.belief.copy(),
        tree=TaskTree(tree_id, ctx.deps.clock),
        rng=copy_random(ctx.random),
        cancel=ctx.cancel,
    )
    name, description = root
    # A failed replay is an answer, not a fault: its failures are counted as the real tree's are.
    with use_context(run), contextlib.suppress(PlanFailure):
        run_task(name, partial(body, dict(parameters)), description, {"replay": tree_id})
    return len(leaf_failures(run.tree))


def choose_by_replay(
    ctx: PlanContext,
    outcome: ProjectionOutcome,
    replica: RealityReplica,
    segment: Segment,
    parameters: Sequence[str],
    *,
    root: tuple[str, Designator | None],
) -> None:
    """Replay every candidate of ``outcome`` (its successful nominal runs' ``parameters``) and choose the one
    with the fewest real failures; ties to the cheaper, then the earlier, run. Each run's
    ``replay_failures`` says what its replay met."""
    best: tuple[int, float, int] | None = None
    for k, record in enumerate(outcome.records):
        if record.cost is None or record.candidate >= 0:
            continue  # only successful nominal runs propose a candidate
        params = {p: record.parameters[p] for p in parameters if p in record.parameters}
        tree_id = f"{ctx.projection.tree_prefix}/replay/{record.run_index}"
        record.replay_failures = replay_failures(ctx, replica, segment, params, root=root, tree_id=tree_id)
        key = (record.replay_failures, record.cost, k)
        if best is None or key < best:
            best = key
    if best is not None:
        outcome.chosen_run = best[2]
