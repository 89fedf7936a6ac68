"""Every Foresight node on a ROS 2 install: ``ros2 launch foresight_ros foresight.launch.py``.

The nodes, their names and parameters come from :mod:`foresight_ros.system_nodes`, the table the
pip environment's ``demo`` starts too (``test_launch_file.py`` checks that both agree). Arguments
(``ros2 launch foresight_ros foresight.launch.py --show-args``): ``workers:=2``,
``projection_runs:=4``, ``recording:=/tmp/trees.mcap``, ``viewer:=true viewer_port:=8765``,
``namespace:=/robot1``, ``params_file:=my.yaml`` (default: the installed config/foresight.yaml),
``log_level:=debug``, ... Then send a goal, e.g. ``ros2 run foresight_ros transport milk --to table``
(in a namespace: ``... transport milk --ros-args -r __ns:=/robot1``).

Included from another launch file, the system goes where a ``PushRosNamespace`` puts it; the
``namespace`` argument adds to that. Every node remaps ``/tf``, ``/tf_static`` and ``/clock`` to
relative names, so they move with the namespace (and stay the same in the root one).
"""

import os

from ament_index_python.packages import get_package_share_directory
from foresight_ros.system_nodes import LAUNCH_ARGUMENTS, options_from_launch, system_nodes
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def default_params_file():
    """The installed ``config/foresight.yaml``: every node's defaults."""
    return os.path.join(get_package_share_directory("foresight_ros"), "config", "foresight.yaml")


def _nodes(context, *_args, **_kwargs):
    """The Node actions for the arguments' values (a worker count becomes that many nodes)."""
    values = {a.name: LaunchConfiguration(a.name).perform(context) for a in LAUNCH_ARGUMENTS}
    actions = []
    for node in system_nodes(options_from_launch(values)):
        options = {}
        if node.namespace:  # relative: inside the namespace an including launch file pushes
            options["namespace"] = node.namespace.lstrip("/")
        if node.remappings:
            options["remappings"] = list(node.remappings)
        if node.log_level:
            options["ros_arguments"] = ["--log-level", node.log_level]
        files = [node.params_file] if node.params_file else []
        actions.append(
            Node(
                package="foresight_ros",
                executable=node.executable,
                name=node.name,
                parameters=[*files, dict(node.parameters)],
                output="screen",
                **options,
            )
        )
    return actions


def generate_launch_description():
    """The launch arguments and the nodes they select."""
    defaults = {"params_file": default_params_file()}
    arguments = [
        DeclareLaunchArgument(a.name, default_value=defaults.get(a.name, a.default), description=a.description)
        for a in LAUNCH_ARGUMENTS
    ]
    return LaunchDescription([*arguments, OpaqueFunction(function=_nodes)])
