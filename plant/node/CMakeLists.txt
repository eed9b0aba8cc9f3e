# The plant's DDS side: component ironflight/Plant over ironflight_plant.
if(NOT TARGET ironflight_framework)
  return()
endif()

ironflight_add_library(plant_node
  SOURCES src/plant_node.cpp src/fault_requests.cpp
  PUBLIC_LIBS ironflight_framework ironflight_plant)

ironflight_add_test(test_plant_node
  SOURCES test/test_plant_node.cpp
  LIBS ironflight_plant_node ironflight_test_support yaml-cpp
  LABEL integration TIMEOUT 180)
ironflight_add_test(test_plant_node_lockstep
  SOURCES test/test_plant_node_lockstep.cpp
  LIBS ironflight_plant_node ironflight_test_support yaml-cpp
  LABEL integration TIMEOUT 120)
ironflight_add_test(test_plant_node_faults
  SOURCES test/test_fault_requests.cpp
  LIBS ironflight_plant_node ironflight_test_support
  LABEL fast)
