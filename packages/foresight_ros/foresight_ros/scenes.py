"""The three scene topics' ROS glue: reality (pr2_motion), belief (executive), ghosts (projection_world).

Each node owns one of these, made with its ``*_scene`` parameter (off: no publisher at all).
The content comes from :mod:`foresight_world.scene`; this only decides when to publish:

- :class:`RealityScene`: after every motion and reset of the stand-in (where the robot state
  changes), with the robot description latched once on ``/pr2/robot_description``;
- :class:`BeliefScene`: when the executive's belief or its latest joint state changed (a
  quarter-second check of two references, no work while nothing changes);
- :class:`ProjectionScene`: a moment after a projection, each run's key frames as ghosts in the
  namespaces ``run-<index>/<frame>`` (only on ``/projection/<worker>/scene``). A worker shows one
  projection: the first run of a new one (:func:`projection_key`) starts with a ``DELETEALL`` of
  all the worker's ghosts, and :meth:`ProjectionScene.new_goal` (the executive calls it on every
  worker when a goal starts) clears them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from functools import partial

from foresight.belief import BeliefState
from foresight.context import BeliefHolder
from foresight.failures import PlanFailure
from foresight.geometry import Pose
from foresight.introspection import fetch_and_deliver_parameters
from foresight.projection_contract import ProjectionJob
from foresight.task_tree import TaskTree
from foresight_world import pr2
from foresight_world.scenario import Scenario
from foresight_world.scene import SceneFrame, Shape, belief_scene, ghost_scene, reality_scene
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import String

from .channels import BELIEF_SCENE_TOPIC, LATCHED, REALITY_SCENE_TOPIC, ROBOT_DESCRIPTION_TOPIC, projection_scene_topic
from .conversions import seconds_to_stamp
from .scene_markers import ScenePublisher

__all__ = ["BELIEF_CHECK_PERIOD", "BeliefScene", "ProjectionScene", "RealityScene", "projection_key", "run_label"]

BELIEF_CHECK_PERIOD = 0.25
"""Seconds between the belief scene's checks for a changed belief."""


def _steady_timer(node: Node, period: float, callback: Callable[[], object]) -> None:
    """A timer on the steady clock, in a group of its own.

    Steady: with use_sim_time the node's clock (/clock) stands still while the robot does.
    """
    node.create_timer(
        period, callback, callback_group=MutuallyExclusiveCallbackGroup(), clock=Clock(clock_type=ClockType.STEADY_TIME)
    )


class RealityScene:
    """``/reality/scene`` and ``/pr2/robot_description`` of the node that owns the stand-in.

    The scene is published inside the motion's answer, before it is sent: a recording then holds
    each motion's scene before the events that follow the answer, which ``task_tree render``
    relies on (the last scene before a tree's last event is its final state). Publishing from a
    timer instead (tried at 9d3c7c2) broke that order, and what it saved did not show: the
    benchmark's goal times with scenes on and off differ by less than the runs' noise.
    """

    def __init__(self, node: Node, *, enabled: bool = True) -> None:
        self._scene = ScenePublisher(node, REALITY_SCENE_TOPIC, enabled=enabled)
        self._description = node.create_publisher(String, ROBOT_DESCRIPTION_TOPIC, LATCHED)
        self._description.publish(String(data=pr2.URDF_PATH.read_text()))

    def publish(self, scenario: Scenario, truth: BeliefState, furniture: Mapping[str, Pose], now: float) -> bool:
        """The true state after a motion (published only if it changed)."""
        if not self._scene.enabled:
            return False
        return self._scene.publish(lambda: reality_scene(scenario, truth, furniture), seconds_to_stamp(now))


class BeliefScene:
    """``/executive/belief_scene``: the belief, with the executive's latest joint state (``joints()``)."""

    def __init__(
        self,
        node: Node,
        scenario: Scenario,
        belief: BeliefHolder,
        joints: Callable[[], Mapping[str, float]],
        *,
        enabled: bool = True,
    ) -> None:
        self._scenario = scenario
        self._belief = belief
        self._joints = joints
        self._clock = node.get_clock()
        self._scene = ScenePublisher(node, BELIEF_SCENE_TOPIC, enabled=enabled)
        self._seen: tuple[object, object] | None = None
        if enabled:
            _steady_timer(node, BELIEF_CHECK_PERIOD, self.update)

    def update(self) -> bool:
        """Publish the belief scene if the belief or the joints changed since the last check."""
        state, joints = self._belief.state, self._joints()
        if self._seen is not None and self._seen[0] is state and self._seen[1] is joints:
            return False
        self._seen = (state, joints)
        shown = BeliefState(state.robot_pose, {**state.joint_positions, **joints}, state.objects, state.held)
        return self._scene.publish(lambda: belief_scene(self._scenario, shown), self._clock.now().to_msg())


def projection_key(job: ProjectionJob) -> tuple[str, int]:
    """Which projection a run belongs to: its tree-id prefix and its seed less its run index.

    Both are the same for every run of one projection and differ for the next: the prefix names
    the goal and its top-level task (:func:`foresight.ids.projection_prefix`), and run ``i`` of a
    projection is seeded ``base + i`` (:func:`foresight.ids.run_seed`) with run index ``first + i``,
    while a re-projection (same prefix) draws a new ``base``. Modulo 2³², as the request's seed.
    """
    return job.tree_id.rpartition("/")[0], (job.seed - job.run_index) % 2**32


def run_label(job: ProjectionJob, tree: TaskTree, failure: PlanFailure | None) -> str:
    """``run 2: succeeded`` (or ``failed: <failure>``), the tree id, the run's arm, grasp and base poses."""
    lines = [f"run {job.run_index}" + (" (belief sample)" if job.sample_seed is not None else "")]
    lines[0] += ": succeeded" if failure is None else f": failed: {failure.name}"
    params = fetch_and_deliver_parameters(tree, None)
    lines.append(f"tree {job.tree_id}")
    if params is not None:
        lines.append(f"arm {params['arm']}, grasp {params['grasp']}")
        for key, what in (("fetch-robot-location", "pick from"), ("deliver-robot-location", "place from")):
            pose = params.get(key)
            if isinstance(pose, Pose):
                lines.append(f"{what} ({pose.position[0]:.2f}, {pose.position[1]:.2f})")
    elif job.bindings:
        lines.append(", ".join(f"{k} {v}" for k, v in job.bindings.items() if isinstance(v, str)))
    return "\n".join(lines)


_Run = tuple[ProjectionJob, TaskTree, PlanFailure | None, list[SceneFrame]]
_NEW_GOAL = None
"""The queue's mark of a new goal (:meth:`ProjectionScene.new_goal`): the ghosts sent before it go."""


class ProjectionScene:
    """``/projection/<worker>/scene``: one MarkerArray of ghosts per projected run, one projection at a time.

    Building and sending a run's ghosts costs about a sixth of the run (measured here), so it is
    not done while projecting: :meth:`publish` only queues the run, and a timer sends the queue
    once no run is in progress (:meth:`running`) and none has ended for :attr:`IDLE` seconds (runs
    of one projection come back to back; the ghosts follow half a second after the projection,
    while the robot acts). A worker that never idles (runs back to back, e.g. for several
    executives) sends its queue anyway once it holds :attr:`MAX_QUEUED` runs.

    The first run of a projection other than the one shown (:func:`projection_key`) starts with a
    ``DELETEALL`` of every ghost of the worker (namespace ``""``); a later run of the same one adds
    its own namespaces, new ones (run indices do not repeat within a projection), and clears
    nothing: a ``DELETEALL`` of one namespace would clear everything in a Foxglove older than its
    namespace-aware one. :meth:`new_goal` queues a message that is only a
    ``DELETEALL``, sent after the runs queued before it: every run still reaches the topic (and a
    recording, which ``task_tree render`` reads), and a viewer is left with nothing of the old
    goal, a late one too (the latched history ends with the clear).
    """

    HISTORY = 16
    """Runs a viewer that joins late still gets (the latched depth)."""
    IDLE = 0.5
    """Seconds without a run ending before the queued runs' ghosts are sent (a loaded machine's
    executive may take a tenth of a second between two runs of one projection)."""
    MAX_QUEUED = 16
    """Queued runs that are sent even while runs go on. Each holds its job, tree and key frames: a
    worker fed back to back without this bound grew from 121 to 581 MiB in 1200 runs."""

    def __init__(self, node: Node, worker: str, scenario: Scenario, *, enabled: bool = True) -> None:
        self._scenario = scenario
        self._clock = node.get_clock()
        self._scene = ScenePublisher(node, projection_scene_topic(worker), enabled=enabled, depth=self.HISTORY)
        self._queue: list[_Run | None] = []
        self._lock = threading.Lock()
        self._last_run = 0.0
        self._running = False
        self._shown: tuple[str, int] | None = None
        """The projection whose ghosts the topic shows (None: none, or not known yet)."""
        self._shown_runs: set[int] = set()
        """The run indices of the shown projection sent so far."""
        if enabled:
            _steady_timer(node, self.IDLE, self.flush)

    @property
    def enabled(self) -> bool:
        """Whether runs are published (the worker records key frames only then)."""
        return self._scene.enabled

    @contextmanager
    def running(self) -> Iterator[None]:
        """Around a run: no ghosts are built while it projects."""
        with self._lock:
            self._running = True
        try:
            yield
        finally:
            with self._lock:
                self._running = False
                self._last_run = time.monotonic()

    def publish(
        self, job: ProjectionJob, tree: TaskTree, failure: PlanFailure | None, frames: list[SceneFrame]
    ) -> None:
        """Queue the run's ghosts (a new projection's first run replaces every ghost shown)."""
        if self._scene.enabled:
            with self._lock:
                self._queue.append((job, tree, failure, frames))
                self._last_run = time.monotonic()

    def new_goal(self) -> None:
        """Clear the ghosts once the runs queued so far are sent (the next run starts a projection anew)."""
        if self._scene.enabled:
            with self._lock:
                self._queue.append(_NEW_GOAL)

    def flush(self, *, force: bool = False) -> int:
        """Send the queue if no run runs and none ended for :attr:`IDLE` s, or :attr:`MAX_QUEUED` runs
        wait (``force``: now); how many queued runs and goal marks it took."""
        with self._lock:
            busy = self._running or time.monotonic() - self._last_run < self.IDLE
            if not self._queue or (busy and not force and len(self._queue) < self.MAX_QUEUED):
                return 0
            items, self._queue = self._queue, []
        for item in items:
            stamp = self._clock.now().to_msg()
            if item is _NEW_GOAL:
                self._shown = None
                self._shown_runs.clear()
                self._scene.publish([], stamp, clear=None)  # not again if nothing came since
                continue
            job = item[0]
            key = projection_key(job)
            clear: list[str] | None = []  # the same projection, a run not shown yet: only new namespaces
            if key != self._shown or job.run_index in self._shown_runs:  # (an index again: start anew)
                clear = None  # everything goes
                self._shown, self._shown_runs = key, set()
            self._shown_runs.add(job.run_index)
            self._scene.publish(partial(self._ghosts, *item), stamp, clear=clear)
        return len(items)

    def _ghosts(
        self, job: ProjectionJob, tree: TaskTree, failure: PlanFailure | None, frames: list[SceneFrame]
    ) -> list[Shape]:
        """A run's ghosts: its key frames, coloured by its outcome, with its label."""
        return ghost_scene(
            frames,
            self._scenario.object_types,
            f"run-{job.run_index}",
            success=failure is None,
            label=run_label(job, tree, failure),
        )
