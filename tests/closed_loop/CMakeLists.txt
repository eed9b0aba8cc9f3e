# Closed-loop flight: the Simbody plant and the five components in one
# process, lockstep on simulated time, brought up from
# launch_configs/takeoff_hover_short.yaml (closed_loop_flight.hpp;
# docs/flight_controller.md, "Closed-loop tests on the Simbody plant").
if(NOT (TARGET ironflight_plant_node AND TARGET ironflight_flight_controller_node AND TARGET ironflight_safety_supervisor
        AND TARGET ironflight_jet_control_node AND TARGET ironflight_base_estimator_node
        AND TARGET ironflight_thrust_estimator_node))
  return()
endif()

add_library(ironflight_closed_loop_flight STATIC closed_loop_flight.cpp)
target_include_directories(ironflight_closed_loop_flight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ironflight_closed_loop_flight PUBLIC ironflight_testing_paths ironflight_plant_node ironflight_flight_controller_node
  ironflight_safety_supervisor ironflight_jet_control_node ironflight_base_estimator_node
  ironflight_thrust_estimator_node ironflight_test_support)
target_compile_options(ironflight_closed_loop_flight PRIVATE ${IRONFLIGHT_WARNINGS})

ironflight_add_test(test_closed_loop_takeoff
  SOURCES test_closed_loop_takeoff.cpp
  LIBS ironflight_closed_loop_flight
  LABEL integration TIMEOUT 700)

# The landing with a 15 s alpha ramp (~2 min alone): it tips over with a
# grounded threshold of 0.9 rather than 0.3.
ironflight_add_test(test_closed_loop_slow_landing
  SOURCES test_closed_loop_slow_landing.cpp
  LIBS ironflight_closed_loop_flight
  LABEL integration TIMEOUT 700)

# Issue 7's real-URDF variant (launch_configs/takeoff_hover_real_urdf.yaml):
# take-off and hover of the real iRonCub-Mk3 model; skipped when
# ../shared/models/ironcub-mk3 is absent (~2.5 min alone).
ironflight_add_test(test_closed_loop_real_urdf
  SOURCES test_closed_loop_real_urdf.cpp
  LIBS ironflight_closed_loop_flight
  LABEL integration TIMEOUT 700)
