"""What the hands hold, recovered from what the robot reports: an executive that restarts loses nothing.

An executive that crashed while the robot held an object starts with an empty belief, but the
robot still holds it. Before the first goal plans, :class:`StateRecovery` asks the robot the way
one would ask a real PR2: a gripper whose fingers report an effort (stalled on something, with a
gap left) holds an object; the head looks at that hand's tool frame (forward kinematics from the
joint state and the localization estimate) and perception, asked to include what is in the
grippers, reports what it sees; the detection nearest the tool frame is the held object, and the
grasp is the one whose tool pose in the object frame is nearest the observed one. A hand the camera
cannot see well where it is (a small object in the tucked arm) is shown to it first: the arm moves
the hand to :data:`SHOW_HAND` in front of the robot, the head looks, and the arm tucks again. The belief then
has the object and ``set_held(arm, name, grasp)``, so the next transport of its type delivers it
and any other transport keeps it in the hand. Nothing reads the stand-in's object table.

The logic (:func:`holding_arms`, :func:`identify`) is pure; :class:`StateRecovery` is the glue.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from foresight.belief import ARMS, ObjectBelief
from foresight.context import BeliefHolder
from foresight.failures import PlanFailure
from foresight.geometry import Pose
from foresight.knowledge import WorldKnowledge
from foresight.process_modules import Detection
from foresight_world import pr2
from foresight_world.grasping import grasp_in_object
from foresight_world.kinematics import Kinematics
from foresight_world.knowledge import GeometricKnowledge
from rclpy.node import Node

from .process_module_client import BackendUnavailable, RosProcessModules
from .robot_state import RobotState

__all__ = [
    "HAND_RADIUS",
    "HOLDING_EFFORT",
    "HOLDING_GAP",
    "SHOW_HAND",
    "HeldObject",
    "StateRecovery",
    "grasp_error",
    "grasp_poses",
    "holding_arms",
    "identify",
]

HOLDING_EFFORT = 0.5
"""N: a gripper whose fingers report more is stalled on something (an open or free gripper reports 0)."""
HOLDING_GAP = 0.002
"""m: ... and only with at least this gap left between the fingers (closed on nothing, the gap is 0)."""
HAND_RADIUS = 0.2
"""m: the held object's centre is at most this far from the tool frame (the largest object's half size)."""
SHOW_HAND = (0.5, 0.2, 1.0)
"""Where a hand is shown to the camera: m ahead of the base, beside its centre line (to the arm's
side), above the floor; the tool's x axis ahead. Close to the body and above counter height, so it
mostly clears the furniture the robot stood at when it stopped. The head's view of what the hand
holds there (the stand-in, in front of the counter and mid-room): a cup 89 % (15 % in the tucked
pose), a bowl 78 %, milk and spoon 56–67 %; a cereal box held in front of the counter hits it (it
is seen from the tucked pose)."""


@dataclass(frozen=True)
class HeldObject:
    """What one hand was found holding: the detection and the grasp it is held with."""

    arm: str
    detection: Detection
    grasp: str
    distance: float
    """m between the detection and the tool frame."""


def holding_arms(efforts: Mapping[str, float], joints: Mapping[str, float]) -> list[str]:
    """The arms whose gripper is stalled on an object: effort reported and a gap left between the fingers."""
    return [
        arm
        for arm in ARMS
        if efforts.get(arm, 0.0) > HOLDING_EFFORT and joints.get(pr2.gripper_joint(arm), 0.0) > HOLDING_GAP
    ]


def grasp_error(observed_in_tool: Pose, grasp_tool_in_object: Pose) -> float:
    """How far an observed object pose in the tool frame is from a grasp's: metres plus radians / 10."""
    expected = grasp_tool_in_object.inverse()
    return observed_in_tool.distance_to(expected) + observed_in_tool.angle_to(expected) / 10.0


def identify(
    arm: str,
    tool: Pose,
    detections: Sequence[Detection],
    grasps: Callable[[str], Mapping[str, Pose]],
) -> HeldObject | None:
    """The detection nearest ``tool`` (within :data:`HAND_RADIUS`) and its likeliest grasp.

    ``grasps(object_type)`` gives each grasp's tool pose in the object frame; a type without
    grasps is not something a gripper holds.
    """
    near = sorted(
        (d for d in detections if d.pose.distance_to(tool) <= HAND_RADIUS), key=lambda d: d.pose.distance_to(tool)
    )
    for detection in near:
        candidates = grasps(detection.type)
        if not candidates:
            continue
        in_tool = tool.inverse().compose(detection.pose)
        grasp = min(candidates, key=lambda g: grasp_error(in_tool, candidates[g]))
        return HeldObject(arm, detection, grasp, detection.pose.distance_to(tool))
    return None


def grasp_poses(knowledge: WorldKnowledge) -> Callable[[str], Mapping[str, Pose]]:
    """Each grasp's tool pose in the object frame for the types of ``knowledge``'s semantic map.

    Only a :class:`GeometricKnowledge` has the types' shapes; other knowledge gives no grasps
    (nothing is then identified as held).
    """

    def poses(object_type: str) -> Mapping[str, Pose]:
        if not isinstance(knowledge, GeometricKnowledge) or object_type not in knowledge.object_types():
            return {}
        otype = knowledge.world.object_type(object_type)
        return {g: grasp_in_object(otype, g) for g in knowledge.grasps(object_type)}

    return poses


class StateRecovery:
    """Recovers what the hands hold into the belief, once, before the executive's first goal plans.

    Args:
        node: the executive's node (for its logger).
        real: the real process modules (look at the hand, detect).
        belief: the executive's belief.
        robot: the robot's state as the executive hears it (joints, finger efforts); the recovery
            registers itself to run before its first goal.
        grasps: the semantic map's grasps of a type as tool poses in the object frame.
    """

    def __init__(
        self,
        node: Node,
        real: RosProcessModules,
        belief: BeliefHolder,
        robot: RobotState,
        grasps: Callable[[str], Mapping[str, Pose]],
    ) -> None:
        self._node = node
        self._real = real
        self._belief = belief
        self._robot = robot
        self._grasps = grasps
        self._kinematics: Kinematics | None = None
        self.found: list[HeldObject] = []
        """What the last recovery found."""
        robot.before_first_goal(self.recover)

    @classmethod
    def from_knowledge(
        cls, node: Node, real: RosProcessModules, belief: BeliefHolder, robot: RobotState, knowledge: WorldKnowledge
    ) -> StateRecovery:
        """The recovery with the grasps of ``knowledge``'s object types (a :class:`GeometricKnowledge`)."""
        return cls(node, real, belief, robot, grasp_poses(knowledge))

    def _tool_pose(self, arm: str, joints: Mapping[str, float]) -> Pose:
        if self._kinematics is None:
            self._kinematics = Kinematics()
        q = [joints.get(name, 0.0) for name in pr2.ARM_JOINTS[arm]]
        return self._kinematics.fk(arm, self._belief.state.robot_pose, joints.get("torso_lift_joint", 0.0), q)

    def recover(self) -> None:
        """Find what each stalled gripper holds and believe it; a hand that holds nothing costs no motion."""
        log = self._node.get_logger()
        joints = self._robot.joints
        believed = self._belief.state.held
        for arm in holding_arms(self._robot.gripper_efforts, joints):
            if arm in believed:
                continue
            held, seen = self._look(arm, self._tool_pose(arm, joints))
            if held is None:
                held, seen = self._show_hand(arm)
            if held is None:
                log.warn(
                    f"the {arm} gripper holds something that perception does not see near the hand"
                    f" ({seen}); it stays unknown"
                )
                continue
            d = held.detection
            self._belief.add_object(ObjectBelief(d.name, d.type, d.pose, d.covariance, d.flips))
            self._belief.set_held(arm, d.name, held.grasp)
            self.found.append(held)
            log.info(
                f"recovered: the {arm} gripper holds {d.name}"
                f" ({held.grasp} grasp, seen {held.distance:.3f} m from the hand)"
            )

    def _look(self, arm: str, tool: Pose) -> tuple[HeldObject | None, str]:
        """Look at the hand at ``tool`` and identify what it holds; None and what was seen if nothing."""
        try:
            self._real.look_at(tool)
            detections = self._real.detect_including_held("")
        except (PlanFailure, BackendUnavailable) as error:
            return None, f"looking at it failed: {error}"
        held = identify(arm, tool, detections, self._grasps)
        return held, f"{len(detections)} detections, none within {HAND_RADIUS} m"

    def _show_hand(self, arm: str) -> tuple[HeldObject | None, str]:
        """Move the hand to :data:`SHOW_HAND`, look at it, tuck the arm again."""
        x, y, z = SHOW_HAND
        side = 1.0 if arm == "left" else -1.0
        robot = self._belief.state.robot_pose
        tool = robot.compose(Pose((x, side * y, z - robot.position[2])))
        try:
            self._real.move_arm(arm, [tool])
        except (PlanFailure, BackendUnavailable) as error:
            found: tuple[HeldObject | None, str] = None, f"showing the hand failed: {error}"
        else:
            found = self._look(arm, tool)
        try:
            self._real.park_arm(arm)
        except (PlanFailure, BackendUnavailable) as error:
            self._node.get_logger().warn(f"tucking the {arm} arm after showing its hand failed: {error}")
        return found
