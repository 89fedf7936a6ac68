"""``ros2 run foresight_ros executive``: serves /executive/transport and /executive/set_table."""

from __future__ import annotations

import sys

from foresight.candidates import BEST_RUN, PROJECTION_RULES
from foresight.context import DEFAULT_COST, BeliefHolder
from foresight.library import PlanLibrary, UnknownName
from foresight.plans import default_library
from foresight.plans.set_table import set_table_plan
from foresight.projection_contract import FALLBACKS, ONLINE
from foresight.rules import CANDIDATE_ORDERS
from foresight_world.knowledge import GeometricKnowledge
from foresight_world.world import World
from rclpy.node import Node

from ..executive import Executive
from ..executive_config import ExecutiveConfig
from ..goals import MAX_BELIEF_SAMPLES, MAX_REPROJECTIONS
from ..parameters import Check, RuntimeParameters, declare
from ..runtime import run_node
from ..scenes import BeliefScene

__all__ = ["ExecutiveNode", "main"]


def _known_cost(library: PlanLibrary) -> Check:
    """The check of a cost function's name: one of ``library``'s."""

    def check(value: object) -> str | None:
        try:
            library.cost(str(value))
        except UnknownName as e:
            return str(e)
        return None

    return check


class ExecutiveNode(Node):
    """Runs plans with online projection; knows only the semantic map and its belief."""

    def __init__(self) -> None:
        super().__init__("executive")
        scenario = declare(self, "scenario", "breakfast", "Scenario name or YAML path (its semantic map is used)")
        # Settable at run time (ros2 param set): the next object's transport uses the new value.
        settable = RuntimeParameters(self)
        runs = settable.declare(
            "projection_runs",
            4,
            "Projection runs per projected segment; 0 = off",
            lambda v: self._executive.reconfigure(projection_runs=v),
            int_range=(0, 64),
        )
        workers = declare(self, "projection_workers", ["w0"], "Names of the projection_world workers")
        library = default_library()
        cost = settable.declare(
            "cost_function",
            DEFAULT_COST,
            f"Cost function that rates projection runs, one of: {', '.join(sorted(library.costs))}",
            lambda v: self._executive.reconfigure(cost_function=v),
            check=_known_cost(library),  # an unknown name is refused, with the known ones
        )
        seed = declare(self, "seed", 0, "Seed of the reasoning rules' sampling", int_range=(0, 2**31 - 1))
        timeout = settable.declare(
            "request_timeout",
            10.0,
            "Seconds a backend may take to answer",
            lambda v: self._executive.reconfigure(request_timeout=v),
            float_range=(0.1, 600.0),
        )
        recording = declare(self, "recording", "", "This session's recording, a bag directory (reported in results)")
        candidate_order = declare(
            self,
            "candidate_order",
            "sampled",
            "Order of the rules' arm and grasp candidates: sampled (seeded random, the paper's baseline) or fixed",
        )
        if candidate_order not in CANDIDATE_ORDERS:
            known = ", ".join(CANDIDATE_ORDERS)
            raise ValueError(f"unknown candidate_order {candidate_order!r}; available: {known}")
        rule = declare(
            self,
            "projection_rule",
            BEST_RUN,
            "How a projection chooses: best-run (the paper: the cheapest successful run) or robust "
            "(the candidate most likely to succeed over its belief samples, ties by expected cost)",
        )
        if rule not in PROJECTION_RULES:
            raise ValueError(f"unknown projection_rule {rule!r}; available: {', '.join(PROJECTION_RULES)}")
        samples = declare(
            self,
            "belief_samples",
            1,
            "Belief samples per candidate (M, the nominal belief included); 1 = the paper's projection",
            int_range=(1, MAX_BELIEF_SAMPLES),
        )
        reprojections = declare(
            self,
            "reprojections",
            0,
            "Re-projections per projected segment after a chosen parameterization failed in reality; 0 = off",
            int_range=(0, MAX_REPROJECTIONS),
        )
        fallback = declare(
            self,
            "projection_fallback",
            ONLINE,
            "When no projection run succeeded: online (the paper: the real run reasons online), widen "
            "(project again with the reach margin off, and bind a run that succeeds then) or evidence "
            "(widen; if no run succeeds then either, fetch with one relocation only, then give up)",
        )
        if fallback not in FALLBACKS:
            raise ValueError(f"unknown projection_fallback {fallback!r}; available: {', '.join(FALLBACKS)}")
        xy_sigma = declare(
            self,
            "localization_xy_sigma",
            ExecutiveConfig.localization_xy_sigma,
            "σ of the base localization estimate in x and y, m (the base pose covariance in the belief)",
            float_range=(0.0, 1.0),
        )
        yaw_sigma = declare(
            self,
            "localization_yaw_sigma",
            ExecutiveConfig.localization_yaw_sigma,
            "σ of the base localization estimate's yaw, rad",
            float_range=(0.0, 1.0),
        )
        # The executive knows the kitchen's semantic map, never the true object or furniture poses.
        self._world = World(scenario, objects=False)
        # SetTable transports the scenario's objects in its order, each to its own target location.
        spec = self._world.scenario
        table = set_table_plan(spec)
        config = ExecutiveConfig(
            set_table=table if table.order else ExecutiveConfig().set_table,
            cost_function=cost,
            projection_runs=runs,
            workers=tuple(workers),
            seed=seed,
            request_timeout=timeout,
            recording=recording,
            scenario=scenario,
            candidate_order=candidate_order,
            projection_rule=rule,
            belief_samples=samples,
            reprojections=reprojections,
            projection_fallback=fallback,
            localization_xy_sigma=xy_sigma,
            localization_yaw_sigma=yaw_sigma,
            surfaces=spec.locations,
        )
        # The knowledge world follows the belief (what was perceived and placed) before it
        # checks a placement, in both modes, as a projection worker's world does.
        belief = BeliefHolder()
        knowledge = GeometricKnowledge(self._world, belief=belief)
        self._executive = Executive(self, config, knowledge, belief, library)
        shown = declare(self, "belief_scene", True, "Publish the believed robot and objects (with uncertainty)")
        robot = self._executive.robot
        self._belief_scene = BeliefScene(self, spec, belief, lambda: robot.joints, enabled=shown)
        self.get_logger().info(
            f"executive ready: scenario {scenario}, {runs} projection runs on workers {', '.join(workers)}"
        )

    def destroy_node(self) -> None:
        """Release the action servers and the world."""
        self._executive.destroy()
        self._world.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point."""
    return run_node(ExecutiveNode, args, threads=8)


if __name__ == "__main__":
    sys.exit(main())
