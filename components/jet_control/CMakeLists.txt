add_subdirectory(lib)

# The lifecycle component over the library.
if(TARGET ironflight_framework)
  ironflight_add_library(jet_control_node
    SOURCES src/jet_control_node.cpp
    PUBLIC_LIBS ironflight_framework ironflight_jet_control)
  ironflight_add_test(test_jet_control_node
    SOURCES test/test_jet_control_node.cpp
    LIBS ironflight_jet_control_node ironflight_test_support
    LABEL integration TIMEOUT 120)
endif()
