# Component ironflight/BasePoseEstimator: lifecycle node over
# ironflight::estimation::BasePoseUkf (libs/estimation).
if(TARGET ironflight_framework AND TARGET ironflight_estimation)
  ironflight_add_library(base_estimator_node
    SOURCES src/base_estimator_node.cpp
    PUBLIC_LIBS ironflight_framework ironflight_estimation)
  ironflight_add_test(test_base_estimator_node
    SOURCES test/test_base_estimator_node.cpp
    LIBS ironflight_base_estimator_node ironflight_test_support
    LABEL integration TIMEOUT 60)
endif()
