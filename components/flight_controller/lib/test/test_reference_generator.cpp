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

TEST(ReferenceGenerator, SafetyLandDescendsWhereTheRobotIsThenRampsAlphaDown) {
  ReferenceParameters p;  // takeoff 25, climb 1 m / 10 s, square 0.5 m, 8 s legs
  ReferenceGenerator g;
  g.initialize(p);
  const Eigen::Vector3d c0(0.1, 0.0, 0.64);
  g.start(0.0, c0, Eigen::Vector3d::Zero());
  const double t = p.takeoff_duration + p.climb_duration + 1.5 * p.square_leg_duration;  // mid second leg
  const ReferencePoint before = g.evaluate(t);
  ASSERT_TRUE(g.land(t));
  EXPECT_FALSE(g.land(t + 1.0));  // once
  EXPECT_TRUE(g.landingRequested());
  EXPECT_EQ(g.phase(t + 0.1), FlightPhase::Descent);
  EXPECT_LT((g.evaluate(t).com_position - before.com_position).norm(), 1e-12);  // continuous
  const ReferencePoint bottom = g.evaluate(t + p.descent_duration);
  EXPECT_NEAR(bottom.com_position.z(), c0.z(), 1e-12);
  EXPECT_NEAR(bottom.com_position.x(), before.com_position.x(), 1e-12);  // straight down
  EXPECT_NEAR(bottom.com_position.y(), before.com_position.y(), 1e-12);
  EXPECT_LT(g.evaluate(t + 0.5 * p.descent_duration).com_velocity.z(), 0.0);
  EXPECT_EQ(g.phase(t + p.descent_duration + 1.0), FlightPhase::Landing);
  EXPECT_NEAR(g.evaluate(t + p.descent_duration + 0.5 * p.landing_duration).alpha, 0.5, 1e-12);
  EXPECT_EQ(g.phase(t + p.descent_duration + p.landing_duration + 0.1), FlightPhase::Finished);
  EXPECT_EQ(g.evaluate(t + p.descent_duration + p.landing_duration + 0.1).alpha, 0.0);

  // During the take-off ramp: only the ramp back down, from the alpha reached.
  ReferenceGenerator ground;
  ground.initialize(p);
  ground.start(0.0, c0, Eigen::Vector3d::Zero());
  const double a = ground.evaluate(10.0).alpha;
  ASSERT_TRUE(ground.land(10.0));
  EXPECT_EQ(ground.phase(10.1), FlightPhase::Landing);
  EXPECT_NEAR(ground.evaluate(10.0).alpha, a, 1e-12);
  EXPECT_LT(ground.evaluate(10.0 + 0.5 * p.landing_duration).alpha, a);
  EXPECT_LT((ground.evaluate(12.0).com_position - c0).norm(), 1e-12);
  // Already landing: nothing to do.
  ReferenceGenerator late;
  late.initialize(p);
  late.start(0.0, c0, Eigen::Vector3d::Zero());
  EXPECT_FALSE(late.land(late.phaseStart(FlightPhase::Descent) + 1.0));
}

TEST(ReferenceGenerator, HoldStopsTheMissionClockAndALaterLandStartsFromTheHeldPoint) {
  ReferenceParameters p;  // 25 s take-off, 10 s climb of 1 m
  ReferenceGenerator g;
  g.initialize(p);
  const Eigen::Vector3d c0(0.0, 0.0, 0.6);
  g.start(0.0, c0, Eigen::Vector3d::Zero());
  // Held mid-climb: the climb does not go on, the reference rests there.
  const double t_hold = 30.0;
  const ReferencePoint at_hold = g.evaluate(t_hold);
  ASSERT_GT(at_hold.com_velocity.z(), 0.0);
  ASSERT_TRUE(g.hold(t_hold));
  EXPECT_FALSE(g.hold(t_hold + 1.0));  // once
  EXPECT_TRUE(g.held());
  for (double t : {t_hold + 0.1, t_hold + 20.0, t_hold + 500.0}) {
    EXPECT_EQ(g.phase(t), FlightPhase::Climb) << t;
    EXPECT_LT((g.evaluate(t).com_position - at_hold.com_position).norm(), 1e-12) << t;
    EXPECT_EQ(g.evaluate(t).com_velocity.norm(), 0.0) << t;
    EXPECT_EQ(g.evaluate(t).alpha, 1.0);
  }
  // Before the hold the reference is unchanged (climbing).
  EXPECT_GT(g.evaluate(28.0).com_velocity.z(), 0.0);
  // LAND overrides the hold: descent from the held point, then the ramp.
  ASSERT_TRUE(g.land(t_hold + 5.0));
  EXPECT_EQ(g.phase(t_hold + 6.0), FlightPhase::Descent);
  EXPECT_LT((g.evaluate(t_hold + 5.0).com_position - at_hold.com_position).norm(), 1e-9);
  EXPECT_NEAR(g.evaluate(t_hold + 5.0 + p.descent_duration).com_position.z(), c0.z(), 1e-12);
  EXPECT_EQ(g.phase(t_hold + 5.0 + p.descent_duration + p.landing_duration + 1.0), FlightPhase::Finished);

  // Held during the alpha ramp: alpha stays where it was.
  ReferenceGenerator ramp;
  ramp.initialize(p);
  ramp.start(0.0, c0, Eigen::Vector3d::Zero());
  const double a = ramp.evaluate(10.0).alpha;
  ASSERT_GT(a, 0.0);
  ASSERT_LT(a, 1.0);
  ramp.hold(10.0);
  EXPECT_EQ(ramp.evaluate(40.0).alpha, a);
  EXPECT_EQ(ramp.phase(40.0), FlightPhase::Takeoff);
  ReferenceGenerator unstarted;
  unstarted.initialize(p);
  EXPECT_THROW(unstarted.hold(0.0), std::logic_error);
}
