# A CMake project include for interface packages built in the pip environment (scripts/setup
# passes it as CMAKE_PROJECT_INCLUDE): the C++ generators and type supports are dropped, since
# nothing there is C++ (rclpy needs the C type supports and the Python bindings, which stay).
# On a ROS install, build without it: rosbag2, foxglove_bridge and C++ nodes need the C++ ones.
if(NOT EXISTS "${PROJECT_SOURCE_DIR}/package.xml")
  return()
endif()
file(READ "${PROJECT_SOURCE_DIR}/package.xml" _foresight_package_xml)
if(NOT _foresight_package_xml MATCHES "<member_of_group>rosidl_interface_packages</member_of_group>")
  return()
endif()
# The generators register their extensions when found; the configs guard against a second
# inclusion, so the CMakeLists' own find_package() later finds the list as filtered here.
find_package(ament_cmake_core REQUIRED)
find_package(rosidl_default_generators REQUIRED)
list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX
  "^rosidl_(generator_cpp|typesupport_cpp|typesupport_fastrtps_cpp|typesupport_introspection_cpp):")
message(STATUS "Foresight (pip environment): C++ interface generators skipped; generating "
  "${AMENT_EXTENSIONS_rosidl_generate_idl_interfaces}")
