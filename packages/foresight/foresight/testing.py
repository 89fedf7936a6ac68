"""Fast fakes for tests and examples: a tiny geometric kitchen, process modules over it,
world knowledge for it and projection backends. Public so other packages' tests reuse them.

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
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from .belief import ARMS, BeliefState
from .belief_sampling import diagonal_covariance
from .context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from .failures import (
    GripperClosedCompletely,
    ManipulationPoseUnreachable,
    NavigationPoseInCollision,
    PerceptionObjectNotFound,
)
from .fake_kitchen import GRASPS, ROBOT_RADIUS, SURFACES, FakeKnowledge, Surface
from .geometry import Pose, rotate_vector
from .library import PlanLibrary
from .plain import to_plain
from .plans import default_library
from .process_modules import Detection
from .projection_contract import ProjectionBackend, ProjectionJob, ProjectionRunResult
from .projection_run import run_projection_job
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


class FakeProjection:
    """A :class:`~foresight.projection_contract.ProjectionBackend` over fresh fake worlds, in this process.

    Each job runs as a worker would: in a new fake world built from the job's belief (a belief
    sample when the job asks for one), with its own process modules and knowledge. ``on_tree``
    sees each run's tree before the run starts (e.g. to attach event listeners).
    """

    wire = False
    """Whether jobs and trees cross a JSON round trip (as over ROS): see :class:`FakeRemoteProjection`."""

    def __init__(
        self,
        workers: int = 1,
        arm_reach: float = 0.8,
        library: PlanLibrary | None = None,
        *,
        on_tree: Callable[[TaskTree], None] | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self._workers = workers
        self.arm_reach = arm_reach
        self.library = library or default_library()
        self.on_tree = on_tree
        self.clock = clock
        self.jobs: list[ProjectionJob] = []
        self.runs: list[tuple[int, FakeProcessModules]] = []
        self._lock = threading.Lock()

    @property
    def workers(self) -> int:
        return self._workers

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        """Run ``job`` in a fresh fake world built from its belief."""
        if self.wire:
            wire = json.loads(json.dumps(to_plain(job.segment.arguments)))
            job = replace(
                job,
                belief=BeliefState.from_data(json.loads(json.dumps(job.belief.to_data()))),
                segment=Segment(job.segment.name, wire),
            )
        belief = job.run_belief()
        pm = FakeProcessModules(FakeWorld.from_belief(belief), arm_reach=self.arm_reach, grip_tolerance=0.05)
        with self._lock:
            self.jobs.append(job)
            self.runs.append((job.run_index, pm))
        result = run_projection_job(
            job,
            self.library,
            pm,
            FakeKnowledge(),
            belief=belief,
            clock=self.clock or time.time,
            on_tree=self.on_tree,
            record_events=not self.wire,
        )
        if not self.wire:
            return result
        return replace(result, tree=TaskTree.from_data(json.loads(json.dumps(result.tree.to_data()))))


class FakeRemoteProjection(FakeProjection):
    """A :class:`FakeProjection` whose jobs and trees cross a JSON round trip, as over ROS."""

    wire = True


def make_fake_context(
    seed: int = 0,
    *,
    world: FakeWorld | None = None,
    projection: ProjectionBackend | None = None,
    runs: int = 3,
    perception_noise: float = 0.0,
    arm_reach: float = 0.8,
    candidate_order: str = "sampled",
    library: PlanLibrary | None = None,
) -> tuple[PlanContext, FakeProcessModules]:
    """A context over the fake kitchen with a simulated clock; returns it and the process modules.

    ``candidate_order="fixed"`` makes the rules yield arms and grasps in knowledge order, so a
    test can name the candidates in the order they come.
    """
    clock = SimClock(1000.0)
    world = world or default_world(seed=seed)
    pm = FakeProcessModules(world, arm_reach=arm_reach, perception_noise=perception_noise, clock=clock, seed=seed)
    deps = PlanDependencies(
        pm, FakeKnowledge(), library or default_library(), clock.now, candidate_order=candidate_order
    )
    ctx = PlanContext(
        deps,
        belief=BeliefHolder(BeliefState(robot_pose=world.robot_pose)),
        tree=TaskTree("real", clock.now),
        seed=seed,
        projection=ProjectionSettings(projection, runs),
    )
    return ctx, pm
