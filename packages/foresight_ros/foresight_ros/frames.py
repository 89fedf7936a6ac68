"""The robot's coordinate frames, ``map → odom → base_footprint →`` the URDF's links, as pure logic.

The frames follow REP 105, with the stand-in's odometry and the executive's localization in the
roles a wheel odometry and AMCL have on a real PR2:

- ``odom → base_footprint`` is the robot driver's odometry (``pr2_motion``, :func:`odometry`):
  the stand-in's wheel odometry is exact and its ``odom`` frame is where the true map is, so this
  transform is the base's true pose. Like any odometry it never jumps within a run (a reset starts
  another world, and the clock, afresh).
- ``map → odom`` is the localization's correction (the executive, :func:`map_to_odom`): the
  localization estimate (``/pr2/base_pose``, the base pose in the executive's belief) times the
  inverse of the odometry of the same stamp. ``map → base_footprint`` is therefore where the robot
  believes it is, and ``map → odom`` is the localization error (estimate · truth⁻¹; the identity
  where localization is exact).
- ``base_footprint →`` every other link: the URDF's joints at the joint state's positions
  (``robot_state_publisher``: fixed joints on ``/tf_static``, movable ones on ``/tf``).

Every transform of one robot state carries that state's robot time (its joint state's stamp).
:class:`StampPairing` pairs an estimate with the odometry of the same stamp (the two come on
separate topics, in either order); :class:`FrameTree` composes transforms into poses in a root
frame, as a TF listener does (for tests and tools).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterable

from foresight.geometry import Pose

__all__ = [
    "BASE_FRAME",
    "MAP_FRAME",
    "ODOM_FRAME",
    "FrameTree",
    "StampPairing",
    "map_to_odom",
    "odometry",
]

MAP_FRAME = "map"
ODOM_FRAME = "odom"
BASE_FRAME = "base_footprint"
"""The URDF's root link: the base's pose in map (``World.base_pose``) is this frame's."""


def odometry(true_base: Pose) -> Pose:
    """The stand-in's ``odom → base_footprint``: exact odometry in a frame at the true map's place."""
    return Pose(true_base.position, true_base.orientation, ODOM_FRAME)


def map_to_odom(estimate: Pose, odom_to_base: Pose) -> Pose:
    """``map → odom`` from the localization ``estimate`` (base in map) and the odometry of its stamp."""
    out = estimate.compose(odom_to_base.inverse())
    return Pose(out.position, out.orientation, MAP_FRAME)


class StampPairing:
    """Pairs localization estimates with odometry of the same stamp; keeps the last ``depth`` of each.

    Each topic arrives in order, so pairs complete in stamp order; a stamp already paired is not
    paired again (a repeated message).
    """

    def __init__(self, depth: int = 16) -> None:
        self._depth = depth
        self._estimates: OrderedDict[int, Pose] = OrderedDict()
        self._odometry: OrderedDict[int, Pose] = OrderedDict()

    def estimate(self, stamp: int, pose: Pose) -> Pose | None:
        """An estimate of ``stamp`` (ns); ``map → odom`` if the odometry of that stamp came first."""
        odom = self._odometry.pop(stamp, None)
        if odom is None:
            self._keep(self._estimates, stamp, pose)
            return None
        return map_to_odom(pose, odom)

    def odometry(self, stamp: int, pose: Pose) -> Pose | None:
        """Odometry of ``stamp`` (ns); ``map → odom`` if the estimate of that stamp came first."""
        estimate = self._estimates.pop(stamp, None)
        if estimate is None:
            self._keep(self._odometry, stamp, pose)
            return None
        return map_to_odom(estimate, pose)

    def _keep(self, pending: OrderedDict[int, Pose], stamp: int, pose: Pose) -> None:
        pending[stamp] = pose
        pending.move_to_end(stamp)
        while len(pending) > self._depth:
            pending.popitem(last=False)


class FrameTree:
    """Transforms by child frame (each child has one parent, as in TF), composed into poses in a root."""

    def __init__(self) -> None:
        self._parents: dict[str, tuple[str, Pose]] = {}

    def add(self, parent: str, child: str, pose: Pose) -> None:
        """``child``'s pose in ``parent`` (replaces what ``child`` had)."""
        self._parents[child] = (parent, pose)

    def update(self, transforms: Iterable[tuple[str, str, Pose]]) -> None:
        """Several :meth:`add` calls: ``(parent, child, pose)`` each."""
        for parent, child, pose in transforms:
            self.add(parent, child, pose)

    @property
    def frames(self) -> set[str]:
        """Every frame named as a parent or a child."""
        return set(self._parents) | {parent for parent, _ in self._parents.values()}

    def parent(self, frame: str) -> str | None:
        """``frame``'s parent, None for a root or an unknown frame."""
        entry = self._parents.get(frame)
        return None if entry is None else entry[0]

    def pose(self, frame: str, root: str = MAP_FRAME) -> Pose | None:
        """``frame``'s pose in ``root`` (in the root's name), None if the two are not connected."""
        out = Pose(frame=root)
        seen = {frame}
        while frame != root:
            entry = self._parents.get(frame)
            if entry is None:
                return None
            frame, pose = entry
            if frame in seen:  # a loop never reaches the root
                return None
            seen.add(frame)
            out = pose.compose(out)
        return Pose(out.position, out.orientation, root)

    def connected(self, root: str = MAP_FRAME) -> set[str]:
        """The frames that have a pose in ``root`` (the root included)."""
        return {frame for frame in self.frames if self.pose(frame, root) is not None}
