"""The World: one pybullet client with the kitchen, the PR2 and the objects of a scenario.

Several worlds coexist in one process (each owns a ``p.DIRECT`` client and passes its id to
every call). Object poses are object-centre poses in ``map``; the robot pose is
``base_footprint`` in ``map``; joint-state dicts use pr2_description names plus
``r_gripper_joint``/``l_gripper_joint`` for the finger gap in metres.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import pybullet as p
from foresight.belief import ARMS, BeliefState, ObjectBelief
from foresight.geometry import Pose

from . import pr2
from .scenario import Furniture, ObjectType, Scenario, load_scenario

__all__ = ["Held", "World"]

_PARK_X = 50.0
TIME_STEP = 1.0 / 240.0


def _pose(position: tuple[float, ...] | list[float], orientation: tuple[float, ...] | list[float]) -> Pose:
    return Pose(
        (float(position[0]), float(position[1]), float(position[2])),
        (float(orientation[0]), float(orientation[1]), float(orientation[2]), float(orientation[3])),
    )


def _at(piece: Furniture, pose: Pose, tolerance: float = 1e-9) -> bool:
    """Whether ``pose`` is where the map has ``piece`` (position and yaw, what a piece's pose is)."""
    yaw = math.remainder(pose.yaw - piece.yaw, 2.0 * math.pi)
    near = all(abs(a - b) <= tolerance for a, b in zip(pose.position, piece.position, strict=True))
    return near and abs(yaw) <= tolerance


@dataclass(frozen=True)
class Held:
    """An object in a gripper: its name and its pose in the tool frame."""

    name: str
    in_tool: Pose


class World:
    """Kitchen, PR2 and objects of ``scenario`` in a private pybullet client.

    Args:
        scenario: a :class:`Scenario`, a YAML path or a shipped scenario's name.
        objects: create the scenario's objects at their initial poses (a projection world
            that only knows the belief state passes ``False`` and calls :meth:`apply_belief`).
    """

    def __init__(self, scenario: Scenario | str | Path, *, objects: bool = True) -> None:
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        self.client: int = p.connect(p.DIRECT)
        c = self.client
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.setTimeStep(TIME_STEP, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.floor: int = p.createMultiBody(0.0, plane, physicsClientId=c)
        self.furniture: dict[str, int] = {}
        for f in self.scenario.furniture:
            half = [s / 2.0 for s in f.size]
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(f.color), physicsClientId=c)
            q = p.getQuaternionFromEuler((0.0, 0.0, f.yaw))
            self.furniture[f.name] = p.createMultiBody(0.0, col, vis, list(f.position), q, physicsClientId=c)
        self.furniture_ids: frozenset[int] = frozenset(self.furniture.values())
        self._map_furniture: dict[str, Furniture] = {f.name: f for f in self.scenario.furniture}
        self._shown_furniture: dict[str, Pose] = {}
        """The pieces :meth:`show_furniture` moved off their map poses, and where to."""
        self.robot: int = p.loadURDF(str(pr2.URDF_PATH), useFixedBase=True, physicsClientId=c)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"base_footprint": -1}
        for j in range(p.getNumJoints(self.robot, physicsClientId=c)):
            info = p.getJointInfo(self.robot, j, physicsClientId=c)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        self._movable = [
            j
            for n, j in self.joint_index.items()
            if "finger" not in n and p.getJointInfo(self.robot, j, physicsClientId=c)[2] != p.JOINT_FIXED
        ]
        self.bodies: dict[str, int] = {}
        self.types: dict[str, str] = {}
        self._present: dict[str, bool] = {}
        self.held: dict[str, Held] = {}
        self.set_base_pose(self.scenario.robot_pose)
        self.set_joint_positions({"torso_lift_joint": self.scenario.torso})
        for arm in ARMS:
            self.set_joint_positions(dict(zip(pr2.ARM_JOINTS[arm], pr2.PARK_CONFIGURATIONS[arm], strict=True)))
            self.set_gripper_opening(arm, pr2.GRIPPER_MAX_OPENING)
        for type_name in self.scenario.object_types:
            self.add_object(self.probe(type_name), type_name, Pose())
            self.remove_object(self.probe(type_name))
        if objects:
            for o in self.scenario.objects:
                self.add_object(o.name, o.type, o.pose)

    # --- lifecycle -------------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- objects -----------------------------------------------------------------------------

    def object_type(self, type_name: str) -> ObjectType:
        """Shape description of an object type."""
        return self.scenario.object_types[type_name]

    def add_object(self, name: str, type_name: str, pose: Pose) -> int:
        """Create object ``name`` (or show and move it if it exists); returns its body id."""
        if name in self.bodies:
            self._present[name] = True
            self.set_object_pose(name, pose)
            return self.bodies[name]
        t = self.object_type(type_name)
        c = self.client
        if t.shape == "box":
            half = list(t.half_extents)
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(t.color), physicsClientId=c)
        else:
            r, h = t.size
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=h, rgbaColor=list(t.color), physicsClientId=c)
        body = p.createMultiBody(t.mass, col, vis, list(pose.position), list(pose.orientation), physicsClientId=c)
        p.changeDynamics(
            body, -1, lateralFriction=0.8, spinningFriction=0.001, rollingFriction=0.0001, physicsClientId=c
        )
        self.bodies[name] = body
        self.types[name] = type_name
        self._present[name] = True
        return int(body)

    @staticmethod
    def probe(type_name: str) -> str:
        """Name of the hidden probe body of a type (for placement checks; never in the belief)."""
        return f"probe/{type_name}"

    def remove_object(self, name: str) -> None:
        """Take ``name`` out of the world (parked far away; its body is kept for save/restore)."""
        body = self.bodies[name]
        index = list(self.bodies).index(name)
        p.resetBasePositionAndOrientation(
            body, (_PARK_X + 2.0 * index, _PARK_X, 0.5), (0, 0, 0, 1), physicsClientId=self.client
        )
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)
        self._present[name] = False
        for arm, h in list(self.held.items()):
            if h.name == name:
                del self.held[arm]

    def object_names(self) -> list[str]:
        """Names of the objects present, in creation order."""
        return [n for n, here in self._present.items() if here]

    def object_pose(self, name: str) -> Pose:
        """Centre pose of object ``name`` in map."""
        pos, orn = p.getBasePositionAndOrientation(self.bodies[name], physicsClientId=self.client)
        return _pose(pos, orn)

    def set_object_pose(self, name: str, pose: Pose) -> None:
        """Teleport object ``name`` (velocities zeroed)."""
        body = self.bodies[name]
        p.resetBasePositionAndOrientation(body, pose.position, pose.orientation, physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def object_at_body(self, body: int) -> str | None:
        """Name of the object with pybullet id ``body``."""
        for n, b in self.bodies.items():
            if b == body:
                return n
        return None

    # --- furniture ---------------------------------------------------------------------------

    def furniture_pose(self, name: str) -> Pose:
        """Centre pose of furniture ``name`` in map (where this world has it)."""
        pos, orn = p.getBasePositionAndOrientation(self.furniture[name], physicsClientId=self.client)
        return _pose(pos, orn)

    def furniture_poses(self) -> dict[str, Pose]:
        """Centre poses of every piece of furniture, in scenario order."""
        return {name: self.furniture_pose(name) for name in self.furniture}

    def set_furniture_pose(self, name: str, pose: Pose) -> None:
        """Move furniture ``name`` to ``pose`` (its yaw only counts); ``scenario`` follows.

        The navigation checks read the footprints from ``scenario.furniture``, so a world whose
        furniture is not where the map says (the reality stand-in) must keep both in step.
        """
        upright = Pose.from_xy_yaw(pose.position[0], pose.position[1], pose.yaw, pose.position[2])
        p.resetBasePositionAndOrientation(
            self.furniture[name], upright.position, upright.orientation, physicsClientId=self.client
        )
        moved = tuple(
            replace(f, position=upright.position, yaw=upright.yaw) if f.name == name else f
            for f in self.scenario.furniture
        )
        self.scenario = replace(self.scenario, furniture=moved)

    def show_furniture(self, poses: Mapping[str, Pose]) -> None:
        """Furniture at ``poses`` (name → pose in map), every other piece at its map pose again.

        For the perfect-model bound: the next belief without furniture finds the map again. A piece
        at its map pose counts as not moved; ``scenario`` follows (the costmaps' cache is keyed by
        its furniture). ValueError for an unknown piece or a pose not finite, before anything moves.
        """
        for name, pose in poses.items():
            if name not in self.furniture:
                raise ValueError(f"no furniture {name!r} in scenario {self.scenario.name!r}")
            if not all(math.isfinite(v) for v in (*pose.position, *pose.orientation)):
                raise ValueError(f"furniture {name}: pose {pose} is not finite")
        moved = {n: pose for n, pose in poses.items() if not _at(self._map_furniture[n], pose)}
        if moved == self._shown_furniture:
            return
        for name in self._shown_furniture.keys() - moved.keys():
            f = self._map_furniture[name]
            # As the constructor placed it, so the map's poses come back bit for bit.
            q = p.getQuaternionFromEuler((0.0, 0.0, f.yaw))
            p.resetBasePositionAndOrientation(self.furniture[name], list(f.position), q, physicsClientId=self.client)
        self.scenario = replace(
            self.scenario,
            furniture=tuple(f if f.name in moved else self._map_furniture[f.name] for f in self.scenario.furniture),
        )
        for name, pose in moved.items():
            self.set_furniture_pose(name, pose)
        self._shown_furniture = dict(moved)

    # --- robot -------------------------------------------------------------------------------

    def base_pose(self) -> Pose:
        """``base_footprint`` in map."""
        pos, orn = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
        return _pose(pos, orn)

    def set_base_pose(self, pose: Pose) -> None:
        """Teleport the base (held objects move along)."""
        p.resetBasePositionAndOrientation(self.robot, pose.position, pose.orientation, physicsClientId=self.client)
        self.update_held()

    def joint_position(self, name: str) -> float:
        """One joint's position (``*_gripper_joint``: the finger gap)."""
        if name.endswith("_gripper_joint"):
            return self.gripper_opening("right" if name[0] == "r" else "left")
        return float(p.getJointState(self.robot, self.joint_index[name], physicsClientId=self.client)[0])

    def joint_positions(self) -> dict[str, float]:
        """All actuated joints plus the two gripper gaps."""
        out: dict[str, float] = {}
        for j, state in zip(
            self._movable, p.getJointStates(self.robot, self._movable, physicsClientId=self.client), strict=True
        ):
            out[p.getJointInfo(self.robot, j, physicsClientId=self.client)[1].decode()] = float(state[0])
        for arm in ARMS:
            out[pr2.gripper_joint(arm)] = self.gripper_opening(arm)
        return out

    def set_joint_positions(self, positions: Mapping[str, float], *, update_held: bool = True) -> None:
        """Teleport joints (unknown names are ignored; gripper gaps accepted)."""
        c = self.client
        for name, value in positions.items():
            if name.endswith("_gripper_joint") and name[0] in "rl" and len(name) == len("r_gripper_joint"):
                self.set_gripper_opening("right" if name[0] == "r" else "left", value)
            elif name in self.joint_index:
                p.resetJointState(self.robot, self.joint_index[name], float(value), 0.0, physicsClientId=c)
        if update_held:
            self.update_held()

    def gripper_opening(self, arm: str) -> float:
        """Finger gap of ``arm``'s gripper."""
        j = self.joint_index[f"{pr2.arm_prefix(arm)}_gripper_l_finger_joint"]
        return 2.0 * float(p.getJointState(self.robot, j, physicsClientId=self.client)[0])

    def set_gripper_opening(self, arm: str, opening: float) -> None:
        """Set the finger gap (clamped to 0..0.09 m)."""
        half = min(max(opening, 0.0), pr2.GRIPPER_MAX_OPENING) / 2.0
        prefix = pr2.arm_prefix(arm)
        for f in ("l", "r"):
            p.resetJointState(
                self.robot,
                self.joint_index[f"{prefix}_gripper_{f}_finger_joint"],
                half,
                0.0,
                physicsClientId=self.client,
            )

    def link_pose(self, link: str) -> Pose:
        """Pose of a robot link frame in map."""
        index = self.link_index[link]
        if index < 0:
            return self.base_pose()
        state = p.getLinkState(self.robot, index, computeForwardKinematics=True, physicsClientId=self.client)
        return _pose(state[4], state[5])

    def tool_pose(self, arm: str) -> Pose:
        """``r_/l_gripper_tool_frame`` in map."""
        return self.link_pose(pr2.tool_link(arm))

    def camera_pose(self) -> Pose:
        """The head camera frame (x forward, z up) in map."""
        return self.link_pose(pr2.CAMERA_LINK)

    # --- holding -----------------------------------------------------------------------------

    def attach(self, arm: str, name: str) -> None:
        """Hold ``name`` in ``arm`` at its current pose relative to the tool frame."""
        self.held[arm] = Held(name, self.tool_pose(arm).inverse().compose(self.object_pose(name)))

    def detach(self, arm: str) -> str | None:
        """Let go of what ``arm`` holds; returns its name."""
        h = self.held.pop(arm, None)
        return h.name if h else None

    def held_bodies(self) -> set[int]:
        """Body ids of held objects."""
        return {self.bodies[h.name] for h in self.held.values()}

    def update_held(self) -> None:
        """Move held objects along with their grippers."""
        for arm, h in self.held.items():
            self.set_object_pose(h.name, self.tool_pose(arm).compose(h.in_tool))

    def step(self, steps: int) -> None:
        """Step physics; the robot is kinematic (re-posed) and held objects stay in the grippers."""
        c = self.client
        joints = p.getJointStates(self.robot, self._movable, physicsClientId=c)
        fingers = [j for n, j in self.joint_index.items() if "finger" in n]
        all_joints = self._movable + fingers
        targets = [[s[0]] for s in joints] + [[p.getJointState(self.robot, j, physicsClientId=c)[0]] for j in fingers]
        still = [[0.0]] * len(all_joints)
        for _ in range(steps):
            p.stepSimulation(physicsClientId=c)
            p.resetJointStatesMultiDof(self.robot, all_joints, targets, still, physicsClientId=c)
            self.update_held()

    # --- state -------------------------------------------------------------------------------

    @contextmanager
    def saved(self) -> Iterator[World]:
        """Restore the whole world state (bodies, joints, holding) on exit.

        Objects must not be created inside the block (pybullet cannot restore a changed
        body set); removing and re-adding known objects is fine.
        """
        state = p.saveState(physicsClientId=self.client)
        held = dict(self.held)
        present = dict(self._present)
        try:
            yield self
        finally:
            p.restoreState(stateId=state, physicsClientId=self.client)
            p.removeState(state, physicsClientId=self.client)
            self.held = held
            self._present = present

    def apply_belief(self, belief: BeliefState) -> None:
        """Make the world show ``belief``: furniture (:meth:`show_furniture`), robot, joints, the
        believed objects only, holding."""
        self.show_furniture(belief.furniture)
        self.held = {}
        self.set_base_pose(belief.robot_pose)
        self.set_joint_positions(belief.joint_positions, update_held=False)
        for name in list(self.bodies):
            if name not in belief.objects and self._present[name] and not name.startswith("probe/"):
                self.remove_object(name)
        for name, obj in belief.objects.items():
            self.add_object(name, obj.type, obj.pose)
        for arm, name in belief.held.items():
            if name in self.bodies:
                self.attach(arm, name)

    def ground_truth(self) -> BeliefState:
        """The true state, in belief-state form (for the reality side only)."""
        objects = {n: ObjectBelief(n, self.types[n], self.object_pose(n)) for n in self.object_names()}
        return BeliefState(
            robot_pose=self.base_pose(),
            joint_positions=self.joint_positions(),
            objects=objects,
            held={arm: h.name for arm, h in self.held.items()},
        )
