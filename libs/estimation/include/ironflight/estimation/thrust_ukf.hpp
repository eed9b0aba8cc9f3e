// Thrust estimator for the four jets: one 4-state UKF per jet,
//   x = [T, T', b, e]   core thrust [N], its rate [N/s], force-torque bias along
//                       the jet axis [N], thrust efficiency e [-] (delivered / core),
// with the jet_model second-order turbine model, driven by the commanded
// throttle, as process model (jet_model::integrate on every sigma point).
// The core thrust is what the turbine's speed says (the RPM fit); the
// delivered thrust e T is what pushes the robot (the force-torque sensor).
// e is 1 for a healthy jet; a damaged nozzle or mount (thrust lost with the
// shaft at speed) lowers it. It moves by a slow random walk; a step (a sudden
// loss) is caught by the efficiency reset: while the RPM is in use, force-torque
// samples gated for efficiency_reset_window whose implied efficiencies
// (z - b) / T agree within efficiency_reset_spread re-initialise e to their mean.
// The jets share no state and no measurement, so the joint 12-state covariance
// is block diagonal: four independent filters are exact and cheaper.
//
// Inputs (per jet j = 0..3)
//   setThrottle(j, u)            commanded throttle [%], held until the next call
//   setForceTorque(j, sample)    six-axis wrench measured at the jet mount, in the
//                                sensor frame, plus the sensor orientation in world
//                                and (optionally) the turbine acceleration in world
//   setRpm(j, sample)            turbine speed [kRPM]
//   advance(now)                 predicts to now, fuses the newest unfused samples
// Force-torque measurement: the sensor carries the turbine (mass m). The force
// the turbine applies to the sensor is  f_s = e T n_s + m R_ws' (g - a),  so
//   T_meas = n_s . (f_s - m R_ws' (g - a))   (a = 0 unless given and enabled)
// and the model is T_meas = e T + b + noise, noise std = force_std + ratio * T
// (vibration grows with thrust). A sample whose force exceeds the saturation
// limit on any axis is flagged saturated and not used.
// RPM measurement: thrustFromKrpm(rpm) = T + noise, the variance is (fit slope
// x RPM noise)^2 plus the fit error^2. Missing RPM for longer than
// rpm_timeout: model + force-torque only, health degraded.
// Output (getOutput): per jet delivered thrust e T and its rate, bias,
// efficiency, their variances (first order), health with reason and counters.
#pragma once

#include "ironflight/estimation/base_pose_ukf.hpp"  // EstimatorHealth
#include "ironflight/estimation/ukf.hpp"
#include "ironflight/jet_model/jet_model.hpp"
#include "ironflight/jet_model/jets.hpp"

#include <Eigen/Dense>

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::estimation {

using jet_model::kJetCount;  // the robot's jets (jet_model/jets.hpp)

struct ForceTorqueSample {
  double stamp = 0.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // [N] applied by the turbine on the sensor, sensor frame
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // [Nm] sensor frame (checked, not used)
  Eigen::Quaterniond sensor_orientation_world = Eigen::Quaterniond::Identity();  // sensor -> world
  std::optional<Eigen::Vector3d> turbine_acceleration_world;                     // [m/s^2], for inertial compensation
};

struct RpmSample {
  double stamp = 0.0;
  double krpm = 0.0;  // [thousands of RPM]
};

struct JetSensorParameters {
  Eigen::Vector3d jet_axis_sensor = Eigen::Vector3d::UnitZ();  // thrust direction in the sensor frame (unit)
  double turbine_mass = 2.8;                                   // [kg] mass carried by the sensor
  double force_std = 1.0;                                      // [N] force noise along the axis
  double vibration_std_per_newton = 0.01;                      // [N/N] extra noise proportional to thrust
  double force_saturation = 500.0;                             // [N] per-axis sensor range
  double rpm_std = 0.2;                                        // [kRPM]
  double rpm_fit_std = 0.5;                                    // [N] error of the RPM-to-thrust fit
};

struct ThrustUkfParameters {
  std::array<jet_model::JetModelParameters, kJetCount> jet_models{};
  std::array<JetSensorParameters, kJetCount> sensors{};
  Eigen::Vector3d gravity_world{0.0, 0.0, -9.80665};
  bool compensate_inertial_force = true;  // use turbine_acceleration_world when given

  double thrust_acceleration_noise_density = 20.0;  // [N/s^2/sqrt(Hz)] model error on T''
  double bias_random_walk = 0.02;                   // [N/sqrt(s)]
  double efficiency_random_walk = 0.002;            // [1/sqrt(s)] slow wear; steps go through the reset
  double initial_thrust_std = 5.0;                  // [N]
  double initial_thrust_rate_std = 5.0;             // [N/s]
  double initial_bias_std = 3.0;                    // [N]
  double initial_efficiency_std = 0.01;             // [-] a lit turbine starts healthy
  // Efficiency reset (a thrust lost at once, shaft at speed).
  double efficiency_reset_window = 0.1;   // [s] force-torque gated this long, RPM in use
  double efficiency_reset_spread = 0.05;  // [-] largest sample std of the implied efficiencies
  double efficiency_reset_std = 0.03;     // [-] efficiency std after a reset
  double efficiency_min_thrust = 40.0;    // [N] core thrust below this says little about e
  // [-] implied efficiencies outside [min, max] are not a thrust loss (a
  // broken sensor): no reset. Within jet_model's plausible range.
  double efficiency_min = jet_model::kThrustEfficiencyMin;
  double efficiency_max = jet_model::kThrustEfficiencyMax;
  double force_gate_nis = 15.13;  // 99.99% chi-square(1)
  double rpm_gate_nis = 15.13;
  double rpm_timeout = 0.1;           // [s] -> degraded, model + force-torque only
  double force_torque_timeout = 0.1;  // [s] -> degraded
  double max_prediction_step = 0.01;  // [s]
  double max_thrust_std = 50.0;       // [N] above -> failed (diverged)
  UkfParameters ukf;
};

// Throws std::invalid_argument ("thrust UKF parameters: [jet j: ]<field> ...") naming the first bad field.
void validate(const ThrustUkfParameters& p);

struct JetCounters {
  long force_torque_accepted = 0;
  long force_torque_saturated = 0;
  long force_torque_rejected_non_finite = 0;
  long force_torque_gated = 0;
  long rpm_accepted = 0;
  long rpm_rejected = 0;  // non-finite or outside the fit's range
  long rpm_gated = 0;
  long efficiency_resets = 0;
};

struct JetEstimate {
  double thrust = 0.0;       // [N] delivered, e T
  double thrust_rate = 0.0;  // [N/s] e T'
  double bias = 0.0;
  double efficiency = 1.0;   // [-] delivered / core thrust
  double core_thrust = 0.0;  // [N] T, what the turbine speed says
  double thrust_variance = 0.0;
  double thrust_rate_variance = 0.0;
  double bias_variance = 0.0;
  double efficiency_variance = 0.0;
  bool force_torque_saturated = false;  // the newest sample was saturated
  EstimatorHealth health = EstimatorHealth::Failed;
  std::string reason = "not initialised";
  JetCounters counters;
};

struct ThrustEstimate {
  double time = 0.0;
  std::array<JetEstimate, kJetCount> jets;
};

class ThrustUkf {
 public:
  using Filter = UnscentedKalmanFilter<EuclideanSpace<4>>;

  // Jets start at idle thrust (thrust_min, zero rate) at time start_time.
  void initialize(const ThrustUkfParameters& parameters, double start_time = 0.0);
  // Starts jet `jet` afresh at idle thrust, as initialize does: for a turbine
  // that has just lit (its start-up is not what the jet model describes, and
  // the bias learned meanwhile would be wrong).
  void resetJet(int jet);
  // Commanded throttle [%] of `jet`, clamped to [0, throttle_max], held until the next call; throws
  // std::invalid_argument if not finite. The per-jet calls throw std::out_of_range for a jet outside 0..3.
  void setThrottle(int jet, double throttle_percent);
  // Keeps the sample for the next advance, replacing one not yet fused; it is checked (finite, saturation,
  // RPM range) only when fused.
  void setForceTorque(int jet, const ForceTorqueSample& sample);
  void setRpm(int jet, const RpmSample& sample);
  // Predicts every jet to now [s] (steps <= max_prediction_step), fuses its pending samples, refreshes getOutput.
  // Throws std::invalid_argument for a non-finite now; it and the per-jet calls std::logic_error before initialize.
  void advance(double now);
  // The estimate as of the last advance (initialize and resetJet publish too); the validated parameters.
  const ThrustEstimate& getOutput() const { return output_; }
  const ThrustUkfParameters& parameters() const { return parameters_; }

  // Thrust along the jet axis from a wrench (weight and optional inertial force removed).
  static double thrustFromWrench(const JetSensorParameters& s, const Eigen::Vector3d& gravity_world,
                                 const ForceTorqueSample& sample, bool compensate_inertial_force);

 private:
  struct Jet {
    Filter ukf;
    double throttle = 0.0;
    std::optional<ForceTorqueSample> pending_ft;
    std::optional<RpmSample> pending_rpm;
    double last_ft_used = 0.0;
    double last_rpm_used = 0.0;
    // Gated force-torque samples since the last accepted one: (stamp, implied efficiency).
    std::vector<std::pair<double, double>> gated_efficiencies;
  };
  void considerEfficiencyReset(int j, double stamp, double thrust_measured);
  void checkJet(int jet) const;
  void fuse(int j);
  void publish(int j, double now);

  ThrustUkfParameters parameters_;
  bool configured_ = false;
  double time_ = 0.0;
  std::array<Jet, kJetCount> jets_;
  ThrustEstimate output_;
};

}  // namespace ironflight::estimation
