# Flight controller: the plain C++ MPC library (lib/) and the lifecycle
# component over it (src/).
add_subdirectory(lib)

if(TARGET ironflight_framework)
  ironflight_add_library(flight_controller_node
    SOURCES src/flight_controller_node.cpp
    PUBLIC_LIBS ironflight_framework
    PRIVATE_LIBS ironflight_flight_control)
  ironflight_add_test(test_flight_controller_node
    SOURCES test/test_flight_controller_node.cpp
    LIBS ironflight_flight_controller_node ironflight_test_support
    LABEL integration TIMEOUT 180)
endif()
