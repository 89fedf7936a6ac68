"""Reasoning rules and action grounding.

A rule is a function ``rule(action, bindings, reasoning) -> Iterable[value]`` that lazily
generates candidate values of one property of an action description, given the values of the
properties grounded before it (``bindings``) and the explicit world-knowledge interface
(:class:`Reasoning`). Rules are registered per action type in a :class:`RuleRegistry`, in order;
:func:`action_grounding` enumerates the combinations depth first (the last rule varies fastest),
so the next grounding after a failure changes the innermost parameter first, and
:meth:`Groundings.next_different` skips to the next value of an outer one (relocation).
Constraints in the description (``arm="left"``) restrict a rule to that value; soft
constraints (a ``prefer`` description, e.g. the parameters a projection chose) come first and
are relaxed step by step by :class:`RelaxingGroundings`, within the plan's one retry budget.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from .belief import BeliefState
from .designators import Designator, normalize_key
from .failures import DesignatorGroundingFailed
from .knowledge import WorldKnowledge

__all__ = [
    "CANDIDATE_ORDERS",
    "BeliefSource",
    "Groundings",
    "Reasoning",
    "RelaxingGroundings",
    "Rule",
    "RuleRegistry",
    "action_grounding",
    "relaxation_levels",
]

CANDIDATE_ORDERS = ("sampled", "fixed")
"""How rules order discrete candidates (arms, grasps): ``sampled`` is a seeded random order (the
paper's baseline: the robot samples an arm and a grasp); ``fixed`` is knowledge order (ablation)."""


class BeliefSource(Protocol):
    """Read access to the belief (``foresight.context.BeliefHolder`` implements it)."""

    @property
    def state(self) -> BeliefState: ...

    def grasp_of(self, arm: str) -> str | None: ...


@dataclass(frozen=True)
class Reasoning:
    """The world knowledge rules may use: knowledge base, belief, random source, robot name."""

    knowledge: WorldKnowledge
    belief: BeliefSource
    rng: random.Random
    robot: str = "pr2"
    candidate_order: str = "sampled"
    """One of :data:`CANDIDATE_ORDERS`."""

    def ordered(self, candidates: Iterable[Any]) -> list[Any]:
        """``candidates`` in this reasoning's order: shuffled with ``rng`` when sampled, as given when fixed."""
        items = list(candidates)
        if self.candidate_order == "sampled":
            self.rng.shuffle(items)
        return items


Rule = Callable[[Designator, Mapping[str, Any], Reasoning], Iterable[Any]]


class RuleRegistry:
    """Ordered ``(property, rule)`` lists per action type."""

    def __init__(self) -> None:
        self._rules: dict[str, list[tuple[str, Rule]]] = {}

    def register(self, action_type: str, prop: str, rule: Rule) -> None:
        """Append (or replace in place) the rule that grounds ``prop`` of ``action_type``."""
        entries = self._rules.setdefault(action_type, [])
        key = normalize_key(prop)
        for i, (p, _) in enumerate(entries):
            if p == key:
                entries[i] = (key, rule)
                return
        entries.append((key, rule))

    def rules_for(self, action_type: str) -> list[tuple[str, Rule]]:
        """The rules of ``action_type`` in grounding order (empty if none)."""
        return list(self._rules.get(action_type, []))

    def action_types(self) -> list[str]:
        """Action types that have rules."""
        return list(self._rules)

    def copy(self) -> RuleRegistry:
        """An independent registry with the same rules."""
        other = RuleRegistry()
        other._rules = {k: list(v) for k, v in self._rules.items()}
        return other


class Groundings:
    """The lazy sequence of groundings of one action description.

    ``next()`` gives the next fully specified description (augmenting the original);
    ``next_different(prop)`` the next one whose ``prop`` differs from the current one.
    Both raise :class:`DesignatorGroundingFailed` when nothing is left.
    """

    def __init__(
        self,
        action: Designator,
        rules: Sequence[tuple[str, Rule]],
        reasoning: Reasoning,
        on_take: Callable[[Designator], None] | None = None,
        max_steps: int = 10_000,
    ) -> None:
        self.action = action
        self._props = [p for p, _ in rules]
        self._rules = [r for _, r in rules]
        self._reasoning = reasoning
        self._on_take = on_take
        self._max_steps = max_steps
        self._iters: list[Iterator[Any]] = []
        self._values: list[Any] = []
        self._started = False
        self._done = False
        self.current: Designator | None = None
        self.taken = 0

    def __iter__(self) -> Iterator[Designator]:
        return self

    def __next__(self) -> Designator:
        try:
            return self.next()
        except DesignatorGroundingFailed:
            raise StopIteration from None

    def next(self) -> Designator:
        """The next grounding."""
        return self._advance(len(self._props) - 1)

    def next_different(self, prop: str) -> Designator:
        """The next grounding with a different value of ``prop`` (e.g. ``robot-location``)."""
        key = normalize_key(prop)
        if key not in self._props:
            return self.next()
        return self._advance(self._props.index(key))

    def _advance(self, level: int) -> Designator:
        if self._done:
            raise DesignatorGroundingFailed(f"no further grounding for {self.action}")
        n = len(self._props)
        if not self._started:
            self._started, level = True, 0
            if n == 0:
                return self._take({})
        elif n == 0:
            return self._exhausted()
        del self._iters[level + 1 :]
        del self._values[level:]
        steps = 0
        while level >= 0:
            steps += 1
            if steps > self._max_steps:
                return self._exhausted()
            if level == len(self._iters):
                bindings = dict(zip(self._props, self._values, strict=False))
                rule = self._rules[level]
                self._iters.append(iter(rule(self.action, bindings, self._reasoning)))
            try:
                value = next(self._iters[level])
            except StopIteration:
                self._iters.pop()
                level -= 1
                del self._values[max(level, 0) :]
                continue
            self._values.append(value)
            if level == n - 1:
                return self._take(dict(zip(self._props, self._values, strict=True)))
            level += 1
        return self._exhausted()

    def _exhausted(self) -> Designator:
        self._done = True
        raise DesignatorGroundingFailed(f"no further grounding for {self.action}")

    def _take(self, bindings: dict[str, Any]) -> Designator:
        grounded = self.action.augmented(bindings)
        self.current = grounded
        self.taken += 1
        if self._on_take is not None:
            self._on_take(grounded)
        return grounded


class RelaxingGroundings:
    """Groundings of a sequence of descriptions, from the most constrained to the least.

    ``next()`` and ``next_different(prop)`` work on the current level as :class:`Groundings`
    does; when a level has nothing left, the first grounding of the next level follows. A plan
    that grounds with this keeps one set of retry counters across every level, so relaxing a
    soft constraint never buys extra attempts.
    """

    def __init__(self, levels: Sequence[Groundings]) -> None:
        if not levels:
            raise ValueError("at least one level of groundings")
        self._levels = list(levels)
        self._level = 0

    @property
    def level(self) -> int:
        """Index of the level the current grounding came from."""
        return self._level

    @property
    def current(self) -> Designator | None:
        """The grounding taken last."""
        return self._levels[self._level].current

    @property
    def taken(self) -> int:
        """Groundings taken over all levels."""
        return sum(g.taken for g in self._levels)

    def next(self) -> Designator:
        """The next grounding."""
        return self._advance(None)

    def next_different(self, prop: str) -> Designator:
        """The next grounding with a different ``prop`` (on this level, else the next level's first)."""
        return self._advance(prop)

    def _advance(self, prop: str | None) -> Designator:
        groundings = self._levels[self._level]
        try:
            return groundings.next() if prop is None or not groundings.taken else groundings.next_different(prop)
        except DesignatorGroundingFailed:
            if self._level + 1 >= len(self._levels):
                raise
        self._level += 1
        return self._advance(None)


def relaxation_levels(action: Designator, relaxation: Sequence[Sequence[str]]) -> list[Designator]:
    """The descriptions :class:`RelaxingGroundings` walks through, most constrained first.

    ``action``'s ``prefer`` property (an action description) holds soft constraints, e.g. the
    target pose a projection chose on the ``table`` the action asks for: the first level
    replaces the action's properties by all of them, each later level drops the next group of
    ``relaxation`` (back to the action's own value, or to none), the last is ``action`` without
    preferences. Equal neighbours are merged; without ``prefer``: ``[action]``.
    """
    prefer = action.get("prefer")
    base = action.without("prefer")
    if not isinstance(prefer, Designator):
        return [base]
    soft = prefer.properties
    levels = [base.augmented(soft) if soft else base]
    for group in relaxation:
        keys = {normalize_key(k) for k in group}
        soft = {k: v for k, v in soft.items() if k not in keys}
        levels.append(base.augmented(soft) if soft else base)
    if levels[-1] != base:
        levels.append(base)
    return [d for i, d in enumerate(levels) if i == 0 or d != levels[i - 1]]


def action_grounding(
    action: Designator,
    reasoning: Reasoning,
    registry: RuleRegistry,
    on_take: Callable[[Designator], None] | None = None,
) -> Groundings:
    """All groundings of ``action`` by the rules registered for its type, lazily."""
    return Groundings(action, registry.rules_for(action.type or ""), reasoning, on_take)
