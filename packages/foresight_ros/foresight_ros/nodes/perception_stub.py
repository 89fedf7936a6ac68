"""``ros2 run foresight_ros perception_stub``: /perception/detect over the reality stand-in.

At every detection it asks the stand-in for its ground truth of that moment
(/reality/get_ground_truth), poses its own world copy accordingly and answers with the noise
model of foresight_world.perception: field of view, occlusion, distance-dependent position
noise, yaw noise and axis flips of box-shaped objects.
"""

from __future__ import annotations

import random
import sys
import threading

from foresight.failures import PerceptionObjectNotFound
from foresight.process_modules import Detection
from foresight_interfaces.srv import GroundTruth
from foresight_world.perception import detect_objects
from foresight_world.world import World
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.client import Client
from rclpy.node import Node

from ..channels import REAL
from ..conversions import belief_from_msg
from ..parameters import declare
from ..process_module_client import call_service
from ..process_module_server import ProcessModuleServer
from ..runtime import run_node
from .pr2_motion import GROUND_TRUTH_SERVICE

__all__ = ["DETECTION_DURATION", "PerceptionStubNode", "main"]

DETECTION_DURATION = 1.0
"""Robot time one detection takes, seconds (DESIGN §6)."""


class _Detector:
    """The perception part of the process-module protocol over the stub's world copy."""

    def __init__(self, world: World, seed: int, truth: Client, timeout: float) -> None:
        self._world = world
        self._rng = random.Random(seed)
        self._truth = truth
        self._timeout = timeout
        self.lock = threading.Lock()
        self.robot_time = 0.0

    def detect(self, object_type: str) -> list[Detection]:
        truth = call_service(self._truth, GroundTruth.Request(), self._timeout).truth
        with self.lock:
            self._world.apply_belief(belief_from_msg(truth))
            self.robot_time += DETECTION_DURATION
            detections = detect_objects(self._world, object_type, self._rng)
        if not detections:
            raise PerceptionObjectNotFound(f"no {object_type or 'object'} in view")
        return detections


class PerceptionStubNode(Node):
    """Serves /perception/detect from the ground truth, with noise."""

    def __init__(self) -> None:
        super().__init__("perception_stub")
        scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (its furniture)")
        seed = declare(self, "seed", 0, "Seed of the perception noise", int_range=(0, 2**31 - 1))
        timeout = declare(
            self, "request_timeout", 5.0, "Seconds the stand-in may take for its ground truth", float_range=(0.1, 60.0)
        )
        self._world = World(scenario, objects=False)
        # The ground-truth answer must be processed while a detection waits for it: another group.
        truth = self.create_client(GroundTruth, GROUND_TRUTH_SERVICE, callback_group=MutuallyExclusiveCallbackGroup())
        self._detector = _Detector(self._world, seed, truth, timeout)
        group = MutuallyExclusiveCallbackGroup()
        self._server = ProcessModuleServer(self, REAL, group, perception=self._detector, clock=self._robot_time)
        self.get_logger().info(f"perception_stub ready on {REAL.perception}/detect (seed {seed})")

    def _robot_time(self) -> float:
        return self._detector.robot_time

    def destroy_node(self) -> None:
        """Release the world."""
        self._world.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(PerceptionStubNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
