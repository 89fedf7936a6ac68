"""Shared fixtures: a fake kitchen context and a recorded transport tree."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from foresight.context import PlanContext
from foresight.designators import Designator, an_object
from foresight.testing import FakeProcessModules, make_fake_context


@pytest.fixture
def fake() -> tuple[PlanContext, FakeProcessModules]:
    return make_fake_context(seed=3, candidate_order="fixed")


def _described(pm: FakeProcessModules, name: str = "cup-1") -> Designator:
    """An object's description as searching would return it (true pose)."""
    otype, pose = pm.world.objects[name]
    return an_object(type=otype, name=name, location=pose)


@pytest.fixture
def cup() -> Callable[..., Designator]:
    return _described
