"""The task_tree CLI: list, show, projections, failures, export in-process; play → watch over DDS."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from foresight_ros.cli.task_tree import main
from foresight_ros.dds import dds_environment
from foresight_ros.recording import read_recording
from spun import TEST_DOMAIN


def _sibling(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"foresight_ros_cli_{name}", Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_support = _sibling("test_recording")
ROOT = Path(os.environ.get("FORESIGHT_ROOT", Path(__file__).resolve().parents[3]))
BIN = ROOT / "install/foresight_ros/lib/foresight_ros/task_tree"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    events, trees, log = _support._run_scenario()
    path = tmp_path_factory.mktemp("cli") / "task_trees.mcap"
    _support._write(path, events)
    return {"path": path, "trees": trees, "log": log}


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(["task_tree", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_list_and_show(recorded: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "list", str(recorded["path"]))
    assert code == 0 and "complete" in out and "seed=3" in out
    assert all(tree_id in out for tree_id in recorded["trees"])
    code, out, _ = _run(capsys, "show", str(recorded["path"]), "--depth", "1", "--no-parameters")
    assert code == 0 and out.splitlines()[:2] == ["── real/1 ──", "✓ transporting [succeeded] 27.54s"]
    assert "projection/1-1/0" not in out  # real trees only by default
    code, out, _ = _run(
        capsys, "show", str(recorded["path"]), "--tree", "projection/1-1/2", "--path", "transporting/fetching"
    )
    assert (
        code == 0
        and out.splitlines()[1].startswith("✓ fetching [succeeded]")
        and "manipulation-pose-unreachable" in out
    )


def test_projections_of_the_milk(recorded: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    (outcome,) = recorded["log"]
    code, out, _ = _run(capsys, "projections", str(recorded["path"]), "--object", "milk", "--json")
    rows = json.loads(out)
    assert code == 0 and [r["cost"] for r in rows] == [r.cost for r in outcome.records]
    assert [r["run"] for r in rows if r["chosen"]] == [outcome.chosen_run]
    code, out, _ = _run(capsys, "projections", str(recorded["path"]), "--object", "milk")
    chosen = [line for line in out.splitlines() if "chosen" in line and "projection/" in line]
    assert len(chosen) == 1 and f"{outcome.records[outcome.chosen_run].cost:.3f}" in chosen[0]
    assert "fetch-robot-location" in out and "obj-target-location" in out
    code, out, _ = _run(capsys, "projections", str(recorded["path"]), "--object", "cup")
    assert code == 0 and "no projection runs of cup" in out


def test_failures_and_exports(recorded: dict[str, Any], capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = _run(capsys, "failures", str(recorded["path"]), "--path", "transporting/fetching")
    assert code == 0 and "(leaf)" in out and "real/1" not in out  # the real run failed nowhere under fetching
    code, out, _ = _run(capsys, "export", str(recorded["path"]), "--format", "json", "-o", str(tmp_path / "t.json"))
    data = json.loads((tmp_path / "t.json").read_text())
    assert code == 0 and [t["tree_id"] for t in data["trees"]] == list(read_recording(recorded["path"]).tree_ids())
    code, out, _ = _run(capsys, "export", str(recorded["path"]), "--format", "dot", "-o", "-", "--tree", "real/1")
    assert code == 0 and out.startswith("digraph") and out.count("subgraph") == 1


def test_errors_and_exit_codes(recorded: dict[str, Any], capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = _run(capsys, "show", str(recorded["path"]), "--tree", "real/9")
    assert code == 1 and "no tree 'real/9'" in err
    code, _, err = _run(capsys, "list", str(tmp_path / "missing.mcap"))
    assert code == 1 and "no such file" in err
    (tmp_path / "bad.mcap").write_bytes(b"garbage" * 10)
    code, _, err = _run(capsys, "list", str(tmp_path / "bad.mcap"))
    assert code == 1 and "not a readable MCAP" in err
    code, _, _ = _run(capsys, "frobnicate")
    assert code == 2
    code, _, err = _run(capsys, "show", str(recorded["path"]), "--path", "transporting/nowhere")
    assert code == 1 and "no task 'transporting/nowhere'" in err


def test_play_is_seen_by_watch(recorded: dict[str, Any]) -> None:
    if not BIN.exists():
        pytest.skip(f"{BIN} not built")
    env = dds_environment({**os.environ, "ROS_DOMAIN_ID": str(TEST_DOMAIN)})
    watch = subprocess.Popen(
        [str(BIN), "watch", "--duration", "5", "--no-parameters", "--period", "0.1"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        time.sleep(1.0)
        play = subprocess.run(
            [
                str(BIN),
                "play",
                str(recorded["path"]),
                "--rate",
                "1000",
                "--topics",
                "/executive/task_tree",
                "--wait",
                "4",
            ],
            check=False,
            env=env,
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert play.returncode == 0, play.stderr
        assert "played 89 messages on 1 topics" in play.stderr
        out, _ = watch.communicate(timeout=20)
    finally:
        if watch.poll() is None:
            watch.kill()
            watch.wait(timeout=5)
    assert watch.returncode == 0, out
    last = out.split("── real/1 (89 events) ──\n")[-1]
    assert "── real/1 (89 events) ──" in out, out[-2000:]
    assert last.splitlines()[0] == "✓ transporting [succeeded] 27.54s"
    assert "projection/" not in out  # only the real topic was played and watched
