"""Beliefs a projection worker refuses (issue 16): nonsense never projects as a success."""

from __future__ import annotations

import math

import pytest
from foresight.belief import BeliefState, ObjectBelief
from foresight.geometry import Pose
from foresight_ros.request_checks import MAX_BELIEF_OBJECTS, InvalidRequest, checked_belief

CUP = ObjectBelief("cup-1", "cup", Pose.from_xy_yaw(0.7, 3.5, 0.0, z=0.95))


def test_a_sensible_belief_passes() -> None:
    belief = BeliefState(
        robot_pose=Pose.from_xy_yaw(2.2, 1.6, 1.57),
        joint_positions={"torso_lift_joint": 0.2, "r_forearm_roll_joint": 7.0},
        objects={"cup-1": CUP},
        held={"left": "cup-1"},
    )
    assert checked_belief(belief) is belief


@pytest.mark.parametrize(
    ("belief", "reason"),
    [
        (BeliefState(robot_pose=Pose((math.nan, 0.0, 0.0))), "NaN"),
        (BeliefState(robot_pose=Pose((math.inf, 0.0, 0.0))), "NaN or infinite"),
        (BeliefState(robot_pose=Pose((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0))), "unit quaternion"),
        (BeliefState(joint_positions={"torso_lift_joint": 1e9}), "outside its limits"),
        (BeliefState(joint_positions={"r_forearm_roll_joint": 1e9}), "outside its limits"),
        (BeliefState(joint_positions={"head_pan_joint": math.nan}), "nan"),
        (BeliefState(objects={"cup-1": ObjectBelief("cup-1", "cup", Pose((1e6, 0.0, 0.0)))}), "away"),
        (
            BeliefState(
                objects={f"o{i}": ObjectBelief(f"o{i}", "cup", CUP.pose) for i in range(MAX_BELIEF_OBJECTS + 1)}
            ),
            "objects in the belief",
        ),
        (BeliefState(held={"third": "cup-1"}), "unknown arm"),
        (BeliefState(furniture={"table": Pose((math.nan, 0.0, 0.0))}), "pose of furniture table"),
        (BeliefState(furniture={f"f{i}": CUP.pose for i in range(MAX_BELIEF_OBJECTS + 1)}), "furniture poses"),
    ],
    ids=[
        "nan-pose",
        "inf-pose",
        "zero-quaternion",
        "torso-1e9",
        "roll-1e9",
        "nan-joint",
        "far-object",
        "too-many",
        "arm",
        "nan-furniture",
        "too-much-furniture",
    ],
)
def test_nonsense_beliefs_are_refused(belief: BeliefState, reason: str) -> None:
    with pytest.raises(InvalidRequest, match=reason):
        checked_belief(belief)
