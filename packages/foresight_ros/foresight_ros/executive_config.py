"""The executive's parameters as one value (see config/foresight.yaml): a goal reads them when it starts."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from foresight.belief import NO_COVARIANCE, Covariance
from foresight.belief_sampling import diagonal_covariance
from foresight.context import DEFAULT_COST
from foresight.plans.set_table import SetTablePlan
from foresight.projection_contract import ONLINE
from foresight_world.mismatch import Mismatch
from foresight_world.scenario import Location

__all__ = ["ExecutiveConfig"]


@dataclass(frozen=True)
class ExecutiveConfig:
    """The executive node's parameters (declared in ``nodes/executive.py``, defaults in ``config/foresight.yaml``)."""

    projection_runs: int = 4
    workers: tuple[str, ...] = ("w0",)
    seed: int = 0
    request_timeout: float = 10.0
    set_table: SetTablePlan = field(default_factory=lambda: SetTablePlan(("milk", "cup", "cereal", "bowl", "spoon")))
    """What SetTable transports in which order, and where each type goes (the scenario's ``set_table_plan``)."""
    cost_function: str = DEFAULT_COST
    """The plan library's name of the cost function that rates projection runs."""
    recording: str = ""
    surfaces: Mapping[str, Location] | None = None
    """The semantic map's locations: a goal's ``target_pose`` must lie on one."""
    scenario: str = ""
    """The ``scenario`` parameter the semantic map came from (a reset for another one is refused)."""
    candidate_order: str = "sampled"
    """How the rules order arms and grasps (``sampled``: the paper's baseline; ``fixed``: ablation)."""
    projection_rule: str = "best-run"
    """``best-run`` (the paper) or ``robust`` (issue 14)."""
    belief_samples: int = 1
    """Belief samples per candidate, M (the nominal belief included); 1 = the paper's projection."""
    reprojections: int = 0
    """Re-projections per segment after a chosen parameterization failed in reality; 0 = off."""
    projection_fallback: str = ONLINE
    """After a projection without a successful run: ``online`` (the paper) or ``widen``."""
    localization_xy_sigma: float = Mismatch.localization_xy_sigma
    """σ of the base's localization estimate in x and y, m: what the robot knows of its localization
    (by default the stand-in's own magnitude — a modelling assumption: a real robot's localization
    reports its covariance)."""
    localization_yaw_sigma: float = Mismatch.localization_yaw_sigma
    """σ of the localization estimate's yaw, rad."""

    def robot_covariance(self) -> Covariance:
        """The base pose's covariance from the localization σ (a real robot's localization reports it)."""
        s, yaw = self.localization_xy_sigma, self.localization_yaw_sigma
        return diagonal_covariance(x=s, y=s, yaw=yaw) if s > 0 or yaw > 0 else NO_COVARIANCE
