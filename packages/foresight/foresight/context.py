"""The plan-execution context: everything a running plan may use, passed explicitly.

A :class:`PlanContext` is three things: its :class:`PlanDependencies` (the process modules it
moves the robot with, the world knowledge the rules ask, the plan library, the clock), its run
state (belief, task tree, seed and random source, cancellation check) and its
:class:`ProjectionSettings` (backend, runs, rule, samples, re-projections, cost function).
A projection worker makes a fresh context per run (:func:`foresight.projection_run.run_projection_job`).
"""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from .belief import BeliefState, ObjectBelief
from .candidates import BEST_RUN, PROJECTION_RULES
from .geometry import Pose
from .introspection import pick_best_parameters_by_distance
from .knowledge import WorldKnowledge
from .library import PlanLibrary
from .process_modules import ProcessModules
from .projection_contract import FALLBACKS, ONLINE, ProjectionBackend, RealityReplica
from .rules import CANDIDATE_ORDERS, Reasoning
from .task_tree import TaskTree

__all__ = ["DEFAULT_COST", "BeliefHolder", "CancelCheck", "PlanContext", "PlanDependencies", "ProjectionSettings"]

DEFAULT_COST = pick_best_parameters_by_distance.__name__
"""The paper's cost function (DESIGN §5), by its name in the plan library."""

CancelCheck = threading.Event | Callable[[], bool] | None
"""An event that is set, or a callable that returns True, when the plan must stop."""


class BeliefHolder:
    """A thread-safe, replaceable :class:`BeliefState` plus the grasp each arm holds with."""

    def __init__(self, state: BeliefState | None = None) -> None:
        self._state = state or BeliefState()
        self._grasps: dict[str, str] = {}
        self._lock = threading.Lock()

    @property
    def state(self) -> BeliefState:
        """The current belief (immutable snapshot)."""
        with self._lock:
            return self._state

    def set(self, state: BeliefState) -> None:
        """Replace the whole belief (e.g. from the ROS belief topic)."""
        with self._lock:
            self._state = state

    def add_object(self, obj: ObjectBelief) -> None:
        """Add or replace a perceived object."""
        with self._lock:
            self._state = self._state.with_object(obj)

    def reset(self, state: BeliefState | None = None) -> None:
        """Forget everything (objects, what the arms hold and how) and believe ``state`` instead."""
        with self._lock:
            self._state = state or BeliefState()
            self._grasps = {}

    def set_robot_pose(self, pose: Pose) -> None:
        """Record where the base is."""
        with self._lock:
            self._state = replace(self._state, robot_pose=pose)

    def set_held(self, arm: str, name: str | None, grasp: str | None = None) -> None:
        """Record that ``arm`` holds ``name`` (with ``grasp``), or nothing when ``name`` is None."""
        with self._lock:
            held = dict(self._state.held)
            if name is None:
                held.pop(arm, None)
                self._grasps.pop(arm, None)
            else:
                held[arm] = name
                if grasp is not None:
                    self._grasps[arm] = grasp
            self._state = replace(self._state, held=held)

    def grasp_of(self, arm: str) -> str | None:
        """The grasp ``arm`` holds its object with, if known."""
        with self._lock:
            return self._grasps.get(arm)

    def copy(self) -> BeliefHolder:
        """An independent holder with the same content."""
        with self._lock:
            other = BeliefHolder(self._state)
            other._grasps = dict(self._grasps)
            return other


@dataclass(frozen=True)
class PlanDependencies:
    """What plans run against: the robot, the world knowledge, the plan library, the clock."""

    process_modules: ProcessModules
    knowledge: WorldKnowledge
    library: PlanLibrary
    """The plans, their rules and segments, the cost functions (:func:`foresight.plans.default_library`)."""
    clock: Callable[[], float] = time.time
    robot: str = "pr2"
    torso_height: float = 0.3
    candidate_order: str = "sampled"
    """How the rules order arms and grasps: one of :data:`foresight.rules.CANDIDATE_ORDERS`."""

    def __post_init__(self) -> None:
        if self.candidate_order not in CANDIDATE_ORDERS:
            known = ", ".join(CANDIDATE_ORDERS)
            raise ValueError(f"candidate_order must be one of {known}, not {self.candidate_order!r}")


@dataclass(frozen=True)
class ProjectionSettings:
    """How ``with_projected_task_tree`` projects: where, how often, how it chooses."""

    backend: ProjectionBackend | None = None
    """Where projection runs are made; None: no projection (online reasoning)."""
    runs: int = 3
    rule: str = BEST_RUN
    """How a projection chooses: ``best-run`` (the paper) or ``robust`` (see :mod:`foresight.candidates`)."""
    belief_samples: int = 1
    """Belief samples per candidate (M, the nominal belief included); 1 = the paper's projection."""
    reprojections: int = 0
    """Re-projections per projected segment after a chosen parameterization failed in reality."""
    fallback: str = ONLINE
    """What follows a projection without a successful run: ``online`` reasoning in the real run (the
    paper), ``widen``: project again with a wider candidate set first (:data:`.projection_contract.WIDEN`),
    or ``evidence``: widen, and if nothing succeeds then, try only a few times in reality."""
    cost_function: str = DEFAULT_COST
    """The plan library's name of the cost function that rates the runs."""
    tree_prefix: str = "projection"
    """Projection run trees get ``tree_id`` ``<prefix>/<run index>`` (:func:`foresight.ids.projection_tree_id`)."""
    on_run_done: Callable[[TaskTree], None] | None = None
    """Called with each projection run's finished tree."""
    belief_source: Callable[[BeliefState], BeliefState] | None = None
    """The belief a projection starts from, given the context's own: e.g. with the robot's latest
    joint state (the ROS executive), or reality's ground truth (the perfect-model bound, evaluation
    only); None: the context's belief as it is."""
    replica: RealityReplica | None = None
    """Evaluation only (the clairvoyant bound): each candidate is replayed on this copy of reality and
    the one with the fewest real failures is chosen (ties by cost); None: the rule chooses."""

    def __post_init__(self) -> None:
        if self.rule not in PROJECTION_RULES:
            raise ValueError(f"projection rule must be one of {', '.join(PROJECTION_RULES)}, not {self.rule!r}")
        if self.fallback not in FALLBACKS:
            raise ValueError(f"projection fallback must be one of {', '.join(FALLBACKS)}, not {self.fallback!r}")


@dataclass
class PlanContext:
    """What plans run with: dependencies, run state and projection settings. One per real execution."""

    deps: PlanDependencies
    belief: BeliefHolder = field(default_factory=BeliefHolder)
    tree: TaskTree = field(default_factory=TaskTree)
    seed: int = 0
    rng: random.Random | None = None
    cancel: CancelCheck = None
    projection: ProjectionSettings = field(default_factory=ProjectionSettings)
    is_projection: bool = False
    """True in a projection run: a plan must not do what only the robot's sake asks (e.g. put an object back)."""

    def __post_init__(self) -> None:
        if self.rng is None:
            self.rng = random.Random(self.seed)

    @property
    def random(self) -> random.Random:
        """The context's random source (never None after construction)."""
        assert self.rng is not None
        return self.rng

    def canceled(self) -> bool:
        """True when the cancellation check says stop."""
        if self.cancel is None:
            return False
        if isinstance(self.cancel, threading.Event):
            return self.cancel.is_set()
        return bool(self.cancel())

    def reasoning(self) -> Reasoning:
        """The explicit world-knowledge interface the rules get."""
        d = self.deps
        return Reasoning(d.knowledge, self.belief, self.random, d.robot, d.candidate_order)
