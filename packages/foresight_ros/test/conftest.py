"""Fixtures the foresight_ros unit tests share."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from foresight_ros.dds import dds_environment
from foresight_ros.launcher import NodeSet, executable
from spun import TEST_DOMAIN, SpunContext  # tests/, on pytest's pythonpath


@pytest.fixture()
def spun() -> Iterator[SpunContext]:
    """Nodes spun in this process for one test, destroyed after it."""
    nodes = SpunContext()
    try:
        yield nodes
    finally:
        nodes.close()


@pytest.fixture()
def nodes(tmp_path: Path) -> Iterator[NodeSet]:
    """Node processes of a test, stopped (SIGINT, SIGKILL after 5 s) whatever happens."""
    try:
        executable("pr2_motion")
    except Exception as error:  # not built
        pytest.skip(str(error))
    env = dds_environment({**os.environ, "ROS_DOMAIN_ID": str(TEST_DOMAIN)})
    node_set = NodeSet(tmp_path / "logs", env)
    with node_set.running():
        yield node_set
