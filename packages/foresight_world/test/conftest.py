"""Shared fixtures: worlds of the shipped scenarios (each test gets a fresh one, they are cheap)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from foresight_world.world import World


@pytest.fixture
def world() -> Iterator[World]:
    w = World("breakfast")
    yield w
    w.close()


@pytest.fixture
def empty_world() -> Iterator[World]:
    """The breakfast kitchen without its objects."""
    w = World("breakfast", objects=False)
    yield w
    w.close()
