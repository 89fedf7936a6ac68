"""``task_tree render FILE --tree ID -o run.png``: a run's final world state as a picture, offscreen.

The scene comes from the recording (:mod:`foresight_ros.scene_recording`), the picture from
pybullet's TinyRenderer (:func:`foresight_world.scene_render.render_shapes`): no display needed.
"""

from __future__ import annotations

import argparse

from foresight.render import printable

from ..recording import RecordingError, read_recording
from ..scene_recording import run_scene
from .task_tree_live import warn_incomplete

__all__ = ["add_parser", "render"]


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """The ``render`` subcommand's arguments."""
    p = sub.add_parser("render", help="draw a run's final world state (robot, furniture, objects) as a PNG")
    p.add_argument("file")
    p.add_argument("--tree", help="tree id (default: the last real tree)")
    p.add_argument("-o", "--output", required=True, help="PNG file to write")
    p.add_argument("--size", type=int, nargs=2, default=(640, 480), metavar=("W", "H"), help="pixels")


def render(args: argparse.Namespace) -> int:
    """Write the picture; 1 (RecordingError) when the file has no scene of the tree."""
    # Imported here: pybullet prints a banner on import, and the other subcommands need none of it.
    from foresight_world.render import write_png
    from foresight_world.scene_render import render_shapes

    rec = read_recording(args.file, keep_messages=True)
    warn_incomplete(rec)
    real = [t for t in rec.tree_ids() if t.startswith("real")]
    tree_id = args.tree or (real[-1] if real else None)
    if tree_id is None:
        raise RecordingError(f"{args.file}: no real tree; name one with --tree")
    width, height = args.size
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise RecordingError(f"--size {width} {height}: each side 16..4096 pixels")
    write_png(args.output, render_shapes(run_scene(rec, tree_id), (width, height)))
    print(f"{args.output}: {printable(tree_id, 80)}")
    return 0
