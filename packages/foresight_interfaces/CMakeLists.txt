cmake_minimum_required(VERSION 3.8)
project(foresight_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(diagnostic_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TaskTreeEvent.msg"
  "msg/TaskTreeSnapshot.msg"
  "msg/ObjectState.msg"
  "msg/BeliefState.msg"
  "msg/MotionOutcome.msg"
  "msg/ProjectionRun.msg"
  "msg/ObjectResult.msg"
  "srv/Detect.srv"
  "srv/Navigate.srv"
  "srv/MoveTorso.srv"
  "srv/LookAt.srv"
  "srv/MoveArm.srv"
  "srv/Gripper.srv"
  "srv/Project.srv"
  "srv/GroundTruth.srv"
  "srv/Reset.srv"
  "srv/BackendState.srv"
  "action/Transport.action"
  "action/SetTable.action"
  DEPENDENCIES builtin_interfaces geometry_msgs diagnostic_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
