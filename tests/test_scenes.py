"""Scene topics (issue 15): what each scene shows during a projected transport, checked against its truth.

- ``/reality/scene``: the robot's boxes at the forward kinematics (pybullet's, not the scene
  module's) of the published ``/pr2/joint_states`` at the true base, within 1 mm; the objects
  where ``/reality/ground_truth`` has them;
- ``/executive/belief_scene``: the objects where the executive believed them when it projected
  (the belief each projected run starts from), with their uncertainty;
- ``/projection/<w>/scene``: one ghost run per projected run, coloured and labelled by its
  outcome; ghosts nowhere else, and every topic a projection worker publishes is under /projection.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from foresight.geometry import Pose
from foresight_interfaces.action import Transport
from foresight_interfaces.msg import BeliefState
from foresight_ros.channels import (
    BELIEF_SCENE_TOPIC,
    REALITY_SCENE_TOPIC,
    ROBOT_DESCRIPTION_TOPIC,
    projection_scene_topic,
    resolve,
)
from foresight_ros.conversions import belief_from_msg
from foresight_ros.scene_markers import SCENE_QOS
from foresight_world import pr2
from foresight_world.robot_model import load_robot_model
from foresight_world.scene import FAILURE_COLOR, SUCCESS_COLOR
from foresight_world.world import World
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from system import Client, running_system, wait_until
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.system

WORKERS = ("w0", "w1")
PACE = 4.0
"""The robot at 4× its real speed while the scenes are watched (see the ``watched`` fixture)."""
MM = 1e-3
_HISTORY = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class SceneWatcher:
    """Keeps every message of the scene topics and their truth, in arrival order."""

    def __init__(self, client: Client) -> None:
        self.lock = threading.Lock()
        self.messages: dict[str, list[Any]] = {}
        node = client.node
        topics: dict[str, tuple[type, QoSProfile]] = {
            REALITY_SCENE_TOPIC: (MarkerArray, _HISTORY),
            BELIEF_SCENE_TOPIC: (MarkerArray, _HISTORY),
            **{projection_scene_topic(w): (MarkerArray, _HISTORY) for w in WORKERS},
            "/pr2/joint_states": (JointState, QoSProfile(depth=200)),
            "/reality/ground_truth": (BeliefState, _HISTORY),
            ROBOT_DESCRIPTION_TOPIC: (String, SCENE_QOS),
        }
        for topic, (msg_type, qos) in topics.items():
            self.messages[topic] = []
            node.create_subscription(msg_type, topic, lambda m, t=topic: self._store(t, m), qos)

    def _store(self, topic: str, msg: Any) -> None:
        with self.lock:
            self.messages[topic].append(msg)

    def __getitem__(self, topic: str) -> list[Any]:
        with self.lock:
            return list(self.messages[topic])


@pytest.fixture(scope="module")
def watched(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Transport.Result, SceneWatcher, Any]]:
    """The cup transported with 4 projection runs on 2 workers (the default, noisy reality), all scenes watched.

    The system is stopped before the tests look at what was seen, so they may start nodes of their own.
    """
    # Paced: the belief scene is checked for changes every 0.25 s (scenes.BELIEF_CHECK_PERIOD),
    # and unpaced the belief the projection starts from can be replaced by fetching's re-perception
    # within one period, so no scene ever shows it.
    log_dir = tmp_path_factory.mktemp("scenes")
    with running_system(log_dir, workers=len(WORKERS), projection_runs=4, seed=0, real_time_factor=PACE) as (
        _,
        client,
    ):
        watcher = SceneWatcher(client)
        assert wait_until(lambda: watcher[REALITY_SCENE_TOPIC] and watcher[ROBOT_DESCRIPTION_TOPIC], 20.0)
        result = client.transport(object_type="cup", target_location="table")
        assert result.success and len(result.projection) == 4, result.message
        ghosts = lambda: sum(len(ghost_runs(watcher, w)) for w in WORKERS)  # noqa: E731
        assert wait_until(lambda: ghosts() >= len(result.projection), 10.0), "ghost runs missing"
        time.sleep(1.0)  # the last state after the last motion
        graph = {
            name: client.node.get_publisher_names_and_types_by_node(name, "/")
            for name, ns in client.node.get_node_names_and_namespaces()
            if name.startswith("projection_world")
        }
        topics = dict(client.node.get_topic_names_and_types())
        # Published on change only: while nothing moves, no scene is sent.
        before = {t: len(watcher[t]) for t in (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC)}
        time.sleep(1.5)
        idle = {t: len(watcher[t]) - n for t, n in before.items()}
    yield result, watcher, (graph, topics, idle)


def ghost_runs(watcher: SceneWatcher, worker: str) -> list[MarkerArray]:
    """The messages of ``worker``'s scene that show a run (not those that only clear: a new goal)."""
    return [msg for msg in watcher[projection_scene_topic(worker)] if _shapes(msg)]


def _shapes(msg: MarkerArray, ns: str | None = None) -> list[Marker]:
    return [m for m in msg.markers if m.action == Marker.ADD and (ns is None or m.ns == ns)]


def _pose(m: Marker) -> Pose:
    p, q = m.pose.position, m.pose.orientation
    return Pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))


def _same(a: Pose, b: Pose, tol: float = MM) -> bool:
    """Within ``tol`` m, and the orientations within 1 mm over a metre (the same rotation up to sign)."""
    dot = abs(sum(x * y for x, y in zip(a.orientation, b.orientation, strict=True)))
    return a.distance_to(b) < tol and 2.0 * math.acos(min(1.0, dot)) < tol


def test_robot_description_and_joint_names_are_the_urdf(watched) -> None:
    _, watcher, _ = watched
    (description,) = watcher[ROBOT_DESCRIPTION_TOPIC]
    assert description.data == pr2.URDF_PATH.read_text()
    names = set(watcher["/pr2/joint_states"][-1].name)
    assert names == set(load_robot_model().movable_joints)
    assert "l_gripper_joint" not in names and "l_gripper_l_finger_joint" in names


def test_reality_scene_robot_is_the_forward_kinematics_of_the_joint_states(watched) -> None:
    _, watcher, _ = watched
    scene = watcher[REALITY_SCENE_TOPIC][-1]
    joints = watcher["/pr2/joint_states"][-1]
    truth = belief_from_msg(watcher["/reality/ground_truth"][-1])
    robot = _shapes(scene, "robot")
    boxes = load_robot_model().boxes
    assert len(robot) == len(boxes)
    world = World("breakfast", objects=False)  # pybullet's forward kinematics, independent of the scene module's
    try:
        world.set_base_pose(truth.robot_pose)
        world.set_joint_positions(pr2.model_joint_positions(dict(zip(joints.name, joints.position, strict=True))))
        for marker, box in zip(robot, boxes, strict=True):
            expected = world.link_pose(box.link).compose(Pose(box.origin))
            assert _same(_pose(marker), expected), box.link
            assert (marker.scale.x, marker.scale.y, marker.scale.z) == pytest.approx(box.size)
    finally:
        world.close()
    # The arm really moved during the transport: the first scene's arm is elsewhere.
    first = _shapes(watcher[REALITY_SCENE_TOPIC][0], "robot")
    assert any(not _same(_pose(a), _pose(b)) for a, b in zip(first, robot, strict=True))


def test_reality_scene_objects_are_where_reality_has_them(watched) -> None:
    _, watcher, _ = watched
    for scene, truth_msg in ((watcher[REALITY_SCENE_TOPIC][0], None), (watcher[REALITY_SCENE_TOPIC][-1], -1)):
        truth = belief_from_msg(watcher["/reality/ground_truth"][0 if truth_msg is None else -1])
        objects = _shapes(scene, "objects")
        assert len(objects) == len(truth.objects)
        for marker, obj in zip(objects, truth.objects.values(), strict=True):
            assert _same(_pose(marker), obj.pose), obj.name
    # Published on change only: one scene per state the robot was in, none while nothing moves.
    count = len(watcher[REALITY_SCENE_TOPIC])
    assert count <= len(watcher["/pr2/joint_states"]) + 1  # + the latched scene from before the client joined
    assert watched[2][2] == {REALITY_SCENE_TOPIC: 0, BELIEF_SCENE_TOPIC: 0}


def _first_ghost_objects(watcher: SceneWatcher) -> list[list[Pose]]:
    """For each ghost run, the cup pose of its first key frame (the belief the run started from)."""
    out = []
    for w in WORKERS:
        for msg in ghost_runs(watcher, w):
            cylinders = [m for m in _shapes(msg) if m.type == Marker.CYLINDER and m.scale.z == pytest.approx(0.1)]
            out.append([_pose(m) for m in cylinders[:1]])
    return out


def test_belief_scene_shows_the_believed_objects_with_uncertainty(watched) -> None:
    _, watcher, _ = watched
    projected_from = {
        (round(p.position[0], 4), round(p.position[1], 4)) for poses in _first_ghost_objects(watcher) for p in poses
    }
    assert len(projected_from) == 1, "every run of one projection starts from the same believed cup"
    believed = None
    for msg in watcher[BELIEF_SCENE_TOPIC]:
        cups = [m for m in _shapes(msg, "objects") if m.type == Marker.CYLINDER]
        if cups:
            believed = (msg, cups[0])
            break
    assert believed is not None, "no belief scene showed the perceived cup"
    msg, cup = believed
    (x, y) = next(iter(projected_from))
    assert math.hypot(cup.pose.position.x - x, cup.pose.position.y - y) < MM
    truth = belief_from_msg(watcher["/reality/ground_truth"][0]).objects["cup-1"].pose
    assert 0.0 < truth.distance_to(_pose(cup)) < 0.1, "perceived with noise, near the true cup"
    (ellipsoid,) = [m for m in _shapes(msg, "uncertainty") if m.id == cup.id]
    assert ellipsoid.type == Marker.SPHERE and ellipsoid.color.a < 1.0
    extents = sorted((ellipsoid.scale.x, ellipsoid.scale.y, ellipsoid.scale.z))
    assert extents[1] > 0.01 and extents[0] < extents[1]  # 2 σ of ~1.5 cm horizontally, 2 mm in height


def label_tree(msg: MarkerArray) -> str:
    """The tree id a ghost run's label names."""
    label = [m for m in _shapes(msg) if m.type == Marker.TEXT_VIEW_FACING][-1]
    return next(line.removeprefix("tree ") for line in label.text.splitlines() if line.startswith("tree "))


def test_ghosts_one_per_run_coloured_and_labelled_only_on_projection(watched) -> None:
    result, watcher, (graph, topics, _) = watched
    runs = {r.run: r for r in result.projection}
    seen = {}
    for w in WORKERS:
        for msg in ghost_runs(watcher, w):
            runs_shown = {m.ns.partition("/")[0] for m in msg.markers if m.ns}
            assert len(runs_shown) == 1, runs_shown  # one run per message, its key frames and label
            index = int(next(iter(runs_shown)).removeprefix("run-"))
            assert f"run-{index}/label" in {m.ns for m in msg.markers}
            seen[index] = (w, msg)
    assert set(seen) == set(runs)
    for index, (w, msg) in seen.items():
        run = runs[index]
        assert run.worker == w
        # The worker's first run of the projection clears all its ghosts first; a later one adds its own.
        cleared = [m.ns for m in msg.markers if m.action == Marker.DELETEALL]
        assert cleared == ([""] if msg is ghost_runs(watcher, w)[0] else [])
        assert label_tree(msg) == run.tree_id
        label = [m for m in _shapes(msg) if m.type == Marker.TEXT_VIEW_FACING][-1]
        assert label.text.startswith(f"run {index}: {'succeeded' if run.success else 'failed'}")
        colour = SUCCESS_COLOR if run.success else FAILURE_COLOR
        boxes = [m for m in _shapes(msg) if m.type == Marker.CUBE]
        assert boxes and all((m.color.r, m.color.g, m.color.b) == pytest.approx(colour[:3]) for m in boxes[:10])
        assert all(m.color.a < 1.0 for m in boxes)
    # Ghosts only on /projection/*: no other scene shows a run, and workers publish nothing elsewhere.
    for topic in (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC):
        assert not any(m.ns.startswith("run-") for msg in watcher[topic] for m in msg.markers), topic
    assert len(graph) == len(WORKERS)
    for name, published in graph.items():
        outside = [
            t for t, _ in published if not t.startswith("/projection/") and t not in ("/rosout", "/parameter_events")
        ]
        assert outside == [], f"{name} publishes {outside}"
    marker_topics = {t for t, types in topics.items() if "visualization_msgs/msg/MarkerArray" in types}
    assert marker_topics == {
        resolve(REALITY_SCENE_TOPIC),
        resolve(BELIEF_SCENE_TOPIC),
        *(resolve(projection_scene_topic(w)) for w in WORKERS),
    }


def test_scenes_switched_off_publish_nothing(tmp_path: Path) -> None:
    """Each scene publisher has its parameter; off, its topic has no publisher."""
    from foresight_ros.launcher import NodeSet

    nodes = NodeSet(tmp_path)
    with nodes.running():
        nodes.start("pr2_motion", ros_args=["-p", "reality_scene:=false"])
        nodes.start("projection_world", ros_args=["-p", "projection_scene:=false"])
        nodes.start("executive", ros_args=["-p", "belief_scene:=false"])
        client = Client("scenes_off")
        try:
            node = client.node
            assert wait_until(lambda: node.count_publishers(ROBOT_DESCRIPTION_TOPIC) == 1, 30.0)
            assert wait_until(lambda: node.count_publishers("/executive/task_tree") >= 1, 30.0)
            assert wait_until(lambda: node.count_publishers("/projection/task_tree") >= 1, 30.0)
            for topic in (REALITY_SCENE_TOPIC, BELIEF_SCENE_TOPIC, projection_scene_topic("w0")):
                assert node.count_publishers(topic) == 0, topic
        finally:
            client.close()
