# The safety supervisor lifecycle component, thin over the rules library (../rules).
ironflight_add_library(safety_supervisor
  SOURCES src/safety_supervisor_node.cpp
  PUBLIC_LIBS ironflight_framework
  PRIVATE_LIBS ironflight_safety_rules ironflight_jet_model)

ironflight_add_test(test_safety_supervisor_node
  SOURCES test/test_safety_supervisor_node.cpp
  LIBS ironflight_safety_supervisor ironflight_jet_model ironflight_test_support
  LABEL integration TIMEOUT 180)
