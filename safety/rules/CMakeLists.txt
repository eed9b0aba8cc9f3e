ironflight_add_library(safety_rules
  SOURCES src/safety_rules.cpp src/safety_parameters_yaml.cpp
  PUBLIC_LIBS ironflight_jet_model Eigen3::Eigen
  PRIVATE_LIBS yaml-cpp ironflight_config)

ironflight_add_test(test_safety_rules
  SOURCES test/test_safety_rules.cpp
  LIBS ironflight_safety_rules yaml-cpp
  LABEL fast)

# Jet control + safety rules on simulated turbines (components/ is configured before safety/).
if(TARGET ironflight_jet_control)
  ironflight_add_test(test_safety_with_jet_control
    SOURCES test/test_safety_with_jet_control.cpp
    LIBS ironflight_safety_rules ironflight_jet_control
    LABEL fast)
endif()
