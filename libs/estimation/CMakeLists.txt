# State estimation: generic manifold UKF, base pose UKF, thrust UKF and a
# synthetic truth generator shared by tests and the benchmark. Plain C++, no DDS.
ironflight_add_library(estimation
  SOURCES src/base_pose_ukf.cpp src/thrust_ukf.cpp src/synthetic_truth.cpp
  PUBLIC_LIBS Eigen3::Eigen ironflight_jet_model)
# The filters run at 400 Hz on fixed-size Eigen matrices: -O3 buys ~10% per step.
target_compile_options(ironflight_estimation PRIVATE -O3)

ironflight_add_test(test_ukf
  SOURCES test/test_ukf.cpp
  LIBS ironflight_estimation
  LABEL fast)

ironflight_add_test(test_base_pose_ukf
  SOURCES test/test_base_pose_ukf.cpp
  LIBS ironflight_estimation
  LABEL fast)

ironflight_add_test(test_thrust_ukf
  SOURCES test/test_thrust_ukf.cpp
  LIBS ironflight_estimation
  LABEL fast)

ironflight_add_program(bench_estimators
  SOURCES bench/bench_estimators.cpp
  LIBS ironflight_estimation)

# With the plant in the build, bench_estimators also scores the filters on the
# Simbody plant's ground truth. plant/ is added after libs/ (top-level order),
# so whether ironflight_plant exists is decided at the end of the configure step.
function(ironflight_estimation_bench_with_plant)
  if(TARGET ironflight_plant)
    target_link_libraries(bench_estimators PRIVATE ironflight_plant)
    target_compile_definitions(bench_estimators PRIVATE IRONFLIGHT_BENCH_WITH_PLANT=1)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL ironflight_estimation_bench_with_plant)
