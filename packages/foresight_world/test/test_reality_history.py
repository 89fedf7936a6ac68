"""A copy of the stand-in made from its history goes on bit for bit like the stand-in itself."""

from __future__ import annotations

import contextlib
import json
import random
from typing import Any

import pytest
from foresight.belief import BeliefState
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.failures import PerceptionObjectNotFound, PlanFailure
from foresight.plans import default_library
from foresight.plans.transporting import transport
from foresight.process_modules import Detection
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.perception import Perception, PerceptionNoise
from foresight_world.reality import RealityEngine, build_reality
from foresight_world.reality_history import (
    MOTIONS,
    RealityHistory,
    ReplicaDiverged,
    copy_from_data,
    copy_into,
    copy_to_data,
)
from foresight_world.world import World
from foresight_world.world_state import (
    RunIdentity,
    StateFileError,
    capture,
    random_state,
    restore,
    set_random_state,
)

IDENTITY = RunIdentity("breakfast", -1, 3, "mismatch", "run-a")
Call = tuple[str, tuple[Any, ...], str]


class _Logged:
    """The engine's motions through a history, every call and its answer kept for a replay.

    Detections are the perception stub's: its own noise stream and flip memory, the robot time
    passing on the engine's clock.
    """

    def __init__(self, reality: RealityEngine, history: RealityHistory | None, perception: Perception) -> None:
        self.reality, self.history, self.perception = reality, history, perception
        self.calls: list[Call] = []

    def _detect(self, object_type: str) -> list[Detection]:
        if self.history is not None:
            self.history.advance(self.reality, 1.0)
        else:
            self.reality.clock.advance(1.0)
        found = self.perception.detect(self.reality.world, object_type, self.reality.estimate)
        if not found:
            raise PerceptionObjectNotFound(f"no {object_type} in view")
        return found

    def __getattr__(self, name: str) -> Any:
        def call(*args: Any) -> Any:
            try:
                if name == "detect":
                    out: Any = self._detect(*args)
                elif self.history is not None and name in MOTIONS:
                    out = self.history.call(self.reality, name, *args)
                else:
                    out = getattr(self.reality, name)(*args)
            except PlanFailure as failure:
                self.calls.append((name, args, f"{failure.name}: {failure.message}"))
                raise
            self.calls.append((name, args, repr(out)))
            return out

        return call


def _run(motions: _Logged, objects: tuple[str, ...]) -> None:
    reality = motions.reality
    for name in objects:
        belief_world = World("breakfast", objects=False)
        ctx = PlanContext(
            PlanDependencies(motions, GeometricKnowledge(belief_world), default_library()),  # type: ignore[arg-type]
            belief=BeliefHolder(
                BeliefState(robot_pose=reality.estimate, joint_positions=reality.world.joint_positions())
            ),
            seed=0,
            projection=ProjectionSettings(None, runs=0),
        )
        try:
            transport(ctx, name, target_location="table")
        except PlanFailure:
            pass  # a high-level failure is an outcome like any other
        finally:
            belief_world.close()


def _perception(seed: int = 4) -> Perception:
    return Perception(random.Random(seed), PerceptionNoise(), flip_distance=0.3, flip_angle=0.5)


def _perception_copy(original: Perception) -> Perception:
    copy = _perception(seed=99)
    set_random_state(copy.rng, random_state(original.rng))
    copy.remember_flips(original.remembered_flips())
    return copy


def _replay(reality: RealityEngine, perception: Perception, calls: list[Call]) -> list[Call]:
    replayed = _Logged(reality, None, perception)
    for name, args, _ in calls:
        with contextlib.suppress(PlanFailure):
            getattr(replayed, name)(*args)
    return replayed.calls


def _state(reality: RealityEngine) -> str:
    return json.dumps(capture(reality, IDENTITY).to_data(), sort_keys=True)


@pytest.fixture
def engines() -> Any:
    made: list[RealityEngine] = []

    def make(seed: int = IDENTITY.seed) -> RealityEngine:
        made.append(build_reality("breakfast", seed, "mismatch"))
        return made[-1]

    yield make
    for reality in made:
        reality.world.close()


def test_a_copy_from_the_history_answers_every_later_motion_as_reality_does(engines: Any) -> None:
    reality = engines()
    logged = _Logged(reality, RealityHistory(), _perception())
    _run(logged, ("milk",))
    data = json.loads(json.dumps(copy_to_data(capture(reality, IDENTITY), logged.history)))
    state, history = copy_from_data(data)
    copy = engines(seed=0)  # another run's world: the copy rebuilds its own
    copy_into(copy, state, history)
    perception = _perception_copy(logged.perception)
    assert _state(copy) == _state(reality)
    logged.calls.clear()
    _run(logged, ("cup", "cereal", "bowl"))
    failed = [c for c in logged.calls if ":" in c[2] and not c[2].startswith("[")]
    assert len(logged.calls) > 100 and failed, "the sequence should hold motions that fail"
    assert {c[0] for c in logged.calls} >= {"navigate", "move_arm", "park_arm", "grip", "set_gripper", "detect"}
    assert _replay(copy, perception, logged.calls) == logged.calls
    assert _state(copy) == _state(reality)


def test_a_world_restored_from_poses_alone_settles_otherwise(engines: Any) -> None:
    """Why the history: the state file's restore is close, not exact (so the test above can fail)."""
    reality = engines()
    logged = _Logged(reality, RealityHistory(), _perception())
    _run(logged, ("milk",))
    copy = engines()
    restore(copy, capture(reality, IDENTITY))
    perception = _perception_copy(logged.perception)
    logged.calls.clear()
    _run(logged, ("cup", "cereal", "bowl"))
    assert _replay(copy, perception, logged.calls) != logged.calls or _state(copy) != _state(reality)


def test_a_mirror_replays_only_what_came_since_and_a_diverged_copy_is_refused(engines: Any) -> None:
    reality = engines()
    logged = _Logged(reality, RealityHistory(), _perception())
    _run(logged, ("milk",))
    copy = engines()
    state, history = copy_from_data(copy_to_data(capture(reality, IDENTITY), logged.history))
    copy_into(copy, state, history)
    mirrored = (IDENTITY, RealityHistory(history.base, list(history.entries)))
    _run(logged, ("cup",))
    later, longer = copy_from_data(copy_to_data(capture(reality, IDENTITY), logged.history))
    copy_into(copy, later, longer, mirrored)
    assert _state(copy) == _state(reality)
    # A history whose recorded outcomes the copy does not reproduce is refused, never half-applied.
    forged = RealityHistory(longer.base, [list(e) for e in longer.entries])
    index = next(i for i, e in enumerate(forged.entries) if e[0] == "navigate")
    forged.entries[index][2] = "NavigationPoseUnreachable" if forged.entries[index][2] == "ok" else "ok"
    with pytest.raises(ReplicaDiverged, match=f"entry {index} "):
        copy_into(copy, later, forged)
    with pytest.raises(StateFileError, match="format"):
        copy_from_data({"format": "foresight-reality-state/1"})


def test_a_stand_in_restored_from_its_state_file_is_copied_from_that_state_on(engines: Any) -> None:
    """A restarted backend's run begins at the restored state: the history's base."""
    before = engines()
    _run(_Logged(before, RealityHistory(), _perception()), ("milk",))
    saved = capture(before, IDENTITY)
    reality = engines()
    restore(reality, saved)  # what pr2_motion does at start with a state file
    logged = _Logged(reality, RealityHistory(base=saved), _perception())
    _run(logged, ("cup",))
    state, history = copy_from_data(json.loads(json.dumps(copy_to_data(capture(reality, IDENTITY), logged.history))))
    assert history.base == saved
    copy = engines(seed=0)
    copy_into(copy, state, history)
    perception = _perception_copy(logged.perception)
    logged.calls.clear()
    _run(logged, ("cereal",))
    assert _replay(copy, perception, logged.calls) == logged.calls
    assert _state(copy) == _state(reality)
