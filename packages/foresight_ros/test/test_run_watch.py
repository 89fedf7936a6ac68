"""RunWatch: a backend's new run ends a goal only where the goal relied on the old one."""

from __future__ import annotations

import pytest
from foresight_ros.process_module_client import MOTION, PERCEPTION, BackendReset, RunWatch


def test_a_late_announcement_of_a_backend_the_goal_has_not_used_changes_nothing() -> None:
    cleared: list[bool] = []
    runs = RunWatch(on_world_change=lambda: cleared.append(True))
    runs.begin_goal()
    runs.check(MOTION, "m1", "/pr2/navigate")
    runs.check(PERCEPTION, "p1", "/perception/detect")
    # Perception restarted after the last goal's detection; its announcement comes in the next goal.
    runs.begin_goal()
    runs.check(MOTION, "m1", "/pr2/navigate")
    runs.announced(PERCEPTION, "p2")
    runs.check(MOTION, "m1", "/pr2/move_arm")
    runs.check(PERCEPTION, "p2", "/perception/detect")
    assert cleared == []  # the world is the same


def test_a_reset_of_a_backend_the_goal_relied_on_ends_it() -> None:
    runs = RunWatch()
    runs.begin_goal()
    runs.check(MOTION, "m1", "/pr2/navigate")
    runs.check(PERCEPTION, "p1", "/perception/detect")
    runs.announced(PERCEPTION, "p2")
    with pytest.raises(BackendReset, match="perception was reset or restarted during the goal"):
        runs.check(MOTION, "m1", "/pr2/move_arm")
    runs.begin_goal()  # the next goal works in the new runs
    runs.check(PERCEPTION, "p2", "/perception/detect")
    runs.check(MOTION, "m1", "/pr2/navigate")
    with pytest.raises(BackendReset, match="answered from run m2, not the goal's m1: the world was reset"):
        runs.check(MOTION, "m2", "/pr2/move_arm")


def test_a_new_world_at_a_goals_first_motion_clears_the_belief_and_goes_on() -> None:
    cleared: list[bool] = []
    runs = RunWatch(on_world_change=lambda: cleared.append(True))
    runs.begin_goal()
    runs.check(MOTION, "m1", "/pr2/navigate")
    runs.begin_goal()
    runs.check(MOTION, "m2", "/pr2/navigate")  # reset between goals, its announcement not heard yet
    assert cleared == [True]
