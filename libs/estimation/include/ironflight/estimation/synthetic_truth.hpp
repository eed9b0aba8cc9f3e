// Synthetic truth and sensors for the estimators, shared by the tests and the
// bench_estimators benchmark until the Simbody plant exists.
//
// Truth: a smooth, kinematic 6-DoF flight-like base trajectory (take-off rise,
// lateral sway, attitude oscillations, optional constant yaw rate) with
// analytic velocity/acceleration, and the four jets integrated with the
// jet_model under a take-off-like throttle profile. The base motion and the
// jets are independent (no dynamics coupling): each estimator is exercised
// on its own inputs.
// Sensors: IMU (bias + white noise, lever arm, AHRS orientation with a yaw
// offset), tracking camera (noisy pose/twist of the camera frame, delivered
// `camera_latency` after exposure, optional dropout windows), per-jet
// force-torque sensors (weight and inertial force of the turbine, thrust-
// proportional vibration noise, bias along the axis, clipping at the range)
// and RPM (through the inverse RPM fit, optional dropout windows).
//
// TruthSource is the seam for swapping the generator for the plant: a source
// yields one TruthFrame per step with the truth and the sensor samples that
// became available at that time.
#pragma once

#include "ironflight/estimation/base_pose_ukf.hpp"
#include "ironflight/estimation/thrust_ukf.hpp"
#include "ironflight/jet_model/jet_model.hpp"

#include <Eigen/Dense>

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace ironflight::estimation {

struct BaseTruth {
  double time = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               // world
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();           // world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // base -> world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // base frame
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();   // base frame
};

struct FlightTrajectoryParameters {
  Eigen::Vector3d start_position{0.0, 0.0, 0.6};
  double takeoff_start = 2.0;                      // [s]
  double takeoff_duration = 3.0;                   // [s] quintic rise
  double takeoff_height = 1.0;                     // [m]
  Eigen::Vector3d sway_amplitude{0.3, 0.2, 0.05};  // [m] x, y, z sinusoids
  Eigen::Vector3d sway_frequency_hz{0.15, 0.22, 0.3};
  Eigen::Vector3d attitude_amplitude{0.08, 0.1, 0.4};  // [rad] roll, pitch, yaw (ZYX)
  Eigen::Vector3d attitude_frequency_hz{0.3, 0.25, 0.1};
  double initial_yaw = 0.0;  // [rad]
  double yaw_rate = 0.0;     // [rad/s] constant yaw rate on top of the oscillation
};

// Base truth at time t [s], analytic (the angular acceleration by a central difference).
BaseTruth flightTruthAt(const FlightTrajectoryParameters& p, double t);

struct ThrottleProfileParameters {
  double idle_until = 1.0;                                                 // [s] jets at idle
  double spool_duration = 3.0;                                             // [s] smooth ramp of the target thrust
  std::array<double, kJetCount> hover_thrust{140.0, 140.0, 175.0, 175.0};  // [N]
  double modulation_amplitude = 25.0;                                      // [N] control-like modulation around hover
  double modulation_frequency_hz = 0.4;
  double step_time = 12.0;  // [s] a thrust step (manoeuvre)
  double step_size = 30.0;  // [N]
};

// Commanded throttle of jet j at time t: steady-state throttle of the target thrust.
double throttleAt(const jet_model::JetModelParameters& model, const ThrottleProfileParameters& p, int jet, double t);

struct TimeWindow {
  double start = 0.0, end = 0.0;
  // True for t in [start, end).
  bool contains(double t) const { return t >= start && t < end; }
};

struct SyntheticSensorParameters {
  double imu_rate_hz = 400.0;
  Pose imu_in_base{Eigen::Vector3d(0.05, 0.0, 0.1),
                   Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()))};
  double gyro_noise_std = 0.005;                    // [rad/s] per sample
  double accel_noise_std = 0.05;                    // [m/s^2] per sample
  Eigen::Vector3d gyro_bias{0.003, -0.002, 0.004};  // [rad/s] IMU frame
  Eigen::Vector3d accel_bias{0.05, -0.04, 0.08};    // [m/s^2] IMU frame
  double ahrs_orientation_std = 0.01;               // [rad]
  double ahrs_yaw_offset = 0.7;                     // [rad] the AHRS's own yaw reference

  double camera_rate_hz = 200.0;
  double camera_latency = 0.02;  // [s] delivery delay after exposure
  Pose camera_in_base{Eigen::Vector3d(0.1, 0.0, 0.25),
                      Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()))};
  double camera_position_std = 0.002;         // [m]
  double camera_orientation_std = 0.00175;    // [rad] ~0.1 deg
  double camera_linear_velocity_std = 0.01;   // [m/s]
  double camera_angular_velocity_std = 0.01;  // [rad/s]
  std::vector<TimeWindow> camera_dropouts;    // exposure times without a sample

  // Jets (sampled at every step).
  std::array<Eigen::Quaterniond, kJetCount> force_torque_in_base{
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())),
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX())),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())),
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()))};
  Eigen::Vector3d jet_axis_sensor = Eigen::Vector3d::UnitZ();
  double turbine_mass = 2.8;                                                 // [kg]
  double force_std = 1.0;                                                    // [N] per axis
  double vibration_std_per_newton = 0.01;                                    // [N/N] per axis, times thrust
  std::array<double, kJetCount> force_bias_along_axis{1.5, -1.0, 0.5, 2.0};  // [N]
  double force_range = 1e9;                                                  // [N] per axis: readings clip here
  double rpm_std = 0.2;                                                      // [kRPM]
  struct JetWindow {
    int jet = 0;
    TimeWindow window;
  };
  std::vector<JetWindow> rpm_dropouts;
};

struct SyntheticTruthParameters {
  double duration = 20.0;  // [s]
  FlightTrajectoryParameters trajectory;
  ThrottleProfileParameters throttle;
  SyntheticSensorParameters sensors;
  jet_model::JetModelParameters jet_model;  // nominal model (the estimator's and the throttle profile's)
  // Model error of the simulated turbines: their throttle gains (B_U, B_T, B_D)
  // are (1 + error) times the nominal ones, so the estimator's model is wrong.
  double jet_model_input_gain_error = 0.0;
  std::uint32_t seed = 1;
};

struct TruthFrame {
  double time = 0.0;
  BaseTruth base;
  std::array<double, kJetCount> throttle{};           // command applied from `time` on
  std::array<jet_model::JetState, kJetCount> jets{};  // truth at `time`
  std::optional<ImuSample> imu;
  std::vector<CameraSample> camera;  // samples delivered at `time`
  std::array<std::optional<ForceTorqueSample>, kJetCount> force_torque;
  std::array<std::optional<RpmSample>, kJetCount> rpm;
};

class TruthSource {
 public:
  virtual ~TruthSource() = default;
  // Name of the source (e.g. "synthetic"); time [s] between frames.
  virtual std::string name() const = 0;
  virtual double timeStep() const = 0;
  // Fills the next frame; false once the run is over.
  virtual bool next(TruthFrame& frame) = 0;
};

class SyntheticTruthSource final : public TruthSource {
 public:
  // Throws std::invalid_argument unless 0 < camera_rate_hz <= imu_rate_hz, camera_latency >= 0, duration > 0,
  // the jet model is valid and |jet_model_input_gain_error| < 0.5.
  explicit SyntheticTruthSource(const SyntheticTruthParameters& parameters);
  // "synthetic"; timeStep() = 1 / imu_rate_hz; next() yields frames at t = 0, step, 2 step, ... up to duration.
  std::string name() const override { return "synthetic"; }
  double timeStep() const override { return step_; }
  bool next(TruthFrame& frame) override;
  // The parameters given to the constructor.
  const SyntheticTruthParameters& parameters() const { return parameters_; }

  // Sensor models, usable on their own.
  ImuSample makeImu(const BaseTruth& truth);
  CameraSample makeCamera(const BaseTruth& truth);
  ForceTorqueSample makeForceTorque(int jet, const BaseTruth& base, double thrust);
  RpmSample makeRpm(int jet, double time, double thrust);

 private:
  double gauss() { return normal_(rng_); }
  Eigen::Vector3d gauss3() { return Eigen::Vector3d(gauss(), gauss(), gauss()); }

  SyntheticTruthParameters parameters_;
  double step_;
  long index_ = 0;
  long camera_every_;
  jet_model::JetModelParameters truth_jet_model_;
  std::array<jet_model::JetState, kJetCount> jets_{};
  std::vector<CameraSample> in_flight_;  // exposed, not yet delivered
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// Estimator parameters matching the synthetic sensors (noise densities from
// per-sample noise and rates, extrinsics, jet mounts).
BasePoseUkfParameters basePoseParametersFor(const SyntheticTruthParameters& truth);
ThrustUkfParameters thrustParametersFor(const SyntheticTruthParameters& truth);

}  // namespace ironflight::estimation
