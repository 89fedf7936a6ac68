"""System test: an object type defined only in a scenario's YAML is transported by the real nodes."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from foresight_world.scenario import load_scenario, scenario_path
from system import RealChannelMonitor, running_system

pytestmark = pytest.mark.system

README = Path(__file__).resolve().parents[1] / "packages" / "foresight" / "README.md"


def test_the_readme_entry_is_the_one_this_test_uses() -> None:
    """The guide's `object_types` example is, entry for entry, the jam of breakfast_jam.yaml."""
    text = README.read_text()
    guide = text[text.index("## Add an object type") :]
    block = guide[guide.index("```yaml") + len("```yaml") : guide.index("```", guide.index("```yaml") + 7)]
    shown = yaml.safe_load(block)
    shipped = yaml.safe_load(scenario_path("breakfast_jam").read_text())
    assert shown["object_types"] == shipped["object_types"]
    assert shown["objects"][0] in shipped["objects"] and shown["targets"].items() <= shipped["targets"].items()
    assert "jam" in load_scenario("breakfast_jam").object_types


def test_a_yaml_only_type_is_transported_with_projection(tmp_path: Path) -> None:
    with running_system(tmp_path, workers=2, projection_runs=4, scenario="breakfast_jam") as (_, client):
        monitor = RealChannelMonitor(client)
        monitor.wait_for_publishers(projection_publishers=2)
        result = client.transport(object_type="jam", target_location="table")
        assert result.success, f"{result.failure_type}: {result.message}"
        assert len(result.projection) == 4 and any(r.chosen for r in result.projection)
        assert {kv.key for kv in result.parameters} >= {"arm", "grasp"}
        assert monitor.windows and monitor.during_projection() == []
        # The jam's derived grasps are the goal's grasps too: a grasp it lacks is refused.
        refused = client.transport(object_type="jam", target_location="table", grasp="top")
        assert refused.failure_type == "invalid-goal" and "left-side" in refused.message
