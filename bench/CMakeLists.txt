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
