"""The tools that start a system take its namespace as ``ros2`` tools do: ``--ros-args -r __ns:=/robot1``."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from foresight_ros.cli import demo
from foresight_ros.cli.benchmark_options import parse_options

ROOT = Path(os.environ.get("FORESIGHT_ROOT", Path(__file__).resolve().parents[3]))


def test_the_benchmark_starts_its_systems_in_the_namespace_of_its_ros_args() -> None:
    assert parse_options(["--runs", "1", "--ros-args", "-r", "__ns:=/robot1"], ROOT).namespace == "/robot1"
    assert parse_options(["--runs", "1"], ROOT).namespace == ""


@pytest.mark.parametrize("main", [demo.main, lambda a: parse_options(a, ROOT)])
def test_a_bad_namespace_is_refused_before_any_node_starts(
    main: object, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(demo, "NodeSet", None)  # the demo would fail otherwise: it must not get that far
    with pytest.raises(SystemExit) as exit_:
        main(["--ros-args", "-r", "__ns:=/1robot"])  # type: ignore[operator]
    assert exit_.value.code == 2
    assert "bad --ros-args: Failed to parse ROS arguments" in capsys.readouterr().err  # rcl's check


def test_the_demo_starts_its_system_and_client_in_the_namespace(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: dict[str, object] = {}

    def start_system(*_args: object, namespace: str = "", **_kwargs: object) -> None:
        seen["namespace"] = namespace
        raise KeyboardInterrupt  # enough: the demo stops here

    monkeypatch.setattr(demo, "start_system", start_system)
    monkeypatch.setattr(demo, "NodeSet", _Nodes)
    with pytest.raises(KeyboardInterrupt):
        demo.main(["--workers", "1", "--run-dir", "/nonexistent/run", "--ros-args", "-r", "__ns:=/robot2"])
    assert seen == {"namespace": "/robot2"}


class _Nodes:
    """A NodeSet that starts nothing."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir

    def running(self) -> _Nodes:
        return self

    def __enter__(self) -> _Nodes:
        return self

    def __exit__(self, *_exc: object) -> None:
        return None
