"""Serve any ProcessModules implementation (reality stand-in, projection world) over ROS services.

Every request is checked at the boundary (:mod:`foresight_ros.request_checks`) before the
backend sees it, and no request can end the node: a defect in a backend becomes a
``backend-fault`` answer and a log line with its traceback. A request with ``probe`` set is
answered at once without reaching the backend (see :func:`foresight_ros.process_module_client.call_service`).
"""

from __future__ import annotations

import traceback
import uuid
from collections.abc import Callable
from typing import Any, Protocol

from foresight.failures import PlanFailure
from foresight.geometry import Pose
from foresight.process_modules import Detection, ProcessModules
from foresight_interfaces.msg import MotionOutcome
from foresight_interfaces.srv import Detect, Gripper, LookAt, MoveArm, MoveTorso, Navigate
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from rclpy.qos import qos_profile_services_default
from rclpy.service_introspection import ServiceIntrospectionState

from .channels import Channels
from .conversions import detection_to_msg, pose_to_stamped, seconds_to_stamp
from .process_module_client import BackendUnavailable
from .request_checks import (
    InvalidRequest,
    checked_arm,
    checked_effort,
    checked_gripper_command,
    checked_height,
    checked_name,
    checked_opening,
    checked_point,
    checked_pose,
    checked_waypoints,
)

__all__ = ["BACKEND_FAULT", "INVALID_REQUEST", "PROBE", "Perceiver", "ProcessModuleServer", "new_run_id"]

INVALID_REQUEST = "invalid-request"
BACKEND_FAULT = "backend-fault"
PROBE = "probe"
"""The message of a probe's answer."""


def new_run_id() -> str:
    """A fresh run's id (a backend's fresh start or reset), for ``ProcessModuleServer``'s ``run_id``."""
    return uuid.uuid4().hex[:12]


class Perceiver(Protocol):
    """The perception part of :class:`ProcessModules`."""

    def detect(self, object_type: str) -> list[Detection]:
        """Perceive objects of ``object_type``."""
        ...

    def detect_including_held(self, object_type: str) -> list[Detection]:
        """The same, objects in the robot's grippers included (a look at its own hands)."""
        ...


class ProcessModuleServer:
    """Motion services backed by ``motions`` and/or the detect service backed by ``perception``.

    Every request runs the backend's method; a :class:`PlanFailure` becomes an unsuccessful
    outcome with its kebab-case name. ``clock`` gives the robot's time for durations;
    ``after_request`` runs after each request (e.g. to publish the new robot state) and
    ``state_stamp`` gives the stamp of that published state for the outcome, ``run_id`` the
    backend's run (MotionOutcome.run_id: a client sees a reset or fresh world by its change).
    """

    def __init__(
        self,
        node: Node,
        channels: Channels,
        callback_group: CallbackGroup,
        *,
        motions: ProcessModules | None = None,
        perception: Perceiver | None = None,
        clock: Callable[[], float] | None = None,
        after_request: Callable[[str], None] | None = None,
        state_stamp: Callable[[], float] | None = None,
        run_id: Callable[[], str] | None = None,
    ) -> None:
        self._logger = node.get_logger()
        self._motions = motions
        self._perception = perception
        self._clock = clock
        self._after = after_request
        self._state_stamp = state_stamp
        self._run_id = run_id
        self.requests: dict[str, int] = {}
        services: list[tuple[type, str, Callable[[Any, Any], Any]]] = []
        if motions is not None:
            services += [
                (Navigate, channels.motion_service("navigate"), self._navigate),
                (MoveTorso, channels.motion_service("move_torso"), self._move_torso),
                (LookAt, channels.motion_service("look_at"), self._look_at),
                (MoveArm, channels.motion_service("move_arm"), self._move_arm),
                (Gripper, channels.motion_service("gripper"), self._gripper),
            ]
        if perception is not None:
            services.append((Detect, channels.perception_service("detect"), self._detect))
        self._services = [
            node.create_service(srv_type, name, callback, callback_group=callback_group)
            for srv_type, name, callback in services
        ]
        # Service events on <service>/_service_event let anyone watch who asks what (ros2 service echo).
        for service in self._services:
            service.configure_introspection(
                node.get_clock(), qos_profile_services_default, ServiceIntrospectionState.METADATA
            )

    @property
    def _robot(self) -> ProcessModules:
        assert self._motions is not None
        return self._motions

    @property
    def _perceiver(self) -> Perceiver:
        assert self._perception is not None
        return self._perception

    def _run(
        self,
        name: str,
        request: Any,
        response: Any,
        action: Callable[[], object],
        fill: Callable[[Any, Any], None] | None = None,
    ) -> Any:
        """Run ``action`` as request ``name``; ``fill(response, result)`` adds what it returned.

        A probe (``request.probe``) is answered here: no count, no backend, no ``after_request``
        (which publishes, saves and, paced, waits).
        """
        if request.probe:
            response.outcome = MotionOutcome(success=True, message=PROBE)
            if self._run_id:
                response.outcome.run_id = self._run_id()
            return response
        self.requests[name] = self.requests.get(name, 0) + 1
        start = self._clock() if self._clock else 0.0
        try:
            result = action()
            response.outcome = MotionOutcome(success=True)
        except PlanFailure as failure:
            result = None
            response.outcome = MotionOutcome(success=False, failure_type=failure.name, message=failure.message)
        except ValueError as error:  # bad request content (unknown arm, wrong frame, NaN ...)
            result = None
            response.outcome = MotionOutcome(success=False, failure_type=INVALID_REQUEST, message=str(error))
        except BackendUnavailable as error:  # a backend of this backend is gone: pass the fault on
            result = None
            response.outcome = MotionOutcome(
                success=False, failure_type=BackendUnavailable.failure_type, message=str(error)
            )
        except Exception as error:  # last resort: a defect in the backend must not end the node
            result = None
            self._logger.error(f"{name} request failed in the backend:\n{traceback.format_exc()}")
            response.outcome = MotionOutcome(
                success=False, failure_type=BACKEND_FAULT, message=f"{type(error).__name__}: {error}"[:500]
            )
        if self._clock:
            response.outcome.duration = self._clock() - start
        if self._after:
            self._after(name)
        if self._state_stamp:
            response.outcome.state_stamp = seconds_to_stamp(self._state_stamp())
        if self._run_id:
            response.outcome.run_id = self._run_id()
        if fill is not None and result is not None:
            fill(response, result)
        return response

    def _navigate(self, request: Navigate.Request, response: Navigate.Response) -> Any:
        return self._run(
            "navigate",
            request,
            response,
            lambda: self._robot.navigate(checked_pose(request.goal, "goal")),
            _fill_reached,
        )

    def _move_torso(self, request: MoveTorso.Request, response: MoveTorso.Response) -> Any:
        return self._run(
            "move_torso", request, response, lambda: self._robot.move_torso(checked_height(request.height))
        )

    def _look_at(self, request: LookAt.Request, response: LookAt.Response) -> Any:
        return self._run("look_at", request, response, lambda: self._robot.look_at(checked_point(request.target)))

    def _move_arm(self, request: MoveArm.Request, response: MoveArm.Response) -> Any:
        return self._run("move_arm", request, response, lambda: self._arm_motion(request))

    def _arm_motion(self, request: MoveArm.Request) -> None:
        arm = checked_arm(request.arm)
        if request.configuration == "park":
            self._robot.park_arm(arm)
        elif request.configuration:
            configuration = checked_name(request.configuration, "configuration")
            raise InvalidRequest(f"unknown configuration {configuration!r}; known: park")
        else:
            self._robot.move_arm(arm, checked_waypoints(request.waypoints))

    def _gripper(self, request: Gripper.Request, response: Gripper.Response) -> Any:
        return self._run("gripper", request, response, lambda: self._gripper_motion(request))

    def _gripper_motion(self, request: Gripper.Request) -> None:
        arm = checked_arm(request.arm)
        if checked_gripper_command(request.command) == Gripper.Request.GRIP:
            self._robot.grip(arm, checked_effort(request.effort))
        else:
            self._robot.set_gripper(arm, checked_opening(request.opening))

    def _detect(self, request: Detect.Request, response: Detect.Response) -> Any:
        object_type = request.object_type

        def detect() -> list[Detection]:
            checked = checked_name(object_type, "object_type", empty=True)
            if request.include_held:
                return self._perceiver.detect_including_held(checked)
            return self._perceiver.detect(checked)

        return self._run("detect", request, response, detect, _fill_detections)


def _fill_reached(response: Navigate.Response, reached: Pose) -> None:
    response.reached = pose_to_stamped(reached)


def _fill_detections(response: Detect.Response, detections: list[Detection]) -> None:
    response.detections = [detection_to_msg(d) for d in detections]
