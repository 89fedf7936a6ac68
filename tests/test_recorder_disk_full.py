"""A full recording disk, for real (a 1 MB tmpfs): one clear error, no result names the file, a failed exit.

Needs root (or CAP_SYS_ADMIN) to mount the tmpfs; skipped with the reason otherwise.
"""

from __future__ import annotations

import base64
import os
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from conftest import Processes
from diagnostic_msgs.msg import DiagnosticStatus
from foresight_interfaces.msg import TaskTreeEvent
from foresight_ros.channels import RECORDER_STATUS_QOS, RECORDER_STATUS_TOPIC, TASK_TREE_TOPIC
from foresight_ros.launcher import executable
from foresight_ros.nodes.task_tree_recorder import RECORDING_FAILED_EXIT
from foresight_ros.task_tree_publisher import TASK_TREE_QOS
from system import Client, wait_until

DISK_SIZE = "1m"
FAST_FLUSH = ("-p", "flush_interval:=0.05")


@pytest.fixture()
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 1 MB tmpfs mounted for this test only."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mount = ["mount", "-t", "tmpfs", "-o", f"size={DISK_SIZE}", "tmpfs", str(disk)]
    mounted = subprocess.run(mount, check=False, capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a {DISK_SIZE} tmpfs here: {mounted.stderr.strip() or mounted.returncode}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


class _Watcher:
    """The recorder's latched status as a client sees it."""

    def __init__(self, client: Client) -> None:
        self.latest: DiagnosticStatus | None = None
        self.received = threading.Event()
        client.node.create_subscription(DiagnosticStatus, RECORDER_STATUS_TOPIC, self._on, RECORDER_STATUS_QOS)

    def _on(self, status: DiagnosticStatus) -> None:
        self.latest = status
        self.received.set()

    def level(self) -> bytes | None:
        return None if self.latest is None else self.latest.level


@pytest.mark.system
def test_a_full_disk_is_one_error_then_no_recording_named_and_a_failed_exit(
    small_disk: Path, processes: Processes, tmp_path: Path
) -> None:
    try:
        recorder_exe, executive_exe = executable("task_tree_recorder"), executable("executive")
    except FileNotFoundError as e:
        pytest.skip(str(e))
    path = small_disk / "task_trees"  # a bag directory, as the demo records
    recorder = processes.start(
        "recorder",
        [str(recorder_exe), "--ros-args", "-p", f"output:={path}", "-p", "record_context:=false", *FAST_FLUSH],
    )
    processes.start(
        "executive",
        [str(executive_exe), "--ros-args", "-p", f"recording:={path}", "-p", "projection_runs:=0"],
    )
    client = Client("disk_full_client")
    try:
        watcher = _Watcher(client)
        assert watcher.received.wait(30.0), "no recorder status"
        assert watcher.level() == DiagnosticStatus.OK and path.exists()
        # An invalid entry: the goal ends at once, no backend needed; its result names the recording.
        before = client.set_table(timeout=60.0, object_types=["teapot"])
        assert "teapot" in before.message and before.recording == str(path), (before.message, before.recording)

        flood = client.node.create_publisher(TaskTreeEvent, TASK_TREE_TOPIC, TASK_TREE_QOS)
        noise = base64.b64encode(os.urandom(48_000)).decode()  # incompressible: the chunks stay large
        for sequence in range(400):  # 25 MB, far more than the disk holds
            flood.publish(TaskTreeEvent(tree_id="flood", sequence=sequence, path="flood", parameters_json=noise))
            if watcher.level() == DiagnosticStatus.ERROR:
                break
            time.sleep(0.01)
        assert wait_until(lambda: watcher.level() == DiagnosticStatus.ERROR, 20.0), "the recorder still claims OK"
        assert watcher.latest is not None and "No space left on device" in watcher.latest.message
        assert recorder.poll() is None, "the recorder must stay up"

        after = client.set_table(timeout=60.0, object_types=["teapot"])
        assert after.recording == "", f"a result names {after.recording} although its goal is not in it"
    finally:
        client.close()
    code = processes.stop(recorder)
    log = (tmp_path / "recorder.log").read_text(errors="replace")
    errors = [line for line in log.splitlines() if "[ERROR]" in line]
    assert code == RECORDING_FAILED_EXIT, (code, log[-2000:])
    assert len(errors) == 1 and "No space left on device" in errors[0], errors
    assert "Traceback" not in log, log[-2000:]
    # metadata.yaml is replaced whole or not at all: the last one written before the disk filled up.
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == ["task_trees_0.mcap"] and info["message_count"] >= 1
