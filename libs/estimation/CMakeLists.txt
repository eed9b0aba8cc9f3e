# State estimation: generic manifold UKF, base pose UKF, thrust UKF and a
# synthetic truth generator shared by tests and benchmarks. Plain C++, no DDS.
# Scored on the plant's truth by tests/estimation_closed_loop (estimator_scoring).
ironflight_add_library(estimation
  SOURCES src/base_pose_ukf.cpp src/thrust_ukf.cpp src/thrust_ukf_configuration.cpp src/synthetic_truth.cpp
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

ironflight_add_test(test_thrust_ukf_configuration
  SOURCES test/test_thrust_ukf_configuration.cpp
  LIBS ironflight_estimation
  LABEL fast)

ironflight_add_test(test_stamped_history
  SOURCES test/test_stamped_history.cpp
  LIBS ironflight_estimation
  LABEL fast)
