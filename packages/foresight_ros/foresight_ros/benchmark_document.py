"""The benchmark's documents (no ROS): what a JSON file holds, typed.

A :class:`BenchmarkDocument` is one benchmark (one variant): its :class:`RunInfo` (command,
machine, :class:`Protocol`, ...), the raw :class:`~foresight_ros.benchmark_figures.ScenarioRun`
rows and the figures computed from them. The figures are always computed again from the rows
(:meth:`BenchmarkDocument.from_json`), so a saved file renders the same page, and a file from
before a figure was added gets it. :class:`Ablations` is ``--ablations``' file; the projection
modes' file is a ``dict[str, BenchmarkDocument]``.
"""

from __future__ import annotations

import json
import os
import platform
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from .benchmark_comparison import Comparison, LayoutRow, compare_modes, layout_table, paired_runs
from .benchmark_figures import MODES, ModeFigures, ScenarioRun, aggregate
from .benchmark_projection_timing import projection_timing
from .float_kernels import float_kernels

__all__ = [
    "AblationVariant",
    "Ablations",
    "BenchmarkDocument",
    "Machine",
    "Protocol",
    "Restart",
    "RunInfo",
    "Tuning",
    "machine_info",
    "read_json",
]


def _plain(cls: type, data: Mapping[str, Any]) -> dict[str, Any]:
    """The entries of ``data`` that are fields of the dataclass ``cls``."""
    names = {f.name for f in fields(cls)}
    return {k: v for k, v in data.items() if k in names}


@dataclass(frozen=True)
class Machine:
    """Where a benchmark ran."""

    cpu_count: int | None = None
    cpu_model: str = "?"
    python: str = "?"
    platform: str = "?"
    float_kernels: dict[str, Any] | None = None
    """numpy's SIMD targets and OpenBLAS's core (:mod:`foresight_ros.float_kernels`); None: not recorded."""


def machine_info(cpuinfo: Path = Path("/proc/cpuinfo")) -> Machine:
    """CPU count, CPU model (from ``/proc/cpuinfo``), Python version, platform and float kernels of this process."""
    model = platform.processor() or "unknown"
    try:
        for line in cpuinfo.read_text().splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return Machine(os.cpu_count(), model, platform.python_version(), platform.platform(), float_kernels())


@dataclass(frozen=True)
class Tuning:
    """What the project's tuning used (so that a report can say whether its runs are held out)."""

    scenario: str
    layout_seeds: list[int]
    seeds: list[int]
    what: str = "parameters"


@dataclass(frozen=True)
class Restart:
    """A node-set restart after a system error (``run`` from 1; 0 and mode "" for the first start)."""

    mode: str
    run: int
    layout_seed: int
    seed: int
    reason: str


@dataclass(frozen=True)
class Protocol:
    """How the runs were made: reality, baseline, reach margin, layouts and seeds, tuning, restarts."""

    reality: str = "?"
    reality_parameters: dict[str, float] = field(default_factory=dict)
    """The reality mode's magnitudes, ``part.name`` → value."""
    candidate_order: str = "?"
    reach_margin_m: float | None = None
    reach_margin_default_m: float | None = None
    layouts: int = 0
    layout_seed: int = -1
    seed: int = 0
    runs: int = 0
    interleaved: bool = True
    tuning: Tuning | None = None
    restarts: list[Restart] = field(default_factory=list)
    startup_wall_s: list[float] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """The document's ``protocol``."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["tuning"] = None if self.tuning is None else vars(self.tuning).copy()
        data["restarts"] = [vars(r).copy() for r in self.restarts]
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Protocol:
        """The inverse of :meth:`to_json`; missing entries take their defaults."""
        values = _plain(cls, data)
        if values.get("tuning") is not None:
            values["tuning"] = Tuning(**_plain(Tuning, values["tuning"]))
        values["restarts"] = [Restart(**_plain(Restart, r)) for r in values.get("restarts", [])]
        return cls(**values)


@dataclass(frozen=True)
class RunInfo:
    """What a document says about its benchmark besides the rows (None / "": not recorded)."""

    scenario: str | None = None
    scenario_source: str | None = None
    projection_runs: int | None = None
    workers: int | None = None
    seed: int | None = None
    ros_domain_id: str | None = None
    log_dir: str | None = None
    machine: Machine | None = None
    protocol: Protocol | None = None
    command: str | None = None
    date: str | None = None
    commit: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The entries, in the order of the fields (None ones left out)."""
        data: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, Machine):
                value = vars(value).copy()
            elif isinstance(value, Protocol):
                value = value.to_json()
            if value is not None:
                data[f.name] = value
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RunInfo:
        """The inverse of :meth:`to_json`."""
        values = _plain(cls, data)
        if values.get("machine") is not None:
            values["machine"] = Machine(**_plain(Machine, values["machine"]))
        if values.get("protocol") is not None:
            values["protocol"] = Protocol.from_json(values["protocol"])
        return cls(**values)


@dataclass(frozen=True)
class BenchmarkDocument:
    """One benchmark: its rows, the figures of each mode that ran, and the :class:`RunInfo`."""

    runs: tuple[ScenarioRun, ...]
    object_order: tuple[str, ...]
    wall_time_s: float
    info: RunInfo
    modes: dict[str, ModeFigures]
    """One :func:`aggregate` per mode that has runs, by mode (``WITHOUT`` first)."""
    comparison: Comparison | None
    """When both modes ran a common (layout, seed) pair."""
    layouts: list[LayoutRow]

    @classmethod
    def build(
        cls, runs: Iterable[ScenarioRun], object_order: Sequence[str], wall_time_s: float, info: RunInfo | None = None
    ) -> BenchmarkDocument:
        """The document of ``runs``: every figure computed from them."""
        runs = tuple(runs)
        modes = {}
        for mode in MODES:
            mine = [r for r in runs if r.mode == mode]
            if mine:
                modes[mode] = aggregate(mine, object_order)
        comparison = compare_modes(runs) if paired_runs(runs)[0] else None
        return cls(
            runs,
            tuple(object_order),
            wall_time_s,
            info or RunInfo(),
            modes,
            comparison,
            layout_table(runs, object_order),
        )

    def with_info(self, **changes: Any) -> BenchmarkDocument:
        """The document with some :class:`RunInfo` entries changed."""
        return replace(self, info=replace(self.info, **changes))

    def to_json(self) -> dict[str, Any]:
        """The JSON file's content: the modes' figures, ``comparison``, ``layouts``, ``projection_timing``
        (per mode that projected, :func:`~foresight_ros.benchmark_projection_timing.projection_timing`),
        ``wall_time_s``, ``object_order``, the info entries and ``raw`` (every scenario run with its object rows)."""
        data: dict[str, Any] = {mode: figures.to_json() for mode, figures in self.modes.items()}
        if self.comparison is not None:
            data["comparison"] = self.comparison.to_json()
        data["layouts"] = [row.to_json() for row in self.layouts]
        timing = {mode: projection_timing([r for r in self.runs if r.mode == mode]) for mode in self.modes}
        if any(timing.values()):
            data["projection_timing"] = {mode: t for mode, t in timing.items() if t is not None}
        data["wall_time_s"] = self.wall_time_s
        data["object_order"] = list(self.object_order)
        data.update(self.info.to_json())
        data["raw"] = [r.to_json() for r in self.runs]
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> BenchmarkDocument:
        """The document of a JSON file's rows and info (its stored figures are computed again).

        Raises KeyError, TypeError or ValueError for data that is not a benchmark document.
        """
        runs = [ScenarioRun.from_json(raw) for raw in data.get("raw", [])]
        return cls.build(runs, data.get("object_order", []), data.get("wall_time_s", 0.0), RunInfo.from_json(data))


@dataclass(frozen=True)
class AblationVariant:
    """One ablation variant and its benchmark."""

    name: str
    title: str
    reality: str
    candidate_order: str
    reach_margin_m: float | None
    document: BenchmarkDocument


@dataclass(frozen=True)
class Ablations:
    """``--ablations``' file: the variants finished so far (``complete`` when all ``planned_variants`` are)."""

    variants: list[AblationVariant]
    command: str = "?"
    date: str = "?"
    commit: str = "?"
    wall_time_s: float = 0.0
    machine: Machine | None = None
    note: str = ""
    complete: bool | None = None
    planned_variants: int | None = None

    def to_json(self) -> dict[str, Any]:
        """The file's content."""
        return {
            "command": self.command,
            "date": self.date,
            "commit": self.commit,
            "wall_time_s": self.wall_time_s,
            "machine": None if self.machine is None else vars(self.machine).copy(),
            "note": self.note,
            "complete": self.complete,
            "planned_variants": self.planned_variants,
            "variants": [
                {
                    **{f.name: getattr(v, f.name) for f in fields(v) if f.name != "document"},
                    "document": v.document.to_json(),
                }
                for v in self.variants
            ],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Ablations:
        """The inverse of :meth:`to_json` (each variant's figures computed again)."""
        variants = [
            AblationVariant(
                name=v.get("name", "?"),
                title=v["title"],
                reality=v.get("reality", "?"),
                candidate_order=v.get("candidate_order", "?"),
                reach_margin_m=v.get("reach_margin_m"),
                document=BenchmarkDocument.from_json(v["document"]),
            )
            for v in data.get("variants", [])
        ]
        values = _plain(cls, data) | {"variants": variants}
        if values.get("machine") is not None:
            values["machine"] = Machine(**_plain(Machine, values["machine"]))
        return cls(**values)


def read_json(path: Path) -> dict[str, Any] | None:
    """The JSON object in ``path``; None when it is missing, unreadable or not an object."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None
