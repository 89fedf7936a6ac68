"""BeliefState.furniture: kept through plain data and belief samples; absent, the data reads as before."""

from __future__ import annotations

from dataclasses import replace

from foresight.belief import BeliefState, ObjectBelief
from foresight.belief_sampling import diagonal_covariance, sample_belief
from foresight.geometry import Pose

FURNITURE = {
    "counter": Pose.from_xy_yaw(0.912, 3.689, 0.007, 0.45),
    "table": Pose.from_xy_yaw(0.391, 1.614, -0.004, 0.37),
}


def _belief(**fields: object) -> BeliefState:
    milk = ObjectBelief("milk-1", "milk", Pose.from_xy_yaw(1.0, 3.5, 0.3, 0.98), diagonal_covariance(x=0.02))
    base = BeliefState(
        robot_pose=Pose.from_xy_yaw(1.0, 2.9, 1.57),
        joint_positions={"torso_lift_joint": 0.2},
        objects={"milk-1": milk},
        robot_covariance=diagonal_covariance(x=0.01, y=0.01),
    )
    return replace(base, **fields)  # type: ignore[arg-type]


def test_furniture_survives_plain_data() -> None:
    belief = _belief(furniture=dict(FURNITURE))
    data = belief.to_data()
    assert set(data["furniture"]) == set(FURNITURE)  # type: ignore[arg-type]
    back = BeliefState.from_data(data)
    assert back == belief
    assert back.furniture == FURNITURE


def test_a_belief_without_furniture_writes_and_reads_as_before() -> None:
    belief = _belief()
    data = belief.to_data()
    assert "furniture" not in data
    assert set(data) == {"robot_pose", "joint_positions", "objects", "held", "robot_covariance"}
    assert BeliefState.from_data(data) == belief
    assert BeliefState.from_data(data).furniture == {}


def test_belief_samples_keep_the_furniture() -> None:
    belief = _belief(furniture=dict(FURNITURE))
    sample = sample_belief(belief, seed=7)
    assert sample.furniture == FURNITURE
    assert sample.objects["milk-1"].pose != belief.objects["milk-1"].pose  # the sample did draw
    assert sample_belief(_belief(), seed=7).objects == sample.objects  # furniture takes no draw
