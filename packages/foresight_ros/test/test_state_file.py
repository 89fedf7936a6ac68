"""pr2_motion's state file: a file it cannot write is one error line, never the end of the driver."""

from __future__ import annotations

from pathlib import Path

import pytest
from foresight_interfaces.srv import MoveTorso
from spun import SpunContext, node_processes


@pytest.mark.system
def test_a_state_file_that_cannot_be_written_does_not_end_the_driver(tmp_path: Path) -> None:
    # /dev/null is no directory: every write fails (a full or read-only disk does the same).
    with node_processes(tmp_path, ("pr2_motion", ["-p", "state_file:=/dev/null/state.json"])) as nodes:
        (driver,) = nodes.nodes
        with SpunContext("state_file_client") as client:
            for height in (0.1, 0.2):
                answer = client.call(MoveTorso, "/pr2/move_torso", MoveTorso.Request(height=height), timeout=30.0)
                assert answer.outcome.success, answer.outcome.message
        assert driver.alive
    log = driver.log_path.read_text()
    assert log.count("cannot write the state file") == 1, log[-2000:]
