<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>foresight</name>
  <version>0.1.0</version>
  <description>Foresight plan language: designators, reasoning rules, failures, plans, task trees, introspection and with_projected_task_tree (pure Python).</description>
  <maintainer email="maintainers@foresight-robotics.org">Foresight maintainers</maintainer>
  <license>Apache-2.0</license>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
