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


def test_the_3d_panel_shows_the_urdf_placed_by_the_transforms() -> None:
    """The URDF layer reads the robot description topic; its keys are the Foxglove SDK's own for that layer."""
    import foxglove.layouts as fl

    three_d = layout()["configById"]["3D!foresight"]
    (urdf,) = [layer for layer in three_d["layers"].values() if layer["layerId"] == "foxglove.Urdf"]
    assert (urdf["sourceType"], urdf["topic"], urdf["controlMode"]) == ("topic", "/pr2/robot_description", "transforms")
    sdk = fl.BaseRendererUrdfLayerSettings(
        visible=True,
        instance_id=urdf["instanceId"],
        label=urdf["label"],
        order=urdf["order"],
        source_type="topic",
        topic=urdf["topic"],
        frame_prefix="",
        control_mode="transforms",
        display_mode="auto",
        fallback_color=urdf["fallbackColor"],
    )
    assert json.loads(sdk.to_json()) == urdf
    assert three_d["followTf"] == "map"


def test_the_layout_shows_the_ghosts_of_as_many_workers_as_asked(tmp_path: Path, capsys) -> None:
    from foresight_ros.foxglove_layout import LAYOUT_WORKERS, main

    def ghosts(shown: dict) -> set[str]:
        return {t for t in shown["configById"]["3D!foresight"]["topics"] if t.startswith("/projection/")}

    assert ghosts(layout()) == {f"/projection/w{i}/scene" for i in range(LAYOUT_WORKERS)}
    assert main(["--workers", "12", str(tmp_path / "twelve.json")]) == 0
    assert ghosts(json.loads((tmp_path / "twelve.json").read_text())) == {f"/projection/w{i}/scene" for i in range(12)}
    assert main([]) == 0 and capsys.readouterr().out == layout_json()
