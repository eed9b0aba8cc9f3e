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
  for (size_t i = 0; i < std::min<size_t>(5, log.not_ok_messages.size()); ++i)
    std::printf("%s\n", log.not_ok_messages[i].c_str());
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

// The horizontal square (0.5 m sides, 4 s legs) flown from hover: the MPC
// moves the CoM sideways by tilting the arm jets through the joints.
TEST(ClosedLoop, FliesTheHorizontalSquare) {
  MpcParameters p = loadMpcParameters("components/flight_controller/lib/config/mpc.yaml");
  p.joints.posture.setZero();
  p.joints.position_min.setConstant(-1.0);
  p.joints.position_max.setConstant(1.0);
  ReferenceParameters mission = shortMission();
  mission.square_side = 0.5;
  mission.square_leg_duration = 4.0;
  ReferenceGenerator reference;
  reference.initialize(mission);
  PointMassSim sim(p.jets);
  reference.start(0.0, sim.com, sim.rpy);
  // Start in hover at the top of the climb, when the square begins.
  sim.time = reference.phaseStart(FlightPhase::Square);
  sim.com = reference.evaluate(sim.time).com_position;
  for (auto& j : sim.jets) j = {sim.mass * sim.gravity / 4.0, 0.0};
  sim.applied_throttle.setConstant(ironflight::jet_model::steadyStateThrottle(p.jets, sim.jets[0].thrust));
  MultiRateMpc mpc;
  mpc.initialize(p);
  double max_error = 0.0, max_joint = 0.0, max_x = 0.0, max_y = 0.0;
  while (sim.time < reference.phaseStart(FlightPhase::Hover) + 0.5) {
    MpcInput in = sim.mpcInput();
    in.reference = reference.sample(sim.time, mpc.horizonNodeTimes());
    mpc.setInput(in);
    ASSERT_TRUE(mpc.advance()) << mpc.getOutput().message;
    sim.step(0.005, mpc.getOutput().joint_position_references, mpc.getOutput().throttle_setpoints);
    max_error = std::max(max_error, (sim.com - reference.evaluate(sim.time).com_position).norm());
    max_joint = std::max(max_joint, sim.joints.cwiseAbs().maxCoeff());
    max_x = std::max(max_x, sim.com.x());
    max_y = std::max(max_y, sim.com.y());
  }
  std::printf("square_max_error_m: %.4f max_joint_rad: %.3f max_x_m: %.3f max_y_m: %.3f\n", max_error, max_joint, max_x,
              max_y);
  EXPECT_LT(max_error, 0.05);
  EXPECT_GT(max_x, 0.45);
  EXPECT_GT(max_y, 0.45);
  EXPECT_GT(max_joint, 0.01);  // the arms did work
}
