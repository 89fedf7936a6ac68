"""Plan segments by name: what a projection worker in another process needs to rebuild a body.

A projected body cannot cross a process boundary as a closure. A :class:`Segment` names a
body factory of the plan library (:class:`foresight.library.PlanLibrary`) and carries its
arguments as plain data, so a projection worker (``projection_world`` node, possibly on
another host) builds the very same body from it, and the real run builds its body from the
same segment.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .plain import PlainData

__all__ = ["Segment", "SegmentBody", "SegmentFactory"]

SegmentBody = Callable[[Mapping[str, Any]], Any]
"""A ``with_projected_task_tree`` body: ``body(bindings)``."""

SegmentFactory = Callable[[Mapping[str, PlainData]], SegmentBody]
"""``factory(arguments) -> body``; ``ValueError`` for bad arguments."""


@dataclass(frozen=True)
class Segment:
    """A plan segment of the library and its arguments (JSON-able plain data)."""

    name: str
    arguments: Mapping[str, PlainData] = field(default_factory=dict)
