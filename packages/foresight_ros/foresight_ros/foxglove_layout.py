"""The Foxglove layout shipped in ``docs/foxglove/foresight.json``, built from the viewer's topics.

Three panels, in the JSON the Foxglove app exports and imports ("Import from file..." in the
layout menu): a 3D panel in frame ``map`` with the PR2's URDF (a URDF layer reading
``/pr2/robot_description``, its links placed by ``/tf`` and ``/tf_static``), the scenes of
reality and belief and the ghosts of the projection workers; a plot of the root tasks' status
over time (0 created, 1 running, 2 succeeded, 3 failed, 4 evaporated); the raw latched
task-tree snapshot. Foxglove's 3D panel names its topics one by one (no patterns) and shows a
topic it does not name only once ticked, so the layout names the ghost topics of workers
``w0`` … ``w<n-1>`` (the names the launch gives them): :data:`LAYOUT_WORKERS` in the shipped
file, any other number with ``--workers N``. The file is this module's output (``python -m
foresight_ros.foxglove_layout docs/foxglove/foresight.json``); a test keeps the two equal and
every topic named here one that the viewer serves.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .channels import (
    BELIEF_SCENE_TOPIC,
    PROJECTION_TASK_TREE_TOPIC,
    REALITY_SCENE_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    TASK_TREE_SNAPSHOT_TOPIC,
    TASK_TREE_TOPIC,
    projection_scene_topic,
    resolve,
)

__all__ = ["LAYOUT_TOPICS", "LAYOUT_WORKERS", "SCENE_PANEL_TOPICS", "layout", "layout_json", "main", "scene_topics"]

LAYOUT_WORKERS = 8
"""Workers whose ghosts the shipped layout shows (``w0`` … ``w7``; a worker that is not there is no harm)."""


def scene_topics(workers: int = LAYOUT_WORKERS) -> tuple[str, ...]:
    """The scene topics the 3D panel shows: reality, belief and ``workers`` workers' ghosts (root namespace)."""
    names = (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC, *(projection_scene_topic(f"w{i}") for i in range(workers)))
    return tuple(resolve(t) for t in names)  # the full names a viewer in the root namespace serves


SCENE_PANEL_TOPICS: tuple[str, ...] = scene_topics()
"""Scene topics the 3D panel of the shipped layout shows."""
URDF_TOPIC = resolve(ROBOT_DESCRIPTION_TOPIC)
"""The URDF layer's source (``std_msgs/String``, latched)."""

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
    URDF_TOPIC,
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
            "grid": {"layerId": "foxglove.Grid", "instanceId": "grid", "frameId": "map", "size": 10, "divisions": 20},
            "pr2-urdf": _urdf_layer(),
        },
        "publish": {"type": "point"},
        "imageMode": {},
    }


def _urdf_layer() -> dict[str, Any]:
    """The robot model from its topic, each link where the transforms put it (the SDK's URDF layer keys)."""
    return {
        "visible": True,
        "instanceId": "pr2-urdf",
        "layerId": "foxglove.Urdf",
        "label": f"PR2 ({URDF_TOPIC}, placed by /tf)",
        "order": 2,
        "sourceType": "topic",
        "topic": URDF_TOPIC,
        "framePrefix": "",
        "controlMode": "transforms",
        "displayMode": "auto",
        "fallbackColor": "#b0b8c8",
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


def layout(workers: int = LAYOUT_WORKERS) -> dict[str, Any]:
    """The layout as the Foxglove app's JSON: 3D left, task status plot and raw task tree right."""
    return {
        "configById": {_THREE_D: _three_d(scene_topics(workers)), _PLOT: _plot(), _RAW: _raw()},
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


def layout_json(workers: int = LAYOUT_WORKERS) -> str:
    """:func:`layout` as the text of ``docs/foxglove/foresight.json`` (the default ``workers``)."""
    return json.dumps(layout(workers), indent=2) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Write the layout to the file given (or print it)."""
    parser = argparse.ArgumentParser(prog="foxglove_layout", description="Write the Foxglove layout.")
    parser.add_argument("file", nargs="?", type=Path, help="where to write it (default: print)")
    parser.add_argument(
        "--workers", type=int, default=LAYOUT_WORKERS, help=f"workers whose ghosts it shows (default {LAYOUT_WORKERS})"
    )
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    if args.workers < 1:
        parser.error(f"--workers must be at least 1, not {args.workers}")
    if args.file is not None:
        args.file.write_text(layout_json(args.workers))
    else:
        sys.stdout.write(layout_json(args.workers))
    return 0


if __name__ == "__main__":
    sys.exit(main())
