"""The stand-in's state survives a save and a restore: the restored world is the same and draws the same noise."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from foresight.belief import BeliefState
from foresight.context import BeliefHolder, PlanContext, PlanDependencies, ProjectionSettings
from foresight.plans import default_library
from foresight.plans.transporting import transport
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.reality import RealityEngine, build_reality
from foresight_world.world import World
from foresight_world.world_state import RunIdentity, StateFileError, capture, load, restore, save

IDENTITY = RunIdentity("breakfast", -1, 3, "mismatch", "run-a")


class _Holding(Exception):
    """Stops the plan once the robot drove off with an object in its hand."""


class _StopWhenCarrying:
    def __init__(self, reality: RealityEngine) -> None:
        self._reality = reality

    def __getattr__(self, name: str) -> object:
        method = getattr(self._reality, name)

        def call(*args: object) -> object:
            out = method(*args)
            if name == "navigate" and self._reality.world.held:
                raise _Holding
            return out

        return call


def _carrying_milk() -> RealityEngine:
    reality = build_reality("breakfast", IDENTITY.seed)
    belief_world = World("breakfast", objects=False)
    w = reality.world
    ctx = PlanContext(
        PlanDependencies(_StopWhenCarrying(reality), GeometricKnowledge(belief_world), default_library()),  # type: ignore[arg-type]
        belief=BeliefHolder(BeliefState(robot_pose=w.base_pose(), joint_positions=w.joint_positions())),
        seed=0,
        projection=ProjectionSettings(None, runs=0),
    )
    try:
        with pytest.raises(_Holding):
            transport(ctx, "milk", target_location="table")
    finally:
        belief_world.close()
    return reality


def _same(a: BeliefState, b: BeliefState) -> None:
    assert a.held == b.held
    assert a.robot_pose.distance_to(b.robot_pose) < 1e-6
    assert set(a.objects) == set(b.objects)
    for name, obj in a.objects.items():
        assert obj.pose.distance_to(b.objects[name].pose) < 1e-5, name
    for joint, q in a.joint_positions.items():
        assert b.joint_positions[joint] == pytest.approx(q, abs=1e-6), joint


def test_a_restored_world_is_the_world_that_was_saved_and_goes_on_alike(tmp_path: Path) -> None:
    original = _carrying_milk()
    fresh = build_reality("breakfast", IDENTITY.seed)
    try:
        assert original.world.held, "the plan should have stopped with the milk in a hand"
        path = tmp_path / "state.json"
        save(path, capture(original, IDENTITY, {"efforts": {"left": 15.0}}))
        state = load(path)
        assert state.identity == IDENTITY and state.extra == {"efforts": {"left": 15.0}}
        assert (
            fresh.world.ground_truth()
            .objects["milk-1"]
            .pose.distance_to(original.world.ground_truth().objects["milk-1"].pose)
            > 0.1
        ), "the fresh world has the milk back on the counter"
        restore(fresh, state)
        _same(original.world.ground_truth(), fresh.world.ground_truth())
        assert fresh.clock.now() == original.clock.now() and fresh.estimate == original.estimate
        # The held milk rides along and the noise streams continue where they were.
        goal = original.world.scenario.robot_pose  # back to where the run began: free
        reached, restored = original.navigate(goal), fresh.navigate(goal)
        assert reached.distance_to(restored) < 1e-6 and reached.angle_to(restored) < 1e-6
        _same(original.world.ground_truth(), fresh.world.ground_truth())
    finally:
        original.world.close()
        fresh.world.close()


def test_a_broken_state_file_is_refused_not_half_read(tmp_path: Path) -> None:
    path = tmp_path / "state.json"
    path.write_text("{not json")
    with pytest.raises(StateFileError):
        load(path)
    path.write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(StateFileError, match="format"):
        load(path)
    path.write_text(json.dumps({"format": "foresight-reality-state/1", "identity": {}}))
    with pytest.raises(StateFileError, match="incomplete"):
        load(path)
