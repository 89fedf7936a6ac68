"""Fast fakes for tests and examples: a tiny geometric kitchen, process modules over it,
world knowledge for it and a projection context. Public so other packages' tests reuse them.

The model: two surfaces (``counter`` at +x, ``table`` at −x) that the base (radius
:data:`ROBOT_RADIUS`) must not overlap; an arm reaches a tool pose iff it is within
``arm_reach`` of its shoulder (horizontally), on its own side of the robot, and — for side
grasps — approached from the robot's side; the gripper closes on an object iff the tool is
within ``grip_tolerance`` of the object's true position. Perception sees objects near the
looked-at point, with optional Gaussian position noise. A :class:`SimClock` advances with
motion durations.
"""

from __future__ import annotations

import json
import math
import random
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

from .belief import ARMS, BeliefState
from .belief_sampling import diagonal_covariance
from .context import BeliefHolder, PlanContext
from .failures import (
    GripperClosedCompletely,
    ManipulationPoseUnreachable,
    NavigationPoseInCollision,
    PerceptionObjectNotFound,
    PlanFailure,
)
from .geometry import Pose, Quaternion, quaternion_multiply, rotate_vector
from .plain import to_plain
from .process_modules import Detection
from .projection import ProjectionJob, ProjectionWorld, run_projection_job
from .segments import Segment
from .task_tree import TaskTree

__all__ = [
    "GRASPS",
    "ROBOT_RADIUS",
    "SURFACES",
    "FakeKnowledge",
    "FakeProcessModules",
    "FakeProjection",
    "FakeRemoteProjection",
    "FakeWorld",
    "SimClock",
    "Surface",
    "default_world",
    "make_fake_context",
]

ROBOT_RADIUS = 0.35


@dataclass(frozen=True)
class Surface:
    """An axis-aligned furniture top: x/y extent and height."""

    x: tuple[float, float]
    y: tuple[float, float]
    z: float

    def contains(self, px: float, py: float, margin: float = 0.0) -> bool:
        """True if (px, py) is within the extent grown by ``margin``."""
        return self.x[0] - margin <= px <= self.x[1] + margin and self.y[0] - margin <= py <= self.y[1] + margin


SURFACES: dict[str, Surface] = {
    "counter": Surface((1.4, 2.0), (-0.8, 0.8), 0.9),
    "table": Surface((-2.0, -1.2), (-0.6, 0.6), 0.75),
}

GRASPS: dict[str, tuple[tuple[str, ...], float, float]] = {
    "cup": (("back", "front", "left-side", "right-side"), 50.0, 0.10),
    "milk": (("back", "front", "left-side", "right-side"), 15.0, 0.10),
    "cereal": (("back", "front"), 20.0, 0.10),
    "bowl": (("top",), 100.0, 0.10),
    "spoon": (("top",), 100.0, 0.04),
}
"""CRAM's grasp table (DESIGN §5): grasps, effort N, opening m."""

_GRASP_ROTATION: dict[str, Quaternion] = {
    "back": (0.0, 0.0, 0.0, 1.0),
    "front": (0.0, 0.0, 1.0, 0.0),
    "left-side": (0.0, 0.0, -math.sqrt(0.5), math.sqrt(0.5)),
    "right-side": (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)),
    "top": (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)),
}


class SimClock:
    """A simulated clock: ``now()`` and ``advance(seconds)``."""

    def __init__(self, start: float = 0.0) -> None:
        self.time = start

    def now(self) -> float:
        """Current simulated time, seconds."""
        return self.time

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` pass."""
        self.time += seconds


@dataclass
class FakeWorld:
    """Ground truth of the fake kitchen: robot, objects (name → (type, pose)), held objects."""

    robot_pose: Pose = field(default_factory=Pose)
    objects: dict[str, tuple[str, Pose]] = field(default_factory=dict)
    held: dict[str, tuple[str, Pose]] = field(default_factory=dict)
    """arm → (object name, object pose relative to the tool)."""

    @classmethod
    def from_belief(cls, belief: BeliefState) -> FakeWorld:
        """A world as the belief has it (what projection starts from)."""
        objects = {n: (o.type, o.pose) for n, o in belief.objects.items()}
        held = {arm: (name, Pose()) for arm, name in belief.held.items()}
        return cls(belief.robot_pose, objects, held)


def default_world(yaw_noise: float = 0.0, seed: int = 0) -> FakeWorld:
    """The breakfast objects on the counter, robot in the middle of the kitchen."""
    rng = random.Random(seed)
    spots = {"milk": (1.55, 0.45), "cup": (1.5, 0.1), "cereal": (1.6, -0.25), "bowl": (1.5, -0.5), "spoon": (1.55, 0.7)}
    objects = {
        f"{t}-1": (t, Pose.from_xy_yaw(x, y, math.pi + rng.uniform(-yaw_noise, yaw_noise), z=0.95))
        for t, (x, y) in spots.items()
    }
    return FakeWorld(Pose.from_xy_yaw(0.0, 0.0, 0.0), objects)


class FakeProcessModules:
    """:class:`~foresight.process_modules.ProcessModules` over a :class:`FakeWorld`."""

    def __init__(
        self,
        world: FakeWorld,
        *,
        arm_reach: float = 0.8,
        grip_tolerance: float = 0.03,
        perception_noise: float = 0.0,
        view_radius: float = 0.6,
        clock: SimClock | None = None,
        seed: int = 0,
    ) -> None:
        self.world = world
        self.arm_reach = arm_reach
        self.grip_tolerance = grip_tolerance
        self.perception_noise = perception_noise
        self.view_radius = view_radius
        self.clock = clock
        self.fail_grips = 0
        """Make the next ``fail_grips`` grips close on nothing (for failure-handling tests)."""
        self.calls: list[tuple[str, object]] = []
        self._rng = random.Random(seed)
        self._tool: dict[str, Pose | None] = dict.fromkeys(ARMS)
        self._look: Pose | None = None

    def _spend(self, seconds: float) -> None:
        if self.clock is not None:
            self.clock.advance(seconds)

    def count(self, name: str) -> int:
        """How many times the motion ``name`` was called."""
        return sum(1 for c, _ in self.calls if c == name)

    def navigate(self, pose: Pose) -> Pose:
        """Teleport the base there unless it would overlap furniture."""
        self.calls.append(("navigate", pose))
        x, y, _ = pose.position
        if any(s.contains(x, y, ROBOT_RADIUS) for s in SURFACES.values()):
            raise NavigationPoseInCollision(f"base at ({x:.2f}, {y:.2f}) hits furniture")
        start = self.world.robot_pose
        self._spend(start.distance_to(pose) / 0.5 + start.angle_to(pose))
        self.world.robot_pose = pose
        return pose

    def move_torso(self, height: float) -> None:
        """Torso moves are free in the fake."""
        self.calls.append(("move_torso", height))

    def look_at(self, target: Pose) -> None:
        """Remember what the camera points at."""
        self.calls.append(("look_at", target))
        self._spend(0.3)
        self._look = target

    def detect(self, object_type: str) -> list[Detection]:
        """Objects of the type (any type for ``""``) near the looked-at point (noisy positions)."""
        self.calls.append(("detect", object_type))
        self._spend(1.0)
        held = {name for name, _ in self.world.held.values()}
        found = []
        for name, (otype, pose) in self.world.objects.items():
            if (object_type and otype != object_type) or name in held:
                continue
            if self._look is None or math.dist(pose.position[:2], self._look.position[:2]) > self.view_radius:
                continue
            sigma = self.perception_noise
            seen = pose.translated(self._rng.gauss(0, sigma), self._rng.gauss(0, sigma)) if sigma > 0 else pose
            covariance = diagonal_covariance(x=sigma, y=sigma) if sigma > 0 else ()
            found.append(Detection(name, otype, seen, covariance))
        if not found:
            raise PerceptionObjectNotFound(f"no {object_type or 'object'} in view")
        return found

    def park_arm(self, arm: str) -> None:
        """Tuck the arm (held objects stay in the gripper)."""
        self.calls.append(("park_arm", arm))
        self._tool[arm] = None

    def reachable(self, arm: str, tool: Pose) -> bool:
        """The fake kinematics: distance to the shoulder, arm side and approach direction."""
        robot = self.world.robot_pose
        shoulder = robot.compose(Pose((0.0, 0.188 if arm == "left" else -0.188, 0.0)))
        rel = robot.inverse().compose(tool)
        if (arm == "left" and rel.position[1] < -0.3) or (arm == "right" and rel.position[1] > 0.3):
            return False
        dx, dy = tool.position[0] - shoulder.position[0], tool.position[1] - shoulder.position[1]
        dist = math.hypot(dx, dy)
        if dist > self.arm_reach or not 0.3 <= tool.position[2] <= 1.6:
            return False
        ax, ay, az = rotate_vector(tool.orientation, (1.0, 0.0, 0.0))
        if abs(az) > 0.7 or dist < 1e-6:
            return True
        return (ax * dx + ay * dy) / (math.hypot(ax, ay) * dist) >= math.cos(math.radians(80))

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Teleport the tool through the waypoints; fails at the first unreachable one."""
        self.calls.append(("move_arm", (arm, tuple(waypoints))))
        for w in waypoints:
            if not self.reachable(arm, w):
                raise ManipulationPoseUnreachable(f"{arm} arm cannot reach {w.position}")
            self._tool[arm] = w
            self._spend(0.5)

    def set_gripper(self, arm: str, opening: float) -> None:
        """Open the gripper; a held object stays where the tool put it."""
        self.calls.append(("set_gripper", (arm, opening)))
        self._spend(1.0)
        held = self.world.held.pop(arm, None)
        tool = self._tool[arm]
        if held is not None and tool is not None:
            name, offset = held
            otype, _ = self.world.objects[name]
            self.world.objects[name] = (otype, tool.compose(offset))

    def grip(self, arm: str, effort: float) -> None:
        """Close the gripper; hold the object between the fingers or fail."""
        self.calls.append(("grip", (arm, effort)))
        self._spend(1.0)
        tool = self._tool[arm]
        if self.fail_grips > 0 or tool is None:
            self.fail_grips = max(0, self.fail_grips - 1)
            raise GripperClosedCompletely(f"{arm} gripper closed on nothing")
        held = {name for name, _ in self.world.held.values()}
        for name, (_, pose) in self.world.objects.items():
            if name not in held and math.dist(pose.position, tool.position) <= self.grip_tolerance:
                self.world.held[arm] = (name, tool.inverse().compose(pose))
                return
        raise GripperClosedCompletely(f"{arm} gripper closed on nothing")


class FakeKnowledge:
    """:class:`~foresight.knowledge.WorldKnowledge` for the fake kitchen."""

    def __init__(self, targets: dict[str, Pose] | None = None, max_base_samples: int = 60) -> None:
        self.targets = targets if targets is not None else self.default_targets()
        self.max_base_samples = max_base_samples

    @staticmethod
    def default_targets() -> dict[str, Pose]:
        """Breakfast places on the table, facing +x."""
        spots = {"milk": 0.45, "cup": 0.15, "cereal": -0.15, "bowl": -0.35, "spoon": -0.5}
        return {t: Pose.from_xy_yaw(-1.35, y, 0.0, z=0.8) for t, y in spots.items()}

    def object_types(self) -> Sequence[str]:
        return list(GRASPS)

    def location_names(self) -> Sequence[str]:
        return list(SURFACES)

    def grasps(self, object_type: str) -> Sequence[str]:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[0]

    def gripper_opening(self, object_type: str) -> float:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[2]

    def grasping_force(self, object_type: str) -> float:
        return GRASPS.get(object_type, ((), 35.0, 0.10))[1]

    @staticmethod
    def _tool(at: Pose, grasp: str) -> Pose:
        return Pose(at.position, quaternion_multiply(at.orientation, _GRASP_ROTATION[grasp]), at.frame)

    def reaching_trajectory(self, object_type: str, arm: str, grasp: str, object_pose: Pose) -> list[Pose]:
        tool = self._tool(object_pose, grasp)
        ax, ay, az = rotate_vector(tool.orientation, (1.0, 0.0, 0.0))
        back = 0.2 if object_type == "bowl" else 0.15
        return [tool.translated(-ax * back, -ay * back, -az * back), tool]

    def lifting_trajectory(self, object_type: str, arm: str, grasp: str, reach: Sequence[Pose]) -> list[Pose]:
        return [reach[-1].translated(dz=0.15)]

    def putting_trajectory(self, object_type: str, arm: str, grasp: str, target_pose: Pose) -> list[Pose]:
        tool = self._tool(target_pose, grasp)
        return [tool.translated(dz=0.1), tool]

    def retracting_trajectory(self, object_type: str, arm: str, grasp: str, put: Sequence[Pose]) -> list[Pose]:
        ax, ay, az = rotate_vector(put[-1].orientation, (1.0, 0.0, 0.0))
        return [put[-1].translated(-ax * 0.15, -ay * 0.15, -az * 0.15)]

    def robot_base_locations(self, target: Pose, purpose: str, rng: random.Random) -> Iterator[Pose]:
        """Collision-free poses on a ring around the target, facing it (at most ``max_base_samples``)."""
        low, high = (0.5, 0.8) if purpose == "reach" else (0.9, 1.4)
        tx, ty, _ = target.position
        yielded = 0
        for _ in range(20 * self.max_base_samples):
            r, a = rng.uniform(low, high), rng.uniform(-math.pi, math.pi)
            x, y = tx + r * math.cos(a), ty + r * math.sin(a)
            if not any(s.contains(x, y, ROBOT_RADIUS) for s in SURFACES.values()):
                yield Pose.from_xy_yaw(x, y, math.atan2(ty - y, tx - x))
                yielded += 1
                if yielded >= self.max_base_samples:
                    return

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        """Points along the surface's long axis, centre first."""
        for name in [location] if location else list(SURFACES):
            s = SURFACES.get(name)
            if s is None:
                continue
            cx, cy = (s.x[0] + s.x[1]) / 2, (s.y[0] + s.y[1]) / 2
            for k in (0, 1, -1, 2, -2):
                y = cy + 0.4 * k
                if s.y[0] <= y <= s.y[1]:
                    yield Pose((cx, y, s.z))

    def target_locations(self, object_type: str, location: str, rng: random.Random) -> Iterator[Pose]:
        """The scenario's target for the type first, then random poses on the surface."""
        s = SURFACES.get(location)
        if s is None:
            return
        own = self.targets.get(object_type)
        if own is not None and s.contains(own.position[0], own.position[1]):
            yield own
        for _ in range(20):
            x, y = rng.uniform(s.x[0] + 0.1, s.x[1] - 0.1), rng.uniform(s.y[0] + 0.1, s.y[1] - 0.1)
            yield Pose.from_xy_yaw(x, y, 0.0, z=s.z + 0.05)


class FakeRemoteProjection:
    """A :class:`~foresight.projection.RemoteProjectionContext` that runs each job as a worker would.

    The job and the returned tree cross a JSON round trip, as they cross a process boundary in
    ``projection_world``; each run gets a fresh fake world built from the job's belief.
    """

    def __init__(self, workers: int = 1, arm_reach: float = 0.8) -> None:
        self._workers = workers
        self.arm_reach = arm_reach
        self.jobs: list[ProjectionJob] = []
        self._lock = threading.Lock()

    @property
    def workers(self) -> int:
        return self._workers

    def project(self, job: ProjectionJob) -> tuple[TaskTree, PlanFailure | None]:
        """Run ``job`` in a fresh fake world; the tree comes back through JSON."""
        wire = json.loads(json.dumps(to_plain(job.segment.arguments)))
        job = replace(
            job,
            belief=BeliefState.from_data(json.loads(json.dumps(job.belief.to_data()))),
            segment=Segment(job.segment.name, wire),
        )
        with self._lock:
            self.jobs.append(job)
        belief = job.run_belief()  # a belief sample when the job asks for one
        pm = FakeProcessModules(FakeWorld.from_belief(belief), arm_reach=self.arm_reach, grip_tolerance=0.05)
        tree, failure = run_projection_job(job, pm, FakeKnowledge(), belief=belief)
        return TaskTree.from_data(json.loads(json.dumps(tree.to_data()))), failure


class FakeProjection:
    """A :class:`~foresight.projection.ProjectionContext` over fresh fake worlds built from the belief."""

    def __init__(self, workers: int = 1, arm_reach: float = 0.8) -> None:
        self._workers = workers
        self.arm_reach = arm_reach
        self.runs: list[tuple[int, FakeProcessModules]] = []

    @property
    def workers(self) -> int:
        return self._workers

    @contextmanager
    def projection_run(self, run_index: int, belief: BeliefState) -> Iterator[ProjectionWorld]:
        pm = FakeProcessModules(FakeWorld.from_belief(belief), arm_reach=self.arm_reach, grip_tolerance=0.05)
        self.runs.append((run_index, pm))
        yield ProjectionWorld(pm)


def make_fake_context(
    seed: int = 0,
    *,
    world: FakeWorld | None = None,
    projection: FakeProjection | None = None,
    runs: int = 3,
    perception_noise: float = 0.0,
    arm_reach: float = 0.8,
    candidate_order: str = "sampled",
) -> tuple[PlanContext, FakeProcessModules]:
    """A context over the fake kitchen with a simulated clock; returns it and the process modules.

    ``candidate_order="fixed"`` makes the rules yield arms and grasps in knowledge order, so a
    test can name the candidates in the order they come.
    """
    clock = SimClock(1000.0)
    world = world or default_world(seed=seed)
    pm = FakeProcessModules(world, arm_reach=arm_reach, perception_noise=perception_noise, clock=clock, seed=seed)
    ctx = PlanContext(
        process_modules=pm,
        knowledge=FakeKnowledge(),
        belief=BeliefHolder(BeliefState(robot_pose=world.robot_pose)),
        tree=TaskTree("real", clock.now),
        seed=seed,
        clock=clock.now,
        projection=projection,
        projection_runs=runs,
        candidate_order=candidate_order,
    )
    return ctx, pm
