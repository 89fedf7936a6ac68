"""The executive's view of the robot: the localization estimate into the belief, the latest joint state.

The base pose goes straight into the belief, and from it ``map → odom`` onto ``/tf``
(:class:`~foresight_ros.localization_frame.LocalizationFrame`); a pose published before the last motion's answer
is dropped (the topic and the service are separate channels, so it may arrive after the answer
and would move the believed base back). Both topics are latched (:data:`ROBOT_STATE_QOS`), so an
executive that starts after ``pr2_motion`` still learns where the robot is, and a goal waits for
that (:meth:`RobotState.wait_for_state`, bounded) instead of planning from a default pose. A
projection starts from the joint state that follows the last real motion
(:meth:`RobotState.with_robot_state` waits for it, bounded).

The finger joints' effort tells which gripper is stalled on an object (as a real PR2's gripper
controller reports it: :meth:`RobotState.gripper_efforts`). The backends' latched run topics
(``/reality/run``, ``/perception/run``) go to the real backend's :class:`RunWatch`: before a goal
plans, a world that was reset or started afresh since the last goal clears the belief's objects
and holdings (the robot's own pose and joints stay), and the callbacks registered with
:meth:`RobotState.before_first_goal` run once (e.g. the recovery of what the hands hold).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import replace

from foresight.belief import ARMS, BeliefState, Covariance
from foresight.context import BeliefHolder
from foresight_world import pr2
from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from .channels import LATCHED, PERCEPTION_RUN_TOPIC, REAL, REALITY_RUN_TOPIC, ROBOT_STATE_QOS
from .conversions import pose_from_stamped, stamp_to_seconds
from .localization_frame import LocalizationFrame
from .process_module_client import MOTION, PERCEPTION, RosProcessModules

__all__ = ["RUN_TOPICS", "STATE_WAIT", "RobotState"]

RUN_TOPICS = {MOTION: REALITY_RUN_TOPIC, PERCEPTION: PERCEPTION_RUN_TOPIC}
"""The latched topic on which each backend announces its run."""

STATE_WAIT = 2.0
"""Seconds to wait for the robot state that follows the last motion before projecting."""


class RobotState:
    """Subscribes to ``/pr2/base_pose`` and ``/pr2/joint_states`` for the executive.

    Args:
        node: the executive's node.
        real: the real backend (its ``state_stamp`` is the robot time of the last motion's answer).
        belief: the belief the base pose goes into.
        covariance: the base pose's covariance to put into a projection's belief.
    """

    def __init__(
        self, node: Node, real: RosProcessModules, belief: BeliefHolder, covariance: Callable[[], Covariance]
    ) -> None:
        self._node = node
        self._real = real
        self._belief = belief
        self._covariance = covariance
        self._joints: dict[str, float] = {}
        self._efforts: dict[str, float] = {}
        self._first_goal: list[Callable[[], None]] | None = []
        real.runs.on_world_change = self._forget_world
        self._joints_stamp = -math.inf
        self._pose_heard = False
        self._joints_changed = threading.Condition()
        group = MutuallyExclusiveCallbackGroup()
        self._localization = LocalizationFrame(node, group)  # map → odom on /tf from each accepted estimate
        for msg_type, topic, callback in (
            (PoseStamped, "base_pose", self._on_base_pose),
            (JointState, "joint_states", self._on_joints),
        ):
            node.create_subscription(
                msg_type, f"{REAL.motion}/{topic}", callback, ROBOT_STATE_QOS, callback_group=group
            )
        for backend, topic in RUN_TOPICS.items():
            node.create_subscription(
                String,
                topic,
                self._on_run(backend),
                LATCHED,
                callback_group=group,
            )

    @property
    def joints(self) -> dict[str, float]:
        """The latest joint state in the model's names (a new dict per message: compare by identity)."""
        return self._joints

    def _on_base_pose(self, msg: PoseStamped) -> None:
        if stamp_to_seconds(msg.header.stamp) < self._real.state_stamp - 1e-9:
            return
        pose = pose_from_stamped(msg)
        self._belief.set_robot_pose(pose)
        self._localization.estimate(msg.header.stamp, pose)
        with self._joints_changed:
            self._pose_heard = True
            self._joints_changed.notify_all()

    def _on_run(self, backend: str) -> Callable[[String], None]:
        def announced(msg: String) -> None:
            self._real.runs.announced(backend, msg.data)

        return announced

    @property
    def gripper_efforts(self) -> dict[str, float]:
        """arm → the effort its gripper's fingers report (0: not stalled on anything)."""
        with self._joints_changed:
            return dict(self._efforts)

    def before_first_goal(self, callback: Callable[[], None]) -> None:
        """Run ``callback`` once, when the first goal has the robot's state and before it plans."""
        assert self._first_goal is not None, "the first goal has begun"
        self._first_goal.append(callback)

    def wait_for_state(self, timeout: float) -> None:
        """Block (at most ``timeout`` s, the backends' request timeout: discovering ``pr2_motion`` can
        take seconds) until the robot's pose and joints were heard at least once."""
        with self._joints_changed:
            heard = lambda: self._pose_heard and self._joints_stamp > -math.inf  # noqa: E731
            if not self._joints_changed.wait_for(heard, timeout):
                self._node.get_logger().warn(
                    f"no robot state on {REAL.motion}/base_pose and joint_states within {timeout:g} s;"
                    " planning from the belief as it is"
                )

    def begin_goal(self, timeout: float) -> None:
        """Once per goal, before it plans: wait for the robot's state (:meth:`wait_for_state`), take
        the backends' runs as they are now (:meth:`RunWatch.begin_goal`: a reset between two objects
        of one goal then still ends it) and, before the first goal, run the :meth:`before_first_goal`
        callbacks; a callback that raises stays for the next goal."""
        self.wait_for_state(timeout)
        self._real.runs.begin_goal()
        pending = self._first_goal or []
        while pending:
            pending[0]()
            pending.pop(0)
        self._first_goal = None

    def _forget_world(self) -> None:
        """The motion backend's world is another: forget its objects and holdings, keep the robot's own state."""
        state = self._belief.state
        self._node.get_logger().warn(
            "the robot's world was reset or started afresh: forgetting the believed objects"
            f" ({', '.join(sorted(state.objects)) or 'none'}) and what the hands hold"
        )
        self._belief.reset(
            BeliefState(
                robot_pose=state.robot_pose,
                joint_positions=state.joint_positions,
                robot_covariance=state.robot_covariance,
            )
        )

    def _on_joints(self, msg: JointState) -> None:
        with self._joints_changed:
            # The URDF's names on the topic (finger joints), the model's in the belief (gripper gaps).
            self._joints = pr2.model_joint_positions(
                dict(zip(msg.name, (float(p) for p in msg.position), strict=False))
            )
            efforts = dict(zip(msg.name, (float(e) for e in msg.effort), strict=False))
            self._efforts = {arm: max(abs(efforts.get(j, 0.0)) for j in pr2.finger_joints(arm)) for arm in ARMS}
            self._joints_stamp = stamp_to_seconds(msg.header.stamp)
            self._joints_changed.notify_all()

    def with_robot_state(self, belief: BeliefState) -> BeliefState:
        """``belief`` with the joint state that follows the last real motion and the base covariance."""
        wanted = self._real.state_stamp - 1e-9
        with self._joints_changed:
            if not self._joints_changed.wait_for(lambda: self._joints_stamp >= wanted, STATE_WAIT):
                self._node.get_logger().warn(
                    f"no /pr2/joint_states after the last motion within {STATE_WAIT:.0f} s; projecting from older ones"
                )
            joints = dict(self._joints)
        return replace(
            belief, joint_positions={**belief.joint_positions, **joints}, robot_covariance=self._covariance()
        )

    def restart_clock(self) -> None:
        """The stand-in's clock starts again at 0 (a scenario reset): forget the stamps of the run before.

        The next goal then waits for the stand-in's reset state, pose and joints alike: pose and
        joints come on separate topics, so the joints alone could arrive first, and the goal
        would plan from the run before's final pose.
        """
        self._real.state_stamp = 0.0
        self._real.runs.forget()
        with self._joints_changed:
            self._joints_stamp = -math.inf
            self._pose_heard = False
