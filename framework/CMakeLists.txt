# The managed-node state machine: plain C++, no middleware.
ironflight_add_library(lifecycle SOURCES src/lifecycle_state_machine.cpp)
ironflight_add_test(test_lifecycle_state_machine
  SOURCES test/test_lifecycle_state_machine.cpp
  LIBS ironflight_lifecycle)
