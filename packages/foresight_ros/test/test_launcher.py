"""NodeSet's processes do not outlive a launcher that was killed (SIGKILL gives it no chance to stop them)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from system import wait_until

# A launcher that starts one long process in its own session, as NodeSet starts nodes, and waits.
_LAUNCHER = """
import sys, time
from pathlib import Path
from foresight_ros.launcher import NodeProcess
child = NodeProcess("sleeper", ["sleep", "120"], Path(sys.argv[1]))
print(child.popen.pid, flush=True)
time.sleep(120)
"""


def _command(pid: int) -> str:
    """``pid``'s command line ('' when it is gone)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
    except (FileNotFoundError, ProcessLookupError):
        return ""


def _running(pid: int) -> bool:
    """Whether ``pid`` exists and is not a zombie (an exited child nobody has reaped yet)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


@pytest.mark.skipif(shutil.which("setpriv") is None, reason="no setpriv (util-linux) on this machine")
def test_node_dies_with_a_killed_launcher(tmp_path: Path) -> None:
    launcher = subprocess.Popen([sys.executable, "-c", _LAUNCHER, str(tmp_path)], stdout=subprocess.PIPE, text=True)
    child = 0
    try:
        assert launcher.stdout is not None
        child = int(launcher.stdout.readline())
        assert wait_until(lambda: _command(child) == "sleep 120", 10.0), "the node never started"
        launcher.kill()
        launcher.wait(10)
        assert wait_until(lambda: not _running(child), 5.0), "the node outlived its killed launcher"
    finally:
        launcher.kill()
        launcher.wait(10)
        if child and _running(child) and _command(child) == "sleep 120":
            os.kill(child, signal.SIGKILL)


def test_nodes_of_two_namespaces_get_their_own_names_and_state_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """One set can hold /robot1's and /robot2's systems: process, log and state file names carry the namespace."""
    from foresight_ros.launcher import NodeSet
    from foresight_ros.system_nodes import NodeLaunch

    nodes = NodeSet(tmp_path)
    started: list[tuple[str, str | None, list[str]]] = []
    monkeypatch.setattr(nodes, "start", lambda exe, name=None, ros_args=(): started.append((exe, name, list(ros_args))))
    for namespace in ("/robot1", "/a/b", ""):
        nodes.launch(NodeLaunch("pr2_motion", "pr2_motion", {"seed": 0}, namespace=namespace))
    assert [name for _, name, _ in started] == ["robot1.pr2_motion", "a.b.pr2_motion", "pr2_motion"]
    files = [next(a for a in args if a.startswith("state_file:=")) for _, _, args in started]
    assert files == [
        f"state_file:={tmp_path.resolve() / name}"
        for name in ("robot1.pr2_motion_state.json", "a.b.pr2_motion_state.json", "pr2_motion_state.json")
    ]
    assert nodes.state_file("pr2_motion", "/robot1") == tmp_path.resolve() / "robot1.pr2_motion_state.json"
    assert started[0][2][:2] == ["-r", "__ns:=/robot1"]
