# Benchmarks that use more than one block: programs, not tests. Run by
# scripts/bench.sh, which writes docs/benchmarks.md.
if(TARGET ironflight_framework)
  # Transport latency/throughput, framework vs raw Fast DDS, two processes.
  ironflight_add_program(bench_transport
    SOURCES bench_transport.cpp
    LIBS ironflight_framework)
  target_include_directories(bench_transport PRIVATE ${CMAKE_SOURCE_DIR}/tests/interop)
endif()

# The estimators on the plant's truth and a synthetic one: RMSEs and step times.
if(TARGET ironflight_estimator_scoring)
  ironflight_add_program(bench_estimators
    SOURCES bench_estimators.cpp
    LIBS ironflight_estimator_scoring)
endif()

# The MPC on the point-mass scenario, or --recording DIR (a rosbag2 flight's
# controller inputs replayed: the bag reader of tools/bag and the generated
# message types), so it lives above the flight controller's library.
if(TARGET ironflight_bag)
  ironflight_add_program(bench_mpc
    SOURCES bench_mpc.cpp mpc_recording_replay.cpp
    LIBS ironflight_flight_control ironflight_bag ironflight_idl)
  target_include_directories(bench_mpc PRIVATE ${CMAKE_SOURCE_DIR}/components/flight_controller/lib/test)
endif()

# The whole stack's tracking figures over the default mission's flight profile
# (~6 min), on tests/closed_loop's lockstep rig.
if(TARGET ironflight_closed_loop_flight)
  ironflight_add_program(bench_closed_loop_flight
    SOURCES bench_closed_loop_flight.cpp
    LIBS ironflight_closed_loop_flight)
endif()
