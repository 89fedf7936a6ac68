"""``task_tree play`` and ``task_tree watch``: the commands that talk to ROS (rclpy is imported by them only)."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from typing import Any

from foresight.render import printable, render_tree

from ..recording import (
    Recording,
    RecordingError,
    build_tree,
    message_class,
    playback_schedule,
    qos_from_yaml,
    read_recording,
)

__all__ = ["UsageError", "play", "warn_incomplete", "watch"]


class UsageError(Exception):
    """A usage error found after parsing (exit code 2)."""


def warn_incomplete(rec: Recording) -> None:
    """Say on stderr that ``rec`` is unfinished (and how to repair it) and which trees it sets aside."""
    if not rec.complete:
        fix = (
            f"`task_tree repair {printable(str(rec.bag))}` completes the bag for rosbag2 and rosbags"
            if rec.bag is not None
            else "`task_tree repair` makes it a complete MCAP file"
        )
        print(
            f"note: {printable(str(rec.path))} is not finished ({rec.error}); showing its complete records ({fix})",
            file=sys.stderr,
        )
    for reason in rec.unreadable.values():
        print(f"note: {printable(str(rec.path))}: left out {printable(reason, 400)}", file=sys.stderr)


def play(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    rec = read_recording(args.file, keep_messages=True)
    warn_incomplete(rec)
    if args.rate <= 0:
        raise UsageError("--rate must be positive")
    topics = [t for t in rec.topics if args.topics is None or t in args.topics]
    unknown = sorted(set(args.topics or []) - set(rec.topics))
    if unknown:
        raise RecordingError(f"{args.file}: topics not in the file: {', '.join(unknown)}")
    rclpy.init()
    try:
        node = rclpy.create_node("task_tree_play")
        publishers = {}
        for t in topics:
            try:
                msg_type = message_class(rec.topics[t].type_name)
                qos = qos_from_yaml(rec.topics[t].metadata.get("offered_qos_profiles", ""))
            except RecordingError as e:
                raise RecordingError(f"{args.file}: topic {printable(t, 80)}: {e}") from None
            publishers[t] = node.create_publisher(msg_type, t, qos)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + args.wait
        while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in publishers.values()):
            executor.spin_once(timeout_sec=0.05)
        start = time.monotonic()
        count = 0
        for offset, topic, data in playback_schedule(rec, args.rate, topics):
            delay = start + offset - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            publishers[topic].publish(data)
            count += 1
        executor.spin_once(timeout_sec=0.2)  # let reliable writers hand the last samples over
        print(f"played {count} messages on {len(topics)} topics in {time.monotonic() - start:.2f}s", file=sys.stderr)
        node.destroy_node()
    except KeyboardInterrupt:
        pass
    finally:
        rclpy.try_shutdown()
    return 0


def watch(args: argparse.Namespace) -> int:
    import rclpy
    from foresight_interfaces.msg import TaskTreeEvent
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from ..conversions import event_from_msg
    from ..task_tree_publisher import TASK_TREE_QOS

    events: dict[str, list[dict[str, Any]]] = {}
    lock = threading.Lock()
    changed: set[str] = set()

    def on_event(msg: Any) -> None:
        event = event_from_msg(msg)
        with lock:
            events.setdefault(event["tree_id"], []).append(event)
            changed.add(event["tree_id"])

    clear = sys.stdout.isatty()
    rclpy.init()
    try:
        node = rclpy.create_node("task_tree_watch")
        node.create_subscription(TaskTreeEvent, args.topic, on_event, TASK_TREE_QOS)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        print(f"watching {args.topic} (Ctrl-C to stop)", flush=True)
        stop = time.monotonic() + args.duration if args.duration > 0 else float("inf")
        next_draw = 0.0
        while time.monotonic() < stop:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() < next_draw:
                continue
            with lock:
                dirty = sorted(changed)
                changed.clear()
                snapshot = {t: sorted(events[t], key=lambda e: int(e["sequence"])) for t in dirty}
            for tree_id, tree_events in snapshot.items():
                try:
                    tree = build_tree(tree_id, tree_events)
                except RecordingError as e:
                    print(f"task_tree: {args.topic}: {e}", file=sys.stderr)
                    continue
                if clear:
                    print("\033[2J\033[H", end="")
                print(f"── {printable(tree_id, 80)} ({len(tree_events)} events) ──")
                print(render_tree(tree, parameters=not args.no_parameters), flush=True)
            next_draw = time.monotonic() + args.period
        node.destroy_node()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0
