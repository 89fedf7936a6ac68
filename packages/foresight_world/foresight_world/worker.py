"""``ProjectionWorker``: one projection world that runs projection jobs (what a ``projection_world`` node does).

It owns a world without objects, its teleporting :class:`ProjectionEngine` and its own
:class:`GeometricKnowledge`. Each job resets the world to the job's belief (joints the belief
leaves out go back to where they started, not where the last run left them) and runs the
job's segment. A job that asks for a belief sample (robust projection) gets its world drawn
from the belief's uncertainty (:meth:`~foresight.projection_contract.ProjectionJob.run_belief`): the same
world, only the sampled object and base poses moved. A belief that names furniture poses (the
perfect-model bound) moves those pieces for its run, and the next belief without them finds the
map's poses again (:meth:`~foresight_world.world.World.show_furniture`). It is a
:class:`foresight.projection_contract.ProjectionBackend` with one worker, so it also serves
projection in-process.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from foresight.belief import BeliefState
from foresight.library import PlanLibrary
from foresight.plans import default_library
from foresight.process_modules import ProcessModules
from foresight.projection_contract import ProjectionJob, ProjectionRunResult
from foresight.projection_run import run_projection_job

from .key_frames import KeyFrameRecorder
from .knowledge import GeometricKnowledge
from .projection import REACH_MARGIN, ProjectionEngine
from .scenario import Scenario
from .scene import SceneFrame
from .world import World

__all__ = ["MAX_BODIES", "ProjectionWorker"]

MAX_BODIES = 64
"""Object bodies (shown or hidden) a worker's world keeps before it is built anew."""


class ProjectionWorker:
    """A projection world for one run at a time."""

    def __init__(
        self,
        scenario: Scenario | str | Path,
        reach_margin: float = REACH_MARGIN,
        library: PlanLibrary | None = None,
        name: str = "in-process",
        *,
        key_frames: bool = False,
    ) -> None:
        self._scenario = scenario
        self.name = name
        """The worker name its results carry."""
        self.library = library or default_library()
        """Resolves the jobs' segments."""
        self._reach_margin = reach_margin
        self.key_frames = key_frames
        self.frames: list[SceneFrame] = []
        """The last run's key frames when ``key_frames`` is on (:mod:`foresight_world.key_frames`)."""
        self.rebuilds = 0
        """How often the world was built anew (see :meth:`reset`)."""
        self._build()

    def _build(self) -> None:
        self.world = World(self._scenario, objects=False)
        self.engine = ProjectionEngine(self.world, reach_margin=self._reach_margin)
        self.knowledge = GeometricKnowledge(self.world)
        self._initial_joints = self.world.joint_positions()

    def _rebuild(self) -> None:
        self.world.close()
        self._build()
        self.rebuilds += 1

    @property
    def workers(self) -> int:
        """One run at a time."""
        return 1

    def reset(self, belief: BeliefState) -> None:
        """Make the world show ``belief``; joints it does not name go back to their start positions,
        furniture it does not name to its map poses.

        Objects of earlier beliefs stay in the world as hidden bodies (cheap to show again); once
        there are more than :data:`MAX_BODIES` the world is built anew, so no request's leftovers
        slow the next ones down.
        """
        if len(self.world.bodies) > MAX_BODIES:
            self._rebuild()
        joints = {**self._initial_joints, **belief.joint_positions}
        self.world.apply_belief(replace(belief, joint_positions=joints))

    def project(self, job: ProjectionJob) -> ProjectionRunResult:
        """Reset the world to ``job.belief`` and run the job (with its reach margin, if it names one);
        ``ValueError`` for a bad job.

        The result's ``worker_time`` covers the reset and the run.
        """
        started = time.perf_counter()
        belief = job.run_belief()
        self.reset(belief)
        self.engine.reach_margin = self._reach_margin if job.reach_margin is None else job.reach_margin
        process_modules: ProcessModules = self.engine
        recorder = KeyFrameRecorder(self.engine, self.world) if self.key_frames else None
        if recorder is not None:
            process_modules = recorder
        result = run_projection_job(job, self.library, process_modules, self.knowledge, belief=belief, worker=self.name)
        if recorder is not None:
            self.frames = recorder.finish()
        return replace(result, worker_time=time.perf_counter() - started)

    def close(self) -> None:
        """Release the world."""
        self.world.close()
