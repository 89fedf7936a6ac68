"""Prediction quality and where failures come from, per projection mode (no ROS).

*Prediction precision*: of the chosen parameterizations (objects whose real run used a projected
choice: some projection run succeeded, ``projection_successes > 0``), the share that succeeded in
reality without any failure in the projected segment (fetching and delivering; failures while
searching, before the projection, do not count against it). Per action (reaching/grasping,
lifting, placing): the share of chosen parameterizations without a failure of that action. The
intervals resample the scenario runs (a ratio of sums, :func:`~foresight_ros.benchmark_stats.paired_ratio`).

*Failure attribution*: failures per run while searching, in objects with no projected success (the
real run fell back to online reasoning) and after a projected choice; without projection,
searching and the rest.

Both read each failure's phase and action (:attr:`~foresight_ros.results.ObjectRow.failure_phases`,
``failure_actions``). Rows stored before those were recorded have only ``failure_types``, in the
real tree's depth-first order, where searching's failures come before fetching's: the failures a
searching can raise (perception, navigation, looking, nowhere to be found) at the head of the list
are an upper bound of the searching failures (fetching also navigates and perceives first), so
such rows give bounds, not figures, and no per-action precision.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial

from foresight.failure_origins import DELIVERING, FETCHING, SEARCHING

from .benchmark_document import BenchmarkDocument
from .benchmark_figures import WITH, WITHOUT, ScenarioRun
from .benchmark_projection_modes import PROJECTION_MODES
from .benchmark_stats import Interval, bootstrap_mean, paired_ratio
from .benchmark_tables import fmt_interval, num, pct, table
from .results import ObjectRow

__all__ = [
    "ACTIONS",
    "SEARCH_FAILURE_PREFIXES",
    "Attribution",
    "ModePrediction",
    "Precision",
    "action_group",
    "has_origins",
    "is_chosen",
    "mode_prediction",
    "prediction_modes",
    "prediction_section",
    "searching_bound",
]

ACTIONS: tuple[str, ...] = ("reaching/grasping", "lifting", "placing")
"""The actions whose precision is reported on their own."""

_PICKING = frozenset({"picking-up", "setting-gripper", "reaching", "grasping", "gripping", "retreating"})
_PLACING = frozenset({"placing", "reaching", "putting", "releasing", "retracting", "retreating"})

SEARCH_FAILURE_PREFIXES: tuple[str, ...] = (
    "perception-",
    "navigation-",
    "looking-",
    "neck-",
    "object-nowhere-to-be-found",
)
"""Failure types a searching can raise (it navigates, looks and detects)."""


def action_group(action: str, phase: str) -> str | None:
    """Which of :data:`ACTIONS` a failure of ``action`` in ``phase`` belongs to (None: another action).

    Picking up's subtasks are reaching/grasping, except lifting; placing's (its own reaching among them)
    are placing.
    """
    if action == "lifting":
        return "lifting"
    if phase == FETCHING and action in _PICKING:
        return "reaching/grasping"
    if phase == DELIVERING and action in _PLACING:
        return "placing"
    return None


def has_origins(row: ObjectRow) -> bool:
    """Whether each of the row's failures has its phase and action."""
    n = len(row.failure_types)
    return len(row.failure_phases) == n and len(row.failure_actions) == n


def is_chosen(row: ObjectRow) -> bool:
    """Whether the object's real run used a projected choice (some projection run succeeded)."""
    return row.projection_successes > 0


def searching_bound(row: ObjectRow) -> int:
    """At most this many of a row's failures were searching's: the head of ``failure_types`` that a searching
    can raise."""
    n = 0
    for failure in row.failure_types:
        if not failure.startswith(SEARCH_FAILURE_PREFIXES):
            break
        n += 1
    return n


def _searching(row: ObjectRow) -> int:
    return sum(1 for p in row.failure_phases if p == SEARCHING)


def _precise(row: ObjectRow) -> bool:
    return row.success and _searching(row) == len(row.failure_types)


def _without_action(row: ObjectRow, action: str) -> bool:
    return all(action_group(a, p) != action for a, p in zip(row.failure_actions, row.failure_phases, strict=True))


@dataclass(frozen=True)
class Precision:
    """A mode's prediction precision; with rows lacking failure phases, bounds instead of figures."""

    chosen: int
    """Chosen parameterizations (objects with a projected choice)."""
    undelivered: int
    """Of them, objects not delivered (they count as without a failure of an action they never got to)."""
    overall: Interval | None
    """None without phases (see ``low``, ``high``) or without a chosen parameterization."""
    actions: dict[str, Interval]
    """Per :data:`ACTIONS` (empty without phases)."""
    low: Interval | None = None
    """Without phases: the share succeeded without any failure at all (a lower bound)."""
    high: Interval | None = None
    """Without phases: the share succeeded with every failure among the possibly searching ones (an upper bound)."""


@dataclass(frozen=True)
class Attribution:
    """A mode's failures per run by where they came from (each with its bootstrap interval).

    Without failure phases ``searching`` is an upper bound and ``fallback`` and ``after_choice`` lower bounds.
    Without projection ``fallback`` holds every failure not while searching and ``after_choice`` is None.
    """

    total: Interval
    searching: Interval
    fallback: Interval
    """Objects with no projected success (online reasoning); without projection, everything else."""
    after_choice: Interval | None
    bounds: bool
    """Whether the split is bounds (rows without failure phases)."""


@dataclass(frozen=True)
class ModePrediction:
    """One mode's precision (None without projection) and failure attribution over its scenario runs."""

    title: str
    runs: int
    projected: bool
    precision: Precision | None
    attribution: Attribution


def _share(runs: Sequence[ScenarioRun], hit: Callable[[ObjectRow], bool]) -> Interval:
    """Of the chosen parameterizations, the share with ``hit``; resamples the runs."""
    hits = [sum(1 for o in r.objects if is_chosen(o) and hit(o)) for r in runs]
    chosen = [sum(1 for o in r.objects if is_chosen(o)) for r in runs]
    return paired_ratio(hits, chosen)


def _precision(runs: Sequence[ScenarioRun], attributed: bool) -> Precision:
    rows = [o for r in runs for o in r.objects if is_chosen(o)]
    undelivered = sum(1 for o in rows if not o.success)
    if not rows:
        return Precision(0, 0, None, {})
    if attributed:
        actions = {a: _share(runs, partial(_without_action, action=a)) for a in ACTIONS}
        return Precision(len(rows), undelivered, _share(runs, _precise), actions)
    low = _share(runs, lambda o: o.success and not o.failure_types)
    high = _share(runs, lambda o: o.success and searching_bound(o) == len(o.failure_types))
    return Precision(len(rows), undelivered, None, {}, low, high)


def _per_run(runs: Sequence[ScenarioRun], count: Callable[[ObjectRow], int]) -> Interval:
    return bootstrap_mean([sum(count(o) for o in r.objects) for r in runs])


def _attribution(runs: Sequence[ScenarioRun], projected: bool, attributed: bool) -> Attribution:
    searched: Callable[[ObjectRow], int] = _searching if attributed else searching_bound

    def rest(o: ObjectRow) -> int:
        return len(o.failure_types) - searched(o)

    return Attribution(
        total=_per_run(runs, lambda o: len(o.failure_types)),
        searching=_per_run(runs, searched),
        fallback=_per_run(runs, (lambda o: 0 if is_chosen(o) else rest(o)) if projected else rest),
        after_choice=_per_run(runs, lambda o: rest(o) if is_chosen(o) else 0) if projected else None,
        bounds=not attributed,
    )


def mode_prediction(title: str, runs: Sequence[ScenarioRun], *, projected: bool) -> ModePrediction:
    """The precision (with ``projected``) and attribution of one mode's ``runs`` (without a system error)."""
    ok = [r for r in runs if not r.error]
    if not ok:
        raise ValueError(f"{title}: no scenario runs without a system error")
    attributed = all(has_origins(o) for r in ok for o in r.objects)
    return ModePrediction(
        title,
        len(ok),
        projected,
        _precision(ok, attributed) if projected else None,
        _attribution(ok, projected, attributed),
    )


def prediction_modes(headline: BenchmarkDocument, modes: Mapping[str, BenchmarkDocument]) -> list[ModePrediction]:
    """No projection and the paper's projection from the headline, then each projection-modes document's runs
    with projection (the known modes in their order, then the others by name)."""
    out = []
    for mode, title, projected in (
        (WITHOUT, "no projection", False),
        (WITH, PROJECTION_MODES["paper"].title, True),
    ):
        runs = [r for r in headline.runs if r.mode == mode and not r.error]
        if runs:
            out.append(mode_prediction(title, runs, projected=projected))
    names = [n for n in PROJECTION_MODES if n in modes and n != "paper"]
    names += sorted(n for n in modes if n not in PROJECTION_MODES)
    for name in names:
        runs = [r for r in modes[name].runs if r.mode == WITH and not r.error]
        spec = PROJECTION_MODES.get(name)
        if runs:
            out.append(mode_prediction(spec.title if spec else name, runs, projected=True))
    return out


def _bounded(interval: Interval | None, bounds: bool, sign: str) -> str:
    text = fmt_interval(interval)
    return f"{sign} {text}" if bounds and interval is not None else text


def _precision_cells(p: Precision | None) -> list[str]:
    if p is None:
        return ["-", "-", *("-" for _ in ACTIONS)]
    if not p.chosen:
        return ["0", "n/a", *("n/a" for _ in ACTIONS)]
    chosen = f"{p.chosen} ({p.undelivered} not delivered)"
    if p.overall is None:
        bounds = f"≥ {fmt_interval(p.low, pct)}, ≤ {fmt_interval(p.high, pct)}"
        return [chosen, bounds, *("n/a" for _ in ACTIONS)]
    return [chosen, fmt_interval(p.overall, pct), *(fmt_interval(p.actions[a], pct) for a in ACTIONS)]


def _attribution_cells(a: Attribution) -> list[str]:
    return [
        fmt_interval(a.total),
        _bounded(a.searching, a.bounds, "≤"),
        _bounded(a.fallback, a.bounds, "≥"),
        "-" if a.after_choice is None else _bounded(a.after_choice, a.bounds, "≥"),
    ]


def prediction_section(headline: BenchmarkDocument, modes: Mapping[str, BenchmarkDocument] | None) -> list[str]:
    """The report's section: prediction precision and failure attribution per mode."""
    found = prediction_modes(headline, modes or {})
    if not found:
        return []
    bounds = [m.title for m in found if m.attribution.bounds]
    lines = [
        "## Prediction quality and where failures come from",
        "",
        "Prediction precision: of the chosen parameterizations (objects whose real run used a projected choice: "
        "some projection run succeeded), the share that succeeded in reality without any failure in the projected "
        "segment (fetching and delivering; failures while searching do not count against it). Per action: the "
        "share of chosen parameterizations without a failure of that action (reaching/grasping: picking up's "
        "subtasks but lifting; placing: placing's subtasks); an object given up before an action counts as "
        "without a failure of it. 95 % bootstrap intervals over the scenario runs (runs with a system error "
        "left out).",
        "",
    ]
    if bounds:
        which = "All rows here were" if len(bounds) == len(found) else "The rows of " + ", ".join(bounds) + " were"
        lines += [
            f"{which} stored before failure phases were recorded: they give bounds only. Their failures are told "
            "apart from searching's only by type and order (those a searching can raise, at the head of each "
            "object's list, are at most searching's: ≤; the rest at least: ≥), so precision is a range "
            "(≥ succeeded without any failure, ≤ succeeded with only those) and per action n/a.",
            "",
        ]
    projected = [m for m in found if m.projected]
    lines += table(
        ["mode", "runs", "chosen parameterizations", "precision", *(f"{a} precision" for a in ACTIONS)],
        [[m.title, str(m.runs), *_precision_cells(m.precision)] for m in projected],
    )
    lines += [
        "",
        "Failures per run by where they arose: while searching (before any projection), in objects with no "
        "projected success (the real run fell back to online reasoning), after a projected choice; without "
        "projection everything not while searching is in the fallback column.",
        "",
        *table(
            [
                "mode",
                "runs",
                "failures per run",
                "searching",
                "no projected success (without projection: the rest)",
                "after a projected choice",
            ],
            [[m.title, str(m.runs), *_attribution_cells(m.attribution)] for m in found],
        ),
        "",
    ]
    share = [
        m
        for m in found
        if m.attribution.after_choice is not None and not m.attribution.bounds and m.attribution.total.estimate > 0
    ]
    if share:
        lines += [
            "Share of the failures after a projected choice: "
            + "; ".join(
                f"{m.title} {num(100 * m.attribution.after_choice.estimate / m.attribution.total.estimate, 0)} %"
                for m in share
                if m.attribution.after_choice is not None
            )
            + ".",
            "",
        ]
    return lines
