"""Candidate parameterizations of a robust projection and how one is chosen.

A robust projection (issue 14) is K × M runs: K *nominal* runs on the belief as it is (the
paper's runs) each propose the parameters they succeeded with — a *candidate* — and each
candidate is then projected on M beliefs: sample 0 is the nominal belief (its own nominal
run), samples 1..M−1 are drawn from the belief's uncertainty
(:func:`foresight.belief_sampling.sample_belief`), the same M worlds for every candidate.
A candidate's score is its success rate over its samples, then its expected cost (the mean
over its successful samples).

Rules: ``best-run`` (the paper) chooses the candidate of the cheapest nominal run, whatever
its samples did; ``robust`` chooses the most likely to succeed, ties broken by expected cost,
and falls back to ``best-run`` when no candidate succeeded on any drawn sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from .plain import PlainData, to_plain

__all__ = ["BEST_RUN", "PROJECTION_RULES", "ROBUST", "Candidate", "SampleResult", "choose_candidate"]

BEST_RUN = "best-run"
ROBUST = "robust"
PROJECTION_RULES = (BEST_RUN, ROBUST)
"""How a projection chooses among its candidates."""


@dataclass
class SampleResult:
    """One candidate on one belief sample: the run that projected it, its outcome and cost."""

    sample: int
    run_index: int
    succeeded: bool
    cost: float | None
    failure: str = ""

    def to_data(self) -> dict[str, PlainData]:
        """Plain data."""
        return {
            "sample": self.sample,
            "run": self.run_index,
            "outcome": "succeeded" if self.succeeded else "failed",
            "cost": self.cost,
            "failure": self.failure,
        }


@dataclass
class Candidate:
    """A parameterization a nominal run proposed, and what its belief samples made of it."""

    index: int
    nominal_run: int
    """Run index of the nominal run that proposed it."""
    nominal_cost: float
    parameters: dict[str, Any]
    samples: list[SampleResult] = field(default_factory=list)

    @property
    def success_rate(self) -> float:
        """Successful samples / samples (1.0 for a candidate with no samples but its nominal run)."""
        if not self.samples:
            return 1.0
        return sum(1 for s in self.samples if s.succeeded) / len(self.samples)

    @property
    def expected_cost(self) -> float:
        """Mean cost over the successful samples (the nominal cost when none has a cost)."""
        costs = [s.cost for s in self.samples if s.succeeded and s.cost is not None]
        return sum(costs) / len(costs) if costs else self.nominal_cost

    def drawn_successes(self) -> int:
        """Successes on drawn samples (sample ≥ 1), i.e. not counting the nominal belief."""
        return sum(1 for s in self.samples if s.sample >= 1 and s.succeeded)

    def to_data(self) -> dict[str, PlainData]:
        """Plain data (as recorded on the ``projecting`` task)."""
        return {
            "candidate": self.index,
            "nominal-run": self.nominal_run,
            "nominal-cost": self.nominal_cost,
            "parameters": to_plain(self.parameters),
            "success-rate": self.success_rate,
            "expected-cost": self.expected_cost,
            "samples": [s.to_data() for s in self.samples],
        }


def choose_candidate(candidates: Sequence[Candidate], rule: str) -> Candidate | None:
    """The candidate ``rule`` picks (None when there is none); ties keep the earlier candidate."""
    if rule not in PROJECTION_RULES:
        raise ValueError(f"projection rule must be one of {', '.join(PROJECTION_RULES)}, not {rule!r}")
    if not candidates:
        return None
    best_run = min(candidates, key=lambda c: c.nominal_cost)
    if rule == BEST_RUN or not any(c.drawn_successes() for c in candidates):
        return best_run
    return min(candidates, key=lambda c: (-c.success_rate, c.expected_cost))
