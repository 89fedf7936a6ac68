"""Prediction precision and failure attribution from hand-made rows whose figures are worked out by hand."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import pytest
from foresight.geometry import Pose
from foresight.plans.transporting import transport
from foresight.task_tree import leaf_failures
from foresight.testing import FakeKnowledge, FakeProjection, make_fake_context
from foresight_ros.benchmark_document import Ablations, AblationVariant, BenchmarkDocument, RunInfo
from foresight_ros.benchmark_figures import ScenarioRun
from foresight_ros.benchmark_prediction import (
    ACTIONS,
    action_group,
    has_origins,
    mode_prediction,
    prediction_modes,
    prediction_section,
    searching_bound,
)
from foresight_ros.benchmark_projection_modes import PROJECTION_MODES
from foresight_ros.benchmark_report import results_markdown, targets_table
from foresight_ros.results import ObjectRow, object_row

PONF, MPU, GCC, NAV = (
    "perception-object-not-found",
    "manipulation-pose-unreachable",
    "gripper-closed-completely",
    "navigation-pose-in-collision",
)


def _row(kind: str, success: bool, chosen: bool, *failures: tuple[str, str, str], **kw: Any) -> ObjectRow:
    """A row; each failure is (type, action, phase)."""
    return ObjectRow(
        object_type=kind,
        success=success,
        failures=len(failures),
        failure_types=tuple(f[0] for f in failures),
        failure_actions=tuple(f[1] for f in failures),
        failure_phases=tuple(f[2] for f in failures),
        projection_successes=2 if chosen else 0,
        projection_runs=4 if kw.pop("projected", True) else 0,
        execution_time=1.0,
        **kw,
    )


def _run(mode: str, i: int, *objects: ObjectRow, error: str = "") -> ScenarioRun:
    return ScenarioRun(mode, i, 100 + i, tuple(objects), layout_seed=200 + i, error=error)


def _without() -> list[ScenarioRun]:
    # run 0: 1 searching + 2 others; run 1: 2 others → 0.5 searching, 2.0 rest, 2.5 in all per run
    return [
        _run(
            "without_projection",
            0,
            _row("milk", True, False, (PONF, "detecting", "searching"), (MPU, "reaching", "fetching"),
                 (MPU, "reaching", "fetching"), projected=False),
            _row("cup", True, False, projected=False),
        ),
        _run(
            "without_projection",
            1,
            _row("milk", True, False, (MPU, "reaching", "fetching"), projected=False),
            _row("cup", True, False, (MPU, "reaching", "delivering"), projected=False),
        ),
    ]  # fmt: skip


def _with(mode: str = "with_projection") -> list[ScenarioRun]:
    # run 0: milk chosen, only a searching failure (precise); cup chosen, a grip and a retract failure.
    # run 1: milk not chosen (2 failures of online reasoning); cup chosen, not delivered, a putting failure;
    #        bowl chosen, a lifting failure.  Chosen 4, precise 1; without a failure of
    #        reaching/grasping 3 (all but run 0's cup), lifting 3 (all but the bowl), placing 2.
    return [
        _run(
            mode,
            0,
            _row("milk", True, True, (PONF, "detecting", "searching")),
            _row("cup", True, True, (GCC, "gripping", "fetching"), (MPU, "retracting", "delivering")),
        ),
        _run(
            mode,
            1,
            _row("milk", True, False, (MPU, "reaching", "fetching"), (MPU, "reaching", "fetching")),
            _row("cup", False, True, (MPU, "putting", "delivering"), failure_type="object-undeliverable"),
            _row("bowl", True, True, (MPU, "lifting", "fetching")),
        ),
        _run(mode, 2, _row("milk", True, True, (MPU, "reaching", "fetching")), error="no answer"),  # left out
    ]


def _doc(runs: list[ScenarioRun], **info: Any) -> BenchmarkDocument:
    return BenchmarkDocument.build(runs, ("milk", "cup", "bowl"), 1.0, RunInfo(**info))


def test_actions_are_grouped_by_the_manipulation_they_belong_to() -> None:
    assert action_group("reaching", "fetching") == "reaching/grasping"
    assert action_group("gripping", "fetching") == "reaching/grasping"
    assert action_group("reaching", "delivering") == "placing"  # placing's own reaching
    assert action_group("retracting", "delivering") == "placing"
    assert action_group("lifting", "fetching") == "lifting"
    assert action_group("navigating", "fetching") is None and action_group("detecting", "searching") is None


def test_precision_overall_and_per_action_of_chosen_parameterizations() -> None:
    mode = mode_prediction("paper", _with(), projected=True)
    assert mode.runs == 2  # the run with a system error is left out
    p = mode.precision
    assert p is not None and (p.chosen, p.undelivered) == (4, 1)
    assert p.overall is not None and p.overall.estimate == pytest.approx(1 / 4)
    # the runs' shares are 1/2 and 0/2: resampling both runs gives 0 to 1/2
    assert (p.overall.low, p.overall.high) == (0.0, 0.5)
    assert {a: p.actions[a].estimate for a in ACTIONS} == pytest.approx(
        {"reaching/grasping": 3 / 4, "lifting": 3 / 4, "placing": 2 / 4}
    )
    assert p.low is None and p.high is None


def test_attribution_splits_searching_online_reasoning_and_after_a_choice() -> None:
    with_ = mode_prediction("paper", _with(), projected=True).attribution
    # run 0: 3 failures: 1 searching, 0 fallback, 2 after a choice; run 1: 4: 0, 2, 2
    assert not with_.bounds and with_.after_choice is not None
    assert (with_.total.estimate, with_.searching.estimate, with_.fallback.estimate, with_.after_choice.estimate) == (
        pytest.approx(3.5),
        pytest.approx(0.5),
        pytest.approx(1.0),
        pytest.approx(2.0),
    )
    assert (with_.searching.low, with_.searching.high) == (0.0, 1.0)
    without = mode_prediction("none", _without(), projected=False)
    assert without.precision is None and without.attribution.after_choice is None
    a = without.attribution
    assert (a.total.estimate, a.searching.estimate, a.fallback.estimate) == pytest.approx((2.5, 0.5, 2.0))


def _old(row: ObjectRow) -> ObjectRow:
    """The row as a document from before failure phases stores it."""
    data = {k: v for k, v in row.to_json().items() if k not in ("failure_actions", "failure_phases")}
    return ObjectRow.from_json(json.loads(json.dumps(data)))


def test_rows_without_phases_give_bounds_from_the_types_at_the_head() -> None:
    rows = [
        _row("milk", True, True, (PONF, "", ""), (MPU, "", "")),  # head 1 of 2: possibly imprecise
        _row("cup", True, True, (NAV, "", "")),  # maybe searching's only: precise at most
        _row("bowl", True, True),  # no failure: precise at least
        _row("spoon", True, True, (MPU, "", ""), (PONF, "", "")),  # a manipulation failure first: head 0
    ]
    old = [_old(r) for r in rows]
    assert [has_origins(r) for r in old] == [False, False, True, False]
    assert [searching_bound(r) for r in old] == [1, 1, 0, 0]
    mode = mode_prediction("old", [_run("with_projection", 0, *old)], projected=True)
    p = mode.precision
    assert p is not None and p.overall is None and p.actions == {}
    assert p.low is not None and p.high is not None
    assert (p.low.estimate, p.high.estimate) == (0.25, 0.5)
    a = mode.attribution
    assert a.bounds and a.after_choice is not None
    assert (a.total.estimate, a.searching.estimate, a.fallback.estimate, a.after_choice.estimate) == (5, 2, 0, 3)
    cells = "\n".join(prediction_section(_doc([*_without(), _run("with_projection", 0, *old)]), {}))
    assert "≥ 25% [25%, 25%], ≤ 50% [50%, 50%] | n/a | n/a | n/a |" in cells
    assert "| ≤ 2.00 [2.00, 2.00] | ≥ 0.00 [0.00, 0.00] | ≥ 3.00 [3.00, 3.00] |" in cells
    assert "give bounds only" in cells


def test_modes_come_from_the_headline_and_each_projection_modes_document_in_order() -> None:
    headline = _doc(_without() + _with())
    modes = {
        "a-new-mode": _doc(_with()),
        "perfect-model": _doc(_with()),
        "robust": BenchmarkDocument.from_json(json.loads(json.dumps(_doc(_with()).to_json()))),
    }
    titles = [m.title for m in prediction_modes(headline, modes)]
    known = [PROJECTION_MODES[name].title for name in ("paper", "robust", "perfect-model")]
    assert titles == ["no projection", *known, "a-new-mode"]
    robust = prediction_modes(headline, modes)[2].precision
    assert robust is not None and robust.overall is not None and robust.overall.estimate == pytest.approx(0.25)
    lines = prediction_section(headline, modes)
    precision = {line.split(" | ")[0].lstrip("| "): line for line in lines if "not delivered) |" in line}
    assert (
        "| 2 | 4 (1 not delivered) | 25% [0%, 50%] | 75% [50%, 100%] | 75% [50%, 100%] | 50% ["
        in (precision["a-new-mode"])
    )
    assert list(precision) == titles[1:]  # no precision without projection
    attribution = [line for line in lines if line.startswith("| no projection |")]
    assert attribution == ["| no projection | 2 | 2.50 [2.00, 3.00] | 0.50 [0.00, 1.00] | 2.00 [2.00, 2.00] | - |"]
    assert "give bounds only" not in "\n".join(lines)


def test_the_report_has_the_section_after_the_projection_modes() -> None:
    headline = _doc(_without() + _with())
    page = results_markdown(headline, None, None, {"robust": _doc(_with())})
    assert page.index("## Projection modes side by side") < page.index("## Prediction quality")
    assert "## Prediction quality" in results_markdown(headline, None)  # the headline's two modes alone


def test_rows_of_real_transports_have_the_figures_inputs() -> None:
    rows = []
    for seed, grips in ((2, 1), (4, 0)):
        ctx, pm = make_fake_context(seed=seed, projection=FakeProjection(), runs=3)
        pm.fail_grips = grips
        result = transport(ctx, "cup", search_location="counter", target_location="table")
        failures = leaf_failures(ctx.tree, result.task_path)
        rows.append(object_row("cup", result, failure_types=failures, execution_time=1.0, message=""))
    assert all(has_origins(r) for r in rows) and rows[0].failures > 0
    p = mode_prediction("fake", [_run("with_projection", 0, *rows)], projected=True).precision
    assert p is not None and p.chosen == 2 and p.overall is not None
    assert p.overall.estimate == 0.5  # the grip that failed in reality is a misprediction
    assert p.actions["reaching/grasping"].estimate == 0.5


def test_rows_stored_before_the_failure_origins_still_repeat_the_headline_s() -> None:
    """The report's check that a run repeats (the ablations' reference against the headline) leaves the origins out."""
    headline = _doc(_without() + _with())
    old = [replace(r, objects=tuple(_old(o) for o in r.objects)) for r in headline.runs]
    variant = AblationVariant("reference", "reference", "mismatch", "sampled", 0.015, _doc(old))
    page = results_markdown(headline, None, Ablations([variant], command="x"))
    assert "share 5 scenario runs" in page and "5 of them have identical rows." in page
    changed = [replace(r, objects=(replace(r.objects[0], arm="left"), *r.objects[1:])) for r in old]
    variant = replace(variant, document=_doc(changed))
    assert "0 of them have identical rows." in results_markdown(headline, None, Ablations([variant], command="x"))


class _LooksAwayFirst(FakeKnowledge):
    """The first search point sees nothing: a searching failure before the projection."""

    def search_locations(self, object_type: str, location: str | None) -> Iterator[Pose]:
        yield Pose((0.0, 1.4, 0.9))
        yield from super().search_locations(object_type, location)


def test_the_bounds_of_rows_without_phases_hold_the_figures_of_the_same_rows_with_them() -> None:
    runs = []
    for i, (grips, away) in enumerate(((0, True), (1, False), (2, True), (1, True))):
        ctx, pm = make_fake_context(seed=2 + i, projection=FakeProjection(), runs=3)
        if away:
            ctx.deps = replace(ctx.deps, knowledge=_LooksAwayFirst())
        rows = []
        for kind in ("cup", "bowl"):
            pm.fail_grips = grips
            result = transport(ctx, kind, search_location="counter", target_location="table")
            failures = leaf_failures(ctx.tree, result.task_path)
            rows.append(object_row(kind, result, failure_types=failures, execution_time=1.0, message=""))
        runs.append(_run("with_projection", i, *rows))
    assert sum(o.failure_phases.count("searching") for r in runs for o in r.objects) >= 3
    true = mode_prediction("new", runs, projected=True)
    old = mode_prediction("old", [replace(r, objects=tuple(_old(o) for o in r.objects)) for r in runs], projected=True)
    p, bounds = true.precision, old.precision
    assert p is not None and p.overall is not None and bounds is not None and bounds.overall is None
    assert bounds.low is not None and bounds.high is not None
    assert bounds.low.estimate <= p.overall.estimate <= bounds.high.estimate
    assert bounds.low.estimate < bounds.high.estimate  # the searching failures make it a range
    a, b = true.attribution, old.attribution
    assert b.after_choice is not None and a.after_choice is not None
    assert b.searching.estimate >= a.searching.estimate > 0
    assert b.fallback.estimate <= a.fallback.estimate and b.after_choice.estimate <= a.after_choice.estimate
    assert b.total == a.total


def test_the_precision_target_is_read_on_the_robust_projection() -> None:
    headline = _doc(_without() + _with())

    def row(modes: dict[str, BenchmarkDocument]) -> str:
        (line,) = [line for line in targets_table(headline, modes) if "prediction precision" in line]
        return line

    assert row({}).endswith("| not measured (`scripts/benchmark --projection robust`) | not evaluated |")
    assert row({"robust": _doc(_with())}).endswith("| 25% [0%, 50%] | missed |")
    perfect = [_run("with_projection", i, _row("milk", True, True), _row("cup", True, True)) for i in range(2)]
    assert row({"robust": _doc(perfect)}).endswith("| 100% [100%, 100%] | met (the whole interval) |")
    old = [replace(r, objects=tuple(_old(o) for o in r.objects)) for r in _with()]
    assert row({"robust": _doc(old)}).endswith(
        "| ≥ 0%, ≤ 25% (rows without failure phases) | missed (even the upper bound) |"
    )
