# framework_core: the parts of the node runtime that need no middleware
# (managed-node state machine, ROS naming rules, parameters).
ironflight_add_library(framework_core
  SOURCES src/lifecycle_state_machine.cpp src/names.cpp src/parameters.cpp
  PUBLIC_LIBS yaml-cpp)

# framework: the node runtime on Fast DDS (context, nodes, endpoints,
# executors, clocks, lifecycle nodes, graph).
if(TARGET ironflight_idl)
  ironflight_add_library(framework
    SOURCES src/qos.cpp src/context.cpp src/executor.cpp src/node.cpp src/lifecycle_node.cpp
    PUBLIC_LIBS ironflight_framework_core ironflight_idl fastrtps Threads::Threads)
endif()

ironflight_add_test(test_lifecycle_state_machine
  SOURCES test/test_lifecycle_state_machine.cpp
  LIBS ironflight_framework_core)
ironflight_add_test(test_names
  SOURCES test/test_names.cpp
  LIBS ironflight_framework_core)

if(TARGET ironflight_framework)
  ironflight_add_test(test_runtime
    SOURCES test/test_runtime.cpp
    LIBS ironflight_framework
    LABEL integration TIMEOUT 120)
endif()
