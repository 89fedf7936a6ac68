"""Forward and inverse kinematics of the PR2 arms (numpy; the chain of DESIGN §6).

IK is damped least squares on the 7 arm joints for a fixed torso height, run from a batch of
seeds at once (the current configuration plus a fixed bank of random ones) with joint limits
enforced every iteration; a solution is accepted only when FK is within tolerance. On failure
the torso height is resampled, as CRAM does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from foresight.geometry import Pose

from . import pr2

__all__ = [
    "ArmKinematics",
    "IKSolution",
    "Kinematics",
    "matrix_from_quaternion",
    "quaternion_from_matrix",
]

Array = npt.NDArray[np.float64]

POSITION_TOLERANCE = 0.01
ANGLE_TOLERANCE = math.radians(5.0)
_AXIS = {"x": 0, "y": 1, "z": 2}


def matrix_from_quaternion(q: Sequence[float]) -> Array:
    """3×3 rotation matrix of an ``(x, y, z, w)`` quaternion."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion_from_matrix(m: Array) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` quaternion of a rotation matrix."""
    t = float(m[0, 0] + m[1, 1] + m[2, 2])
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(max(0.0, 1.0 + m[i, i] - m[j, j] - m[k, k])) * 2
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = float(m[j, i] + m[i, j]) / s
    q[k] = float(m[k, i] + m[i, k]) / s
    q[3] = float(m[k, j] - m[j, k]) / s
    return (q[0], q[1], q[2], q[3])


_EYE3 = np.eye(3)


def _rotation_entries(axes: list[int]) -> npt.NDArray[np.intp]:
    """For the 7 joint rotations (7×3×3, flattened): which column of ``[cos q, sin q, -sin q, 0, 1]`` each entry is."""
    zero, one = 21, 22
    entries = np.full((7, 3, 3), zero, dtype=np.intp)
    for i, axis in enumerate(axes):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        entries[i, axis, axis] = one
        entries[i, a, a] = entries[i, b, b] = i  # cos
        entries[i, b, a] = 7 + i  # sin
        entries[i, a, b] = 14 + i  # -sin
    return entries.ravel()


@dataclass(frozen=True)
class IKSolution:
    """Torso height and the 7 arm joint positions (shoulder to wrist) reaching a tool pose."""

    arm: str
    torso: float
    joints: tuple[float, ...]
    position_error: float
    angle_error: float

    def joint_positions(self) -> dict[str, float]:
        """As a joint-state dict including ``torso_lift_joint``."""
        return {"torso_lift_joint": self.torso, **dict(zip(pr2.ARM_JOINTS[self.arm], self.joints, strict=True))}


class ArmKinematics:
    """Kinematic model of one arm in ``base_footprint``."""

    def __init__(self, arm: str, seeds: int = 7) -> None:
        self.arm = arm
        self.side = -1.0 if arm == "right" else 1.0
        limits = [pr2.JOINT_LIMITS[n] for n in pr2.ARM_JOINTS[arm]]
        self.continuous = np.array([lim.continuous for lim in limits])
        self.lower = np.array([-math.pi if lim.continuous else lim.lower for lim in limits])
        self.upper = np.array([math.pi if lim.continuous else lim.upper for lim in limits])
        rng = np.random.default_rng(20190101 + (arm == "right"))
        self.seed_bank: Array = rng.uniform(self.lower, self.upper, size=(seeds, 7))
        self.axes = [_AXIS[a] for a in pr2.ARM_AXES]
        # The joints about each axis, and that axis's two other rows/columns (of the joint's rotation).
        self._rotation_entries = _rotation_entries(self.axes)

    def shoulder(self, torso: float) -> Array:
        """Shoulder-pan joint origin in base_footprint."""
        x, y, z = pr2.TORSO_OFFSET
        return np.array([x, y + self.side * pr2.SHOULDER_OFFSET, pr2.BASE_LINK_Z + z + torso])

    def fk_batch(self, torso: float, q: Array) -> tuple[Array, Array, Array, Array]:
        """Tool rotations (N,3,3), positions (N,3), joint axes (N,7,3), joint origins (N,7,3).

        Every joint's rotation is gathered at once from its cosine and sine; the chain is then the
        same products, in the same order, as joint by joint (the results are bit for bit those).
        """
        n = q.shape[0]
        s = np.sin(q)
        values = np.concatenate([np.cos(q), s, -s, np.zeros((n, 1)), np.ones((n, 1))], axis=1)
        joint_rot = values.take(self._rotation_entries, axis=1).reshape(n, 7, 3, 3)
        rot = np.empty((n, 3, 3))
        rot[:] = _EYE3
        pos = np.empty((n, 3))
        pos[:] = self.shoulder(torso)
        axes = np.empty((n, 7, 3))
        origins = np.empty((n, 7, 3))
        for i in range(7):
            offset = pr2.ARM_LINK_OFFSETS[i]
            if offset:
                pos = pos + rot[:, :, 0] * offset
            origins[:, i] = pos
            axes[:, i] = rot[:, :, self.axes[i]]
            rot = rot @ joint_rot[:, i]
        pos = pos + rot[:, :, 0] * pr2.TOOL_OFFSET
        return rot, pos, axes, origins

    def fk(self, torso: float, joints: Sequence[float], base: Pose | None = None) -> Pose:
        """Tool-frame pose in base_footprint, or in map when ``base`` is given."""
        rot, pos, _, _ = self.fk_batch(torso, np.asarray([joints], dtype=float))
        local = Pose(tuple(float(v) for v in pos[0]), quaternion_from_matrix(rot[0]), "base_footprint")  # type: ignore[arg-type]
        return base.compose(local) if base is not None else local

    def ik(
        self, target: Pose, torso: float, seed: Sequence[float], iterations: int = 60, damping: float = 0.05
    ) -> IKSolution | None:
        """Solve for a tool pose given in base_footprint; ``None`` if no seed converges."""
        rt = matrix_from_quaternion(target.orientation)
        pt = np.asarray(target.position)
        wrist = pt - rt[:, 0] * pr2.TOOL_OFFSET
        if np.linalg.norm(wrist - self.shoulder(torso)) > sum(pr2.ARM_LINK_OFFSETS) + 0.005:
            return None  # out of the arm's reach whatever the joints
        start = np.clip(np.asarray(seed, dtype=float), self.lower, self.upper)
        q = np.vstack([start[None, :], self.seed_bank])
        eye = np.eye(6) * damping**2
        for it in range(iterations):
            rot, pos, axes, origins = self.fk_batch(torso, q)
            ep = pt - pos
            turns = _cross(rot.transpose(0, 2, 1), rt.T)  # column k of rot × column k of rt, k = 0..2
            eo = 0.5 * (turns[:, 0] + turns[:, 1] + turns[:, 2])
            perr = _row_norms(ep)
            oerr = _row_norms(eo)
            done = (perr < 1e-3) & (oerr < 5e-3)
            if done.any() or (it == 20 and perr.min() > 0.05):
                break
            jl = _cross(axes, pos[:, None, :] - origins)
            jac = np.concatenate([jl, axes], axis=2).transpose(0, 2, 1)
            err = np.concatenate([ep, eo], axis=1)
            jjt = jac @ jac.transpose(0, 2, 1) + eye
            dq = (jac.transpose(0, 2, 1) @ np.linalg.solve(jjt, err[:, :, None]))[:, :, 0]
            step = np.abs(dq).max(axis=1, keepdims=True)
            dq = dq * np.minimum(1.0, 0.5 / np.maximum(step, 1e-9))
            q = q + dq
            q = np.where(self.continuous, (q + math.pi) % (2 * math.pi) - math.pi, np.clip(q, self.lower, self.upper))
        rot, pos, _, _ = self.fk_batch(torso, q)
        perr = _row_norms(pt - pos)
        cos = np.clip((np.einsum("nij,ij->n", rot, rt) - 1.0) / 2.0, -1.0, 1.0)
        aerr = np.arccos(cos)
        ok = (perr < POSITION_TOLERANCE) & (aerr < ANGLE_TOLERANCE)
        if not ok.any():
            return None
        dist = np.where(ok, np.abs(q - start).sum(axis=1), np.inf)
        best = int(np.argmin(dist))
        return IKSolution(self.arm, torso, tuple(float(v) for v in q[best]), float(perr[best]), float(aerr[best]))


def _row_norms(v: Array) -> Array:
    """``np.linalg.norm(v, axis=1)`` of a real array, computed as it does, without its argument checks."""
    norms: Array = np.sqrt(np.add.reduce(v * v, axis=1))
    return norms


_NEXT = np.array([1, 2, 0])
_AFTER_NEXT = np.array([2, 0, 1])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` for broadcastable arrays of 3-vectors, without its axis bookkeeping (several times faster here).

    Component k is ``a[k+1] * b[k+2] - a[k+2] * b[k+1]``, the same products as ``np.cross``.
    """
    out: np.ndarray = a.take(_NEXT, axis=-1) * b.take(_AFTER_NEXT, axis=-1) - a.take(_AFTER_NEXT, axis=-1) * b.take(
        _NEXT, axis=-1
    )
    return out


class Kinematics:
    """Both arms, with torso resampling."""

    def __init__(self) -> None:
        self.arms = {arm: ArmKinematics(arm) for arm in ("left", "right")}
        lo, hi = pr2.TORSO_LIMITS
        self.torso_samples = (hi, (lo + hi) / 2.0, lo + 0.05)

    def fk(self, arm: str, base: Pose, torso: float, joints: Sequence[float]) -> Pose:
        """Tool-frame pose in map."""
        return self.arms[arm].fk(torso, joints, base)

    def ik(  # noqa: PLR0917 - mirrors fk's argument order
        self, arm: str, base: Pose, target: Pose, torso: float, seed: Sequence[float], resample_torso: bool = True
    ) -> IKSolution | None:
        """Solve for a tool pose in map, trying the current torso first, then resampled heights."""
        local = base.inverse().compose(target)
        solver = self.arms[arm]
        heights = [torso]
        if resample_torso:
            heights += [h for h in self.torso_samples if abs(h - torso) > 0.02]
        for h in heights:
            sol = solver.ik(local, h, seed)
            if sol is not None:
                return sol
        return None
