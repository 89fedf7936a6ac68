"""Fixtures the foresight_ros unit tests share."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from spun import SpunContext  # tests/, on pytest's pythonpath


@pytest.fixture()
def spun() -> Iterator[SpunContext]:
    """Nodes spun in this process for one test, destroyed after it."""
    nodes = SpunContext()
    try:
        yield nodes
    finally:
        nodes.close()
