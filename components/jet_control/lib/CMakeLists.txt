ironflight_add_library(jet_control
  SOURCES src/jet_control.cpp src/jet_control_parameters_yaml.cpp
  PUBLIC_LIBS ironflight_jet_model
  PRIVATE_LIBS yaml-cpp ironflight_config)

ironflight_add_test(test_jet_control
  SOURCES test/test_jet_control.cpp
  LIBS ironflight_jet_control
  LABEL fast)
