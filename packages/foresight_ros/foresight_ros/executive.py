"""The executive: serves Transport and SetTable by running Foresight plans with projection.

ROS glue only: goals are checked (:mod:`foresight_ros.goals`), one goal runs at a time, each
object is one :func:`~foresight.plans.transporting.transport` in the action's execute thread,
and its outcome becomes an :class:`~foresight_ros.results.ObjectRow`, sent through
:mod:`foresight_ros.conversions`. Motions go to the real channels through
:class:`RosProcessModules`, projection runs to ``projection_world`` workers through
:class:`RosProjection`; the robot's state comes in through :class:`RobotState`, feedback goes
out through :class:`TransportProgress`. The real tree goes out on ``/executive/task_tree``; the
workers publish every projected tree on ``/projection/task_tree``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from foresight.belief import BeliefState, Covariance
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.ids import goal_seed, projection_prefix, real_tree_id
from foresight.knowledge import WorldKnowledge
from foresight.language import TaskCanceled
from foresight.library import PlanLibrary
from foresight.plans import default_library
from foresight.plans.transporting import TransportResult, transport
from foresight.task_tree import TaskTree, leaf_failures
from foresight_interfaces.action import SetTable, Transport
from foresight_interfaces.msg import ProjectionRun
from foresight_interfaces.srv import Reset
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from .action_servers import retaining_action_server
from .channels import (
    EXECUTIVE_RESET_SERVICE,
    REAL,
    RECORDER_NODE,
    SET_TABLE_ACTION,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    TRANSPORT_ACTION,
)
from .conversions import projection_runs_to_msgs, set_table_result_to_msg, transport_result_to_msg
from .executive_config import ExecutiveConfig
from .goals import InvalidGoal, TransportRequest, validate_transport
from .process_module_client import BackendReset, BackendUnavailable, RosProcessModules
from .progress import TransportProgress
from .projection_bounds import ProjectionBounds
from .projection_client import RosProjection
from .recorder_watch import RecorderWatch
from .results import ObjectRow, object_row
from .robot_clock import tree_clock
from .robot_state import RobotState
from .state_recovery import StateRecovery
from .task_tree_publisher import TaskTreePublisher

__all__ = [
    "MAX_SEED",
    "RESET_SERVICE",
    "RESULT_RETENTION",
    "Executive",
]

RESET_SERVICE = EXECUTIVE_RESET_SERVICE
RESULT_RETENTION = 60
"""Seconds of steady time a finished goal's request and result are kept for late clients (rclpy's
default: 900 s of the node's clock)."""
MAX_SEED = 2**31 - 1

BUSY = "executive-busy"
INVALID_GOAL = "invalid-goal"
CANCELED = "canceled"


class Executive:
    """Owns the belief, the backends and the two action servers of one executive node."""

    def __init__(
        self,
        node: Node,
        config: ExecutiveConfig,
        knowledge: WorldKnowledge,
        belief: BeliefHolder | None = None,
        library: PlanLibrary | None = None,
    ) -> None:
        self._node = node
        self._config = config
        self._knowledge = knowledge
        self._library = library or default_library()
        self._library.cost(config.cost_function)  # UnknownName (a ValueError) lists the known ones
        self._belief = belief or BeliefHolder()
        self._belief.set(replace(self._belief.state, robot_covariance=config.robot_covariance()))
        self._goal_lock = threading.Lock()
        self._config_lock = threading.Lock()
        self._goals = 0
        backend_group = ReentrantCallbackGroup()
        self._real = RosProcessModules(node, REAL, config.request_timeout, backend_group)
        self._robot = RobotState(node, self._real, self._belief, self._robot_covariance)
        # Before the first goal plans: what the hands hold, as the robot reports it (after a restart).
        self._recovery = StateRecovery.from_knowledge(node, self._real, self._belief, self._robot, knowledge)
        self._projection = RosProjection(node, config.workers, config.request_timeout, backend_group)
        self._bounds = ProjectionBounds(node, config.request_timeout, backend_group)  # evaluation only
        self._real_events = TaskTreePublisher(node, TASK_TREE_TOPIC, TASK_TREE_SNAPSHOT_TOPIC)
        # Robot time with use_sim_time (the backend's /clock), never behind the last motion's answer.
        self._clock = tree_clock(node, lambda: self._real.state_stamp)
        action_group = ReentrantCallbackGroup()
        self._recorder = RecorderWatch(node, action_group)
        self._recording_session: DiagnosticStatus | None = None
        self._reset_service = node.create_service(Reset, RESET_SERVICE, self._on_reset, callback_group=action_group)
        self._servers = [
            retaining_action_server(node, action, name, execute, group=action_group, retention=RESULT_RETENTION)
            for action, name, execute in (
                (Transport, TRANSPORT_ACTION, self._execute_transport),
                (SetTable, SET_TABLE_ACTION, self._execute_set_table),
            )
        ]

    @property
    def robot(self) -> RobotState:
        """The robot's state as the executive hears it (base pose into the belief, latest joints)."""
        return self._robot

    @property
    def config(self) -> ExecutiveConfig:
        """The parameters in force (a goal reads them when it starts an object's transport)."""
        return self._config

    def reconfigure(self, **changes: Any) -> None:
        """Change parameters at run time (``ros2 param set``): from the next transport on;
        ``request_timeout`` from the next request on."""
        with self._config_lock:
            self._config = replace(self._config, **changes)
        if "request_timeout" in changes:
            self._real.timeout = self._projection.timeout = self._config.request_timeout

    def _robot_covariance(self) -> Covariance:
        return self._config.robot_covariance()  # the config is replaced on a reset

    def destroy(self) -> None:
        """Destroy the action servers and backends."""
        for server in self._servers:
            server.destroy()
        self._node.destroy_service(self._reset_service)
        self._real.destroy()

    # --- scenario runs -------------------------------------------------------------------
    def _on_reset(self, request: Reset.Request, response: Reset.Response) -> Reset.Response:
        response.success, response.message = self.reset(request)
        if not response.success:
            self._node.get_logger().warn(f"reset refused: {response.message}")
        return response

    def reset(self, request: Reset.Request) -> tuple[bool, str]:
        """Start a new scenario run: forget the belief and the goal count, take ``request.seed``.

        The robot's pose and joints are kept until the stand-in's reset state arrives, which the
        next goal waits for (at most ``request_timeout``); refused while a goal runs or for
        another scenario than the node's.
        """
        if request.scenario and request.scenario != self._config.scenario:
            return (
                False,
                f"the executive's semantic map is {self._config.scenario!r}; restart it for {request.scenario!r}",
            )
        if not 0 <= request.seed <= MAX_SEED:
            return False, f"seed must be 0..{MAX_SEED}, not {request.seed}"
        if not self._goal_lock.acquire(blocking=False):
            return False, "a goal is running"
        try:
            with self._config_lock:
                self._config = replace(self._config, seed=int(request.seed))
            self._goals = 0
            state = self._belief.state
            self._belief.reset(
                BeliefState(
                    robot_pose=state.robot_pose,
                    joint_positions=state.joint_positions,
                    robot_covariance=self._config.robot_covariance(),
                )
            )
            self._robot.restart_clock()
        finally:
            self._goal_lock.release()
        return True, f"reset: seed {request.seed}"

    # --- goals ---------------------------------------------------------------------------
    def _execute_transport(self, handle: Any) -> Transport.Result:
        if not self._goal_lock.acquire(blocking=False):
            handle.abort()
            return Transport.Result(success=False, failure_type=BUSY, message="another goal is running")
        try:
            try:
                request = self._validate(handle.request)
            except InvalidGoal as error:
                self._node.get_logger().warn(f"transport goal rejected: {error}")
                handle.abort()
                return Transport.Result(success=False, failure_type=INVALID_GOAL, message=str(error))
            tree = self._new_tree()
            self._robot.begin_goal(self._config.request_timeout)
            row, runs = self._transport(request, tree, handle, feedback=handle.publish_feedback)
            self._finish(handle, row.success, row.failure_type == CANCELED)
            recording = self._named_recording() if row.failure_type not in _UNFINISHED else ""
            return transport_result_to_msg(row, runs, tree_id=tree.tree_id, recording=recording)
        finally:
            self._goal_lock.release()

    def _execute_set_table(self, handle: Any) -> SetTable.Result:
        if not self._goal_lock.acquire(blocking=False):
            handle.abort()
            return SetTable.Result(success=False, message=f"{BUSY}: another goal is running")
        try:
            steps = self._config.set_table.steps(list(handle.request.object_types))
            started = time.monotonic()
            rows: list[ObjectRow] = []
            tree = self._new_tree()
            self._robot.begin_goal(self._config.request_timeout)
            for index, (object_type, target) in enumerate(steps):
                goal = Transport.Goal(object_type=object_type, target_location=target)
                goal.projection_runs = handle.request.projection_runs
                goal.projection_rule = handle.request.projection_rule
                goal.belief_samples = handle.request.belief_samples
                goal.reprojections = handle.request.reprojections
                goal.bound = handle.request.bound
                goal.fallback = handle.request.fallback

                def forward(f: Transport.Feedback, i: int = index, o: str = object_type) -> None:
                    handle.publish_feedback(
                        SetTable.Feedback(
                            object_type=o, index=i, total=len(steps), task_path=f.task_path, status=f.status
                        )
                    )

                try:
                    request = self._validate(goal)
                except InvalidGoal as error:
                    rows.append(ObjectRow(object_type, False, 0, failure_type=INVALID_GOAL, message=str(error)))
                    continue
                row, _ = self._transport(request, tree, handle, forward)
                rows.append(row)
                if row.failure_type in _UNFINISHED:
                    break
            success = len(rows) == len(steps) and all(r.success for r in rows)
            self._finish(handle, success, any(r.failure_type == CANCELED for r in rows))
            return set_table_result_to_msg(
                rows,
                success=success,
                message="table set" if success else _not_delivered(rows, steps),
                wall_time=time.monotonic() - started,
                recording=self._named_recording(),
            )
        finally:
            self._goal_lock.release()

    def _validate(self, goal: Any) -> TransportRequest:
        request = validate_transport(
            goal,
            self._knowledge.object_types(),
            self._knowledge.location_names(),
            self._knowledge.grasps,
            self._config.surfaces,
        )
        self._bounds.check(request.bound)
        return request

    def _new_tree(self) -> TaskTree:
        recording, timeout = self._config.recording, self._config.request_timeout
        if recording and not self._real_events.wait_for_subscriber(RECORDER_NODE, timeout):
            self._node.get_logger().warn(
                f"the recorder of {recording} is not subscribed to {TASK_TREE_TOPIC} after {timeout:g} s;"
                " the recording may miss this goal's first events"
            )
        # The recorder's status is latched: right after its discovery it may still be on its way.
        self._recording_session = self._recorder.session(recording, timeout=min(timeout, 2.0)) if recording else None
        self._goals += 1
        self._projection.new_goal()  # every worker's ghosts of the last goal go
        tree = TaskTree(real_tree_id(self._goals), self._clock)
        tree.add_listener(self._real_events)
        return tree

    def _named_recording(self) -> str:
        """The ``recording`` a result names: only if the recorder wrote it through the whole goal
        (writing at its start, and still the same session writing at its end)."""
        recording, before = self._config.recording, self._recording_session
        if not recording or before is None or self._recorder.session(recording) != before:
            return ""
        return recording

    @staticmethod
    def _finish(handle: Any, success: bool, canceled: bool) -> None:
        if canceled and handle.is_cancel_requested:
            handle.canceled()
        elif success:
            handle.succeed()
        else:
            handle.abort()

    def _transport(
        self, request: TransportRequest, tree: TaskTree, handle: Any, feedback: Callable[[Transport.Feedback], None]
    ) -> tuple[ObjectRow, list[ProjectionRun]]:
        """Run the transport plan for one object; every outcome becomes a row, nothing escapes."""
        runs = self._config.projection_runs if request.projection_runs is None else request.projection_runs
        samples = self._config.belief_samples if request.belief_samples is None else request.belief_samples
        # At most K x M runs per projection (fewer when nominal runs fail; more with re-projections).
        progress = TransportProgress(runs * samples, feedback)
        # a goal right after start-up must not plan from a default pose
        self._robot.wait_for_state(self._config.request_timeout)
        remove = tree.add_listener(progress.on_real_event)
        robot_time = self._real.robot_time
        # A projection starts from the belief with the robot's latest joints, or (a bound) from ground truth.
        bounds = {"belief_source": self._robot.with_robot_state, **self._bounds.settings(request.bound)}
        ctx = PlanContext(
            PlanDependencies(self._real, self._knowledge, self._library, candidate_order=self._config.candidate_order),
            belief=self._belief,
            tree=tree,
            seed=goal_seed(self._config.seed, self._goals, len(tree.roots)),
            cancel=lambda: bool(handle.is_cancel_requested),
            projection=ProjectionSettings(
                backend=self._projection if runs > 0 else None,
                runs=runs,
                rule=request.projection_rule or self._config.projection_rule,
                belief_samples=samples,
                reprojections=self._config.reprojections if request.reprojections is None else request.reprojections,
                fallback=request.fallback or self._config.projection_fallback,
                cost_function=self._config.cost_function,
                tree_prefix=projection_prefix(tree.tree_id, len(tree.roots)),
                on_run_done=progress.on_projection_done,
                **bounds,
            ),
        )
        # A call waiting for a hung backend or worker ends within CANCEL_POLL of a cancel.
        self._real.cancel = self._projection.cancel = ctx.canceled
        try:
            result = transport(
                ctx,
                request.object_type,
                search_location=request.search_location,
                target_location=request.target_location,
                target_pose=request.target_pose,
                arm=request.arm,
                grasp=request.grasp,
            )
        except TaskCanceled:
            return ObjectRow(request.object_type, False, 0, failure_type=CANCELED, message="canceled"), []
        except BackendUnavailable as error:
            self._node.get_logger().error(str(error))
            return ObjectRow(request.object_type, False, 0, failure_type=error.failure_type, message=str(error)), []
        finally:
            remove()
            self._real.cancel = self._projection.cancel = None
        row = object_row(
            request.object_type,
            result,
            failure_types=leaf_failures(tree, result.task_path),
            execution_time=self._real.robot_time - robot_time,
            message=("delivered" if result.failure is None else result.failure.message) + _projection_note(result),
        )
        return row, projection_runs_to_msgs(result)


_UNFINISHED = (CANCELED, BackendUnavailable.failure_type, BackendReset.failure_type)
"""Failure types of a transport the executive could not finish: SetTable stops, no recording is named."""


def _not_delivered(rows: Sequence[ObjectRow], steps: Sequence[tuple[str, str]]) -> str:
    """What a SetTable result says it did not deliver: each failed entry, an invalid one with its reason
    (an empty name shown as ``''``), and the entries it never got to."""
    failed = [
        f"{r.object_type or repr(r.object_type)} ({INVALID_GOAL}: {r.message})"
        if r.failure_type == INVALID_GOAL
        else r.object_type
        for r in rows
        if not r.success
    ]
    skipped = [t or repr(t) for t, _ in steps[len(rows) :]]
    unattempted = f"; not attempted: {', '.join(skipped)}" if skipped else ""
    return f"not delivered: {', '.join(failed) or 'none attempted'}{unattempted}"


def _projection_note(result: TransportResult) -> str:
    """What the result says when the projection could not be made (no healthy worker)."""
    unavailable = "" if result.projection is None else result.projection.unavailable
    return f" (without projection: {unavailable})" if unavailable else ""
