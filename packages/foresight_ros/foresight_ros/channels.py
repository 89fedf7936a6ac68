"""Names of the real and projection channels (the sleepwalking rule lives here).

Real motions are served under ``/pr2``, real perception under ``/perception``. Projection
lives under ``/projection``: worker ``w`` serves whole projected runs on
``/projection/<w>/project`` and every worker publishes its runs' trees on
``/projection/task_tree``. The executive's real process modules are the only client of the real
channels, and no projection worker has a client of any: projecting cannot move the robot.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "PROJECTION_PREFIX",
    "PROJECTION_TASK_TREE_TOPIC",
    "REAL",
    "TASK_TREE_TOPIC",
    "Channels",
    "project_service",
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


def project_service(worker: str) -> str:
    """The projection service of worker ``worker``, e.g. ``/projection/w0/project``."""
    return f"{PROJECTION_PREFIX}/{worker}/project"
