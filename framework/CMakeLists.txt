# framework_core: the parts of the node runtime that need no middleware
# (managed-node state machine, ROS naming rules, parameters, launch configs,
# how a participant is secured).
# framework_core and framework are shared libraries: a component plugin and the program that loads it share
# one copy (one ComponentRegistry); see component_plugin.hpp.
ironflight_add_library(framework_core SHARED
  SOURCES src/lifecycle_state_machine.cpp src/names.cpp src/parameters.cpp src/idl_reflection.cpp src/launch_config.cpp
    src/data_path.cpp src/participant_security.cpp
  PUBLIC_LIBS yaml-cpp ironflight_security
  PRIVATE_LIBS ironflight_config ${CMAKE_DL_LIBS})
# The reflection's default IDL roots: the hand-written .idl and those the build
# converts from .msg/.srv (idl/CMakeLists.txt), searched in that order.
target_compile_definitions(ironflight_framework_core PRIVATE
  IRONFLIGHT_SOURCE_IDL_DIR="${CMAKE_SOURCE_DIR}/idl:${IRONFLIGHT_MSG_IDL_DIR}")

# framework: the node runtime on Fast DDS (context, nodes, endpoints,
# executors, clocks, lifecycle nodes, graph).
if(TARGET ironflight_idl)
  ironflight_add_library(framework SHARED
    SOURCES src/qos.cpp src/context.cpp src/executor.cpp src/node.cpp src/node_parameters.cpp src/checked_type.cpp src/lifecycle_node.cpp src/generic.cpp src/logging.cpp
      src/component_registry.cpp src/component_plugin.cpp src/lifecycle_manager.cpp src/lockstep.cpp
    PUBLIC_LIBS ironflight_framework_core ironflight_idl fastrtps Threads::Threads Eigen3::Eigen
    PRIVATE_LIBS ${CMAKE_DL_LIBS})
  # Helpers shared by every DDS test of the project (domain reservation, polling, spinning).
  add_library(ironflight_test_support INTERFACE)
  target_include_directories(ironflight_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
  target_link_libraries(ironflight_test_support INTERFACE ironflight_framework ironflight_testing_paths)
endif()

ironflight_add_test(test_lifecycle_state_machine
  SOURCES test/test_lifecycle_state_machine.cpp
  LIBS ironflight_framework_core)
ironflight_add_test(test_names
  SOURCES test/test_names.cpp
  LIBS ironflight_framework_core)
ironflight_add_test(test_launch_config
  SOURCES test/test_launch_config.cpp
  LIBS ironflight_framework_core)
ironflight_add_test(test_parameters
  SOURCES test/test_parameters.cpp
  LIBS ironflight_framework_core)
ironflight_add_test(test_data_path
  SOURCES test/test_data_path.cpp
  LIBS ironflight_framework_core)

if(TARGET ironflight_framework)
  ironflight_add_test(test_runtime
    SOURCES test/test_runtime.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 120)
  # The parameter services and /parameter_events, from another participant speaking only rcl_interfaces.
  ironflight_add_test(test_parameter_services
    SOURCES test/test_parameter_services.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  # LifecycleNode releases what on_configure created: after cleanup, a failed configure, error processing, shutdown.
  ironflight_add_test(test_lifecycle_node_release
    SOURCES test/test_lifecycle_node_release.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  # Typed delivery in one process: objects to the participant's typed readers, DDS when any other reader matches.
  ironflight_add_test(test_intra_process
    SOURCES test/test_intra_process.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  ironflight_add_test(test_lockstep
    SOURCES test/test_lockstep.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 120)
  ironflight_add_test(test_hostile_samples
    SOURCES test/test_hostile_samples.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  # Node logging (levels, console format, /rosout read by a plain Fast DDS reader) and callbacks that throw.
  ironflight_add_test(test_logging
    SOURCES test/test_logging.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  ironflight_add_test(test_lockstep_trace
    SOURCES test/test_lockstep_trace.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 60)
  # DDS-Security end to end: least-privilege enclaves of a temporary keystore, a participant without keys.
  ironflight_add_test(test_secure_graph
    SOURCES test/test_secure_graph.cpp
    LIBS ironflight_framework ironflight_test_support
    LABEL integration TIMEOUT 240)
  ironflight_add_test(test_msg_conversions
    SOURCES test/test_msg_conversions.cpp
    LIBS ironflight_framework)
  ironflight_add_test(test_idl_reflection
    SOURCES test/test_idl_reflection.cpp
    LIBS ironflight_framework)
endif()
