"""Scenario runs on one node set: the resets, one SetTable goal, a restart after a system error.

:class:`System` starts the nodes like ``demo`` (:func:`~foresight_ros.cli.demo.start_system`)
and keeps them for every scenario run; :func:`repeated_run` resets them for a (layout, seed)
pair, sets the table once and, after a system error (a node died or did not answer, a refused
reset, a lost goal), restarts the node set, records why, and repeats the run.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from foresight.bounds import CLAIRVOYANT, parse_bound
from foresight_interfaces.action import SetTable
from foresight_interfaces.srv import Reset

from ..benchmark_document import Restart
from ..benchmark_figures import WITH, ScenarioRun
from ..benchmark_projection_modes import PROJECTION_MODES
from ..channels import EXECUTIVE_RESET_SERVICE, PERCEPTION_RESET_SERVICE, REALITY_RESET_SERVICE, SET_TABLE_ACTION
from ..conversions import object_row_from_msg
from ..launcher import NodeSet
from ..results import ObjectRow
from .action_client import GoalRejected, GoalTimeout, send_goal, spinning_node
from .demo import start_system

__all__ = [
    "NodeSetError",
    "RunSettings",
    "RunSpec",
    "ScenarioPlan",
    "System",
    "Variant",
    "repeated_run",
    "run_specs",
    "system_error",
]

SYSTEM_FAILURES = ("executive-busy", "backend-unavailable", "canceled")
"""Object failure types that are faults of the system, not of the robot's plan."""

PROJECTION_UNAVAILABLE = "(without projection:"
"""How the executive marks an object it transported without projection because no worker was healthy."""

RESET_SERVICES = (REALITY_RESET_SERVICE, PERCEPTION_RESET_SERVICE, EXECUTIVE_RESET_SERVICE)
READY_TIMEOUT = 90.0
"""Seconds a new node set may take until the action server and every reset service are seen."""
RESET_TIMEOUT = 120.0
"""Seconds the resets of one scenario run may take (the stand-in builds a random layout)."""
SETTLE = 1.0
"""Seconds to wait after discovery before the first request to a new node set (see send_goal)."""

Say = Callable[[str], None]


@dataclass(frozen=True)
class ScenarioPlan:
    """What a scenario run does: the objects in order and where each type goes."""

    name: str
    node_arg: str
    """The ``scenario`` parameter given to the nodes (a name or an absolute YAML path)."""
    order: tuple[str, ...]
    targets: dict[str, str]
    """Object type → target location."""


@dataclass(frozen=True)
class RunSpec:
    """One (layout, seed) pair: run ``index`` of each mode."""

    index: int
    layout_seed: int
    """-1 = the scenario's own layout."""
    seed: int


def run_specs(runs: int, layouts: int, layout_seed: int, seed: int) -> list[RunSpec]:
    """Run i uses layout i mod ``layouts`` (layout seed ``layout_seed`` + i mod N; -1 for 0 layouts) and seed S+i."""
    return [RunSpec(i, layout_seed + i % layouts if layouts else -1, seed + i) for i in range(runs)]


@dataclass(frozen=True)
class Variant:
    """How reality and the executive are set up for a benchmark (one ablation variant)."""

    name: str
    title: str
    reality: str
    candidate_order: str
    reach_margin: float | None
    """Metres; None = the projection workers' default."""
    projection: str = "paper"
    """The projection mode of the runs with projection (a key of ``PROJECTION_MODES``)."""


def system_error(rows: Sequence[ObjectRow], order: Sequence[str], message: str) -> str:
    """Why a completed goal does not measure the robot ("" when it does)."""
    for row in rows:
        if row.failure_type in SYSTEM_FAILURES:
            return f"{row.object_type}: {row.failure_type}"
        if PROJECTION_UNAVAILABLE in row.message:
            why = row.message.split(PROJECTION_UNAVAILABLE, 1)[1].rstrip(")")
            return f"{row.object_type}: projection unavailable:{why}"
    if len(rows) < len(order):
        return f"the executive ended after {len(rows)} of {len(order)} objects: {message}"
    return ""


class NodeSetError(RuntimeError):
    """A fault of the system (a node died or did not answer, a refused reset), not of the robot's plan."""


@dataclass(frozen=True)
class RunSettings:
    plan: ScenarioPlan
    workers: int
    projection_runs: int
    timeout: float
    record: bool
    variant: Variant
    namespace: str = ""
    """Where the node sets run (``/robot1``); ``""``: the root namespace."""


@dataclass
class System:
    """One node set serving every scenario run of a benchmark; restarted only after a system error.

    Each node set gets its own client node: in one 20-minute ablation run a client node that had
    served four node sets stopped getting answers to its goals from a healthy fifth one.
    """

    settings: RunSettings
    log_dir: Path
    nodes: NodeSet | None = None
    node: Any = None
    """The client node of the current node set (spun by another thread)."""
    startup_wall: list[float] = field(default_factory=list)
    restarts: list[Restart] = field(default_factory=list)
    _clients: dict[str, Any] = field(default_factory=dict)
    _client_node: ExitStack = field(default_factory=ExitStack)

    def start(self) -> None:
        """Start a fresh node set and a client node, and wait until the node set answers."""
        started = time.monotonic()
        variant = self.settings.variant
        nodes = self.nodes = NodeSet(self.log_dir / f"nodes-{len(self.startup_wall) + 1}")
        recording = (nodes.log_dir / "task_trees").resolve() if self.settings.record else None  # a bag directory
        start_system(
            nodes,
            self.settings.plan.node_arg,
            self.settings.workers,
            0,
            self.settings.projection_runs,
            recording=recording,
            reality=variant.reality,
            candidate_order=variant.candidate_order,
            reach_margin=variant.reach_margin,
            namespace=self.settings.namespace,
            reality_replica=CLAIRVOYANT in parse_bound(PROJECTION_MODES[variant.projection].bound),
        )
        ns = self.settings.namespace
        client_args = ["benchmark", *(["--ros-args", "-r", f"__ns:={ns}"] if ns else [])]
        self.node = self._client_node.enter_context(spinning_node("benchmark", client_args))
        self._clients = {}
        try:
            self._wait_ready()
        finally:
            self.startup_wall.append(time.monotonic() - started)

    def _wait_ready(self) -> None:
        from rclpy.action import ActionClient

        end = time.monotonic() + READY_TIMEOUT
        # never destroyed: destroying a client while the node spins can break the executor
        probe = ActionClient(self.node, SetTable, SET_TABLE_ACTION)
        if not probe.wait_for_server(timeout_sec=READY_TIMEOUT):
            raise NodeSetError(f"the executive's action server did not come up in {READY_TIMEOUT:.0f} s")
        for name in RESET_SERVICES:
            if not self._client(name).wait_for_service(timeout_sec=max(0.1, end - time.monotonic())):
                raise NodeSetError(f"no service {name} after {READY_TIMEOUT:.0f} s")
        time.sleep(SETTLE)  # discovery seen here; let the other side match our writers too

    def _client(self, name: str) -> Any:
        if name not in self._clients:
            self._clients[name] = self.node.create_client(Reset, name)
        return self._clients[name]

    def stop(self) -> None:
        """Stop the node set and its client node (if any)."""
        if self.nodes is not None:
            self.nodes.stop()
            self.nodes = None
        self._client_node.close()
        self.node = None

    def restart(self, reason: str, mode: str, spec: RunSpec) -> None:
        """Stop and start the node set; the restart is reported with ``reason``."""
        self.restarts.append(Restart(mode, spec.index + 1, spec.layout_seed, spec.seed, reason))
        self.stop()
        self.start()

    def dead(self) -> list[str]:
        """Names of the nodes that exited on their own."""
        return [n.name for n in self.nodes.dead()] if self.nodes is not None else []

    def reset(self, spec: RunSpec, reality: str) -> None:
        """The three resets of a scenario run; raises :class:`NodeSetError` unless all succeed.

        The executive first: it then expects the stand-in's restarted clock, so the state the stand-in
        publishes at its reset (stamped 0) is taken, not dropped as older than the last motion.
        Reality and perception then reset together."""
        executive = Reset.Request(scenario="", layout_seed=spec.layout_seed, seed=spec.seed, reality=reality)
        self._reset_together({EXECUTIVE_RESET_SERVICE: executive})
        self._reset_together(
            {
                REALITY_RESET_SERVICE: Reset.Request(
                    scenario="", layout_seed=spec.layout_seed, seed=spec.seed, reality=reality
                ),
                PERCEPTION_RESET_SERVICE: Reset.Request(
                    scenario="", layout_seed=spec.layout_seed, seed=spec.seed + 1, reality=reality
                ),
            }
        )

    def _reset_together(self, requests: dict[str, Reset.Request]) -> None:
        pending = []
        for name, request in requests.items():
            done = threading.Event()
            future = self._client(name).call_async(request)
            future.add_done_callback(lambda _f, d=done: d.set())
            pending.append((name, future, done))
        end = time.monotonic() + RESET_TIMEOUT
        for name, future, done in pending:
            if not done.wait(max(0.0, end - time.monotonic())):
                raise NodeSetError(f"{name} did not answer within {RESET_TIMEOUT:.0f} s")
            response = future.result()
            if response is None or not response.success:
                raise NodeSetError(f"{name} refused: {response.message if response else 'no response'}")


def _set_table(
    node: Any,
    plan: ScenarioPlan,
    runs: int,
    timeout: float,
    *,
    rows: list[ObjectRow],
    say: Say | None,
    projection: str = "paper",
) -> tuple[str, float]:
    """One SetTable goal; its rows are appended to ``rows``. Returns the message and the executive's wall time."""
    current = [-1]

    def progress(feedback: SetTable.Feedback) -> None:
        if say is not None and feedback.index != current[0]:
            current[0] = feedback.index
            say(f"    [{feedback.index + 1}/{feedback.total}] {feedback.object_type}")

    result = send_goal(
        node,
        SetTable,
        SET_TABLE_ACTION,
        _goal(plan, runs, projection),
        timeout=timeout,
        server_timeout=60.0,
        feedback=progress,
    )
    rows.extend(object_row_from_msg(r) for r in result.objects)
    return str(result.message), float(result.wall_time)


def _goal(plan: ScenarioPlan, runs: int, projection: str) -> SetTable.Goal:
    """The SetTable goal of a run: no projection (``runs`` 0), or ``runs`` runs in the given projection mode."""
    goal = SetTable.Goal(object_types=list(plan.order), projection_runs=runs)
    if runs > 0:
        mode = PROJECTION_MODES[projection]
        goal.projection_rule = mode.rule
        goal.belief_samples = mode.samples
        goal.reprojections = mode.reprojections
        goal.bound = mode.bound
        goal.fallback = mode.fallback
    return goal


def scenario_run(system: System, mode: str, spec: RunSpec, *, say: Say | None) -> ScenarioRun:
    """Reset the nodes for ``spec`` and set the table once in ``mode``; a system error is in ``error``."""
    settings = system.settings
    runs = settings.projection_runs if mode == WITH else 0
    rows: list[ObjectRow] = []
    message, plan_wall, reset_wall, error = "", 0.0, 0.0, ""
    started = time.monotonic()
    try:
        dead = system.dead()
        if dead:
            raise NodeSetError(f"nodes died before the run: {', '.join(dead)}")
        system.reset(spec, settings.variant.reality)
        reset_wall = time.monotonic() - started
        message, plan_wall = _set_table(
            system.node,
            settings.plan,
            runs,
            settings.timeout,
            rows=rows,
            say=say,
            projection=settings.variant.projection,
        )
        error = system_error(rows, settings.plan.order, message)
    except (GoalRejected, GoalTimeout, NodeSetError) as failure:
        error = str(failure)
    if error:
        dead = system.dead()
        error += f" (nodes that died: {', '.join(dead)})" if dead else ""
    return ScenarioRun(
        mode=mode,
        index=spec.index,
        seed=spec.seed,
        layout_seed=spec.layout_seed,
        objects=tuple(rows),
        wall_time=time.monotonic() - started,
        message=message,
        error=error,
        plan_wall_time=plan_wall,
        reset_wall_time=reset_wall,
    )


def repeated_run(system: System, mode: str, spec: RunSpec, *, retries: int, say: Say | None) -> ScenarioRun:
    """:func:`scenario_run`, repeated on a restarted node set while it ends in a system error (up to
    ``retries`` times). The errors of discarded attempts stay in ``retried``; the wall time includes them."""
    errors: list[str] = []
    spent = 0.0
    for attempt in range(retries + 1):
        run = scenario_run(system, mode, spec, say=say)
        spent += run.wall_time
        if not run.error:
            break
        if attempt < retries:
            errors.append(run.error)
        print(f"    system error: {run.error}; restarting the nodes", flush=True)
        try:
            system.restart(run.error, mode, spec)
        except NodeSetError as failure:  # the next attempt (or run) meets it again and restarts again
            print(f"    the restarted nodes did not come up: {failure}", flush=True)
    return replace(run, retried=tuple(errors), wall_time=spent)
