# Mission runner (docs/mission.md): mission_core is the plain part (the
# `mission:` schema, statistics from time-stamped samples, the summary; no DDS),
# mission the thin DDS runner used by `ironflight launch`.
ironflight_add_library(mission_core
  SOURCES src/mission_config.cpp src/mission_monitor.cpp src/mission_summary.cpp
  PUBLIC_LIBS ironflight_framework_core Eigen3::Eigen yaml-cpp
  PRIVATE_LIBS ironflight_config ironflight_jet_model)

ironflight_add_test(test_mission_config
  SOURCES test/test_mission_config.cpp
  LIBS ironflight_mission_core)
ironflight_add_test(test_mission_monitor
  SOURCES test/test_mission_monitor.cpp
  LIBS ironflight_mission_core ironflight_jet_model)

if(TARGET ironflight_framework)
  ironflight_add_library(mission
    SOURCES src/mission_runner.cpp src/runner_lockstep.cpp src/jet_shutdown.cpp
    PUBLIC_LIBS ironflight_mission_core ironflight_framework)
  ironflight_add_test(test_mission_launch
    SOURCES test/test_mission_launch.cpp
    LIBS ironflight_test_support ironflight_bag
    LABEL integration TIMEOUT 240 COST 75)
  add_dependencies(test_mission_launch ironflight)
  ironflight_add_test(test_mission_timing
    SOURCES test/test_mission_timing.cpp
    LIBS ironflight_test_support
    LABEL integration TIMEOUT 300 COST 85)
  add_dependencies(test_mission_timing ironflight)
  ironflight_add_test(test_process_crash
    SOURCES test/test_process_crash.cpp
    LIBS ironflight_test_support
    LABEL integration TIMEOUT 600 COST 180)
  add_dependencies(test_process_crash ironflight)
  ironflight_add_test(test_runner_lockstep
    SOURCES test/test_runner_lockstep.cpp
    LIBS ironflight_mission ironflight_test_support
    LABEL integration)
endif()
