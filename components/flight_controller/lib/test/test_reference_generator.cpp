// Mission reference: phases, alpha ramps, climb, square, landing.
#include "ironflight/flight_control/reference_generator.hpp"

#include <gtest/gtest.h>

using namespace ironflight::flight_control;

TEST(ReferenceGenerator, PhasesAndAlphaRamp) {
  ReferenceParameters p;  // defaults: 25 s take-off, 1 m climb, 0.5 m square
  ReferenceGenerator g;
  g.initialize(p);
  const Eigen::Vector3d c0(0.1, -0.2, 0.6), rpy0(0.01, -0.02, 0.3);
  g.start(100.0, c0, rpy0);
  EXPECT_EQ(g.phase(100.0), FlightPhase::Takeoff);
  EXPECT_NEAR(g.evaluate(100.0).alpha, 0.0, 1e-12);
  EXPECT_NEAR(g.evaluate(112.5).alpha, 0.5, 1e-12);  // symmetric smooth ramp
  EXPECT_GT(g.evaluate(105.0).alpha, 0.0);
  EXPECT_LT(g.evaluate(105.0).alpha, g.evaluate(110.0).alpha);
  EXPECT_NEAR(g.evaluate(124.999).alpha, 1.0, 1e-6);
  EXPECT_LT((g.evaluate(110.0).com_position - c0).norm(), 1e-12);  // feet on the ground
  EXPECT_EQ(g.phase(125.0), FlightPhase::Climb);
  EXPECT_NEAR(g.evaluate(130.0).com_position.z(), c0.z() + 0.5, 1e-12);
  EXPECT_GT(g.evaluate(130.0).com_velocity.z(), 0.0);
  EXPECT_NEAR(g.evaluate(135.0).com_position.z(), c0.z() + 1.0, 1e-12);
  EXPECT_EQ(g.phase(135.0), FlightPhase::Square);
  // Corners of the square (+x, +y, −x, −y legs of 8 s).
  EXPECT_LT((g.evaluate(143.0).com_position - (c0 + Eigen::Vector3d(0.5, 0, 1))).norm(), 1e-12);
  EXPECT_LT((g.evaluate(151.0).com_position - (c0 + Eigen::Vector3d(0.5, 0.5, 1))).norm(), 1e-12);
  EXPECT_LT((g.evaluate(159.0).com_position - (c0 + Eigen::Vector3d(0, 0.5, 1))).norm(), 1e-12);
  EXPECT_GT(g.evaluate(155.0).com_velocity.x(), -1.0);
  EXPECT_LT(g.evaluate(155.0).com_velocity.x(), 0.0);
  EXPECT_EQ(g.phase(167.0), FlightPhase::Hover);
  EXPECT_LT((g.evaluate(170.0).com_position - (c0 + Eigen::Vector3d(0, 0, 1))).norm(), 1e-12);
  EXPECT_EQ(g.phase(177.0), FlightPhase::Descent);
  EXPECT_NEAR(g.evaluate(182.0).com_position.z(), c0.z() + 0.5, 1e-12);
  EXPECT_LT(g.evaluate(182.0).com_velocity.z(), 0.0);
  EXPECT_EQ(g.phase(187.0), FlightPhase::Landing);
  EXPECT_NEAR(g.evaluate(187.0).alpha, 1.0, 1e-12);
  EXPECT_NEAR(g.evaluate(199.5).alpha, 0.5, 1e-12);
  EXPECT_EQ(g.phase(212.0), FlightPhase::Finished);
  EXPECT_NEAR(g.evaluate(300.0).alpha, 0.0, 1e-12);
  EXPECT_LT((g.evaluate(300.0).com_position - c0).norm(), 1e-12);
  // Orientation is always the initial one.
  for (double t = 100.0; t < 220.0; t += 3.7) EXPECT_LT((g.evaluate(t).rpy - rpy0).norm(), 1e-15);
  EXPECT_STREQ(toString(FlightPhase::Square), "square");
}

TEST(ReferenceGenerator, ZeroSquareIsSkippedAndBadParametersNamed) {
  ReferenceParameters p;
  p.square_side = 0.0;
  ReferenceGenerator g;
  g.initialize(p);
  g.start(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(g.phase(p.takeoff_duration + p.climb_duration + 0.1), FlightPhase::Hover);
  const auto offsets = std::vector<double>{0.0, 0.5, 1.0};
  EXPECT_EQ(g.sample(26.0, offsets).size(), 3u);
  EXPECT_NEAR(g.sample(25.0, offsets)[0].alpha, 1.0, 1e-12);
  p.takeoff_duration = -1.0;
  try {
    g.initialize(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("takeoff_duration"), std::string::npos);
  }
  ReferenceGenerator not_started;
  EXPECT_THROW(not_started.evaluate(0.0), std::logic_error);
}
