"""Entity descriptions (designators): immutable, underspecified descriptions of actions,
objects and locations.

``an_action(type="transporting", object=an_object(type="spoon"), target=a_location(right_of="bowl-1"))``
describes an action; grounding yields an *augmented* copy (:meth:`Designator.augmented`) that
keeps a link (:attr:`Designator.parent`) to the description it came from. Property names are
kebab-case as in the paper (keyword ``right_of`` becomes ``right-of``); ``str()`` prints the
paper's form ``(an action (type transporting) ...)``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from .geometry import Pose
from .plain import PlainData, from_plain, to_plain

__all__ = ["Designator", "a_location", "an_action", "an_object", "normalize_key"]

_ARTICLES = {"action": "an action", "object": "an object", "location": "a location"}


def normalize_key(key: str) -> str:
    """Property names are kebab-case: ``robot_location`` → ``robot-location``."""
    return key.replace("_", "-")


def _freeze(value: Any) -> Any:
    if isinstance(value, list | tuple):
        return tuple(_freeze(v) for v in value)
    return value


class Designator:
    """An immutable description: a kind (``action``/``object``/``location``) and properties."""

    __slots__ = ("_kind", "_parent", "_plain", "_props")
    is_designator = True

    def __init__(self, kind: str, properties: Mapping[str, Any], parent: Designator | None = None) -> None:
        if kind not in _ARTICLES:
            raise ValueError(f"unknown designator kind {kind!r}")
        self._kind = kind
        self._props: dict[str, Any] = {normalize_key(k): _freeze(v) for k, v in properties.items() if v is not None}
        self._parent = parent
        self._plain: dict[str, PlainData] | None = None

    @property
    def kind(self) -> str:
        """``action``, ``object`` or ``location``."""
        return self._kind

    @property
    def type(self) -> str | None:
        """The ``type`` property (action type or object type), if given."""
        value = self._props.get("type")
        return None if value is None else str(value)

    @property
    def parent(self) -> Designator | None:
        """The description this one was grounded (augmented) from."""
        return self._parent

    @property
    def origin(self) -> Designator:
        """The first description of the grounding chain."""
        d = self
        while d._parent is not None:
            d = d._parent
        return d

    @property
    def properties(self) -> dict[str, Any]:
        """A copy of the properties."""
        return dict(self._props)

    def get(self, key: str, default: Any = None) -> Any:
        """Property ``key`` (snake or kebab case) or ``default``."""
        return self._props.get(normalize_key(key), default)

    def __getitem__(self, key: str) -> Any:
        return self._props[normalize_key(key)]

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and normalize_key(key) in self._props

    def __iter__(self) -> Iterator[str]:
        return iter(self._props)

    def augmented(self, properties: Mapping[str, Any] | None = None, **more: Any) -> Designator:
        """A copy with properties added or replaced, linked to ``self`` as its parent."""
        merged = dict(self._props)
        for k, v in {**(properties or {}), **more}.items():
            merged[normalize_key(k)] = v
        return Designator(self._kind, merged, parent=self)

    def without(self, *keys: str) -> Designator:
        """A new, unlinked description without ``keys`` (e.g. dropping constraints)."""
        drop = {normalize_key(k) for k in keys}
        return Designator(self._kind, {k: v for k, v in self._props.items() if k not in drop})

    def to_data(self) -> dict[str, PlainData]:
        """Plain data ``{"kind": ..., "properties": {...}}`` (the parent link is not included)."""
        if self._plain is None:
            self._plain = {"kind": self._kind, "properties": {k: to_plain(v) for k, v in self._props.items()}}
        return self._plain

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> Designator:
        """Inverse of :meth:`to_data`."""
        props = {str(k): from_plain(v, cls.from_data) for k, v in dict(data["properties"]).items()}
        return cls(str(data["kind"]), props)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Designator):
            return NotImplemented
        return self._kind == other._kind and self._props == other._props

    __hash__ = None  # type: ignore[assignment]

    def __str__(self) -> str:
        inner = " ".join(f"({k} {_format(v)})" for k, v in self._props.items())
        return f"({_ARTICLES[self._kind]}{' ' + inner if inner else ''})"

    def __repr__(self) -> str:
        return f"Designator({self!s})"


def _format(value: Any) -> str:
    if isinstance(value, Designator):
        return str(value)
    if isinstance(value, Pose):
        x, y, z = value.position
        return f"pose({x:.3f} {y:.3f} {z:.3f} yaw {value.yaw:.2f})"
    if isinstance(value, tuple):
        return " ".join(_format(v) for v in value)
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)


def an_action(**properties: Any) -> Designator:
    """An action description, e.g. ``an_action(type="fetching", object=an_object(type="cup"))``."""
    return Designator("action", properties)


def an_object(**properties: Any) -> Designator:
    """An object description, e.g. ``an_object(type="spoon")``."""
    return Designator("object", properties)


def a_location(**properties: Any) -> Designator:
    """A location description, e.g. ``a_location(right_of="bowl-1")`` or ``a_location(pose=p)``."""
    return Designator("location", properties)
