# Message types: .idl files (ROS 2 layout idl/<pkg>/<msg|srv>/<Name>.idl) turned into
# C++ by fastddsgen at build time, compiled into the static library ironflight_idl.
# The project's own package, ironflight_msgs, is written as .msg/.srv (what ROS users
# read and `ros2 interface show` parses): each is converted to .idl first, as
# rosidl_adapter does, by cmake/msg_to_idl.py into ${IRONFLIGHT_MSG_IDL_DIR}.
#
#   #include <lifecycle_msgs/msg/State.h>              // lifecycle_msgs::msg::State
#   #include <lifecycle_msgs/msg/StatePubSubTypes.h>   // lifecycle_msgs::msg::StatePubSubType
#   #include <ironflight/idl/ros_distro.hpp>           // Humble/Jazzy discovery types
#
# Generated code lives only in the build tree (${IRONFLIGHT_IDL_GENERATED_DIR}).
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

# Direct #include "x/y/Z.idl" lines of an .idl, as absolute paths (rebuild dependencies).
function(_ironflight_idl_includes idl out_var)
  file(STRINGS ${idl} lines REGEX "^[ \t]*#include[ \t]+\"[^\"]+\"")
  set(deps "")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#include[ \t]+\"([^\"]+)\".*" "\\1" inc "${line}")
    list(APPEND deps ${IRONFLIGHT_IDL_ROOT}/${inc})
  endforeach()
  set(${out_var} ${deps} PARENT_SCOPE)
endfunction()

# The .idl a .msg/.srv's converted .idl will #include: one per "pkg/Type" field type
# (or "Type" of the same package), hand-written or generated (rebuild dependencies).
function(_ironflight_msg_includes msg pkg out_var)
  file(STRINGS ${msg} lines REGEX "^[ \t]*[A-Za-z][A-Za-z0-9_/]*(\\[[^]]*\\])?[ \t]+[a-z]")
  set(deps "")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*([A-Za-z0-9_/]+).*" "\\1" type "${line}")
    if(NOT type MATCHES "^[A-Z]|/")
      continue()  # primitive
    endif()
    if(NOT type MATCHES "/")
      set(type ${pkg}/${type})
    endif()
    string(REPLACE "/" "/msg/" inc "${type}")
    if(EXISTS ${IRONFLIGHT_IDL_ROOT}/${inc}.idl)
      list(APPEND deps ${IRONFLIGHT_IDL_ROOT}/${inc}.idl)
    else()
      list(APPEND deps ${IRONFLIGHT_MSG_IDL_DIR}/${inc}.idl)
    endif()
  endforeach()
  list(REMOVE_DUPLICATES deps)
  set(${out_var} ${deps} PARENT_SCOPE)
endfunction()

# .msg/.srv -> .idl (rosidl_adapter's structure; --fastddsgen: without the @verbatim
# comments, whose escapes fastddsgen 2.3.0 cannot lex, and @unit).
# One fastddsgen job per .idl: "rel|idl|dep|dep..." (rel: path under the generated dir).
set(idl_jobs "")
foreach(rel ${IRONFLIGHT_MSG_FILES})
  get_filename_component(name ${rel} NAME_WE)
  get_filename_component(subdir ${rel} DIRECTORY)
  get_filename_component(pkg ${subdir} DIRECTORY)
  set(msg ${IRONFLIGHT_IDL_ROOT}/${rel})
  set(idl ${IRONFLIGHT_MSG_IDL_DIR}/${subdir}/${name}.idl)
  add_custom_command(
    OUTPUT ${idl}
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cmake/msg_to_idl.py --fastddsgen ${pkg} ${msg} ${idl}
    DEPENDS ${msg} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/msg_to_idl.py
    COMMENT "msg_to_idl ${rel}"
    VERBATIM)
  _ironflight_msg_includes(${msg} ${pkg} deps)
  string(REPLACE ";" "|" deps "${deps}")
  list(APPEND idl_jobs "${subdir}/${name}.idl|${idl}|${deps}")
endforeach()

set(generated_sources "")
set(generated_headers "")
foreach(rel ${IRONFLIGHT_IDL_FILES})
  set(idl ${IRONFLIGHT_IDL_ROOT}/${rel})
  _ironflight_idl_includes(${idl} deps)
  string(REPLACE ";" "|" deps "${deps}")
  list(APPEND idl_jobs "${rel}|${idl}|${deps}")
endforeach()
foreach(job ${idl_jobs})
  string(REPLACE "|" ";" job "${job}")
  list(POP_FRONT job rel idl)
  set(deps ${job})
  get_filename_component(name ${rel} NAME_WE)
  get_filename_component(subdir ${rel} DIRECTORY)
  set(out_dir ${IRONFLIGHT_IDL_GENERATED_DIR}/${subdir})
  string(REPLACE "/" "_" work_name "${subdir}_${name}")
  set(work_dir ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_work/${work_name})
  # Files that spell the ROS 2 DDS name themselves (module dds_ { struct Name_ })
  # are generated without -typeros2, which would otherwise add a second dds_.
  set(typeros2 ON)
  if(EXISTS ${idl})
    file(STRINGS ${idl} explicit_dds REGEX "module[ \t]+dds_")
    if(explicit_dds)
      set(typeros2 OFF)
    endif()
  endif()
  set(outputs ${out_dir}/${name}.h ${out_dir}/${name}.cxx
    ${out_dir}/${name}PubSubTypes.h ${out_dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND}
      -DFASTDDSGEN=${FASTDDSGEN_EXECUTABLE} -DIDL_ROOT=${IRONFLIGHT_IDL_ROOT} -DIDL_ROOT2=${IRONFLIGHT_MSG_IDL_DIR}
      -DIDL_FILE=${idl} -DNAME=${name} -DOUT_DIR=${out_dir} -DWORK_DIR=${work_dir}
      -DTYPEROS2=${typeros2}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FastddsgenOne.cmake
    # FastddsgenOne copies only files whose content changed; make has no restat, so an
    # unchanged primary output would stay older than the .idl and rerun fastddsgen on
    # every build. Touching it ends that (its dependents rebuild once, from ccache).
    COMMAND ${CMAKE_COMMAND} -E touch_nocreate ${out_dir}/${name}.h
    DEPENDS ${idl} ${deps} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FastddsgenOne.cmake
    COMMENT "fastddsgen ${rel}"
    VERBATIM)
  list(APPEND generated_sources ${out_dir}/${name}.cxx ${out_dir}/${name}PubSubTypes.cxx)
  list(APPEND generated_headers ${out_dir}/${name}.h ${out_dir}/${name}PubSubTypes.h)
endforeach()

# The default distro, for code that does not choose one at run time.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ros_distro_config.hpp.in
  ${IRONFLIGHT_IDL_GENERATED_DIR}/ironflight/idl/ros_distro_config.hpp @ONLY)

ironflight_add_library(idl
  SOURCES ${generated_sources} ${generated_headers}
  PUBLIC_LIBS fastrtps fastcdr)
target_include_directories(ironflight_idl PUBLIC ${IRONFLIGHT_IDL_GENERATED_DIR})
# Generated code is not ours to clean up: keep the build log readable.
set_source_files_properties(${generated_sources} PROPERTIES COMPILE_OPTIONS -w)

# The converter's own tests (Python standard library only).
add_test(NAME test_msg_to_idl COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test/msg_to_idl/test_msg_to_idl.py)
set_tests_properties(test_msg_to_idl PROPERTIES LABELS fast TIMEOUT 60)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
