// Closed loop: MPC at 200 Hz on the point-mass + jet_model plant
// (point_mass_sim.hpp): take-off with the alpha ramp, 1 m climb, hover.
#include "closed_loop_scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ironflight::flight_control;
using namespace ironflight::flight_control::testing;

TEST(ClosedLoop, TakesOffClimbsOneMetreAndHovers) {
  MpcParameters p = loadMpcParameters("components/flight_controller/lib/config/mpc.yaml");
  p.joints.posture.setZero();  // the analytic arms hover with all joints at zero
  p.joints.position_min.setConstant(-1.0);
  p.joints.position_max.setConstant(1.0);
  const ReferenceParameters mission = shortMission();
  const ClosedLoopLog log = runClosedLoop(p, mission);
  ASSERT_FALSE(log.time.empty());
  EXPECT_EQ(log.not_ok, 0);
  for (size_t i = 0; i < std::min<size_t>(5, log.not_ok_messages.size()); ++i) std::printf("%s\n", log.not_ok_messages[i].c_str());
  const double z0 = log.com.front().z();
  bool lifted_off = false;
  double hover_max_error = 0.0, climb_max_error = 0.0, takeoff_max_rise = 0.0;
  for (size_t k = 0; k < log.time.size(); ++k) {
    const double e = (log.com[k] - log.com_reference[k]).norm();
    if (log.phase[k] == FlightPhase::Takeoff) takeoff_max_rise = std::max(takeoff_max_rise, log.com[k].z() - z0);
    if (log.phase[k] == FlightPhase::Climb) climb_max_error = std::max(climb_max_error, e);
    if (log.phase[k] == FlightPhase::Hover) hover_max_error = std::max(hover_max_error, e);
    if (log.com[k].z() > z0 + 0.5) lifted_off = true;
    EXPECT_GE(log.min_throttle[k], -1e-6);
    EXPECT_LE(log.max_throttle[k], 100.0 + 1e-6);
    EXPECT_LE(log.max_joint_abs[k], 1.0 + 1e-6);
  }
  const Eigen::Vector3d final_error = log.com.back() - log.com_reference.back();
  std::printf("takeoff_max_rise_m: %.4f climb_max_error_m: %.4f hover_max_error_m: %.4f final_error_m: %.4f\n",
              takeoff_max_rise, climb_max_error, hover_max_error, final_error.norm());
  EXPECT_TRUE(lifted_off);
  EXPECT_LT(hover_max_error, 0.1);
  EXPECT_LT(climb_max_error, 0.15);
  EXPECT_LT(final_error.norm(), 0.05);
  EXPECT_NEAR(log.com.back().z(), z0 + mission.climb_height, 0.05);
}

