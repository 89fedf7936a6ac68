"""``ros2 run foresight_ros pr2_motion``: the real-side motion backend, driving the reality stand-in.

Serves /pr2/{navigate,move_torso,look_at,move_arm,gripper} and publishes /pr2/joint_states,
/pr2/base_pose, the odometry ``odom → base_footprint`` (:func:`foresight_ros.frames.odometry`:
exact, in a frame at the true map's place) on /tf and as nav_msgs/Odometry on /pr2/odom, and /clock
(the simulated robot clock). It alone moves the stand-in's ground truth, which it shares only with
the perception stub: on /reality/get_ground_truth (asked at every detection, so perception never
sees a stale state; with the localization estimate and the true furniture poses) and, for recorders
and tests, on the latched topic /reality/ground_truth after every motion, and as a scene
(``/reality/scene``, parameter ``reality_scene``) with the robot model latched on
``/pr2/robot_description``. Its clock is the robot's: a detection's robot time passes on it too
(the perception stub asks for the truth with the detection's duration). The joint names on
/pr2/joint_states are the URDF's (each gripper gap as its two finger joints). /pr2/base_pose and
Navigate's reached pose are the localization estimate, never the truth. /reality/reset starts a new
scenario run without a restart: the true world of (scenario, layout seed, seed, reality), the clock
back to 0. Swapping in a real PR2 means another node serving the same /pr2 interfaces; the
executive does not change.

A real kitchen does not reset when its driver restarts: with ``state_file`` the node writes the
whole true world (:mod:`foresight_world.world_state`) after every motion and reset and restores
it at start, so a restarted node goes on in the same world, run and clock. Every run has an id,
new at a fresh start or a reset, kept by a restore: it is in every answer (MotionOutcome.run_id)
and latched on ``/reality/run``, so a client sees a world that changed under it. Like a real
PR2's gripper controller, the finger joints on /pr2/joint_states carry an effort: the commanded
one while the fingers are stalled on an object, 0 otherwise.

/reality/get_state answers the whole true world as JSON (:func:`foresight_world.reality_history.copy_to_data`:
the state now and every engine call since the run began); reading it changes nothing, publishes
nothing. A node started with ``replica`` (a copy of reality for evaluation, in its own namespace)
also serves /reality/set_state, which makes its world an exact copy of such an answer's (the same
motions then draw the same noise and fail alike) under a run id of its own, new at every copy. A
real robot's backend never takes a foreign world: without ``replica`` there is no set_state.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

from foresight.belief import ARMS
from foresight_interfaces.msg import BeliefState as BeliefStateMsg
from foresight_interfaces.srv import BackendState, GroundTruth, Reset
from foresight_world import pr2
from foresight_world.mismatch import DEFAULT_REALITY, REALITY_MODES
from foresight_world.reality import RealityEngine, RealityModel, build_reality, build_world, reality_model
from foresight_world.reality_history import MOTIONS, RealityHistory, copy_from_data, copy_into, copy_to_data
from foresight_world.world_state import RunIdentity, capture, load, restore, save
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header, String

from ..channels import (
    BASE_POSE_TOPIC,
    CLOCK_TOPIC,
    GROUND_TRUTH_SERVICE,
    GROUND_TRUTH_TOPIC,
    JOINT_STATES_TOPIC,
    LATCHED,
    ODOMETRY_TOPIC,
    REAL,
    REALITY_GET_STATE_SERVICE,
    REALITY_RESET_SERVICE,
    REALITY_RUN_TOPIC,
    REALITY_SET_STATE_SERVICE,
    ROBOT_STATE_QOS,
)
from ..conversions import belief_to_msg, furniture_to_msgs, pose_to_msg, pose_to_stamped, seconds_to_stamp
from ..frames import BASE_FRAME, odometry
from ..latched_publisher import LatchedPublisher
from ..parameters import declare
from ..process_module_server import ProcessModuleServer, new_run_id
from ..runtime import run_node
from ..scenes import RealityScene
from ..tf_messages import TfPublisher, odometry_message

__all__ = [
    "GROUND_TRUTH_SERVICE",
    "GROUND_TRUTH_TOPIC",
    "LATCHED",
    "MAX_OBSERVATION",
    "REALITY_RESET_SERVICE",
    "REALITY_RUN_TOPIC",
    "SEED_RANGE",
    "Pr2MotionNode",
    "check_reset",
    "main",
]

SEED_RANGE = (0, 2**31 - 1)
REALITY_DESCRIPTION = f"How reality differs from the robot's model: {', '.join(REALITY_MODES)}"
MAX_OBSERVATION = 60.0
"""Longest robot time, s, one observation may ask the clock to pass (GroundTruth.duration)."""


class _Gripping:
    """The engine's process modules, remembering the effort each gripper last closed with.

    A real gripper controller reports the effort it holds while its fingers are stalled on an
    object; the stand-in reports the commanded one (:meth:`Pr2MotionNode._finger_efforts`).
    Every motion goes through ``history`` (what a copy of this world is made from).
    """

    def __init__(self, reality: RealityEngine, efforts: dict[str, float]) -> None:
        self._reality = reality
        self.efforts = efforts
        self.history = RealityHistory()

    def __getattr__(self, name: str) -> Any:
        if name in MOTIONS:
            return lambda *args: self.history.call(self._reality, name, *args)
        return getattr(self._reality, name)

    def grip(self, arm: str, effort: float) -> None:
        self.efforts[arm] = float(effort)
        self.history.call(self._reality, "grip", arm, effort)


class Pr2MotionNode(Node):
    """The PR2 motion backend over the reality stand-in."""

    def __init__(self) -> None:
        super().__init__("pr2_motion")
        self._scenario = declare(
            self, "scenario", "breakfast", "Scenario name or YAML path (the stand-in's ground truth)"
        )
        seed = declare(self, "seed", 0, "Seed of the stand-in's noise and map error", int_range=SEED_RANGE)
        self._mode = declare(self, "reality", DEFAULT_REALITY, REALITY_DESCRIPTION)
        layout_seed = declare(
            self,
            "layout_seed",
            -1,
            "-1: the scenario's own layout, else its random layout of this seed",
            int_range=(-1, SEED_RANGE[1]),
        )
        self._rtf = declare(
            self, "real_time_factor", 0.0, "0 = as fast as possible, 1 = the robot's own pace", float_range=(0.0, 100.0)
        )
        state_file = declare(
            self,
            "state_file",
            "",
            "File the true world is kept in after every motion and restored from at start; empty: none (a fresh world)",
        )
        self._replica = declare(
            self,
            "replica",
            False,
            "A replica of reality (for evaluation): serve reality/set_state, which replaces the whole world",
        )
        self._state_file = Path(state_file) if state_file else None
        self._save_failed = False
        saved = load(self._state_file) if self._state_file is not None and self._state_file.exists() else None
        if saved is not None:  # the world the robot is in, whatever this start's parameters say
            self._identity = saved.identity
            # A reset that names no scenario or reality keeps the restored run's, not the parameters'.
            self._scenario, self._mode = saved.identity.scenario, saved.identity.reality
        else:
            self._identity = RunIdentity(self._scenario, layout_seed, seed, self._mode, new_run_id())
        i = self._identity
        self._reality = build_reality(i.scenario, i.seed, i.reality, layout_seed=i.layout_seed)
        self._efforts: dict[str, float] = {}
        self._motions = _Gripping(self._reality, self._efforts)
        if saved is not None:
            restore(self._reality, saved)
            self._efforts.update({str(a): float(e) for a, e in saved.extra.get("grip_efforts", {}).items()})
            self._motions.history = RealityHistory(base=saved)  # this run goes on from the restored world
        self._mirrored: tuple[RunIdentity, RealityHistory] | None = None
        """A replica's last copy (the run and its history) while it has not moved since."""
        self._run_publisher = self.create_publisher(String, REALITY_RUN_TOPIC, LATCHED)
        self._joints = self.create_publisher(JointState, JOINT_STATES_TOPIC, ROBOT_STATE_QOS)
        self._base = self.create_publisher(PoseStamped, BASE_POSE_TOPIC, ROBOT_STATE_QOS)
        self._truth = LatchedPublisher(self, BeliefStateMsg, GROUND_TRUTH_TOPIC)  # built for subscribers only
        self._clock_publisher = self.create_publisher(Clock, CLOCK_TOPIC, 10)
        self._odometry_tf = TfPublisher(self)
        self._odometry = self.create_publisher(Odometry, ODOMETRY_TOPIC, ROBOT_STATE_QOS)
        self._scene = RealityScene(
            self, enabled=declare(self, "reality_scene", True, "Publish the true robot, furniture and objects")
        )
        group = MutuallyExclusiveCallbackGroup()
        self._server = ProcessModuleServer(
            self,
            REAL,
            group,
            motions=cast(Any, self._motions),
            clock=self._reality.clock.now,
            after_request=self._after_motion,
            state_stamp=self._reality.clock.now,
            run_id=lambda: self._identity.run_id,
        )
        # Same group as the motions: the answer is always the state between two motions, and a
        # reset never lands in the middle of one.
        self.create_service(GroundTruth, GROUND_TRUTH_SERVICE, self._ground_truth, callback_group=group)
        self.create_service(Reset, REALITY_RESET_SERVICE, self._reset, callback_group=group)
        self.create_service(BackendState, REALITY_GET_STATE_SERVICE, self._get_state, callback_group=group)
        if self._replica:
            self.create_service(BackendState, REALITY_SET_STATE_SERVICE, self._set_state, callback_group=group)
        self._published_at = self._reality.clock.now()
        self._publish_state()
        self._run_publisher.publish(String(data=i.run_id))
        how = f"restored from {self._state_file}" if saved is not None else "a fresh world"
        self.get_logger().info(
            f"pr2_motion ready on {REAL.motion}/ (scenario {i.scenario}, layout {i.layout_seed}, seed {i.seed}, "
            f"reality {i.reality}; run {i.run_id}, {how}, clock {self._reality.clock.now():.1f} s)"
        )

    def _after_motion(self, _name: str) -> None:
        self._mirrored = None
        if self._rtf > 0.0:  # pace the simulated robot like a real one
            time.sleep((self._reality.clock.now() - self._published_at) / self._rtf)
        self._published_at = self._reality.clock.now()
        self._publish_state()

    def _ground_truth(self, request: GroundTruth.Request, response: GroundTruth.Response) -> GroundTruth.Response:
        if request.duration != 0.0:  # an observation's robot time passes on the one clock
            if math.isfinite(request.duration) and 0.0 < request.duration <= MAX_OBSERVATION:
                self._motions.history.advance(self._reality, request.duration)
                self._after_motion("ground_truth")
            else:
                self.get_logger().warning(f"ground truth: duration {request.duration} s ignored (0..{MAX_OBSERVATION})")
        response.truth = belief_to_msg(self._reality.world.ground_truth(), self._reality.clock.now())
        response.estimated_robot_pose = pose_to_msg(self._reality.estimate)
        response.furniture = furniture_to_msgs(self._reality.world.furniture_poses())
        return response

    def _reset(self, request: Reset.Request, response: Reset.Response) -> Reset.Response:
        """A new run: the true world of the request, the clock at 0, the new state published at once."""
        try:
            model = check_reset(request, self._mode)
            world = build_world(request.scenario or self._scenario, request.seed, model, request.layout_seed)
        except Exception as error:  # whatever fails (bad request, layout not possible), the old run stays
            response.success, response.message = False, f"reset refused: {error}"
            self.get_logger().warning(response.message)
            return response
        old = self._reality.world
        self._reality.restart(world, request.seed, model)
        old.close()
        self._efforts.clear()
        self._motions.history = RealityHistory()
        self._mirrored = None
        scenario = request.scenario or self._scenario
        self._identity = RunIdentity(scenario, request.layout_seed, request.seed, model.name, new_run_id())
        self._published_at = self._reality.clock.now()
        self._publish_state()
        self._run_publisher.publish(String(data=self._identity.run_id))
        response.success = True
        response.message = (
            f"reality reset: scenario {request.scenario or self._scenario}, layout {request.layout_seed}, "
            f"seed {request.seed}, reality {model.name}"
        )
        self.get_logger().info(response.message)
        return response

    def _extra(self) -> dict[str, object]:
        return {"grip_efforts": dict(self._efforts)}

    def _get_state(self, _request: BackendState.Request, response: BackendState.Response) -> BackendState.Response:
        """The whole true world and how it came to be, as JSON; nothing moves, nothing is published."""
        state = capture(self._reality, self._identity, self._extra())
        response.state_json = json.dumps(copy_to_data(state, self._motions.history))
        response.success, response.message = True, f"run {self._identity.run_id} at {state.clock:.3f} s"
        return response

    def _set_state(self, request: BackendState.Request, response: BackendState.Response) -> BackendState.Response:
        """A replica only: become an exact copy of the stand-in whose get_state answer ``request`` carries."""
        try:
            state, history = copy_from_data(json.loads(request.state_json))
            copy_into(self._reality, state, history, self._mirrored)
        except Exception as error:  # a refused or failed copy leaves no world to trust: a new run id says so
            self._mirrored = None
            self._identity = replace(self._identity, run_id=new_run_id())
            self._run_publisher.publish(String(data=self._identity.run_id))
            response.success, response.message = False, f"copy refused: {type(error).__name__}: {error}"
            self.get_logger().warning(response.message)
            return response
        self._efforts.clear()
        self._efforts.update({str(a): float(e) for a, e in state.extra.get("grip_efforts", {}).items()})
        self._motions.history = RealityHistory(history.base, list(history.entries))
        self._scenario, self._mode = state.identity.scenario, state.identity.reality
        self._identity = replace(state.identity, run_id=new_run_id())
        self._published_at = self._reality.clock.now()
        self._publish_state()
        self._mirrored = (state.identity, RealityHistory(history.base, list(history.entries)))
        self._run_publisher.publish(String(data=self._identity.run_id))
        response.success = True
        response.message = f"copy of run {state.identity.run_id} at {state.clock:.3f} s as run {self._identity.run_id}"
        return response

    def _finger_efforts(self) -> dict[str, float]:
        """The effort on each finger joint: the gripper's commanded one while it is stalled on an object."""
        held = self._reality.world.held
        out: dict[str, float] = {}
        for arm in ARMS:
            effort = self._efforts.get(arm, 0.0) if arm in held else 0.0
            out.update(dict.fromkeys(pr2.finger_joints(arm), effort))
        return out

    def _publish_state(self) -> None:
        now = self._reality.clock.now()
        truth = self._reality.world.ground_truth()
        stamp = seconds_to_stamp(now)
        joints = sorted(pr2.urdf_joint_positions(truth.joint_positions).items())
        efforts = self._finger_efforts()
        self._joints.publish(
            JointState(
                name=[n for n, _ in joints],
                position=[float(v) for _, v in joints],
                effort=[efforts.get(n, 0.0) for n, _ in joints],
                header=Header(stamp=stamp),  # joint positions have no frame (ROS leaves it empty)
            )
        )
        odom = odometry(self._reality.world.base_pose())
        self._odometry_tf.publish([(BASE_FRAME, odom)], stamp)
        self._odometry.publish(odometry_message(odom, BASE_FRAME, stamp))
        base = pose_to_stamped(self._reality.estimate)  # what localization says, not the truth
        base.header.stamp = stamp
        self._base.publish(base)
        self._truth.publish(lambda: belief_to_msg(truth, now))
        self._clock_publisher.publish(Clock(clock=stamp))
        world = self._reality.world
        self._scene.publish(world.scenario, truth, world.furniture_poses(), now)
        self._save()

    def _save(self) -> None:
        """Keep the true world in the state file (after every motion and reset: a crash loses nothing)."""
        if self._state_file is None:
            return
        try:
            save(self._state_file, capture(self._reality, self._identity, self._extra()))
        except OSError as error:  # a full disk must not end the robot's driver mid-motion
            if not self._save_failed:
                self.get_logger().error(
                    f"cannot write the state file {self._state_file}: {error}; a restart will not keep the world"
                )
            self._save_failed = True
        else:
            if self._save_failed:
                self.get_logger().info(f"the state file {self._state_file} is written again")
            self._save_failed = False

    def destroy_node(self) -> None:
        """Release the world."""
        self._reality.world.close()
        super().destroy_node()


def check_reset(request: Reset.Request, default_mode: str) -> RealityModel:
    """The reality model of a reset request; raises ValueError for a bad seed or reality."""
    lo, hi = SEED_RANGE
    if not lo <= request.seed <= hi:
        raise ValueError(f"seed {request.seed} is outside [{lo}, {hi}]")
    if not -1 <= request.layout_seed <= hi:
        raise ValueError(f"layout seed {request.layout_seed} is outside [-1, {hi}]")
    return reality_model(request.reality or default_mode)


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    # One thread: every service is in one mutually exclusive group anyway (8 % faster benchmark).
    return run_node(Pr2MotionNode, args, threads=1)


if __name__ == "__main__":
    sys.exit(main())
