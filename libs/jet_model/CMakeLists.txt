ironflight_add_library(jet_model
  SOURCES src/jet_model.cpp src/turbine_state.cpp
  PUBLIC_LIBS yaml-cpp
  PRIVATE_LIBS ironflight_config)

ironflight_add_test(test_jet_model
  SOURCES test/test_jet_model.cpp test/test_turbine_state.cpp
  LIBS ironflight_jet_model)
