# ROS 2 (colcon) build of ironflight_msgs. NOT part of the ironflight CMake build:
# idl/CMakeLists.txt generates the same .idl files with fastddsgen and never
# add_subdirectory()s this directory. Here the includes ("std_msgs/msg/Header.idl",
# ...) resolve to the real ROS 2 packages, not to the project's copies in idl/.
cmake_minimum_required(VERSION 3.8)
project(ironflight_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JetCommand.idl"
  "msg/JetTelemetry.idl"
  "msg/ThrustEstimate.idl"
  "msg/FlightReference.idl"
  "msg/ControllerStatus.idl"
  "msg/SafetyStatus.idl"
  "msg/SafetyCommand.idl"
  "msg/SafetyEvent.idl"
  "msg/FaultInjection.idl"
  "msg/Heartbeat.idl"
  "msg/TetherState.idl"
  "msg/EstimatorHealth.idl"
  "srv/InjectFault.idl"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
