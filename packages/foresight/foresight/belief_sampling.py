"""Worlds as they may be: drawing a belief sample from a belief's uncertainty.

A robust projection (issue 14) projects a candidate parameterization not only on the nominal
belief but on beliefs drawn from its uncertainty: every perceived object's pose from its
covariance, one axis hypothesis per box (by the hypotheses' probabilities) and the base pose
from the localization covariance. Objects in a gripper move with the hand and are not drawn.
Pure and deterministic: the same belief and seed give the same sample.
"""

from __future__ import annotations

import math
import random
from dataclasses import replace

from .belief import BeliefState, Covariance, FlipHypotheses, ObjectBelief
from .geometry import Pose, quaternion_from_yaw, quaternion_multiply

__all__ = [
    "cholesky",
    "diagonal_covariance",
    "sample_belief",
    "sample_flip",
    "sample_offset",
    "sample_pose",
]

_DIM = 6


def diagonal_covariance(
    *, x: float = 0.0, y: float = 0.0, z: float = 0.0, roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0
) -> Covariance:
    """A row-major 6×6 covariance with these standard deviations on the diagonal."""
    sigmas = (x, y, z, roll, pitch, yaw)
    return tuple(sigmas[i] ** 2 if i == j else 0.0 for i in range(_DIM) for j in range(_DIM))


def cholesky(covariance: Covariance) -> list[list[float]]:
    """Lower-triangular L with L·Lᵀ = covariance (rows and columns of zero variance stay zero).

    Raises ValueError for a covariance that is not 36 finite values or not positive semidefinite.
    """
    if len(covariance) != _DIM * _DIM or not all(math.isfinite(v) for v in covariance):
        raise ValueError("a covariance is 36 finite values (row-major 6x6)")
    a = [[covariance[i * _DIM + j] for j in range(_DIM)] for i in range(_DIM)]
    low = [[0.0] * _DIM for _ in range(_DIM)]
    for i in range(_DIM):
        for j in range(i + 1):
            s = a[i][j] - sum(low[i][k] * low[j][k] for k in range(j))
            if i == j:
                if s < -1e-12:
                    raise ValueError("a covariance must be positive semidefinite")
                low[i][i] = math.sqrt(max(s, 0.0))
            else:
                low[i][j] = s / low[j][j] if low[j][j] > 0.0 else 0.0
    return low


def sample_offset(covariance: Covariance, rng: random.Random) -> tuple[float, ...]:
    """One draw of (dx, dy, dz, droll, dpitch, dyaw) from N(0, covariance); zeros without a covariance."""
    if not covariance:
        return (0.0,) * _DIM
    low = cholesky(covariance)
    noise = [rng.gauss(0.0, 1.0) for _ in range(_DIM)]
    return tuple(sum(low[i][k] * noise[k] for k in range(i + 1)) for i in range(_DIM))


def sample_pose(pose: Pose, covariance: Covariance, rng: random.Random) -> Pose:
    """``pose`` moved by one draw from ``covariance`` (translation in map, yaw about map z).

    Roll and pitch are left as they are: objects stand on surfaces and the base on the floor.
    """
    dx, dy, dz, _, _, dyaw = sample_offset(covariance, rng)
    if not any((dx, dy, dz, dyaw)):
        return pose
    x, y, z = pose.position
    orientation = quaternion_multiply(quaternion_from_yaw(dyaw), pose.orientation)
    return Pose((x + dx, y + dy, z + dz), orientation, pose.frame)


def sample_flip(flips: FlipHypotheses, rng: random.Random) -> float:
    """A yaw offset drawn from the axis hypotheses (0.0 for the pose's own, which has the rest)."""
    if not flips:
        return 0.0
    u = rng.random()
    for yaw, probability in flips:
        if u < probability:
            return yaw
        u -= probability
    return 0.0


def _sample_object(obj: ObjectBelief, rng: random.Random) -> ObjectBelief:
    # Always both draws, so one object's hypotheses never shift another object's stream.
    pose = sample_pose(obj.pose, obj.covariance, rng)
    flip = sample_flip(obj.flips, rng)
    if flip:
        pose = Pose(pose.position, quaternion_multiply(quaternion_from_yaw(flip), pose.orientation), pose.frame)
    return replace(obj, pose=pose)


def sample_belief(belief: BeliefState, seed: int) -> BeliefState:
    """The belief with every free object and the base drawn from their uncertainty, by ``seed``.

    Objects are drawn in name order (the sample does not depend on the order they were
    perceived in); held objects and everything without uncertainty stay as believed.
    """
    rng = random.Random(seed)
    robot_pose = sample_pose(belief.robot_pose, belief.robot_covariance, rng)
    held = set(belief.held.values())
    drawn = {
        name: belief.objects[name] if name in held else _sample_object(belief.objects[name], rng)
        for name in sorted(belief.objects)
    }
    return replace(belief, robot_pose=robot_pose, objects={name: drawn[name] for name in belief.objects})
