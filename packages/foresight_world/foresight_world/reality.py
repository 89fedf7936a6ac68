"""The reality engine: the stand-in for the physical PR2 and kitchen (DESIGN §2, §7).

Motions run continuously: arm moves are interpolated in joint space and collision-checked
along the path, the base path must exist on the map, physics settles released objects,
grasped objects ride in the gripper, and a simulated clock advances by the motion durations
of DESIGN §6. Failures come only from geometry, physics and noise (perception noise,
localization error on arrival, grasps that miss the true object), never from a random switch.

A :class:`RealityModel` says how reality differs from the robot's model: ``ideal`` (nothing),
``noise`` (perception and motion noise) or ``mismatch`` (noise plus the differences of
:mod:`foresight_world.mismatch`: furniture off the map, a localization estimate off the true
base through which every map-frame goal is interpreted, arm control error, flips that persist
for a viewpoint). :func:`build_world` makes the true world of a run, :func:`build_reality` the
engine over it.
"""

from __future__ import annotations

import math
import random
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from foresight.belief import BeliefState
from foresight.failures import (
    ManipulationGoalNotReached,
    ManipulationPoseInCollision,
    ManipulationPoseUnreachable,
    NavigationGoalNotReached,
    NavigationPoseUnreachable,
    PerceptionObjectNotFound,
)
from foresight.geometry import Pose
from foresight.process_modules import Detection

from . import pr2
from .collision import arm_motion_collisions, robot_collisions
from .costmaps import footprint_free
from .kinematics import Kinematics
from .mismatch import NO_MISMATCH, REALITY_MODES, Mismatch, displace_furniture, planar_error, stream, through_estimate
from .motion import SPEEDS, head_goal, joint_motion_duration, solve_arm, torso_moves
from .perception import NO_NOISE, Perception, PerceptionNoise
from .projection import _navigation_checks, grip_object, release_object
from .scenario import Scenario, load_scenario
from .world import World

__all__ = [
    "MotionNoise",
    "RealityEngine",
    "RealityModel",
    "SimClock",
    "build_reality",
    "build_world",
    "reality_model",
    "true_scenario",
]

_JOINT_STEP = 0.05
_SETTLE_STEPS = 120
_NAV_RESOLUTION = 0.1


class SimClock:
    """Simulated time in seconds; with ``real_time_factor`` it also sleeps (e.g. 10 → 10× faster than real)."""

    def __init__(self, start: float = 0.0, real_time_factor: float | None = None) -> None:
        self._now = start
        self.real_time_factor = real_time_factor

    def now(self) -> float:
        """Current simulated time."""
        return self._now

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` of simulated time pass."""
        if seconds < 0:
            raise ValueError("time does not run backwards")
        self._now += seconds
        if self.real_time_factor:
            time.sleep(seconds / self.real_time_factor)

    def reset(self, start: float = 0.0) -> None:
        """Set the time back to ``start`` (a new scenario run)."""
        self._now = start


@dataclass(frozen=True)
class MotionNoise:
    """Localization error on arrival and the navigation controller's goal tolerance."""

    base_xy_sigma: float = 0.01
    base_yaw_sigma: float = 0.01
    goal_tolerance: float = 0.05


@dataclass(frozen=True)
class RealityModel:
    """Everything that makes reality differ from the robot's model: noise and mismatch."""

    name: str
    perception: PerceptionNoise
    motion: MotionNoise
    mismatch: Mismatch


def reality_model(mode: str) -> RealityModel:
    """The model of a reality mode (``ideal``, ``noise``, ``mismatch``); raises ValueError for others."""
    if mode == "ideal":
        return RealityModel(mode, NO_NOISE, MotionNoise(0.0, 0.0), NO_MISMATCH)
    if mode == "noise":
        return RealityModel(mode, PerceptionNoise(), MotionNoise(), NO_MISMATCH)
    if mode == "mismatch":
        return RealityModel(mode, PerceptionNoise(), MotionNoise(), Mismatch())
    raise ValueError(f"unknown reality {mode!r} (known: {', '.join(REALITY_MODES)})")


def true_scenario(scenario: Scenario | str | Path, layout_seed: int = -1) -> Scenario:
    """The scenario of a run: its own layout (``layout_seed`` -1) or the random layout of ``layout_seed``."""
    s = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if layout_seed < -1:
        raise ValueError(f"layout seed {layout_seed}: -1 (the scenario's layout) or a seed >= 0")
    if layout_seed >= 0:
        from .layouts import random_layout  # only runs with random layouts need it

        s = random_layout(s, layout_seed)
    return s


def build_world(scenario: Scenario | str | Path, seed: int, model: RealityModel, layout_seed: int = -1) -> World:
    """The true world of a run: the layout's objects, furniture displaced by the map error of ``seed``."""
    world = World(true_scenario(scenario, layout_seed))
    displace_furniture(world, model.mismatch, stream(seed, "map"))
    return world


def build_reality(
    scenario: Scenario | str | Path,
    seed: int,
    mode: str = "mismatch",
    *,
    layout_seed: int = -1,
    clock: SimClock | None = None,
    kinematics: Kinematics | None = None,
) -> RealityEngine:
    """A reality engine over the true world of (``scenario``, ``layout_seed``, ``seed``, ``mode``)."""
    model = reality_model(mode)
    return RealityEngine(
        build_world(scenario, seed, model, layout_seed),
        seed,
        clock=clock,
        perception_noise=model.perception,
        motion_noise=model.motion,
        kinematics=kinematics,
        mismatch=model.mismatch,
    )


class RealityEngine:
    """Continuous, noisy process modules over the ground-truth :class:`World`.

    ``rng`` (or its seed) draws the noise; ``mismatch`` (default: none, i.e. the ``noise``
    reality) adds the localization estimate, the arm control error and the flip memory, each
    from its own stream of the seed (``rng`` if it is an int, else the scenario's seed). The map
    error is the world's own (:func:`build_world`).
    """

    def __init__(
        self,
        world: World,
        rng: random.Random | int | None = None,
        *,
        clock: SimClock | None = None,
        perception_noise: PerceptionNoise | None = None,
        motion_noise: MotionNoise | None = None,
        kinematics: Kinematics | None = None,
        mismatch: Mismatch | None = None,
    ) -> None:
        self.clock = clock or SimClock()
        self.kinematics = kinematics or Kinematics()
        seed = rng if isinstance(rng, int) else world.scenario.seed
        model = RealityModel(
            "", perception_noise or PerceptionNoise(), motion_noise or MotionNoise(), mismatch or NO_MISMATCH
        )
        self._setup(world, rng if isinstance(rng, random.Random) else random.Random(seed), seed, model)

    def _setup(self, world: World, rng: random.Random, seed: int, model: RealityModel) -> None:
        self.world = world
        self.rng = rng
        self.perception_noise = model.perception
        self.motion_noise = model.motion
        self.mismatch = model.mismatch
        m = model.mismatch
        self.perception = Perception(
            rng, model.perception, flip_distance=m.flip_viewpoint_distance, flip_angle=m.flip_viewpoint_angle
        )
        self._localization = stream(seed, "localization")
        self._arm_rng = stream(seed, "arm")
        self._free_grid: np.ndarray | None = None
        self.estimate = self._localize()
        """Where the robot's localization believes the base is (what it reports); never the truth."""

    def restart(self, world: World, seed: int, model: RealityModel) -> None:
        """Start a new run on ``world`` with ``seed`` and ``model``; the clock goes back to 0.

        The caller owns the worlds (closes the old one).
        """
        self.clock.reset()
        self._setup(world, random.Random(seed), seed, model)

    def _localize(self) -> Pose:
        m = self.mismatch
        return planar_error(
            self.world.base_pose(), m.localization_xy_sigma, m.localization_yaw_sigma, self._localization
        )

    def _to_true(self, target: Pose) -> Pose:
        """A map-frame goal as the robot really acts on it: through its localization estimate."""
        return through_estimate(target, self.world.base_pose(), self.estimate)

    def _executed(self, arm: str, goal: dict[str, float]) -> dict[str, float]:
        """What the arm controller really reaches for the commanded ``goal`` (arm joints off by the control error)."""
        sigma = self.mismatch.joint_sigma
        if sigma <= 0.0:
            return goal
        out = dict(goal)
        for name in pr2.ARM_JOINTS[arm]:  # in joint order: the draws are reproducible
            if name in out:
                q = out[name] + self._arm_rng.gauss(0.0, sigma)
                limit = pr2.JOINT_LIMITS[name]
                out[name] = q if limit.continuous else min(max(q, limit.lower), limit.upper)
        return out

    # --- base --------------------------------------------------------------------------------

    def _path_length(self, start: Pose, goal: Pose) -> float | None:
        """Length of a grid path (inscribed-radius inflation) from start to goal, ``None`` if blocked."""
        s = self.world.scenario
        res = _NAV_RESOLUTION
        nx = int((s.map_x[1] - s.map_x[0]) / res) + 1
        ny = int((s.map_y[1] - s.map_y[0]) / res) + 1
        if self._free_grid is None:
            gx, gy = np.meshgrid(s.map_x[0] + np.arange(nx) * res, s.map_y[0] + np.arange(ny) * res, indexing="ij")
            self._free_grid = footprint_free(s, gx.ravel(), gy.ravel(), np.zeros(gx.size), margin=-0.1).reshape(nx, ny)
        free = self._free_grid.copy()

        def cell(p: Pose) -> tuple[int, int]:
            i = round((p.position[0] - s.map_x[0]) / res)
            j = round((p.position[1] - s.map_y[0]) / res)
            return min(max(i, 0), nx - 1), min(max(j, 0), ny - 1)

        a, b = cell(start), cell(goal)
        free[a] = free[b] = True
        dist = {a: 0}
        queue = deque([a])
        while queue:
            c = queue.popleft()
            if c == b:
                return dist[c] * res
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                n = (c[0] + di, c[1] + dj)
                if 0 <= n[0] < nx and 0 <= n[1] < ny and free[n] and n not in dist:
                    dist[n] = dist[c] + 1
                    queue.append(n)
        return None

    def navigate(self, pose: Pose) -> Pose:
        """Drive to ``pose`` (as the estimate sees it); arrives with a position error, reports the new estimate."""
        w = self.world
        start = w.base_pose()
        flat = self._to_true(Pose((*pose.position[:2], 0.0), pose.orientation))
        goal = Pose.from_xy_yaw(flat.position[0], flat.position[1], flat.yaw)
        length = self._path_length(start, goal)
        if length is None:
            raise NavigationPoseUnreachable(f"no path to ({goal.position[0]:.2f}, {goal.position[1]:.2f})")
        _navigation_checks(w, goal)  # raises NavigationPoseInCollision and leaves the robot at start
        turn = abs(math.remainder(goal.yaw - start.yaw, 2 * math.pi))
        self.clock.advance(length / SPEEDS["base_linear"] + turn / SPEEDS["base_angular"])
        n = self.motion_noise
        ex, ey = self.rng.gauss(0.0, n.base_xy_sigma), self.rng.gauss(0.0, n.base_xy_sigma)
        actual = Pose.from_xy_yaw(
            goal.position[0] + ex, goal.position[1] + ey, goal.yaw + self.rng.gauss(0.0, n.base_yaw_sigma)
        )
        w.set_base_pose(actual)
        stopped = bool(robot_collisions(w))
        if stopped:
            w.set_base_pose(goal)  # the controller stops short of the obstacle, at the goal
        self.estimate = self._localize()  # localization settles anew wherever the base ended
        if not stopped and math.hypot(ex, ey) > n.goal_tolerance:
            raise NavigationGoalNotReached(f"arrived {math.hypot(ex, ey):.3f} m off the goal")
        return self.estimate

    def move_torso(self, height: float) -> None:
        """Move the torso at its (slow) speed."""
        lo, hi = pr2.TORSO_LIMITS
        h = min(max(height, lo), hi)
        self.clock.advance(abs(h - self.world.joint_position("torso_lift_joint")) / SPEEDS["torso"])
        self.world.set_joint_positions({"torso_lift_joint": h})

    def look_at(self, target: Pose) -> None:
        """Turn the head to ``target`` (as the estimate sees it); raises NeckGoalUnreachable."""
        pan, tilt = head_goal(self.world, self._to_true(target))
        w = self.world
        delta = max(abs(pan - w.joint_position("head_pan_joint")), abs(tilt - w.joint_position("head_tilt_joint")))
        self.clock.advance(delta / SPEEDS["head"])
        w.set_joint_positions({"head_pan_joint": pan, "head_tilt_joint": tilt})

    def detect(self, object_type: str) -> list[Detection]:
        """Noisy detections of what the camera really sees, in map through the localization estimate."""
        self.clock.advance(SPEEDS["detect"])
        found = self.perception.detect(self.world, object_type, self.estimate)
        if not found:
            raise PerceptionObjectNotFound(f"no {object_type or 'object'} in view")
        return found

    # --- arms --------------------------------------------------------------------------------

    def _move_joints(self, arm: str, goal: dict[str, float], what: str) -> None:
        w = self.world
        start = {n: w.joint_position(n) for n in goal}
        delta = max(abs(goal[n] - start[n]) for n in goal)
        steps = max(1, math.ceil(delta / _JOINT_STEP))
        torso_moved = torso_moves(start, goal)
        touching = arm_motion_collisions(w, arm, torso_moved=torso_moved)
        last = start
        for k in range(1, steps + 1):
            f = k / steps
            q = {n: start[n] + f * (goal[n] - start[n]) for n in goal}
            w.set_joint_positions(q)
            hits = arm_motion_collisions(w, arm, torso_moved=torso_moved, before=touching)
            if hits:
                w.set_joint_positions(last)
                self.clock.advance(joint_motion_duration(start, last))
                raise ManipulationPoseInCollision(f"{arm} arm {what} collides: {hits[0].a}/{hits[0].b}")
            last = q
        self.clock.advance(joint_motion_duration(start, goal))

    def _near(self, arm: str, config: tuple[float, ...], tol: float = 0.15) -> bool:
        joints = pr2.ARM_JOINTS[arm]
        return all(
            abs(math.remainder(self.world.joint_position(n) - v, 2 * math.pi)) < tol
            for n, v in zip(joints, config, strict=True)
        )

    def _free_space_move(self, arm: str, goal: dict[str, float], what: str) -> None:
        """A move out of or into the tucked pose: the arm's motion planner finds a way, only the goal is checked."""
        w = self.world
        start = {n: w.joint_position(n) for n in goal}
        w.set_joint_positions(goal)
        hits = arm_motion_collisions(w, arm, torso_moved=torso_moves(start, goal))
        if hits:
            w.set_joint_positions(start)
            raise ManipulationPoseInCollision(f"{arm} arm {what} collides: {hits[0].a}/{hits[0].b}")
        self.clock.advance(joint_motion_duration(start, goal))

    def park_arm(self, arm: str) -> None:
        """Move the arm to its tucked configuration (a planned free-space move, goal checked)."""
        tucked = dict(zip(pr2.ARM_JOINTS[arm], pr2.PARK_CONFIGURATIONS[arm], strict=True))
        self._free_space_move(arm, self._executed(arm, tucked), "parking")

    def move_arm(self, arm: str, waypoints: Sequence[Pose]) -> None:
        """Move through the waypoints (as the estimate sees them) along interpolated, collision-checked joint paths.

        The controller ends off the commanded joints by the control error; a waypoint missed
        by more than 1 cm or 0.09 rad fails as ManipulationGoalNotReached.
        """
        w = self.world
        for i, waypoint in enumerate(waypoints):
            target = self._to_true(waypoint)
            sol = solve_arm(w, self.kinematics, arm, target)
            if sol is None:
                raise ManipulationPoseUnreachable(f"no IK solution for the {arm} arm at waypoint {i}")
            goal = sol.joint_positions()
            # Continuous joints take the short way round.
            for n in goal:
                if pr2.JOINT_LIMITS[n].continuous:
                    cur = w.joint_position(n)
                    goal[n] = cur + math.remainder(goal[n] - cur, 2 * math.pi)
            goal = self._executed(arm, goal)
            if i == 0 and self._near(arm, pr2.PARK_CONFIGURATIONS[arm]):
                self._free_space_move(arm, goal, "out of the tucked pose")
            else:
                self._move_joints(arm, goal, f"to waypoint {i}")
            reached = w.tool_pose(arm)
            if reached.distance_to(target) > 0.01 or reached.angle_to(target) > 0.09:
                raise ManipulationGoalNotReached(
                    f"{arm} arm ended {reached.distance_to(target):.3f} m off waypoint {i}"
                )

    def set_gripper(self, arm: str, opening: float) -> None:
        """Open the gripper; a released object is left to physics (it topples if unstable)."""
        self.clock.advance(SPEEDS["gripper"])
        release_object(self.world, arm, opening, _SETTLE_STEPS)

    def grip(self, arm: str, effort: float) -> None:
        """Close on the true object between the fingers; raises GripperClosedCompletely if there is none.

        The object is held where the fingers really closed on it: at its true pose relative
        to the true gripper, never at the planned grasp.
        """
        del effort
        self.clock.advance(SPEEDS["gripper"])
        grip_object(self.world, arm)

    def ground_truth(self) -> BeliefState:
        """The true world state (a :class:`foresight.belief.BeliefState`)."""
        return self.world.ground_truth()

    def noise_streams(self) -> dict[str, random.Random]:
        """The engine's random streams by name: motion noise (shared with its perception),
        localization, arm control — what a saved world keeps so that a restored run goes on alike."""
        return {"motion": self.rng, "localization": self._localization, "arm": self._arm_rng}

    def furniture_moved(self) -> None:
        """Forget what is derived from where the furniture stands (the navigation grid)."""
        self._free_grid = None
