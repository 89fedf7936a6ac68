"""The evaluation-only bounds of projection: the physical limit every projection mode is read against.

``perfect-model``: the projection worlds are built from reality's true geometry instead of the
belief (:attr:`foresight.context.ProjectionSettings.belief_source`). ``clairvoyant``: each
candidate is replayed on an exact copy of reality and the one with the fewest real failures is
chosen (:mod:`foresight.clairvoyant`). Both read what a robot cannot know; only the benchmark's
bound rows use them, alone or together (``perfect-model+clairvoyant``).
"""

from __future__ import annotations

__all__ = ["BOUNDS", "CLAIRVOYANT", "PERFECT_MODEL", "parse_bound"]

PERFECT_MODEL = "perfect-model"
CLAIRVOYANT = "clairvoyant"
BOUNDS = (PERFECT_MODEL, CLAIRVOYANT)
"""The bounds, in the order a combined name lists them."""


def parse_bound(text: str) -> frozenset[str]:
    """``""`` → none; ``"perfect-model+clairvoyant"`` → both. ValueError for anything else."""
    if not text:
        return frozenset()
    names = text.split("+")
    if len(set(names)) != len(names) or not set(names) <= set(BOUNDS) or names != sorted(names, key=BOUNDS.index):
        combos = ", ".join([*BOUNDS, "+".join(BOUNDS)])
        raise ValueError(f"bound must be '' (none) or one of {combos}, not {text!r}")
    return frozenset(names)
