"""The live view as an independent client sees it: the official ``@foxglove/ws-protocol`` (npm).

``tests/foxglove_js/view_client.mjs`` connects to the viewer of a running system with Foxglove's
own client library, decodes every channel from the schema the server sends (``@foxglove/rosmsg``,
``@foxglove/rosmsg2-serialization``) and keeps what a viewer would show (live markers after
each DELETEALL, the newest transform per frame). Nothing of the project's code decodes here. At
each goal's end it must find a transform for every URDF link, connected to ``map``, and the
ghosts of the goal's last projection only: none of an earlier projection or goal, also on the
worker the second goal does not use. The server advertises ``time``, driven by ``/clock``.

The client's packages are pinned in ``tests/foxglove_js/package-lock.json`` and installed with
``npm ci`` on first use (node_modules is git-ignored); the test is skipped only where node or
npm is missing.
"""

from __future__ import annotations

import json
import queue
import re
import shutil
import subprocess
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from system import running_system, wait_until

pytestmark = pytest.mark.system

CLIENT_DIR = Path(__file__).resolve().parent / "foxglove_js"
WORKERS = ("w0", "w1")
GHOST_TOPIC = re.compile(r"/projection/([^/]+)/scene")
_TREE_LINE = "tree "


def _node() -> str:
    """node, with the client's packages installed (``npm ci`` when they are missing or stale)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the independent client (@foxglove/ws-protocol from npm)")
    installed = CLIENT_DIR / "node_modules" / ".package-lock.json"
    lock = CLIENT_DIR / "package-lock.json"
    if not installed.exists() or installed.stat().st_mtime < lock.stat().st_mtime:
        done = subprocess.run(
            [npm, "ci", "--no-audit", "--no-fund"],
            check=False,
            cwd=CLIENT_DIR,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, f"npm ci failed in {CLIENT_DIR}:\n{done.stderr}"
    return node


class JsViewClient:
    """The node process of ``view_client.mjs``: its JSON lines in a queue, reports on request."""

    def __init__(self, node: str, url: str) -> None:
        self._process = subprocess.Popen(
            [node, str(CLIENT_DIR / "view_client.mjs"), url],
            cwd=CLIENT_DIR,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self._lines: queue.Queue[dict[str, Any]] = queue.Queue()
        self.advertised: set[str] = set()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self._process.stdout is not None
        for line in self._process.stdout:
            self._lines.put(json.loads(line))

    def _next(self, deadline: float) -> dict[str, Any] | None:
        try:
            event = self._lines.get(timeout=max(0.01, deadline - time.monotonic()))
        except queue.Empty:
            return None
        if event["event"] == "advertised":
            self.advertised.update(event["topics"])
        return event

    def wait_for_topics(self, topics: set[str], timeout: float = 60.0) -> None:
        """Until every one of ``topics`` has been advertised (and so subscribed)."""
        deadline = time.monotonic() + timeout
        while not topics <= self.advertised and time.monotonic() < deadline:
            self._next(deadline)
        assert topics <= self.advertised, f"not advertised: {sorted(topics - self.advertised)}; {self.stderr()}"

    def report(self, timeout: float = 30.0) -> dict[str, Any]:
        """What the client shows now."""
        assert self._process.stdin is not None and self._process.poll() is None, self.stderr()
        self._process.stdin.write("report\n")
        self._process.stdin.flush()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            event = self._next(deadline)
            if event is not None and event["event"] == "report":
                assert event["errors"] == [], event["errors"]
                return event
        raise AssertionError(f"no report within {timeout} s; stderr: {self.stderr()}")

    def stderr(self) -> str:
        """The client's error output once it ended (while it runs: that it runs)."""
        if self._process.poll() is None or self._process.stderr is None:
            return "the client is running"
        return f"the client exited {self._process.returncode}: {self._process.stderr.read()}"

    def close(self) -> None:
        """Quit, or be killed after 10 s."""
        try:
            if self._process.poll() is None and self._process.stdin is not None:
                self._process.stdin.write("quit\n")
                self._process.stdin.close()
            self._process.wait(timeout=10.0)
        except (OSError, subprocess.TimeoutExpired):
            self._process.kill()
            self._process.wait(timeout=10.0)


def _viewer_port(log_dir: Path, timeout: float = 60.0) -> int:
    """The port the viewer (started with port 0) says it serves on."""
    found: list[int] = []

    def logged() -> bool:
        for log in log_dir.glob("*viewer*.log"):
            match = re.search(r"serving on ws://127\.0\.0\.1:(\d+)", log.read_text())
            if match:
                found.append(int(match[1]))
                return True
        return False

    assert wait_until(logged, timeout, 0.2), f"the viewer did not say where it serves; logs in {log_dir}"
    return found[0]


def _live_ghost_trees(report: dict[str, Any]) -> dict[str, set[str]]:
    """Per worker, the tree ids its live ghost labels name (every ghost marker must belong to one of them)."""
    shown: dict[str, set[str]] = {w: set() for w in WORKERS}
    for topic, markers in report["markers"].items():
        match = GHOST_TOPIC.fullmatch(topic)
        if match is None:
            continue
        labels = {m["ns"].partition("/")[0]: m["text"] for m in markers if m["ns"].endswith("/label")}
        trees = {
            run: next(line.removeprefix(_TREE_LINE) for line in text.splitlines() if line.startswith(_TREE_LINE))
            for run, text in labels.items()
        }
        orphans = {m["ns"] for m in markers if m["ns"].partition("/")[0] not in trees}
        assert not orphans, f"{topic}: live ghost markers of no labelled run: {sorted(orphans)[:5]}"
        shown[match[1]] = set(trees.values())
    return shown


def _expected(result: Any) -> dict[str, set[str]]:
    """Per worker, the runs it made for the goal (its one projection here)."""
    return {w: {r.tree_id for r in result.projection if r.worker == w} for w in WORKERS}


def _unplaced_links(report: dict[str, Any], urdf: str) -> list[str]:
    """The URDF links with no chain of transforms (``/tf`` and ``/tf_static``) up to ``map``."""
    parents = {child: t["parent"] for tree in report["transforms"].values() for child, t in tree.items()}
    unplaced = []
    for link in (e.attrib["name"] for e in ET.fromstring(urdf).iter("link")):
        frame, seen = link, set()
        while frame != "map" and frame in parents and frame not in seen:
            seen.add(frame)
            frame = parents[frame]
        if frame != "map":
            unplaced.append(link)
    return unplaced


@pytest.fixture()
def system(tmp_path: Path) -> Iterator[tuple[Any, JsViewClient]]:
    node = _node()
    with running_system(tmp_path, workers=len(WORKERS), projection_runs=4, seed=0, viewer_port=0) as (_, client):
        viewer = JsViewClient(node, f"ws://127.0.0.1:{_viewer_port(tmp_path)}")
        try:
            yield client, viewer
        finally:
            viewer.close()


def _at_goal_end(viewer: JsViewClient, result: Any) -> dict[str, Any]:
    """The client's view once the goal's ghosts are out (they follow its last run by 0.5-1 s)."""
    expected = _expected(result)
    reports: list[dict[str, Any]] = []

    def shown() -> bool:
        reports.append(viewer.report())
        return _live_ghost_trees(reports[-1]) == expected

    ok = wait_until(shown, 30.0, 0.5)
    assert ok, f"live ghosts {_live_ghost_trees(reports[-1])}, the last projection's runs {expected}"
    return reports[-1]


def test_an_independent_client_sees_the_urdf_placed_and_only_the_last_projections_ghosts(system) -> None:
    client, viewer = system
    viewer.wait_for_topics({"/tf", "/tf_static", "/clock", "/pr2/robot_description", "/reality/scene"})
    first = client.transport(object_type="cup", target_location="table")
    assert first.success and len(first.projection) == 4, first.message
    assert all(_expected(first).values()), "both workers projected for the first goal"
    report = _at_goal_end(viewer, first)
    urdf = report["strings"]["/pr2/robot_description"]
    assert "<robot" in urdf
    assert _unplaced_links(report, urdf) == []
    assert "time" in report["capabilities"]
    assert report["clock"] is not None and int(report["serverTime"]) == int(report["clock"]) > 0
    robot_time = int(report["clock"])

    # One run only: one worker makes it, the other has nothing of this goal; neither keeps the first's.
    second = client.transport(object_type="bowl", target_location="table", projection_runs=1)
    assert len(second.projection) == 1, second.message
    report = _at_goal_end(viewer, second)
    assert sorted(len(trees) for trees in _live_ghost_trees(report).values()) == [0, 1]
    assert _unplaced_links(report, report["strings"]["/pr2/robot_description"]) == []
    assert int(report["serverTime"]) == int(report["clock"]) > robot_time, "the server's time is the robot's"
