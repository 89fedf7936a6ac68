"""Render docs/world_overview.png and docs/world_camera.png (the breakfast scene from above and from the robot)."""

from __future__ import annotations

import sys
from pathlib import Path

from foresight.geometry import Pose
from foresight_world.projection import ProjectionEngine
from foresight_world.render import camera_image, overview_image, write_png
from foresight_world.world import World


def main(out: Path) -> None:
    world = World("breakfast")
    engine = ProjectionEngine(world)
    engine.navigate(Pose.from_xy_yaw(1.25, 2.55, 1.75))
    engine.move_torso(0.3)
    engine.look_at(Pose((1.0, 3.6, 0.95)))
    out.mkdir(parents=True, exist_ok=True)
    write_png(out / "world_overview.png", overview_image(world, (480, 360)))
    write_png(out / "world_camera.png", camera_image(world, (320, 240)))
    world.close()


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[3] / "docs")
