"""The first request after a backend restart is answered.

After a SIGKILL the killed participant's endpoints stay in every client's graph until its Fast DDS
lease expires, so ``service_is_ready()`` holds while the only server seen is dead. A request sent
then was lost for good (6 of 8 first requests after a restart, measured before the fix); the
clients now probe a server until it answers before sending a request that must not go twice
(``foresight_ros.process_module_client.call_service``).
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import pytest
from foresight_ros.channels import REAL
from foresight_ros.launcher import NodeProcess, NodeSet
from foresight_ros.process_module_client import RosProcessModules
from foresight_ros.system_nodes import SystemOptions, ros_args, system_nodes
from rclpy.callback_groups import ReentrantCallbackGroup
from spun import SpunContext

pytestmark = pytest.mark.system

RESTARTS = 5
TIMEOUT = 15.0
"""s each request may take: generous for a loaded machine; a lost request never comes at all."""


def _ready(node: NodeProcess, timeout: float = 60.0) -> None:
    """Block until the node logged that it serves (its services exist from then on)."""
    end = time.monotonic() + timeout
    while "pr2_motion ready" not in node.log_path.read_text():
        assert node.alive, f"{node.name} died: {node.log_path.read_text()[-2000:]}"
        assert time.monotonic() < end, f"{node.name} did not come up"
        time.sleep(0.02)


def _in_thread(call: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["result"] = call()
        except Exception as error:  # the test reads it
            out["error"] = error

    out["thread"] = threading.Thread(target=run, daemon=True)
    out["thread"].start()
    return out


def test_the_first_motion_and_ground_truth_after_each_restart_are_answered(tmp_path: Path) -> None:
    launches = {n.executable: n for n in system_nodes(SystemOptions(workers=1, projection_runs=0))}
    nodes = NodeSet(tmp_path)
    with nodes.running(), SpunContext("restart_client", threads=4) as client:
        state = nodes.state_file("pr2_motion")
        motion_args = [*ros_args(launches["pr2_motion"]), "-p", f"state_file:={state}", "-p", "reality_scene:=false"]
        motion = nodes.start("pr2_motion", ros_args=motion_args)
        # perception keeps running: its ground-truth client meets each restarted stand-in
        perception = nodes.start(
            "perception_stub", ros_args=[*ros_args(launches["perception_stub"]), "-p", f"request_timeout:={TIMEOUT}"]
        )
        modules = RosProcessModules(client.node, REAL, TIMEOUT, ReentrantCallbackGroup())
        _ready(motion)
        modules.move_torso(0.1)  # both up and answering before the first restart
        modules.detect("")
        for i in range(1, RESTARTS + 1):
            motion.signal(9)  # a crash: its participant leaves no word, only its lease runs out
            assert motion.wait(10.0) is not None
            motion = nodes.start("pr2_motion", name=f"pr2_motion_{i}", ros_args=motion_args)
            _ready(motion)
            # At once, from two participants that knew the killed server: this process's motion
            # client and the perception stub's ground-truth client (at each detection).
            move = _in_thread(lambda h=0.1 + 0.05 * (i % 3): modules.move_torso(h))
            look = _in_thread(lambda: modules.detect(""))
            for what, call in (("move_torso", move), ("detect (its ground truth)", look)):
                call["thread"].join(2 * TIMEOUT + 5.0)
                assert "error" not in call, f"restart {i}: {what}: {call['error']}"
                assert "result" in call, f"restart {i}: {what} still waiting"
        assert perception.alive
        assert modules.runs._known, "no answer named its run"
