"""The plan-execution context: everything a running plan may use, passed explicitly.

A :class:`PlanContext` selects the backend (real, projection or fake process modules), the
world knowledge the rules ask, the belief, the random source, the task tree, the clock and the
cancellation check. Projection runs get their own copy (:meth:`PlanContext.for_projection_run`).
"""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from .belief import BeliefState, ObjectBelief
from .geometry import Pose
from .knowledge import WorldKnowledge
from .process_modules import ProcessModules
from .rules import CANDIDATE_ORDERS, Reasoning, RuleRegistry, default_rules
from .task_tree import TaskTree

if TYPE_CHECKING:
    from .language import Plan
    from .projection import ProjectionContext, ProjectionOutcome, RemoteProjectionContext

__all__ = ["BeliefHolder", "CancelCheck", "PlanContext"]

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


@dataclass
class PlanContext:
    """What plans run with. Create one per real execution; projection runs derive their own."""

    process_modules: ProcessModules
    knowledge: WorldKnowledge
    belief: BeliefHolder = field(default_factory=BeliefHolder)
    tree: TaskTree = field(default_factory=TaskTree)
    seed: int = 0
    rng: random.Random | None = None
    clock: Callable[[], float] = time.time
    cancel: CancelCheck = None
    rules: RuleRegistry = field(default_factory=default_rules)
    plans: Mapping[str, Plan] | None = None
    """Action type → plan; None means :func:`foresight.plans.default_plans`."""
    projection: ProjectionContext | RemoteProjectionContext | None = None
    projection_runs: int = 3
    projection_rule: str = "best-run"
    """How a projection chooses: ``best-run`` (the paper) or ``robust`` (see :mod:`foresight.candidates`)."""
    belief_samples: int = 1
    """Belief samples per candidate (M, the nominal belief included); 1 = the paper's projection."""
    reprojections: int = 0
    """Re-projections per projected segment after a chosen parameterization failed in reality."""
    projection_tree_prefix: str = "projection"
    """Projection run trees get ``tree_id`` ``<prefix>/<run index>``."""
    on_projection_tree: Callable[[TaskTree], None] | None = None
    """Called with each in-process projection run's fresh tree before the run starts (to attach listeners)."""
    on_projection_done: Callable[[TaskTree], None] | None = None
    """Called with each projection run's finished tree (in-process and remote runs)."""
    torso_height: float = 0.3
    robot: str = "pr2"
    candidate_order: str = "sampled"
    """How the rules order arms and grasps: one of :data:`foresight.rules.CANDIDATE_ORDERS`."""
    is_projection: bool = False
    projection_log: list[ProjectionOutcome] = field(default_factory=list)
    extras: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.candidate_order not in CANDIDATE_ORDERS:
            known = ", ".join(CANDIDATE_ORDERS)
            raise ValueError(f"candidate_order must be one of {known}, not {self.candidate_order!r}")
        if self.rng is None:
            self.rng = random.Random(self.seed)
        if self.plans is None:
            from .plans import default_plans

            self.plans = default_plans()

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
        return Reasoning(self.knowledge, self.belief, self.random, self.robot, self.candidate_order)

    def for_projection_run(
        self, run_index: int, process_modules: ProcessModules, knowledge: WorldKnowledge | None, seed: int
    ) -> PlanContext:
        """A context for one projection run: own belief copy, tree, rng; no nested projection."""
        return replace(
            self,
            process_modules=process_modules,
            knowledge=knowledge or self.knowledge,
            belief=self.belief.copy(),
            tree=TaskTree(f"{self.projection_tree_prefix}/{run_index}", self.clock),
            seed=seed,
            rng=random.Random(seed),
            projection=None,
            is_projection=True,
            projection_log=[],
            extras=dict(self.extras),
        )
