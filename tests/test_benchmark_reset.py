"""A scenario run after the benchmark's resets gives the same rows as fresh nodes for the same
(layout, seed): what lets one node set serve every run of the benchmark."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.action import SetTable
from foresight_ros.benchmark_figures import WITH, WITHOUT, ScenarioRun
from foresight_ros.cli.action_client import send_goal
from foresight_ros.cli.benchmark_runs import RunSettings, RunSpec, ScenarioPlan, System, Variant, repeated_run
from foresight_ros.cli.demo import start_system
from foresight_ros.conversions import object_row_from_msg
from foresight_ros.launcher import NodeSet
from foresight_ros.results import ObjectRow
from system import Client, wait_for_backends

pytestmark = pytest.mark.system

PLAN = ScenarioPlan("breakfast", "breakfast", ("cup",), {"cup": "table"})
PAIR = RunSpec(0, 4242, 77)
OTHER = RunSpec(1, 4243, 78)
PROJECTION_RUNS = 2
WALL_CLOCK = ("projection_time", "inference_time")


def _rows(objects: Iterable[ObjectRow]) -> list[dict[str, Any]]:
    """Object rows without their wall-clock fields; everything else must repeat, the simulated time to
    a µs (its floating-point sums differed in the last digit between a fresh and a reset stand-in)."""
    rows = [o.to_json() for o in objects]
    return [
        {k: round(v, 6) if k == "execution_time" else v for k, v in row.items() if k not in WALL_CLOCK} for row in rows
    ]


def _fresh(log_dir: Path, client: Client, mode: str) -> list[dict[str, Any]]:
    """Rows of one goal on nodes started with the pair's layout and seed, no reset."""
    nodes = NodeSet(log_dir)
    runs = PROJECTION_RUNS if mode == WITH else 0
    with nodes.running():
        start_system(nodes, PLAN.node_arg, 1, PAIR.seed, runs, reality="mismatch", layout_seed=PAIR.layout_seed)
        wait_for_backends(client.node)
        result = send_goal(
            client.node,
            SetTable,
            "/executive/set_table",
            SetTable.Goal(object_types=list(PLAN.order), projection_runs=runs),
            timeout=120.0,
            server_timeout=60.0,
        )
    return _rows(object_row_from_msg(r) for r in result.objects)


def _after_resets(system: System, mode: str, spec: RunSpec) -> ScenarioRun:
    run = repeated_run(system, mode, spec, retries=0, say=None)
    assert not run.error, run.error
    return run


def test_a_run_after_resets_repeats_the_fresh_nodes_rows(tmp_path: Path) -> None:
    client = Client("reset_test_client")
    try:
        fresh = {mode: _fresh(tmp_path / f"fresh-{mode}", client, mode) for mode in (WITHOUT, WITH)}
        settings = RunSettings(PLAN, 1, PROJECTION_RUNS, 120.0, False, Variant("t", "t", "mismatch", "sampled", None))
        system = System(settings, tmp_path / "reset")
        try:
            system.start()
            # another layout and seed first, so the reset has a moved robot and a placed cup to undo
            other = _after_resets(system, WITH, OTHER)
            again = {mode: _after_resets(system, mode, PAIR) for mode in (WITHOUT, WITH)}
            repeat = _after_resets(system, WITH, PAIR)
        finally:
            system.stop()
    finally:
        client.close()
    assert system.restarts == []
    # each goal found the robot state of its own run at once (the executive is reset before the stand-in)
    log = (tmp_path / "reset" / "nodes-1" / "executive.log").read_text()
    assert "no robot state" not in log and "no /pr2/joint_states" not in log, log
    for mode in (WITHOUT, WITH):
        assert _rows(again[mode].objects) == fresh[mode], mode
    assert _rows(repeat.objects) == fresh[WITH]
    assert fresh[WITH][0]["projection_runs"] == PROJECTION_RUNS
    # the comparison can tell runs apart: the other pair's run is not the same
    assert _rows(other.objects) != fresh[WITH]
