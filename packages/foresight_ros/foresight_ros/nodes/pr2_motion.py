"""``ros2 run foresight_ros pr2_motion``: the real-side motion backend, driving the reality stand-in.

Serves /pr2/{navigate,move_torso,look_at,move_arm,gripper} and publishes /pr2/joint_states,
/pr2/base_pose and /clock (the simulated robot clock). It alone moves the stand-in's ground
truth, which it shares only with the perception stub: on /reality/get_ground_truth (asked at
every detection, so perception never sees a stale state) and, for recorders and tests, on
the latched topic /reality/ground_truth after every motion. Swapping in a
real PR2 means another node serving the same /pr2 interfaces; the executive does not change.
"""

from __future__ import annotations

import sys
import time

from foresight_interfaces.msg import BeliefState as BeliefStateMsg
from foresight_interfaces.srv import GroundTruth
from foresight_world.reality import RealityEngine
from foresight_world.world import World
from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from ..channels import REAL
from ..conversions import belief_to_msg, pose_to_stamped, seconds_to_stamp
from ..parameters import declare
from ..process_module_server import ProcessModuleServer
from ..runtime import run_node

__all__ = ["GROUND_TRUTH_SERVICE", "GROUND_TRUTH_TOPIC", "LATCHED", "Pr2MotionNode", "main"]

GROUND_TRUTH_TOPIC = "/reality/ground_truth"
GROUND_TRUTH_SERVICE = "/reality/get_ground_truth"
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Pr2MotionNode(Node):
    """The PR2 motion backend over the reality stand-in."""

    def __init__(self) -> None:
        super().__init__("pr2_motion")
        scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (the stand-in's ground truth)")
        seed = declare(self, "seed", 0, "Seed of the stand-in's noise", int_range=(0, 2**31 - 1))
        self._rtf = declare(
            self, "real_time_factor", 0.0, "0 = as fast as possible, 1 = the robot's own pace", float_range=(0.0, 100.0)
        )
        self._world = World(scenario)
        self._reality = RealityEngine(self._world, rng=seed)
        self._joints = self.create_publisher(JointState, f"{REAL.motion}/joint_states", 10)
        self._base = self.create_publisher(PoseStamped, f"{REAL.motion}/base_pose", LATCHED)
        self._truth = self.create_publisher(BeliefStateMsg, GROUND_TRUTH_TOPIC, LATCHED)
        self._clock_publisher = self.create_publisher(Clock, "/clock", 10)
        group = MutuallyExclusiveCallbackGroup()
        self._server = ProcessModuleServer(
            self,
            REAL,
            group,
            motions=self._reality,
            clock=self._reality.clock.now,
            after_request=self._after_motion,
            state_stamp=self._reality.clock.now,
        )
        # Same group as the motions: the answer is always the state between two motions.
        self.create_service(GroundTruth, GROUND_TRUTH_SERVICE, self._ground_truth, callback_group=group)
        self._published_at = self._reality.clock.now()
        self._publish_state()
        self.get_logger().info(f"pr2_motion ready on {REAL.motion}/ (scenario {scenario}, seed {seed})")

    def _after_motion(self, _name: str) -> None:
        if self._rtf > 0.0:  # pace the simulated robot like a real one
            time.sleep((self._reality.clock.now() - self._published_at) / self._rtf)
        self._published_at = self._reality.clock.now()
        self._publish_state()

    def _ground_truth(self, _request: GroundTruth.Request, response: GroundTruth.Response) -> GroundTruth.Response:
        response.truth = belief_to_msg(self._world.ground_truth(), self._reality.clock.now())
        return response

    def _publish_state(self) -> None:
        now = self._reality.clock.now()
        truth = self._world.ground_truth()
        stamp = seconds_to_stamp(now)
        joints = sorted(truth.joint_positions.items())
        self._joints.publish(
            JointState(
                name=[n for n, _ in joints],
                position=[float(v) for _, v in joints],
                header=Header(stamp=stamp, frame_id="map"),
            )
        )
        base = pose_to_stamped(truth.robot_pose)
        base.header.stamp = stamp
        self._base.publish(base)
        self._truth.publish(belief_to_msg(truth, now))
        self._clock_publisher.publish(Clock(clock=stamp))

    def destroy_node(self) -> None:
        """Release the world."""
        self._world.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(Pr2MotionNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
