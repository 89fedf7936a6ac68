"""Beliefs, detections and furniture: foresight_interfaces/BeliefState and ObjectState ↔ :mod:`foresight.belief`."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from foresight.belief import BeliefState, Covariance, FlipHypotheses, ObjectBelief
from foresight.geometry import Pose
from foresight.process_modules import Detection
from foresight_interfaces.msg import BeliefState as BeliefStateMsg
from foresight_interfaces.msg import ObjectState

from .geometry import covariance_from_msg, covariance_to_msg, pose_from_msg, pose_to_msg, seconds_to_stamp

__all__ = [
    "belief_from_msg",
    "belief_to_msg",
    "detection_from_msg",
    "detection_to_msg",
    "furniture_from_msgs",
    "furniture_to_msgs",
]


def _object_state(name: str, otype: str, pose: Pose, covariance: Covariance, flips: FlipHypotheses) -> ObjectState:
    return ObjectState(
        name=name,
        type=otype,
        pose=pose_to_msg(pose),
        covariance=covariance_to_msg(covariance),
        flip_yaws=[float(y) for y, _ in flips],
        flip_probabilities=[float(p) for _, p in flips],
    )


def _flips_from_msg(msg: ObjectState) -> FlipHypotheses:
    return tuple((float(y), float(p)) for y, p in zip(msg.flip_yaws, msg.flip_probabilities, strict=True))


def detection_to_msg(detection: Detection) -> ObjectState:
    """A detection as foresight_interfaces/ObjectState, with its covariance and axis hypotheses."""
    return _object_state(detection.name, detection.type, detection.pose, detection.covariance, detection.flips)


def detection_from_msg(msg: ObjectState) -> Detection:
    """foresight_interfaces/ObjectState → detection in map."""
    return Detection(
        msg.name, msg.type, pose_from_msg(msg.pose), covariance_from_msg(msg.covariance), _flips_from_msg(msg)
    )


def furniture_to_msgs(poses: Mapping[str, Pose]) -> list[ObjectState]:
    """Furniture poses (name → pose in map) as ObjectStates of type ``furniture``."""
    return [ObjectState(name=name, type="furniture", pose=pose_to_msg(pose)) for name, pose in poses.items()]


def furniture_from_msgs(msgs: Iterable[ObjectState]) -> dict[str, Pose]:
    """Inverse of :func:`furniture_to_msgs`."""
    return {m.name: pose_from_msg(m.pose) for m in msgs}


def belief_to_msg(belief: BeliefState, stamp: float = 0.0) -> BeliefStateMsg:
    """Belief state → message."""
    joints = sorted(belief.joint_positions.items())
    held = sorted(belief.held.items())
    return BeliefStateMsg(
        stamp=seconds_to_stamp(stamp),
        robot_pose=pose_to_msg(belief.robot_pose),
        joint_names=[n for n, _ in joints],
        joint_positions=[float(v) for _, v in joints],
        objects=[_object_state(o.name, o.type, o.pose, o.covariance, o.flips) for o in belief.objects.values()],
        held_arms=[a for a, _ in held],
        held_objects=[o for _, o in held],
        robot_covariance=covariance_to_msg(belief.robot_covariance),
        furniture=furniture_to_msgs(belief.furniture),
    )


def belief_from_msg(msg: BeliefStateMsg) -> BeliefState:
    """Message → belief state."""
    return BeliefState(
        robot_pose=pose_from_msg(msg.robot_pose),
        joint_positions=dict(zip(msg.joint_names, (float(v) for v in msg.joint_positions), strict=True)),
        objects={
            o.name: ObjectBelief(
                o.name, o.type, pose_from_msg(o.pose), covariance_from_msg(o.covariance), _flips_from_msg(o)
            )
            for o in msg.objects
        },
        held=dict(zip(msg.held_arms, msg.held_objects, strict=True)),
        robot_covariance=covariance_from_msg(msg.robot_covariance),
        furniture=furniture_from_msgs(msg.furniture),
    )
