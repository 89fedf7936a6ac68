"""The reality stand-in's whole state as plain data: what a restarted motion backend restores.

A real robot's kitchen does not reset when its driver restarts, so the stand-in must not either:
:func:`capture` takes everything that makes up the true world of a run (which run it is, object
and furniture poses, what each gripper holds and where in the hand, the base, the joints, the
localization estimate, the clock and the noise streams' states) and :func:`restore` puts it back
into an engine built for the same run (:func:`foresight_world.reality.build_reality`). A run
continued after a restore therefore draws the same noise as one that never stopped.
:func:`save` writes atomically (a crash leaves the previous file), :func:`load` refuses a file it
cannot read with :class:`StateFileError`.
"""

from __future__ import annotations

import json
import os
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foresight.geometry import Pose

from .reality import RealityEngine
from .world import Held

__all__ = [
    "FORMAT",
    "RealityState",
    "RunIdentity",
    "StateFileError",
    "capture",
    "load",
    "random_state",
    "restore",
    "save",
    "set_random_state",
]

FORMAT = "foresight-reality-state/1"
"""The file's format tag: a file of another format is refused, never half-read."""


class StateFileError(ValueError):
    """A state file that is missing parts, of another format, or not JSON."""


@dataclass(frozen=True)
class RunIdentity:
    """Which run a world belongs to: how it was built, and an id that is new for every fresh start or reset."""

    scenario: str
    layout_seed: int
    seed: int
    reality: str
    run_id: str

    def to_data(self) -> dict[str, object]:
        """Plain data."""
        return {
            "scenario": self.scenario,
            "layout_seed": self.layout_seed,
            "seed": self.seed,
            "reality": self.reality,
            "run_id": self.run_id,
        }

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> RunIdentity:
        """Inverse of :meth:`to_data`."""
        return cls(
            str(data["scenario"]),
            int(data["layout_seed"]),
            int(data["seed"]),
            str(data["reality"]),
            str(data["run_id"]),
        )


def random_state(rng: random.Random) -> list[Any]:
    """``rng``'s whole state as JSON-able data (:func:`set_random_state` puts it back)."""
    version, internal, gauss = rng.getstate()
    return [version, list(internal), gauss]


def set_random_state(rng: random.Random, data: Sequence[Any]) -> None:
    """Make ``rng`` draw on from the state ``data`` (:func:`random_state`)."""
    version, internal, gauss = data
    rng.setstate((int(version), tuple(int(v) for v in internal), None if gauss is None else float(gauss)))


@dataclass(frozen=True)
class RealityState:
    """The true world of a run at one moment (see the module docstring)."""

    identity: RunIdentity
    clock: float
    base: Pose
    estimate: Pose
    joints: dict[str, float]
    objects: dict[str, tuple[str, Pose]]
    """name → (type, pose in map) of every object present."""
    held: dict[str, tuple[str, Pose]]
    """arm → (object name, its pose in the tool frame)."""
    furniture: dict[str, Pose]
    rngs: dict[str, list[Any]]
    """The noise streams' states (``motion``, ``localization``, ``arm``)."""
    extra: dict[str, Any] = field(default_factory=dict)
    """What the backend around the engine keeps too (e.g. the gripper efforts it reports)."""

    def to_data(self) -> dict[str, object]:
        """Plain data (JSON-able)."""
        return {
            "format": FORMAT,
            "identity": self.identity.to_data(),
            "clock": self.clock,
            "base": self.base.to_data(),
            "estimate": self.estimate.to_data(),
            "joints": dict(self.joints),
            "objects": {n: {"type": t, "pose": p.to_data()} for n, (t, p) in self.objects.items()},
            "held": {a: {"name": n, "in_tool": p.to_data()} for a, (n, p) in self.held.items()},
            "furniture": {n: p.to_data() for n, p in self.furniture.items()},
            "rngs": dict(self.rngs),
            "extra": dict(self.extra),
        }

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> RealityState:
        """Inverse of :meth:`to_data`; raises :class:`StateFileError` for anything else."""
        if data.get("format") != FORMAT:
            raise StateFileError(f"not a {FORMAT} state (format {data.get('format')!r})")
        try:
            return cls(
                identity=RunIdentity.from_data(data["identity"]),
                clock=float(data["clock"]),
                base=Pose.from_data(data["base"]),
                estimate=Pose.from_data(data["estimate"]),
                joints={str(k): float(v) for k, v in data["joints"].items()},
                objects={str(n): (str(o["type"]), Pose.from_data(o["pose"])) for n, o in data["objects"].items()},
                held={str(a): (str(h["name"]), Pose.from_data(h["in_tool"])) for a, h in data["held"].items()},
                furniture={str(n): Pose.from_data(p) for n, p in data["furniture"].items()},
                rngs={str(k): list(v) for k, v in data["rngs"].items()},
                extra=dict(data.get("extra", {})),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            raise StateFileError(f"incomplete state: {type(error).__name__}: {error}") from error


def capture(reality: RealityEngine, identity: RunIdentity, extra: Mapping[str, Any] | None = None) -> RealityState:
    """The engine's whole true state now."""
    w = reality.world
    return RealityState(
        identity=identity,
        clock=reality.clock.now(),
        base=w.base_pose(),
        estimate=reality.estimate,
        joints=w.joint_positions(),
        objects={n: (w.types[n], w.object_pose(n)) for n in w.object_names()},
        held={arm: (h.name, h.in_tool) for arm, h in w.held.items()},
        furniture=w.furniture_poses(),
        rngs={k: random_state(r) for k, r in reality.noise_streams().items()},
        extra=dict(extra or {}),
    )


def restore(reality: RealityEngine, state: RealityState) -> None:
    """Put ``state`` into ``reality``, an engine built for the same run (its scenario, layout and seed).

    Raises :class:`StateFileError` when the state names objects or furniture the world does not have.
    """
    w = reality.world
    unknown = sorted(set(state.objects) - set(w.bodies)) + sorted(set(state.furniture) - set(w.furniture))
    if unknown:
        raise StateFileError(f"the state names what this world does not have: {', '.join(unknown)}")
    for name, pose in state.furniture.items():
        w.set_furniture_pose(name, pose)
    for name in w.object_names():
        if name not in state.objects:
            w.remove_object(name)
    for name, (type_name, pose) in state.objects.items():
        w.add_object(name, type_name, pose)
    w.held = {}
    w.set_base_pose(state.base)
    w.set_joint_positions(state.joints, update_held=False)
    w.held = {arm: Held(name, in_tool) for arm, (name, in_tool) in state.held.items()}
    w.update_held()
    reality.clock.reset(state.clock)
    reality.estimate = state.estimate
    for key, rng in reality.noise_streams().items():
        if key in state.rngs:
            set_random_state(rng, state.rngs[key])
    reality.furniture_moved()


def save(path: Path, state: RealityState) -> None:
    """Write ``state`` to ``path`` atomically: a reader (or a crash) sees the old file or the new one."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(state.to_data()))
    os.replace(tmp, path)


def load(path: Path) -> RealityState:
    """The state in ``path``; raises :class:`StateFileError` when it is not a readable state file."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise StateFileError(f"{path}: {error}") from error
    if not isinstance(data, dict):
        raise StateFileError(f"{path}: not a state object")
    return RealityState.from_data(data)
