# Closed-loop flight: the Simbody plant and the five components in one
# process, lockstep on simulated time, brought up from
# launch_configs/takeoff_hover_short.yaml (docs/flight_controller.md,
# "What flying the Simbody plant changed"). IRONFLIGHT_CLOSED_LOOP_CONFIG
# flies a variant launch config instead (tuning experiments).
if(NOT (TARGET ironflight_plant_node AND TARGET ironflight_flight_controller_node AND TARGET ironflight_safety_supervisor
        AND TARGET ironflight_jet_control_node AND TARGET ironflight_base_estimator_node
        AND TARGET ironflight_thrust_estimator_node))
  return()
endif()

ironflight_add_test(test_closed_loop_takeoff
  SOURCES test_closed_loop_takeoff.cpp
  LIBS ironflight_plant_node ironflight_flight_controller_node ironflight_safety_supervisor ironflight_jet_control_node
    ironflight_base_estimator_node ironflight_thrust_estimator_node ironflight_test_support
  LABEL integration TIMEOUT 400)
