// Base pose estimator: error-state UKF on R3 x SO(3) x R3 x R3 x R3 fusing a
// high-rate IMU with a delayed tracking camera.
//
// State (BasePoseState): base position in world p, base orientation q (base ->
// world, stored as a unit quaternion, perturbed on the right), linear velocity
// in world v, gyro bias b_g and accelerometer bias b_a (both in the IMU frame).
// Angular velocity is not a state: it is the bias-corrected gyro (gyro-bias-driven
// formulation), so the output twist uses the latest IMU sample.
// Tangent order (15): [dp, dtheta(body), dv, db_g, db_a].
//
// Inputs
//   setImu(ImuSample)       200-400 Hz: specific force and angular rate in the IMU
//                           frame, plus the IMU's own AHRS orientation (used for
//                           tilt aiding while the camera is lost).
//   setCamera(CameraSample) ~200 Hz: pose and twist of the camera frame in world,
//                           stamped at exposure time (10-30 ms in the past on arrival).
//   advance(now)            fuses everything up to the fusion horizon and publishes.
// Output (getOutput, refreshed by every advance): position, orientation, linear
// velocity (world and base), angular velocity (base), 6x6 pose covariance
// [position world, rotation vector about world axes] and 6x6 twist covariance
// [linear, angular] in the base frame (the nav_msgs/Odometry conventions),
// biases, health (ok / degraded / failed with a reason) and counters.
//
// Latency: delayed fusion horizon (as in PX4's EKF2). The UKF runs at
// t_f = now - fusion_delay, where every camera sample (stamp >= t_f - ...) has
// already arrived, so each sample is fused exactly at its stamp, in order with
// the IMU. An output predictor then integrates the buffered IMU samples from
// t_f to now on the mean (covariance grown by the process noise over the gap).
// Cost: one UKF prediction per IMU sample, one update per camera sample, and a
// few cheap mean integrations — no re-propagation of the covariance.
#pragma once

#include "ironflight/estimation/so3.hpp"
#include "ironflight/estimation/ukf.hpp"

#include <Eigen/Dense>

#include <cstddef>
#include <deque>
#include <string>
#include <vector>

namespace ironflight::estimation {

enum class EstimatorHealth { Ok, Degraded, Failed };
// "ok", "degraded" or "failed".
const char* toString(EstimatorHealth h);

// Pose of a child frame in a parent frame: v_parent = orientation * v_child + position.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct ImuSample {
  double stamp = 0.0;                                                    // [s]
  Eigen::Quaterniond orientation_ahrs = Eigen::Quaterniond::Identity();  // IMU in the AHRS's gravity-aligned frame
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();            // [rad/s] IMU frame
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();         // [m/s^2] specific force, IMU frame
};

struct CameraSample {
  double stamp = 0.0;                                        // [s] exposure time (in the past when it arrives)
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // camera frame origin
  Eigen::Quaterniond orientation_world = Eigen::Quaterniond::Identity();  // camera -> world
  Eigen::Vector3d linear_velocity_world = Eigen::Vector3d::Zero();        // [m/s] of the camera origin
  Eigen::Vector3d angular_velocity_world = Eigen::Vector3d::Zero();       // [rad/s] world axes
};

struct BasePoseState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

struct BasePoseSpace {
  static constexpr int kDim = 15;
  static constexpr bool kIsLinear = false;
  using Point = BasePoseState;
  using Tangent = Eigen::Matrix<double, 15, 1>;
  // ⊞ / ⊟ in the tangent order above: vector parts add, orientation q * exp(dtheta) (renormalised, body side);
  // finite: every member.
  static Point plus(const Point& x, const Tangent& d);
  static Tangent minus(const Point& y, const Point& x);
  static bool isFinite(const Point& x);
};

struct BasePoseUkfParameters {
  Pose imu_in_base;     // IMU frame in the base frame (extrinsic)
  Pose camera_in_base;  // tracking-camera frame in the base frame (extrinsic)
  Eigen::Vector3d gravity_world{0.0, 0.0, -9.80665};

  // IMU noise (continuous-time densities; per-sample std = density * sqrt(rate)).
  double gyro_noise_density = 2.5e-4;    // [rad/s/sqrt(Hz)]
  double accel_noise_density = 2.5e-3;   // [m/s^2/sqrt(Hz)]
  double gyro_bias_random_walk = 1e-5;   // [rad/s^2/sqrt(Hz)]
  double accel_bias_random_walk = 2e-4;  // [m/s^3/sqrt(Hz)]
  double nominal_imu_rate_hz = 400.0;    // to turn densities into per-sample noise
  // Plausibility range of an IMU sample (about a 2000 deg/s, 16 g MEMS unit):
  // a finite sample outside it (a corrupted frame, e.g. 1e9) is rejected and counted.
  double max_angular_rate = 35.0;     // [rad/s] per axis
  double max_specific_force = 160.0;  // [m/s^2] per axis
  // Frozen IMU: a real IMU's noise never repeats a sample bit for bit. After
  // this many bit-identical samples in a row (gyro and accelerometer, fresh
  // stamps) the samples are rejected as stuck, so the IMU times out (health
  // failed); 0 disables (noise-free synthetic IMUs).
  int imu_stuck_after = 10;
  // Lever-arm compensation uses d(omega)/dt from the gyro, low-pass filtered.
  bool compensate_imu_lever_arm = true;
  double angular_acceleration_time_constant = 0.02;  // [s]

  // Camera measurement noise (standard deviations).
  double camera_position_std = 0.002;         // [m]
  double camera_orientation_std = 0.00175;    // [rad] (~0.1 deg)
  double camera_linear_velocity_std = 0.01;   // [m/s]
  double camera_angular_velocity_std = 0.01;  // [rad/s]
  bool use_camera_twist = true;
  // Chi-square gates on the camera NIS (99.9% quantiles for 12 and 6 dof).
  double camera_pose_twist_gate_nis = 32.91;
  double camera_pose_gate_nis = 22.46;
  // After this many consecutive gated camera samples the pose and velocity are
  // re-initialised from the camera (biases kept); 0 disables.
  int reset_after_consecutive_rejections = 40;
  // One re-initialisation is a camera relocalisation; repeated ones mean the
  // IMU-propagated state and the camera keep disagreeing (a biased or wrong
  // IMU, or a wrong camera): the filter cannot tell which is right, so this
  // many re-initialisations within inconsistent_reset_window report the
  // estimator failed (PX4's EKF2 likewise fails on persistent innovation
  // test failures); 0 disables.
  int inconsistent_after_resets = 2;
  double inconsistent_reset_window = 1.0;  // [s]
  // Plausibility of a camera sample, checked on arrival: a sample beyond it
  // (garbage such as 1e9) is refused outright, never fused, gated or counted
  // toward the re-initialisation above, so the camera counts as lost (health
  // degraded) instead of the filter restarting at a garbage pose.
  double camera_workspace_bound = 100.0;  // [m] largest plausible |x|, |y|, |z| of the camera position
  double camera_max_speed = 50.0;         // [m/s] per axis; angular velocity: max_angular_rate
  // Frozen camera: a tracking camera's noise never repeats a pose bit for bit.
  // After this many bit-identical poses in a row with fresh stamps the samples
  // are rejected as stuck (the camera counts as lost); 0 disables (noise-free
  // synthetic cameras).
  int camera_stuck_after = 3;

  // AHRS tilt aiding (gravity direction from the IMU's own orientation), used
  // only while the camera is lost when ahrs_tilt_only_without_camera.
  double ahrs_tilt_std = 0.02;  // [rad]; 0 disables the aiding
  int ahrs_tilt_every_n_samples = 4;
  bool ahrs_tilt_only_without_camera = true;
  double ahrs_tilt_gate_nis = 16.27;

  // Initial standard deviations (initialisation from the first camera sample).
  double initial_position_std = 0.01;     // [m]
  double initial_orientation_std = 0.01;  // [rad]
  double initial_velocity_std = 0.05;     // [m/s]
  double initial_gyro_bias_std = 0.01;    // [rad/s]
  double initial_accel_bias_std = 0.2;    // [m/s^2]

  // Latency handling.
  bool compensate_latency = true;  // false: fuse each camera sample as if taken on arrival
  // A camera sample older than the fusion horizon when it arrives is too late
  // to fuse (counted camera_too_late): a camera delayed beyond fusion_delay
  // counts as lost (health degraded, reason "too late").
  double fusion_delay = 0.04;             // [s] >= the largest expected camera latency
  std::size_t imu_buffer_capacity = 256;  // samples kept for fusion and output prediction
  std::size_t camera_queue_capacity = 32;
  double max_prediction_step = 0.01;  // [s] sub-step when IMU samples are sparse

  // Health.
  double imu_timeout = 0.025;        // [s] no IMU for longer -> failed
  double camera_timeout = 0.1;       // [s] no accepted camera sample for longer -> degraded
  double max_position_std = 2.0;     // [m] above -> failed (diverged)
  double max_orientation_std = 0.5;  // [rad]

  UkfParameters ukf;
};

// Throws std::invalid_argument naming the first bad field.
void validate(const BasePoseUkfParameters& p);

struct BasePoseCounters {
  long imu_samples = 0;
  long imu_rejected_non_finite = 0;
  long imu_rejected_out_of_order = 0;
  long imu_rejected_out_of_range = 0;  // finite but beyond max_angular_rate / max_specific_force
  long imu_rejected_stuck = 0;         // bit-identical to the previous ones (imu_stuck_after)
  long imu_dropped_buffer_full = 0;
  long camera_accepted = 0;
  long camera_rejected_non_finite = 0;
  long camera_rejected_implausible = 0;  // beyond camera_workspace_bound / camera_max_speed, non-unit quaternion
  long camera_rejected_stuck = 0;        // bit-identical pose repeated (camera_stuck_after)
  long camera_gated = 0;
  long camera_too_late = 0;
  long camera_dropped_queue_full = 0;
  long ahrs_tilt_updates = 0;
  long resets_from_camera = 0;
};

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct BasePoseEstimate {
  double time = 0.0;         // [s] time of the estimate (the last advance)
  double fusion_time = 0.0;  // [s] time up to which measurements are fused
  bool initialized = false;
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation_world = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_velocity_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_base = Eigen::Vector3d::Zero();
  Matrix6d pose_covariance = Matrix6d::Identity();   // [p world, rotation about world axes]
  Matrix6d twist_covariance = Matrix6d::Identity();  // [v base, omega base]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  EstimatorHealth health = EstimatorHealth::Failed;
  std::string reason = "not initialised";
  double last_camera_nis = 0.0;
  BasePoseCounters counters;
};

class BasePoseUkf {
 public:
  using Filter = UnscentedKalmanFilter<BasePoseSpace>;

  // Validates (throws as validate does) and clears everything; the filter then starts from a camera sample in
  // advance (or from setInitialState). The other non-const calls throw std::logic_error before it.
  void initialize(const BasePoseUkfParameters& parameters);
  // Optional: start from a known state instead of the first camera sample.
  void setInitialState(double stamp, const BasePoseState& state);
  // Buffers the sample; a non-finite, out-of-range, stuck or not newer one is dropped and counted, a full
  // buffer drops its oldest. A non-finite or zero AHRS orientation only disables the tilt aiding for that sample.
  void setImu(const ImuSample& sample);
  // Queues the sample by stamp, to be fused at its stamp; a non-finite, implausible or stuck one is refused and
  // counted, a full queue drops its earliest stamp.
  void setCamera(const CameraSample& sample);
  // Initialises from the camera if needed, fuses up to now - fusion_delay (now without compensate_latency),
  // predicts the output to now [s]; throws std::invalid_argument for a non-finite now.
  void advance(double now);
  // The estimate as of the last advance.
  const BasePoseEstimate& getOutput() const { return output_; }

  // For tests and diagnostics: the UKF, the time [s] its state is at (the fusion time), the parameters.
  const Filter& filter() const { return ukf_; }
  double filterTime() const { return filter_time_; }
  const BasePoseUkfParameters& parameters() const { return parameters_; }

  // IMU kinematics used by the filter and the output predictor (public for tests).
  struct ImuInput {
    Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      // IMU frame
    Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();   // IMU frame
    Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  // IMU frame (filtered)
  };
  // x after dt [s] of IMU input u: biases of x removed, lever arm compensated if enabled, midpoint
  // orientation for the world acceleration; the biases are held.
  static BasePoseState propagate(const BasePoseUkfParameters& p, const BasePoseState& x, const ImuInput& u, double dt);

 private:
  struct BufferedImu {
    ImuSample sample;
    Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
  };
  ImuInput imuAt(double t) const;
  Filter::Covariance processNoise(double dt) const;
  void predictFilterTo(double t);
  void fuseCamera(const CameraSample& c);
  void fuseAhrsTilt(const ImuSample& s);
  bool initializeFromCamera(const CameraSample& c, const Filter::Covariance* keep_bias_covariance);
  void publish(double now);
  bool cameraLostAt(double t) const;
  bool imuCameraInconsistent();  // drops the re-initialisations older than the window

  BasePoseUkfParameters parameters_;
  bool configured_ = false;
  Filter ukf_;
  double filter_time_ = 0.0;
  std::deque<BufferedImu> imu_;
  std::vector<CameraSample> camera_queue_;  // sorted by stamp
  bool have_imu_ = false;
  double last_imu_stamp_ = -1e300;
  double last_camera_accepted_ = -1e300;
  double last_camera_processed_stamp_ = -1e300;  // newest camera stamp fused or gated
  int consecutive_camera_rejections_ = 0;
  std::deque<double> camera_reset_stamps_;  // of the re-initialisations within inconsistent_reset_window
  // Frozen-sensor detection: how many samples in a row, each with a fresh
  // stamp, repeated the previous one's measured bits (`same` compares them).
  template <class Sample>
  struct RepeatRun {
    bool have_last = false;
    Sample last;
    int length = 0;
    template <class SameBits>
    int add(const Sample& s, SameBits same) {
      if (have_last && s.stamp != last.stamp) length = same(s, last) ? length + 1 : 0;
      have_last = true;
      last = s;
      return length;
    }
  };
  RepeatRun<CameraSample> camera_repeats_;
  RepeatRun<ImuSample> imu_repeats_;
  bool imu_stuck_ = false;
  // Why the last camera sample that was not fused was refused, and its stamp (health reason).
  enum class CameraRefusal { None, Gated, TooLate, Implausible, Stuck };
  CameraRefusal last_camera_refusal_ = CameraRefusal::None;
  double last_camera_refusal_stamp_ = -1e300;
  long fused_imu_samples_ = 0;
  BasePoseEstimate output_;
};

}  // namespace ironflight::estimation
