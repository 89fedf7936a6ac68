from setuptools import find_packages, setup

package_name = "foresight"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="Foresight maintainers",
    maintainer_email="maintainers@foresight-robotics.org",
    description="Foresight plan language (pure Python).",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
