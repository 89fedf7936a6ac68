"""Setting the table: which objects the robot transports, in which order, to which location.

:func:`set_table_plan` reads it off a scenario (the scenario's objects in file order, each
type once, each to the location its target lies on); the executive's SetTable action and the
benchmark both use it, and each object is one :func:`~foresight.plans.transporting.transport`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

__all__ = ["DEFAULT_TARGET", "ScenarioObject", "ScenarioObjects", "SetTablePlan", "set_table_plan"]

DEFAULT_TARGET = "table"
"""Where an object type goes that the plan has no target location for."""


class ScenarioObject(Protocol):
    """What the plan reads of a scenario's object or target (``foresight_world.scenario.ObjectSpec``)."""

    @property
    def name(self) -> str: ...

    @property
    def type(self) -> str: ...

    @property
    def location(self) -> str: ...


class ScenarioObjects(Protocol):
    """What the plan reads of a scenario (``foresight_world.scenario.Scenario``)."""

    @property
    def name(self) -> str: ...

    @property
    def objects(self) -> Sequence[ScenarioObject]: ...

    @property
    def targets(self) -> Mapping[str, ScenarioObject]: ...


@dataclass(frozen=True)
class SetTablePlan:
    """Object types in transport order and each type's target location."""

    order: tuple[str, ...]
    targets: Mapping[str, str] = field(default_factory=dict)
    default_target: str = DEFAULT_TARGET

    def target_of(self, object_type: str) -> str:
        """The location ``object_type`` goes to."""
        return self.targets.get(object_type, self.default_target)

    def steps(self, object_types: Sequence[str] = ()) -> list[tuple[str, str]]:
        """``(object type, target location)`` per transport: of ``object_types`` if given, else of :attr:`order`."""
        return [(t, self.target_of(t)) for t in (object_types or self.order)]

    def untargeted(self) -> list[str]:
        """Object types of the order without a target location of their own."""
        return [t for t in self.order if t not in self.targets]


def set_table_plan(scenario: ScenarioObjects, default_target: str = DEFAULT_TARGET) -> SetTablePlan:
    """The scenario's objects in file order (each type once), each type to its target's location.

    ``ValueError`` when objects of one type go to different locations (transports are by type).
    """
    targets: dict[str, str] = {}
    for obj in scenario.objects:
        target = scenario.targets.get(obj.name)
        if target is None:
            continue
        if targets.setdefault(obj.type, target.location) != target.location:
            raise ValueError(
                f"{scenario.name}: objects of type {obj.type} go to different locations "
                f"({targets[obj.type]}, {target.location}); the executive transports by type"
            )
    order = tuple(dict.fromkeys(o.type for o in scenario.objects))
    return SetTablePlan(order, targets, default_target)
