"""The pip environment's ``ros2`` against a running executive: parameters got and set, a topic
echoed once, ``/executive/reset`` called, and one-line errors for what is not there."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from spun import ParameterClient, node_processes

pytestmark = pytest.mark.system  # starts an executive process

ROOT = Path(__file__).resolve().parents[1]
WRAPPER = ROOT / ".venv" / "bin" / "ros2"


def ros2(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run ``ros2 *args`` (this interpreter's foresight_ros.cli.ros2) on the test's domain, bounded."""
    return subprocess.run(
        [sys.executable, "-m", "foresight_ros.cli.ros2", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
        env=os.environ.copy(),
    )


@pytest.fixture(scope="module")
def executive(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ParameterClient]:
    """An executive alone (no backends, no workers) and a parameter client that sees it."""
    with node_processes(tmp_path_factory.mktemp("ros2_cli"), ("executive", ["-p", "projection_runs:=4"])):
        client = ParameterClient("ros2_cli_test")
        try:
            assert client.get("executive", "projection_runs") == 4  # up and serving
            yield client
        finally:
            client.close()


def test_param_get_and_set(executive: ParameterClient) -> None:
    got = ros2("param", "get", "/executive", "projection_runs")
    assert (got.returncode, got.stdout, got.stderr) == (0, "Integer value is: 4\n", "")

    done = ros2("param", "set", "executive", "projection_runs", "2")
    assert (done.returncode, done.stdout.strip()) == (0, "Set parameter successful"), done.stderr
    assert executive.get("executive", "projection_runs") == 2
    assert ros2("param", "get", "executive", "projection_runs", "--hide-type").stdout == "2\n"

    done = ros2("param", "set", "executive", "request_timeout", "0.5")  # YAML: a double
    assert done.returncode == 0 and executive.get("executive", "request_timeout") == 0.5

    refused = ros2("param", "set", "executive", "projection_runs", "65")  # out of the descriptor's range
    assert refused.returncode == 1 and refused.stdout == ""
    assert refused.stderr.startswith("ros2 param set: Setting parameter failed: ") and refused.stderr.count("\n") == 1
    assert executive.get("executive", "projection_runs") == 2

    listed = ros2("param", "list", "executive")
    assert listed.returncode == 0
    names = [line.strip() for line in listed.stdout.splitlines()]
    assert {"projection_runs", "cost_function", "request_timeout", "use_sim_time"} <= set(names)
    assert names == sorted(names) and all(line.startswith("  ") for line in listed.stdout.splitlines())


def test_errors_are_one_line(executive: ParameterClient) -> None:
    missing = ros2("param", "get", "executive", "no_such_parameter")
    assert missing.returncode == 1 and missing.stdout == ""
    assert missing.stderr == "ros2 param get: Parameter not set: /executive has no parameter 'no_such_parameter'\n"
    nobody = ros2("param", "get", "/nobody_here", "seed", "--timeout", "1")
    assert (nobody.returncode, nobody.stderr) == (1, "ros2 param get: Node not found: /nobody_here\n")
    bad_type = ros2("service", "call", "/executive/reset", "foresight_interfaces/srv/Nope", "{}")
    assert bad_type.returncode == 1 and "The passed service type is invalid" in bad_type.stderr
    wrong_type = ros2("service", "call", "/executive/reset", "std_srvs/srv/Trigger")
    assert wrong_type.returncode == 1 and "served with type foresight_interfaces/srv/Reset" in wrong_type.stderr
    bad_value = ros2("service", "call", "/executive/reset", "foresight_interfaces/srv/Reset", "{seed: many}")
    assert bad_value.returncode == 1 and bad_value.stderr.startswith(
        "ros2 service call: Failed to populate field 'seed'"
    )
    usage = ros2("param", "get", "executive")
    assert usage.returncode == 2 and "usage: ros2 param get" in usage.stderr


def test_topic_echo_once_and_lists(executive: ParameterClient) -> None:
    # The belief scene is latched: --once gets it from a subscriber that joins late.
    echoed = ros2("topic", "echo", "/executive/belief_scene", "--once", "--timeout", "30", "--no-arr")
    assert echoed.returncode == 0, echoed.stderr
    assert echoed.stdout.endswith("---\n") and echoed.stdout.count("---\n") == 1
    scene = yaml.safe_load(echoed.stdout.split("---\n")[0])
    assert scene["markers"] and all(m["header"]["frame_id"] == "map" for m in scene["markers"])

    field = ros2("topic", "echo", "/executive/belief_scene", "--once", "--timeout", "30", "--field", "markers")
    assert field.returncode == 0 and isinstance(yaml.safe_load(field.stdout.split("---\n")[0]), list)

    typed = ros2(
        "topic", "echo", "/executive/belief_scene", "visualization_msgs/msg/MarkerArray", "--once", "--timeout", "30",
        "--qos-durability", "transient_local", "--qos-reliability", "reliable", "--field", "markers",
    )  # fmt: skip
    assert typed.returncode == 0, typed.stderr
    markers = yaml.safe_load(field.stdout.split("---\n")[0])
    assert [m["ns"] for m in yaml.safe_load(typed.stdout.split("---\n")[0])] == [m["ns"] for m in markers]
    volatile = ros2(
        "topic", "echo", "/executive/belief_scene", "--once", "--timeout", "3", "--qos-durability", "volatile"
    )
    assert volatile.returncode == 1  # a latched message reaches only a transient-local subscriber that joins late

    # The type given: the wait is for a message only (a fresh process may discover the publisher
    # after 2 s on a loaded machine, and the type lookup would fail first).
    nothing = ros2(
        "topic", "echo", "/executive/task_tree_snapshot", "foresight_interfaces/msg/TaskTreeSnapshot",
        "--once", "--timeout", "2", "--qos-durability", "transient_local",
    )  # fmt: skip
    assert nothing.returncode == 1 and "No message on /executive/task_tree_snapshot" in nothing.stderr

    topics = ros2("topic", "list", "-t", "--spin-time", "3")
    assert "/executive/belief_scene [visualization_msgs/msg/MarkerArray]" in topics.stdout.splitlines()
    assert "/executive" in ros2("node", "list", "--spin-time", "3").stdout.splitlines()
    listed = ros2("service", "list", "--spin-time", "3")
    services = listed.stdout.splitlines()
    assert "/executive/reset" in services, (listed.returncode, listed.stdout, listed.stderr)
    assert not any("/_action/" in s for s in services)


def test_service_call_resets_the_executive(executive: ParameterClient) -> None:
    called = ros2("service", "call", "/executive/reset", "foresight_interfaces/srv/Reset", "{seed: 7}")
    assert called.returncode == 0, called.stderr
    lines = called.stdout.splitlines()
    request = "foresight_interfaces.srv.Reset_Request(scenario='', layout_seed=-1, seed=7, reality='')"
    assert lines[0] == f"requester: making request: {request}"
    response = lines[lines.index("response:") + 1]
    assert (
        response.startswith("foresight_interfaces.srv.Reset_Response(success=True, message=") and "seed 7" in response
    )


@pytest.mark.skipif(not WRAPPER.exists(), reason="scripts/setup has not written .venv/bin/ros2")
def test_the_venv_wrapper_runs_this_cli(executive: ParameterClient) -> None:
    """``.venv/bin/ros2`` (written by scripts/setup) sources the environment itself when it is not."""
    env = {k: v for k, v in os.environ.items() if k not in ("FORESIGHT_ROOT", "PYTHONPATH", "AMENT_PREFIX_PATH")}
    env["PATH"] = "/usr/bin:/bin"
    done = subprocess.run(
        [str(WRAPPER), "param", "get", "executive", "projection_runs", "--hide-type"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(executive.get("executive", "projection_runs"))
