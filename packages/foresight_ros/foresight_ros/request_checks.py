"""Checks at the boundary of the motion and perception services: nonsense is refused, never clamped.

Every check raises :class:`InvalidRequest` (a ``ValueError``) with the reason; the process-module
server answers it as an ``invalid-request`` outcome and keeps serving. Limits are documented
constants so that clients know what a backend accepts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from foresight.belief import ARMS, BeliefState, Covariance, FlipHypotheses
from foresight.belief_sampling import cholesky
from foresight.geometry import Pose
from foresight_interfaces.srv import Gripper
from foresight_world import pr2
from geometry_msgs.msg import PointStamped, PoseStamped

from .conversions import pose_from_stamped

__all__ = [
    "FRAMES",
    "MAX_BELIEF_OBJECTS",
    "MAX_COORDINATE",
    "MAX_EFFORT",
    "MAX_NAME_LENGTH",
    "MAX_OPENING",
    "MAX_WAYPOINTS",
    "InvalidRequest",
    "checked_arm",
    "checked_belief",
    "checked_effort",
    "checked_gripper_command",
    "checked_height",
    "checked_name",
    "checked_opening",
    "checked_point",
    "checked_pose",
    "checked_waypoints",
    "has_control_characters",
]

FRAMES = ("map", "")
"""Frames a pose may be given in: ``map`` (an empty frame id means map, as everywhere in Foresight)."""
MAX_COORDINATE = 1000.0
"""Metres: no kitchen is larger; a coordinate beyond is a bug or an attack (x = 1e308)."""
MAX_WAYPOINTS = 64
MAX_NAME_LENGTH = 64
"""Characters of an object type or arm name."""
MAX_OPENING = 0.10
"""Metres: CRAM's default opening; the PR2's fingers stop at their mechanical 0.09 m."""
MAX_EFFORT = 200.0
"""Newtons: twice CRAM's largest grasp effort (100 N)."""
MAX_BELIEF_OBJECTS = 200
"""Objects a belief sent to a projection worker may hold (a kitchen table has a few dozen)."""
_QUATERNION_TOLERANCE = 1e-3
_JOINT_TOLERANCE = 0.01
_CONTINUOUS_RANGE = 100.0
"""Radians a continuous joint may have turned (it wraps; 1e9 is nonsense, not a pose)."""


class InvalidRequest(ValueError):
    """A request that no backend should execute; the message says why."""


def has_control_characters(text: str) -> bool:
    """Whether ``text`` has characters that are not printable (control, format, line breaks): one
    rule for names in requests, goals and parameters."""
    return not text.isprintable()


def _finite(values: Sequence[float], what: str) -> None:
    if not all(math.isfinite(v) for v in values):
        raise InvalidRequest(f"{what} contains NaN or infinite values")
    if any(abs(v) > MAX_COORDINATE for v in values):
        raise InvalidRequest(f"{what} is more than {MAX_COORDINATE:.0f} m away")


def _frame(frame: str, what: str) -> None:
    if frame not in FRAMES:
        raise InvalidRequest(f"{what} must be in frame 'map', not {checked_name(frame, 'frame', empty=True)!r}")


def checked_pose(msg: PoseStamped, what: str = "pose") -> Pose:
    """A finite pose in map with a unit quaternion."""
    _frame(msg.header.frame_id, what)
    pose = pose_from_stamped(msg)
    _finite(pose.position, what)
    q = pose.orientation
    if not all(math.isfinite(v) for v in q):
        raise InvalidRequest(f"{what} orientation contains NaN or infinite values")
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1.0) > _QUATERNION_TOLERANCE:
        raise InvalidRequest(f"{what} orientation is not a unit quaternion (norm {norm:.3g})")
    return pose


def checked_point(msg: PointStamped, what: str = "target") -> Pose:
    """A finite point in map, as a pose."""
    _frame(msg.header.frame_id, what)
    p = msg.point
    position = (float(p.x), float(p.y), float(p.z))
    _finite(position, what)
    return Pose(position)


def checked_name(value: str, what: str, *, empty: bool = False) -> str:
    """A short printable name (``empty``: "" allowed)."""
    if not value and not empty:
        raise InvalidRequest(f"{what} is empty")
    if len(value) > MAX_NAME_LENGTH:
        raise InvalidRequest(f"{what} is longer than {MAX_NAME_LENGTH} characters ({value[:32]!r}...)")
    if has_control_characters(value):
        raise InvalidRequest(f"{what} contains control characters")
    return value


def checked_arm(arm: str) -> str:
    """``left`` or ``right``."""
    if arm not in ARMS:
        raise InvalidRequest(f"unknown arm {checked_name(arm, 'arm', empty=True)!r}; use {' or '.join(ARMS)}")
    return arm


def checked_height(height: float) -> float:
    """A torso height within the joint's limits (refused outside, not clamped)."""
    lo, hi = pr2.TORSO_LIMITS
    if not math.isfinite(height) or not lo <= height <= hi:
        raise InvalidRequest(f"torso height {height!r} m is outside {lo}..{hi} m")
    return float(height)


def checked_opening(opening: float) -> float:
    """A gripper opening in 0..:data:`MAX_OPENING` m."""
    if not math.isfinite(opening) or not 0.0 <= opening <= MAX_OPENING:
        raise InvalidRequest(f"gripper opening {opening!r} m is outside 0..{MAX_OPENING} m")
    return float(opening)


def checked_effort(effort: float) -> float:
    """A grip effort in 0..:data:`MAX_EFFORT` N."""
    if not math.isfinite(effort) or not 0.0 <= effort <= MAX_EFFORT:
        raise InvalidRequest(f"grip effort {effort!r} N is outside 0..{MAX_EFFORT:.0f} N")
    return float(effort)


def checked_gripper_command(command: int) -> int:
    """``Gripper.OPEN`` or ``Gripper.GRIP``."""
    if command not in (Gripper.Request.OPEN, Gripper.Request.GRIP):
        raise InvalidRequest(f"unknown gripper command {command}; use OPEN (0) or GRIP (1)")
    return command


def checked_waypoints(waypoints: Sequence[PoseStamped]) -> list[Pose]:
    """1..:data:`MAX_WAYPOINTS` checked poses."""
    if not waypoints:
        raise InvalidRequest("move_arm needs a configuration or at least one waypoint")
    if len(waypoints) > MAX_WAYPOINTS:
        raise InvalidRequest(f"{len(waypoints)} waypoints; at most {MAX_WAYPOINTS}")
    return [checked_pose(w, f"waypoint {i}") for i, w in enumerate(waypoints)]


def _checked_domain_pose(pose: Pose, what: str) -> None:
    _finite(pose.position, what)
    q = pose.orientation
    if not all(math.isfinite(v) for v in q) or abs(math.sqrt(sum(v * v for v in q)) - 1.0) > _QUATERNION_TOLERANCE:
        raise InvalidRequest(f"{what} orientation is not a finite unit quaternion")


MAX_VARIANCE = 1.0
"""Largest variance a belief's covariance may have on its diagonal (m², rad²): σ ≤ 1."""

MAX_FLIP_HYPOTHESES = 8


def _checked_uncertainty(covariance: Covariance, flips: FlipHypotheses, what: str) -> None:
    """A covariance a sample can be drawn from (finite, positive semidefinite, σ ≤ 1) and sane axis hypotheses."""
    if covariance:
        try:
            cholesky(covariance)
        except ValueError as error:
            raise InvalidRequest(f"covariance of {what}: {error}") from None
        if any(covariance[i * 7] > MAX_VARIANCE for i in range(6)):
            raise InvalidRequest(f"covariance of {what} has a variance above {MAX_VARIANCE}")
    if len(flips) > MAX_FLIP_HYPOTHESES:
        raise InvalidRequest(f"{len(flips)} axis hypotheses for {what}; at most {MAX_FLIP_HYPOTHESES}")
    if not all(math.isfinite(y) and abs(y) <= 2 * math.pi and 0.0 <= p <= 1.0 for y, p in flips):
        raise InvalidRequest(f"axis hypotheses of {what} need finite yaws within ±2π and probabilities in [0, 1]")
    if sum(p for _, p in flips) > 1.0 + 1e-9:
        raise InvalidRequest(f"axis hypotheses of {what} have probabilities summing above 1")


def checked_belief(belief: BeliefState) -> BeliefState:
    """A belief a projection world can show: finite poses and uncertainty, joints within limits, bounded size."""
    _checked_domain_pose(belief.robot_pose, "robot_pose")
    _checked_uncertainty(belief.robot_covariance, (), "robot_pose")
    if len(belief.objects) > MAX_BELIEF_OBJECTS:
        raise InvalidRequest(f"{len(belief.objects)} objects in the belief; at most {MAX_BELIEF_OBJECTS}")
    for name, obj in belief.objects.items():
        checked_name(name, "object name")
        checked_name(obj.type, f"type of {name}")
        _checked_domain_pose(obj.pose, f"pose of {name}")
        _checked_uncertainty(obj.covariance, obj.flips, name)
    for joint, value in belief.joint_positions.items():
        limit = pr2.JOINT_LIMITS.get(joint)
        if not math.isfinite(value):
            raise InvalidRequest(f"joint {checked_name(joint, 'joint name')} is {value}")
        if limit is None:
            continue
        lo, hi = (-_CONTINUOUS_RANGE, _CONTINUOUS_RANGE) if limit.continuous else (limit.lower, limit.upper)
        if not lo - _JOINT_TOLERANCE <= value <= hi + _JOINT_TOLERANCE:
            raise InvalidRequest(f"joint {joint} at {value:.3g} is outside its limits {lo:.3g}..{hi:.3g}")
    for arm, name in belief.held.items():
        checked_arm(arm)
        checked_name(name, f"object held by {arm}")
    if len(belief.furniture) > MAX_BELIEF_OBJECTS:
        raise InvalidRequest(f"{len(belief.furniture)} furniture poses in the belief; at most {MAX_BELIEF_OBJECTS}")
    for name, pose in belief.furniture.items():
        _checked_domain_pose(pose, f"pose of furniture {checked_name(name, 'furniture name')}")
    return belief
