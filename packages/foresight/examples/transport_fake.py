"""The paper's transport plan against the fake backend: project, choose, execute, show.

Run: ``python packages/foresight/examples/transport_fake.py [object-type] [runs] [seed]``
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from foresight.plans.transporting import transport, transport_action
from foresight.render import render_parameters, render_tree
from foresight.testing import FakeProjection, make_fake_context


def main() -> int:
    """Transport one object from the counter to the table with projection and print the outcome."""
    object_type = sys.argv[1] if len(sys.argv) > 1 else "milk"
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    ctx, _ = make_fake_context(seed=seed, projection=FakeProjection(workers=2), runs=runs, perception_noise=0.005)
    print(transport_action(object_type, search_location="counter", target_location="table"))
    result = transport(ctx, object_type, search_location="counter", target_location="table")

    print(f"\nProjection: {len(result.runs)} runs in {result.projection_time * 1000:.1f} ms")
    for r in result.runs:
        cost = "—" if r.cost is None else f"{r.cost:.2f}"
        mark = "  ← chosen" if r.run_index == result.chosen_run else ""
        failures = ", ".join(f"{n}× {name}" for name, n in Counter(r.failures).items()) or "none"
        outcome = r.outcome if not r.failure else f"{r.outcome} ({r.failure})"
        print(f"  run {r.run_index}: {outcome:32s} cost {cost:>6s}  failures: {failures}{mark}")
    print("\nChosen parameters:")
    print(render_parameters(result.chosen_parameters))
    print("\nReal task tree:")
    print(render_tree(ctx.tree, parameters=False))
    print(f"\n{'succeeded' if result.success else 'failed: ' + str(result.failure)}")
    return 0 if result.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
