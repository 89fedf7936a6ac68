"""Searching: look at the search locations one after the other until the object is seen.

A perception failure moves on to the next search location, a navigation or looking failure
to the next base pose; after :data:`SEARCH_RETRIES` retries searching gives up with
``object-nowhere-to-be-found``.
"""

from __future__ import annotations

from ..designators import Designator, an_action
from ..failures import (
    DesignatorGroundingFailed,
    LookingFailure,
    NavigationFailure,
    ObjectNowhereToBeFound,
    PerceptionFailure,
    PlanFailure,
)
from ..language import RetryCounter, groundings, perform, plan
from ..library import PlanRules
from ..rule_library import search_location, search_robot_location

__all__ = ["SEARCHING_RULES", "SEARCH_RETRIES", "searching"]

SEARCH_RETRIES = 9
SEARCHING_RULES: PlanRules = (("search-location", search_location), ("robot-location", search_robot_location))
"""Searching grounds a point to look at, then a base location to look from."""


@plan("searching")
def searching(action: Designator) -> Designator:
    """Find ``object`` at ``location``; returns its description with ``name`` and ``location``."""
    obj: Designator = action["object"]
    solutions = groundings(action)
    retries = RetryCounter("search", SEARCH_RETRIES)
    try:
        g = solutions.next()
    except DesignatorGroundingFailed as e:
        raise ObjectNowhereToBeFound(f"nowhere to search for {obj}") from e
    while True:
        failure: PlanFailure
        different: str | None
        try:
            perform(an_action(type="navigating", location=g["robot-location"]))
            perform(an_action(type="looking", target=g["search-location"]))
            found: Designator = perform(an_action(type="detecting", object=obj))
            return found
        except PerceptionFailure as f:
            failure, different = f, "search-location"
        except (NavigationFailure, LookingFailure) as f:
            failure, different = f, None
        if not retries.consume():
            raise ObjectNowhereToBeFound(f"searched {SEARCH_RETRIES + 1} times: {failure.name}") from failure
        try:
            g = solutions.next() if different is None else solutions.next_different(different)
        except DesignatorGroundingFailed:
            raise ObjectNowhereToBeFound(f"no further search location after {failure.name}") from failure
