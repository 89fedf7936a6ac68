"""The fetch-and-deliver plans (CRAM's hierarchy) and :func:`default_library`, built explicitly here."""

from __future__ import annotations

from ..costs import expected_robot_time
from ..introspection import pick_best_parameters_by_distance
from ..library import PlanLibrary
from .delivering import DELIVERING_RULES, delivering
from .fetching import FETCHING_RULES, fetching
from .manipulation import PICKING_UP_RULES, PLACING_RULES, picking_up, placing
from .motions import LOOKING_RULES, MOTION_PLANS, NAVIGATING_RULES, looking, navigating
from .searching import SEARCHING_RULES, searching
from .transporting import FETCH_AND_DELIVER, fetch_and_deliver, transporting

__all__ = ["default_library"]


def default_library() -> PlanLibrary:
    """Every plan of the package with its rules, the ``fetch-and-deliver`` segment and the cost functions.

    A fresh value: extend it with :meth:`PlanLibrary.with_plan` (and friends) without touching it.
    """
    with_rules = {navigating: NAVIGATING_RULES, looking: LOOKING_RULES}
    return PlanLibrary.of(
        [
            (transporting, ()),
            (searching, SEARCHING_RULES),
            (fetching, FETCHING_RULES),
            (delivering, DELIVERING_RULES),
            (picking_up, PICKING_UP_RULES),
            (placing, PLACING_RULES),
            *((p, with_rules.get(p, ())) for p in MOTION_PLANS),
        ],
        segments={FETCH_AND_DELIVER: fetch_and_deliver},
        costs={f.__name__: f for f in (pick_best_parameters_by_distance, expected_robot_time)},
    )
