"""Every Foresight node on a ROS 2 install: ``ros2 launch foresight_ros foresight.launch.py``.

The nodes, their names and parameters come from :mod:`foresight_ros.system_nodes`, the table the
pip environment's ``demo`` starts too (``test_launch_file.py`` checks that both agree). Arguments
(``ros2 launch foresight_ros foresight.launch.py --show-args``): ``workers:=2``,
``projection_runs:=4``, ``recording:=/tmp/trees.mcap``, ``viewer:=true viewer_port:=8765``, ...
Then send a goal, e.g. ``ros2 run foresight_ros transport milk --to table``.
"""

from foresight_ros.system_nodes import LAUNCH_ARGUMENTS, options_from_launch, system_nodes
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context, *_args, **_kwargs):
    """The Node actions for the arguments' values (a worker count becomes that many nodes)."""
    values = {a.name: LaunchConfiguration(a.name).perform(context) for a in LAUNCH_ARGUMENTS}
    return [
        Node(
            package="foresight_ros",
            executable=node.executable,
            name=node.name,
            parameters=[dict(node.parameters)],
            output="screen",
        )
        for node in system_nodes(options_from_launch(values))
    ]


def generate_launch_description():
    """The launch arguments and the nodes they select."""
    arguments = [
        DeclareLaunchArgument(a.name, default_value=a.default, description=a.description) for a in LAUNCH_ARGUMENTS
    ]
    return LaunchDescription([*arguments, OpaqueFunction(function=_nodes)])
