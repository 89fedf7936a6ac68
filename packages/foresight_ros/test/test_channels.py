"""Channel names are relative, so a system moves into a namespace whole; what resolves them."""

from __future__ import annotations

import pytest
from foresight_ros import channels
from foresight_ros.channels import (
    CLOCK_TOPIC,
    NAMESPACED_REMAPS,
    PROJECTION_SCENE_PATTERN,
    REAL,
    REALITY_SCENE_TOPIC,
    any_namespace,
    normalized_namespace,
    project_service,
    resolve,
    ros_namespace,
)


def test_every_name_but_the_clock_and_transforms_is_relative() -> None:
    names = {k: v for k, v in vars(channels).items() if k.endswith(("_TOPIC", "_SERVICE", "_ACTION", "_PATTERN"))}
    assert len(names) >= 20
    absolute = {k for k, v in names.items() if v.startswith("/")}
    assert absolute == {"CLOCK_TOPIC", "TF_TOPIC", "TF_STATIC_TOPIC"}
    assert {source for source, _ in NAMESPACED_REMAPS} == {names[k] for k in absolute}
    assert not any(target.startswith("/") for _, target in NAMESPACED_REMAPS)
    assert REAL.motion_service("navigate") == "pr2/navigate" and project_service("w0") == "projection/w0/project"


@pytest.mark.parametrize(
    ("name", "namespace", "resolved"),
    [
        ("pr2/navigate", "/", "/pr2/navigate"),
        ("pr2/navigate", "", "/pr2/navigate"),
        ("pr2/navigate", "/robot1", "/robot1/pr2/navigate"),
        ("pr2/navigate", "robot1/", "/robot1/pr2/navigate"),
        ("pr2/navigate", "/a/b", "/a/b/pr2/navigate"),
        (PROJECTION_SCENE_PATTERN, "/robot1", "/robot1/projection/*/scene"),
        (CLOCK_TOPIC, "/robot1", "/clock"),  # absolute stays (the remap moves it, not the name)
    ],
)
def test_resolve(name: str, namespace: str, resolved: str) -> None:
    assert resolve(name, namespace) == resolved


def test_resolve_agrees_with_rclpy() -> None:
    import rclpy
    from rclpy.node import Node
    from spun import TEST_DOMAIN

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=TEST_DOMAIN)
    try:
        node = Node("resolver", namespace="/robot1", context=context, start_parameter_services=False)
        for name in ("pr2/navigate", REALITY_SCENE_TOPIC, "executive/transport"):
            assert node.resolve_topic_name(name) == resolve(name, node.get_namespace())
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_any_namespace_matches_recorded_topics() -> None:
    scene = any_namespace(REALITY_SCENE_TOPIC)
    assert scene.fullmatch("/reality/scene") and scene.fullmatch("/robot1/reality/scene")
    assert not scene.fullmatch("/reality/scene_debug") and not scene.fullmatch("reality/scene")
    ghosts = any_namespace(PROJECTION_SCENE_PATTERN)
    assert ghosts.fullmatch("/projection/w0/scene") and ghosts.fullmatch("/a/b/projection/w12/scene")
    assert not ghosts.fullmatch("/projection/scene") and not ghosts.fullmatch("/projection/w0/x/scene")


@pytest.mark.parametrize(
    ("args", "namespace"),
    [
        ([], ""),
        (["--workers", "2"], ""),
        (["--workers", "2", "--ros-args", "-r", "__ns:=/robot1"], "/robot1"),
        (["--ros-args", "--remap", "__ns:=/a", "-r", "__ns:=/b"], "/b"),  # rcl takes the last
        (["--ros-args", "-r", "__node:=x", "-p", "a:=1"], ""),
        (["-r", "__ns:=/robot1"], ""),  # not a ROS argument without --ros-args
        (["--ros-args", "-r", "__ns:=/robot1", "--", "-r", "__ns:=/robot2"], "/robot1"),
    ],
)
def test_ros_namespace(args: list[str], namespace: str) -> None:
    assert ros_namespace(args) == namespace


def test_normalized_namespace() -> None:
    assert [normalized_namespace(n) for n in ("", "/", "robot1", "/robot1/", "a/b")] == [
        "/",
        "/",
        "/robot1",
        "/robot1",
        "/a/b",
    ]
