"""The Foxglove layout shipped in ``docs/foxglove/foresight.json``, built from the viewer's topics.

Three panels, in the JSON the Foxglove app exports and imports ("Import from file..." in the
layout menu): a 3D panel in frame ``map`` with the scenes of reality, belief and the projection
workers; a plot of the root tasks' status over time (0 created, 1 running, 2 succeeded,
3 failed, 4 evaporated); the raw latched task-tree snapshot. The file is this module's output
(``python -m foresight_ros.foxglove_layout docs/foxglove/foresight.json``); a test keeps the two
equal and every topic named here one that the viewer serves.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .channels import (
    BELIEF_SCENE_TOPIC,
    PROJECTION_TASK_TREE_TOPIC,
    REALITY_SCENE_TOPIC,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    projection_scene_topic,
    resolve,
)

__all__ = ["LAYOUT_TOPICS", "SCENE_PANEL_TOPICS", "layout", "layout_json", "main"]

SCENE_PANEL_TOPICS: tuple[str, ...] = tuple(
    resolve(t)  # the full names a viewer in the root namespace serves
    for t in (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC, projection_scene_topic("w0"), projection_scene_topic("w1"))
)
"""Scene topics the 3D panel shows at first (further workers' scenes are ticked in the panel)."""

_THREE_D = "3D!foresight"
_PLOT = "Plot!taskstatus"
_RAW = "RawMessages!tasktree"

# Root tasks only: events whose parent_path is empty (one line per transporting task).
_STATUS_SERIES = (
    (f'{resolve(TASK_TREE_TOPIC)}{{parent_path==""}}.status', "real root task status", "#4e98e2"),
    (f'{resolve(PROJECTION_TASK_TREE_TOPIC)}{{parent_path==""}}.status', "projected run status", "#f5774d"),
)

LAYOUT_TOPICS: tuple[str, ...] = (
    *SCENE_PANEL_TOPICS,
    resolve(TASK_TREE_TOPIC),
    resolve(PROJECTION_TASK_TREE_TOPIC),
    resolve(TASK_TREE_SNAPSHOT_TOPIC),
)
"""Every topic the layout names."""


def _three_d(scene_topics: Sequence[str]) -> dict[str, Any]:
    return {
        "cameraState": {
            "perspective": True,
            "distance": 9.0,
            "phi": 50.0,
            "thetaOffset": 45.0,
            "target": [1.5, 1.5, 0.0],
            "targetOffset": [0.0, 0.0, 0.0],
            "targetOrientation": [0.0, 0.0, 0.0, 1.0],
            "fovy": 45,
            "near": 0.5,
            "far": 5000,
        },
        "followMode": "follow-none",
        "followTf": "map",
        "scene": {},
        "transforms": {},
        "topics": {topic: {"visible": True} for topic in scene_topics},
        "layers": {
            "grid": {"layerId": "foxglove.Grid", "instanceId": "grid", "frameId": "map", "size": 10, "divisions": 20}
        },
        "publish": {"type": "point"},
        "imageMode": {},
    }


def _plot() -> dict[str, Any]:
    return {
        "title": "task status (0 created, 1 running, 2 succeeded, 3 failed, 4 evaporated)",
        "paths": [
            {"value": path, "label": label, "color": color, "enabled": True, "timestampMethod": "receiveTime"}
            for path, label, color in _STATUS_SERIES
        ],
        "minYValue": -0.5,
        "maxYValue": 4.5,
        "showLegend": True,
        "isSynced": True,
    }


def _raw() -> dict[str, Any]:
    return {
        "topicPath": resolve(TASK_TREE_SNAPSHOT_TOPIC),
        "diffEnabled": False,
        "diffMethod": "custom",
        "diffTopicPath": "",
        "showFullMessageForDiff": False,
        "expansion": "none",
    }


def layout(scene_topics: Sequence[str] = SCENE_PANEL_TOPICS) -> dict[str, Any]:
    """The layout as the Foxglove app's JSON: 3D left, task status plot and raw task tree right."""
    return {
        "configById": {_THREE_D: _three_d(scene_topics), _PLOT: _plot(), _RAW: _raw()},
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {
            "direction": "row",
            "first": _THREE_D,
            "second": {"direction": "column", "first": _PLOT, "second": _RAW, "splitPercentage": 40},
            "splitPercentage": 60,
        },
    }


def layout_json() -> str:
    """:func:`layout` as the text of ``docs/foxglove/foresight.json``."""
    return json.dumps(layout(), indent=2) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Write the layout to the file given (or print it)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args:
        Path(args[0]).write_text(layout_json())
    else:
        sys.stdout.write(layout_json())
    return 0


if __name__ == "__main__":
    sys.exit(main())
