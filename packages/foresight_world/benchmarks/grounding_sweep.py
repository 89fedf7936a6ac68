"""Which groundings work? Projects pick-and-place for every object, arm and grasp from a few costmap base samples.

Run from the repository root, with ``PYTHONPATH=packages/foresight:packages/foresight_world``::

    python packages/foresight_world/benchmarks/grounding_sweep.py [scenario]

Prints, per object/arm/grasp, how many of 3 seeds found a working pick and place within 8 base samples each.
"""

import random
import sys
import time

from foresight.failures import PlanFailure
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.projection import ProjectionEngine
from foresight_world.world import World

scen = sys.argv[1] if len(sys.argv) > 1 else "breakfast"
w = World(scen)
e = ProjectionEngine(w)
k = GeometricKnowledge(w)


def pick(name, arm, grasp, rng, tries=8):
    t = w.types[name]
    pose = w.object_pose(name)
    fails = []
    for i, base in enumerate(k.robot_base_locations(pose, "reach", rng)):
        if i >= tries:
            break
        try:
            e.navigate(base)
            e.move_torso(0.3)
            e.set_gripper(arm, k.gripper_opening(t))
            reach = k.reaching_trajectory(t, arm, grasp, pose)
            e.move_arm(arm, reach)
            e.grip(arm, k.grasping_force(t))
            e.move_arm(arm, k.lifting_trajectory(t, arm, grasp, reach))
            e.park_arm(arm)
            return i, fails
        except PlanFailure as f:
            fails.append(f.name)
            w.detach(arm)
            e.park_arm(arm)
    return None, fails


def place(name, arm, grasp, rng, tries=8):
    t = w.types[name]
    target = w.scenario.targets[name].pose
    fails = []
    for i, base in enumerate(k.robot_base_locations(target, "reach", rng)):
        if i >= tries:
            break
        try:
            e.navigate(base)
            put = k.putting_trajectory(t, arm, grasp, target)
            e.move_arm(arm, put)
            e.set_gripper(arm, 0.09)
            e.move_arm(arm, k.retracting_trajectory(t, arm, grasp, put))
            e.park_arm(arm)
            return i, fails
        except PlanFailure as f:
            fails.append(f.name)
    return None, fails


t0 = time.perf_counter()
for o in w.scenario.objects:
    for arm in ("left", "right"):
        for g in k.grasps(o.type):
            res = []
            for seed in range(3):
                with w.saved():
                    rng = random.Random(seed)
                    i, f1 = pick(o.name, arm, g, rng)
                    j, f2 = (None, [])
                    if i is not None:
                        j, f2 = place(o.name, arm, g, rng)
                        ok = j is not None and w.object_pose(o.name).distance_to(w.scenario.targets[o.name].pose) < 0.03
                    else:
                        ok = False
                    res.append((i, j, ok, len(f1) + len(f2), (f1 + f2)[:2]))
            print(f"{o.name:9s} {arm:5s} {g:10s} works {sum(r[2] for r in res)}/3  failures {[r[3] for r in res]}")
print("time", time.perf_counter() - t0)
