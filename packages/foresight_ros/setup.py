from glob import glob

from setuptools import find_packages, setup

package_name = "foresight_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml") + glob("config/*.xml")),
        ("share/" + package_name + "/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="Foresight maintainers",
    maintainer_email="maintainers@foresight-robotics.org",
    description="Foresight ROS 2 nodes and tools.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "executive = foresight_ros.nodes.executive:main",
            "projection_world = foresight_ros.nodes.projection_world:main",
            "pr2_motion = foresight_ros.nodes.pr2_motion:main",
            "robot_state_publisher = foresight_ros.nodes.robot_state_publisher:main",
            "perception_stub = foresight_ros.nodes.perception_stub:main",
            "task_tree_recorder = foresight_ros.nodes.task_tree_recorder:main",
            "viewer = foresight_ros.nodes.viewer:main",
            "task_tree = foresight_ros.cli.task_tree:main",
            "transport = foresight_ros.cli.transport:main",
            "demo = foresight_ros.cli.demo:main",
            "benchmark = foresight_ros.cli.benchmark:main",
        ],
    },
)
