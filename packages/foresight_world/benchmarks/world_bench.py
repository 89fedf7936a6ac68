"""Per-call medians of foresight_world's geometric reasoning and projected motions (no ROS).

Run from the repository root::

    PYTHONPATH=packages/foresight:packages/foresight_world python packages/foresight_world/benchmarks/world_bench.py
"""

from __future__ import annotations

import itertools
import math
import random
import statistics
import time
from collections.abc import Callable

from foresight.failures import PlanFailure
from foresight.geometry import Pose
from foresight_world.collision import robot_collisions
from foresight_world.kinematics import Kinematics
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.projection import ProjectionEngine
from foresight_world.stability import is_stable
from foresight_world.visibility import is_visible
from foresight_world.world import World

PICK_BASE = Pose.from_xy_yaw(1.05, 2.99, math.pi / 2)
ARM, GRASP, OBJECT, TYPE = "right", "back", "cereal-1", "cereal"


def median_ms(fn: Callable[[], object], n: int) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1000.0 * statistics.median(times)


def main() -> None:
    world = World("breakfast")
    engine = ProjectionEngine(world)
    k = GeometricKnowledge(world)
    kin = Kinematics()
    world.set_base_pose(PICK_BASE)
    obj = world.object_pose(OBJECT)
    grasp = k.reaching_trajectory(TYPE, ARM, GRASP, obj)[-1]
    torso = world.joint_position("torso_lift_joint")
    seed = [0.0] * 7
    far = Pose((1.0, 4.6, 1.0))
    target = world.scenario.targets[OBJECT].pose

    def pick() -> None:
        engine.navigate(PICK_BASE)
        engine.set_gripper(ARM, k.gripper_opening(TYPE))
        reach = k.reaching_trajectory(TYPE, ARM, GRASP, world.object_pose(OBJECT))
        engine.move_arm(ARM, reach)
        engine.grip(ARM, k.grasping_force(TYPE))
        engine.move_arm(ARM, k.lifting_trajectory(TYPE, ARM, GRASP, reach))
        engine.park_arm(ARM)

    def place(base: Pose) -> None:
        engine.navigate(base)
        put = k.putting_trajectory(TYPE, ARM, GRASP, target)
        engine.move_arm(ARM, put)
        engine.set_gripper(ARM, 0.09)
        engine.move_arm(ARM, k.retracting_trajectory(TYPE, ARM, GRASP, put))
        engine.park_arm(ARM)

    place_base = None
    with world.saved():
        pick()
        for base in itertools.islice(k.robot_base_locations(target, "reach", random.Random(0)), 30):
            with world.saved():
                try:
                    place(base)
                except PlanFailure:
                    continue
                place_base = base
                break
    assert place_base is not None, "no placing base pose found"
    look = Pose((1.0, 3.6, 0.95))

    def transport() -> None:
        engine.navigate(Pose.from_xy_yaw(1.0, 2.6, math.pi / 2))
        engine.look_at(look)
        engine.detect(TYPE)
        pick()
        place(place_base)

    def projected(fn: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            with world.saved():
                fn()

        return run

    def collide() -> None:
        world.set_joint_positions({"r_elbow_flex_joint": -0.5})
        robot_collisions(world)

    rows = [
        ("IK (reachable, one arm)", median_ms(lambda: kin.ik(ARM, PICK_BASE, grasp, torso, seed), 200)),
        ("IK (unreachable)", median_ms(lambda: kin.ik(ARM, PICK_BASE, far, torso, seed), 200)),
        (
            "set joints + collision check",
            median_ms(collide, 500),
        ),
        ("visibility of an object", median_ms(lambda: is_visible(world, OBJECT), 200)),
        ("stability of a placement", median_ms(lambda: is_stable(world, "cup-1"), 200)),
        ("save + restore", median_ms(projected(lambda: None), 500)),
        ("projected pick-up", median_ms(projected(pick), 50)),
        ("projected transport (motions)", median_ms(projected(transport), 50)),
    ]
    print(f"{'call':34s} median")
    for name, ms in rows:
        print(f"{name:34s} {ms:7.2f} ms")
    world.close()


if __name__ == "__main__":
    main()
