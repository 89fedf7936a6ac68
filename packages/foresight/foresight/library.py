"""The plan library as a value: plans, their reasoning rules, projectable segments, cost functions.

A :class:`PlanLibrary` is what ``perform`` looks plans up in, what grounding takes rules from,
what a projection worker rebuilds a segment's body with and what a projection's cost function
is named in. It is immutable: :meth:`PlanLibrary.with_plan` and friends return a new library,
so a user extends :func:`foresight.plans.default_library` without touching it (see the
package README, "Add a plan"). Nothing is registered at import time.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Protocol

from .designators import Designator
from .projection_contract import CostFunction
from .rules import Rule, RuleRegistry
from .segments import Segment, SegmentBody, SegmentFactory

__all__ = ["CostFunction", "LibraryPlan", "PlanLibrary", "PlanRules", "UnknownActionType", "UnknownName"]

PlanRules = Sequence[tuple[str, Rule]]
"""``(property, rule)`` pairs of one action type, in grounding order."""


class LibraryPlan(Protocol):
    """A plan as the library holds it (:class:`foresight.language.Plan` is one)."""

    @property
    def action_type(self) -> str: ...

    def __call__(self, action: Designator) -> Any: ...


class UnknownActionType(LookupError):
    """``perform`` got an action type with no plan in the context's plan library."""


class UnknownName(ValueError):
    """A segment or cost-function name the library does not have; the message lists the known ones."""


def _frozen(items: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(items))


@dataclass(frozen=True)
class PlanLibrary:
    """Action type → plan, the rules per action type, segment name → factory, cost name → function."""

    plans: Mapping[str, LibraryPlan] = field(default_factory=dict)
    rules: RuleRegistry = field(default_factory=RuleRegistry)
    segments: Mapping[str, SegmentFactory] = field(default_factory=dict)
    costs: Mapping[str, CostFunction] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "plans", _frozen(self.plans))
        object.__setattr__(self, "segments", _frozen(self.segments))
        object.__setattr__(self, "costs", _frozen(self.costs))
        object.__setattr__(self, "rules", self.rules.copy())

    def plan(self, action_type: str) -> LibraryPlan:
        """The plan for ``action_type``; :class:`UnknownActionType` when there is none."""
        found = self.plans.get(action_type)
        if found is None:
            raise UnknownActionType(f"no plan for action type {action_type!r}")
        return found

    def with_plan(self, plan: LibraryPlan, rules: PlanRules = ()) -> PlanLibrary:
        """A library with ``plan`` added (or replacing the one of its type) and its ``rules`` registered."""
        registry = self.rules.copy()
        for prop, rule in rules:
            registry.register(plan.action_type, prop, rule)
        return replace(self, plans={**self.plans, plan.action_type: plan}, rules=registry)

    def with_segment(self, name: str, factory: SegmentFactory) -> PlanLibrary:
        """A library with segment ``name`` (added or replaced)."""
        return replace(self, segments={**self.segments, name: factory})

    def with_cost(self, name: str, cost: CostFunction) -> PlanLibrary:
        """A library with cost function ``name`` (added or replaced)."""
        return replace(self, costs={**self.costs, name: cost})

    def segment_body(self, segment: Segment) -> SegmentBody:
        """The body of ``segment``; :class:`UnknownName` (a ValueError) for an unknown name or bad arguments."""
        factory = self.segments.get(segment.name)
        if factory is None:
            raise UnknownName(f"unknown plan segment {segment.name!r}; known: {', '.join(sorted(self.segments))}")
        return factory(segment.arguments)

    def cost(self, name: str) -> CostFunction:
        """The cost function ``name``; :class:`UnknownName` listing the known names otherwise."""
        found = self.costs.get(name)
        if found is None:
            raise UnknownName(f"unknown cost_function {name!r}; known: {', '.join(sorted(self.costs))}")
        return found

    @classmethod
    def of(
        cls,
        plans: Iterable[tuple[LibraryPlan, PlanRules]],
        segments: Mapping[str, SegmentFactory] | None = None,
        costs: Mapping[str, CostFunction] | None = None,
    ) -> PlanLibrary:
        """A library from ``(plan, its rules)`` pairs, segments and cost functions."""
        library = cls(segments=segments or {}, costs=costs or {})
        for plan, rules in plans:
            library = library.with_plan(plan, rules)
        return library
