"""Key frames of a projected run: the world after each navigation, grip and release, and at the end.

:class:`KeyFrameRecorder` wraps a run's process modules (it satisfies ``ProcessModules``) and
snapshots the world as a :class:`~foresight_world.scene.SceneFrame` after the motions that
change what a picture of the run shows: where the base went, what the gripper took, where an
object was put down. A snapshot reads poses only (no forward kinematics, no markers): cheap
enough to leave on while projecting.
"""

from __future__ import annotations

from collections.abc import Sequence

from foresight.geometry import Pose
from foresight.process_modules import Detection, ProcessModules

from .scene import SceneFrame, SceneObject
from .world import World

__all__ = ["KeyFrameRecorder", "capture_frame"]


def capture_frame(world: World, label: str = "") -> SceneFrame:
    """The world as it is now: base pose, joints and every present object (probes left out)."""
    objects = tuple(
        SceneObject(n, world.types[n], world.object_pose(n)) for n in world.object_names() if not n.startswith("probe/")
    )
    return SceneFrame(world.base_pose(), world.joint_positions(), objects, label)


class KeyFrameRecorder:
    """Process modules that pass every call on and record a key frame after the ones that matter."""

    def __init__(self, inner: ProcessModules, world: World) -> None:
        self._inner = inner
        self._world = world
        self.frames: list[SceneFrame] = []

    def finish(self) -> list[SceneFrame]:
        """The key frames, ending with the world as the run left it."""
        return [*self.frames, capture_frame(self._world, "end")]

    def navigate(self, pose: Pose) -> Pose:
        """Navigate, then record where the base is."""
        reached = self._inner.navigate(pose)
        self.frames.append(capture_frame(self._world, "navigate"))
        return reached

    def move_torso(self, height: float) -> None:
        """Pass on."""
        self._inner.move_torso(height)

    def look_at(self, target: Pose) -> None:
        """Pass on."""
        self._inner.look_at(target)

    def detect(self, object_type: str) -> list[Detection]:
        """Pass on."""
        return self._inner.detect(object_type)

    def park_arm(self, arm: str) -> None:
        """Pass on."""
        self._inner.park_arm(arm)

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Pass on."""
        self._inner.move_arm(arm, waypoints)

    def set_gripper(self, arm: str, opening: float) -> None:
        """Set the gripper; record the frame when it let go of an object."""
        holding = arm in self._world.held
        self._inner.set_gripper(arm, opening)
        if holding and arm not in self._world.held:
            self.frames.append(capture_frame(self._world, "release"))

    def grip(self, arm: str, effort: float) -> None:
        """Grip, then record the frame with the object in the hand."""
        self._inner.grip(arm, effort)
        self.frames.append(capture_frame(self._world, "grip"))
