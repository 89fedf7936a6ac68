"""Scenes as plain marker descriptions: the robot's links, furniture, objects, uncertainty, ghosts.

A :class:`Shape` is what one ``visualization_msgs/Marker`` says (namespace, id, kind, pose in
``map``, scale, colour, text), with no ROS types; ``foresight_ros.scene_markers`` turns a list of
them into a ``MarkerArray``. Three scenes:

- :func:`reality_scene`: the stand-in's true robot (its URDF boxes at the forward kinematics of
  the true joints), its furniture where it really is, the objects where they really are;
- :func:`belief_scene`: what the executive believes: the semantic map's furniture, the robot at
  its localization estimate, the objects as perceived with a translucent ellipsoid of their
  position uncertainty (2 σ along the covariance's principal axes);
- :func:`ghost_scene`: one projected run's key frames (:class:`SceneFrame`) as a translucent
  "ghost" robot and objects, green for a successful run and red for a failed one, labelled
  with the run index, its outcome and parameters.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from foresight.belief import BeliefState, Covariance
from foresight.geometry import Pose

from . import pr2
from .kinematics import quaternion_from_matrix
from .robot_model import RobotModel, load_robot_model
from .scenario import Furniture, ObjectType, Scenario

__all__ = [
    "FAILURE_COLOR",
    "GHOST_ALPHA",
    "SUCCESS_COLOR",
    "SceneFrame",
    "SceneObject",
    "Shape",
    "belief_scene",
    "final_frame",
    "furniture_shapes",
    "ghost_scene",
    "object_shapes",
    "reality_scene",
    "robot_shapes",
    "uncertainty_shape",
]

Color = tuple[float, float, float, float]

SUCCESS_COLOR: Color = (0.1, 0.8, 0.3, 1.0)
FAILURE_COLOR: Color = (0.9, 0.15, 0.1, 1.0)
GHOST_ALPHA = 0.25
UNCERTAINTY_COLOR: Color = (1.0, 0.85, 0.1, 0.35)
UNCERTAINTY_SIGMAS = 2.0
"""The ellipsoid's semi-axes are this many standard deviations."""
_MIN_EXTENT = 0.002
"""m: an axis the covariance leaves (almost) certain is drawn this thin, not invisible."""
_LABEL_HEIGHT = 1.6
"""m above the base where a run's label floats."""


@dataclass(frozen=True)
class Shape:
    """One marker: ``kind`` is ``box``, ``cylinder``, ``sphere`` or ``text``; ``scale`` its full extents."""

    ns: str
    id: int
    kind: str
    pose: Pose
    scale: tuple[float, float, float]
    color: Color
    text: str = ""


@dataclass(frozen=True)
class SceneObject:
    """An object as a scene shows it: name, type and centre pose in ``map``."""

    name: str
    type: str
    pose: Pose


@dataclass(frozen=True)
class SceneFrame:
    """The world at one moment: the base pose, the joints (model names) and the objects."""

    robot_pose: Pose
    joints: Mapping[str, float]
    objects: tuple[SceneObject, ...]
    label: str = ""
    """What happened just before (``navigate``, ``grip``, ``release``, ``end``)."""


def _tinted(color: Color, tint: Color | None, alpha: float | None) -> Color:
    r, g, b, a = tint if tint is not None else color
    return (r, g, b, a if alpha is None else alpha)


def robot_shapes(
    base: Pose,
    joints: Mapping[str, float],
    ns: str,
    *,
    tint: Color | None = None,
    alpha: float | None = None,
    model: RobotModel | None = None,
) -> list[Shape]:
    """The robot's URDF boxes at the forward kinematics of ``joints`` (model names: gaps are fine)."""
    m = model or load_robot_model()
    poses = m.box_poses(base, pr2.urdf_joint_positions(joints))
    return [Shape(ns, i, "box", pose, box.size, _tinted(box.color, tint, alpha)) for i, (box, pose) in enumerate(poses)]


def furniture_shapes(
    furniture: Iterable[Furniture], ns: str = "furniture", *, poses: Mapping[str, Pose] | None = None
) -> list[Shape]:
    """Furniture boxes, at ``poses`` where given (where a world really has them), else where the map says."""
    out = []
    for i, f in enumerate(furniture):
        pose = (poses or {}).get(f.name) or Pose.from_xy_yaw(f.position[0], f.position[1], f.yaw, f.position[2])
        out.append(Shape(ns, i, "box", pose, f.size, f.color))
    return out


def object_shapes(
    objects: Iterable[SceneObject],
    types: Mapping[str, ObjectType],
    ns: str = "objects",
    *,
    tint: Color | None = None,
    alpha: float | None = None,
    labels: bool = False,
) -> list[Shape]:
    """Objects as boxes and cylinders of their type; with ``labels`` a name above each."""
    objects = list(objects)
    out: list[Shape] = []
    for obj in objects:
        t = types[obj.type]
        kind = "box" if t.shape == "box" else "cylinder"
        size = t.size if t.shape == "box" else (2.0 * t.size[0], 2.0 * t.size[0], t.size[1])
        out.append(Shape(ns, len(out), kind, obj.pose, (size[0], size[1], size[2]), _tinted(t.color, tint, alpha)))
    if labels:
        for obj in objects:
            above = Pose((obj.pose.position[0], obj.pose.position[1], obj.pose.position[2] + 0.15))
            out.append(Shape(f"{ns}/labels", len(out), "text", above, (0.0, 0.0, 0.05), (1.0, 1.0, 1.0, 1.0), obj.name))
    return out


def uncertainty_shape(pose: Pose, covariance: Covariance, ns: str, marker_id: int) -> Shape | None:
    """A translucent ellipsoid of the position covariance (2 σ semi-axes), or None without one."""
    if len(covariance) != 36:
        return None
    cov = np.asarray(covariance, dtype=float).reshape(6, 6)[:3, :3]
    values, vectors = np.linalg.eigh((cov + cov.T) / 2.0)
    if np.linalg.det(vectors) < 0:  # a rotation, not a reflection
        vectors[:, 0] = -vectors[:, 0]
    extents = [max(2.0 * UNCERTAINTY_SIGMAS * math.sqrt(max(float(v), 0.0)), _MIN_EXTENT) for v in values]
    centre = Pose(pose.position, quaternion_from_matrix(vectors))
    return Shape(ns, marker_id, "sphere", centre, (extents[0], extents[1], extents[2]), UNCERTAINTY_COLOR)


def reality_scene(scenario: Scenario, truth: BeliefState, furniture_poses: Mapping[str, Pose]) -> list[Shape]:
    """What a camera in the room would see: the true robot, furniture and objects."""
    objects = [SceneObject(o.name, o.type, o.pose) for o in truth.objects.values()]
    return [
        *robot_shapes(truth.robot_pose, truth.joint_positions, "robot"),
        *furniture_shapes(scenario.furniture, poses=furniture_poses),
        *object_shapes(objects, scenario.object_types, labels=True),
    ]


def belief_scene(scenario: Scenario, belief: BeliefState) -> list[Shape]:
    """What the executive believes: map furniture, the robot where it thinks it is, perceived objects."""
    objects = [SceneObject(o.name, o.type, o.pose) for o in belief.objects.values()]
    out = [
        *robot_shapes(belief.robot_pose, belief.joint_positions, "robot", alpha=0.6),
        *furniture_shapes(scenario.furniture, "map"),
        *object_shapes(objects, scenario.object_types, labels=True),
    ]
    for i, o in enumerate(belief.objects.values()):
        ellipsoid = uncertainty_shape(o.pose, o.covariance, "uncertainty", i)
        if ellipsoid is not None:
            out.append(ellipsoid)
    return out


def ghost_scene(
    frames: Sequence[SceneFrame],
    types: Mapping[str, ObjectType],
    ns: str,
    *,
    success: bool,
    label: str,
) -> list[Shape]:
    """One projected run: a translucent robot and objects per key frame, coloured by outcome, and a label.

    Frame ``j`` is namespace ``<ns>/<j>-<frame label>`` (e.g. ``run-2/3-end``: a viewer can show
    one key frame, or the run's final state), the label ``<ns>/label``.
    """
    color = SUCCESS_COLOR if success else FAILURE_COLOR
    out: list[Shape] = []
    for j, frame in enumerate(frames):
        frame_ns = f"{ns}/{j}-{frame.label or 'frame'}"
        shapes = [
            *robot_shapes(frame.robot_pose, frame.joints, frame_ns, tint=color, alpha=GHOST_ALPHA),
            *object_shapes(frame.objects, types, frame_ns, alpha=0.4),
        ]
        out += [Shape(frame_ns, i, s.kind, s.pose, s.scale, s.color) for i, s in enumerate(shapes)]
    if frames:
        base = frames[-1].robot_pose.position
        above = Pose((base[0], base[1], _LABEL_HEIGHT))
        out.append(Shape(f"{ns}/label", 0, "text", above, (0.0, 0.0, 0.08), (color[0], color[1], color[2], 1.0), label))
    return out


def final_frame(shapes: Iterable[Shape]) -> list[Shape]:
    """The shapes of a ghost run's last key frame (what :func:`ghost_scene` put in ``<ns>/<j>-end``)."""
    shapes = list(shapes)
    frames = sorted({s.ns for s in shapes if s.ns.rpartition("/")[2].partition("-")[0].isdigit()})
    if not frames:
        return []
    last = max(frames, key=lambda n: int(n.rpartition("/")[2].partition("-")[0]))
    return [s for s in shapes if s.ns == last]
