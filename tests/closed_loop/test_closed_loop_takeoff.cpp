// The whole flight stack in closed loop on the Simbody plant, from the launch
// config an operator would use (launch_configs/takeoff_hover_short.yaml):
// plant + base pose and thrust estimators + jet control + safety supervisor +
// flight controller, lockstep on simulated time, one process
// (closed_loop_flight.hpp). The mission: take-off (10 s alpha ramp), 0.5 m
// climb, a 0.3 m square (4 s legs, the default mission's speed), hover,
// descent, landing; checked against the ground truth: lift-off, tracking, no
// foot slide during the ramp, estimates, no safety action, landed and
// standing upright 2 s later.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "closed_loop_flight.hpp"

using ironflight::closed_loop::FlightProfile;

TEST(ClosedLoop, TakeoffClimbSquareHoverAndLandOnTheSimbodyPlant) {
  namespace cl = ironflight::closed_loop;
  // IRONFLIGHT_CLOSED_LOOP_CONFIG flies a variant launch config (tuning experiments).
  const char* variant = std::getenv("IRONFLIGHT_CLOSED_LOOP_CONFIG");
  auto config = ironflight::framework::loadLaunchConfig(
      variant ? std::string(variant) : cl::sourceDir() + "/launch_configs/takeoff_hover_short.yaml");
  FlightProfile profile;  // the launch config's durations, plus the square
  profile.square_side = 0.3;
  profile.square_leg = 4.0;
  cl::applyProfile(config, profile);
  const auto f = cl::fly(config, profile, std::chrono::seconds(500));

  ASSERT_TRUE(f.configured) << f.error;
  EXPECT_TRUE(f.first_action.empty()) << "the supervisor acted: " << f.first_action;
  ASSERT_TRUE(f.landed) << "mission did not finish in time (simulated " << f.simulated_seconds << " s)";
  ASSERT_GT(f.takeoff_start, 0.0);
  std::cout << "CoM at take-off start " << f.com_start.transpose() << ", mid-hover " << f.com_mid_hover.transpose()
            << "\nover climb + square + hover: largest CoM error " << f.com_max_error << " m, MAE x/y/z "
            << f.com_mae.transpose() << " m; largest attitude error " << f.attitude_max_error_deg
            << " deg (t=" << f.attitude_max_error_time << " s); horizontal drift over the alpha ramp "
            << f.takeoff_drift << " m\nlargest base position estimate error " << f.max_base_position_error
            << " m, orientation " << f.max_base_orientation_error_deg << " deg, velocity RMSE " << f.base_velocity_rmse
            << " m/s, thrust estimate error " << f.max_thrust_error << " N (jet " << f.max_thrust_error_jet
            << " at t=" << f.max_thrust_error_time << " s); " << f.simulated_seconds << " s simulated in "
            << f.wall_seconds << " s\njoints: at most " << f.joint_limit_excess << " rad past a URDF limit ("
            << f.joint_limit_joint << "; < 0 = inside)\nlanding (descent to " << profile.settle
            << " s after LANDED): largest attitude error " << f.landing_attitude_max_error_deg
            << " deg (t=" << f.landing_attitude_max_error_time << " s, alpha " << f.landing_attitude_max_error_alpha
            << "), at the end " << f.final_attitude_error_deg << " deg" << std::endl;
  EXPECT_GT(f.com_mid_hover.z() - f.com_start.z(), 0.4) << "did not climb";
  EXPECT_LT(f.com_mid_hover.z() - f.com_start.z(), 0.6);
  // It flew the square: the CoM went out to the far corner (0.3 m, 0.3 m).
  EXPECT_GT(f.farthest_horizontal, 0.3 * std::sqrt(2.0) - 0.05);
  // Issue 5's goals: MAE 0.02 m per axis (measured ~0.003), drift 0.05 m
  // (~0.005); attitude 2 deg, asserted as the goal itself: a run repeats bit
  // for bit (docs/architecture.md, "Lockstep"), and the MPC's joint_increment
  // weight of 800 keeps estimate noise from swinging the arms, whose reaction
  // would yaw the base past the goal at a square corner (docs/flight_controller.md,
  // "Closed-loop tracking benchmark" and "Design decisions").
  EXPECT_LT(f.com_mae.maxCoeff(), 0.02);
  EXPECT_LT(f.com_max_error, 0.05);
  EXPECT_LT(f.attitude_max_error_deg, 2.0);
  EXPECT_LT(f.takeoff_drift, 0.05);
  EXPECT_EQ(f.failed_cycles, 0);
  // The estimates the controller flew on, against the truth, from the take-off
  // start on. Issue 4's accuracy goals are RMSE (position 0.01 m, orientation
  // 0.5 deg, velocity 0.02 m/s, thrust 1 % of 250 N); the largest errors are
  // held to them here, the velocity by its RMSE (measured: ~1.5 mm, 0.06 deg,
  // thrust 0.9-1.4 N).
  EXPECT_LT(f.max_base_position_error, 0.01);
  EXPECT_LT(f.max_base_orientation_error_deg, 0.5);
  EXPECT_LT(f.base_velocity_rmse, 0.02);
  EXPECT_LT(f.max_thrust_error, 2.5);
  // Every measured joint within its URDF limits, all run long, give or take
  // the controller's limit_tolerance (0.02 rad) that the joint loop may overshoot.
  EXPECT_LT(f.joint_limit_excess, 0.02) << f.joint_limit_joint;
  // Landed: back near the initial height at the end, and standing upright
  // (a tip-over at touchdown shows as a growing attitude error; measured
  // 2.25 deg at most, in the descent, and 0.42 deg at the end, the standing
  // robot's own lean).
  EXPECT_LT(std::abs(f.com_final.z() - f.com_start.z()), 0.05);
  EXPECT_LT(f.landing_attitude_max_error_deg, 4.0);
  EXPECT_LT(f.final_attitude_error_deg, 2.0);
}
