"""The toolchain end to end: a Foresight message built by rosidl crosses DDS between processes."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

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


def test_pip_environment_interfaces_skip_the_cpp_generators(tmp_path: Path) -> None:
    """scripts/setup's CMake project include: an interface package configured with it generates
    the C type supports and the Python bindings rclpy uses, and none of the C++ ones."""
    root = Path(__file__).resolve().parents[1]
    package = root / "packages" / "tf2_msgs"
    include = root / "scripts" / "cmake" / "python_only_interfaces.cmake"
    venv = Path(sys.prefix)
    env = {**os.environ, "AMENT_PREFIX_PATH": str(venv), "CMAKE_PREFIX_PATH": str(venv)}
    targets = {}
    for name, args in [("plain", []), ("pip", [f"-DCMAKE_PROJECT_INCLUDE={include}"])]:
        build = tmp_path / name
        done = subprocess.run(
            ["cmake", "-S", str(package), "-B", str(build), "-DBUILD_TESTING=OFF", *args],
            capture_output=True,
            text=True,
            timeout=240,
            check=False,
            env=env,
        )
        assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
        targets[name] = {p.name.removesuffix(".dir") for p in (build / "CMakeFiles").glob("tf2_msgs__*.dir")}
    needed = {
        f"tf2_msgs__{t}"
        for t in [
            "rosidl_generator_c",
            "rosidl_typesupport_c",
            "rosidl_typesupport_fastrtps_c",
            "rosidl_typesupport_introspection_c",
            "rosidl_generator_py",
        ]
    }
    cpp = {
        f"tf2_msgs__{t}"
        for t in ["rosidl_typesupport_cpp", "rosidl_typesupport_fastrtps_cpp", "rosidl_typesupport_introspection_cpp"]
    }
    assert needed | cpp <= targets["plain"]  # the include is what drops them
    assert needed <= targets["pip"] and not cpp & targets["pip"]
