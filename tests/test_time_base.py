"""One time base: with use_sim_time (the demo's setting) the real task tree runs on the robot's /clock.

So a transport's duration in the recorded tree and in ``task_tree show`` is the robot time the
demo's results table reports (the sum of the backends' motion and detection durations), not the
wall-clock time the executive took.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from foresight_ros.cli.task_tree import main as task_tree
from foresight_ros.recording import read_recording
from system import running_system

pytestmark = pytest.mark.system

TOLERANCE = 1e-3
"""Seconds: the stamps are the same simulated clock, only float sums of durations differ."""


def test_task_tree_durations_are_robot_time(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    recording = tmp_path / "task_trees.mcap"
    with running_system(tmp_path / "logs", workers=1, projection_runs=2, recording=recording) as (_nodes, client):
        result = client.set_table(object_types=["milk", "cup"], projection_runs=2, timeout=400.0)
    rows = {row.object_type: row for row in result.objects}
    assert set(rows) == {"milk", "cup"}
    assert all(row.execution_time > 5.0 for row in rows.values()), "a transport takes robot seconds"

    rec = read_recording(recording)
    (tree_id,) = [t for t in rec.trees if t.startswith("real/")]
    roots = rec.trees[tree_id].roots
    assert [root.name for root in roots] == ["transporting", "transporting"]
    for root, object_type in zip(roots, ("milk", "cup"), strict=True):
        assert root.duration == pytest.approx(rows[object_type].execution_time, abs=TOLERANCE), object_type

    assert task_tree(["show", str(recording), "--tree", tree_id, "--depth", "0"]) == 0
    shown = [float(s) for s in re.findall(r"transporting \[\w+\] ([0-9.]+)s", capsys.readouterr().out)]
    expected = [rows["milk"].execution_time, rows["cup"].execution_time]
    assert shown == pytest.approx(expected, abs=0.006)  # printed with 2 decimals
