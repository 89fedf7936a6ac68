"""Property tests of the service and goal boundaries (issue 16): a clear refusal or a sane value, nothing else."""

from __future__ import annotations

import math

from foresight.belief import BeliefState, ObjectBelief
from foresight.geometry import Pose
from foresight_interfaces.action import Transport
from foresight_ros.goals import InvalidGoal, validate_transport
from foresight_ros.request_checks import (
    InvalidRequest,
    checked_belief,
    checked_height,
    checked_name,
    checked_opening,
    checked_pose,
)
from foresight_world.scenario import load_scenario
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings
from hypothesis import strategies as st

SCENARIO = load_scenario("breakfast")
TYPES = sorted({o.type for o in SCENARIO.objects})
LOCATIONS = sorted(SCENARIO.locations)
FAST = settings(max_examples=100, deadline=None, derandomize=True)

numbers = st.floats(allow_nan=True, allow_infinity=True, width=64)
words = st.one_of(st.sampled_from([*TYPES, *LOCATIONS, "left", "right", "top", "front", ""]), st.text(max_size=80))


def _stamped(frame: str, values: list[float]) -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id = frame
    p, q = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z, q.x, q.y, q.z, q.w = values
    return msg


poses = st.builds(
    _stamped, st.sampled_from(["map", "", "odom", "base_link"]), st.lists(numbers, min_size=7, max_size=7)
)


@FAST
@given(
    object_type=words,
    search=words,
    target=words,
    arm=words,
    grasp=words,
    runs=st.integers(-(2**31), 2**31 - 1),
    pose=st.one_of(st.none(), poses),
)
def test_transport_goals_are_refused_clearly_or_valid(object_type, search, target, arm, grasp, runs, pose) -> None:
    goal = Transport.Goal(object_type=object_type, search_location=search, target_location=target, arm=arm, grasp=grasp)
    goal.projection_runs = runs
    if pose is not None:
        goal.target_pose = pose
    try:
        request = validate_transport(goal, TYPES, LOCATIONS, lambda _: ["top", "front"], SCENARIO.locations)
    except InvalidGoal as error:
        assert str(error) and len(str(error)) < 400
        return
    assert request.object_type in TYPES
    assert request.arm in (None, "left", "right")
    assert request.target_location in (None, *LOCATIONS)
    if request.target_pose is not None:
        assert all(math.isfinite(v) for v in (*request.target_pose.position, *request.target_pose.orientation))


@FAST
@given(pose=poses)
def test_motion_poses_are_refused_clearly_or_finite_in_map(pose: PoseStamped) -> None:
    try:
        checked = checked_pose(pose)
    except InvalidRequest as error:
        assert str(error)
        return
    assert checked.frame == "map" or pose.header.frame_id == ""
    assert all(math.isfinite(v) and abs(v) <= 1000.0 for v in checked.position)
    assert abs(math.sqrt(sum(v * v for v in checked.orientation)) - 1.0) <= 1e-3


@FAST
@given(value=numbers)
def test_ranges_are_refused_not_clamped(value: float) -> None:
    for check, lo, hi in ((checked_height, 0.0115, 0.325), (checked_opening, 0.0, 0.10)):
        try:
            assert lo <= check(value) <= hi and check(value) == value
        except InvalidRequest:
            assert not (math.isfinite(value) and lo <= value <= hi)


@FAST
@given(text=st.text(max_size=200))
def test_names_are_short_and_printable(text: str) -> None:
    try:
        assert checked_name(text, "name", empty=True) == text
    except InvalidRequest:
        assert len(text) > 64 or not text.isprintable()


@FAST
@given(
    robot=st.lists(numbers, min_size=7, max_size=7),
    joints=st.dictionaries(st.sampled_from(["torso_lift_joint", "head_pan_joint", "r_wrist_roll_joint"]), numbers),
    objects=st.lists(st.lists(numbers, min_size=7, max_size=7), max_size=4),
)
def test_beliefs_are_refused_clearly_or_showable(robot, joints, objects) -> None:
    belief = BeliefState(
        robot_pose=Pose(tuple(robot[:3]), tuple(robot[3:])),
        joint_positions=joints,
        objects={
            f"cup-{i}": ObjectBelief(f"cup-{i}", "cup", Pose(tuple(v[:3]), tuple(v[3:]))) for i, v in enumerate(objects)
        },
    )
    try:
        checked_belief(belief)
    except InvalidRequest as error:
        assert str(error)
        return
    assert all(math.isfinite(v) for v in (*belief.robot_pose.position, *belief.robot_pose.orientation))
    assert all(math.isfinite(v) for v in joints.values())
