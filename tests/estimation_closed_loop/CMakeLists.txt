# The estimators scored on the Simbody plant's truth without DDS (the plant
# library stepped in lockstep with the filters): shared by the accuracy test
# below and bench/bench_estimators (docs/estimation.md, "Benchmark").
if(TARGET ironflight_plant)
  add_library(ironflight_estimator_scoring STATIC estimator_scoring.cpp)
  target_include_directories(ironflight_estimator_scoring PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ironflight_estimator_scoring PUBLIC ironflight_estimation ironflight_testing_paths PRIVATE ironflight_plant)
  target_compile_options(ironflight_estimator_scoring PRIVATE ${IRONFLIGHT_WARNINGS})
  ironflight_add_test(test_estimators_on_plant_truth
    SOURCES test_estimators_on_plant_truth.cpp
    LIBS ironflight_estimator_scoring
    LABEL fast)
endif()

# Closed-loop lockstep tests of the estimator components against the plant
# component (docs/estimation.md, "Closed loop against the plant").
if(TARGET ironflight_plant_node AND TARGET ironflight_base_estimator_node AND TARGET ironflight_thrust_estimator_node)
  ironflight_add_test(test_estimation_closed_loop
    SOURCES test_estimation_closed_loop.cpp closed_loop_rig.cpp
    LIBS ironflight_plant_node ironflight_base_estimator_node ironflight_thrust_estimator_node
         ironflight_test_support yaml-cpp
    LABEL integration TIMEOUT 240)
endif()
