ironflight_add_library(flight_control
  SOURCES src/multi_rate_mpc.cpp src/mpc_parameters.cpp src/reference_generator.cpp src/centroidal_state.cpp
    src/cycle_timing.cpp src/mission_sequencer.cpp
  PUBLIC_LIBS ironflight_qp ironflight_jet_model ironflight_robot_model Eigen3::Eigen
  PRIVATE_LIBS yaml-cpp ironflight_config)

ironflight_add_test(test_flight_control_parameters
  SOURCES test/test_mpc_parameters.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_reference
  SOURCES test/test_reference_generator.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_mpc
  SOURCES test/test_multi_rate_mpc.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_centroidal_state
  SOURCES test/test_centroidal_state.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_cycle_timing
  SOURCES test/test_cycle_timing.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_mission_sequencer
  SOURCES test/test_mission_sequencer.cpp
  LIBS ironflight_flight_control
  LABEL fast)

ironflight_add_test(test_flight_control_closed_loop
  SOURCES test/test_closed_loop.cpp
  LIBS ironflight_flight_control
  LABEL integration)

ironflight_add_test(test_flight_control_mass_mismatch
  SOURCES test/test_mass_mismatch.cpp
  LIBS ironflight_flight_control
  LABEL integration)
