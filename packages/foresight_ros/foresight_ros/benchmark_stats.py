"""Bootstrap confidence intervals for the benchmark (pure Python and numpy, no ROS).

Percentile bootstrap: resample the scenario runs with replacement ``resamples`` times, take the
statistic of each resample, and report the empirical ``(1 - level) / 2`` and ``(1 + level) / 2``
quantiles. The generator has a fixed seed, so a document always renders the same intervals.
The without/with ratio resamples the (layout, seed) *pairs* that both modes ran, so a hard
layout counts in the numerator and the denominator of the same resample.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "BOOTSTRAP_SEED",
    "LEVEL",
    "RESAMPLES",
    "Interval",
    "bootstrap_mean",
    "paired_ratio",
]

RESAMPLES = 10_000
LEVEL = 0.95
BOOTSTRAP_SEED = 2019
"""Seed of the resampling (the paper's year); fixed so intervals are reproducible."""


@dataclass(frozen=True)
class Interval:
    """A point estimate and its bootstrap interval; ``high`` may be ``inf`` (a ratio over zero)."""

    estimate: float
    low: float
    high: float

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in [low, high]."""
        return self.low <= value <= self.high

    def to_json(self) -> dict[str, float | None]:
        """``{"estimate", "low", "high"}``; an infinite value is ``None`` (JSON has no infinity)."""
        return {
            k: (None if math.isinf(v) else v)
            for k, v in (("estimate", self.estimate), ("low", self.low), ("high", self.high))
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Interval:
        """The inverse of :meth:`to_json`."""
        return cls(*(math.inf if data[k] is None else float(data[k]) for k in ("estimate", "low", "high")))


def _quantiles(samples: np.ndarray, level: float) -> tuple[float, float]:
    # inverted_cdf picks sample values, so infinite ratios do not turn into NaN by interpolation
    low, high = np.quantile(samples, [(1 - level) / 2, (1 + level) / 2], method="inverted_cdf")
    return float(low), float(high)


def _indices(n: int, resamples: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, n, size=(resamples, n))


def bootstrap_mean(
    values: Sequence[float], *, resamples: int = RESAMPLES, level: float = LEVEL, seed: int = BOOTSTRAP_SEED
) -> Interval:
    """The mean of ``values`` with its percentile-bootstrap interval (resampling the values)."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        raise ValueError("no values to bootstrap")
    means = data[_indices(data.size, resamples, seed)].mean(axis=1)
    return Interval(float(data.mean()), *_quantiles(means, level))


def _ratio(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = numerator / denominator
    # 0 / 0 (no failures in either mode): no evidence either way, ratio 1
    return np.where((numerator == 0) & (denominator == 0), 1.0, ratio)


def paired_ratio(
    numerator: Sequence[float],
    denominator: Sequence[float],
    *,
    resamples: int = RESAMPLES,
    level: float = LEVEL,
    seed: int = BOOTSTRAP_SEED,
) -> Interval:
    """``mean(numerator) / mean(denominator)`` over paired values (element i of both belong to pair i),
    with a bootstrap interval that resamples the pairs. A zero denominator gives ``inf``."""
    top, bottom = np.asarray(numerator, dtype=float), np.asarray(denominator, dtype=float)
    if top.shape != bottom.shape:
        raise ValueError(f"unpaired values: {top.size} numerators, {bottom.size} denominators")
    if top.size == 0:
        raise ValueError("no pairs to bootstrap")
    index = _indices(top.size, resamples, seed)
    ratios = _ratio(top[index].sum(axis=1), bottom[index].sum(axis=1))
    estimate = float(_ratio(np.array([top.sum()]), np.array([bottom.sum()]))[0])
    return Interval(estimate, *_quantiles(ratios, level))
