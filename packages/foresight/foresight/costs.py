"""Cost functions beyond the paper's (which is :func:`foresight.introspection.pick_best_parameters_by_distance`).

A cost function rates one projection run from its task tree: ``cost(run_tree, parent_path,
start_pose)``, None when the run cannot be rated; the cheapest successful run wins. The plan
library names them (:func:`foresight.plans.default_library`), and the executive's
``cost_function`` parameter selects one by that name.
"""

from __future__ import annotations

from .geometry import Pose
from .introspection import action_subtask, fetch_and_deliver_parameters, task_outcome
from .task_tree import TaskTree

__all__ = ["ARM_WAYPOINT_TIME", "BASE_SPEED", "BASE_TURN_SPEED", "FIXED_ACTION_TIMES", "expected_robot_time"]

BASE_SPEED = 0.5
"""m/s the base drives (DESIGN §6)."""
BASE_TURN_SPEED = 1.0
"""rad/s the base turns."""
ARM_WAYPOINT_TIME = 1.0
"""Seconds per arm waypoint (joints move ≈ 1 rad/s, about a radian between key poses)."""
FIXED_ACTION_TIMES = {
    "setting-gripper": 1.0,
    "gripping": 1.0,
    "releasing": 1.0,
    "detecting": 1.0,
    "looking": 0.5,
}
"""Seconds a motion of these action types takes, whatever its parameters."""
_ARM_MOTIONS = ("reaching", "grasping", "lifting", "putting", "retracting", "retreating")


def expected_robot_time(tree: TaskTree, parent_path: str | None, start: Pose) -> float | None:
    """The robot time a run's motions would take: base legs, arm waypoints, gripper and perception.

    Every motion the run made counts, also those of attempts that failed later (a run that
    needed a regrasp or a relocation costs more than one that went through at once); motions
    that failed themselves are not counted (they fail before moving). None when the run has no
    successful fetch and deliver.
    """
    if fetch_and_deliver_parameters(tree, parent_path) is None:
        return None
    seconds, base = 0.0, start
    for node, action in action_subtask(tree, parent_path):
        if "succeeded" not in task_outcome(node):
            continue
        kind = action.type or ""
        if kind == "navigating":
            goal = action.get("location")
            if isinstance(goal, Pose):
                seconds += base.distance_to(goal) / BASE_SPEED + abs(base.angle_to(goal)) / BASE_TURN_SPEED
                base = goal
        elif kind in _ARM_MOTIONS:
            seconds += ARM_WAYPOINT_TIME * len(action.get("trajectory") or ())
        else:
            seconds += FIXED_ACTION_TIMES.get(kind, 0.0)
    return seconds
