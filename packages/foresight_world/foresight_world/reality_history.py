"""What happened to the reality stand-in since its run began: the history an exact copy is made from.

A captured state (:mod:`foresight_world.world_state`) holds every pose, the clock and the noise
streams, but not all of pybullet's: physics that settles a released object goes on from the
simulation's contact caches and pair order, which depend on everything the world went through. A
world restored from poses alone therefore settles the next released object a little otherwise
(millimetres), and from there every draw may differ. A world built for the same run that
goes through the same calls in the same order is bit for bit the same, so :class:`RealityHistory`
keeps the calls that changed the engine since the run's beginning (a fresh build, or a restored
state file), each with its outcome, and :func:`replicate` makes another engine go through them.
It checks every outcome against the recorded one and raises :class:`ReplicaDiverged` at the
first that differs: a copy is exact or it is refused.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from foresight.geometry import Pose

from .reality import RealityEngine, build_world, reality_model
from .world_state import RealityState, RunIdentity, StateFileError, capture, restore

__all__ = [
    "ADVANCE",
    "FORMAT",
    "MOTIONS",
    "RealityHistory",
    "ReplicaDiverged",
    "copy_from_data",
    "copy_into",
    "copy_to_data",
    "outcome_of",
    "replicate",
]

FORMAT = "foresight-reality-copy/1"
"""The format tag of a stand-in's copy (its state now and its history): anything else is refused."""

ADVANCE = "advance"
"""The history entry of robot time that passed outside a motion (an observation's)."""

_Encode = Callable[[Sequence[Any]], list[Any]]
_Decode = Callable[[Sequence[Any]], list[Any]]


def _pose(data: Any) -> Pose:
    return Pose.from_data(data)


MOTIONS: dict[str, tuple[_Encode, _Decode]] = {
    "navigate": (lambda a: [a[0].to_data()], lambda d: [_pose(d[0])]),
    "move_torso": (lambda a: [float(a[0])], lambda d: [float(d[0])]),
    "look_at": (lambda a: [a[0].to_data()], lambda d: [_pose(d[0])]),
    "park_arm": (lambda a: [str(a[0])], lambda d: [str(d[0])]),
    "move_arm": (
        lambda a: [str(a[0]), [p.to_data() for p in a[1]]],
        lambda d: [str(d[0]), [_pose(p) for p in d[1]]],
    ),
    "set_gripper": (lambda a: [str(a[0]), float(a[1])], lambda d: [str(d[0]), float(d[1])]),
    "grip": (lambda a: [str(a[0]), float(a[1])], lambda d: [str(d[0]), float(d[1])]),
}
"""The engine methods that change the true world, with how their arguments become JSON and back."""


class ReplicaDiverged(RuntimeError):
    """A replayed call ended otherwise than it did in reality: the copy would not be exact."""


def outcome_of(error: BaseException | None) -> str:
    """A call's outcome as the history keeps it: ``ok`` or the exception's class name."""
    return "ok" if error is None else type(error).__name__


@dataclass
class RealityHistory:
    """The engine calls since a run's beginning: ``base`` (None: a fresh build of the run) and after it ``entries``.

    Each entry is ``[name, arguments, outcome]`` (JSON data; :data:`MOTIONS`, :data:`ADVANCE`).
    """

    base: RealityState | None = None
    entries: list[list[Any]] = field(default_factory=list)

    def call(self, reality: RealityEngine, name: str, *args: Any) -> Any:
        """Run ``reality``'s motion ``name`` on ``args``, keeping it and its outcome; returns what it returns."""
        encode, _ = MOTIONS[name]
        data = encode(args)
        try:
            result = getattr(reality, name)(*args)
        except Exception as error:  # every outcome is kept (a plan failure and a defect alike), then passed on
            self.entries.append([name, data, outcome_of(error)])
            raise
        self.entries.append([name, data, outcome_of(None)])
        return result

    def advance(self, reality: RealityEngine, seconds: float) -> None:
        """Let ``seconds`` of robot time pass on ``reality``'s clock, keeping it."""
        reality.clock.advance(seconds)
        self.entries.append([ADVANCE, [float(seconds)], outcome_of(None)])

    def to_data(self) -> dict[str, object]:
        """Plain data (JSON-able)."""
        return {"base": None if self.base is None else self.base.to_data(), "entries": [list(e) for e in self.entries]}

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> RealityHistory:
        """Inverse of :meth:`to_data`; raises :class:`StateFileError` for anything else."""
        try:
            base = None if data["base"] is None else RealityState.from_data(data["base"])
            entries: list[list[Any]] = [[str(e[0]), list(e[1]), str(e[2])] for e in data["entries"]]
        except (KeyError, TypeError, IndexError) as error:
            raise StateFileError(f"incomplete history: {type(error).__name__}: {error}") from error
        unknown = sorted({str(e[0]) for e in entries} - set(MOTIONS) - {ADVANCE})
        if unknown:
            raise StateFileError(f"the history names calls no engine has: {', '.join(unknown)}")
        return cls(base, entries)


def replicate(reality: RealityEngine, history: RealityHistory, start: int = 0) -> None:
    """Make ``reality`` go through ``history``'s entries from ``start`` on.

    ``reality`` must be where the history was at ``start``: for 0 an engine just built (or
    restarted) for the run, with ``history.base`` restored into it by the caller. Raises
    :class:`ReplicaDiverged` at the first entry whose outcome differs from the recorded one.
    """
    for index, (name, data, outcome) in enumerate(history.entries[start:], start):
        if name == ADVANCE:
            reality.clock.advance(float(data[0]))
            continue
        _, decode = MOTIONS[name]
        error: Exception | None = None
        try:
            getattr(reality, name)(*decode(data))
        except Exception as caught:  # compared with what reality's own call ended with
            error = caught
        if outcome_of(error) != outcome:
            raise ReplicaDiverged(
                f"entry {index} ({name}) ended {outcome_of(error)} in the copy, {outcome} in reality"
                + (f": {error}" if error is not None else "")
            )


def copy_to_data(state: RealityState, history: RealityHistory) -> dict[str, object]:
    """A stand-in's copy as plain data: its state now (``state``) and how it got there (``history``)."""
    return {"format": FORMAT, "state": state.to_data(), "history": history.to_data()}


def copy_from_data(data: Mapping[str, Any]) -> tuple[RealityState, RealityHistory]:
    """Inverse of :func:`copy_to_data`; raises :class:`StateFileError` for anything else."""
    if not isinstance(data, Mapping) or data.get("format") != FORMAT:
        raise StateFileError(
            f"not a {FORMAT} copy (format {data.get('format') if isinstance(data, Mapping) else None!r})"
        )
    try:
        return RealityState.from_data(data["state"]), RealityHistory.from_data(data["history"])
    except KeyError as error:
        raise StateFileError(f"incomplete copy: no {error}") from error


def _without_run_id(state: RealityState) -> dict[str, object]:
    data = state.to_data()
    data["identity"] = {k: v for k, v in state.identity.to_data().items() if k != "run_id"}
    return data


def copy_into(
    reality: RealityEngine,
    state: RealityState,
    history: RealityHistory,
    mirrored: tuple[RunIdentity, RealityHistory] | None = None,
) -> None:
    """Make ``reality`` an exact copy of the stand-in whose state is ``state`` after ``history``.

    ``mirrored`` is the run (its identity, run id included) and history ``reality`` was last made
    a copy of, when it has not moved since (None: it went elsewhere since, or never was a copy): if
    ``state`` is of that run and ``history`` goes on from it, only the entries after it are
    replayed. Otherwise ``reality`` restarts on a world built for ``state``'s run, with the
    history's base restored, and goes through every entry. Its clock, world and noise streams are
    then the copied stand-in's; :class:`ReplicaDiverged` says that an outcome or the final state
    came out otherwise (the engine is then in no state to use: copy again).
    """
    start = 0
    if (
        mirrored is not None
        and mirrored[0] == state.identity
        and mirrored[1].base == history.base
        and len(mirrored[1].entries) <= len(history.entries)
        and history.entries[: len(mirrored[1].entries)] == mirrored[1].entries
    ):
        start = len(mirrored[1].entries)
    else:
        i = state.identity
        model = reality_model(i.reality)
        world = build_world(i.scenario, i.seed, model, i.layout_seed)
        old = reality.world
        reality.restart(world, i.seed, model)
        old.close()
        if history.base is not None:
            restore(reality, history.base)
    replicate(reality, history, start)
    copied = capture(reality, state.identity, state.extra)
    if _without_run_id(copied) != _without_run_id(state):
        different = sorted(k for k, v in _without_run_id(copied).items() if _without_run_id(state).get(k) != v)
        raise ReplicaDiverged(f"the copy's state differs from the copied one in: {', '.join(different)}")
