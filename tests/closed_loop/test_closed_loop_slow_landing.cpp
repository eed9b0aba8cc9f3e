// The landing's regression test: the stack of test_closed_loop_takeoff (same
// launch config, lockstep, one process) flies take-off, a 0.5 m climb and a
// hover, and lands with a 15 s alpha ramp, three times the default mission's.
// A slow ramp keeps the robot long at alpha 0.6-0.95, where the feet carry too
// little weight to hold a pitch-moment imbalance: with the arms held from
// alpha 0.9 down this profile tips over forward (31-33 deg), hence the MPC's
// grounded threshold of 0.3 (docs/flight_controller.md, "Grounded nodes
// (take-off and landing)"). Asserted: no safety action, landed, upright
// through the ramp and standing after it.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "closed_loop_flight.hpp"

TEST(ClosedLoop, LandsUprightThroughASlowLandingRamp) {
  namespace cl = ironflight::closed_loop;
  auto config = ironflight::framework::loadLaunchConfig(cl::sourceDir() + "/launch_configs/takeoff_hover_short.yaml");
  cl::FlightProfile profile;  // 10 s take-off ramp, 0.5 m climb in 5 s, 3 s hover, 5 s descent
  profile.landing = 15.0;
  cl::applyProfile(config, profile);
  const auto f = cl::fly(config, profile, std::chrono::seconds(500));

  ASSERT_TRUE(f.configured) << f.error;
  std::cout << "landing (descent to 2 s after LANDED): largest attitude error " << f.landing_attitude_max_error_deg
            << " deg (t=" << f.landing_attitude_max_error_time << " s, alpha " << f.landing_attitude_max_error_alpha
            << "), at the end " << f.final_attitude_error_deg << " deg; CoM z " << f.com_final.z() - f.com_start.z()
            << " m from the start" << std::endl;
  EXPECT_TRUE(f.first_action.empty()) << "the supervisor acted: " << f.first_action;
  ASSERT_TRUE(f.landed) << "did not land in time (simulated " << f.simulated_seconds << " s)";
  EXPECT_LT(f.landing_attitude_max_error_deg, 4.0);
  EXPECT_LT(f.final_attitude_error_deg, 2.0);
  EXPECT_LT(std::abs(f.com_final.z() - f.com_start.z()), 0.05);
}
