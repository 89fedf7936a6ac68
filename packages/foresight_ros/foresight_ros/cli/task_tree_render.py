"""``task_tree render FILE --tree ID -o run.png``: a run's final world state as a picture, offscreen.

The scene comes from the recording (:mod:`foresight_ros.scene_recording`), the picture from
pybullet's TinyRenderer seen from straight above, with a title (the tree, its objects, status and
duration), a legend of the marker namespaces, the scene's text labels, map axes in metres and a
scale bar (:mod:`foresight_ros.scene_picture`): no display needed.
"""

from __future__ import annotations

import argparse

from foresight.render import printable

from ..recording import Recording, RecordingError, read_recording
from ..scene_recording import run_scene
from .task_tree_list import summarize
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
    from ..scene_picture import write_scene_png

    rec = read_recording(args.file, keep_messages=True)
    warn_incomplete(rec)
    real = [t for t in rec.tree_ids() if t.startswith("real")]
    tree_id = args.tree or (real[-1] if real else None)
    if tree_id is None:
        raise RecordingError(f"{args.file}: no real tree; name one with --tree")
    width, height = args.size
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise RecordingError(f"--size {width} {height}: each side 16..4096 pixels")
    title, subtitle = _titles(rec, tree_id)
    write_scene_png(args.output, run_scene(rec, tree_id), (width, height), title, subtitle)
    print(f"{args.output}: {printable(tree_id, 80)}")
    return 0


def _titles(rec: Recording, tree_id: str) -> tuple[str, str]:
    """The picture's title (which run, which objects) and subtitle (status, duration, recording)."""
    summary = summarize(rec.tree(tree_id))
    objects = ", ".join(dict.fromkeys(r.object_type for r in summary.roots if r.object_type)) or "no object"
    what = "projected run, its last key frame" if tree_id.startswith("projection") else "final world state"
    span = "" if summary.span is None else f", {summary.span:.1f} s"
    source = rec.bag if rec.bag is not None else rec.path
    title = f"{printable(tree_id, 60)}: {what} ({printable(objects, 80)})"
    return title, f"{summary.status}{span}; from {printable(source.name, 60)}; seen from above, map frame"
