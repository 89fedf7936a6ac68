from glob import glob

from setuptools import find_packages, setup

package_name = "foresight_world"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["py.typed", "data/*", "data/**/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/scenarios", glob("foresight_world/data/scenarios/*.yaml")),
        ("share/" + package_name + "/urdf", ["foresight_world/data/pr2.urdf"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="Foresight maintainers",
    maintainer_email="maintainers@foresight-robotics.org",
    description="Foresight world model: PR2 and kitchen in pybullet.",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
