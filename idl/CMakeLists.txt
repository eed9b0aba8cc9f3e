# Message types: .idl files (ROS 2 layout idl/<pkg>/<msg|srv>/<Name>.idl) turned into
# C++ by fastddsgen at build time (cmake/IronflightIdl.cmake), compiled into the shared library
# ironflight_idl (ironflight::msgs when installed).
# The project's own package, ironflight_msgs, is written as .msg/.srv (what ROS users
# read and `ros2 interface show` parses): each is converted to .idl first, as
# rosidl_adapter does, by cmake/msg_to_idl.py into ${IRONFLIGHT_MSG_IDL_DIR}.
#
#   #include <lifecycle_msgs/msg/State.h>              // lifecycle_msgs::msg::State
#   #include <lifecycle_msgs/msg/StatePubSubTypes.h>   // lifecycle_msgs::msg::StatePubSubType
#   #include <ironflight/idl/ros_distro.hpp>           // Humble/Jazzy discovery types
#
# Generated code lives in the build tree (${IRONFLIGHT_IDL_GENERATED_DIR}); cmake --install copies it to include/.
# idl/ironflight_msgs/CMakeLists.txt is the ROS 2 (colcon) package and is NOT added here.

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)

set(IRONFLIGHT_ROS_DISTRO "humble" CACHE STRING
  "ROS 2 distro whose ros_discovery_info Gid layout is the default (humble: 24 bytes, jazzy: 16)")
set_property(CACHE IRONFLIGHT_ROS_DISTRO PROPERTY STRINGS humble jazzy)
if(NOT IRONFLIGHT_ROS_DISTRO MATCHES "^(humble|jazzy)$")
  message(FATAL_ERROR "IRONFLIGHT_ROS_DISTRO must be humble or jazzy, not '${IRONFLIGHT_ROS_DISTRO}'")
endif()

set(IRONFLIGHT_IDL_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(IRONFLIGHT_IDL_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(IRONFLIGHT_IDL_GENERATED_DIR ${IRONFLIGHT_IDL_GENERATED_DIR} PARENT_SCOPE)
# The .idl generated from .msg/.srv (second include root of fastddsgen and of the
# run-time reflection, framework/CMakeLists.txt). A cache entry: this directory is
# added from a function (ironflight_add_subdirectory_if_present), so PARENT_SCOPE
# would not reach the other blocks.
set(IRONFLIGHT_MSG_IDL_DIR ${CMAKE_CURRENT_BINARY_DIR}/msg_idl CACHE INTERNAL
  "ironflight_msgs .idl generated from .msg/.srv")

# Every .idl compiled into ironflight_idl, relative to idl/.
set(IRONFLIGHT_IDL_FILES
  builtin_interfaces/msg/Time.idl
  builtin_interfaces/msg/Duration.idl
  std_msgs/msg/Header.idl
  std_msgs/msg/String.idl
  geometry_msgs/msg/Vector3.idl
  geometry_msgs/msg/Point.idl
  geometry_msgs/msg/Quaternion.idl
  geometry_msgs/msg/Pose.idl
  geometry_msgs/msg/PoseStamped.idl
  geometry_msgs/msg/PoseWithCovariance.idl
  geometry_msgs/msg/Twist.idl
  geometry_msgs/msg/TwistStamped.idl
  geometry_msgs/msg/TwistWithCovariance.idl
  geometry_msgs/msg/Wrench.idl
  geometry_msgs/msg/WrenchStamped.idl
  geometry_msgs/msg/Transform.idl
  geometry_msgs/msg/TransformStamped.idl
  geometry_msgs/msg/Accel.idl
  sensor_msgs/msg/Imu.idl
  sensor_msgs/msg/JointState.idl
  nav_msgs/msg/Odometry.idl
  rosgraph_msgs/msg/Clock.idl
  lifecycle_msgs/msg/State.idl
  lifecycle_msgs/msg/Transition.idl
  lifecycle_msgs/msg/TransitionDescription.idl
  lifecycle_msgs/msg/TransitionEvent.idl
  lifecycle_msgs/srv/ChangeState.idl
  lifecycle_msgs/srv/GetState.idl
  lifecycle_msgs/srv/GetAvailableStates.idl
  lifecycle_msgs/srv/GetAvailableTransitions.idl
  rcl_interfaces/msg/ParameterType.idl
  rcl_interfaces/msg/ParameterValue.idl
  rcl_interfaces/msg/Parameter.idl
  rcl_interfaces/msg/IntegerRange.idl
  rcl_interfaces/msg/FloatingPointRange.idl
  rcl_interfaces/msg/ParameterDescriptor.idl
  rcl_interfaces/msg/SetParametersResult.idl
  rcl_interfaces/msg/ParameterEvent.idl
  rcl_interfaces/msg/ListParametersResult.idl
  rcl_interfaces/msg/Log.idl
  rcl_interfaces/srv/ListParameters.idl
  rcl_interfaces/srv/GetParameters.idl
  rcl_interfaces/srv/SetParameters.idl
  rcl_interfaces/srv/SetParametersAtomically.idl
  rcl_interfaces/srv/DescribeParameters.idl
  rcl_interfaces/srv/GetParameterTypes.idl
  rmw_dds_common/msg/Gid.idl
  rmw_dds_common/msg/NodeEntitiesInfo.idl
  rmw_dds_common/msg/ParticipantEntitiesInfo.idl
  rmw_dds_common_jazzy/msg/Gid.idl
  rmw_dds_common_jazzy/msg/NodeEntitiesInfo.idl
  rmw_dds_common_jazzy/msg/ParticipantEntitiesInfo.idl
)

# .msg/.srv sources, relative to idl/: converted to ${IRONFLIGHT_MSG_IDL_DIR}/<same path>.idl.
set(IRONFLIGHT_MSG_FILES
  ironflight_msgs/msg/JetCommand.msg
  ironflight_msgs/msg/JetTelemetry.msg
  ironflight_msgs/msg/ThrustEstimate.msg
  ironflight_msgs/msg/FlightReference.msg
  ironflight_msgs/msg/ControllerStatus.msg
  ironflight_msgs/msg/SafetyStatus.msg
  ironflight_msgs/msg/SafetyCommand.msg
  ironflight_msgs/msg/SafetyEvent.msg
  ironflight_msgs/msg/FaultInjection.msg
  ironflight_msgs/msg/Heartbeat.msg
  ironflight_msgs/msg/TetherState.msg
  ironflight_msgs/msg/EstimatorHealth.msg
  ironflight_msgs/srv/InjectFault.srv
)

# .msg/.srv -> .idl (rosidl_adapter's structure; --fastddsgen: without the @verbatim
# comments, whose escapes fastddsgen 2.3.0 cannot lex, and @unit). At configure time, so
# that the fastddsgen rules can read each generated .idl's includes; an edited .msg
# reconfigures (CMAKE_CONFIGURE_DEPENDS), and the converter rewrites only changed text.
set(IRONFLIGHT_MSG_IDL_FILES "")
foreach(rel ${IRONFLIGHT_MSG_FILES})
  get_filename_component(name ${rel} NAME_WE)
  get_filename_component(subdir ${rel} DIRECTORY)
  get_filename_component(pkg ${subdir} DIRECTORY)
  set(msg ${IRONFLIGHT_IDL_ROOT}/${rel})
  execute_process(
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/msg_to_idl.py --fastddsgen ${pkg} ${msg}
      ${IRONFLIGHT_MSG_IDL_DIR}/${subdir}/${name}.idl
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "msg_to_idl ${rel}:\n${err}")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${msg})
  list(APPEND IRONFLIGHT_MSG_IDL_FILES ${subdir}/${name}.idl)
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/msg_to_idl.py)

include(cmake/IronflightIdl.cmake)
ironflight_generate_idl(ROOT ${IRONFLIGHT_IDL_ROOT} GENERATED_DIR ${IRONFLIGHT_IDL_GENERATED_DIR}
  FILES ${IRONFLIGHT_IDL_FILES} INCLUDE_ROOTS ${IRONFLIGHT_MSG_IDL_DIR}
  SOURCES_VAR generated_sources HEADERS_VAR generated_headers)
ironflight_generate_idl(ROOT ${IRONFLIGHT_MSG_IDL_DIR} GENERATED_DIR ${IRONFLIGHT_IDL_GENERATED_DIR}
  FILES ${IRONFLIGHT_MSG_IDL_FILES} INCLUDE_ROOTS ${IRONFLIGHT_IDL_ROOT}
  SOURCES_VAR msg_sources HEADERS_VAR msg_headers)
list(APPEND generated_sources ${msg_sources})
list(APPEND generated_headers ${msg_headers})

# The default distro, for code that does not choose one at run time.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ros_distro_config.hpp.in
  ${IRONFLIGHT_IDL_GENERATED_DIR}/ironflight/idl/ros_distro_config.hpp @ONLY)

# Shared: the CLI and component plugins must share one copy of the types (and their type support).
ironflight_add_library(idl SHARED
  SOURCES ${generated_sources} ${generated_headers}
  PUBLIC_LIBS fastrtps fastcdr)
target_include_directories(ironflight_idl PUBLIC $<BUILD_INTERFACE:${IRONFLIGHT_IDL_GENERATED_DIR}>)

# The converter's own tests (Python standard library only).
add_test(NAME test_msg_to_idl COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test/msg_to_idl/test_msg_to_idl.py)
set_tests_properties(test_msg_to_idl PROPERTIES LABELS fast TIMEOUT 60)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
