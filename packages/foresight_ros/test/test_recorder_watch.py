"""RecorderWatch: which recording a result may name — the bag directory the recorder reports, or its MCAP file."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from foresight_ros.recorder_watch import RecorderWatch


class _Subscription:
    def __init__(self) -> None:
        self.publishers = 1

    def get_publisher_count(self) -> int:
        return self.publishers


class _Node:
    """What RecorderWatch needs of a node: a subscription whose callback the test calls."""

    def __init__(self) -> None:
        self.subscription = _Subscription()
        self.callback: Any = None

    def create_subscription(self, _type: Any, _topic: str, callback: Any, _qos: Any, **_kw: Any) -> _Subscription:
        self.callback = callback
        return self.subscription


def _status(level: bytes, bag: Path) -> DiagnosticStatus:
    values = [KeyValue(key="path", value=str(bag)), KeyValue(key="file", value=str(bag / f"{bag.name}_0.mcap"))]
    return DiagnosticStatus(level=level, name="task_tree_recorder", message="recording", values=values)


def test_a_result_names_the_bag_or_its_file_only_while_the_recorder_writes_it(tmp_path: Path) -> None:
    node = _Node()
    watch = RecorderWatch(node, group=None)  # type: ignore[arg-type]
    bag = tmp_path / "task_trees"
    assert watch.session(str(bag)) is None  # never heard
    node.callback(_status(DiagnosticStatus.OK, bag))
    assert watch.session(str(bag)) is not None
    assert watch.session(str(bag / "task_trees_0.mcap")) is not None  # the file in the bag names it too
    assert watch.session(str(tmp_path / "other")) is None
    node.subscription.publishers = 0  # the recorder is gone; its latched status outlives it
    assert watch.session(str(bag)) is None
    node.subscription.publishers = 1
    node.callback(_status(DiagnosticStatus.ERROR, bag))  # writing failed
    assert watch.session(str(bag)) is None
