cmake_minimum_required(VERSION 3.8)
# ROS 2 Jazzy's tf2_msgs messages for the pip environment (no wheel exists); on a ROS install the
# real package is used (docker/Dockerfile and the README leave this copy out). Jazzy's
# srv/FrameGraph and action/LookupTransform are left out: nothing here serves or calls them, and
# they doubled the package's build (29 s of CPU instead of 15 s, measured on the 2-core machine).
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
