# Closed-loop lockstep tests of the estimator components against the plant
# component (docs/estimation.md, "Closed loop against the plant").
if(TARGET ironflight_plant_node AND TARGET ironflight_base_estimator_node AND TARGET ironflight_thrust_estimator_node)
  ironflight_add_test(test_estimation_closed_loop
    SOURCES test_estimation_closed_loop.cpp closed_loop_rig.cpp
    LIBS ironflight_plant_node ironflight_base_estimator_node ironflight_thrust_estimator_node
         ironflight_test_support yaml-cpp
    LABEL integration TIMEOUT 240)
endif()
