"""Plan segments by name: what a projection worker in another process needs to rebuild a body.

``with_projected_task_tree`` gets its body as a closure, which cannot cross a process
boundary. A :class:`Segment` names a registered body factory and carries its arguments as
plain data, so a projection worker (``projection_world`` node, possibly on another host)
builds the very same body from it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .plain import PlainData

__all__ = ["Segment", "SegmentBody", "register_segment", "segment_body", "segment_names"]

SegmentBody = Callable[[Mapping[str, Any]], Any]
"""A ``with_projected_task_tree`` body: ``body(bindings)``."""

SegmentFactory = Callable[[Mapping[str, PlainData]], SegmentBody]

_FACTORIES: dict[str, SegmentFactory] = {}


@dataclass(frozen=True)
class Segment:
    """A registered plan segment and its arguments (JSON-able plain data)."""

    name: str
    arguments: Mapping[str, PlainData] = field(default_factory=dict)


def register_segment(name: str) -> Callable[[SegmentFactory], SegmentFactory]:
    """Decorator: register ``factory(arguments) -> body`` as segment ``name``."""

    def register(factory: SegmentFactory) -> SegmentFactory:
        if name in _FACTORIES and _FACTORIES[name] is not factory:
            raise ValueError(f"segment {name!r} is already registered")
        _FACTORIES[name] = factory
        return factory

    return register


def _load_plans() -> None:
    from .plans import default_plans  # the plan library registers its segments on import

    default_plans()


def segment_names() -> list[str]:
    """Names of every registered segment (the plan library's included)."""
    _load_plans()
    return sorted(_FACTORIES)


def segment_body(segment: Segment) -> SegmentBody:
    """The body of ``segment``; ``KeyError`` for an unknown name, ``ValueError`` for bad arguments."""
    _load_plans()
    try:
        factory = _FACTORIES[segment.name]
    except KeyError:
        raise KeyError(f"unknown plan segment {segment.name!r}; known: {', '.join(sorted(_FACTORIES))}") from None
    return factory(segment.arguments)
