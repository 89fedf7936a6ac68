"""Random layouts: a scenario's objects at random poses on their start locations (issue 12, item 5).

The paper's breakfast scenario starts from "a random but fixed configuration" in which objects
are at least 2 cm apart and none is "completely out of reach". :func:`random_layout` draws such a
configuration from a seed, so a benchmark can run on layouts nobody tuned on:

- each object gets a uniform random yaw and a uniform random position at which its footprint
  (box or circle, with yaw) lies fully inside its own start location, resting on the surface;
- its footprint keeps :data:`LAYOUT_CLEARANCE` to every other object's footprint;
- it is reachable: for one of at most :data:`LAYOUT_BASE_SAMPLES` ``reach`` base samples of
  :class:`~foresight_world.knowledge.GeometricKnowledge`, some arm and grasp of its type gets
  through the reaching trajectory (pregrasp, grasp) in the
  :class:`~foresight_world.projection.ProjectionEngine` (navigation and collision checks, IK with
  the engine's reach margin), with the other objects of the layout in place; a new object must
  also leave every earlier one reachable.

A pose that fails is resampled; an object that fails :data:`LAYOUT_TRIES` times raises
:class:`LayoutError`. Everything is drawn from ``random.Random(seed)``, so a seed gives one layout.
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Iterable
from dataclasses import dataclass
from itertools import islice

from foresight.belief import ARMS
from foresight.failures import (
    ManipulationPoseInCollision,
    ManipulationPoseUnreachable,
    NavigationPoseInCollision,
    NavigationPoseUnreachable,
)
from foresight.geometry import Pose

from .knowledge import GeometricKnowledge
from .projection import ProjectionEngine
from .scenario import Location, ObjectSpec, ObjectType, Scenario, ScenarioError
from .world import World

__all__ = [
    "FETCH_TORSO",
    "LAYOUT_BASE_SAMPLES",
    "LAYOUT_CLEARANCE",
    "LAYOUT_TRIES",
    "Footprint",
    "LayoutError",
    "Reach",
    "footprint",
    "footprint_distance",
    "layout_summary",
    "random_layout",
    "reach_witness",
]

LAYOUT_CLEARANCE = 0.02
"""Minimum gap (m) between two objects' footprints."""
LAYOUT_BASE_SAMPLES = 30
"""``reach`` base samples tried per reachability check."""
LAYOUT_TRIES = 40
"""Poses drawn per object before the layout gives up."""
FETCH_TORSO = 0.3
"""Torso height the fetching plan sets before reaching (``ExecutionContext.torso_height``)."""

_FAILURES = (
    NavigationPoseUnreachable,
    NavigationPoseInCollision,
    ManipulationPoseUnreachable,
    ManipulationPoseInCollision,
)


class LayoutError(ScenarioError):
    """No layout with the required clearance and reachability was found within the bounds."""


@dataclass(frozen=True)
class Footprint:
    """An object's outline on its surface: a box ``(hx, hy)`` at ``yaw`` or a circle of radius ``hx``."""

    x: float
    y: float
    yaw: float
    hx: float
    hy: float
    circle: bool

    def corners(self) -> list[tuple[float, float]]:
        """The box's four corners in map (counter-clockwise)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return [
            (self.x + c * u - s * v, self.y + s * u + c * v)
            for u, v in ((self.hx, self.hy), (-self.hx, self.hy), (-self.hx, -self.hy), (self.hx, -self.hy))
        ]

    def extent(self) -> tuple[float, float]:
        """Half sizes of the axis-aligned bounding box in map."""
        if self.circle:
            return (self.hx, self.hx)
        c, s = abs(math.cos(self.yaw)), abs(math.sin(self.yaw))
        return (self.hx * c + self.hy * s, self.hx * s + self.hy * c)

    def inside(self, location: Location) -> bool:
        """Whether the whole outline lies inside the location's region."""
        ex, ey = self.extent()
        return (
            location.x[0] <= self.x - ex
            and self.x + ex <= location.x[1]
            and (location.y[0] <= self.y - ey and self.y + ey <= location.y[1])
        )


@dataclass(frozen=True)
class Reach:
    """A witness of reachability: from ``base``, ``arm`` with ``grasp`` gets to the grasp pose."""

    base: Pose
    arm: str
    grasp: str


def footprint(otype: ObjectType, pose: Pose) -> Footprint:
    """The outline of an upright object of type ``otype`` at ``pose``."""
    hx, hy, _ = otype.half_extents
    return Footprint(pose.position[0], pose.position[1], pose.yaw, hx, hy, otype.shape == "cylinder")


def _to_box_frame(box: Footprint, x: float, y: float) -> tuple[float, float]:
    dx, dy = x - box.x, y - box.y
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    return (c * dx + s * dy, -s * dx + c * dy)


def _point_box_distance(box: Footprint, x: float, y: float) -> float:
    u, v = _to_box_frame(box, x, y)
    return math.hypot(max(abs(u) - box.hx, 0.0), max(abs(v) - box.hy, 0.0))


def _boxes_overlap(a: Footprint, b: Footprint) -> bool:
    ca, cb = a.corners(), b.corners()
    for box in (a, b):
        for ux, uy in ((math.cos(box.yaw), math.sin(box.yaw)), (-math.sin(box.yaw), math.cos(box.yaw))):
            pa = [ux * x + uy * y for x, y in ca]
            pb = [ux * x + uy * y for x, y in cb]
            if max(pa) < min(pb) or max(pb) < min(pa):
                return False
    return True


def footprint_distance(a: Footprint, b: Footprint) -> float:
    """Gap (m) between two outlines; 0 when they overlap."""
    if a.circle and b.circle:
        return max(0.0, math.hypot(a.x - b.x, a.y - b.y) - a.hx - b.hx)
    if a.circle or b.circle:
        circle, box = (a, b) if a.circle else (b, a)
        return max(0.0, _point_box_distance(box, circle.x, circle.y) - circle.hx)
    if _boxes_overlap(a, b):
        return 0.0
    # Separated convex polygons: the closest pair involves a corner of one of them.
    return min(
        *(_point_box_distance(b, x, y) for x, y in a.corners()),
        *(_point_box_distance(a, x, y) for x, y in b.corners()),
    )


def reach_witness(
    world: World,
    name: str,
    rng: random.Random,
    *,
    engine: ProjectionEngine | None = None,
    knowledge: GeometricKnowledge | None = None,
    base_samples: int = LAYOUT_BASE_SAMPLES,
    candidates: Iterable[Reach] = (),
) -> Reach | None:
    """Some base pose, arm and grasp with which the projection engine reaches object ``name``.

    ``candidates`` (e.g. an earlier witness) are tried first, then ``base_samples`` ``reach``
    base samples drawn with ``rng``, each with both arms and every grasp of the type. The
    world is left as it was.
    """
    engine = engine or ProjectionEngine(world)
    knowledge = knowledge or GeometricKnowledge(world)
    otype = world.types[name]
    pose = world.object_pose(name)
    grasps = knowledge.grasps(otype)
    opening = knowledge.gripper_opening(otype)
    trajectories = {g: knowledge.reaching_trajectory(otype, "", g, pose) for g in grasps}

    def park() -> None:
        for a in ARMS:
            engine.park_arm(a)
        engine.move_torso(FETCH_TORSO)

    def attempt(arm: str, grasp: str) -> bool:
        park()
        engine.set_gripper(arm, opening)
        try:
            engine.move_arm(arm, trajectories[grasp])
        except _FAILURES:
            return False
        return True

    with world.saved():
        for c in candidates:
            park()
            try:
                engine.navigate(c.base)
            except _FAILURES:
                continue
            if attempt(c.arm, c.grasp):
                return c
        for base in islice(knowledge.robot_base_locations(pose, "reach", rng), base_samples):
            park()
            try:
                engine.navigate(base)
            except _FAILURES:
                continue
            for arm in ARMS:
                for grasp in grasps:
                    if attempt(arm, grasp):
                        return Reach(base, arm, grasp)
    return None


def _sample_pose(rng: random.Random, otype: ObjectType, location: Location) -> Pose | None:
    """A random yaw and a uniform position at which the outline fits the location, or ``None``."""
    yaw = rng.uniform(-math.pi, math.pi)
    ex, ey = footprint(otype, Pose.from_xy_yaw(0.0, 0.0, yaw)).extent()
    x0, x1 = location.x[0] + ex, location.x[1] - ex
    y0, y1 = location.y[0] + ey, location.y[1] - ey
    if x0 > x1 or y0 > y1:
        return None
    # z as the scenario loader places an object on a location (``scenario._placed``).
    return Pose.from_xy_yaw(rng.uniform(x0, x1), rng.uniform(y0, y1), yaw, location.z + otype.height / 2.0)


def _generate(scenario: Scenario, seed: int) -> tuple[Scenario, int]:
    """The layout for ``seed`` and how many drawn poses were rejected on the way."""
    rng = random.Random(seed)
    placed: dict[str, ObjectSpec] = {}
    witnesses: dict[str, Reach] = {}
    rejected = 0
    world = World(scenario, objects=False)
    try:
        engine = ProjectionEngine(world)
        knowledge = GeometricKnowledge(world)
        for spec in scenario.objects:
            otype = scenario.object_types[spec.type]
            location = scenario.locations[spec.location]
            why = "no pose was tried"
            for _ in range(LAYOUT_TRIES):
                pose = _sample_pose(rng, otype, location)
                if pose is None:
                    why = f"it does not fit into location {spec.location!r}"
                    rejected += 1
                    continue
                mine = footprint(otype, pose)
                near = [
                    o.name
                    for o in placed.values()
                    if footprint_distance(mine, footprint(scenario.object_types[o.type], o.pose)) < LAYOUT_CLEARANCE
                ]
                if near:
                    why = f"no pose on {spec.location!r} keeps {LAYOUT_CLEARANCE:.2f} m to the other objects"
                    rejected += 1
                    continue
                world.add_object(spec.name, spec.type, pose)
                found = _reachable(
                    world, rng=rng, engine=engine, knowledge=knowledge, names=[spec.name, *placed], witnesses=witnesses
                )
                if found is None:
                    placed[spec.name] = dataclasses.replace(spec, pose=pose)
                    break
                why = f"no pose leaves {found} reachable (within {LAYOUT_BASE_SAMPLES} base samples)"
                world.remove_object(spec.name)
                rejected += 1
            else:
                raise LayoutError(
                    f"{scenario.name}, layout seed {seed}: gave up on {spec.name} after {LAYOUT_TRIES} poses: {why}"
                )
    finally:
        world.close()
    layout = dataclasses.replace(
        scenario,
        name=f"{scenario.name}@layout-{seed}",
        description=f"{scenario.description} Random layout {seed} of the objects (foresight_world.layouts).".strip(),
        seed=seed,
        objects=tuple(placed[o.name] for o in scenario.objects),
    )
    return layout, rejected


def _reachable(
    world: World,
    *,
    rng: random.Random,
    engine: ProjectionEngine,
    knowledge: GeometricKnowledge,
    names: list[str],
    witnesses: dict[str, Reach],
) -> str | None:
    """Check (and update the witnesses of) ``names`` in order; the first unreachable one, or ``None``."""
    found: dict[str, Reach] = {}
    for name in names:
        earlier = [witnesses[name]] if name in witnesses else []
        w = reach_witness(world, name, rng, engine=engine, knowledge=knowledge, candidates=earlier)
        if w is None:
            return name
        found[name] = w
    witnesses.update(found)
    return None


def random_layout(scenario: Scenario, seed: int) -> Scenario:
    """A copy of ``scenario`` whose objects stand at random, reachable poses on their start locations.

    Objects keep their names, types and locations; their poses are drawn from
    ``random.Random(seed)`` (at least :data:`LAYOUT_CLEARANCE` apart, fully inside the location,
    each reachable by some base pose, arm and grasp). Furniture, locations, targets and the robot
    stay; the name becomes ``<name>@layout-<seed>`` and ``seed`` the layout seed (``path`` still
    names the YAML file the kitchen came from, not the layout).

    Raises:
        LayoutError: an object found no acceptable pose within :data:`LAYOUT_TRIES` draws.
    """
    return _generate(scenario, seed)[0]


def layout_summary(scenario: Scenario) -> dict[str, list[float]]:
    """Object name → ``[x, y, yaw]`` (rounded to mm and mrad), for reports."""
    return {
        o.name: [round(o.pose.position[0], 3), round(o.pose.position[1], 3), round(o.pose.yaw, 3)]
        for o in scenario.objects
    }
