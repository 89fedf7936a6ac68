"""ProjectionWorker: runs projection jobs from the belief alone, whatever the previous run left behind."""

from dataclasses import replace

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.designators import a_location, an_action, an_object
from foresight.introspection import fetch_and_deliver_parameters
from foresight.projection_contract import ProjectionJob
from foresight.segments import Segment
from foresight_world import pr2
from foresight_world.worker import ProjectionWorker
from foresight_world.world import World


def _cereal_job(seed: int) -> ProjectionJob:
    truth = World("breakfast")
    pose = truth.object_pose("cereal-1")
    belief = BeliefState(robot_pose=truth.base_pose(), objects={"cereal-1": ObjectBelief("cereal-1", "cereal", pose)})
    truth.close()
    found = an_object(type="cereal", name="cereal-1", location=pose)
    action = an_action(type="transporting", object=an_object(type="cereal"), target=a_location(on="table"))
    segment = Segment("fetch-and-deliver", {"object": found.to_data(), "action": action.to_data()})
    return ProjectionJob(0, "projection/test/0", seed, belief, segment, "transporting", action)


def _outcome(worker: ProjectionWorker, job: ProjectionJob) -> tuple[object, ...]:
    result = worker.project(job)
    tree, failure = result.tree, result.failure
    assert result.worker == "in-process" and result.worker_time > 0
    root = tree.roots[0]
    return (
        failure,
        [(n.path, str(n.status), n.failure_type) for n in tree],
        fetch_and_deliver_parameters(tree, root.path),
    )


def test_a_job_does_not_see_what_the_previous_run_left_behind() -> None:
    worker = ProjectionWorker("breakfast")
    try:
        job = _cereal_job(seed=3)
        first = _outcome(worker, job)
        assert first[0] is None and first[2] is not None, "the cereal should be projected to succeed"
        # The last run moved the arms and the cereal; the belief says nothing about the joints.
        worker.world.set_joint_positions({n: 0.0 for n in pr2.ARM_JOINTS["right"]})
        assert _outcome(worker, job) == first
    finally:
        worker.close()


def test_reset_puts_joints_the_belief_leaves_out_back_to_their_start() -> None:
    worker = ProjectionWorker("breakfast")
    try:
        start = worker.world.joint_positions()
        worker.world.set_joint_positions({"torso_lift_joint": 0.3, "head_pan_joint": 0.5})
        worker.reset(BeliefState(robot_pose=worker.world.base_pose(), joint_positions={"head_tilt_joint": 0.2}))
        now = worker.world.joint_positions()
        assert now["torso_lift_joint"] == pytest.approx(start["torso_lift_joint"])
        assert now["head_pan_joint"] == pytest.approx(start["head_pan_joint"])
        assert now["head_tilt_joint"] == pytest.approx(0.2)
    finally:
        worker.close()


def test_leftovers_of_many_beliefs_do_not_pile_up_and_the_next_job_is_unchanged() -> None:
    """5 000 objects sent over 50 requests leave at most MAX_BODIES bodies; the cereal projects the same."""
    from foresight.geometry import Pose
    from foresight_world.worker import MAX_BODIES

    worker = ProjectionWorker("breakfast")
    try:
        job = _cereal_job(seed=3)
        before = _outcome(worker, job)
        for batch in range(50):
            objects = {
                f"junk-{batch}-{i}": ObjectBelief(f"junk-{batch}-{i}", "cup", Pose.from_xy_yaw(2.0, 0.5, 0.0, z=0.05))
                for i in range(100)
            }
            worker.reset(BeliefState(robot_pose=worker.world.base_pose(), objects=objects))
            assert len(worker.world.bodies) <= MAX_BODIES + 100
        assert worker.rebuilds >= 40
        assert _outcome(worker, job) == before
    finally:
        worker.close()


def test_a_job_that_names_a_reach_margin_gets_it_and_the_next_job_the_workers_own() -> None:
    worker = ProjectionWorker("breakfast", reach_margin=0.15)
    fresh = ProjectionWorker("breakfast", reach_margin=0.0)
    try:
        job = _cereal_job(seed=3)
        widened = _outcome(worker, replace(job, reach_margin=0.0))
        assert worker.engine.reach_margin == 0.0
        assert widened == _outcome(fresh, job)  # as a worker without a margin
        own = _outcome(worker, job)
        assert worker.engine.reach_margin == 0.15
        assert own != widened, "a 15 cm margin should change the cereal's runs"
    finally:
        worker.close()
        fresh.close()
