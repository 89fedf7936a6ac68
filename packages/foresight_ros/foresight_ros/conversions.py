"""The one place where ROS messages meet Foresight's domain types."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import KeyValue
from foresight.belief import NO_COVARIANCE, BeliefState, Covariance, FlipHypotheses, ObjectBelief
from foresight.designators import Designator
from foresight.geometry import Pose
from foresight.plain import from_plain, to_plain
from foresight.process_modules import Detection
from foresight.projection_contract import ProjectionJob
from foresight.rules import CANDIDATE_ORDERS
from foresight.segments import Segment
from foresight.task_tree import TaskTree
from foresight_interfaces.msg import BeliefState as BeliefStateMsg
from foresight_interfaces.msg import ObjectResult, ObjectState, TaskTreeEvent, TaskTreeSnapshot
from foresight_interfaces.srv import Project
from geometry_msgs.msg import Point, PointStamped, PoseStamped, Quaternion
from geometry_msgs.msg import Pose as PoseMsg

from .results import ObjectRow

__all__ = [
    "STATUS_CODES",
    "belief_from_msg",
    "belief_to_msg",
    "covariance_from_msg",
    "covariance_to_msg",
    "detection_from_msg",
    "detection_to_msg",
    "event_from_msg",
    "event_to_msg",
    "furniture_from_msgs",
    "furniture_to_msgs",
    "job_from_request",
    "job_to_request",
    "key_values",
    "object_row_from_msg",
    "object_row_to_msg",
    "pose_from_msg",
    "pose_from_stamped",
    "pose_to_msg",
    "pose_to_point_stamped",
    "pose_to_stamped",
    "seconds_to_stamp",
    "stamp_to_seconds",
    "tree_from_snapshot",
    "tree_to_snapshot",
]

STATUS_CODES: dict[str, int] = {
    "created": TaskTreeEvent.STATUS_CREATED,
    "running": TaskTreeEvent.STATUS_RUNNING,
    "succeeded": TaskTreeEvent.STATUS_SUCCEEDED,
    "failed": TaskTreeEvent.STATUS_FAILED,
    "evaporated": TaskTreeEvent.STATUS_EVAPORATED,
}
_STATUS_NAMES = {code: name for name, code in STATUS_CODES.items()}


def pose_to_msg(pose: Pose) -> PoseMsg:
    """Domain pose → geometry_msgs/Pose (frame dropped)."""
    x, y, z = pose.position
    qx, qy, qz, qw = pose.orientation
    return PoseMsg(position=Point(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def pose_from_msg(msg: PoseMsg, frame: str = "map") -> Pose:
    """geometry_msgs/Pose → domain pose in ``frame``."""
    p, q = msg.position, msg.orientation
    return Pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), frame)


def pose_to_stamped(pose: Pose) -> PoseStamped:
    """Domain pose → geometry_msgs/PoseStamped."""
    msg = PoseStamped(pose=pose_to_msg(pose))
    msg.header.frame_id = pose.frame
    return msg


def pose_from_stamped(msg: PoseStamped) -> Pose:
    """geometry_msgs/PoseStamped → domain pose."""
    return pose_from_msg(msg.pose, msg.header.frame_id or "map")


def pose_to_point_stamped(pose: Pose) -> PointStamped:
    """The position of a pose as geometry_msgs/PointStamped."""
    x, y, z = pose.position
    msg = PointStamped(point=Point(x=x, y=y, z=z))
    msg.header.frame_id = pose.frame
    return msg


def seconds_to_stamp(seconds: float) -> Time:
    """Float seconds → builtin_interfaces/Time."""
    sec = math.floor(seconds)
    return Time(sec=int(sec), nanosec=min(999_999_999, round((seconds - sec) * 1e9)))


def stamp_to_seconds(stamp: Time) -> float:
    """builtin_interfaces/Time → float seconds."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def covariance_to_msg(covariance: Covariance) -> list[float]:
    """A covariance (36 values, or ``()`` for none) → the 36 values of a message (zeros for none)."""
    return [float(v) for v in covariance] if covariance else [0.0] * 36


def covariance_from_msg(values: Iterable[float]) -> Covariance:
    """36 message values → a covariance; all zero (the field's default) means none (``()``)."""
    covariance = tuple(float(v) for v in values)
    return covariance if any(covariance) else NO_COVARIANCE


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
    )


def _time_or_nan(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _nan_or_time(value: float) -> float | None:
    return None if math.isnan(value) else value


def event_to_msg(event: Mapping[str, Any]) -> TaskTreeEvent:
    """A task-tree event (plain data, see foresight.task_tree) → TaskTreeEvent."""
    return TaskTreeEvent(
        stamp=seconds_to_stamp(float(event["stamp"])),
        tree_id=event["tree_id"],
        sequence=int(event["sequence"]),
        path=event["path"],
        parent_path=event["parent_path"],
        child_index=int(event["child_index"]),
        name=event["name"],
        status=STATUS_CODES[event["status"]],
        description_json="" if event["description"] is None else json.dumps(event["description"]),
        grounded_description_json=(
            "" if event["grounded_description"] is None else json.dumps(event["grounded_description"])
        ),
        parameters_json=json.dumps(event["parameters"]),
        failure_type=event["failure_type"],
        failure_message=event["failure_message"],
        created_at=_time_or_nan(event["created_at"]),
        started_at=_time_or_nan(event["started_at"]),
        ended_at=_time_or_nan(event["ended_at"]),
    )


def event_from_msg(msg: TaskTreeEvent) -> dict[str, Any]:
    """TaskTreeEvent → the plain-data event it was made from (exact round trip)."""
    return {
        "tree_id": msg.tree_id,
        "sequence": int(msg.sequence),
        "stamp": stamp_to_seconds(msg.stamp),
        "path": msg.path,
        "parent_path": msg.parent_path,
        "child_index": int(msg.child_index),
        "name": msg.name,
        "status": _STATUS_NAMES[msg.status],
        "description": json.loads(msg.description_json) if msg.description_json else None,
        "grounded_description": json.loads(msg.grounded_description_json) if msg.grounded_description_json else None,
        "parameters": json.loads(msg.parameters_json) if msg.parameters_json else {},
        "failure_type": msg.failure_type,
        "failure_message": msg.failure_message,
        "created_at": _nan_or_time(msg.created_at),
        "started_at": _nan_or_time(msg.started_at),
        "ended_at": _nan_or_time(msg.ended_at),
    }


def tree_to_snapshot(tree: TaskTree) -> TaskTreeSnapshot:
    """A tree → the state of each of its tasks (depth first: parents before children)."""
    tasks = []
    for index, node in enumerate(tree):
        state = node.state()
        stamp = next((t for t in (node.ended_at, node.started_at, node.created_at) if t is not None), 0.0)
        tasks.append(event_to_msg({"tree_id": tree.tree_id, "sequence": index, "stamp": stamp, **state}))
    return TaskTreeSnapshot(tree_id=tree.tree_id, tasks=tasks)


def tree_from_snapshot(msg: TaskTreeSnapshot) -> TaskTree:
    """TaskTreeSnapshot → the tree (equal to the one it was taken of)."""
    return TaskTree.from_events((event_from_msg(t) for t in msg.tasks), tree_id=msg.tree_id)


def job_to_request(job: ProjectionJob) -> Project.Request:
    """A projection job → the request of a worker's ``project`` service."""
    return Project.Request(
        run=job.run_index,
        tree_id=job.tree_id,
        seed=job.seed,
        belief=belief_to_msg(job.belief),
        segment=job.segment.name,
        arguments_json=json.dumps(dict(job.segment.arguments)),
        root_name=job.root_name,
        root_description_json="" if job.root_description is None else json.dumps(job.root_description.to_data()),
        candidate_order=job.candidate_order,
        sample_belief=job.sample_seed is not None,
        sample_seed=0 if job.sample_seed is None else job.sample_seed,
        bindings_json="" if job.bindings is None else json.dumps(to_plain(job.bindings)),
    )


def job_from_request(request: Project.Request) -> ProjectionJob:
    """The request of a worker's ``project`` service → the job; ValueError when it is malformed."""
    try:
        arguments = json.loads(request.arguments_json or "{}")
        description = json.loads(request.root_description_json) if request.root_description_json else None
        root = None if description is None else Designator.from_data(description)
        belief = belief_from_msg(request.belief)
        bindings = (
            from_plain(json.loads(request.bindings_json), Designator.from_data) if request.bindings_json else None
        )
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise ValueError(f"malformed projection request: {error}") from None
    if not isinstance(arguments, dict):
        raise ValueError("arguments_json must be a JSON object")
    if bindings is not None and not isinstance(bindings, dict):
        raise ValueError("bindings_json must be a JSON object")
    if not request.segment or not request.root_name:
        raise ValueError("a projection request needs a segment and a root_name")
    order = request.candidate_order or "sampled"
    if order not in CANDIDATE_ORDERS:
        raise ValueError(f"candidate_order must be one of {', '.join(CANDIDATE_ORDERS)}, not {order!r}")
    return ProjectionJob(
        run_index=int(request.run),
        tree_id=request.tree_id,
        seed=int(request.seed),
        belief=belief,
        segment=Segment(request.segment, arguments),
        root_name=request.root_name,
        root_description=root,
        candidate_order=order,
        sample_seed=int(request.sample_seed) if request.sample_belief else None,
        bindings=bindings,
    )


def key_values(params: Mapping[str, Any] | Iterable[tuple[str, Any]]) -> list[KeyValue]:
    """Name/value pairs as diagnostic_msgs/KeyValue, values JSON-encoded (Pose as plain data)."""
    items = params.items() if isinstance(params, Mapping) else params
    out = []
    for name, value in items:
        plain = value.to_data() if isinstance(value, Pose) else value
        out.append(KeyValue(key=str(name), value=json.dumps(plain)))
    return out


def object_row_to_msg(row: ObjectRow) -> ObjectResult:
    """An object's result row → foresight_interfaces/ObjectResult."""
    return ObjectResult(
        object_type=row.object_type,
        success=row.success,
        failure_type=row.failure_type,
        message=row.message,
        parameters=key_values(row.parameters),
        failures=row.failures,
        failure_types=list(row.failure_types),
        arm=row.arm,
        grasp=row.grasp,
        projection_successes=row.projection_successes,
        projection_runs=row.projection_runs,
        reprojections=row.reprojections,
        projection_time=row.projection_time,
        inference_time=row.inference_time,
        execution_time=row.execution_time,
    )


def object_row_from_msg(msg: ObjectResult) -> ObjectRow:
    """foresight_interfaces/ObjectResult → the row (parameters as the plain data they were sent as)."""
    return ObjectRow(
        object_type=msg.object_type,
        success=bool(msg.success),
        failures=int(msg.failures),
        failure_type=msg.failure_type,
        failure_types=tuple(msg.failure_types),
        arm=msg.arm,
        grasp=msg.grasp,
        projection_successes=int(msg.projection_successes),
        projection_runs=int(msg.projection_runs),
        projection_time=float(msg.projection_time),
        inference_time=float(msg.inference_time),
        execution_time=float(msg.execution_time),
        message=str(msg.message),
        reprojections=int(msg.reprojections),
        parameters={kv.key: json.loads(kv.value) for kv in msg.parameters},
    )
