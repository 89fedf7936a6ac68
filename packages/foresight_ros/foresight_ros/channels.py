"""Names of the real and projection channels (the sleepwalking rule lives here).

Real motions are served under ``/pr2``, real perception under ``/perception``; projection
worker ``w`` serves the very same interfaces under ``/projection/<w>/pr2`` and
``/projection/<w>/perception``, plus ``/projection/<w>/sync_belief``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "PROJECTION_PREFIX",
    "PROJECTION_TASK_TREE_TOPIC",
    "REAL",
    "TASK_TREE_TOPIC",
    "Channels",
    "projection_channels",
]

PROJECTION_PREFIX = "/projection"
TASK_TREE_TOPIC = "/executive/task_tree"
PROJECTION_TASK_TREE_TOPIC = "/projection/task_tree"


@dataclass(frozen=True)
class Channels:
    """Where one robot — real or imagined — takes motion and perception requests."""

    motion: str
    perception: str

    def motion_service(self, name: str) -> str:
        """E.g. ``/pr2/navigate``."""
        return f"{self.motion}/{name}"

    def perception_service(self, name: str) -> str:
        """E.g. ``/perception/detect``."""
        return f"{self.perception}/{name}"


REAL = Channels(motion="/pr2", perception="/perception")


def projection_channels(worker: str) -> Channels:
    """The channels of projection worker ``worker`` (e.g. ``w0``)."""
    return Channels(motion=f"{PROJECTION_PREFIX}/{worker}/pr2", perception=f"{PROJECTION_PREFIX}/{worker}/perception")
