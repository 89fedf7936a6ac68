"""``ros2 run foresight_ros projection_world``: one projection worker under /projection/<worker>/.

It serves the same motion and perception interfaces as the real side, executed by teleporting
through key poses in its own pybullet world, and resets that world from the executive's belief
on /projection/<worker>/sync_belief. Start as many as you like, each with its own ``worker``.
"""

from __future__ import annotations

import sys
from typing import Any

from foresight_interfaces.srv import SyncBelief
from foresight_world.projection import ProjectionEngine
from foresight_world.world import World
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node

from ..channels import PROJECTION_PREFIX, projection_channels
from ..conversions import belief_from_msg
from ..parameters import declare
from ..process_module_server import ProcessModuleServer
from ..runtime import run_node

__all__ = ["ProjectionWorldNode", "main"]


class ProjectionWorldNode(Node):
    """A projection world: belief in, teleported motions and perception out."""

    def __init__(self) -> None:
        super().__init__("projection_world")
        scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (its semantic map is used)")
        self.worker = declare(self, "worker", "w0", "Worker name: services live under /projection/<worker>/")
        self._world = World(scenario, objects=False)
        self._engine = ProjectionEngine(self._world)
        # One world, one thread at a time: all services share a mutually exclusive group.
        group = MutuallyExclusiveCallbackGroup()
        self._server = ProcessModuleServer(
            self, projection_channels(self.worker), group, motions=self._engine, perception=self._engine
        )
        self.create_service(
            SyncBelief, f"{PROJECTION_PREFIX}/{self.worker}/sync_belief", self._sync, callback_group=group
        )
        self.get_logger().info(f"projection world {self.worker} ready under {PROJECTION_PREFIX}/{self.worker}/")

    def _sync(self, request: SyncBelief.Request, response: SyncBelief.Response) -> Any:
        try:
            self._world.apply_belief(belief_from_msg(request.belief))
            response.success = True
        except (ValueError, KeyError) as error:
            response.success = False
            response.message = f"cannot apply belief: {error}"
        return response

    def destroy_node(self) -> None:
        """Release the world."""
        self._world.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(ProjectionWorldNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
