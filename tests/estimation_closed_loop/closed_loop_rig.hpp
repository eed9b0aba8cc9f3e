// Closed-loop rig for the estimator components against the plant component,
// all in one process, in lockstep on simulated time:
//
//   ironflight/Plant (coordinator, real_time_factor 0)  ---- /imu, /camera/odom,
//        ^  /jets/command                                     /ft/<jet>, /jets/telemetry
//        |                                                    v
//   driver (test node, lockstep)          ironflight/BasePoseEstimator (lockstep)
//        records /estimation/* and        ironflight/ThrustEstimator   (lockstep)
//        /ground_truth/* by stamp
//
// The plant runs in its own DDS participant; the estimators and the driver
// share a second one (one executor). The driver commands the four jets
// open-loop (START, then a throttle profile on the ECU's 10 Hz grid): the robot
// stays standing on the ground, partly unloaded by the thrust, with the crane
// rope slack. The jets start already running (plant config copy with
// jets.start_running: true) so that a few simulated seconds suffice.
//
// Estimator parameters that describe the robot (IMU/camera extrinsics, FT
// sensor orientations, turbine masses, thrust axis) are read from the plant
// model itself (a local ironflight::plant::Plant built from the same files)
// — the estimators get calibration, never ground truth.
#pragma once

#include <yaml-cpp/yaml.h>

#include "ironflight/jet_model/jets.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace ironflight::estimation_closed_loop {

using jet_model::kJetCount;  // the robot's jets (jet_model/jets.hpp)

struct BaseSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity_base = Eigen::Vector3d::Zero();
  std::array<double, 36> pose_covariance{};
};

struct ThrustSample {
  std::array<double, kJetCount> thrust{};
  std::array<double, kJetCount> variance{};
  std::array<std::uint8_t, kJetCount> health{};
};

struct HealthSample {
  std::uint8_t status = 0;
  std::string message;
};

struct RunOptions {
  double duration = 4.0;            // [s] simulated
  std::vector<std::string> faults;  // plant `faults` parameter entries
  // Throttle [%] per jet at simulated time t; sampled by the driver every 0.1 s.
  std::function<std::array<double, kJetCount>(double)> throttle;
  long seed = 3;
};

struct RunRecord {
  std::map<std::int64_t, BaseSample> estimate, truth;  // by stamp [ns]
  std::map<std::int64_t, ThrustSample> thrust_estimate, thrust_truth;
  std::map<std::int64_t, HealthSample> health;
  double wall_seconds = 0.0;
  double simulated_seconds = 0.0;
  std::string plant_error;
};

// Default open-loop profile: idle, then about 110 N per jet from 0.3 s, an
// arm/chest split (90 / 130 N) from 1.5 s and 120 N each from 2.6 s; about
// 70 % of the robot's weight is carried by the jets at most.
std::array<double, kJetCount> defaultThrottle(double t);

// Runs plant + both estimators + driver for options.duration and returns what
// the driver recorded. Fails the current test (gtest) on setup errors.
RunRecord runClosedLoop(const RunOptions& options);

// Error statistics over the samples with stamp in [from, to] present in both maps.
struct ErrorStats {
  int samples = 0;
  double rms = 0.0;
  double max = 0.0;
  double max_time = 0.0;  // [s] stamp of the largest error
};
using BaseErrorFn = std::function<double(const BaseSample& estimate, const BaseSample& truth)>;
ErrorStats baseError(const RunRecord& r, double from, double to, const BaseErrorFn& f);
ErrorStats thrustError(const RunRecord& r, int jet, double from, double to);

double positionError(const BaseSample& e, const BaseSample& t);
double orientationErrorDeg(const BaseSample& e, const BaseSample& t);
double velocityError(const BaseSample& e, const BaseSample& t);

// Integer counter after `key ` in a base-estimator health message, e.g.
// counter("... (imu 400, imu rejected 2, ...)", "imu rejected") = 2; -1 if absent.
long healthCounter(const std::string& message, const std::string& key);

}  // namespace ironflight::estimation_closed_loop
