"""Transporting (the paper's ``transport`` plan) and the :func:`transport` entry point.

searching → with_projected_task_tree(fetching, delivering). The real run gets the chosen
parameters as constraints (``robot-location``, ``arm``, ``grasp`` for fetching;
``robot-location``, ``target`` for delivering); trajectories are recomputed after
re-perceiving. Projection is a suggestion (Section VII): the chosen parameters are soft
constraints (``prefer``) that fetching and delivering relax one step at a time after a failure —
first the base location (noise can make a projected base pose marginal), then the rest — with
the same retry counters as without projection, so both modes have equal budgets.
The projected body is the library's segment ``fetch-and-deliver``
(:func:`foresight.plans.default_library`), so projection workers in other processes run the
very same plan.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..context import PlanContext
from ..designators import Designator, a_location, an_action, an_object
from ..failures import ObjectUndeliverable, ObjectUnfetchable, PlanFailure
from ..geometry import Pose
from ..introspection import FETCH_AND_DELIVER_PARAMETERS, PUTTING_BACK, fetch_and_deliver_parameters
from ..language import current_context, perform, plan, replanning, run_task, task, use_context
from ..plain import PlainData, to_plain
from ..projection import ProjectedBindings, ProjectedRun, with_projected_task_tree
from ..projection_contract import HardBindings, InfeasibleAsPerceived, ProjectionOutcome, ProjectionRecord
from ..rule_library import location_pose
from ..segments import Segment, SegmentBody
from ..task_tree import TaskTree

__all__ = [
    "FETCH_AND_DELIVER",
    "INFEASIBLE_RELOCATIONS",
    "TransportResult",
    "fetch_and_deliver",
    "fetch_and_deliver_segment",
    "transport",
    "transport_action",
    "transporting",
]

FETCH_AND_DELIVER = "fetch-and-deliver"
INFEASIBLE_RELOCATIONS = 1
"""Relocations of a real fetching after every projected run failed (the evidence fallback): the first
base pose and one more, each with the arms and grasps the rules give there — not the whole budget."""


def _fetch_preferences(bound: Mapping[str, Any]) -> Designator | None:
    return _preferences(
        {"arm": bound.get("arm"), "grasp": bound.get("grasp"), "robot-location": bound.get("fetch-robot-location")}
    )


def _fetch(obj: Designator, action: Designator, bound: Mapping[str, Any]) -> Designator:
    """Fetch; the projection's arm, grasp and base (if any) are preferred, not required.

    :class:`~foresight.projection_contract.HardBindings` (a candidate on a belief sample) are required
    instead; :class:`~foresight.projection_contract.InfeasibleAsPerceived` allows only
    :data:`INFEASIBLE_RELOCATIONS` relocations, and giving up then says why.
    """
    if isinstance(bound, InfeasibleAsPerceived):
        try:
            tried: Designator = perform(
                an_action(
                    type="fetching",
                    object=obj,
                    arm=action.get("arm"),
                    grasp=action.get("grasp"),
                    relocations=INFEASIBLE_RELOCATIONS,
                )
            )
        except ObjectUnfetchable as failure:
            raise ObjectUnfetchable(
                f"infeasible as perceived: none of {bound.runs} projected runs succeeded, and {failure.message}"
            ) from failure
        return tried
    if isinstance(bound, HardBindings):
        hard = action_properties(_fetch_preferences(bound))
        fetched: Designator = perform(an_action(type="fetching", object=obj, **hard))
        return fetched
    prefer = _fetch_preferences(bound)
    fetched = perform(
        an_action(type="fetching", object=obj, arm=action.get("arm"), grasp=action.get("grasp"), prefer=prefer)
    )
    return fetched


def _deliver(obj: Designator, action: Designator, bound: Mapping[str, Any]) -> Designator:
    """Deliver to ``target``; the projection's target pose and base (if any) are preferred, not required."""
    target = bound.get("obj-target-location")
    prefer = _preferences(
        {
            "target": a_location(pose=target) if isinstance(target, Pose) else None,
            "robot-location": bound.get("deliver-robot-location"),
        }
    )
    delivered: Designator = perform(
        an_action(type="delivering", object=obj, target=action.get("target"), prefer=prefer)
    )
    return delivered


def action_properties(description: Designator | None) -> dict[str, Any]:
    """The properties of a soft-constraint description (empty for None)."""
    return {} if description is None else dict(description.properties)


def _preferences(values: Mapping[str, Any]) -> Designator | None:
    """Soft constraints as a ``prefer`` description (None when there are none)."""
    given = {k: v for k, v in values.items() if v is not None}
    return an_action(**given) if given else None


def fetch_and_deliver_segment(found: Designator, action: Designator) -> Segment:
    """The projected part of transporting ``action``: fetch ``found`` and deliver it."""
    return Segment(FETCH_AND_DELIVER, {"object": found.to_data(), "action": action.to_data()})


def fetch_and_deliver(arguments: Mapping[str, PlainData]) -> SegmentBody:
    """The projected body of transporting: fetch the found ``object``, deliver it as ``action`` says."""
    try:
        found = Designator.from_data(arguments["object"])
        action = Designator.from_data(arguments["action"])
    except (KeyError, TypeError) as error:
        raise ValueError(f"{FETCH_AND_DELIVER} needs designators 'object' and 'action': {error}") from None
    return _fetch_and_deliver_body(found, action)


def _fetch_and_deliver_body(found: Designator, action: Designator) -> Callable[[Mapping[str, Any]], Designator]:
    """Fetch ``found`` and deliver it; a delivery that fails for good puts it back where it was seen."""

    def body(bound: Mapping[str, Any]) -> Designator:
        if isinstance(bound, HardBindings):
            # A candidate on a drawn belief sample: the sample moves the objects (and the start
            # pose), i.e. fetching's world; delivering from the bound base to the bound target is
            # what the candidate's nominal run already projected, so only fetching is projected.
            return _fetch(found, action, bound)
        if isinstance(bound, ProjectedBindings):
            # A failed projected fetching may re-project (issue 14); delivering then reads the new choice.
            reprojected = bound

            def fetch_again(perceived: Designator | None) -> Designator | None:
                # Think again about the object as just perceived, not as the search saw it.
                again = perceived.without("held-by", "grasp") if perceived is not None else found
                segment = fetch_and_deliver_segment(again, action)
                return _fetch_preferences(reprojected) if reprojected.reproject(segment) else None

            with replanning(fetch_again, lambda: reprojected.remaining > 0):
                fetched = _fetch(found, action, bound)
        else:
            fetched = _fetch(found, action, bound)
        try:
            return _deliver(fetched, action, bound)
        except ObjectUndeliverable:
            if not current_context().is_projection:  # a projected run just fails; the robot must not lose the object
                _put_back(fetched, found)
            raise

    return body


def _put_back(held: Designator, found: Designator) -> None:
    """After a delivery failed for good: set the object down where it was fetched (a task ``putting-back``).

    If that fails too, the object stays in the hand and the belief says so; the next transport
    of its type delivers it from there.
    """
    where = location_pose(found.get("location"))
    if where is None:
        return
    try:
        with task(PUTTING_BACK):
            perform(an_action(type="delivering", object=held, target=a_location(pose=where)))
    except PlanFailure:
        pass


def _held_object(action: Designator) -> Designator | None:
    """The description of an object of the action's type that an arm already holds, if any."""
    ctx = current_context()
    obj = action["object"]
    for arm, name in ctx.belief.state.held.items():
        belief = ctx.belief.state.objects.get(name)
        otype = belief.type if belief is not None else name.rsplit("-", 1)[0]
        if otype == obj.type and (obj.get("name") is None or obj.get("name") == name):
            return an_object(type=otype, name=name, held_by=arm, grasp=ctx.belief.grasp_of(arm))
    return None


def _transporting(action: Designator) -> ProjectedRun:
    """Search ``object`` at ``location``, then fetch and deliver it to ``target`` with projection.

    An object of the type already in the hand (a delivery that failed for good and could not put
    it back) is delivered without searching or fetching, and without projection.
    """
    ctx = current_context()
    held = _held_object(action)
    if held is not None:
        return ProjectedRun(value=perform(an_action(type="delivering", object=held, target=action.get("target"))))
    found: Designator = perform(an_action(type="searching", object=action["object"], location=action.get("location")))
    settings = ctx.projection
    return with_projected_task_tree(
        FETCH_AND_DELIVER_PARAMETERS,
        settings.runs,
        ctx.deps.library.cost(settings.cost_function),
        fetch_and_deliver_segment(found, action),
        settings.backend,
        extract=fetch_and_deliver_parameters,
        rule=settings.rule,
        samples=settings.belief_samples,
        reprojections=settings.reprojections,
    )


@plan("transporting")
def transporting(action: Designator) -> Designator:
    """Search ``object`` at ``location``, then fetch and deliver it to ``target`` with projection."""
    delivered: Designator = _transporting(action).result()
    return delivered


def transport_action(
    object_type: str,
    *,
    search_location: str | None = None,
    target_location: str | None = None,
    target_pose: Pose | None = None,
    arm: str | None = None,
    grasp: str | None = None,
) -> Designator:
    """The transporting description: ``(an action (type transporting) (object ...) (target ...))``."""
    target = a_location(pose=target_pose) if target_pose is not None else a_location(on=target_location)
    return an_action(
        type="transporting",
        object=an_object(type=object_type),
        location=search_location,
        target=target,
        arm=arm,
        grasp=grasp,
    )


@dataclass
class TransportResult:
    """What :func:`transport` did."""

    success: bool
    failure: PlanFailure | None
    chosen_parameters: dict[str, Any]
    """The projection's choice (empty when not projected or every run failed)."""
    parameters: dict[str, Any]
    """What the real run used, read back from the real tree (empty if it did not succeed)."""
    projection: ProjectionOutcome | None
    tree: TaskTree
    task_path: str
    object: Designator | None = None
    reprojections: list[ProjectionOutcome] = field(default_factory=list)
    """Re-projections after a chosen parameterization failed in reality (``projection`` is the first)."""

    @property
    def projections(self) -> list[ProjectionOutcome]:
        """The first projection and every re-projection, in order."""
        return ([] if self.projection is None else [self.projection]) + self.reprojections

    @property
    def runs(self) -> list[ProjectionRecord]:
        """The projection runs of every projection (empty without projection)."""
        return [r for p in self.projections for r in p.records]

    @property
    def chosen_run(self) -> int | None:
        """Index of the chosen projection run."""
        return None if self.projection is None else self.projection.chosen_run

    @property
    def projection_time(self) -> float:
        """Wall time of the projection runs (re-projections included), seconds."""
        return sum(p.projection_time for p in self.projections)

    @property
    def inference_time(self) -> float:
        """Time to rate the runs and choose (re-projections included), seconds."""
        return sum(p.inference_time for p in self.projections)

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (without the trees)."""
        return {
            "success": self.success,
            "failure_type": "" if self.failure is None else self.failure.name,
            "failure_message": "" if self.failure is None else self.failure.message,
            "chosen_parameters": to_plain(self.chosen_parameters),
            "parameters": to_plain(self.parameters),
            "projection": None if self.projection is None else self.projection.to_data(),
            "task_path": self.task_path,
            **({"reprojections": [p.to_data() for p in self.reprojections]} if self.reprojections else {}),
        }


def transport(
    ctx: PlanContext,
    object_type: str,
    *,
    search_location: str | None = None,
    target_location: str | None = None,
    target_pose: Pose | None = None,
    arm: str | None = None,
    grasp: str | None = None,
) -> TransportResult:
    """Transport one object of ``object_type`` with the context's projection settings.

    The transporting task is a new top-level task of ``ctx.tree``; it runs this module's
    transporting plan, whose projections come back on the return path into the result.
    PlanFailures end up in the result; cancellation (:class:`~foresight.language.TaskCanceled`)
    and faults propagate.
    """
    action = transport_action(
        object_type,
        search_location=search_location,
        target_location=target_location,
        target_pose=target_pose,
        arm=arm,
        grasp=grasp,
    )
    projected = ProjectedRun()

    def body() -> Designator:
        nonlocal projected
        projected = _transporting(action)
        delivered: Designator = projected.result()
        return delivered

    failure: PlanFailure | None = None
    obj: Designator | None = None
    index = len(ctx.tree.roots)
    with use_context(ctx, parent=None):
        try:
            obj = run_task(transporting.action_type, body, action)
        except PlanFailure as f:
            failure = f
    node = ctx.tree.roots[index]
    outcomes = projected.projections
    outcome = outcomes[0] if outcomes else None
    # What the real run was told last: a re-projection that found nothing left the choice as it was.
    last = next((o for o in reversed(outcomes) if o.chosen_parameters), outcome)
    used = fetch_and_deliver_parameters(ctx.tree, node.path) if failure is None else None
    return TransportResult(
        success=failure is None,
        failure=failure,
        chosen_parameters=dict(last.chosen_parameters) if last else {},
        parameters=used or {},
        projection=outcome,
        tree=ctx.tree,
        task_path=node.path,
        object=obj,
        reprojections=list(outcomes[1:]),
    )
