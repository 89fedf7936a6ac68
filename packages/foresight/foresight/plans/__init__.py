"""The fetch-and-deliver plans (CRAM's hierarchy) and the default plan library."""

from __future__ import annotations

from ..language import Plan

__all__ = ["default_plans"]


def default_plans() -> dict[str, Plan]:
    """Action type → plan for every plan of the package (a fresh dict; extend or override freely)."""
    from .delivering import delivering
    from .fetching import fetching
    from .manipulation import picking_up, placing
    from .motions import MOTION_PLANS
    from .searching import searching
    from .transporting import transporting

    plans = [transporting, searching, fetching, delivering, picking_up, placing, *MOTION_PLANS]
    return {p.action_type: p for p in plans}
