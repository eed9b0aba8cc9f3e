# Fault-injection matrix of the safety supervisor (issue 6; docs/safety.md,
# "Fault-injection matrix"): faults x flight phases, each a lockstep scenario
# of the whole flight stack from launch_configs/takeoff_hover_short.yaml.
#   build/bin/fault_matrix [FILTER...]    the whole matrix, table + `N passed, M failed`
#   test_fault_matrix (ctest, integration) every cell of the matrix, each with its verdict and latency
#   test_no_false_alarms (ctest, integration) nominal flights with other noise seeds fire nothing
if(NOT (TARGET ironflight_plant_node AND TARGET ironflight_flight_controller_node AND TARGET ironflight_safety_supervisor
        AND TARGET ironflight_jet_control_node AND TARGET ironflight_base_estimator_node
        AND TARGET ironflight_thrust_estimator_node AND TARGET ironflight_safety_rules))
  return()
endif()

ironflight_add_library(fault_rig SOURCES fault_rig.cpp fault_cells.cpp
  PRIVATE_LIBS ironflight_plant_node ironflight_flight_controller_node ironflight_safety_supervisor
    ironflight_safety_rules ironflight_jet_control_node ironflight_base_estimator_node
    ironflight_thrust_estimator_node ironflight_test_support ironflight_closed_loop_flight)
target_include_directories(ironflight_fault_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

ironflight_add_program(fault_matrix SOURCES fault_matrix.cpp LIBS ironflight_fault_rig)

# Every cell of the matrix, two children at a time: 418-540 s in CI beside the
# other tests; the timeout is a hang guard.
ironflight_add_test(test_fault_matrix SOURCES test_fault_matrix.cpp LIBS ironflight_fault_rig
  LABEL integration TIMEOUT 1800 COST 1000)

# No false alarms: the nominal short flight (alpha ramp, climb, 1.5 s of hover)
# with 20 other plant noise seeds (about 30 s each), in four ctest shards of
# five flights that ctest -j2 runs beside the other tests.
ironflight_add_test(test_no_false_alarms SOURCES test_no_false_alarms.cpp LIBS ironflight_fault_rig
  LABEL integration TIMEOUT 900 SHARDS 4 COST 180)
