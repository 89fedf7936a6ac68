<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.4</version>
  <description>ROS 2 Jazzy's tf2_msgs messages (TFMessage, TF2Error) for the pip environment, which has no tf2_msgs wheel: the same definitions and type hashes as geometry2's tf2_msgs (its FrameGraph service and LookupTransform action are left out). Not built on a ROS install, where the real one is used.</description>
  <maintainer email="maintainers@foresight-robotics.org">Foresight maintainers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="repository">https://github.com/ros2/geometry2/tree/jazzy/tf2_msgs</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
