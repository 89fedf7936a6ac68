"""Process modules over ROS services: how the executive's plans reach a robot, real or projected.

Every answer names its backend's run (MotionOutcome.run_id). :class:`RunWatch` keeps the run each
backend was in when the goal began: an answer from another run means the world (or perception)
was reset or started afresh under the goal, and the call raises :class:`BackendReset` instead of
letting the goal go on from a belief about a world that is gone.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from foresight.failures import failure_from_name
from foresight.geometry import Pose
from foresight.language import TaskCanceled
from foresight.process_modules import Detection
from foresight_interfaces.msg import MotionOutcome
from foresight_interfaces.srv import Detect, Gripper, LookAt, MoveArm, MoveTorso, Navigate
from rclpy.callback_groups import CallbackGroup
from rclpy.client import Client
from rclpy.node import Node

from .channels import Channels
from .conversions import detection_from_msg, pose_from_stamped, pose_to_point_stamped, pose_to_stamped, stamp_to_seconds

__all__ = [
    "CANCEL_POLL",
    "MOTION",
    "PERCEPTION",
    "PROBE_INTERVAL",
    "BackendReset",
    "BackendUnavailable",
    "RosProcessModules",
    "RunWatch",
    "call_service",
]

CANCEL_POLL = 0.1
"""Seconds between checks of the cancellation while a call waits for its answer."""
PROBE_INTERVAL = 0.25
"""Seconds between probes while a server does not answer them (see :func:`call_service`)."""


class BackendUnavailable(RuntimeError):
    """A motion or perception service did not answer in time: a fault, not a plan failure."""

    failure_type = "backend-unavailable"


class BackendReset(BackendUnavailable):
    """A backend answered from another run than the goal's: its world was reset or started afresh."""

    failure_type = "backend-reset"


MOTION = "motion"
PERCEPTION = "perception"


class RunWatch:
    """The run each backend (:data:`MOTION`, :data:`PERCEPTION`) is in, as the executive's belief knows it.

    ``on_world_change`` runs when the motion backend's world is another than the belief is about
    (a reset or fresh start): the belief's objects and holdings are then stale.
    """

    def __init__(self, on_world_change: Callable[[], None] | None = None) -> None:
        self._lock = threading.Lock()
        self._known: dict[str, str] = {}
        self._announced: dict[str, str] = {}
        self._changed: set[str] = set()
        self._answered: set[str] = set()
        """The backends that answered the running goal: it relies on their runs."""
        self.on_world_change = on_world_change

    def announced(self, backend: str, run_id: str) -> None:
        """A backend says which run it is in (its latched run topic): a change is noted for the next answer.

        So a reset of a backend the rest of the goal does not ask (perception after the last
        detection) still ends the goal at its next answer of any backend.
        """
        with self._lock:
            self._announced[backend] = run_id
            if backend in self._known and self._known[backend] != run_id:
                self._changed.add(backend)

    def begin_goal(self) -> None:
        """Before a goal plans: a backend that announced another run between goals is taken as it is now.

        The first answer then tells its run; a changed motion world clears the belief first.
        """
        changed = False
        with self._lock:
            self._changed.clear()
            self._answered.clear()
            for backend, run in self._announced.items():
                if backend in self._known and self._known[backend] != run:
                    del self._known[backend]
                    changed = changed or backend == MOTION
        if changed and self.on_world_change is not None:
            self.on_world_change()

    def check(self, backend: str, run_id: str, service: str) -> None:
        """An answer of ``backend`` from run ``run_id``; raises :class:`BackendReset` if a run changed
        that the goal relied on: a backend that had answered this goal before.

        A change of a backend the goal has not heard from yet (an announcement that came late, a
        perception restarted before the goal's first detection) touches nothing the goal decided:
        the goal goes on in the new run (a new motion world clears the belief first).
        """
        with self._lock:
            known = self._known.setdefault(backend, run_id) if run_id else ""
            if known != run_id:
                self._known[backend] = run_id
                self._changed.add(backend)
            changed, self._changed = sorted(self._changed), set()
            relied_on = [b for b in changed if b in self._answered]
            self._answered.add(backend)
            for b in changed:  # the new run is the one the next goal works in
                if b != backend:
                    self._known[b] = self._announced.get(b, self._known.get(b, ""))
        if not changed:
            return
        if MOTION in changed and self.on_world_change is not None:
            self.on_world_change()
        if not relied_on:
            return
        what = " and ".join(
            "the world was reset or started afresh" if b == MOTION else "perception was reset or restarted"
            for b in relied_on
        )
        if backend in relied_on and known != run_id:
            raise BackendReset(f"{service} answered from run {run_id}, not the goal's {known}: {what} during the goal")
        raise BackendReset(f"{what} during the goal (announced while {service} was being called)")

    def forget(self) -> None:
        """A new scenario run (the executive's reset): the next answers tell the runs."""
        with self._lock:
            self._known.clear()
            self._changed.clear()


class RosProcessModules:
    """:class:`foresight.process_modules.ProcessModules` over the services of one set of channels.

    Calls block the calling (plan) thread on an event while the node's executor spins in
    other threads; every wait is bounded by ``timeout`` seconds.
    """

    def __init__(self, node: Node, channels: Channels, timeout: float, callback_group: CallbackGroup) -> None:
        self._node = node
        self.channels = channels
        self.timeout = timeout
        """Seconds a backend may take to answer a request (settable at run time)."""
        self._clients: dict[str, Client] = {}
        specs: dict[str, tuple[type, str]] = {
            "navigate": (Navigate, channels.motion_service("navigate")),
            "move_torso": (MoveTorso, channels.motion_service("move_torso")),
            "look_at": (LookAt, channels.motion_service("look_at")),
            "move_arm": (MoveArm, channels.motion_service("move_arm")),
            "gripper": (Gripper, channels.motion_service("gripper")),
            "detect": (Detect, channels.perception_service("detect")),
        }
        for key, (srv_type, name) in specs.items():
            self._clients[key] = node.create_client(srv_type, name, callback_group=callback_group)
        self.requests = 0
        """Requests sent so far (for tests and statistics)."""
        self.robot_time = 0.0
        """Sum of the motion durations the backend reported, seconds of robot time."""
        self.state_stamp = 0.0
        """Robot-state stamp the backend reported after the last motion (0: none); see MotionOutcome."""
        self.cancel: Callable[[], bool] | None = None
        """The running goal's cancellation check: a waiting call ends with TaskCanceled when it says stop."""
        self.runs = RunWatch()
        """The backends' runs the belief is about (see :class:`RunWatch`)."""

    def destroy(self) -> None:
        """Destroy the service clients."""
        for client in self._clients.values():
            self._node.destroy_client(client)
        self._clients.clear()

    def _call(self, key: str, request: Any) -> Any:
        self.requests += 1
        client = self._clients[key]
        srv_type: Any = client.srv_type
        probe = srv_type.Request(probe=True)
        response = call_service(client, request, self.timeout, cancel=self.cancel, probe=probe)
        self.robot_time += response.outcome.duration
        # The latest, not the largest: a backend that restarted (or was reset) starts its clock at 0
        # again. Perception publishes no robot state: its answers carry no stamp and change nothing.
        stamp = stamp_to_seconds(response.outcome.state_stamp)
        if stamp > 0.0:
            self.state_stamp = stamp
        backend = PERCEPTION if key == "detect" else MOTION
        self.runs.check(backend, response.outcome.run_id, self._clients[key].service_name)
        _raise_on_failure(response.outcome)
        return response

    def navigate(self, pose: Pose) -> Pose:
        """Drive the base to ``pose``; where it arrived."""
        response = self._call("navigate", Navigate.Request(goal=pose_to_stamped(pose)))
        return pose_from_stamped(response.reached) if response.reached.header.frame_id else pose

    def move_torso(self, height: float) -> None:
        """Move the torso to ``height`` m."""
        self._call("move_torso", MoveTorso.Request(height=float(height)))

    def look_at(self, target: Pose) -> None:
        """Point the head at ``target``."""
        self._call("look_at", LookAt.Request(target=pose_to_point_stamped(target)))

    def detect(self, object_type: str) -> list[Detection]:
        """Perceive objects of ``object_type``."""
        response = self._call("detect", Detect.Request(object_type=object_type))
        return [detection_from_msg(d) for d in response.detections]

    def detect_including_held(self, object_type: str = "") -> list[Detection]:
        """Perceive objects of ``object_type`` (``""``: all), those in the grippers included."""
        response = self._call("detect", Detect.Request(object_type=object_type, include_held=True))
        return [detection_from_msg(d) for d in response.detections]

    def park_arm(self, arm: str) -> None:
        """Tuck ``arm``."""
        self._call("move_arm", MoveArm.Request(arm=arm, configuration="park"))

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Move ``arm``'s tool frame through ``waypoints``."""
        self._call("move_arm", MoveArm.Request(arm=arm, waypoints=[pose_to_stamped(p) for p in waypoints]))

    def set_gripper(self, arm: str, opening: float) -> None:
        """Open ``arm``'s gripper to ``opening`` m."""
        self._call("gripper", Gripper.Request(arm=arm, command=Gripper.Request.OPEN, opening=float(opening)))

    def grip(self, arm: str, effort: float) -> None:
        """Close ``arm``'s gripper with ``effort``."""
        self._call("gripper", Gripper.Request(arm=arm, command=Gripper.Request.GRIP, effort=float(effort)))


def call_service(
    client: Client,
    request: Any,
    timeout: float,
    cancel: Callable[[], bool] | None = None,
    probe: Any | None = None,
) -> Any:
    """Call a service from a thread other than the executor's; every wait is bounded by ``timeout``.

    With ``probe`` (a request the server answers without any effect: ``probe`` set in the motion
    and detection services, a ground-truth read of duration 0), probes go out every
    :data:`PROBE_INTERVAL` s until one is answered (within ``timeout``), and only then is
    ``request`` sent, once. Why: after a server restarts (SIGKILL, start again) the killed
    participant's endpoints stay in this client's graph until Fast DDS's lease expires, so
    ``service_is_ready()`` is true while the only server it sees is dead; a request sent then
    reaches no one, and once the new server is matched it never gets it (a volatile writer does
    not send earlier samples to a reader matched later): ``tests/test_backend_restart_requests.py``
    saw 6 of 8 first requests lost that way. Nothing on the client side tells a dead server from a
    live one, and the request cannot simply be resent: a motion (or a detection, which moves the
    robot's clock) must not run twice. An answered probe proves that this server hears this
    client and its answers reach it, both ways matched on these very endpoints, so the request
    sent next arrives and its answer comes back, unless the server dies in between, which the
    timeout reports as before. A probe answered by a server of the same node costs one round
    trip (about a millisecond here).

    ``timeout`` bounds the whole call, the wait for the service and the probes included, so a
    caller that nests calls (perception asking for the ground truth inside a detection) can rely
    on it.

    Raises :class:`BackendUnavailable` when the service is not there, does not answer, or fails,
    and :class:`~foresight.language.TaskCanceled` within :data:`CANCEL_POLL` s of ``cancel``
    saying stop (the answer, if it comes, is dropped).
    """
    end = time.monotonic() + timeout
    if not client.service_is_ready() and not client.wait_for_service(timeout_sec=timeout):
        raise BackendUnavailable(f"{client.service_name} is not available (waited {timeout:.1f} s)")
    if probe is not None:
        _reach(client, probe, end, timeout, cancel)
    done = threading.Event()
    future = client.call_async(request)
    future.add_done_callback(lambda _: done.set())
    while not done.wait(max(0.0, min(CANCEL_POLL if cancel is not None else timeout, end - time.monotonic()))):
        if cancel is not None and cancel():
            client.remove_pending_request(future)
            raise TaskCanceled(f"canceled while waiting for {client.service_name}")
        if time.monotonic() >= end:
            client.remove_pending_request(future)
            raise BackendUnavailable(f"{client.service_name} did not answer within {timeout:.1f} s")
    response = future.result()
    if response is None:
        raise BackendUnavailable(f"{client.service_name} call failed: {future.exception()}")
    return response


def _reach(client: Client, probe: Any, end: float, timeout: float, cancel: Callable[[], bool] | None) -> None:
    """Send ``probe`` every :data:`PROBE_INTERVAL` s until one is answered, at the latest by the
    monotonic time ``end`` (the call's ``timeout`` after it began); see :func:`call_service`."""
    answered = threading.Event()
    sent: list[Any] = []
    try:
        while True:
            future = client.call_async(probe)
            future.add_done_callback(lambda _: answered.set())
            sent.append(future)
            next_probe = time.monotonic() + PROBE_INTERVAL
            while not answered.wait(min(CANCEL_POLL, max(0.0, next_probe - time.monotonic()))):
                if cancel is not None and cancel():
                    raise TaskCanceled(f"canceled while waiting for {client.service_name}")
                if time.monotonic() >= end:
                    raise BackendUnavailable(
                        f"{client.service_name} did not answer within {timeout:.1f} s (no answer to a probe)"
                    )
                if time.monotonic() >= next_probe:
                    break
            else:
                return
    finally:
        for future in sent:  # answers still to come are dropped
            if not future.done():
                client.remove_pending_request(future)


def _raise_on_failure(outcome: MotionOutcome) -> None:
    if not outcome.success and outcome.failure_type == BackendUnavailable.failure_type:
        raise BackendUnavailable(outcome.message)
    if not outcome.success:
        raise failure_from_name(outcome.failure_type or "plan-failure", outcome.message)
