"""Tree ids and seeds, from one place.

The executive names the real tree of its n-th goal ``real/<n>``; the projection runs of the
k-th top-level task of that tree are ``projection/<n>-<k>/<run>``; a goal's reasoning seed is
``seed + 1000·n + k``. Within one projection, run i of K×M runs starts from ``base + i``, and
belief sample j (≥ 1) is drawn with :func:`sample_seed`, the same for every candidate.
"""

from __future__ import annotations

__all__ = [
    "REAL_PREFIX",
    "goal_seed",
    "projection_prefix",
    "projection_tree_id",
    "real_tree_id",
    "run_seed",
    "sample_seed",
]

REAL_PREFIX = "real"
"""Real trees are ``real/<goal>``; every other tree is a projection run's."""


def real_tree_id(goal: int) -> str:
    """The real tree of the executive's ``goal``-th goal (from 1)."""
    return f"{REAL_PREFIX}/{goal}"


def projection_prefix(real_tree: str, root_index: int) -> str:
    """The run-tree prefix of the projections under top-level task ``root_index`` of tree ``real_tree``."""
    return f"projection/{real_tree.split('/', 1)[-1]}-{root_index}"


def projection_tree_id(prefix: str, run_index: int) -> str:
    """The tree of projection run ``run_index``."""
    return f"{prefix}/{run_index}"


def goal_seed(seed: int, goal: int, root_index: int) -> int:
    """The reasoning seed of top-level task ``root_index`` of goal ``goal`` in a scenario run with ``seed``."""
    return seed + goal * 1000 + root_index


def run_seed(base_seed: int, offset: int) -> int:
    """The reasoning seed of the run ``offset`` places after the projection's first (K×M grid order)."""
    return base_seed + offset


def sample_seed(base_seed: int, sample: int) -> int:
    """The seed of belief sample ``sample`` (≥ 1) of a projection whose runs start at ``base_seed``.

    The same for every candidate of that projection, so candidates are compared on the same worlds.
    """
    return (base_seed * 1_000_003 + 7_919 * sample) & 0xFFFFFFFF
