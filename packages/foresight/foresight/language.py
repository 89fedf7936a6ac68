"""The plan language: ``@plan``, ``perform``, tasks, grounding and retry counters.

The active :class:`~foresight.context.PlanContext` and the current task live in
``contextvars`` (never module globals), so concurrent projection runs in threads each have
their own. Every ``perform`` and every ``task`` makes a node in the context's task tree, as a
child of the current task, and keeps its status; cancellation is checked before each task.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any, TypeVar

from .context import PlanContext
from .designators import Designator
from .library import UnknownActionType
from .rules import Groundings, RelaxingGroundings, action_grounding, relaxation_levels
from .task_tree import TaskNode

__all__ = [
    "Plan",
    "PlanFunction",
    "RetryCounter",
    "TaskCanceled",
    "UnknownActionType",
    "can_replan",
    "current_context",
    "current_task",
    "groundings",
    "perform",
    "plan",
    "relaxed_groundings",
    "replan",
    "replanning",
    "run_task",
    "task",
    "use_context",
]

T = TypeVar("T")
PlanFunction = Callable[[Designator], Any]

_CONTEXT: ContextVar[PlanContext | None] = ContextVar("foresight_plan_context", default=None)
_TASK: ContextVar[TaskNode | None] = ContextVar("foresight_current_task", default=None)
_REPLAN: ContextVar[tuple[Callable[[Designator | None], Designator | None], Callable[[], bool]] | None] = ContextVar(
    "foresight_replan", default=None
)


class TaskCanceled(Exception):
    """The plan was canceled; not a PlanFailure, so no failure handler catches it."""


def current_context() -> PlanContext:
    """The active plan context (RuntimeError outside :func:`use_context`)."""
    ctx = _CONTEXT.get()
    if ctx is None:
        raise RuntimeError("no active PlanContext: use perform(..., ctx=...) or use_context(ctx)")
    return ctx


def current_task() -> TaskNode | None:
    """The task whose body is running in this thread (None at top level)."""
    return _TASK.get()


@contextmanager
def replanning(
    replan_fn: Callable[[Designator | None], Designator | None], available: Callable[[], bool]
) -> Iterator[None]:
    """Within this block, :func:`replan` asks ``replan_fn`` for new soft constraints.

    Set by a plan that can think again (transporting around fetching: a re-projection after a
    failed projected prediction) while ``available()`` says it may; only the real run sets it.
    """
    token = _REPLAN.set((replan_fn, available))
    try:
        yield
    finally:
        _REPLAN.reset(token)


def replan(obj: Designator | None = None) -> Designator | None:
    """New soft constraints (a ``prefer`` description) from the enclosing :func:`replanning`, or None.

    ``obj``: the object as just perceived again, for the new thinking to start from.
    """
    hook = _REPLAN.get()
    return None if hook is None or not hook[1]() else hook[0](obj)


def can_replan() -> bool:
    """True inside a :func:`replanning` block whose budget is not used up."""
    hook = _REPLAN.get()
    return hook is not None and hook[1]()


@contextmanager
def use_context(ctx: PlanContext, parent: TaskNode | None = None) -> Iterator[PlanContext]:
    """Make ``ctx`` active (new tasks go under ``parent``, top level by default)."""
    token_ctx = _CONTEXT.set(ctx)
    token_task = _TASK.set(parent)
    try:
        yield ctx
    finally:
        _TASK.reset(token_task)
        _CONTEXT.reset(token_ctx)


def run_task(
    name: str,
    body: Callable[[], T],
    description: Designator | None = None,
    parameters: Mapping[str, Any] | None = None,
) -> T:
    """Run ``body`` as a task ``name`` in the current tree; its status follows the outcome."""
    ctx = current_context()
    if ctx.canceled():
        raise TaskCanceled(f"canceled before {name}")
    tree = ctx.tree
    node = tree.create(name, _TASK.get(), description, parameters)
    token = _TASK.set(node)
    tree.start(node)
    try:
        result = body()
    except TaskCanceled:
        tree.evaporate(node)
        raise
    except BaseException as e:
        tree.fail(node, e)
        raise
    finally:
        _TASK.reset(token)
    tree.succeed(node)
    return result


@contextmanager
def task(name: str, parameters: Mapping[str, Any] | None = None) -> Iterator[TaskNode]:
    """A task that is not an action (``with task("projecting") as node: ...``)."""
    ctx = current_context()
    if ctx.canceled():
        raise TaskCanceled(f"canceled before {name}")
    node = ctx.tree.create(name, _TASK.get(), None, parameters)
    token = _TASK.set(node)
    ctx.tree.start(node)
    try:
        yield node
    except TaskCanceled:
        ctx.tree.evaporate(node)
        raise
    except BaseException as e:
        ctx.tree.fail(node, e)
        raise
    finally:
        _TASK.reset(token)
    ctx.tree.succeed(node)


class Plan:
    """A plan for one action type; calling it with a description runs it as a task."""

    def __init__(self, action_type: str, function: PlanFunction) -> None:
        self.action_type = action_type
        self.function = function
        self.__doc__ = function.__doc__
        self.__name__ = getattr(function, "__name__", action_type)

    def __call__(self, action: Designator) -> Any:
        return run_task(self.action_type, lambda: self.function(action), description=action)

    def __repr__(self) -> str:
        return f"Plan({self.action_type!r})"


def plan(action_type: str) -> Callable[[PlanFunction], Plan]:
    """Decorator: ``@plan("fetching") def fetch(action): ...`` (no registration side effect)."""

    def wrap(function: PlanFunction) -> Plan:
        return Plan(action_type, function)

    return wrap


def perform(action: Designator, ctx: PlanContext | None = None) -> Any:
    """Perform an action description with the plan for its type (in ``ctx`` if given)."""
    if ctx is not None and _CONTEXT.get() is not ctx:
        with use_context(ctx, parent=None):
            return perform(action)
    active = current_context()
    return active.deps.library.plan(action.type or "")(action)


def groundings(action: Designator) -> Groundings:
    """The groundings of ``action``; each one taken is recorded on the current task."""
    ctx = current_context()
    node = current_task()
    tree = ctx.tree

    def record(grounded: Designator) -> None:
        if node is not None:
            tree.set_grounded(node, grounded)

    return action_grounding(action, ctx.reasoning(), ctx.deps.library.rules, on_take=record)


def relaxed_groundings(action: Designator, relaxation: Sequence[Sequence[str]]) -> RelaxingGroundings:
    """The groundings of ``action`` with its ``prefer`` soft constraints first, relaxed group by group.

    See :func:`foresight.rules.relaxation_levels`; every grounding taken is recorded on the current task.
    """
    return RelaxingGroundings([groundings(level) for level in relaxation_levels(action, relaxation)])


class RetryCounter:
    """A named retry budget: ``if counter.consume(): retry`` else give up."""

    def __init__(self, name: str, retries: int) -> None:
        self.name = name
        self.retries = retries
        self.used = 0

    @property
    def remaining(self) -> int:
        """Retries left."""
        return self.retries - self.used

    def consume(self) -> bool:
        """Use one retry; False when none is left."""
        if self.used >= self.retries:
            return False
        self.used += 1
        return True

    def reset(self) -> None:
        """Give the full budget back."""
        self.used = 0
