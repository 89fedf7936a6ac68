"""Reading a scenario's YAML file safely: one document of plain data within size, nesting and alias limits."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .scenario_checks import ScenarioError, show

__all__ = ["MAX_ALIASES", "MAX_FILE_BYTES", "MAX_NESTING", "read_yaml"]

MAX_FILE_BYTES = 1024 * 1024
"""Largest scenario file read (the shipped ones are about 4 KB)."""
MAX_NESTING = 32
"""Deepest YAML nesting accepted (the schema needs fewer than 8 levels)."""
MAX_ALIASES = 32
"""Most YAML aliases (``*name``) in one file: enough to reuse a colour, too few for billion laughs."""


class _LimitedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with limits on nesting and aliases, refusing duplicate keys."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        """Compose one node, counting aliases and nesting (the composer recurses)."""
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
                raise ScenarioError(f"line {line}: more than {MAX_ALIASES} aliases")
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
                raise ScenarioError(f"line {line}: nested deeper than {MAX_NESTING} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        """A mapping; a key given twice is an error (YAML would keep the last silently)."""
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = self.construct_object(key_node, deep=False)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:
                    continue  # unhashable: the base class reports it
                if duplicate:
                    line = key_node.start_mark.line + 1
                    raise ScenarioError(f"line {line}: key {show(key)} given twice")
        return super().construct_mapping(node, deep=deep)


def _yaml_error(e: yaml.YAMLError) -> str:
    """One line for a YAML error: what and where."""
    if isinstance(e, yaml.MarkedYAMLError):
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        what = " ".join(part for part in (e.context, e.problem) if part)
        return f"{where}{what}"
    return " ".join(str(e).split())


def read_yaml(path: Path) -> Any:
    """The single YAML document of ``path`` as plain data, within the limits (ScenarioError if not)."""
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ScenarioError(f"cannot read: {e.strerror or e}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ScenarioError(f"larger than {MAX_FILE_BYTES} bytes")
    try:
        decoded = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(f"not UTF-8 text (byte {e.start})") from None
    loader: _LimitedLoader | None = None
    try:
        loader = _LimitedLoader(decoded)  # its reader already refuses control characters
        return loader.get_single_data()
    except yaml.YAMLError as e:
        raise ScenarioError(f"YAML: {_yaml_error(e)}") from None
    except RecursionError:  # not reached with MAX_NESTING; a last guard for the constructor
        raise ScenarioError(f"nested deeper than {MAX_NESTING} levels") from None
    finally:
        if loader is not None:
            loader.dispose()
