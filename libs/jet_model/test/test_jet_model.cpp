#include "ironflight/jet_model/jet_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include "ironflight/testing/paths.hpp"

using namespace ironflight::jet_model;

namespace {
using ironflight::testing::sourceDir;
JetModelParameters p250() { return loadJetModelParameters(sourceDir() + "/models/ironflight-mk3/jets.yaml"); }
}  // namespace

TEST(JetModel, SteadyStateThrottleIsEquilibrium) {
  const auto p = p250();
  for (double T : {30.0, 80.0, 150.0, 220.0}) {
    const double u = steadyStateThrottle(p, T);
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 100.0);
    EXPECT_NEAR(thrustAcceleration(p, {T, 0.0}, u), 0.0, 1e-9) << "T=" << T;
    EXPECT_NEAR(steadyStateThrust(p, u), T, 1e-6);
  }
}

TEST(JetModel, StepResponseSettlesWithoutJumps) {
  const auto p = p250();
  JetState x{p.thrust_min, 0.0};
  const double u = steadyStateThrottle(p, 150.0);
  double previous = x.thrust;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 ms
    x = integrate(p, x, u, 1e-3);
    EXPECT_LT(std::abs(x.thrust - previous), 1.0) << "thrust jumped at step " << k;
    previous = x.thrust;
  }
  EXPECT_NEAR(x.thrust, 150.0, 0.5);
}

TEST(JetModel, ThrustStaysWithinLimits) {
  const auto p = p250();
  JetState x{p.thrust_min, 0.0};
  for (int k = 0; k < 20000; ++k) {
    x = integrate(p, x, 100.0, 1e-3);
    ASSERT_LE(x.thrust, p.thrust_max);
  }
  EXPECT_NEAR(x.thrust, p.thrust_max, 1.0);
  for (int k = 0; k < 20000; ++k) {
    x = integrate(p, x, 0.0, 1e-3);
    ASSERT_GE(x.thrust, p.thrust_min);
  }
  EXPECT_NEAR(x.thrust, p.thrust_min, 1.0);
}

TEST(JetModel, JacobianMatchesFiniteDifferences) {
  const auto p = p250();
  const JetState x{120.0, 15.0};
  const double u = 50.0, h = 1e-6;
  const auto j = linearize(p, x, u);
  EXPECT_NEAR(j.d_thrust,
              (thrustAcceleration(p, {x.thrust + h, x.thrust_rate}, u) -
               thrustAcceleration(p, {x.thrust - h, x.thrust_rate}, u)) /
                  (2 * h),
              1e-5);
  EXPECT_NEAR(j.d_thrust_rate,
              (thrustAcceleration(p, {x.thrust, x.thrust_rate + h}, u) -
               thrustAcceleration(p, {x.thrust, x.thrust_rate - h}, u)) /
                  (2 * h),
              1e-5);
  EXPECT_NEAR(j.d_throttle, (thrustAcceleration(p, x, u + h) - thrustAcceleration(p, x, u - h)) / (2 * h), 1e-5);
}

TEST(JetModel, RpmFitRoundTrip) {
  const auto p = p250();
  EXPECT_NEAR(thrustFromKrpm(p, p.idle_krpm), p.thrust_min, 1.0);
  for (double T : {20.0, 100.0, 200.0}) EXPECT_NEAR(thrustFromKrpm(p, krpmFromThrust(p, T)), T, 1e-6);
}

TEST(JetModel, BadConfigNamesFileLineAndField) {
  const std::string path = ::testing::TempDir() + "/bad_jets.yaml";
  {
    std::ofstream f(path);
    f << "coefficients:\n  K_T: 1.0\n  K_TT: oops\n";
  }
  try {
    loadJetModelParameters(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("K_TT"), std::string::npos) << msg;
    EXPECT_NE(msg.find(":3:"), std::string::npos) << msg;
  }
}
