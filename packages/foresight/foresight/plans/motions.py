"""Motion-level plans: navigating, looking, detecting, torso, gripper and arm motions.

Each reaches the robot only through the context's process modules and keeps the belief
up to date (base pose after navigating, perceived objects, what each gripper holds).
"""

from __future__ import annotations

from ..belief import ARMS, ObjectBelief
from ..designators import Designator
from ..failures import ManipulationPoseInCollision, PerceptionObjectNotFound, PlanFailure
from ..geometry import Pose
from ..language import Plan, current_context, current_task, groundings, plan
from ..library import PlanRules
from ..process_modules import Detection
from ..rule_library import look_target, navigation_location

__all__ = [
    "BACK_OFF",
    "LOOKING_RULES",
    "MOTION_PLANS",
    "NAVIGATING_RULES",
    "arm_motion",
    "detecting",
    "gripping",
    "looking",
    "moving_torso",
    "navigating",
    "releasing",
    "setting_gripper",
]

NAVIGATING_RULES: PlanRules = (("location", navigation_location),)
LOOKING_RULES: PlanRules = (("target", look_target),)


BACK_OFF = 0.25
"""Metres the base backs away (straight back) when an arm cannot tuck where the robot stands."""


def _park_arms() -> None:
    """Tuck both arms (keeping held objects) before driving.

    An arm whose tucked pose collides here (a held object against the furniture the hand
    worked at) gets one more try after the base backed away by :data:`BACK_OFF` (once per
    navigation); if that fails too, or the base cannot back away, the tucking failure that names
    the colliding pair is the one raised.
    """
    ctx = current_context()
    pm = ctx.deps.process_modules
    backed_off = False
    for arm in ARMS:
        try:
            pm.park_arm(arm)
        except ManipulationPoseInCollision as failure:
            if backed_off:
                raise
            backed_off = True
            try:
                away = pm.navigate(ctx.belief.state.robot_pose.compose(Pose((-BACK_OFF, 0.0, 0.0))))
            except PlanFailure as error:
                raise failure from error
            ctx.belief.set_robot_pose(away)
            pm.park_arm(arm)


@plan("navigating")
def navigating(action: Designator) -> Pose:
    """Park both arms (keeping held objects), then drive the base to ``location``."""
    ctx = current_context()
    pose: Pose = groundings(action).next()["location"]
    _park_arms()
    reached = ctx.deps.process_modules.navigate(pose)
    ctx.belief.set_robot_pose(reached)
    return pose


@plan("looking")
def looking(action: Designator) -> Pose:
    """Point the head at ``target`` (a pose, a location or an object)."""
    ctx = current_context()
    target: Pose = groundings(action).next()["target"]
    ctx.deps.process_modules.look_at(target)
    return target


@plan("moving-torso")
def moving_torso(action: Designator) -> None:
    """Move the torso to ``height`` metres."""
    current_context().deps.process_modules.move_torso(float(action["height"]))


def _expected_pose(obj: Designator) -> Pose | None:
    loc = obj.get("location")
    if isinstance(loc, Pose):
        return loc
    if isinstance(loc, Designator) and isinstance(loc.get("pose"), Pose):
        pose: Pose = loc["pose"]
        return pose
    return None


def _choose(detections: list[Detection], obj: Designator) -> Detection:
    name = obj.get("name")
    if name is not None:
        named = [d for d in detections if d.name == name]
        if not named:
            raise PerceptionObjectNotFound(f"{name} not among the detections")
        return named[0]
    expected = _expected_pose(obj)
    if expected is None:
        return detections[0]
    return min(detections, key=lambda d: d.pose.distance_to(expected))


@plan("detecting")
def detecting(action: Designator) -> Designator:
    """Perceive ``object``; the result updates the object's ``name``/``location``.

    Everything in view goes into the belief, not only objects of the type looked for: a
    projection can only foresee a collision with an object the robot has seen.
    """
    ctx = current_context()
    obj: Designator = action["object"]
    seen = ctx.deps.process_modules.detect("")
    for d in seen:
        ctx.belief.add_object(ObjectBelief(d.name, d.type, d.pose, d.covariance, d.flips))
    detections = [d for d in seen if d.type == obj.type]
    if not detections:
        raise PerceptionObjectNotFound(f"no {obj.type} in view")
    found = _choose(detections, obj)
    perceived = obj.augmented(name=found.name, location=found.pose)
    node = current_task()
    if node is not None:
        ctx.tree.set_grounded(node, action.augmented(object=perceived))
    return perceived


@plan("setting-gripper")
def setting_gripper(action: Designator) -> None:
    """Open the gripper of ``arm`` to ``opening`` metres."""
    current_context().deps.process_modules.set_gripper(str(action["arm"]), float(action["opening"]))


@plan("gripping")
def gripping(action: Designator) -> None:
    """Close the gripper on ``object`` with ``effort``; the belief then has it held."""
    ctx = current_context()
    arm = str(action["arm"])
    ctx.deps.process_modules.grip(arm, float(action["effort"]))
    obj = action.get("object")
    name = obj.get("name") if isinstance(obj, Designator) else None
    ctx.belief.set_held(arm, str(name or (obj.type if isinstance(obj, Designator) else "object")), action.get("grasp"))


@plan("releasing")
def releasing(action: Designator) -> None:
    """Open the gripper to let ``object`` go at ``target``; the belief then has it there."""
    ctx = current_context()
    arm = str(action["arm"])
    ctx.deps.process_modules.set_gripper(arm, float(action["opening"]))
    held = ctx.belief.state.held.get(arm)
    ctx.belief.set_held(arm, None)
    obj = action.get("object")
    target = action.get("target")
    if held is not None and isinstance(obj, Designator) and isinstance(target, Pose):
        ctx.belief.add_object(ObjectBelief(held, str(obj.type), target))


def arm_motion(action_type: str) -> Plan:
    """A plan that moves ``arm`` through ``trajectory`` (reaching, grasping, lifting, ...)."""

    def move(action: Designator) -> None:
        trajectory = list(action.get("trajectory") or ())
        if trajectory:
            current_context().deps.process_modules.move_arm(str(action["arm"]), trajectory)

    move.__doc__ = f"{action_type}: move the arm through the trajectory."
    return plan(action_type)(move)


MOTION_PLANS: tuple[Plan, ...] = (
    navigating,
    looking,
    moving_torso,
    detecting,
    setting_gripper,
    gripping,
    releasing,
    *(arm_motion(t) for t in ("reaching", "grasping", "lifting", "putting", "retracting", "retreating")),
)
