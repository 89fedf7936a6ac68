"""The toolchain end to end: a Foresight message built by rosidl crosses DDS between processes."""

from __future__ import annotations

import math
import time

import rclpy
from foresight_interfaces.msg import TaskTreeEvent
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

PUBLISHER = """
import math, sys, time
import rclpy
from foresight_interfaces.msg import TaskTreeEvent
rclpy.init()
node = rclpy.create_node("toolchain_publisher")
pub = node.create_publisher(TaskTreeEvent, "/toolchain/task_tree", 10)
deadline = time.monotonic() + 30.0
seq = 0
try:
    while rclpy.ok() and time.monotonic() < deadline:
        msg = TaskTreeEvent(tree_id="real/check", sequence=seq, path="transporting/fetching",
                            parent_path="transporting", name="fetching",
                            status=TaskTreeEvent.STATUS_FAILED, failure_type="object-unfetchable",
                            parameters_json='{"arm": "left"}', created_at=1.5, started_at=2.0,
                            ended_at=math.nan)
        pub.publish(msg)
        seq += 1
        time.sleep(0.05)
except KeyboardInterrupt:
    pass
node.destroy_node()
rclpy.try_shutdown()
"""


def test_task_tree_event_crosses_processes(processes) -> None:
    publisher = processes.python("publisher", "-c", PUBLISHER)
    rclpy.init()
    try:
        node = rclpy.create_node("toolchain_subscriber")
        received: list[TaskTreeEvent] = []
        node.create_subscription(
            TaskTreeEvent,
            "/toolchain/task_tree",
            received.append,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE),
        )
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + 20.0
        while len(received) < 3 and time.monotonic() < deadline and publisher.poll() is None:
            executor.spin_once(timeout_sec=0.1)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    assert len(received) >= 3, "no TaskTreeEvent arrived from the publisher process"
    msg = received[-1]
    assert msg.path == "transporting/fetching"
    assert msg.status == TaskTreeEvent.STATUS_FAILED
    assert msg.failure_type == "object-unfetchable"
    assert msg.parameters_json == '{"arm": "left"}'
    assert (msg.created_at, msg.started_at) == (1.5, 2.0) and math.isnan(msg.ended_at)
    assert [m.sequence for m in received] == sorted(m.sequence for m in received)
    assert processes.stop(publisher) == 0
