// One closed-loop flight of the whole stack on the Simbody plant, in one
// process, lockstep on simulated time: the components of a launch config
// (plant + estimators + jet control + supervisor + flight controller), its
// lifecycle sequence, the flight controller's mission durations from a
// FlightProfile, flown until the reference says LANDED (and `settle` seconds
// more) or the supervisor acts.
// Shared by test_closed_loop_takeoff (asserts) and bench_closed_loop_flight
// (prints the tracking figures of issue 5).
#pragma once

#include <Eigen/Dense>

#include <chrono>
#include <string>

#include "ironflight/framework/launch_config.hpp"
#include "ironflight/testing/paths.hpp"

namespace ironflight::closed_loop {

// The flight controller's mission parameters (docs/flight_controller_node.md).
struct FlightProfile {
  double takeoff = 10.0;      // [s] alpha ramp
  double climb_height = 0.5;  // [m]
  double climb = 5.0;         // [s]
  double square_side = 0.0;   // [m] 0 = no square
  double square_leg = 4.0;    // [s] per leg
  double hover = 3.0;         // [s]
  double descent = 5.0;       // [s]
  double landing = 5.0;       // [s]
  double settle = 2.0;        // [s] flown on after LANDED: the robot must stand
  double squareDuration() const { return square_side > 0.0 ? 4.0 * square_leg : 0.0; }
  // Tracking window, from the take-off start: climb, square and hover.
  double trackingStart() const { return takeoff; }
  double trackingEnd() const { return takeoff + climb + squareDuration() + hover; }
};

// What the flight did, against the plant's ground truth.
struct FlightFigures {
  bool configured = false;                              // every transition of the sequence succeeded
  std::string error;                                    // why not, when not
  bool landed = false;                                  // the reference reached PHASE_LANDED in time
  std::string first_action;                             // first supervisor action ("" = none)
  int failed_cycles = 0;                                // controller cycles reported FAILED
  double takeoff_start = -1.0;                          // [s] simulated, reference PHASE_TAKEOFF
  Eigen::Vector3d com_start = Eigen::Vector3d::Zero();  // CoM at take-off start
  Eigen::Vector3d com_mid_hover = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_final = Eigen::Vector3d::Zero();
  // Over the tracking window (reference samples at 200 Hz):
  Eigen::Vector3d com_mae = Eigen::Vector3d::Zero();  // [m] per axis
  double com_max_error = 0.0;                         // [m] norm
  double attitude_max_error_deg = 0.0;                // true base vs reference orientation
  double attitude_max_error_time = 0.0;               // [s] simulated, when
  // From the descent start to the end of the settle time: the largest
  // attitude error (a tip-over at touchdown shows here), when, at which alpha,
  // and the error at the end.
  double landing_attitude_max_error_deg = 0.0;
  double landing_attitude_max_error_time = 0.0;
  double landing_attitude_max_error_alpha = 0.0;
  double final_attitude_error_deg = 0.0;
  // Horizontal CoM displacement between the take-off start and the end of the alpha ramp.
  double takeoff_drift = 0.0;        // [m]
  double farthest_horizontal = 0.0;  // [m] from the take-off start
  // Estimates against the truth, from the take-off start on.
  double max_base_position_error = 0.0;         // [m]
  double max_base_orientation_error_deg = 0.0;  // [deg]
  double base_velocity_rmse = 0.0;              // [m/s] linear, base frame
  double max_thrust_error = 0.0;                // [N]
  int max_thrust_error_jet = -1;                // where and when (simulated s)
  double max_thrust_error_time = 0.0;
  // Largest true thrust of a jet from the take-off start on, and which jet.
  double max_true_thrust = 0.0;  // [N]
  int max_true_thrust_jet = -1;
  // Largest excursion of a measured joint past its URDF limit over the whole
  // run ([rad]; < 0: every joint stayed inside by that much), and which joint.
  double joint_limit_excess = 0.0;
  std::string joint_limit_joint;
  double simulated_seconds = 0.0;
  double wall_seconds = 0.0;
};

// The repository root (IRONFLIGHT_SOURCE_DIR, set by ctest; "." otherwise).
using ironflight::testing::sourceDir;

// Registers the six component types a flight graph uses (plant, estimators,
// jet control, supervisor, flight controller). Idempotent.
void registerFlightComponents();

// Sets the flight controller component's mission durations from `profile`.
void applyProfile(framework::LaunchConfig& config, const FlightProfile& profile);

// Flies `config` (with applyProfile already done or not) and measures it.
// `progress_period` [simulated s]: a progress line on stdout this often (0 = none).
FlightFigures fly(const framework::LaunchConfig& config, const FlightProfile& profile,
                  std::chrono::seconds wall_timeout, double progress_period = 2.0);

}  // namespace ironflight::closed_loop
