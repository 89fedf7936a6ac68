"""``ros2 run foresight_ros perception_stub``: /perception/detect over the reality stand-in.

At every detection it asks the stand-in for its ground truth of that moment
(/reality/get_ground_truth), poses its own world copy accordingly (the true furniture
included, so occlusions follow it) and answers with the noise model of
foresight_world.perception: field of view, occlusion, distance-dependent position noise, yaw
noise and axis flips of box-shaped objects, which in the ``mismatch`` reality persist for a
viewpoint. Detections are expressed in map through the robot's localization estimate, as a
real robot's perception does. /perception/reset starts a new run (seed, reality; a new
scenario rebuilds the world copy) and clears the flip memory.

A detection with ``include_held`` is a look at the robot's own hands: objects in a gripper are
reported too, when at least :data:`HELD_VISIBLE_FRACTION` of them is in sight (the fingers and the
arm hide the rest). Every run has an id, new at start and at a reset, in every answer
(MotionOutcome.run_id) and latched on ``/perception/run``.

/perception/get_state answers what decides the next detections as JSON (:data:`STATE_FORMAT`: the
noise stream's state, the remembered flips, the world copy's bodies in creation order, the robot
time); reading it changes nothing. A node started with ``replica`` also serves
/perception/set_state, which takes such a state (a copy of reality's perception for evaluation)
under a run id of its own, new at every copy; without ``replica`` there is none.
"""

from __future__ import annotations

import json
import random
import sys
import threading
from collections.abc import Mapping
from typing import Any

from foresight.failures import PerceptionObjectNotFound
from foresight.geometry import Pose
from foresight.process_modules import Detection
from foresight_interfaces.srv import BackendState, GroundTruth, Reset
from foresight_world.mismatch import DEFAULT_REALITY
from foresight_world.perception import Perception
from foresight_world.reality import RealityModel, reality_model
from foresight_world.world import World
from foresight_world.world_state import StateFileError, random_state, set_random_state
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.client import Client
from rclpy.node import Node
from std_msgs.msg import String

from ..channels import (
    LATCHED,
    PERCEPTION_GET_STATE_SERVICE,
    PERCEPTION_RESET_SERVICE,
    PERCEPTION_RUN_TOPIC,
    PERCEPTION_SET_STATE_SERVICE,
    REAL,
)
from ..conversions import belief_from_msg, furniture_from_msgs, pose_from_msg, stamp_to_seconds
from ..parameters import declare
from ..process_module_client import call_service
from ..process_module_server import ProcessModuleServer, new_run_id
from ..runtime import run_node
from .pr2_motion import GROUND_TRUTH_SERVICE, REALITY_DESCRIPTION, SEED_RANGE, check_reset

__all__ = [
    "DETECTION_DURATION",
    "HELD_VISIBLE_FRACTION",
    "PERCEPTION_RESET_SERVICE",
    "PERCEPTION_RUN_TOPIC",
    "STATE_FORMAT",
    "PerceptionStubNode",
    "main",
]

STATE_FORMAT = "foresight-perception-state/1"
"""The format tag of /perception/get_state's answer: another is refused."""

DETECTION_DURATION = 1.0
"""Robot time one detection takes, seconds (DESIGN §6)."""

HELD_VISIBLE_FRACTION = 0.5
"""Share of an object in a gripper that must be in sight for a look at the hand to report it."""


def _perception(seed: int, model: RealityModel) -> Perception:
    m = model.mismatch
    return Perception(
        random.Random(seed),
        model.perception,
        flip_distance=m.flip_viewpoint_distance,
        flip_angle=m.flip_viewpoint_angle,
    )


class _Detector:
    """The perception part of the process-module protocol over the stub's world copy."""

    def __init__(self, world: World, perception: Perception, truth: Client, timeout: float) -> None:
        self.world = world
        self.perception = perception
        self._truth = truth
        self._timeout = timeout
        self.lock = threading.Lock()
        self.robot_time = 0.0
        self.state_stamp = 0.0
        """The stand-in's clock after the last detection (the stamp of the robot state it published)."""
        self.run: tuple[str, int, str] = ("", 0, "")
        """The run's scenario, seed and reality (what a copy builds its perception for)."""

    def state_data(self) -> dict[str, object]:
        """What decides the next detections, as plain data (JSON-able); the caller holds :attr:`lock`."""
        world = self.world
        return {
            "format": STATE_FORMAT,
            "run": list(self.run),
            "rng": random_state(self.perception.rng),
            "flips": {
                n: [[view.to_data(), flip] for view, flip in seen]
                for n, seen in self.perception.remembered_flips().items()
            },
            # Creation order decides the body ids and the order detections are drawn in.
            "bodies": [[n, world.types.get(n, ""), n in world.object_names()] for n in world.bodies],
            "robot_time": self.robot_time,
            "state_stamp": self.state_stamp,
        }

    def take_state(self, data: Mapping[str, Any], world: World) -> None:
        """Take ``data`` (:meth:`state_data`) on ``world`` (a copy of the scenario's, with the
        state's bodies first in its order); the caller holds :attr:`lock`."""
        scenario, seed, mode = data["run"]
        perception = _perception(int(seed), reality_model(str(mode)))
        set_random_state(perception.rng, data["rng"])
        perception.remember_flips(
            {str(n): [(Pose.from_data(v), float(f)) for v, f in seen] for n, seen in data["flips"].items()}
        )
        for name, type_name, present in data["bodies"]:
            if not str(name).startswith("probe/"):
                world.add_object(str(name), str(type_name), Pose())
                if not present:
                    world.remove_object(str(name))
        self.world, self.perception = world, perception
        self.run = (str(scenario), int(seed), str(mode))
        self.robot_time, self.state_stamp = float(data["robot_time"]), float(data["state_stamp"])

    def detect(self, object_type: str) -> list[Detection]:
        return self._detect(object_type, held=False)

    def detect_including_held(self, object_type: str) -> list[Detection]:
        return self._detect(object_type, held=True)

    def _detect(self, object_type: str, *, held: bool) -> list[Detection]:
        # The detection's robot time passes on the stand-in's clock (/clock): one time base. So the
        # request must not be sent twice; a read of duration 0 (no effect) probes a restarted
        # stand-in first (process_module_client.call_service says why).
        answer = call_service(
            self._truth,
            GroundTruth.Request(duration=DETECTION_DURATION),
            self._timeout,
            probe=GroundTruth.Request(duration=0.0),
        )
        with self.lock:
            world = self.world
            world.apply_belief(belief_from_msg(answer.truth))
            for name, pose in furniture_from_msgs(answer.furniture).items():
                if name in world.furniture:
                    world.set_furniture_pose(name, pose)
            self.robot_time += DETECTION_DURATION
            self.state_stamp = stamp_to_seconds(answer.truth.stamp)
            estimate = pose_from_msg(answer.estimated_robot_pose)
            detections = self.perception.detect(world, object_type, estimate)
            if held:
                detections += self.perception.detect_held(world, object_type, estimate, HELD_VISIBLE_FRACTION)
        if not detections:
            raise PerceptionObjectNotFound(f"no {object_type or 'object'} in view")
        return detections


class PerceptionStubNode(Node):
    """Serves /perception/detect from the ground truth, with noise."""

    def __init__(self) -> None:
        super().__init__("perception_stub")
        self._scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (its furniture)")
        seed = declare(self, "seed", 0, "Seed of the perception noise", int_range=SEED_RANGE)
        self._mode = declare(self, "reality", DEFAULT_REALITY, REALITY_DESCRIPTION)
        timeout = declare(
            self, "request_timeout", 5.0, "Seconds the stand-in may take for its ground truth", float_range=(0.1, 600.0)
        )
        model = reality_model(self._mode)
        self._world_scenario = self._scenario
        self._world = World(self._scenario, objects=False)
        # The ground-truth answer must be processed while a detection waits for it: another group.
        truth = self.create_client(GroundTruth, GROUND_TRUTH_SERVICE, callback_group=MutuallyExclusiveCallbackGroup())
        self._detector = _Detector(self._world, _perception(seed, model), truth, timeout)
        self._detector.run = (self._scenario, seed, model.name)
        group = MutuallyExclusiveCallbackGroup()
        self._run_id = new_run_id()
        self._server = ProcessModuleServer(
            self,
            REAL,
            group,
            perception=self._detector,
            clock=self._robot_time,
            state_stamp=self._state_stamp,
            run_id=lambda: self._run_id,
        )
        self.create_service(Reset, PERCEPTION_RESET_SERVICE, self._reset, callback_group=group)
        self.create_service(BackendState, PERCEPTION_GET_STATE_SERVICE, self._get_state, callback_group=group)
        if declare(self, "replica", False, "A replica of reality's perception (for evaluation): serve set_state"):
            self.create_service(BackendState, PERCEPTION_SET_STATE_SERVICE, self._set_state, callback_group=group)
        self._run_publisher = self.create_publisher(String, PERCEPTION_RUN_TOPIC, LATCHED)
        self._run_publisher.publish(String(data=self._run_id))
        self.get_logger().info(
            f"perception_stub ready on {REAL.perception}/detect (seed {seed}, reality {self._mode}; run {self._run_id})"
        )

    def _robot_time(self) -> float:
        return self._detector.robot_time

    def _state_stamp(self) -> float:
        return self._detector.state_stamp

    def _reset(self, request: Reset.Request, response: Reset.Response) -> Reset.Response:
        """A new run: a fresh noise stream of the seed, no remembered flips, the scenario's furniture."""
        scenario = request.scenario or self._scenario
        try:
            model = check_reset(request, self._mode)
            world = World(scenario, objects=False) if scenario != self._world_scenario else None
        except Exception as error:  # whatever fails, the old run stays and the node keeps serving
            response.success, response.message = False, f"reset refused: {error}"
            self.get_logger().warning(response.message)
            return response
        with self._detector.lock:
            if world is not None:
                self._world.close()
                self._world, self._world_scenario = world, scenario
                self._detector.world = world
            self._detector.perception = _perception(request.seed, model)
            self._detector.run = (scenario, request.seed, model.name)
            self._detector.robot_time = 0.0
            self._detector.state_stamp = 0.0
            self._run_id = new_run_id()
        self._run_publisher.publish(String(data=self._run_id))
        response.success = True
        response.message = f"perception reset: scenario {scenario}, seed {request.seed}, reality {model.name}"
        self.get_logger().info(response.message)
        return response

    def _get_state(self, _request: BackendState.Request, response: BackendState.Response) -> BackendState.Response:
        """What decides the next detections, as JSON; nothing changes."""
        with self._detector.lock:
            response.state_json = json.dumps(self._detector.state_data())
        response.success, response.message = True, f"run {self._run_id}"
        return response

    def _set_state(self, request: BackendState.Request, response: BackendState.Response) -> BackendState.Response:
        """A replica only: take another perception stub's state (its get_state answer), under a new run id."""
        try:
            data = json.loads(request.state_json)
            if not isinstance(data, dict) or data.get("format") != STATE_FORMAT:
                raise StateFileError(f"not a {STATE_FORMAT} state")
            scenario = str(data["run"][0])
            wanted = [str(b[0]) for b in data["bodies"]]
            with self._detector.lock:
                have = list(self._world.bodies)
                keep = scenario == self._world_scenario and wanted[: len(have)] == have
                world = self._world if keep else World(scenario, objects=False)
                try:
                    if wanted[: len(world.bodies)] != list(world.bodies):
                        raise StateFileError(f"the state's bodies are not those of a {scenario} world copy")
                    self._detector.take_state(data, world)
                except Exception:
                    if world is not self._world:
                        world.close()
                    raise
                if world is not self._world:
                    self._world.close()
                    self._world, self._world_scenario = world, scenario
                self._run_id = new_run_id()
        except Exception as error:  # a bad state leaves the old one (its run) as it was
            response.success, response.message = False, f"state refused: {type(error).__name__}: {error}"
            self.get_logger().warning(response.message)
            return response
        self._run_publisher.publish(String(data=self._run_id))
        response.success, response.message = True, f"copy of perception as run {self._run_id}"
        return response

    def destroy_node(self) -> None:
        """Release the world."""
        self._world.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(PerceptionStubNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
