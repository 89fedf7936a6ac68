"""A crash or restart loses nothing: the executive recovers what the hands hold from what the robot
reports, pr2_motion keeps its world across a restart, and a reset under a running goal ends it."""

from __future__ import annotations

import functools
import threading
from pathlib import Path
from typing import Any

import pytest
from foresight_interfaces.action import Transport
from foresight_interfaces.msg import BeliefState
from foresight_interfaces.srv import GroundTruth, Reset
from foresight_ros.cli.action_client import send_goal
from foresight_ros.process_module_client import call_service
from foresight_ros.system_nodes import SystemOptions, ros_args, system_nodes
from foresight_world import pr2
from foresight_world.scenario import load_scenario
from system import Client, running_system, wait_for_backends, wait_until

pytestmark = pytest.mark.system

SCENARIO = load_scenario("breakfast")


@functools.cache
def _truth_client(client: Client) -> Any:
    return client.node.create_client(GroundTruth, "/reality/get_ground_truth")


def _truth(client: Client) -> BeliefState:
    # As the perception stub asks: probes (reads of duration 0) until a restarted stand-in answers.
    read = GroundTruth.Request()
    return call_service(_truth_client(client), read, 30.0, probe=GroundTruth.Request()).truth


def _off_surfaces(truth: BeliefState) -> list[str]:
    """Objects that no gripper holds and that do not rest on one of the scenario's surfaces."""
    out = []
    for obj in truth.objects:
        p = obj.pose.position
        if obj.name in truth.held_objects:
            continue
        # The stand-in's furniture is a few centimetres off the map: a small margin outside.
        if not any(
            loc.contains(p.x, p.y, margin=-0.05) and 0.0 < p.z - loc.z < 0.3 for loc in SCENARIO.locations.values()
        ):
            out.append(f"{obj.name} at ({p.x:.2f}, {p.y:.2f}, {p.z:.2f})")
    return out


def _held(truth: BeliefState) -> dict[str, str]:
    return dict(zip(truth.held_arms, truth.held_objects, strict=True))


def _carried(truth: BeliefState) -> bool:
    """Whether an arm holds an object and is tucked (the robot carries it to the target)."""
    joints = dict(zip(truth.joint_names, truth.joint_positions, strict=True))
    return any(
        all(abs(joints.get(n, 9.0) - q) < 0.05 for n, q in zip(pr2.ARM_JOINTS[arm], pr2.PARK_CONFIGURATIONS[arm]))
        for arm in truth.held_arms
    )


def _start_goal(client: Client, **fields: Any) -> dict[str, Any]:
    """Send a Transport goal from a thread; its result (or error) lands in the returned dict."""
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["result"] = send_goal(
                client.node, Transport, "/executive/transport", Transport.Goal(**fields), timeout=120.0
            )
        except Exception as error:  # the test reads it
            out["error"] = error

    out["thread"] = threading.Thread(target=run, daemon=True)
    out["thread"].start()
    return out


def _args(executable: str) -> list[str]:
    """The ROS arguments the system starts ``executable`` with (to start it again)."""
    node = next(n for n in system_nodes(SystemOptions(workers=1, projection_runs=0)) if n.executable == executable)
    return ros_args(node)


@pytest.mark.parametrize("object_type", ["milk", "cup"])  # the cup is seen only once the hand is shown
def test_a_killed_executive_restarted_delivers_what_the_hand_holds(tmp_path: Path, object_type: str) -> None:
    # At 3x the robot's pace the object is in the hand for seconds of wall time: the test sees it there.
    with running_system(tmp_path, workers=1, projection_runs=0, real_time_factor=3.0) as (nodes, client):
        goal = _start_goal(client, object_type=object_type, target_location="table")
        # Killed while it carries the object in the tucked arm, where the camera sees the cup least.
        assert wait_until(lambda: _carried(_truth(client)), 120.0, step=0.1), f"never carried: {goal}"
        old = next(n for n in nodes.nodes if n.name == "executive")
        old.signal(9)
        assert old.wait(10.0) is not None
        held = _held(_truth(client))
        name = f"{object_type}-1"
        assert list(held.values()) == [name], held
        nodes.start("executive", name="executive_restarted", ros_args=_args("executive"))
        result = client.transport(object_type=object_type, target_location="table")
        log = (tmp_path / "executive_restarted.log").read_text()
        assert result.success, f"{result.failure_type}: {result.message}\n{log[-2000:]}"
        assert "recovered: the" in log and name in log
        truth = _truth(client)
        assert not _held(truth), truth
        assert not _off_surfaces(truth), _off_surfaces(truth)
        obj = next(o for o in truth.objects if o.name == name)
        assert SCENARIO.locations["table"].contains(obj.pose.position.x, obj.pose.position.y)


def test_a_restarted_motion_backend_keeps_its_world_and_answers(tmp_path: Path) -> None:
    with running_system(tmp_path, workers=1, projection_runs=0) as (nodes, client):
        assert client.transport(object_type="cup", target_location="table").success
        before = _truth(client)
        old = next(n for n in nodes.nodes if n.name == "pr2_motion")
        old.signal(9)  # a crash: nothing gets written on the way out
        assert old.wait(10.0) is not None
        state = nodes.state_file("pr2_motion")
        nodes.start("pr2_motion", name="pr2_motion_restarted", ros_args=["-p", f"state_file:={state}"])
        wait_for_backends(client.node)
        after = _truth(client)
        cup = next(o for o in after.objects if o.name == "cup-1").pose.position
        assert SCENARIO.locations["table"].contains(cup.x, cup.y), f"the cup went back: ({cup.x:.2f}, {cup.y:.2f})"
        assert after.stamp.sec >= before.stamp.sec, "the robot's clock started again"
        result = client.transport(object_type="milk", target_location="table")
        assert result.success, f"{result.failure_type}: {result.message}"
        assert not _off_surfaces(_truth(client))
        assert "restored from" in (tmp_path / "pr2_motion_restarted.log").read_text()


def test_a_perception_restarted_while_the_robot_carries_an_object_loses_nothing(tmp_path: Path) -> None:
    with running_system(tmp_path, workers=1, projection_runs=0, real_time_factor=3.0) as (nodes, client):
        goal = _start_goal(client, object_type="cup", target_location="table")
        assert wait_until(lambda: _carried(_truth(client)), 120.0, step=0.1), f"never carried: {goal}"
        old = next(n for n in nodes.nodes if n.name == "perception_stub")
        old.signal(9)
        assert old.wait(10.0) is not None
        nodes.start("perception_stub", name="perception_restarted", ros_args=_args("perception_stub"))
        goal["thread"].join(120.0)
        assert "result" in goal, goal  # delivered (placing needs no detection) or failed: answered either way
        if _held(_truth(client)):  # the goal failed with the cup in the hand: the next one delivers it
            result = client.transport(object_type="cup", target_location="table")
            assert result.success, f"{result.failure_type}: {result.message}"
        result = client.transport(object_type="milk", target_location="table")
        assert result.success, f"{result.failure_type}: {result.message}"
        truth = _truth(client)
        assert not _held(truth) and not _off_surfaces(truth), (_held(truth), _off_surfaces(truth))
        for name in ("cup-1", "milk-1"):
            p = next(o for o in truth.objects if o.name == name).pose.position
            assert SCENARIO.locations["table"].contains(p.x, p.y), name


@pytest.mark.parametrize("service", ["/reality/reset", "/perception/reset"])
def test_a_reset_under_a_running_goal_ends_it_with_a_clear_failure(tmp_path: Path, service: str) -> None:
    # Paced (3x real time), so the milk stays in the hand for seconds and the poll below sees it.
    with running_system(tmp_path, workers=1, projection_runs=0, real_time_factor=3.0) as (_nodes, client):
        goal = _start_goal(client, object_type="milk", target_location="table")
        # Reset once the goal has relied on both backends (it detected and grasped the milk): a backend
        # reset before the goal's first answer from it touches nothing the goal decided, and the goal
        # rightly goes on in the new run.
        assert wait_until(lambda: bool(_held(_truth(client))), 90.0, step=0.1), f"the milk was never grasped: {goal}"
        answer = client.call(Reset, service, Reset.Request(scenario="breakfast", seed=5, layout_seed=-1), timeout=30.0)
        assert answer.success, answer.message
        goal["thread"].join(120.0)
        result = goal.get("result")
        assert result is not None, goal
        assert not result.success, result.message
        assert result.failure_type == "backend-reset" and "during the goal" in result.message, result.message
        # The next goal starts from what the robot reports now, not from the stale belief.
        assert client.transport(object_type="milk", target_location="table").success
