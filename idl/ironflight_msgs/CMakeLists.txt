# ROS 2 (colcon) build of ironflight_msgs from its .msg/.srv files, with ROS 2's own
# generators (rosidl_adapter turns each into .idl, then the C/C++/Python generators and
# type supports run as for any interface package). NOT part of the ironflight CMake
# build: idl/CMakeLists.txt converts the same .msg/.srv with idl/cmake/msg_to_idl.py
# and feeds the .idl to fastddsgen; it never add_subdirectory()s this directory. Here
# std_msgs, geometry_msgs and builtin_interfaces are the real ROS 2 packages.
cmake_minimum_required(VERSION 3.8)
project(ironflight_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JetCommand.msg"
  "msg/JetTelemetry.msg"
  "msg/ThrustEstimate.msg"
  "msg/FlightReference.msg"
  "msg/ControllerStatus.msg"
  "msg/SafetyStatus.msg"
  "msg/SafetyCommand.msg"
  "msg/SafetyEvent.msg"
  "msg/FaultInjection.msg"
  "msg/Heartbeat.msg"
  "msg/TetherState.msg"
  "msg/EstimatorHealth.msg"
  "srv/InjectFault.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
