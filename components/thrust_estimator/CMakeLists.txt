# Component ironflight/ThrustEstimator: lifecycle node over
# ironflight::estimation::ThrustUkf (libs/estimation).
if(TARGET ironflight_framework AND TARGET ironflight_estimation AND TARGET ironflight_robot_model)
  ironflight_add_library(thrust_estimator_node
    SOURCES src/thrust_estimator_node.cpp
    PUBLIC_LIBS ironflight_framework ironflight_estimation ironflight_robot_model)
  ironflight_add_test(test_thrust_estimator_node
    SOURCES test/test_thrust_estimator_node.cpp
    LIBS ironflight_thrust_estimator_node ironflight_test_support
    LABEL integration TIMEOUT 60)
endif()
