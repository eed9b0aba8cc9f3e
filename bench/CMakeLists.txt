# Benchmarks: programs, not tests (run by hand; figures in docs/).
if(TARGET ironflight_framework)
  # Transport latency/throughput, framework vs raw Fast DDS, two processes.
  ironflight_add_program(bench_transport
    SOURCES bench_transport.cpp
    LIBS ironflight_framework)
  target_include_directories(bench_transport PRIVATE ${CMAKE_SOURCE_DIR}/tests/interop)
endif()
