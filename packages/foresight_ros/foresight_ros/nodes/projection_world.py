"""``ros2 run foresight_ros projection_world``: one projection worker, /projection/<worker>/project.

Each request is one projection run: the worker resets its own pybullet world to the belief it
is sent, runs the named plan segment (``foresight.segments``) against teleporting projection
process modules and its own geometric reasoning, answers with the run's whole task tree and
publishes that tree on /projection/task_tree (the final state of every task, one
TaskTreeEvent each: a run takes a few tens of milliseconds, and publishing every intermediate
state would cost more than the geometry; while no subscriber is matched, nothing is published).
It has no client of any real channel, so projecting can never move the robot. Start as many
as you like, each with its own ``worker`` name, on this host or any other on the same ROS domain. Its ghosts
(/projection/<worker>/scene) show one projection at a time; /projection/<worker>/clear_scene
(``std_srvs/Trigger``, called by the executive when a goal starts) clears them.
"""

from __future__ import annotations

import sys
import time
import traceback
from typing import Any

from foresight_interfaces.srv import Project
from foresight_world.projection import REACH_MARGIN
from foresight_world.worker import ProjectionWorker
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from std_srvs.srv import Trigger

from ..channels import PROJECTION_TASK_TREE_TOPIC, clear_scene_service, project_service
from ..conversions import job_from_request, tree_to_snapshot
from ..conversions.projection import MAX_REACH_MARGIN
from ..parameters import declare
from ..request_checks import checked_belief
from ..runtime import run_node
from ..scenes import ProjectionScene
from ..task_tree_publisher import TaskTreePublisher

__all__ = ["ProjectionWorldNode", "main"]


class ProjectionWorldNode(Node):
    """A projection world: a job in, a projected run's task tree out."""

    def __init__(self) -> None:
        super().__init__("projection_world")
        scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (its semantic map is used)")
        self.worker = declare(self, "worker", "w0", "Worker name: the service is /projection/<worker>/project")
        margin = declare(
            self,
            "reach_margin",
            REACH_MARGIN,
            "Metres the base may be off (away from a waypoint) while projection still counts it reachable; 0 = off",
            float_range=(0.0, MAX_REACH_MARGIN),
        )
        scene = declare(
            self, "projection_scene", True, "Publish each run's key frames as ghosts on /projection/<worker>/scene"
        )
        self._worker = ProjectionWorker(scenario, reach_margin=margin, name=self.worker, key_frames=scene)
        self._scene = ProjectionScene(self, self.worker, self._worker.world.scenario, enabled=scene)
        self._events = TaskTreePublisher(self, PROJECTION_TASK_TREE_TOPIC)
        self.runs = 0
        # One world, one run at a time.
        self.create_service(
            Project, project_service(self.worker), self._project, callback_group=MutuallyExclusiveCallbackGroup()
        )
        # Its own group: answered at once, also while a run projects (the clear waits in the ghost queue).
        self.create_service(
            Trigger, clear_scene_service(self.worker), self._clear, callback_group=MutuallyExclusiveCallbackGroup()
        )
        self.get_logger().info(
            f"projection world {self.worker} ready: {project_service(self.worker)} (reach margin {margin:.3f} m)"
        )

    def _project(self, request: Project.Request, response: Project.Response) -> Any:
        started = time.perf_counter()
        try:
            job = job_from_request(request)
            checked_belief(job.belief)
            with self._scene.running():  # no ghosts are built while a run projects
                result = self._worker.project(job)
        except (KeyError, ValueError) as error:  # a bad request or segment, bad arguments, a belief we cannot apply
            response.error = f"{type(error).__name__}: {error}"
            self.get_logger().warn(f"projection request {request.tree_id!r} refused: {response.error}")
            return response
        except Exception as error:  # a defect in a plan or the world: answer, log, keep serving
            response.error = f"{type(error).__name__}: {error}"
            self.get_logger().error(f"projection run {request.tree_id!r} crashed:\n{traceback.format_exc()}")
            return response
        self.runs += 1
        failure = result.failure
        response.success = failure is None
        if failure is not None:
            response.failure_type, response.failure_message = failure.name, failure.message
        response.tree = tree_to_snapshot(result.tree)
        if self._events.has_subscribers():  # volatile events: with no subscriber they would reach no one
            for task in response.tree.tasks:
                self._events.publish(task)
        self._scene.publish(job, result.tree, failure, self._worker.frames)
        response.wall_time = time.perf_counter() - started
        return response

    def _clear(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """A new goal: the ghosts go once the runs queued before are sent."""
        self._scene.new_goal()
        response.success = True
        response.message = "ghosts cleared after the queued runs" if self._scene.enabled else "projection_scene is off"
        return response

    def destroy_node(self) -> None:
        """Release the world."""
        self.get_logger().info(f"projection world {self.worker}: {self.runs} runs projected")
        self._worker.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(ProjectionWorldNode, args, threads=2)


if __name__ == "__main__":
    sys.exit(main())
