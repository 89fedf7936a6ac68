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
"""

from __future__ import annotations

import random
import sys
import threading

from foresight.failures import PerceptionObjectNotFound
from foresight.process_modules import Detection
from foresight_interfaces.srv import GroundTruth, Reset
from foresight_world.mismatch import DEFAULT_REALITY
from foresight_world.perception import Perception
from foresight_world.reality import RealityModel, reality_model
from foresight_world.world import World
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.client import Client
from rclpy.node import Node
from std_msgs.msg import String

from ..channels import LATCHED, PERCEPTION_RESET_SERVICE, PERCEPTION_RUN_TOPIC, REAL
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
    "PerceptionStubNode",
    "main",
]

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
            self._detector.robot_time = 0.0
            self._detector.state_stamp = 0.0
            self._run_id = new_run_id()
        self._run_publisher.publish(String(data=self._run_id))
        response.success = True
        response.message = f"perception reset: scenario {scenario}, seed {request.seed}, reality {model.name}"
        self.get_logger().info(response.message)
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
