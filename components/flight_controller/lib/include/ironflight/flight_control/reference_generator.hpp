// Mission reference for the flight controller: take-off, climb, a square in
// the horizontal plane, hover, descent and landing.
//
// Inputs: start(time, initial CoM position, initial base rpy); then
// evaluate(t) at any t ≥ start time. Output: ReferencePoint (CoM position and
// velocity, base rpy — always the initial one — and alpha, the fraction of
// the robot's weight the MPC's model must carry: 0 on the ground, 1 in flight).
//
// Phases (durations in ReferenceParameters):
//   takeoff  alpha 0 → 1 (smooth ramp), CoM held at its initial position
//   climb    altitude rises by climb_height (smooth profile)
//   square   four legs of square_side: +x, +y, −x, −y (smooth per leg)
//   hover    hold
//   descent  altitude back to the initial one
//   landing  alpha 1 → 0, CoM held
//   finished alpha 0, CoM held
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace ironflight::flight_control {

struct ReferencePoint {
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  // [m] world
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  // [m/s] world
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();           // [rad]
  double alpha = 1.0;                                      // weight scaling of the prediction model, 0..1
};

enum class FlightPhase { Takeoff, Climb, Square, Hover, Descent, Landing, Finished };
// Lower-case name for logs, e.g. "takeoff".
const char* toString(FlightPhase phase);

struct ReferenceParameters {
  double takeoff_duration = 25.0;    // [s] alpha ramp 0 → 1
  double climb_height = 1.0;         // [m]
  double climb_duration = 10.0;      // [s]
  double square_side = 0.5;          // [m]; 0 skips the square
  double square_leg_duration = 8.0;  // [s] per side
  double hover_duration = 10.0;      // [s]
  double descent_duration = 10.0;    // [s]
  double landing_duration = 25.0;    // [s] alpha ramp 1 → 0
};

// Throws std::invalid_argument naming the bad field.
void validate(const ReferenceParameters& p);

class ReferenceGenerator {
 public:
  // Validates (throws std::invalid_argument naming the field); clears the start, hold and landing.
  void initialize(const ReferenceParameters& parameters);
  // (Re)starts the mission at `time` [s] from the initial CoM [m] and base rpy [rad]; clears hold and
  // landing.
  void start(double time, const Eigen::Vector3d& initial_com, const Eigen::Vector3d& initial_rpy);
  // start() was called since initialize().
  bool started() const { return started_; }

  // The reference at `time` [s] (before the start time: that of the start); throws std::logic_error
  // before start().
  ReferencePoint evaluate(double time) const;
  // Safety LAND: from `time` on, descend from the reference CoM of that time
  // straight down to the initial altitude (descent_duration), then ramp
  // alpha to 0 (landing_duration). During the take-off ramp (still on the
  // ground) only the alpha ramp back down. Returns false (no change) when the
  // mission is already descending, landing or finished, or land() was called.
  bool land(double time);
  // land() took effect (until the next start() or initialize()).
  bool landingRequested() const { return landing_requested_; }
  // Safety HOLD: the mission clock stops at `time`; from
  // then on evaluate() gives the reference of that instant at rest (zero
  // velocity, alpha as it was) and phase() that instant's phase. A later
  // land() still descends from the held point. Returns false (no change) when
  // already held.
  bool hold(double time);
  // hold() took effect (until the next start() or initialize()).
  bool held() const { return held_; }
  // Phase at `time` [s]: when held, the hold instant's; after land(), Descent (none from the take-off), Landing,
  // Finished.
  FlightPhase phase(double time) const;
  // Start time of a phase (absolute); Finished gives the end of the landing.
  double phaseStart(FlightPhase phase) const;
  // evaluate() at time + each offset (e.g. MultiRateMpc::horizonNodeTimes()).
  std::vector<ReferencePoint> sample(double time, const std::vector<double>& offsets) const;

 private:
  bool heldAt(double time) const;
  ReferenceParameters p_;
  bool started_ = false;
  double t0_ = 0.0;
  Eigen::Vector3d com0_ = Eigen::Vector3d::Zero(), rpy0_ = Eigen::Vector3d::Zero();
  bool landing_requested_ = false;
  bool held_ = false;
  double hold_time_ = 0.0;
  double land_t0_ = 0.0, land_descent_ = 0.0, land_alpha0_ = 1.0;
  Eigen::Vector3d land_from_ = Eigen::Vector3d::Zero();
};

}  // namespace ironflight::flight_control
