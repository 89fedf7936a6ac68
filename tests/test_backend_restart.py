"""After the real motion backend restarts (its clock starts at 0 again), the executive carries on (issue 16)."""

from __future__ import annotations

from pathlib import Path

import pytest
from system import running_system

pytestmark = pytest.mark.system

STALE_STATE = "no /pr2/joint_states after the last motion"


def test_a_restarted_motion_backend_needs_no_stale_state_waits(tmp_path: Path) -> None:
    with running_system(tmp_path, workers=1, projection_runs=2) as (nodes, client):
        assert client.transport(object_type="cup", target_location="table").success
        old = next(n for n in nodes.nodes if n.name == "pr2_motion")
        old.signal(2)
        assert old.wait(10.0) is not None
        nodes.start("pr2_motion", name="pr2_motion_restarted", ros_args=["-p", "scenario:=breakfast"])
        result = client.transport(object_type="milk", target_location="table")
        assert result.success, result.message
        executive_log = (tmp_path / "executive.log").read_text()
        assert STALE_STATE not in executive_log, "the executive waited for a joint state newer than the old clock"
