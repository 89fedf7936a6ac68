"""``demo``'s command line: what it refuses up front and when it prints the results (no nodes started)."""

from __future__ import annotations

import builtins
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.action import SetTable
from foresight_interfaces.msg import ObjectResult
from foresight_ros.cli import demo
from foresight_ros.system_nodes import NodeLaunch


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--view", "0"], "port must be 1..65535, not 0"),
        (["--view", "70000"], "port must be 1..65535"),
        (["--workers", "0"], "workers must be at least 1"),
        (["--real-time-factor", "0.01"], "real_time_factor must be 0 or 0.125..100"),
        (["--timeout", "0"], "--timeout must be a positive number of seconds, not 0.0"),
        (["--timeout", "inf"], "--timeout must be a positive number of seconds, not inf"),
    ],
)
def test_the_demo_refuses_what_it_cannot_run(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_:
        demo.main([*argv, "--run-dir", str(tmp_path)])
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir()), "nothing started"


def test_the_default_timeout_grows_with_the_robot_s_pace() -> None:
    assert demo.demo_timeout(None, None) == demo.demo_timeout(None, 0.0) == 900.0
    assert demo.demo_timeout(None, 1.0) == 900.0 + demo.TABLE_ROBOT_TIME
    assert demo.demo_timeout(None, 0.125) == 900.0 + 8 * demo.TABLE_ROBOT_TIME  # 8x slower than the robot
    assert demo.demo_timeout(60.0, 0.125) == 60.0  # a given timeout is the user's


class _Nodes:
    """A NodeSet stand-in: records the nodes, starts none."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.started: list[NodeLaunch] = []

    def launch(self, node: NodeLaunch) -> None:
        self.started.append(node)

    def dead(self) -> list[Any]:
        return []

    @contextmanager
    def running(self) -> Iterator[_Nodes]:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        yield self


def test_with_the_view_the_results_come_before_the_wait_for_enter(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The nodes stay up after the results: the table is printed while the view still runs."""
    started: list[_Nodes] = []

    def nodes(log_dir: Path) -> _Nodes:
        started.append(_Nodes(log_dir))
        return started[-1]

    @contextmanager
    def spinning_node(_name: str, _args: object = None) -> Iterator[None]:
        yield None

    milk = ObjectResult(object_type="milk", success=True, arm="left", grasp="top")
    result = SetTable.Result(success=True, message="table set", objects=[milk], execution_time=76.9, recording="t.mcap")
    monkeypatch.setattr(demo, "NodeSet", nodes)
    monkeypatch.setattr(demo, "spinning_node", spinning_node)
    monkeypatch.setattr(demo, "send_goal", lambda *_a, **_k: result)
    monkeypatch.setattr(demo, "wait_until_listening", lambda host, port, _timeout: (host, port) == ("127.0.0.1", 9001))
    monkeypatch.setattr(demo.sys.stdin, "isatty", lambda: True)
    before_enter: list[str] = []
    monkeypatch.setattr(builtins, "input", lambda prompt="": before_enter.append(capsys.readouterr().out + prompt))

    assert demo.main(["--view", "9001", "--workers", "1", "--run-dir", str(tmp_path)]) == 0
    (out,) = before_enter
    assert "| milk | yes | 0 | left | top |" in out and "| **total** | 1 of 1 |" in out
    assert out.index("| milk |") < out.index("stays up until you press Enter")
    assert "live view on ws://127.0.0.1:9001" in out
    assert (tmp_path / "results.json").exists()
    assert [n.name for n in started[0].started][-1] == "viewer"


def test_the_results_table_says_which_failures_were_recovered() -> None:
    from foresight_ros.results import ObjectRow

    rows = [
        ObjectRow("milk", True, 4, projection_successes=3, projection_runs=4, projection_time=0.5, execution_time=70),
        ObjectRow("cup", False, 2, failure_type="object-unfetchable", inference_time=0.00002),
        ObjectRow("bowl", True, 0),
    ]
    table = demo.results_table(rows, 100.0)
    header, _, milk, cup, bowl, total = table.splitlines()
    assert "infer" not in header and "infer" not in demo.TABLE_LEGEND  # microseconds: no column for it
    assert milk.startswith("| milk | yes | 4 recovered |") and milk.endswith("| 3 of 4 | 0.50 | 70.0 |")
    assert cup.startswith("| cup | NO: object-unfetchable | 2 |")  # not recovered: the object was not delivered
    assert bowl.startswith("| bowl | yes | 0 |")
    assert total.startswith("| **total** | 2 of 3 | 6 (4 recovered) |") and total.endswith("| 0.50 | 100.0 |")
    assert all(line.count("|") == header.count("|") for line in table.splitlines())
    assert "recovered" in demo.TABLE_LEGEND and "robot time" in demo.TABLE_LEGEND
