"""The shipped Foxglove layout is the generated one and names only topics the viewer serves."""

from __future__ import annotations

import fnmatch
import json
import os
from pathlib import Path

from foresight_ros.channels import resolve
from foresight_ros.foxglove_layout import LAYOUT_TOPICS, layout, layout_json
from foresight_ros.live_view import VIEWED_TOPICS

ROOT = Path(os.environ.get("FORESIGHT_ROOT", Path(__file__).resolve().parents[3]))
SHIPPED = ROOT / "docs" / "foxglove" / "foresight.json"


def test_the_shipped_layout_is_the_generated_one() -> None:
    assert SHIPPED.read_text() == layout_json(), "regenerate: python -m foresight_ros.foxglove_layout " + str(SHIPPED)


def test_the_layout_has_a_3d_panel_a_status_plot_and_the_raw_tree() -> None:
    panels = layout()["configById"]
    kinds = sorted(panel_id.split("!")[0] for panel_id in panels)
    assert kinds == ["3D", "Plot", "RawMessages"]
    tree = json.dumps(layout()["layout"])
    assert all(panel_id in tree for panel_id in panels)  # every panel is placed


def test_every_layout_topic_is_served() -> None:
    for topic in LAYOUT_TOPICS:
        assert any(fnmatch.fnmatchcase(topic, resolve(pattern)) for pattern in VIEWED_TOPICS), topic
    shown = json.dumps(layout())
    for topic in LAYOUT_TOPICS:
        assert topic in shown
